//! Gaussian-process regression as NETLAB 3.3.1 does it, and its optimiser.
//! Matrices in, matrices out: nothing here knows about motion.

pub mod cholesky;
pub mod error;
pub mod scg;

pub use cholesky::{cholesky_with_jitter, Cholesky, JitterReport};
pub use error::GpError;
pub use scg::{Objective, Scg, ScgOptions, ScgStop};
