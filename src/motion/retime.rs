//! Retiming: resample a clip to another frame rate or play it faster or
//! slower, e.g. the 120 fps dialect files down to the paper's 30 fps.
//!
//! Each output frame is the input at a (fractional) time: joint rotations
//! are interpolated by slerp along the shorter arc between the rotations the
//! neighbouring frames' channels encode, then written back in the joint's own
//! Euler order (principal branch); position channels are linear. A sample
//! that lands on an input frame (within 1e-9 of a frame) copies it exactly.
//!
//! Frame count: output frames sit at input times `k * step` for
//! `k = 0, 1, ...` while `k * step <= last input time` (1e-9 frames of slack),
//! so the count is `floor((n - 1) / step + 1e-9) + 1`: the output never runs
//! past the input's last frame and always starts at its first.

use crate::motion::kinematics::local_transform;
use crate::motion::math::Libm;
use crate::motion::rotation::euler_from_quaternion;
use crate::motion::Clip;
use nalgebra::{Quaternion, UnitQuaternion};

/// A rate or factor the retimer cannot use; its code is the crate's
/// `param.invalid`, as for every bad parameter.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("invalid parameter {name}: {reason}")]
pub struct RetimeError {
    pub name: &'static str,
    pub reason: String,
}

impl RetimeError {
    pub fn code(&self) -> &'static str {
        "param.invalid"
    }
}

type Result<T> = std::result::Result<T, RetimeError>;

/// Largest output the retimer builds; a bad fps or factor must not ask for
/// gigabytes.
pub const MAX_OUTPUT_FRAMES: usize = 1_000_000;

/// Resamples to `fps` frames per second; the motion keeps its speed.
pub fn resample_to_fps(clip: &Clip, fps: f64) -> Result<Clip> {
    check_positive("fps", fps)?;
    check_positive("frame_time_secs", clip.frame_time_secs)?;
    let step_in_frames = clip.fps() / fps;
    resample(clip, step_in_frames, 1.0 / fps)
}

/// Plays the motion `factor` times as fast (2 = twice as fast, half the
/// frames) at the clip's own frame rate.
pub fn resample_by_speed(clip: &Clip, factor: f64) -> Result<Clip> {
    check_positive("speed factor", factor)?;
    check_positive("frame_time_secs", clip.frame_time_secs)?;
    resample(clip, factor, clip.frame_time_secs)
}

fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(RetimeError {
            name,
            reason: format!("{value} must be finite and positive"),
        })
    }
}

/// Output frame `k` samples input frame position `k * step_in_frames`.
fn resample(clip: &Clip, step_in_frames: f64, frame_time_secs: f64) -> Result<Clip> {
    const SLACK: f64 = 1e-9;
    let frames_in = clip.frame_count();
    let width = clip.channel_count();
    let frames_out = if frames_in == 0 {
        0
    } else {
        let count = ((frames_in - 1) as f64 / step_in_frames + SLACK).floor() + 1.0;
        if count > MAX_OUTPUT_FRAMES as f64 {
            return Err(RetimeError {
                name: "fps",
                reason: format!("would produce {count} frames, more than {MAX_OUTPUT_FRAMES}"),
            });
        }
        count as usize
    };
    let mut values = Vec::with_capacity(frames_out * width);
    let mut angles = [0.0; 6];
    let mut axes = [0usize; 6];
    for k in 0..frames_out {
        let position = k as f64 * step_in_frames;
        let nearest = position.round();
        if (position - nearest).abs() <= SLACK {
            values.extend_from_slice(clip.frame((nearest as usize).min(frames_in - 1)));
            continue;
        }
        let i = (position.floor() as usize).min(frames_in - 1);
        let j = (i + 1).min(frames_in - 1);
        let alpha = position - i as f64;
        let (a, b) = (clip.frame(i), clip.frame(j));
        let start = values.len();
        values.extend(a.iter().zip(b).map(|(x, y)| x + alpha * (y - x)));
        let row = &mut values[start..];
        for joint in &clip.skeleton.joints {
            let range = joint.first_channel..joint.first_channel + joint.channels.len();
            let mut n = 0;
            for c in joint.channels.iter().filter(|c| c.is_rotation()).take(6) {
                axes[n] = c.axis();
                n += 1;
            }
            if n == 0 {
                continue;
            }
            let qa = local_transform(joint, &a[range.clone()]).rotation;
            let qb = local_transform(joint, &b[range.clone()]).rotation;
            euler_from_quaternion(&axes[..n], &slerp_short(&qa, &qb, alpha), &mut angles);
            let mut r = 0;
            for (ci, c) in joint.channels.iter().enumerate() {
                if c.is_rotation() && r < n {
                    row[joint.first_channel + ci] = angles[r];
                    r += 1;
                }
            }
        }
    }
    Ok(Clip {
        name: clip.name.clone(),
        skeleton: clip.skeleton.clone(),
        frame_time_secs,
        values,
    })
}

/// Spherical linear interpolation along the shorter arc:
/// `q(t) = (sin((1-t) w) qa + sin(t w) qb') / sin w`, `cos w = |<qa, qb>|`,
/// `qb'` = `qb` flipped to the same hemisphere as `qa`. Near `w = 0` the
/// normalised linear blend is used (its error is below rounding there).
pub fn slerp_short(
    qa: &UnitQuaternion<f64>,
    qb: &UnitQuaternion<f64>,
    t: f64,
) -> UnitQuaternion<f64> {
    let mut b = *qb.quaternion();
    let mut dot = qa.quaternion().dot(&b);
    if dot < 0.0 {
        b = -b;
        dot = -dot;
    }
    let a = qa.quaternion();
    let blended: Quaternion<f64> = if dot > 1.0 - 1e-12 {
        a * (1.0 - t) + b * t
    } else {
        let omega = dot.min(1.0).acos_libm();
        let s = omega.sin_libm();
        a * (((1.0 - t) * omega).sin_libm() / s) + b * ((t * omega).sin_libm() / s)
    };
    UnitQuaternion::from_quaternion(blended)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::skeleton::{Channel, Joint, Skeleton};
    use std::f64::consts::PI;

    /// One root joint: Xposition, then Zrotation Xrotation Yrotation.
    fn clip(rows: &[[f64; 4]], fps: f64) -> Clip {
        let joint = Joint {
            name: "root".into(),
            parent: None,
            offset: [0.0; 3],
            channels: vec![
                Channel::Xposition,
                Channel::Zrotation,
                Channel::Xrotation,
                Channel::Yrotation,
            ],
            first_channel: 0,
            end_site: None,
        };
        Clip {
            name: "synthetic".into(),
            skeleton: Skeleton {
                joints: vec![joint],
            },
            frame_time_secs: 1.0 / fps,
            values: rows.iter().flatten().copied().collect(),
        }
    }

    fn ramp(frames: usize) -> Vec<[f64; 4]> {
        (0..frames)
            .map(|f| [f as f64, 0.01 * f as f64, 0.0, -0.02 * f as f64])
            .collect()
    }

    #[test]
    fn downsampling_120_to_30_keeps_every_fourth_frame_exactly() {
        let c = clip(&ramp(1064), 120.0);
        let out = resample_to_fps(&c, 30.0).unwrap();
        assert_eq!(out.frame_count(), 266); // floor(1063 / 4) + 1
        assert!((out.frame_time_secs - 1.0 / 30.0).abs() < 1e-15);
        for k in 0..out.frame_count() {
            assert_eq!(out.frame(k), c.frame(4 * k));
        }
    }

    #[test]
    fn upsampling_interpolates_positions_linearly_and_rotations_by_slerp() {
        let c = clip(&[[0.0, 0.0, 0.0, 0.2], [10.0, 0.0, 0.0, 0.6]], 30.0);
        let out = resample_to_fps(&c, 60.0).unwrap();
        assert_eq!(out.frame_count(), 3);
        let mid = out.frame(1);
        assert!((mid[0] - 5.0).abs() < 1e-12);
        // Same axis: slerp halves the angle.
        assert!(
            (mid[3] - 0.4).abs() < 1e-12 && mid[1].abs() < 1e-12 && mid[2].abs() < 1e-12,
            "{mid:?}"
        );
    }

    #[test]
    fn slerp_takes_the_short_way_across_the_wrap() {
        let deg = PI / 180.0;
        let c = clip(
            &[[0.0, 0.0, 0.0, 179.0 * deg], [0.0, 0.0, 0.0, -179.0 * deg]],
            30.0,
        );
        let mid = resample_to_fps(&c, 60.0).unwrap().frame(1).to_vec();
        // 180 degrees about Y, whatever Euler spelling the principal branch picks.
        let q = local_transform(&c.skeleton.joints[0], &mid).rotation;
        let expected = UnitQuaternion::from_axis_angle(&nalgebra::Vector3::y_axis(), PI);
        assert!(q.angle_to(&expected) < 1e-9, "{mid:?}");
    }

    #[test]
    fn speed_factor_changes_frame_count_by_the_documented_rule() {
        let c = clip(&ramp(31), 30.0);
        assert_eq!(resample_by_speed(&c, 2.0).unwrap().frame_count(), 16);
        assert_eq!(resample_by_speed(&c, 0.5).unwrap().frame_count(), 61);
        assert_eq!(resample_by_speed(&c, 3.0).unwrap().frame_count(), 11);
        let slow = resample_by_speed(&c, 0.5).unwrap();
        assert_eq!(slow.frame_time_secs, c.frame_time_secs);
        assert!((slow.frame(1)[0] - 0.5).abs() < 1e-12);
        assert_eq!(slow.frame(60), c.frame(30));
    }

    #[test]
    fn bad_rates_are_errors_not_panics() {
        let c = clip(&ramp(5), 30.0);
        for fps in [0.0, -30.0, f64::NAN, f64::INFINITY] {
            assert_eq!(
                resample_to_fps(&c, fps).unwrap_err().code(),
                "param.invalid"
            );
        }
        assert!(resample_to_fps(&c, 1e12).is_err());
        assert_eq!(
            resample_by_speed(&c, 0.0).unwrap_err().code(),
            "param.invalid"
        );
        let empty = clip(&[], 30.0);
        assert_eq!(resample_to_fps(&empty, 60.0).unwrap().frame_count(), 0);
    }
}
