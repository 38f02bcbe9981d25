//! Style Filter: learn a style translation filter from a few motion clips and
//! apply it to any other motion (Yamaguchi et al., "Style Translation Filter
//! to Change Attribute of Motion", 2011). See `../shared/docs/method.md`.
//!
//! Data flows one way:
//! BVH bytes -> [`bvh`] -> [`motion::Clip`] -> features (exp-map poses)
//! -> phase alignment -> [`gp`] regression -> filter -> apply.
//!
//! The core reads no clock, file system or thread; long work is a stepper
//! the caller drives. `web` (wasm only) and `src/bin` are the two doors.

pub mod bench;
pub mod bench_suite;
pub mod bvh;
pub mod codec;
pub mod dataset;
pub mod demo;
pub mod dtw;
pub mod error;
pub mod evaluate;
pub mod experiment;
pub mod fastexp;
pub mod features;
pub mod filter;
pub mod gp;
pub mod inspect;
pub mod kinematics;
pub mod math;
pub mod metadata;
pub mod mgpm;
pub mod motion;
pub mod paper;
pub mod protocol;
pub mod render;
pub mod retime;
pub mod roles;
pub mod rotation;
pub mod skeleton;
pub mod study;
pub mod trig;
#[cfg(target_arch = "wasm32")]
pub mod web;
pub mod workspace;

pub use error::{Error, Result};
pub use motion::Clip;
pub use skeleton::{Channel, Joint, Skeleton};
