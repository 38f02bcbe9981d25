//! The analysis on synthetic responses whose t values this test computes
//! on its own: the one-tailed test in the attribute's direction, two-sided
//! side effects, exclusion by a failed attention check, a zero-variance
//! output reported as undefined, CSV tables and well-formed SVG plots.

use std::collections::BTreeMap;
use stylefilter::motion::rng::SplitMix64;
use stylefilter::study::design::AttentionCheck;
use stylefilter::study::stats::{
    student_t_cdf, student_t_sf, student_t_two_sided, Alternative, TestResult,
};
use stylefilter::study::tables::{means_csv, participants_csv, tests_csv};
use stylefilter::study::{
    analyse, paper_design, paper_figure_svg, AnalysisOptions, ClipRef, FilterSpec, InputSpec,
    PaperFigure, Response, ResultSet, StudyDesign,
};

const PARTICIPANTS: usize = 20;

fn design() -> StudyDesign {
    let inputs: Vec<InputSpec> = ["walk", "jump <b>&"]
        .iter()
        .map(|c| InputSpec {
            id: c.to_string(),
            label: c.to_string(),
            clip: ClipRef {
                name: format!("{c}.bvh"),
                url: None,
                embedded_bvh: None,
            },
        })
        .collect();
    let filters: Vec<FilterSpec> = ["elderish", "happy"]
        .iter()
        .map(|a| FilterSpec {
            id: a.to_string(),
            attribute: a.to_string(),
            alpha: 1.5,
            link: None,
        })
        .collect();
    let mut d = paper_design(&inputs, &filters).unwrap();
    // An attention-check trial showing the walk again: "choose Feminine".
    let mut check = d.stimuli[0].clone();
    check.id = "check".into();
    check.label = "check".into();
    check.attention_check = Some(AttentionCheck {
        instruction: "For this clip choose Feminine".into(),
        scale_id: "gender".into(),
        expected_level: 4,
    });
    d.stimuli.push(check);
    d.validate().unwrap();
    d
}

const LEVELS: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];

/// Ratings per participant: random levels, with the elderish outputs one
/// level lower on age than their input (clamped) for most participants, the
/// walk+happy output copying its input exactly on every scale.
fn ratings(d: &StudyDesign) -> Vec<Response> {
    let mut rng = SplitMix64::new(20111213);
    let mut rows = Vec::new();
    for p in 0..PARTICIPANTS {
        let mut level_of: BTreeMap<(String, String), usize> = BTreeMap::new();
        for (trial, s) in d.stimuli.iter().enumerate() {
            for scale in &d.scales {
                let mut level = rng.below(5) as usize;
                if s.id.ends_with("+elderish") && scale.id == "age" {
                    let input = s.id.trim_end_matches("+elderish");
                    let base = level_of[&(input.to_string(), "age".to_string())];
                    level = if p % 4 == 3 {
                        base
                    } else {
                        base.saturating_sub(1 + (p % 2))
                    };
                }
                if s.id == "walk+happy" {
                    level = level_of[&("walk".to_string(), scale.id.clone())];
                }
                if s.id == "check" && scale.id == "gender" {
                    // Participant 5 fails the attention check.
                    level = if p == 5 { 0 } else { 4 };
                }
                level_of.insert((s.id.clone(), scale.id.clone()), level);
                rows.push(Response {
                    participant_id: format!("P{p:02}"),
                    participant_index: p as u32,
                    study_id: d.id.clone(),
                    trial_index: trial as u32,
                    stimulus_id: s.id.clone(),
                    practice: false,
                    scale: scale.id.clone(),
                    score: LEVELS[level],
                    level_index: level as u32,
                    response_time_ms: 1000.0 + trial as f64,
                    seed: 99,
                    attention_check: s.attention_check.is_some(),
                    url_params: BTreeMap::new(),
                });
            }
        }
    }
    rows
}

/// The textbook paired t, computed here without the library's helpers.
fn independent_t(
    rows: &[Response],
    input: &str,
    output: &str,
    scale: &str,
    excluded: &str,
) -> (f64, f64, usize) {
    let score = |pid: &str, st: &str| {
        rows.iter()
            .find(|r| r.participant_id == pid && r.stimulus_id == st && r.scale == scale)
            .map(|r| r.score)
            .unwrap()
    };
    let d: Vec<f64> = (0..PARTICIPANTS)
        .map(|p| format!("P{p:02}"))
        .filter(|pid| pid != excluded)
        .map(|pid| score(&pid, output) - score(&pid, input))
        .collect();
    let n = d.len() as f64;
    let m = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m / (var / n).sqrt(), m / var.sqrt(), d.len())
}

fn split_into_files(rows: &[Response]) -> Vec<ResultSet> {
    // Two files per half of the participants, with the first file repeated
    // (a CSV and a JSON of the same session): duplicates must merge.
    let half = rows.len() / 2;
    vec![
        ResultSet {
            file: "a.csv".into(),
            responses: rows[..half].to_vec(),
        },
        ResultSet {
            file: "b.json".into(),
            responses: rows[half..].to_vec(),
        },
        ResultSet {
            file: "a.json".into(),
            responses: rows[..half].to_vec(),
        },
    ]
}

#[test]
fn analysis_matches_independent_paired_t_and_excludes_failed_checks() {
    let d = design();
    let rows = ratings(&d);
    let a = analyse(&d, &split_into_files(&rows), &AnalysisOptions::default()).unwrap();
    assert_eq!(a.participants.len(), PARTICIPANTS);
    assert_eq!(a.included_participants, PARTICIPANTS - 1);
    let p05 = a
        .participants
        .iter()
        .find(|p| p.participant_id == "P05")
        .unwrap();
    assert!(p05.excluded && p05.checks_failed == 1);
    assert_eq!(a.outputs.len(), 4);
    assert_eq!(a.tested_outputs, 4);
    assert!(
        a.stimuli.iter().all(|s| s.stimulus_id != "check"),
        "checks are not analysed"
    );
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);

    for o in &a.outputs {
        let target = o.target.as_ref().unwrap();
        let (scale, alternative) = if o.attribute == "elderish" {
            ("age", Alternative::Less)
        } else {
            ("emotion", Alternative::Greater)
        };
        assert_eq!(target.scale_id, scale);
        assert_eq!(target.alternative, alternative);
        assert_eq!(target.test.n, PARTICIPANTS - 1);
        if o.stimulus_id == "walk+happy" {
            assert!(
                matches!(target.test.result, TestResult::Undefined { df: Some(df), .. } if df == 18.0)
            );
            assert!(!target.significant);
            continue;
        }
        let (t, dz, n) = independent_t(&rows, &o.input_id, &o.stimulus_id, scale, "P05");
        let TestResult::Defined {
            t: got_t, df, p, ..
        } = target.test.result
        else {
            panic!("{} target undefined", o.stimulus_id)
        };
        assert!(
            (got_t - t).abs() <= 1e-12 * t.abs(),
            "{}: t {got_t} vs {t}",
            o.stimulus_id
        );
        assert_eq!(df, (n - 1) as f64);
        let want_p = match alternative {
            Alternative::Less => student_t_cdf(t, df).unwrap(),
            _ => student_t_sf(t, df).unwrap(),
        };
        assert!(
            (p - want_p).abs() <= 1e-12,
            "{}: p {p} vs {want_p}",
            o.stimulus_id
        );
        assert!((target.test.cohens_dz.unwrap() - dz).abs() <= 1e-12);
        assert_eq!(target.significant, p < 0.05);
        // Side effects: the two other scales, two-sided.
        assert_eq!(o.side_effects.len(), 2);
        for se in &o.side_effects {
            assert_eq!(se.alternative, Alternative::TwoSided);
            let (t, _, _) = independent_t(&rows, &o.input_id, &o.stimulus_id, &se.scale_id, "P05");
            let got = se.test.result;
            assert!((got.t().unwrap() - t).abs() <= 1e-12 * t.abs().max(1.0));
            assert!((got.p().unwrap() - student_t_two_sided(t, 18.0).unwrap()).abs() <= 1e-12);
        }
    }
    // The elderish shift is built in: both elderish outputs are significant.
    for id in ["walk+elderish", "jump <b>&+elderish"] {
        let o = a.outputs.iter().find(|o| o.stimulus_id == id).unwrap();
        assert!(o.target.as_ref().unwrap().significant, "{id}");
        assert_eq!(
            o.target.as_ref().unwrap().shifted_towards.as_deref(),
            Some("Elderish")
        );
    }
    let significant = a
        .outputs
        .iter()
        .filter(|o| o.target.as_ref().unwrap().significant)
        .count();
    assert_eq!(a.significant_outputs, significant);
}

#[test]
fn conflicting_duplicates_and_foreign_rows_are_warned_about() {
    let d = design();
    let rows = ratings(&d);
    let mut changed = rows[..3].to_vec();
    changed[0].score = if changed[0].score == 1.0 { -1.0 } else { 1.0 };
    changed[1].study_id = "another-study".into();
    changed[2].stimulus_id = "not-in-design".into();
    let files = vec![
        ResultSet {
            file: "all.csv".into(),
            responses: rows,
        },
        ResultSet {
            file: "edited.csv".into(),
            responses: changed,
        },
    ];
    let a = analyse(&d, &files, &AnalysisOptions::default()).unwrap();
    assert_eq!(a.warnings.len(), 3, "{:?}", a.warnings);
    assert!(a
        .warnings
        .iter()
        .all(|w| w.starts_with("edited.csv: 1 rows")));
}

#[test]
fn tables_say_undefined_instead_of_nan() {
    let d = design();
    let a = analyse(
        &d,
        &split_into_files(&ratings(&d)),
        &AnalysisOptions::default(),
    )
    .unwrap();
    let tests = tests_csv(&a);
    assert!(!tests.to_lowercase().contains("nan"), "{tests}");
    let undefined_row = tests
        .lines()
        .find(|l| l.starts_with("walk+happy,") && l.contains(",target,"))
        .unwrap();
    assert!(
        undefined_row.ends_with("undefined: zero variance (every difference is the same)"),
        "{undefined_row}"
    );
    assert_eq!(
        tests.lines().count(),
        1 + 4 * 3,
        "header + 4 outputs x 3 scales"
    );
    let means = means_csv(&a);
    assert_eq!(
        means.lines().count(),
        1 + 6 * 3,
        "header + 6 stimuli x 3 scales"
    );
    assert_eq!(participants_csv(&a).lines().count(), 1 + PARTICIPANTS);
}

/// A small XML well-formedness check: balanced tags, quoted attributes,
/// escaped text (`<` never raw in text, `&` only as an entity).
fn assert_well_formed(svg: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    let check_text = |text: &str| {
        let mut t = text;
        while let Some(i) = t.find('&') {
            let tail = &t[i..];
            let ok = ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"]
                .iter()
                .any(|e| tail.starts_with(e));
            assert!(ok, "bare & in {text:?}");
            t = &t[i + 1..];
        }
        assert!(!text.contains('>'), "raw > in text {text:?}");
    };
    while let Some(open) = rest.find('<') {
        check_text(&rest[..open]);
        let close = rest[open..].find('>').expect("tag closes") + open;
        let tag = &rest[open + 1..close];
        assert!(!tag.contains('<'), "< inside tag {tag:?}");
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name), "closing {name}");
        } else {
            let self_closing = tag.ends_with('/');
            let body = tag.trim_end_matches('/');
            let name = body.split_whitespace().next().expect("tag name");
            // Attributes: name="value" pairs with no raw quote or < inside.
            let attrs = &body[name.len()..];
            let quotes = attrs.matches('"').count();
            assert_eq!(quotes % 2, 0, "unbalanced quotes in {tag:?}");
            for (k, part) in attrs.split('"').enumerate() {
                if k % 2 == 1 {
                    check_text(part);
                } else if !part.trim().is_empty() {
                    assert!(part.trim().ends_with('='), "attribute syntax in {tag:?}");
                }
            }
            if !self_closing {
                stack.push(name.to_string());
            }
        }
        rest = &rest[close + 1..];
    }
    assert!(rest.trim().is_empty());
    assert!(stack.is_empty(), "unclosed {stack:?}");
}

#[test]
fn paper_figures_are_well_formed_svg_with_one_arrow_per_output() {
    let d = design();
    let a = analyse(
        &d,
        &split_into_files(&ratings(&d)),
        &AnalysisOptions::default(),
    )
    .unwrap();
    for fig in [PaperFigure::GenderAge, PaperFigure::GenderEmotion] {
        let svg = paper_figure_svg(&a, &d, fig).unwrap();
        assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
        assert_well_formed(&svg);
        assert_eq!(
            svg.matches("marker-end=").count(),
            4,
            "one arrow per output"
        );
        assert!(svg.contains("jump &lt;b&gt;&amp;"), "labels are escaped");
        assert!(!svg.contains("<b>"));
        assert!(svg.contains(">Masculine<") && svg.contains(">Feminine<"));
    }
    let e = stylefilter::study::scatter_svg(&a, &d, "gender", "height", "x").unwrap_err();
    assert_eq!(e.code(), "study.plot");
}
