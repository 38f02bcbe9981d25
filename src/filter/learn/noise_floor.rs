//! A noise floor for the learner's regression GPs.

use crate::gp::{Prior, PriorGroup};
use crate::motion::math::Libm;
use serde::{Deserialize, Serialize};

/// A NETLAB prior `N(ln(std_rad²), log_var)` on a GP's log noise variance
/// (packed parameter 1, `exp(noise)` in rad² of the delta targets).
///
/// Why: trained without it the GPs are near-interpolants (log noise −11 to
/// −64), so their weights are ill-conditioned, and any rounding of the
/// training table (a QR-sized share link) moves their output far off the
/// training cycle. Noise of about `std_rad` bounds `‖(C)⁻¹‖` by
/// `1/std_rad²`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseFloor {
    /// Noise standard deviation the prior is centred on, radians.
    pub std_rad: f64,
    /// Variance of the prior on `ln(noise variance)` (dimensionless): small
    /// pins the noise at `std_rad`, large lets the data move it.
    pub log_var: f64,
}

impl NoiseFloor {
    /// Prior variance of `ln(noise variance)` when only the level is given:
    /// ±0.1 in log variance, so the noise stays within ~5 % of `std_rad`.
    pub const DEFAULT_LOG_VAR: f64 = 0.01;

    /// The unified preset's floor, 0.1 rad. Measured on the six dataset
    /// walk filters (`stylefilter share table`, the `STYLEFILTER_NOISE_FLOOR`
    /// knob): moving the training poses by ±1e-4 rad moves the filters'
    /// output on the test contents by 0.7-1.1° worst RMS without a floor,
    /// 0.05-0.13° at 0.01 rad, 0.01-0.09° at 0.03 rad and 0.002-0.02° at
    /// 0.1 rad; only at 0.1 rad does a QR-sized form (`CompactOptions::qr`)
    /// stay within 0.5° on every test content (0.12-0.37° worst).
    pub const UNIFIED: NoiseFloor = NoiseFloor {
        std_rad: 0.1,
        log_var: NoiseFloor::DEFAULT_LOG_VAR,
    };

    /// The paper preset's floor (a choice the paper does not make): the
    /// same 0.1 rad level as `UNIFIED`, whose sweep it rests on; without a
    /// floor the GPs' log noise fell to about −29 and cond(C) to 1e11.
    pub const PAPER: NoiseFloor = NoiseFloor::UNIFIED;

    /// The prior as NETLAB's grouped form: one group, the noise parameter.
    pub fn prior(&self) -> Prior {
        Prior::Grouped(vec![PriorGroup {
            mean: (self.std_rad * self.std_rad).ln_libm(),
            var: self.log_var,
            members: vec![1],
        }])
    }
}
