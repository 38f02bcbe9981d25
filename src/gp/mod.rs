//! Gaussian-process regression as NETLAB 3.3.1 does it, and its optimiser.
//! Matrices in, matrices out: nothing here knows about motion.
//!
//! - [`sqexp`]: the `'sqexp'` covariance and checked hyperparameters.
//! - [`prior`]: NETLAB's Gaussian hyperparameter priors.
//! - [`regression`]: error, gradient, [`GpModel`].
//! - [`objective`]: the SCG objective with its cache and failure record.
//! - [`predict`]: predictive mean and variance.
//! - [`batch`]: many predictive means at once, as matrix products.
//! - [`multi`]: many outputs, independent or with shared hyperparameters,
//!   trained by a stepper.
//! - `lockstep`, `lanes`: independent outputs' SCG runs advanced together,
//!   their evaluations batched one GP per SIMD lane (bit-identical).
//! - `product`: `batch`'s matrix products (a simd128 tile in wasm).
//! - [`cholesky`], [`scg`]: the numerical building blocks.

pub mod batch;
pub mod cholesky;
pub mod error;
pub(crate) mod fit;
// pub(crate): mgpm's wasm tiles (mgpm/products/tiled.rs) use its `isa::Simd`.
pub(crate) mod lanes;
mod lockstep;
pub mod multi;
pub mod objective;
pub mod predict;
pub mod prior;
mod product;
pub mod regression;
pub mod scg;
pub mod sqexp;

pub use batch::BatchMeans;
pub use cholesky::{cholesky_with_jitter, Cholesky, JitterReport};
pub use error::GpError;
pub use multi::{MultiGpConfig, MultiGpModel, MultiGpTrainer, MultiProgress, OutputCoupling};
pub use objective::{EvalStats, GpObjective, TrainReport};
pub use predict::GpPredictor;
pub use prior::{Prior, PriorGroup};
pub use regression::{ErrorParts, GpModel};
pub use scg::{Objective, Scg, ScgOptions, ScgRequest, ScgStop};
pub use sqexp::{GpParams, TrainingInputs, Widths, MIN_NOISE};
