//! Drawing a posed skeleton: [`geometry`] turns poses into coloured
//! triangles (pure, tested natively); `gpu` (wasm only) is the one module
//! outside `web` that names wgpu.

pub mod geometry;
#[cfg(target_arch = "wasm32")]
pub mod gpu;
