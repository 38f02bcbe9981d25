//! MGPM against `shared/fixtures/netlab/mgpm_fixture.json` (method.md §7.3):
//! objective and analytic gradient at the fixture's two points, and the
//! toy pipeline's synthesis compared loosely (it depends on the
//! optimisation path).

use nalgebra::DMatrix;
use serde_json::Value;
use std::path::PathBuf;
use stylefilter::align::mgpm::{
    mean_style, predict_poses, synthesize, MeanMotions, MgpmData, MgpmModel, MgpmObjective, Priors,
};
use stylefilter::gp::{Scg, ScgOptions};

fn shared_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared"));
    if dir.join("fixtures/netlab/mgpm_fixture.json").exists() {
        return Some(dir);
    }
    if crate::common::under_ci() {
        panic!(
            "../shared/fixtures/netlab is missing (needed in CI): {}",
            dir.display()
        );
    }
    eprintln!(
        "note: {} missing; skipping MGPM fixture test",
        dir.display()
    );
    None
}

struct Fixture {
    json: Value,
    motions: Vec<DMatrix<f64>>,
    groups: Vec<usize>,
}

fn load() -> Option<Fixture> {
    let dir = shared_dir()?.join("fixtures/netlab");
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("mgpm_fixture.json")).unwrap())
            .unwrap();
    let csv = std::fs::read_to_string(dir.join("mgpm_train.csv")).unwrap();
    // motion,group,t,y1,y2,y3 with motions numbered from 1 in order.
    let mut rows: Vec<(usize, usize, Vec<f64>)> = Vec::new();
    for line in csv.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let fields: Vec<&str> = line.split(',').collect();
        let motion: usize = fields[0].parse().unwrap();
        let group = if fields[1] == "B" { 0 } else { 1 };
        let y: Vec<f64> = fields[3..].iter().map(|f| f.parse().unwrap()).collect();
        rows.push((motion - 1, group, y));
    }
    let count = rows.iter().map(|r| r.0).max().unwrap() + 1;
    let mut motions = Vec::new();
    let mut groups = Vec::new();
    for m in 0..count {
        let mine: Vec<&(usize, usize, Vec<f64>)> = rows.iter().filter(|r| r.0 == m).collect();
        groups.push(mine[0].1);
        motions.push(DMatrix::from_fn(mine.len(), mine[0].2.len(), |t, d| {
            mine[t].2[d]
        }));
    }
    Some(Fixture {
        json,
        motions,
        groups,
    })
}

fn vec_of(json: &Value, key: &str) -> Vec<f64> {
    json[key]
        .as_array()
        .unwrap_or_else(|| panic!("fixture key {key}"))
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

fn objective(fixture: &Fixture) -> MgpmObjective {
    let data = MgpmData::new(&fixture.motions, &fixture.groups, 1).unwrap();
    let priors = Priors {
        style_weight: fixture.json["style_prior"].as_f64().unwrap(),
        kappa2: fixture.json["kappa2"].as_f64().unwrap(),
    };
    MgpmObjective::new(data, fixture.json["ds"].as_u64().unwrap() as usize, priors)
}

#[test]
fn data_mean_matches_fixture_within_1e_15() {
    let Some(fixture) = load() else { return };
    let data = MgpmData::new(&fixture.motions, &fixture.groups, 1).unwrap();
    assert_eq!(data.frames_per_motion, vec![20, 22, 18, 24]);
    for (ours, theirs) in data.mean.iter().zip(vec_of(&fixture.json, "data_mean")) {
        assert!((ours - theirs).abs() < 1e-15, "{ours} vs {theirs}");
    }
}

#[test]
fn objective_and_gradient_match_fixture_points_within_1e_8() {
    let Some(fixture) = load() else { return };
    let mut objective = objective(&fixture);
    for (point, f_key, g_key) in [
        ("p_init", "f_init", "grad_init"),
        ("p_generic", "f_generic", "grad_generic"),
    ] {
        let params = vec_of(&fixture.json, point);
        assert_eq!(params.len(), objective.layout.len());
        let value = objective.value(&params);
        let expected = fixture.json[f_key].as_f64().unwrap();
        assert!(
            (value - expected).abs() < 1e-8,
            "{f_key}: {value} vs {expected}"
        );
        let mut grad = vec![0.0; params.len()];
        objective.gradient(&params, &mut grad);
        for (i, (ours, theirs)) in grad.iter().zip(vec_of(&fixture.json, g_key)).enumerate() {
            assert!(
                (ours - theirs).abs() < 1e-8,
                "{g_key}[{i}]: {ours} vs {theirs}"
            );
        }
    }
}

/// mgpm_synth.csv: t, phase, qB1..3, qA1..3, dq1..3.
fn synth_csv() -> Option<Vec<Vec<f64>>> {
    let dir = shared_dir()?.join("fixtures/netlab");
    let csv = std::fs::read_to_string(dir.join("mgpm_synth.csv")).unwrap();
    Some(
        csv.lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|f| f.parse().unwrap()).collect())
            .collect(),
    )
}

fn model_at(fixture: &Fixture, params: Vec<f64>) -> MgpmModel {
    let mut objective = objective(fixture);
    let value = objective.value(&params);
    MgpmModel {
        data: objective.data().clone(),
        layout: objective.layout,
        priors: objective.priors,
        params,
        objective: value,
    }
}

/// Largest |ours − fixture| over the q_B, q_A and Δq columns.
fn synth_gap(ours: &MeanMotions, rows: &[Vec<f64>]) -> f64 {
    // method.md §2 gives T_syn = round(2π/Δθ_syn) = round(21.01) = 21; the
    // fixture's generator wrote 20 rows. Rows 0..19 agree on the phases.
    assert_eq!(ours.phase_rad.len(), 21, "T_syn");
    assert_eq!(rows.len(), 20);
    let mut gap: f64 = 0.0;
    for (t, row) in rows.iter().enumerate() {
        gap = gap.max((ours.phase_rad[t] - row[1]).abs());
        for d in 0..3 {
            gap = gap.max((ours.q_b[(t, d)] - row[2 + d]).abs());
            gap = gap.max((ours.q_a[(t, d)] - row[5 + d]).abs());
            gap = gap.max((ours.dq[(t, d)] - row[8 + d]).abs());
        }
    }
    gap
}

#[test]
fn synthesis_at_fixture_final_params_matches_synth_csv_within_1e_9() {
    let Some(fixture) = load() else { return };
    let Some(rows) = synth_csv() else { return };
    let model = model_at(&fixture, vec_of(&fixture.json, "p_final"));
    assert!((model.objective - fixture.json["f_final"].as_f64().unwrap()).abs() < 1e-6);
    let ours = synthesize(&model, 0, 1).unwrap();
    let gap = synth_gap(&ours, &rows);
    assert!(gap < 1e-9, "gap {gap}");
    let ratio = fixture.json["fps_ratio_A_over_B"].as_f64().unwrap();
    assert!((ours.step_ratio - ratio).abs() < 1e-12);
    // The kernel is linear in ξ*: the mean-style motion is the mean of the
    // per-motion reconstructions.
    let xi_b = mean_style(&model, 0).unwrap();
    let mean_of = (predict_poses(&model, model.xi(0), &ours.phase_rad).unwrap()
        + predict_poses(&model, model.xi(1), &ours.phase_rad).unwrap())
        * 0.5;
    let direct = predict_poses(&model, &xi_b, &ours.phase_rad).unwrap();
    assert!((mean_of - direct).amax() < 1e-12);
}

/// Our SCG from p_init with the fixture's settings (joint SCG, no gauge,
/// 400 cycles, tol 1e-6/1e-8). Rounding differences grow along a long
/// run: the first 20 cycles match within 1e-9 relative; the end point is a
/// different local optimum (we reach L = −775.9, the fixture −732.8), so
/// we ask for an objective at least as low (1e-3 relative slack) and the
/// synthesised motions within 5e-2 absolute (measured 0.032; the toy
/// motions span about ±1).
#[test]
fn joint_scg_from_p_init_reproduces_fixture_run_loosely() {
    let Some(fixture) = load() else { return };
    let Some(rows) = synth_csv() else { return };
    let mut objective = objective(&fixture);
    let options = ScgOptions {
        tol_x: 1e-6,
        tol_f: 1e-8,
        max_cycles: 400,
        rel_tol_f: 0.0,
    };
    let mut scg = Scg::new(&mut objective, vec_of(&fixture.json, "p_init"), options).with_log();
    scg.run(&mut objective);
    let flog: Vec<f64> = scg.log.as_ref().unwrap().iter().map(|c| c.f_now).collect();
    let theirs = vec_of(&fixture.json, "flog");
    // The first 20 cycles follow NETLAB's path (about 2.5e-10 relative
    // here); after about 25 the rounding differences have grown and the
    // paths part.
    for k in 0..20 {
        let rel = (flog[k] - theirs[k]).abs() / theirs[k].abs();
        assert!(rel < 1e-9, "flog[{k}]: {} vs {}", flog[k], theirs[k]);
    }
    let f_final = scg.f_final();
    let expected = fixture.json["f_final"].as_f64().unwrap();
    let model = model_at(&fixture, scg.x().to_vec());
    let gap = synth_gap(&synthesize(&model, 0, 1).unwrap(), &rows);
    assert!(
        f_final <= expected + 1e-3 * expected.abs(),
        "{f_final} vs {expected}"
    );
    assert!(gap < 5e-2, "gap {gap}");
}
