//! How close a decoded filter's output is to the original's: per joint,
//! the geodesic angle between the two outputs' local rotations, RMS over
//! joints and frames (and the largest), in degrees. The size/fidelity
//! table (`share table`, `tests/codec_fidelity.rs`) is built from it.
//!
//! [`conditioning`] says why no QR-sized form reproduces a trained filter:
//! it moves every training pose by a tiny, fixed pattern, re-solves the
//! GP weights, and measures how far the filter's OWN output moves. Measured
//! on the dataset walks (issue 6's report): ±1e-4 rad moves the paper
//! preset's output on the test contents by ~30° RMS and the unified
//! preset's by ~0.3°, while its style closure stays the same to 0.003 —
//! the trained GPs (log noise −64 to −11) are near-interpolants whose
//! output off the training walk hangs on digits no compact table keeps.
//! Under the unified preset's noise floor (0.1 rad) the same ±1e-4 rad
//! moves it by 0.002-0.02°, and the QR form fits within 0.5°.

use super::{encode_filter, CodecError, CompactOptions};
use crate::filter::{ApplyOptions, FilterPredictor, SpeedMode, StyleFilter};
use crate::motion::kinematics::local_transform;
use crate::motion::rotation::rotation_angle;
use crate::motion::Clip;
use crate::Error;
use serde::Serialize;

/// Rotation difference between two clips of one skeleton.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RotationGap {
    pub rms_deg: f64,
    pub max_deg: f64,
}

/// The larger of two gaps, NaN if either is: `f64::max` returns the other
/// operand for a NaN, so a fold with it reports a broken clip as a gap of
/// 0 (and an exact-link check would pass it).
fn max_or_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Per-joint local rotation gap of `a` and `b` (same skeleton, same
/// frame count), over every joint with rotation channels; NaN when any
/// angle is (a NaN channel value).
pub fn rotation_gap(a: &Clip, b: &Clip) -> Result<RotationGap, Error> {
    if a.skeleton.joints.len() != b.skeleton.joints.len() || a.frame_count() != b.frame_count() {
        return Err(Error::Param {
            name: "clips",
            reason: "different skeletons or frame counts".into(),
        });
    }
    let (mut sum_sq, mut max, mut n) = (0.0f64, 0.0f64, 0usize);
    for f in 0..a.frame_count() {
        let (ra, rb) = (a.frame(f), b.frame(f));
        for (ja, jb) in a.skeleton.joints.iter().zip(&b.skeleton.joints) {
            if !ja.channels.iter().any(|c| c.is_rotation()) {
                continue;
            }
            let slice = |row: &[f64], j: &crate::Joint| -> Vec<f64> {
                row.get(j.first_channel..j.first_channel + j.channels.len())
                    .unwrap_or(&[])
                    .to_vec()
            };
            let qa = local_transform(ja, &slice(ra, ja)).rotation;
            let qb = local_transform(jb, &slice(rb, jb)).rotation;
            let angle = rotation_angle(&(qa.inverse() * qb)).to_degrees();
            sum_sq += angle * angle;
            max = max_or_nan(max, angle);
            n += 1;
        }
    }
    Ok(RotationGap {
        rms_deg: (sum_sq / n.max(1) as f64).sqrt(),
        max_deg: max,
    })
}

/// One row of the size/fidelity table.
#[derive(Clone, Debug, Serialize)]
pub struct FidelityRow {
    pub representation: String,
    /// Payload bytes (the base64url text after `#f=`).
    pub payload_bytes: usize,
    /// Per test clip: its name and the gap to the full-precision output.
    pub gaps: Vec<(String, RotationGap)>,
}

impl FidelityRow {
    pub fn worst_rms_deg(&self) -> f64 {
        self.gaps
            .iter()
            .fold(0.0, |a, (_, g)| max_or_nan(a, g.rms_deg))
    }

    /// Mean over the test clips of each clip's RMS gap.
    pub fn mean_rms_deg(&self) -> f64 {
        let sum: f64 = self.gaps.iter().map(|(_, g)| g.rms_deg).sum();
        sum / self.gaps.len().max(1) as f64
    }

    /// Whether every clip stays within `max_rms_deg`.
    pub fn within(&self, max_rms_deg: f64) -> bool {
        self.gaps.iter().all(|(_, g)| g.rms_deg <= max_rms_deg)
    }
}

/// Encodes `filter` with `options`, decodes it, applies both to every clip
/// (α = the filter's default, timing kept) and measures the gaps.
pub fn measure(
    representation: &str,
    filter: &StyleFilter,
    options: &CompactOptions,
    clips: &[Clip],
) -> Result<FidelityRow, Error> {
    let payload = encode_filter(filter, options).map_err(codec_param)?;
    let decoded = super::decode_filter(&payload).map_err(codec_param)?;
    let gaps = gaps_between(filter, &decoded, clips)?;
    Ok(FidelityRow {
        representation: representation.to_string(),
        payload_bytes: payload.len(),
        gaps,
    })
}

/// Gaps between two filters' outputs on every clip (α = `a`'s default,
/// timing kept).
fn gaps_between(
    a: &StyleFilter,
    b: &StyleFilter,
    clips: &[Clip],
) -> Result<Vec<(String, RotationGap)>, Error> {
    let (pa, pb) = (FilterPredictor::new(a)?, FilterPredictor::new(b)?);
    let apply = ApplyOptions {
        alpha: a.default_alpha,
        speed: SpeedMode::Keep,
        ..Default::default()
    };
    clips
        .iter()
        .map(|clip| {
            let (x, y) = (pa.apply(clip, &apply)?, pb.apply(clip, &apply)?);
            Ok((clip.name.clone(), rotation_gap(&x, &y)?))
        })
        .collect()
}

/// `filter` with every training pose of every GP part moved by `±eps_rad`
/// (a fixed pseudo-random sign pattern, so the result is reproducible),
/// the weights re-solved from the same targets and hyperparameters.
pub fn perturbed_training_poses(filter: &StyleFilter, eps_rad: f64) -> Result<StyleFilter, Error> {
    let mut out = filter.clone();
    let mut rng = crate::motion::rng::SplitMix64::new(0x9e37_79b9_7f4a_7c15);
    for part in &mut out.model.parts {
        let gp = &part.gp;
        let x = gp.x_train().map(|v| {
            // A seeded sign per value, the same on every platform.
            let sign = if rng.next_u64() & 1 == 0 { 1.0 } else { -1.0 };
            v + sign * eps_rad
        });
        part.gp = crate::gp::MultiGpModel::new(
            x,
            gp.t_train().clone(),
            gp.coupling(),
            gp.params().to_vec(),
            gp.prior().clone(),
        )?;
    }
    Ok(out)
}

/// How far `filter`'s own output moves when its training poses move by
/// `±eps_rad` ([`perturbed_training_poses`]): a lower bound on what any
/// lossy training table costs. `payload_bytes` is 0 (nothing is encoded).
pub fn conditioning(
    filter: &StyleFilter,
    eps_rad: f64,
    clips: &[Clip],
) -> Result<FidelityRow, Error> {
    let moved = perturbed_training_poses(filter, eps_rad)?;
    Ok(FidelityRow {
        representation: format!("poses ±{eps_rad:e} rad"),
        payload_bytes: 0,
        gaps: gaps_between(filter, &moved, clips)?,
    })
}

/// One filter's rows of the per-attribute table.
#[derive(Clone, Debug, Serialize)]
pub struct AttributeSummary {
    pub attribute: String,
    pub preset: String,
    /// Every [`candidate_options`] form, coarse to fine.
    pub forms: Vec<FidelityRow>,
    /// [`conditioning`] at 1e-6 and 1e-4 rad.
    pub conditioning: Vec<FidelityRow>,
}

impl AttributeSummary {
    /// Measures every candidate form and the filter's conditioning.
    pub fn measure(filter: &StyleFilter, clips: &[Clip]) -> Result<AttributeSummary, Error> {
        Self::measure_forms(filter, clips, &candidate_options())
    }

    /// Measures the given forms (label, options) and the conditioning.
    pub fn measure_forms(
        filter: &StyleFilter,
        clips: &[Clip],
        forms: &[(String, CompactOptions)],
    ) -> Result<AttributeSummary, Error> {
        let forms = forms
            .iter()
            .map(|(label, options)| measure(label, filter, options, clips))
            .collect::<Result<Vec<_>, Error>>()?;
        let conditioning = [1e-6, 1e-4]
            .iter()
            .map(|&eps| conditioning(filter, eps, clips))
            .collect::<Result<Vec<_>, Error>>()?;
        Ok(AttributeSummary {
            attribute: filter.attribute.clone(),
            preset: filter.provenance.preset.clone(),
            forms,
            conditioning,
        })
    }

    /// The smallest form whose link (`origin_bytes` + `#f=` + payload)
    /// fits a QR code, and the smallest within `max_rms_deg` everywhere.
    pub fn best(
        &self,
        origin_bytes: usize,
        max_rms_deg: f64,
    ) -> (Option<&FidelityRow>, Option<&FidelityRow>) {
        let smallest = |keep: &dyn Fn(&FidelityRow) -> bool| {
            self.forms
                .iter()
                .filter(|r| keep(r))
                .min_by_key(|r| r.payload_bytes)
        };
        (
            smallest(&|r| origin_bytes + 3 + r.payload_bytes <= super::QR_MAX_BYTES),
            smallest(&|r| r.within(max_rms_deg)),
        )
    }
}

/// The size/fidelity table per attribute: link bytes, QR fit, worst and
/// mean RMS over the test clips for every form, then the filter's own
/// conditioning rows.
pub fn format_summary(origin_bytes: usize, summaries: &[AttributeSummary]) -> String {
    let mut s = format!(
        "link = {origin_bytes}-byte origin + \"#f=\" + payload; RMS: decoded vs full-precision output, per test clip\n{:<14} {:<8} {:<26} {:>6} {:>4} {:>9} {:>9}\n",
        "attribute", "preset", "form", "link", "QR", "worst RMS", "mean RMS"
    );
    for a in summaries {
        let rows = a.forms.iter().chain(&a.conditioning);
        for r in rows {
            let (link, fits) = if r.payload_bytes == 0 {
                ("-".to_string(), "-")
            } else {
                let link = origin_bytes + 3 + r.payload_bytes;
                (
                    link.to_string(),
                    if link <= super::QR_MAX_BYTES {
                        "yes"
                    } else {
                        "no"
                    },
                )
            };
            s.push_str(&format!(
                "{:<14} {:<8} {:<26} {:>6} {:>4} {:>9.3} {:>9.3}\n",
                a.attribute,
                a.preset,
                r.representation,
                link,
                fits,
                r.worst_rms_deg(),
                r.mean_rms_deg()
            ));
        }
    }
    s
}

fn codec_param(e: CodecError) -> Error {
    Error::Param {
        name: "share link",
        reason: format!("{} ({})", e, e.code()),
    }
}

/// The representations the table compares, coarse to fine: truncated DCT
/// series of the training table (format 1), every coefficient on an
/// absolute grid (format 2, the QR form among them), every coefficient at
/// 12 and 16 bits, and raw f64.
pub fn candidate_options() -> Vec<(String, CompactOptions)> {
    let base = CompactOptions::default();
    let mut out = Vec::new();
    for (k, bits) in [(6, 6), (12, 8), (16, 10)] {
        out.push((
            format!("dct{k} {bits}b, params {}b", base.param_bits),
            CompactOptions {
                pose_coefficients: k,
                pose_bits: bits,
                delta_coefficients: k,
                delta_bits: bits,
                ..base
            },
        ));
    }
    out.push((
        "all coefficients 12b".into(),
        CompactOptions {
            pose_coefficients: usize::MAX,
            pose_bits: 12,
            delta_coefficients: usize::MAX,
            delta_bits: 12,
            param_bits: 12,
            ..base
        },
    ));
    out.push(("v2 qr (0.01/0.03 rad grid)".into(), CompactOptions::qr()));
    out.push((
        "v2 0.005/0.01 rad grid".into(),
        CompactOptions {
            param_bits: 10,
            steps: Some(super::TableSteps {
                pose_step_rad: 0.005,
                delta_step_rad: 0.01,
                correct_targets: false,
            }),
            ..base
        },
    ));
    out.push(("all coefficients 16b".into(), CompactOptions::fine()));
    out.push(("exact f64".into(), CompactOptions::exact()));
    out
}

/// Text table: one line per representation and test clip.
pub fn format_table(filter_name: &str, origin_bytes: usize, rows: &[FidelityRow]) -> String {
    let mut s = format!(
        "filter {filter_name}: link = {origin_bytes}-byte origin + \"#f=\" + payload\n{:<26} {:>8} {:>6} {:>4}  {:>8} {:>8}  clip\n",
        "representation", "payload", "link", "QR", "RMS deg", "max deg"
    );
    for row in rows {
        let link = origin_bytes + 3 + row.payload_bytes;
        let fits = if link <= super::QR_MAX_BYTES {
            "yes"
        } else {
            "no"
        };
        for (clip, g) in &row.gaps {
            s.push_str(&format!(
                "{:<26} {:>8} {:>6} {:>4}  {:>8.4} {:>8.4}  {clip}\n",
                row.representation, row.payload_bytes, link, fits, g.rms_deg, g.max_deg
            ));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::demo::{demo_clip, demo_walk_filter, DemoContent, DemoStyle};
    use crate::filter::{LearnParams, Preset};

    fn demo_filter() -> StyleFilter {
        demo_walk_filter("old", LearnParams::preset(Preset::Unified))
    }

    #[test]
    fn a_nan_channel_is_a_nan_gap_not_a_zero_one() {
        let a = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 1);
        let mut b = a.clone();
        assert!(rotation_gap(&a, &b).unwrap().max_deg < 1e-9);
        let j = b
            .skeleton
            .joints
            .iter()
            .rposition(|j| j.channels.iter().any(|c| c.is_rotation()))
            .unwrap();
        let channel = b.skeleton.joints[j].first_channel + b.skeleton.joints[j].channels.len() - 1;
        b.frame_mut(3)[channel] = f64::NAN;
        let gap = rotation_gap(&a, &b).unwrap();
        assert!(gap.max_deg.is_nan() && gap.rms_deg.is_nan(), "{gap:?}");
        let fine = rotation_gap(&a, &a).unwrap();
        let row = |gaps: Vec<RotationGap>| FidelityRow {
            representation: "test".into(),
            payload_bytes: 0,
            gaps: gaps.into_iter().map(|g| ("clip".to_string(), g)).collect(),
        };
        assert!(row(vec![fine, gap]).worst_rms_deg().is_nan());
        assert!(row(vec![gap, fine]).worst_rms_deg().is_nan());
        assert!(row(vec![fine, fine]).worst_rms_deg() < 1e-9);
    }

    #[test]
    fn perturbation_moves_every_training_pose_by_eps_both_ways_and_keeps_the_rest() {
        let filter = demo_filter();
        let eps = 1e-3;
        let moved = perturbed_training_poses(&filter, eps).unwrap();
        let (mut up, mut down) = (0, 0);
        for (a, b) in filter.model.parts.iter().zip(&moved.model.parts) {
            assert_eq!(a.gp.t_train(), b.gp.t_train());
            assert_eq!(a.gp.params(), b.gp.params());
            for (x, y) in a.gp.x_train().iter().zip(b.gp.x_train().iter()) {
                let d = y - x;
                assert!((d.abs() - eps).abs() < 1e-12, "moved by {d}");
                if d > 0.0 {
                    up += 1;
                } else {
                    down += 1;
                }
            }
        }
        // A sign pattern, not a shift: both signs in fair shares.
        let n = (up + down) as f64;
        assert!(
            up as f64 > 0.4 * n && down as f64 > 0.4 * n,
            "{up} up, {down} down"
        );
        assert_eq!(
            perturbed_training_poses(&filter, eps).unwrap().model.parts[0]
                .gp
                .x_train(),
            moved.model.parts[0].gp.x_train(),
            "the pattern is deterministic"
        );
    }

    #[test]
    fn a_floored_filter_has_a_qr_link_within_half_a_degree_and_an_unfloored_one_none() {
        let filter = demo_filter();
        let clips = [demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2)];
        let link = crate::codec::filter_qr_link("https://example.org/sf/", &filter)
            .unwrap()
            .expect("the unified preset's demo filter has a QR link");
        assert!(link.fits_qr && link.bytes <= crate::codec::QR_MAX_BYTES);
        let payload = link.link.split("#f=").nth(1).unwrap();
        let decoded = crate::codec::decode_filter(payload).unwrap();
        for (clip, gap) in gaps_between(&filter, &decoded, &clips).unwrap() {
            assert!(gap.rms_deg <= 0.5, "{clip}: {gap:?}");
        }
        let row = measure("qr", &filter, &CompactOptions::qr(), &clips).unwrap();
        assert_eq!(
            row.payload_bytes,
            payload.len(),
            "filter_qr_link is the qr form"
        );

        let mut params = LearnParams::preset(Preset::Unified);
        params.noise_floor = None;
        let unfloored = demo_walk_filter("old", params);
        let none = crate::codec::filter_qr_link("https://example.org/sf/", &unfloored).unwrap();
        assert_eq!(none, None, "no floor, no faithful QR form");
    }

    #[test]
    fn conditioning_is_zero_without_perturbation_and_grows_with_it() {
        let filter = demo_filter();
        let clips = [demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2)];
        let none = conditioning(&filter, 0.0, &clips).unwrap();
        assert!(none.worst_rms_deg() <= 1e-12, "{:?}", none.gaps);
        let small = conditioning(&filter, 1e-6, &clips).unwrap();
        let large = conditioning(&filter, 1e-2, &clips).unwrap();
        assert!(
            large.worst_rms_deg() > small.worst_rms_deg(),
            "{small:?} {large:?}"
        );
        assert_eq!(large.payload_bytes, 0);
        assert!((large.mean_rms_deg() - large.gaps[0].1.rms_deg).abs() < 1e-15);
    }
}
