//! The single-output NETLAB GP model: training data, hyperparameters and
//! prior, trained by SCG on [`super::objective`] and predicting through
//! [`super::predict`]; its data term is [`super::fit`].

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::error::GpError;
use super::fit::fit_data;
use super::objective::{GpObjective, TrainReport};
use super::predict::GpPredictor;
use super::prior::Prior;
use super::scg::{Scg, ScgOptions};
use super::sqexp::{GpParams, TrainingInputs};

/// `E` split as NETLAB's `gperr` returns it (the prior term already divided
/// by its variance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorParts {
    pub data: f64,
    pub prior: f64,
}

impl ErrorParts {
    pub fn total(&self) -> f64 {
        self.data + self.prior
    }
}

/// A single-output NETLAB GP: training data, hyperparameters and prior.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "GpModelRepr", into = "GpModelRepr")]
pub struct GpModel {
    inputs: TrainingInputs,
    targets: DMatrix<f64>,
    params: GpParams,
    prior: Prior,
}

#[derive(Serialize, Deserialize)]
struct GpModelRepr {
    x_train: StoredMatrix,
    t_train: Vec<f64>,
    params: GpParams,
    prior: Prior,
}

impl TryFrom<GpModelRepr> for GpModel {
    type Error = GpError;
    fn try_from(r: GpModelRepr) -> Result<GpModel, GpError> {
        GpModel::new(
            r.x_train.into_matrix()?,
            DVector::from_vec(r.t_train),
            r.params,
            r.prior,
        )
    }
}

impl From<GpModel> for GpModelRepr {
    fn from(m: GpModel) -> Self {
        GpModelRepr {
            x_train: StoredMatrix::from_matrix(m.inputs.x()),
            t_train: m.targets.as_slice().to_vec(),
            params: m.params,
            prior: m.prior,
        }
    }
}

/// Checks training data shapes and values shared by every GP model.
pub(crate) fn check_training(
    x_train: &DMatrix<f64>,
    t_rows: usize,
    t_train: &[f64],
) -> Result<(), GpError> {
    if x_train.nrows() == 0 {
        return Err(GpError::Invalid {
            name: "x_train",
            reason: "no training points".into(),
        });
    }
    if t_rows != x_train.nrows() {
        return Err(GpError::Shape {
            what: "GP targets (rows = training points)",
            expected: x_train.nrows(),
            found: t_rows,
        });
    }
    if t_train.iter().any(|v| !v.is_finite()) {
        return Err(GpError::NonFinite {
            what: "GP training targets",
        });
    }
    Ok(())
}

/// Checks that `params` fits inputs of width `nin` and the prior.
pub(crate) fn check_params(params: &GpParams, nin: usize, prior: &Prior) -> Result<(), GpError> {
    if params.nin() != nin {
        return Err(GpError::Shape {
            what: "GP hyperparameters (input dimension)",
            expected: nin,
            found: params.nin(),
        });
    }
    prior.check(params.packed().len())
}

impl GpModel {
    /// `x_train`: one row per point; `t_train`: one target per point.
    pub fn new(
        x_train: DMatrix<f64>,
        t_train: DVector<f64>,
        params: GpParams,
        prior: Prior,
    ) -> Result<GpModel, GpError> {
        check_training(&x_train, t_train.len(), t_train.as_slice())?;
        check_params(&params, x_train.ncols(), &prior)?;
        let n = t_train.len();
        Ok(GpModel {
            inputs: TrainingInputs::new(x_train)?,
            targets: DMatrix::from_column_slice(n, 1, t_train.as_slice()),
            params,
            prior,
        })
    }

    pub fn x_train(&self) -> &DMatrix<f64> {
        self.inputs.x()
    }

    pub fn t_train(&self) -> &[f64] {
        self.targets.as_slice()
    }

    pub fn params(&self) -> &GpParams {
        &self.params
    }

    pub fn prior(&self) -> &Prior {
        &self.prior
    }

    pub fn set_params(&mut self, params: GpParams) -> Result<(), GpError> {
        check_params(&params, self.inputs.nin(), &self.prior)?;
        self.params = params;
        Ok(())
    }

    /// `gperr`: data and prior parts.
    pub fn error_parts(&self) -> Result<ErrorParts, GpError> {
        let fit = fit_data(&self.inputs, &self.targets, &self.params)?;
        Ok(ErrorParts {
            data: fit.e_data,
            prior: self.prior.error(self.params.packed()),
        })
    }

    /// `gperr`: the negative log posterior SCG minimises.
    pub fn error(&self) -> Result<f64, GpError> {
        self.error_parts().map(|p| p.total())
    }

    /// `gpgrad`, in packing order.
    pub fn gradient(&self) -> Result<Vec<f64>, GpError> {
        let fit = fit_data(&self.inputs, &self.targets, &self.params)?;
        let mut g = vec![0.0; self.params.packed().len()];
        fit.data_gradient(&self.inputs, &mut g);
        self.prior.add_gradient(self.params.packed(), &mut g);
        Ok(g)
    }

    /// The SCG objective over this model's data and prior.
    pub fn objective(&self) -> GpObjective<'_> {
        GpObjective::new(
            &self.inputs,
            &self.targets,
            self.params.widths(),
            &self.prior,
        )
    }

    /// `netopt(net, options, x, t, 'scg')` from the current parameters;
    /// bounded by `options.max_cycles` (use [`super::multi::MultiGpTrainer`]
    /// to step and cancel).
    pub fn train(&mut self, options: ScgOptions) -> Result<TrainReport, GpError> {
        let (scg, stats) = {
            let mut objective = self.objective();
            let mut scg = Scg::new(&mut objective, self.params.packed().to_vec(), options);
            scg.run(&mut objective);
            (scg, objective.stats)
        };
        self.params = GpParams::from_packed(scg.x(), self.inputs.nin(), self.params.widths())?;
        Ok(TrainReport::from_scg(&scg, stats))
    }

    /// Factors `C` once for many predictions.
    pub fn predictor(&self) -> Result<GpPredictor, GpError> {
        GpPredictor::new(&self.inputs, &self.targets, &self.params)
    }

    /// `gpfwd`: predictive means and variances (no noise term) at the rows of `x`.
    pub fn predict(&self, x: &DMatrix<f64>) -> Result<(DVector<f64>, DVector<f64>), GpError> {
        let (mean, var) = self.predictor()?.predict(x)?;
        Ok((mean.column(0).into_owned(), var))
    }
}

/// A matrix as stored in files: row-major, with its shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct StoredMatrix {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

impl StoredMatrix {
    pub(crate) fn from_matrix(m: &DMatrix<f64>) -> StoredMatrix {
        StoredMatrix {
            rows: m.nrows(),
            cols: m.ncols(),
            data: m.transpose().as_slice().to_vec(),
        }
    }

    pub(crate) fn into_matrix(self) -> Result<DMatrix<f64>, GpError> {
        let expected = self.rows.checked_mul(self.cols).ok_or(GpError::Invalid {
            name: "stored matrix",
            reason: "shape overflows".into(),
        })?;
        if self.data.len() != expected {
            return Err(GpError::Shape {
                what: "stored matrix data",
                expected,
                found: self.data.len(),
            });
        }
        Ok(DMatrix::from_row_slice(self.rows, self.cols, &self.data))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::gp::prior::PriorGroup;
    use crate::gp::scg::Objective;
    use crate::gp::sqexp::Widths;

    use crate::motion::rng::symmetric_draws as lcg;

    fn data(n: usize, nin: usize, seed: u64) -> (DMatrix<f64>, DVector<f64>) {
        let mut r = lcg(seed);
        let x = DMatrix::from_fn(n, nin, |_, _| r());
        let t = DVector::from_fn(n, |i, _| {
            (2.0 * x[(i, 0)]).sin() + 0.3 * x[(i, nin - 1)] + 0.05 * r()
        });
        (x, t)
    }

    fn model(widths: Widths, prior: Prior, seed: u64) -> GpModel {
        let (x, t) = data(12, 3, seed);
        let mut r = lcg(seed + 100);
        let w: Vec<f64> = (0..widths.packed_len(3)).map(|_| 0.8 * r()).collect();
        let params = GpParams::from_packed(&w, 3, widths).unwrap();
        GpModel::new(x, t, params, prior).unwrap()
    }

    /// Central differences with h = 1e-6; tolerance 1e-7 relative (floor 1).
    fn assert_gradient_matches_central_differences(m: &GpModel) {
        let g = m.gradient().unwrap();
        let w = m.params().packed().to_vec();
        let h = 1e-6;
        for i in 0..w.len() {
            let at = |delta: f64| {
                let mut wi = w.clone();
                wi[i] += delta;
                let mut mi = m.clone();
                mi.set_params(GpParams::from_packed(&wi, 3, m.params().widths()).unwrap())
                    .unwrap();
                mi.error().unwrap()
            };
            let fd = (at(h) - at(-h)) / (2.0 * h);
            assert!(
                (g[i] - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                "param {i}: analytic {} vs central {fd}",
                g[i]
            );
        }
    }

    #[test]
    fn ard_gradient_matches_central_differences() {
        assert_gradient_matches_central_differences(&model(Widths::Ard, Prior::None, 1));
    }

    #[test]
    fn tied_gradient_matches_central_differences() {
        assert_gradient_matches_central_differences(&model(Widths::Tied, Prior::None, 2));
    }

    #[test]
    fn scalar_prior_gradient_matches_central_differences() {
        let prior = Prior::Gaussian {
            mean: 0.2,
            var: 0.1,
        };
        assert_gradient_matches_central_differences(&model(Widths::Ard, prior, 3));
    }

    #[test]
    fn grouped_prior_gradient_matches_central_differences() {
        let prior = Prior::Grouped(vec![
            PriorGroup {
                mean: 0.0,
                var: 1.0,
                members: vec![0, 1, 5],
            },
            PriorGroup {
                mean: -1.0,
                var: 0.5,
                members: vec![2, 3, 4],
            },
        ]);
        assert_gradient_matches_central_differences(&model(Widths::Ard, prior.clone(), 4));
        let tied_prior = Prior::Grouped(vec![PriorGroup {
            mean: 0.5,
            var: 2.0,
            members: vec![2, 3],
        }]);
        assert_gradient_matches_central_differences(&model(Widths::Tied, tied_prior, 5));
    }

    #[test]
    fn tied_gradient_is_the_sum_of_ard_inweight_gradients() {
        let (x, t) = data(10, 4, 9);
        let tied = GpParams::from_packed(&[-0.5, -2.0, 0.3, 0.1], 4, Widths::Tied).unwrap();
        let ard =
            GpParams::from_packed(&[-0.5, -2.0, 0.3, 0.3, 0.3, 0.3, 0.1], 4, Widths::Ard).unwrap();
        let gt = GpModel::new(x.clone(), t.clone(), tied, Prior::None)
            .unwrap()
            .gradient()
            .unwrap();
        let ga = GpModel::new(x, t, ard, Prior::None)
            .unwrap()
            .gradient()
            .unwrap();
        let sum: f64 = ga[2..6].iter().sum();
        assert!((gt[2] - sum).abs() < 1e-12 * sum.abs().max(1.0));
        for (a, b) in [(0, 0), (1, 1), (3, 6)] {
            assert!((gt[a] - ga[b]).abs() < 1e-12 * ga[b].abs().max(1.0));
        }
    }

    #[test]
    fn objective_factors_once_for_value_then_gradient_at_a_point() {
        let m = model(Widths::Ard, Prior::None, 6);
        let mut obj = m.objective();
        let w = m.params().packed().to_vec();
        let v = obj.value(&w);
        let mut g = vec![0.0; w.len()];
        obj.gradient(&w, &mut g);
        assert_eq!(obj.stats.factorisations, 1);
        assert_eq!(v, m.error().unwrap());
        assert_eq!(g, m.gradient().unwrap());
        let mut w2 = w.clone();
        w2[0] += 0.1;
        obj.gradient(&w2, &mut g);
        assert_eq!(obj.stats.factorisations, 2);
    }

    #[test]
    fn objective_is_inf_with_zero_gradient_where_exp_overflows() {
        let m = model(Widths::Ard, Prior::None, 7);
        let mut obj = m.objective();
        let mut w = m.params().packed().to_vec();
        w[1] = 800.0;
        assert_eq!(obj.value(&w), f64::INFINITY);
        let mut g = vec![1.0; w.len()];
        obj.gradient(&w, &mut g);
        assert!(g.iter().all(|v| *v == 0.0));
        assert_eq!(obj.stats.failures, 1, "the failed point is cached too");
        w[1] = f64::NAN;
        assert_eq!(obj.value(&w), f64::INFINITY);
        assert_eq!(
            obj.stats.last_failure.as_ref().unwrap().code(),
            "gp.non_finite"
        );
    }

    #[test]
    fn prediction_interpolates_nearly_noiseless_training_data() {
        let (x, t) = data(15, 2, 8);
        let params = GpParams::from_packed(&[-2.0, -14.0, 1.0, 1.0, 0.0], 2, Widths::Ard).unwrap();
        let m = GpModel::new(x.clone(), t.clone(), params, Prior::None).unwrap();
        let (mean, var) = m.predict(&x).unwrap();
        for i in 0..15 {
            assert!((mean[i] - t[i]).abs() < 1e-4, "row {i}");
            assert!(var[i] > -1e-9 && var[i] < 1e-4, "row {i}: var {}", var[i]);
        }
        // Far away the mean tends to exp(bias)·1ᵀC⁻¹t and the variance to
        // the prior's exp(fpar) + exp(bias) − exp(2 bias)·1ᵀC⁻¹1.
        let far = DMatrix::from_row_slice(1, 2, &[50.0, -50.0]);
        let (mean_far, var_far) = m.predict(&far).unwrap();
        let p = m.predictor().unwrap();
        assert!(mean_far[0].abs() < 10.0 && var_far[0] > 0.5);
        assert_eq!(p.outputs(), 1);
    }

    #[test]
    fn predictor_rejects_wrong_dimension_and_non_finite_inputs() {
        let m = model(Widths::Ard, Prior::None, 10);
        let p = m.predictor().unwrap();
        let mut out = [0.0];
        assert_eq!(
            p.mean_into(&[0.0; 2], &mut out).unwrap_err().code(),
            "gp.shape"
        );
        assert_eq!(
            p.mean_into(&[0.0, f64::NAN, 0.0], &mut out)
                .unwrap_err()
                .code(),
            "gp.non_finite"
        );
        assert_eq!(
            p.mean_into(&[0.0; 3], &mut [0.0; 2]).unwrap_err().code(),
            "gp.shape"
        );
    }

    #[test]
    fn model_rejects_mismatched_or_non_finite_training_data() {
        let (x, t) = data(5, 2, 11);
        let p = GpParams::zeros(2, Widths::Ard);
        let short = DVector::from_vec(vec![0.0; 4]);
        let e = GpModel::new(x.clone(), short, p.clone(), Prior::None).unwrap_err();
        assert_eq!(e.code(), "gp.shape");
        let mut bad = t.clone();
        bad[2] = f64::INFINITY;
        let e = GpModel::new(x.clone(), bad, p.clone(), Prior::None).unwrap_err();
        assert_eq!(e.code(), "gp.non_finite");
        let e = GpModel::new(
            x.clone(),
            t.clone(),
            GpParams::zeros(3, Widths::Ard),
            Prior::None,
        )
        .unwrap_err();
        assert_eq!(e.code(), "gp.shape");
        let bad_prior = Prior::Gaussian {
            mean: 0.0,
            var: -1.0,
        };
        let e = GpModel::new(x, t, p, bad_prior).unwrap_err();
        assert_eq!(e.code(), "gp.invalid");
    }

    #[test]
    fn training_lowers_the_error_and_model_round_trips_through_json() {
        let mut m = model(Widths::Tied, Prior::None, 12);
        let before = m.error().unwrap();
        let report = m.train(ScgOptions::default()).unwrap();
        assert!(report.f_final < before);
        assert!((m.error().unwrap() - report.f_final).abs() < 1e-12 * report.f_final.abs());
        let json = serde_json::to_string(&m).unwrap();
        let back: GpModel = serde_json::from_str(&json).unwrap();
        // serde_json without its `float_roundtrip` feature may be 1 ulp off.
        let ulps = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 4e-16 * x.abs().max(1.0))
        };
        assert!(ulps(back.params().packed(), m.params().packed()));
        assert!(ulps(back.x_train().as_slice(), m.x_train().as_slice()));
        let x = DMatrix::from_row_slice(2, 3, &[0.1, 0.2, 0.3, -0.5, 0.0, 0.9]);
        let (mb, vb) = back.predict(&x).unwrap();
        let (mm, vm) = m.predict(&x).unwrap();
        assert!((mb - mm).amax() < 1e-12 && (vb - vm).amax() < 1e-12);
        let broken = json.replace("\"rows\":12", "\"rows\":11");
        assert!(serde_json::from_str::<GpModel>(&broken).is_err());
    }
}
