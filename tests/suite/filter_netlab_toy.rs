//! The NETLAB end-to-end toy's GP stage (method.md §4.7, §7.3): three
//! NETLAB GPs `q_B → Δq_d` trained by our SCG on the fixture's mean
//! motions (`mgpm_synth.csv`), then the filter `q_out = q_in + f_A(q_in)`
//! on motion 1 (`filter_motion1.csv`, α = 1). The GPs start from NETLAB's
//! all-zero log-parameters with 100 SCG cycles at 1e-4 tolerances, as the
//! fixture's did; the fixture asks for a loose comparison, so: training
//! error per dimension within 1e-3 relative, f_A(q_in) and q_out within
//! 1e-3 absolute (the toy's deltas are about 0.1-0.5).

use nalgebra::DMatrix;
use stylefilter::gp::{MultiGpConfig, MultiGpTrainer};

use crate::netlab_fixtures;

use netlab_fixtures::{fixtures_dir, read_csv};

fn columns(rows: &[Vec<f64>], first: usize) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), 3, |r, c| rows[r][first + c])
}

#[test]
fn gp_stage_on_fixture_mean_motions_reproduces_filter_motion1_loosely() {
    let Some(dir) = fixtures_dir() else { return };
    let (_, synth) = read_csv(&dir.join("mgpm_synth.csv"));
    let (_, motion1) = read_csv(&dir.join("filter_motion1.csv"));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("mgpm_fixture.json")).unwrap())
            .unwrap();
    // mgpm_synth.csv: t, phase, qB1..3, qA1..3, dq1..3.
    let (q_b, dq) = (columns(&synth, 2), columns(&synth, 8));
    let mut trainer = MultiGpTrainer::new(q_b, dq, MultiGpConfig::default()).unwrap();
    while !trainer.step(10).finished {}
    let (model, _) = trainer.finish().unwrap();

    let errs_fixture: Vec<f64> = json["gp_err_per_dim"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let mut report = Vec::new();
    for (d, params) in model.params().iter().enumerate() {
        report.push(format!(
            "dim {d}: ours {:?} fixture {}",
            params.packed(),
            json["gp_params_per_dim"][d]
        ));
    }
    // filter_motion1.csv: t, qin1..3, f1..3, qout1..3.
    let q_in = columns(&motion1, 1);
    let (mean, _var) = model.predict(&q_in).unwrap();
    let mut worst_f: f64 = 0.0;
    let mut worst_out: f64 = 0.0;
    for (r, row) in motion1.iter().enumerate() {
        for d in 0..3 {
            worst_f = worst_f.max((mean[(r, d)] - row[4 + d]).abs());
            worst_out = worst_out.max((q_in[(r, d)] + mean[(r, d)] - row[7 + d]).abs());
        }
    }
    let errs = model.errors().unwrap();
    let summary = format!(
        "error per dim ours {errs:?} fixture {errs_fixture:?}; worst |f_A - fixture| \
         {worst_f:.3e}, |q_out - fixture| {worst_out:.3e}\n{}",
        report.join("\n")
    );
    eprintln!("{summary}");
    assert_eq!(errs.len(), 3, "{summary}");
    assert_eq!(errs_fixture.len(), 3, "{summary}");
    for (ours, fixture) in errs.iter().zip(&errs_fixture) {
        assert!(((ours - fixture) / fixture).abs() < 1e-3, "{summary}");
    }
    assert!(worst_f < 1e-3, "{summary}");
    assert!(worst_out < 1e-3, "{summary}");
}
