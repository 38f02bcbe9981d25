//! How close a decoded filter's output is to the original's: per joint,
//! the geodesic angle between the two outputs' local rotations, RMS over
//! joints and frames (and the largest), in degrees. The size/fidelity
//! table (`share table`, `tests/codec_fidelity.rs`) is built from it.

use super::{encode_filter, CodecError, CompactOptions};
use crate::filter::{ApplyOptions, FilterPredictor, SpeedMode, StyleFilter};
use crate::kinematics::local_transform;
use crate::motion::Clip;
use crate::rotation::rotation_angle;
use crate::Error;
use serde::Serialize;

/// Rotation difference between two clips of one skeleton.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RotationGap {
    pub rms_deg: f64,
    pub max_deg: f64,
}

/// Per-joint local rotation gap of `a` and `b` (same skeleton, same
/// frame count), over every joint with rotation channels.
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
            max = max.max(angle);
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
        self.gaps.iter().fold(0.0, |a, (_, g)| a.max(g.rms_deg))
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
    let original = FilterPredictor::new(filter)?;
    let shared = FilterPredictor::new(&decoded)?;
    let apply = ApplyOptions {
        alpha: filter.default_alpha,
        speed: SpeedMode::Keep,
    };
    let gaps = clips
        .iter()
        .map(|clip| {
            let a = original.apply(clip, &apply)?;
            let b = shared.apply(clip, &apply)?;
            Ok((clip.name.clone(), rotation_gap(&a, &b)?))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    Ok(FidelityRow {
        representation: representation.to_string(),
        payload_bytes: payload.len(),
        gaps,
    })
}

fn codec_param(e: CodecError) -> Error {
    Error::Param {
        name: "share link",
        reason: format!("{} ({})", e, e.code()),
    }
}

/// The representations the table compares, coarse to fine: truncated DCT
/// series of the training table (the QR-sized ones), every coefficient at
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
