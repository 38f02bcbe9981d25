//! Tests of the per-dimension and shared-hyperparameter GP trainers.
use super::*;
use crate::gp::regression::GpModel;
use crate::gp::scg::Objective;
use crate::motion::math::Libm;
use crate::motion::rng::symmetric_draws as lcg;
use nalgebra::DVector;

/// `n × nin` inputs and `n × outputs` smooth targets with a little noise.
fn data(n: usize, nin: usize, outputs: usize, seed: u64) -> (DMatrix<f64>, DMatrix<f64>) {
    let mut r = lcg(seed);
    let x = DMatrix::from_fn(n, nin, |_, _| r());
    let t = DMatrix::from_fn(n, outputs, |i, d| {
        (1.5 * x[(i, d % nin)] + d as f64).sin_libm() + 0.2 * x[(i, 0)] * d as f64 + 0.02 * r()
    });
    (x, t)
}

#[test]
fn shared_gradient_matches_central_differences() {
    let (x, t) = data(10, 3, 4, 1);
    let inputs = TrainingInputs::new(x).unwrap();
    let prior = Prior::Gaussian {
        mean: 0.0,
        var: 2.0,
    };
    for widths in [Widths::Ard, Widths::Tied] {
        let mut r = lcg(7);
        let w: Vec<f64> = (0..widths.packed_len(3)).map(|_| 0.5 * r()).collect();
        let mut obj = GpObjective::new(&inputs, &t, widths, &prior);
        let mut g = vec![0.0; w.len()];
        obj.gradient(&w, &mut g);
        let h = 1e-6;
        for i in 0..w.len() {
            let (mut wp, mut wm) = (w.clone(), w.clone());
            wp[i] += h;
            wm[i] -= h;
            let fd = (obj.value(&wp) - obj.value(&wm)) / (2.0 * h);
            assert!(
                (g[i] - fd).abs() <= 1e-7 * fd.abs().max(1.0),
                "{widths:?} param {i}: {} vs {fd}",
                g[i]
            );
        }
    }
}

#[test]
fn shared_error_is_the_sum_of_single_output_data_errors_plus_one_prior() {
    let (x, t) = data(9, 2, 3, 2);
    let w = [-0.5, -1.5, 0.2, -0.1, 0.3];
    let prior = Prior::Gaussian {
        mean: 0.0,
        var: 1.0,
    };
    let params = GpParams::from_packed(&w, 2, Widths::Ard).unwrap();
    let inputs = TrainingInputs::new(x.clone()).unwrap();
    let shared = GpObjective::new(&inputs, &t, Widths::Ard, &prior).value(&w);
    let singles: f64 = (0..3)
        .map(|d| {
            let td = DVector::from_column_slice(t.column(d).as_slice());
            let m = GpModel::new(x.clone(), td, params.clone(), Prior::None).unwrap();
            m.error().unwrap()
        })
        .sum();
    let expect = singles + prior.error(&w);
    assert!((shared - expect).abs() < 1e-12 * expect.abs());
}

#[test]
fn independent_training_equals_one_netlab_gp_per_output() {
    let (x, t) = data(12, 3, 3, 3);
    let config = MultiGpConfig::default();
    let mut trainer = MultiGpTrainer::new(x.clone(), t.clone(), config).unwrap();
    trainer.step(usize::MAX);
    let (model, reports) = trainer.finish().unwrap();
    assert_eq!((model.params().len(), reports.len()), (3, 3));
    for (d, report_d) in reports.iter().enumerate() {
        let td = DVector::from_column_slice(t.column(d).as_slice());
        let mut single =
            GpModel::new(x.clone(), td, GpParams::zeros(3, Widths::Ard), Prior::None).unwrap();
        let report = single.train(ScgOptions::default()).unwrap();
        assert_eq!(single.params(), &model.params()[d], "output {d}");
        assert_eq!(&report, report_d);
    }
    let (mean, var) = model.predict(&x).unwrap();
    assert_eq!(mean.shape(), (12, 3));
    assert!((mean - &t).amax() < 0.2);
    assert!(var.iter().all(|v| *v > -1e-9));
}

/// More outputs than one lane batch, with a prior, ARD and tied: each
/// output's parameters and report equal its own NETLAB run exactly.
#[test]
fn lockstep_outputs_equal_their_own_runs_across_batches() {
    let (x, t) = data(11, 5, 10, 8);
    for widths in [Widths::Ard, Widths::Tied] {
        let config = MultiGpConfig {
            widths,
            prior: Prior::Gaussian {
                mean: 0.0,
                var: 3.0,
            },
            scg: ScgOptions {
                max_cycles: 40,
                ..ScgOptions::default()
            },
            ..MultiGpConfig::default()
        };
        let mut trainer = MultiGpTrainer::new(x.clone(), t.clone(), config.clone()).unwrap();
        while !trainer.step(13).finished {}
        let (model, reports) = trainer.finish().unwrap();
        for (d, report_d) in reports.iter().enumerate() {
            let td = DVector::from_column_slice(t.column(d).as_slice());
            let p0 = GpParams::zeros(5, widths);
            let mut single = GpModel::new(x.clone(), td, p0, config.prior.clone()).unwrap();
            let report = single.train(config.scg).unwrap();
            assert_eq!(single.params(), &model.params()[d], "{widths:?} output {d}");
            assert_eq!(report.cycles, report_d.cycles);
            assert_eq!(report.f_final.to_bits(), report_d.f_final.to_bits());
        }
    }
}

#[test]
fn stepper_reports_run_and_cycle_and_resumes_where_it_stopped() {
    let (x, t) = data(10, 2, 3, 4);
    let config = MultiGpConfig {
        scg: ScgOptions {
            max_cycles: 15,
            ..ScgOptions::default()
        },
        ..MultiGpConfig::default()
    };
    let mut stepped = MultiGpTrainer::new(x.clone(), t.clone(), config.clone()).unwrap();
    // Lockstep rounds: one cycle per output each, until 7 cycles in
    // all have run: three rounds, 9 cycles, 0.6 runs' worth of 15.
    let p = stepped.step(7);
    assert_eq!((p.run, p.runs, p.cycle, p.finished), (0, 3, 9, false));
    assert!(p.f_now.is_finite());
    let early = MultiGpTrainer::new(x.clone(), t.clone(), config.clone()).unwrap();
    assert_eq!(early.finish().unwrap_err().code(), "gp.invalid");
    let mut budgets = 0;
    while !stepped.step(4).finished {
        budgets += 1;
        assert!(budgets < 100, "stepper must finish");
    }
    let p = stepped.progress();
    assert_eq!((p.run, p.finished), (3, true));
    let mut at_once = MultiGpTrainer::new(x, t, config).unwrap();
    at_once.step(usize::MAX);
    let (a, _) = stepped.finish().unwrap();
    let (b, _) = at_once.finish().unwrap();
    assert_eq!(
        a.params(),
        b.params(),
        "stepping must not change the result"
    );
}

#[test]
fn shared_training_uses_one_parameter_vector_and_predicts_every_output() {
    let (x, t) = data(12, 3, 4, 5);
    let config = MultiGpConfig {
        coupling: OutputCoupling::SharedHyperparameters,
        widths: Widths::Tied,
        ..MultiGpConfig::default()
    };
    let mut trainer = MultiGpTrainer::new(x.clone(), t.clone(), config).unwrap();
    let start = trainer.progress();
    assert_eq!(start.runs, 1);
    trainer.step(usize::MAX);
    let (model, reports) = trainer.finish().unwrap();
    assert_eq!((model.params().len(), model.outputs()), (1, 4));
    assert!((model.error().unwrap() - reports[0].f_final).abs() < 1e-9);
    let p = model.predictor().unwrap();
    let mut out = vec![0.0; 4];
    let row: Vec<f64> = x.row(3).iter().copied().collect();
    p.mean_into(&row, &mut out).unwrap();
    let (mean, _) = model.predict(&x).unwrap();
    for d in 0..4 {
        assert!((out[d] - mean[(3, d)]).abs() < 1e-12);
    }
}

#[test]
fn multi_model_round_trips_through_json_and_checks_on_load() {
    let (x, t) = data(8, 2, 2, 6);
    let mut trainer = MultiGpTrainer::new(x.clone(), t, MultiGpConfig::default()).unwrap();
    trainer.step(usize::MAX);
    let (model, _) = trainer.finish().unwrap();
    let json = serde_json::to_string(&model).unwrap();
    let back: MultiGpModel = serde_json::from_str(&json).unwrap();
    assert_eq!(back.coupling(), OutputCoupling::Independent);
    let (m1, _) = model.predict(&x).unwrap();
    let (m2, _) = back.predict(&x).unwrap();
    assert!((m1 - m2).amax() < 1e-12);
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    let mut one_param = value.clone();
    one_param["params"].as_array_mut().unwrap().pop();
    assert!(serde_json::from_value::<MultiGpModel>(one_param).is_err());
}

#[test]
fn trainer_rejects_bad_shapes_and_start_points() {
    let (x, t) = data(6, 2, 2, 7);
    let short = DMatrix::zeros(5, 2);
    assert_eq!(
        MultiGpTrainer::new(x.clone(), short, MultiGpConfig::default())
            .err()
            .unwrap()
            .code(),
        "gp.shape"
    );
    let config = MultiGpConfig {
        init: Some(vec![0.0; 3]),
        ..MultiGpConfig::default()
    };
    assert_eq!(
        MultiGpTrainer::new(x.clone(), t.clone(), config)
            .err()
            .unwrap()
            .code(),
        "gp.shape"
    );
    // A start whose objective overflows cannot train.
    let config = MultiGpConfig {
        init: Some(vec![0.0, 0.0, 0.0, 0.0, 800.0]),
        ..MultiGpConfig::default()
    };
    let mut trainer = MultiGpTrainer::new(x, t, config).unwrap();
    trainer.step(usize::MAX);
    let err = trainer.finish().unwrap_err();
    assert_eq!(err.code(), "gp.training_failed");
}
