//! NETLAB's Gaussian hyperparameter priors (`gp(nin, 'sqexp', prior)`,
//! method.md §4.3-4.4), on the packed log-parameters `w`:
//!
//! ```text
//! scalar:  E_prior = ½ ‖w − m‖² / v                       ∂/∂w_i = (w_i − m) / v
//! grouped: E_prior = Σ_g (1/v_g) ½ Σ_{i∈g} (w_i − m_g)²    ∂/∂w_i = Σ_{g∋i} (w_i − m_g) / v_g
//! ```
//!
//! The grouped form is NETLAB's `pr_mean`/`pr_var` columns with the 0/1
//! `index` matrix written as member lists; a parameter may sit in several
//! groups or in none.

use serde::{Deserialize, Serialize};

use super::error::GpError;

/// One group of the grouped prior.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PriorGroup {
    pub mean: f64,
    pub var: f64,
    /// Indices into the packed parameter vector.
    pub members: Vec<usize>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Prior {
    /// No prior: `E = E_data` (NETLAB's `gp(nin, 'sqexp')`).
    #[default]
    None,
    /// The same `N(mean, var)` on every packed parameter.
    Gaussian { mean: f64, var: f64 },
    /// One `N(mean_g, var_g)` per group.
    Grouped(Vec<PriorGroup>),
}

impl Prior {
    /// Checks variances (> 0, finite), means (finite) and group members
    /// (inside a packed vector of length `n_params`).
    pub fn check(&self, n_params: usize) -> Result<(), GpError> {
        let bad = |reason: String| GpError::Invalid {
            name: "prior",
            reason,
        };
        let check_normal = |mean: f64, var: f64| {
            if !mean.is_finite() {
                return Err(bad(format!("mean {mean} is not finite")));
            }
            if !(var > 0.0 && var.is_finite()) {
                return Err(bad(format!("variance {var} must be positive and finite")));
            }
            Ok(())
        };
        match self {
            Prior::None => Ok(()),
            Prior::Gaussian { mean, var } => check_normal(*mean, *var),
            Prior::Grouped(groups) => {
                for (g, group) in groups.iter().enumerate() {
                    check_normal(group.mean, group.var)?;
                    if let Some(&i) = group.members.iter().find(|&&i| i >= n_params) {
                        return Err(bad(format!(
                            "group {g} names parameter {i}, but there are {n_params}"
                        )));
                    }
                }
                Ok(())
            }
        }
    }

    /// `E_prior(w)`.
    pub fn error(&self, w: &[f64]) -> f64 {
        match self {
            Prior::None => 0.0,
            Prior::Gaussian { mean, var } => {
                let half_sq: f64 = 0.5 * w.iter().map(|wi| (wi - mean) * (wi - mean)).sum::<f64>();
                half_sq / var
            }
            Prior::Grouped(groups) => groups
                .iter()
                .map(|g| {
                    let half_sq: f64 = 0.5
                        * g.members
                            .iter()
                            .map(|&i| (w[i] - g.mean) * (w[i] - g.mean))
                            .sum::<f64>();
                    half_sq / g.var
                })
                .sum(),
        }
    }

    /// Adds `∂E_prior/∂w` to `grad`.
    pub fn add_gradient(&self, w: &[f64], grad: &mut [f64]) {
        match self {
            Prior::None => {}
            Prior::Gaussian { mean, var } => {
                for (g, wi) in grad.iter_mut().zip(w) {
                    *g += (wi - mean) / var;
                }
            }
            Prior::Grouped(groups) => {
                for group in groups {
                    for &i in &group.members {
                        grad[i] += (w[i] - group.mean) / group.var;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_prior_matches_formula() {
        let p = Prior::Gaussian {
            mean: 0.5,
            var: 2.0,
        };
        let w = [1.0, -1.0, 0.5];
        assert!((p.error(&w) - 0.5 * (0.25 + 2.25) / 2.0).abs() < 1e-15);
        let mut g = [1.0; 3];
        p.add_gradient(&w, &mut g);
        assert_eq!(g, [1.25, 0.25, 1.0]);
    }

    #[test]
    fn grouped_prior_equals_scalar_when_one_group_holds_all() {
        let w = [0.3, -0.7, 1.1, 2.0];
        let scalar = Prior::Gaussian {
            mean: -0.2,
            var: 0.1,
        };
        let grouped = Prior::Grouped(vec![PriorGroup {
            mean: -0.2,
            var: 0.1,
            members: vec![0, 1, 2, 3],
        }]);
        assert!((scalar.error(&w) - grouped.error(&w)).abs() < 1e-14);
        let (mut gs, mut gg) = ([0.0; 4], [0.0; 4]);
        scalar.add_gradient(&w, &mut gs);
        grouped.add_gradient(&w, &mut gg);
        for (a, b) in gs.iter().zip(&gg) {
            assert!((a - b).abs() < 1e-14);
        }
    }

    #[test]
    fn grouped_prior_gradient_matches_central_differences() {
        let prior = Prior::Grouped(vec![
            PriorGroup {
                mean: 0.0,
                var: 1.0,
                members: vec![0, 1],
            },
            PriorGroup {
                mean: 1.0,
                var: 0.25,
                members: vec![1, 3],
            },
        ]);
        let w = [0.3, -0.7, 1.1, 2.0];
        let mut g = [0.0; 4];
        prior.add_gradient(&w, &mut g);
        let h = 1e-6;
        for i in 0..4 {
            let (mut wp, mut wm) = (w, w);
            wp[i] += h;
            wm[i] -= h;
            let fd = (prior.error(&wp) - prior.error(&wm)) / (2.0 * h);
            assert!((fd - g[i]).abs() < 1e-8, "param {i}: {fd} vs {}", g[i]);
        }
    }

    #[test]
    fn check_rejects_bad_variance_and_out_of_range_member() {
        let p = Prior::Gaussian {
            mean: 0.0,
            var: 0.0,
        };
        assert_eq!(p.check(3).unwrap_err().code(), "gp.invalid");
        let g = Prior::Grouped(vec![PriorGroup {
            mean: 0.0,
            var: 1.0,
            members: vec![5],
        }]);
        assert_eq!(g.check(3).unwrap_err().code(), "gp.invalid");
        assert!(g.check(6).is_ok());
        assert!(Prior::None.check(0).is_ok());
    }
}
