//! Every case of `../shared/fixtures/stats/ttest_fixtures.json` (SciPy 1.17.1
//! `ttest_rel`, `ttest_ind(equal_var=False)`, `t.cdf`/`t.sf`) reproduced by
//! `stylefilter::study::stats` to 1e-10, absolute and relative, including
//! the zero-variance case where SciPy gives NaN and we must say "undefined".

use crate::common;

use serde_json::Value;
use std::path::PathBuf;
use stylefilter::study::stats::{
    mean, paired_t_test, sample_variance, student_t_cdf, student_t_sf, welch_t_test, Alternative,
    TestResult, UndefinedReason,
};

const TOL: f64 = 1e-10;

/// Largest absolute and relative error seen, printed for the record.
static WORST: std::sync::Mutex<(f64, f64)> = std::sync::Mutex::new((0.0, 0.0));

fn fixture() -> Option<Value> {
    let path = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/fixtures/stats/ttest_fixtures.json"
    ));
    match std::fs::read_to_string(&path) {
        Ok(text) => Some(serde_json::from_str(&text).expect("fixture is valid JSON")),
        Err(e) if common::under_ci() => {
            panic!(
                "CI is set but the fixture {} is missing: {e}",
                path.display()
            )
        }
        Err(e) => {
            eprintln!(
                "note: skipping, fixture {} not readable: {e}",
                path.display()
            );
            None
        }
    }
}

/// |got - want| <= 1e-10 and, for values away from zero, also relative.
fn assert_close(what: &str, got: f64, want: f64) {
    let abs = (got - want).abs();
    if let Ok(mut worst) = WORST.lock() {
        worst.0 = worst.0.max(abs);
        if want.abs() > 1e-300 {
            worst.1 = worst.1.max(abs / want.abs());
        }
    }
    assert!(
        abs <= TOL,
        "{what}: got {got:e}, want {want:e} (abs err {abs:e})"
    );
    if want.abs() > 1e-300 {
        let rel = abs / want.abs();
        assert!(
            rel <= TOL,
            "{what}: got {got:e}, want {want:e} (rel err {rel:e})"
        );
    }
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn check_paired(name: &str, case: &Value, key: &str, alternative: Alternative) {
    let input = numbers(&case["input"]);
    let output = numbers(&case["output"]);
    let want = &case[key];
    let got = paired_t_test(&input, &output, alternative);
    assert_eq!(got.n, case["n"].as_u64().unwrap() as usize, "{name} n");
    match (want["t"].as_f64(), got.result) {
        (
            Some(t),
            TestResult::Defined {
                t: gt,
                df,
                p,
                alternative: ga,
            },
        ) => {
            assert_eq!(ga, alternative);
            assert_close(&format!("{name} {key} t"), gt, t);
            assert_close(&format!("{name} {key} p"), p, want["p"].as_f64().unwrap());
            assert_close(
                &format!("{name} {key} df"),
                df,
                want["df"].as_f64().unwrap(),
            );
        }
        (None, TestResult::Undefined { reason, df }) => {
            assert!(want["p"].is_null(), "{name} {key}: p must be null too");
            assert_eq!(reason, UndefinedReason::ZeroVariance, "{name} {key}");
            assert_close(
                &format!("{name} {key} df"),
                df.expect("paired df exists without variance"),
                want["df"].as_f64().unwrap(),
            );
        }
        (want_t, got) => panic!("{name} {key}: want t {want_t:?}, got {got:?}"),
    }
}

#[test]
fn paired_welch_and_dz_match_scipy_for_every_case() {
    let Some(fx) = fixture() else { return };
    let cases = fx["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), 5, "fixture has five cases");
    let mut undefined_seen = 0;
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let input = numbers(&case["input"]);
        let output = numbers(&case["output"]);
        let diffs: Vec<f64> = output.iter().zip(&input).map(|(o, i)| o - i).collect();
        assert_close(
            &format!("{name} mean_input"),
            mean(&input).unwrap(),
            case["mean_input"].as_f64().unwrap(),
        );
        assert_close(
            &format!("{name} mean_output"),
            mean(&output).unwrap(),
            case["mean_output"].as_f64().unwrap(),
        );
        assert_close(
            &format!("{name} mean_diff"),
            mean(&diffs).unwrap(),
            case["mean_diff"].as_f64().unwrap(),
        );
        assert_close(
            &format!("{name} sd_diff"),
            sample_variance(&diffs).unwrap().sqrt(),
            case["sd_diff"].as_f64().unwrap(),
        );

        check_paired(name, case, "ttest_rel_less", Alternative::Less);
        check_paired(name, case, "ttest_rel_greater", Alternative::Greater);
        check_paired(name, case, "ttest_rel_two-sided", Alternative::TwoSided);

        let dz = paired_t_test(&input, &output, Alternative::TwoSided).cohens_dz;
        match case["cohens_dz"].as_f64() {
            Some(want) => assert_close(&format!("{name} dz"), dz.expect("dz defined"), want),
            None => {
                assert_eq!(dz, None, "{name}: dz undefined");
                undefined_seen += 1;
            }
        }

        let welch = welch_t_test(&input, &output, Alternative::TwoSided);
        let want = &case["welch_two_sided"];
        match (want["t"].as_f64(), welch) {
            (Some(t), TestResult::Defined { t: gt, df, p, .. }) => {
                assert_close(&format!("{name} welch t"), gt, t);
                assert_close(&format!("{name} welch p"), p, want["p"].as_f64().unwrap());
                assert_close(
                    &format!("{name} welch df"),
                    df,
                    want["df"].as_f64().unwrap(),
                );
            }
            // SciPy's Welch df of 1.0 here is 0/0 turned into a number by its
            // NaN handling, not a degree of freedom; we report none.
            (None, TestResult::Undefined { reason, .. }) => {
                assert_eq!(reason, UndefinedReason::ZeroVariance, "{name} welch")
            }
            (want_t, got) => panic!("{name} welch: want t {want_t:?}, got {got:?}"),
        }
    }
    assert_eq!(undefined_seen, 1, "the tie_heavy case is undefined");
    report();
}

fn report() {
    if let Ok(worst) = WORST.lock() {
        eprintln!("worst error so far: abs {:e}, rel {:e}", worst.0, worst.1);
    }
}

#[test]
fn student_t_cdf_and_sf_match_scipy() {
    let Some(fx) = fixture() else { return };
    let rows = fx["student_t"].as_array().expect("student_t");
    assert!(rows.len() >= 9);
    for row in rows {
        let t = row["t"].as_f64().unwrap();
        let df = row["df"].as_f64().unwrap();
        let cdf = student_t_cdf(t, df).expect("cdf defined");
        let sf = student_t_sf(t, df).expect("sf defined");
        assert_close(
            &format!("cdf({t}, {df})"),
            cdf,
            row["cdf"].as_f64().unwrap(),
        );
        assert_close(&format!("sf({t}, {df})"), sf, row["sf"].as_f64().unwrap());
    }
    report();
}

/// The same fixture numbers through the whole analysis: each case becomes a
/// one-input, one-output study whose filter attribute picks the scale and
/// tail, so the attribute-to-direction mapping is pinned too.
#[test]
fn analysis_reproduces_fixture_tests_through_attribute_directions() {
    use std::collections::BTreeMap;
    use stylefilter::study::{
        analyse, paper_design, AnalysisOptions, ClipRef, FilterSpec, InputSpec, Response, ResultSet,
    };
    let Some(fx) = fixture() else { return };
    // (case, attribute, scale it must pick, fixture key of the expected tail)
    let plan = [
        (
            "elderish_filter_age_shift",
            "elderish",
            "age",
            "ttest_rel_less",
        ),
        (
            "masculine_filter_gender_shift",
            "masculine",
            "gender",
            "ttest_rel_less",
        ),
        ("no_effect", "sad", "emotion", "ttest_rel_less"),
        ("small_sample", "childish", "age", "ttest_rel_greater"),
        ("tie_heavy", "happy", "emotion", "ttest_rel_greater"),
    ];
    for (name, attribute, scale_id, key) in plan {
        let case = fx["cases"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .unwrap();
        let (input, output) = (numbers(&case["input"]), numbers(&case["output"]));
        let inputs = [InputSpec {
            id: "walk".into(),
            label: "walk".into(),
            clip: ClipRef {
                name: "walk.bvh".into(),
                url: None,
                embedded_bvh: None,
            },
        }];
        let filters = [FilterSpec {
            id: "f".into(),
            attribute: attribute.into(),
            alpha: 1.5,
            link: None,
        }];
        let design = paper_design(&inputs, &filters).unwrap();
        let mut rows = Vec::new();
        for (p, (i, o)) in input.iter().zip(&output).enumerate() {
            for (stimulus, v) in [("walk", *i), ("walk+f", *o)] {
                for scale in &design.scales {
                    let score = if scale.id == scale_id { v } else { 0.0 };
                    rows.push(Response {
                        participant_id: format!("p{p}"),
                        participant_index: p as u32,
                        study_id: design.id.clone(),
                        trial_index: 0,
                        stimulus_id: stimulus.into(),
                        practice: false,
                        scale: scale.id.clone(),
                        score,
                        level_index: ((score + 1.0) * 2.0) as u32,
                        response_time_ms: 1.0,
                        seed: 0,
                        attention_check: false,
                        url_params: BTreeMap::new(),
                    });
                }
            }
        }
        let sets = [ResultSet {
            file: format!("{name}.csv"),
            responses: rows,
        }];
        let analysis = analyse(&design, &sets, &AnalysisOptions::default()).unwrap();
        let target = analysis.outputs[0]
            .target
            .as_ref()
            .expect("attribute names a scale");
        assert_eq!(target.scale_id, scale_id, "{name}");
        let want = &case[key];
        match (want["t"].as_f64(), target.test.result) {
            (Some(t), TestResult::Defined { t: gt, p, df, .. }) => {
                assert_close(&format!("{name} analysis t"), gt, t);
                assert_close(
                    &format!("{name} analysis p"),
                    p,
                    want["p"].as_f64().unwrap(),
                );
                assert_close(
                    &format!("{name} analysis df"),
                    df,
                    want["df"].as_f64().unwrap(),
                );
                let dz = case["cohens_dz"].as_f64().unwrap();
                assert_close(
                    &format!("{name} analysis dz"),
                    target.test.cohens_dz.unwrap(),
                    dz,
                );
                assert_eq!(
                    target.significant,
                    want["p"].as_f64().unwrap() < 0.05,
                    "{name}"
                );
            }
            (None, TestResult::Undefined { reason, .. }) => {
                assert_eq!(reason, UndefinedReason::ZeroVariance);
                assert!(!target.significant);
            }
            (w, g) => panic!("{name}: want t {w:?}, got {g:?}"),
        }
    }
}
