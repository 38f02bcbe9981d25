//! Drawing a posed skeleton: [`geometry`] turns poses into coloured
//! triangles (pure, tested natively); `gpu` (wasm only) is the one module
//! outside `web` that names wgpu. The preview's parts are pure too:
//! [`track`] (poses of a whole clip), [`camera`] (orbit and pointer
//! gestures), [`playback`] (the transport), [`scene`] (input and output,
//! overlaid or side by side) and [`thumbnail`] (SVG stick figures for grids).
//! `shader` (wasm, and native tests) builds the skeleton shader as naga IR.

pub mod camera;
pub mod geometry;
#[cfg(target_arch = "wasm32")]
pub mod gpu;
pub mod playback;
pub mod scene;
#[cfg(any(target_arch = "wasm32", test))]
pub mod shader;
pub mod thumbnail;
pub mod track;
