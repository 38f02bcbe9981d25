//! Style Filter: learn a style translation filter from a few motion clips and
//! apply it to any other motion (Yamaguchi et al., "Style Translation Filter
//! to Change Attribute of Motion", 2011). See `../shared/docs/method.md`.
//!
//! A module per layer, along the data path (docs/architecture.md):
//! BVH bytes -> [`motion`] (clips, rotations) -> [`features`] (exp-map
//! poses) -> [`align`] (phase matching) and [`gp`] -> [`filter`] (learn,
//! apply, files) -> [`codec`] (links); [`render`], [`study`] and [`app`]
//! (the session the doors drive) above. Lower layers never name higher
//! ones (tests/suite/module_graph.rs checks it).
//!
//! The core reads no clock, file system or thread; long work is a stepper
//! the caller drives. `web` (wasm only) and `src/bin` are the two doors.

pub mod align;
pub mod app;
pub mod codec;
pub mod features;
pub mod filter;
pub mod gp;
pub mod motion;
pub mod render;
pub mod study;
#[cfg(target_arch = "wasm32")]
pub mod web;

pub use app::error::{Error, Result};
pub use motion::skeleton::{Channel, Joint, Skeleton};
pub use motion::Clip;
