//! Gaussian-process regression as NETLAB 3.3.1 does it, and its optimiser.
//! Matrices in, matrices out: nothing here knows about motion.

pub mod scg;

pub use scg::{Objective, Scg, ScgOptions, ScgStop};
