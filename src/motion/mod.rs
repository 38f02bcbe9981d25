//! Motion as it comes in and goes out: BVH files ([`bvh`]), skeletons,
//! clips (this module's [`Clip`]: a skeleton plus a dense table of channel
//! values, one row a frame), forward kinematics, rotations (Euler, exp-map,
//! quaternion), retiming, clip metadata and inspection, and the math
//! helpers every layer above shares ([`math`], [`trig`], [`fastexp`], and
//! `simd`: the one AVX2 dispatch), and the one seeded generator ([`rng`]).
//!
//! The lowest layer: it may use nothing else of the crate.

pub mod bvh;
pub mod fastexp;
pub mod inspect;
pub mod kinematics;
pub mod math;
pub mod metadata;
pub mod retime;
pub mod rng;
pub mod rotation;
pub(crate) mod simd;
pub mod skeleton;
pub mod trig;

use crate::motion::skeleton::Skeleton;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clip {
    /// Where the clip came from (a file name), shown in errors and reports.
    pub name: String,
    pub skeleton: Skeleton,
    /// Seconds between frames (`Frame Time:`).
    pub frame_time_secs: f64,
    /// `frame_count × skeleton.channel_count()` values, row-major. Rotation
    /// channels in radians, position channels in file units.
    pub values: Vec<f64>,
}

impl Clip {
    pub fn channel_count(&self) -> usize {
        self.skeleton.channel_count()
    }

    pub fn frame_count(&self) -> usize {
        let width = self.channel_count();
        self.values.len().checked_div(width).unwrap_or(0)
    }

    /// The channel values of frame `index`. Panics when out of range, like
    /// slice indexing: callers iterate `0..frame_count()`.
    pub fn frame(&self, index: usize) -> &[f64] {
        let width = self.channel_count();
        &self.values[index * width..(index + 1) * width]
    }

    pub fn frame_mut(&mut self, index: usize) -> &mut [f64] {
        let width = self.channel_count();
        &mut self.values[index * width..(index + 1) * width]
    }

    pub fn fps(&self) -> f64 {
        1.0 / self.frame_time_secs
    }

    pub fn duration_secs(&self) -> f64 {
        self.frame_count() as f64 * self.frame_time_secs
    }
}

/// Channel values narrowed to f32 into `frames` (cleared first, reused
/// across calls: no allocation once it has the size): what the player
/// draws and what crosses to the page as a Float32Array. One function, so
/// the Worker's frames, the page's own α output and the bench agree bit
/// for bit.
pub fn frames_f32_into(values: &[f64], frames: &mut Vec<f32>) {
    frames.clear();
    frames.extend(values.iter().map(|&v| v as f32));
}

/// [`frames_f32_into`] into a new vector.
pub fn frames_f32(values: &[f64]) -> Vec<f32> {
    let mut frames = Vec::with_capacity(values.len());
    frames_f32_into(values, &mut frames);
    frames
}
