//! `../shared/fixtures/netlab/expmap_fixture.json` (method.md 7.4): the
//! exponential map to quaternion and matrix, the log map, Grassia's
//! reparameterisation and the unwrapped sweep through pi.
//!
//! Tolerances: 1e-15 absolute on quaternions and matrices (entries are at
//! most 1; the fixture prints shortest round-trip doubles, so we match its
//! arithmetic to a few ulps), 1e-13 on vectors up to |v| = pi.

use crate::common;

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde_json::Value;
use stylefilter::motion::rotation::{
    exp_to_matrix, exp_to_quaternion, log_from_matrix, log_from_quaternion, reparameterize,
    unwrap_track, SERIES_THRESHOLD,
};

fn fixture() -> Option<Value> {
    let shared = common::shared_dir()?;
    let path = shared.join("fixtures/netlab/expmap_fixture.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Some(serde_json::from_str(&text).expect("fixture is JSON"))
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn vec3(v: &Value) -> Vector3<f64> {
    Vector3::from_column_slice(&floats(v))
}

fn assert_close(got: &[f64], expected: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), expected.len(), "{what}");
    for (g, e) in got.iter().zip(expected) {
        assert!(
            (g - e).abs() <= tol,
            "{what}: got {got:?}, expected {expected:?}"
        );
    }
}

#[test]
fn expmap_cases_match_quaternion_matrix_log_and_reparameterisation() {
    let Some(fx) = fixture() else { return };
    assert_eq!(
        fx["small_angle_threshold"].as_f64().unwrap(),
        SERIES_THRESHOLD
    );
    let cases = fx["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 11);
    for case in cases {
        let v = vec3(&case["v"]);
        let what = format!("v = {v:?}");
        assert!(
            (v.norm() - case["theta"].as_f64().unwrap()).abs() <= 1e-15,
            "{what}"
        );

        let q = exp_to_quaternion(&v);
        assert_close(
            &[q.w, q.i, q.j, q.k],
            &floats(&case["quat_wxyz"]),
            1e-15,
            &what,
        );

        let r = exp_to_matrix(&v).into_inner();
        let row_major: Vec<f64> = (0..3)
            .flat_map(|i| (0..3).map(move |j| r[(i, j)]))
            .collect();
        assert_close(&row_major, &floats(&case["R_rowmajor"]), 1e-15, &what);

        let expected_log = vec3(&case["log_of_exp"]);
        assert_close(
            log_from_quaternion(&q).as_slice(),
            expected_log.as_slice(),
            1e-13,
            &what,
        );
        // Through the matrix (Shepperd) the same vector comes back, except at
        // exactly pi where +pi n and -pi n are the same rotation.
        let via_matrix = log_from_matrix(&r);
        let same_or_antipodal = (via_matrix - expected_log).amax() <= 1e-12
            || ((v.norm() - std::f64::consts::PI).abs() < 1e-12
                && (via_matrix + expected_log).amax() <= 1e-12);
        assert!(same_or_antipodal, "{what}: via matrix {via_matrix:?}");

        let expected_reparam = vec3(&case["reparam_if_norm_gt_pi"]);
        assert_close(
            reparameterize(&v).as_slice(),
            expected_reparam.as_slice(),
            1e-13,
            &what,
        );
    }
}

#[test]
fn sweep_through_pi_jumps_raw_and_is_continuous_unwrapped() {
    let Some(fx) = fixture() else { return };
    let axis = vec3(&fx["sweep_axis"]);
    let angles = floats(&fx["sweep_angles"]);
    let raw_expected: Vec<Vector3<f64>> = fx["sweep_log_raw"]
        .as_array()
        .unwrap()
        .iter()
        .map(vec3)
        .collect();
    let unwrapped_expected: Vec<Vector3<f64>> = fx["sweep_unwrapped"]
        .as_array()
        .unwrap()
        .iter()
        .map(vec3)
        .collect();

    let mut track: Vec<Vector3<f64>> = angles
        .iter()
        .map(|&a| {
            let q = UnitQuaternion::from_quaternion(Quaternion::from_parts(
                (0.5 * a).cos(),
                axis * (0.5 * a).sin(),
            ));
            log_from_quaternion(&q)
        })
        .collect();
    for (got, expected) in track.iter().zip(&raw_expected) {
        assert_close(got.as_slice(), expected.as_slice(), 1e-12, "raw log");
    }
    unwrap_track(&mut track);
    for (got, expected) in track.iter().zip(&unwrapped_expected) {
        assert_close(got.as_slice(), expected.as_slice(), 1e-12, "unwrapped");
    }
    // Same result starting from the raw fixture values themselves.
    let mut from_raw = raw_expected.clone();
    unwrap_track(&mut from_raw);
    for (got, expected) in from_raw.iter().zip(&unwrapped_expected) {
        assert_close(
            got.as_slice(),
            expected.as_slice(),
            1e-12,
            "unwrapped from raw",
        );
    }
}
