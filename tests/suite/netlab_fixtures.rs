//! Loading the NETLAB fixtures (`../shared/fixtures/netlab/`, see its README
//! and method.md §7.1) for the tests that compare against them.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use stylefilter::gp::{GpModel, GpParams, Prior, ScgOptions, Widths};

pub fn fixtures_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/fixtures/netlab"
    ));
    if dir.is_dir() {
        return Some(dir);
    }
    if crate::common::under_ci() {
        panic!("NETLAB fixtures missing at {} (CI is set)", dir.display());
    }
    eprintln!(
        "note: {} missing; NETLAB fixture test skipped",
        dir.display()
    );
    None
}

/// Header and numeric rows of a plain CSV (no quoting in these files).
pub fn read_csv(path: &PathBuf) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines
        .next()
        .expect("csv header")
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .unwrap_or_else(|e| panic!("{v}: {e}"))
                })
                .collect()
        })
        .collect();
    (header, rows)
}

pub fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let c = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| r[c]).collect()
}

pub fn inputs(header: &[String], rows: &[Vec<f64>]) -> DMatrix<f64> {
    let cols: Vec<Vec<f64>> = (1..=5)
        .map(|l| column(header, rows, &format!("x{l}")))
        .collect();
    DMatrix::from_fn(rows.len(), 5, |i, l| cols[l][i])
}

pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// Relative deviation, absolute below magnitude 1.
pub fn rel_dev(actual: f64, expected: f64) -> f64 {
    (actual - expected).abs() / expected.abs().max(1.0)
}

pub fn close(actual: f64, expected: f64, rel: f64) -> bool {
    (actual - expected).abs() <= rel * expected.abs().max(1.0)
}

pub fn assert_all_close(actual: &[f64], expected: &[f64], rel: f64, what: &str) {
    assert_eq!(actual.len(), expected.len(), "{what}: length");
    for (i, (a, e)) in actual.iter().zip(expected).enumerate() {
        assert!(
            close(*a, *e, rel),
            "{what}[{i}]: {a:e} vs NETLAB {e:e} (tol {rel:e})"
        );
    }
}

pub struct Fixtures {
    pub dir: PathBuf,
    pub json: Value,
    pub x_train: DMatrix<f64>,
    pub t_train: DVector<f64>,
    pub test_header: Vec<String>,
    pub test_rows: Vec<Vec<f64>>,
}

pub fn load() -> Option<Fixtures> {
    let dir = fixtures_dir()?;
    let text = std::fs::read_to_string(dir.join("netlab_gp_scg_fixtures.json")).expect("json");
    let json: Value = serde_json::from_str(&text).expect("fixture json parses");
    let (h, rows) = read_csv(&dir.join("gp_train.csv"));
    let x_train = inputs(&h, &rows);
    let t_train = DVector::from_vec(column(&h, &rows, "t"));
    let (test_header, test_rows) = read_csv(&dir.join("gp_test.csv"));
    Some(Fixtures {
        dir,
        json,
        x_train,
        t_train,
        test_header,
        test_rows,
    })
}

pub fn case<'a>(f: &'a Fixtures, name: &str) -> &'a Value {
    f.json["gp_cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no case {name}"))
}

pub fn prior_of(name: &str) -> Prior {
    if name.contains("prior1") {
        Prior::Gaussian {
            mean: 0.0,
            var: 1.0,
        }
    } else {
        Prior::None
    }
}

pub fn model(f: &Fixtures, w: &[f64], prior: Prior) -> GpModel {
    let params = GpParams::from_packed(w, 5, Widths::Ard).unwrap();
    GpModel::new(f.x_train.clone(), f.t_train.clone(), params, prior).unwrap()
}

pub fn scg_options(c: &Value) -> ScgOptions {
    let o = floats(&c["options_in"]);
    ScgOptions {
        tol_x: o[1],
        tol_f: o[2],
        max_cycles: o[13] as usize,
        rel_tol_f: 0.0,
    }
}
