//! The transferable part of a style (the `carry` preset): what a style
//! does to each joint that does not depend on the input looking like the
//! training motion.
//!
//! - **Posture**: per joint, the change of mean rotation in the joint's own
//!   frame, `Δ = M_B⁻¹ M_A` (`M_B`, `M_A` the neutral and styled clips'
//!   mean local rotations, per content, then averaged over contents). It is
//!   applied by right-multiplying the INPUT clip's own mean rotation,
//!   `M_in → M_in Δ`, so a run whose knees sit far from a walk's still gets
//!   "the knee bends Δ more", not "the knee goes to the walk's bend".
//! - **Dynamics**: per joint, the amplitude gain `g = sqrt(v_A / v_B)` of
//!   the motion about each clip's own mean (`v` the summed variance of the
//!   joint's three chart coordinates), applied to the input's deviations
//!   from its own mean, `q − m_in → g (q − m_in)`.
//!
//! Both are estimates from a handful of clips, so each is shrunk toward
//! "no change" by its own sampling uncertainty (the positive-part rule
//! `max(0, 1 − s² / |x|²)`, `s²` the variance of the estimate `x`, `|x|²`
//! its square, i.e. keep the share of the estimate's power that exceeds its
//! noise). `s²` comes from the data, never a constant: with several
//! contents, the spread of the per-content estimates (the uncertainty of
//! carrying a style to another content); with one content, the spread
//! between its takes; with one take per role, nothing to measure, no
//! shrinking.
//!
//! Poses here are the filter's relative chart (`reference`): `q =
//! log(R_ref⁻¹ R)`. The deltas this writes go into the same additive form
//! as every filter's, `q_out = q_in + α δ`, so the α slider and the share
//! link paths need nothing new: `δ` for the posture is `log(e^m Δ) − m`
//! (exact at α = 1 for the mean pose, α-linear in the chart around it).

use crate::motion::math::Libm;
use crate::motion::rotation::{exp_to_quaternion, log_from_quaternion, unwrap_near};
use nalgebra::{DMatrix, Quaternion, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Variance floor, rad², added to every joint's motion variance before a
/// ratio is taken: about (0.1°)², the angular noise of optical capture, so
/// a joint that does not move in one role gives a finite, noise-level gain
/// rather than a division by zero.
const MOTION_VARIANCE_FLOOR: f64 = 3e-6;

/// The posture and amplitude change per pose slot (3 dims each).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct CarryModel {
    /// Per slot, `log Δ` with `Δ = M_B⁻¹ M_A` (right-multiplied).
    pub posture: Vec<[f64; 3]>,
    /// Per slot, the amplitude gain about the clip's own mean (1: none).
    pub gain: Vec<f64>,
    /// With several training contents: each content's own posture change
    /// as a GP over the input's mean pose whose prior mean is `posture`
    /// (see [`ContentAnchor`]); empty with one content.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contents: Vec<ContentAnchor>,
    /// The GP's kernel width over mean poses (chart units, the median
    /// distance between the training contents' neutral mean poses).
    #[serde(default)]
    pub length_scale: f64,
}

/// One training content for the posture GP: the input's posture change
/// is `posture + Σ_g k_g weights_g` with `k_g = exp(−|m_in − signature_g|²
/// / 2ℓ²)`, so an input like a training content gets (nearly) that
/// content's own change, and one unlike all of them falls back smoothly to
/// the shrunk pooled change (`k → 0`: the GP's predictive mean reverting to
/// its prior mean as its variance grows).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ContentAnchor {
    /// The content's neutral mean pose (chart, `3·slots` values).
    pub signature: Vec<f64>,
    /// Per slot, `σ_s² [(σ_s² E + N_s)⁻¹ (P_s − p̄_s)]_g`.
    pub weights: Vec<[f64; 3]>,
}

/// One clip's statistics per slot: mean chart vector and log variance.
struct ClipStats {
    mean: Vec<Vector3<f64>>,
    log_var: Vec<f64>,
    /// Mean squared distance of the frames from the clip's mean pose.
    spread2: f64,
}

fn clip_stats(m: &DMatrix<f64>) -> ClipStats {
    let slots = m.ncols() / 3;
    let frames = m.nrows().max(1) as f64;
    let mut mean = vec![Vector3::zeros(); slots];
    let mut log_var = vec![0.0; slots];
    let mut spread2 = 0.0;
    for s in 0..slots {
        let mut sum = Vector3::zeros();
        for t in 0..m.nrows() {
            sum += Vector3::new(m[(t, 3 * s)], m[(t, 3 * s + 1)], m[(t, 3 * s + 2)]);
        }
        let mu = sum / frames;
        let mut var = 0.0;
        for t in 0..m.nrows() {
            let v = Vector3::new(m[(t, 3 * s)], m[(t, 3 * s + 1)], m[(t, 3 * s + 2)]);
            var += (v - mu).norm_squared();
        }
        mean[s] = mu;
        spread2 += var / frames;
        log_var[s] = (var / frames + MOTION_VARIANCE_FLOOR).ln_libm();
    }
    ClipStats {
        mean,
        log_var,
        spread2,
    }
}

/// Chordal mean of rotations given as chart vectors.
fn mean_rotation(vectors: &[Vector3<f64>]) -> UnitQuaternion<f64> {
    let mut sum = Quaternion::new(0.0, 0.0, 0.0, 0.0);
    let mut anchor: Option<Quaternion<f64>> = None;
    for v in vectors {
        let q = exp_to_quaternion(v).into_inner();
        let a = *anchor.get_or_insert(q);
        sum += if q.dot(&a) < 0.0 { -q } else { q };
    }
    if sum.norm() > 1e-12 {
        UnitQuaternion::new_normalize(sum)
    } else {
        UnitQuaternion::identity()
    }
}

fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len().max(1) as f64
}

/// Unbiased sample variance (0 for fewer than two values).
fn sample_var(values: &[f64]) -> f64 {
    if values.len() < 2 {
        return 0.0;
    }
    let m = mean(values);
    values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (values.len() - 1) as f64
}

/// `max(0, 1 − s² / |x|²)`: the positive-part shrink of an estimate whose
/// squared size is `power` and whose sampling variance (summed over its
/// components) is `noise`.
fn shrink_factor(power: f64, noise: f64) -> f64 {
    if power <= 0.0 || !power.is_finite() || !noise.is_finite() {
        return if noise > 0.0 { 0.0 } else { 1.0 };
    }
    (1.0 - noise / power).max(0.0)
}

/// One content's estimates per slot, and their within-content noise.
struct ContentEstimate {
    /// The neutral clips' mean pose, all slots.
    signature: Vec<f64>,
    posture: Vec<Vector3<f64>>,
    posture_noise: Vec<f64>,
    log_gain2: Vec<f64>,
    log_gain2_noise: Vec<f64>,
    /// Whether the noise could be measured (two takes of each role).
    measured: bool,
    /// Takes of each role (neutral, styled).
    takes: (usize, usize),
    /// The neutral clips' mean squared distance of a frame from its
    /// clip's mean pose: the squared radius of the content's pose cloud.
    spread2: f64,
}

fn content_estimate(motions: &[DMatrix<f64>], labels: &[usize]) -> ContentEstimate {
    let slots = motions.first().map_or(0, |m| m.ncols() / 3);
    let stats: Vec<ClipStats> = motions.iter().map(clip_stats).collect();
    let role = |styled: bool| -> Vec<&ClipStats> {
        stats
            .iter()
            .zip(labels)
            .filter(|(_, &l)| (l != 0) == styled)
            .map(|(s, _)| s)
            .collect()
    };
    let (b, a) = (role(false), role(true));
    let measured = b.len() >= 2 && a.len() >= 2;
    let mut signature = vec![0.0; 3 * slots];
    for c in &b {
        for (s, m) in c.mean.iter().enumerate() {
            for d in 0..3 {
                signature[3 * s + d] += m[d] / b.len() as f64;
            }
        }
    }
    let mut e = ContentEstimate {
        signature,
        posture: Vec::with_capacity(slots),
        posture_noise: Vec::with_capacity(slots),
        log_gain2: Vec::with_capacity(slots),
        log_gain2_noise: Vec::with_capacity(slots),
        measured,
        takes: (b.len(), a.len()),
        spread2: b.iter().map(|c| c.spread2).sum::<f64>() / b.len().max(1) as f64,
    };
    for s in 0..slots {
        let means = |clips: &[&ClipStats]| -> Vec<Vector3<f64>> {
            clips.iter().map(|c| c.mean[s]).collect()
        };
        let (mb, ma) = (means(&b), means(&a));
        let delta = mean_rotation(&mb).inverse() * mean_rotation(&ma);
        e.posture.push(log_from_quaternion(&delta));
        // The variance of a role's mean posture: its takes' spread / n.
        let spread = |ms: &[Vector3<f64>]| -> f64 {
            (0..3)
                .map(|d| sample_var(&ms.iter().map(|v| v[d]).collect::<Vec<_>>()))
                .sum::<f64>()
                / ms.len().max(1) as f64
        };
        e.posture_noise.push(spread(&mb) + spread(&ma));
        let lv =
            |clips: &[&ClipStats]| -> Vec<f64> { clips.iter().map(|c| c.log_var[s]).collect() };
        let (lb, la) = (lv(&b), lv(&a));
        e.log_gain2.push(mean(&la) - mean(&lb));
        e.log_gain2_noise.push(
            sample_var(&la) / la.len().max(1) as f64 + sample_var(&lb) / lb.len().max(1) as f64,
        );
    }
    e
}

impl CarryModel {
    /// Learns the model from contents given as (motions in the relative
    /// chart, labels: 0 neutral, other styled). Every content must have
    /// both roles. Without `amplitude` every gain is 1 (posture only).
    pub fn learn<'a>(
        contents: impl IntoIterator<Item = (&'a [DMatrix<f64>], &'a [usize])>,
        amplitude: bool,
    ) -> CarryModel {
        let estimates: Vec<ContentEstimate> = contents
            .into_iter()
            .map(|(m, l)| content_estimate(m, l))
            .collect();
        let slots = estimates.first().map_or(0, |e| e.posture.len());
        let n = estimates.len();
        let mut model = CarryModel {
            posture: Vec::with_capacity(slots),
            gain: Vec::with_capacity(slots),
            contents: Vec::new(),
            length_scale: 0.0,
        };
        for s in 0..slots {
            let postures: Vec<Vector3<f64>> = estimates.iter().map(|e| e.posture[s]).collect();
            let p = postures.iter().sum::<Vector3<f64>>() / n.max(1) as f64;
            let lg: Vec<f64> = estimates.iter().map(|e| e.log_gain2[s]).collect();
            let l = mean(&lg);
            // The noise of the averages: the spread across contents when
            // there are several (it holds the take noise and how much the
            // style differs between contents); else the take spread.
            let (p_noise, l_noise) = if n >= 2 {
                let p_noise = (0..3)
                    .map(|d| sample_var(&postures.iter().map(|v| v[d]).collect::<Vec<_>>()))
                    .sum::<f64>()
                    / n as f64;
                (p_noise, sample_var(&lg) / n as f64)
            } else if estimates.iter().all(|e| e.measured) && n == 1 {
                (
                    estimates[0].posture_noise[s],
                    estimates[0].log_gain2_noise[s],
                )
            } else {
                (0.0, 0.0)
            };
            let p = p * shrink_factor(p.norm_squared(), p_noise);
            let l = if amplitude {
                l * shrink_factor(l * l, l_noise)
            } else {
                0.0
            };
            model.posture.push([p.x, p.y, p.z]);
            // Within a tenfold change either way (what a share link holds).
            model.gain.push((0.5 * l).exp_libm().clamp(0.1, 10.0));
        }
        if n >= 2 {
            model.fit_content_gp(&estimates);
        } else if let Some(e) = estimates.first() {
            model.gate_single_content(e);
        }
        model
    }

    /// The posture GP over contents ([`ContentAnchor`]), per slot: prior
    /// mean the pooled change, prior variance `σ_s²` the spread of the
    /// contents' changes, noise `N_s` each content's take noise where it
    /// has two takes of each role, kernel width the median distance
    /// between the contents' neutral mean poses (the usual median rule).
    fn fit_content_gp(&mut self, estimates: &[ContentEstimate]) {
        let n = estimates.len();
        let mut distances = Vec::new();
        let mut d2 = DMatrix::zeros(n, n);
        for g in 0..n {
            for h in 0..g {
                let v = squared_distance(&estimates[g].signature, &estimates[h].signature);
                d2[(g, h)] = v;
                d2[(h, g)] = v;
                distances.push(v.sqrt());
            }
        }
        distances.sort_by(f64::total_cmp);
        let ell = distances[distances.len() / 2];
        if !(ell.is_finite() && ell > 0.0) {
            return;
        }
        let kernel = d2.map(|v: f64| (-v / (2.0 * ell * ell)).exp_libm());
        // The take noise is the capture's, not the content's: per slot, one
        // take's variance of a mean posture, pooled over the contents that
        // have two takes of each role; a content's noise is then that over
        // its own takes (`1/n_B + 1/n_A`), measured or not.
        let inverse_takes = |e: &ContentEstimate| 1.0 / e.takes.0 as f64 + 1.0 / e.takes.1 as f64;
        let measured: Vec<&ContentEstimate> = estimates.iter().filter(|e| e.measured).collect();
        let take_var: Vec<f64> = (0..self.slots())
            .map(|s| {
                measured
                    .iter()
                    .map(|e| e.posture_noise[s] / inverse_takes(e))
                    .sum::<f64>()
                    / measured.len().max(1) as f64
            })
            .collect();
        let mut anchors: Vec<ContentAnchor> = estimates
            .iter()
            .map(|e| ContentAnchor {
                signature: e.signature.clone(),
                weights: Vec::with_capacity(self.slots()),
            })
            .collect();
        for (s, take_var) in take_var.iter().enumerate() {
            let prior = Vector3::from(self.posture[s]);
            let var = (0..3)
                .map(|d| {
                    sample_var(
                        &estimates
                            .iter()
                            .map(|e| e.posture[s][d])
                            .collect::<Vec<_>>(),
                    )
                })
                .sum::<f64>()
                / 3.0;
            let mut k = &kernel * var;
            for (g, e) in estimates.iter().enumerate() {
                let noise = take_var * inverse_takes(e) / 3.0;
                // A relative jitter keeps equal signatures solvable.
                k[(g, g)] += noise + 1e-9 * var.max(1e-12);
            }
            let residual = DMatrix::from_fn(n, 3, |g, d| estimates[g].posture[s][d] - prior[d]);
            let beta = k
                .cholesky()
                .map(|c| c.solve(&residual) * var)
                .unwrap_or_else(|| DMatrix::zeros(n, 3));
            for (g, a) in anchors.iter_mut().enumerate() {
                a.weights.push([beta[(g, 0)], beta[(g, 1)], beta[(g, 2)]]);
            }
        }
        self.contents = anchors;
        self.length_scale = ell;
    }

    /// One content: nothing says how its change carries to others, so the
    /// prior is "no change" and the content's (shrunk) change is its one
    /// observation: `k · posture`, `k = exp(−d² / 2ℓ²)` with `d` the input
    /// mean pose's distance from the content's neutral mean pose and `ℓ`
    /// the radius of the content's own pose cloud (its frames' RMS distance
    /// from their clip's mean). Inputs whose mean pose lies within the
    /// training motion's range get the change; ones beyond it, less.
    fn gate_single_content(&mut self, e: &ContentEstimate) {
        let ell = e.spread2.sqrt();
        if !(ell.is_finite() && ell > 0.0) {
            return;
        }
        self.contents = vec![ContentAnchor {
            signature: e.signature.clone(),
            weights: std::mem::take(&mut self.posture),
        }];
        self.posture = vec![[0.0; 3]; self.contents[0].weights.len()];
        self.length_scale = ell;
    }

    /// The posture change for an input whose mean pose is `mean` (chart,
    /// all slots): the pooled change plus the content GP's term.
    fn posture_for(&self, mean: &[f64]) -> Vec<Vector3<f64>> {
        let mut p: Vec<Vector3<f64>> = self.posture.iter().map(|v| Vector3::from(*v)).collect();
        if self.contents.is_empty() || self.length_scale.is_nan() || self.length_scale <= 0.0 {
            return p;
        }
        let ell2 = self.length_scale * self.length_scale;
        for a in &self.contents {
            let k = (-squared_distance(mean, &a.signature) / (2.0 * ell2)).exp_libm();
            for (ps, w) in p.iter_mut().zip(&a.weights) {
                *ps += Vector3::from(*w) * k;
            }
        }
        p
    }

    pub fn slots(&self) -> usize {
        self.posture.len()
    }

    /// Adds this model's deltas for one clip (`rows × 3·slots`, row-major,
    /// relative chart) to `out` (same shape).
    pub fn add_deltas(&self, q: &[f64], out: &mut [f64]) {
        let dim = 3 * self.slots();
        if dim == 0 || q.len() < dim {
            return;
        }
        let rows = q.len() / dim;
        let mut mean = vec![0.0; dim];
        for row in q.chunks_exact(dim) {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v / rows as f64;
            }
        }
        let postures = self.posture_for(&mean);
        for (s, (p, &g)) in postures.iter().zip(&self.gain).enumerate() {
            let m = Vector3::new(mean[3 * s], mean[3 * s + 1], mean[3 * s + 2]);
            let target = exp_to_quaternion(&m) * exp_to_quaternion(p);
            let posture = unwrap_near(&m, &log_from_quaternion(&target)) - m;
            for (row, o) in q.chunks_exact(dim).zip(out.chunks_exact_mut(dim)) {
                for d in 0..3 {
                    let i = 3 * s + d;
                    o[i] += posture[d] + (g - 1.0) * (row[i] - m[d]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clip of `slots` joints swinging about `base` with amplitude `amp`.
    fn clip(frames: usize, base: [f64; 3], amp: f64, phase: f64) -> DMatrix<f64> {
        DMatrix::from_fn(frames, 3, |t, d| {
            base[d] + amp * (0.2 * t as f64 + phase + d as f64).sin_libm()
        })
    }

    #[test]
    fn every_preset_is_found_by_its_name_and_carry_is_the_default() {
        use crate::filter::Preset;
        for p in Preset::ALL {
            assert_eq!(Preset::from_name(p.name()), Some(p));
            let json = serde_json::to_string(&p).unwrap();
            assert_eq!(json, format!("\"{}\"", p.name()));
        }
        assert_eq!(Preset::DEFAULT, Preset::Carry);
        assert_eq!(Preset::ALL[0], Preset::DEFAULT);
        assert_eq!(Preset::from_name("carry"), Some(Preset::Carry));
    }

    #[test]
    fn recovers_a_posture_change_and_an_amplitude_gain() {
        let b = [clip(200, [0.0; 3], 0.2, 0.0), clip(200, [0.0; 3], 0.2, 1.0)];
        let a = [
            clip(200, [0.3, 0.0, 0.0], 0.1, 0.5),
            clip(200, [0.3, 0.0, 0.0], 0.1, 2.0),
        ];
        let motions = [b[0].clone(), b[1].clone(), a[0].clone(), a[1].clone()];
        let labels = [0, 0, 1, 1];
        let model = CarryModel::learn([(&motions[..], &labels[..])], true);
        assert!((model.gain[0] - 0.5).abs() < 0.02, "{:?}", model.gain);
        // One content: the change sits in its gate, whole at its own pose.
        let at_home = model.posture_for(&model.contents[0].signature);
        assert!((at_home[0].x - 0.3).abs() < 0.02, "{at_home:?}");
        // Far beyond the content's own range of poses it fades out.
        let far: Vec<f64> = model.contents[0]
            .signature
            .iter()
            .map(|v| v + 1.0)
            .collect();
        assert!(model.posture_for(&far)[0].norm() < 0.01);
        // Applied to the neutral clip it gives the styled clip's mean and
        // amplitude.
        let q: Vec<f64> = b[0].transpose().as_slice().to_vec();
        let mut out = vec![0.0; q.len()];
        model.add_deltas(&q, &mut out);
        let filtered: Vec<f64> = q.iter().zip(&out).map(|(q, d)| q + d).collect();
        let f = DMatrix::from_row_slice(200, 3, &filtered);
        let s = clip_stats(&f);
        let t = clip_stats(&a[0]);
        assert!((s.mean[0] - t.mean[0]).norm() < 0.02);
        assert!((s.log_var[0] - t.log_var[0]).abs() < 0.05);
    }

    #[test]
    fn estimates_smaller_than_their_take_noise_are_dropped() {
        // Two takes per role whose means differ by more than the roles do.
        let motions = [
            clip(100, [0.0; 3], 0.2, 0.0),
            clip(100, [0.2, 0.0, 0.0], 0.3, 0.0),
            clip(100, [0.02, 0.0, 0.0], 0.2, 0.0),
            clip(100, [0.2, 0.0, 0.0], 0.3, 0.0),
        ];
        let model = CarryModel::learn([(&motions[..], &[0, 0, 1, 1][..])], true);
        assert_eq!(model.contents[0].weights[0], [0.0; 3]);
        assert_eq!(model.gain[0], 1.0);
    }
}
