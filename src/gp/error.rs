//! Errors of the GP module. Numerical trouble is a value, never a panic:
//! a matrix that stays indefinite after the whole jitter ladder, a
//! non-finite number in the data or parameters, or mismatched shapes.

use thiserror::Error;

#[derive(Clone, Debug, Error, PartialEq)]
pub enum GpError {
    /// Cholesky failed at every rung of the jitter ladder.
    #[error(
        "{n}x{n} covariance is not positive definite even with jitter {max_jitter:e} added to the diagonal"
    )]
    NotPositiveDefinite { n: usize, max_jitter: f64 },
    /// A NaN or infinity where a finite number is needed.
    #[error("non-finite value in {what}")]
    NonFinite { what: &'static str },
    /// Two sizes that must agree do not.
    #[error("shape mismatch in {what}: expected {expected}, found {found}")]
    Shape {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    /// SCG ended at a point where the objective is not finite (its start
    /// point already failed), so there is no model to return.
    #[error("GP training failed for output {output}: {reason}")]
    TrainingFailed { output: usize, reason: String },
    /// A setting outside its domain (e.g. a prior variance <= 0).
    #[error("invalid GP setting {name}: {reason}")]
    Invalid { name: &'static str, reason: String },
}

impl GpError {
    /// Stable machine-readable code, e.g. `gp.not_positive_definite`.
    pub fn code(&self) -> &'static str {
        match self {
            GpError::NotPositiveDefinite { .. } => "gp.not_positive_definite",
            GpError::NonFinite { .. } => "gp.non_finite",
            GpError::Shape { .. } => "gp.shape",
            GpError::TrainingFailed { .. } => "gp.training_failed",
            GpError::Invalid { .. } => "gp.invalid",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_stable_and_dotted() {
        let cases = [
            (
                GpError::NotPositiveDefinite {
                    n: 2,
                    max_jitter: 1e-2,
                },
                "gp.not_positive_definite",
            ),
            (GpError::NonFinite { what: "targets" }, "gp.non_finite"),
            (
                GpError::Shape {
                    what: "targets",
                    expected: 3,
                    found: 2,
                },
                "gp.shape",
            ),
            (
                GpError::TrainingFailed {
                    output: 3,
                    reason: "start point".into(),
                },
                "gp.training_failed",
            ),
            (
                GpError::Invalid {
                    name: "prior",
                    reason: "variance <= 0".into(),
                },
                "gp.invalid",
            ),
        ];
        for (err, code) in cases {
            assert_eq!(err.code(), code);
            assert!(!err.to_string().is_empty());
        }
    }
}
