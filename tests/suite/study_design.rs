//! The paper's 42-stimulus study (6 inputs x 6 filters + 6 inputs) is
//! generated correctly, orders are deterministic permutations with practice
//! first, the Latin square is balanced, and designs survive JSON.

use std::collections::BTreeSet;
use stylefilter::study::design::{AttentionCheck, DESIGN_VERSION, PAPER_ALPHA};
use stylefilter::study::order::williams_period;
use stylefilter::study::{
    order_for_participant, paper_design, ClipRef, FilterSpec, InputSpec, Ordering, Stimulus,
    StimulusKind, StudyDesign, StudyError,
};

const CONTENTS: [&str; 6] = ["walk", "run", "jump", "kick", "pick", "dance"];
const ATTRIBUTES: [&str; 6] = [
    "masculine",
    "feminine",
    "elderish",
    "childish",
    "sad",
    "happy",
];

fn paper() -> StudyDesign {
    let inputs: Vec<InputSpec> = CONTENTS
        .iter()
        .map(|c| InputSpec {
            id: c.to_string(),
            label: c.to_string(),
            clip: ClipRef {
                name: format!("dataset-1_{c}_normal_001.bvh"),
                url: Some(format!("https://example.org/{c}.bvh")),
                embedded_bvh: None,
            },
        })
        .collect();
    let filters: Vec<FilterSpec> = ATTRIBUTES
        .iter()
        .map(|a| FilterSpec {
            id: format!("f-{a}"),
            attribute: a.to_string(),
            alpha: PAPER_ALPHA,
            link: Some(format!("sf1.{a}")),
        })
        .collect();
    paper_design(&inputs, &filters).expect("paper design validates")
}

#[test]
fn paper_design_has_6_inputs_and_36_outputs_at_alpha_1_5() {
    let d = paper();
    assert_eq!(d.version, DESIGN_VERSION);
    assert_eq!(d.stimuli.len(), 42);
    assert_eq!(d.scales.len(), 3);
    let ids: BTreeSet<&str> = d.stimuli.iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids.len(), 42, "ids are unique");
    let inputs: Vec<&Stimulus> = d
        .stimuli
        .iter()
        .filter(|s| matches!(s.kind, StimulusKind::Input { .. }))
        .collect();
    assert_eq!(inputs.len(), 6);
    for content in CONTENTS {
        for attr in ATTRIBUTES {
            let s = d
                .stimulus(&format!("{content}+f-{attr}"))
                .expect("every input x filter exists");
            match &s.kind {
                StimulusKind::Filtered {
                    input_id,
                    attribute,
                    alpha,
                    filter_link,
                    ..
                } => {
                    assert_eq!(input_id, content);
                    assert_eq!(attribute, attr);
                    assert_eq!(*alpha, 1.5);
                    assert_eq!(filter_link.as_deref(), Some(format!("sf1.{attr}").as_str()));
                }
                other => panic!("{content}+{attr} is {other:?}"),
            }
        }
    }
    for s in &d.scales {
        assert_eq!(s.scores, vec![-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(s.levels.len(), 5);
    }
    // Every filter attribute names exactly one end of exactly one scale.
    for attr in ATTRIBUTES {
        let hits = d
            .scales
            .iter()
            .filter(|s| s.end_for(attr).is_some())
            .count();
        assert_eq!(hits, 1, "{attr}");
    }
}

fn is_permutation(order: &[usize], n: usize) -> bool {
    let mut sorted = order.to_vec();
    sorted.sort_unstable();
    sorted == (0..n).collect::<Vec<_>>()
}

#[test]
fn random_order_is_a_seeded_permutation_with_practice_first() {
    let mut d = paper();
    for k in 0..2 {
        let mut practice = d.stimuli[k].clone();
        practice.id = format!("practice-{k}");
        practice.practice = true;
        d.stimuli.push(practice);
    }
    d.validate().unwrap();
    let a = order_for_participant(&d, 0, 12345);
    assert!(is_permutation(&a, 44));
    assert_eq!(&a[..2], &[42, 43], "practice trials first, in listed order");
    assert_eq!(
        a,
        order_for_participant(&d, 7, 12345),
        "same seed, same order"
    );
    let b = order_for_participant(&d, 0, 12346);
    assert_ne!(a, b, "another seed, another order");
    assert!(is_permutation(&b, 44));
    // Over many seeds every stimulus appears first among the main trials.
    let firsts: BTreeSet<usize> = (0..2000)
        .map(|seed| order_for_participant(&d, 0, seed)[2])
        .collect();
    assert_eq!(firsts.len(), 42);
}

#[test]
fn latin_square_order_balances_position_and_carry_over_over_42_participants() {
    let mut d = paper();
    d.ordering = Ordering::LatinSquare;
    let n = 42;
    assert_eq!(williams_period(n), 42);
    let orders: Vec<Vec<usize>> = (0..n as u32)
        .map(|p| order_for_participant(&d, p, 0))
        .collect();
    let mut position_counts = vec![vec![0usize; n]; n];
    let mut follow_counts = vec![vec![0usize; n]; n];
    for o in &orders {
        assert!(is_permutation(o, n));
        for (pos, &s) in o.iter().enumerate() {
            position_counts[s][pos] += 1;
        }
        for w in o.windows(2) {
            follow_counts[w[0]][w[1]] += 1;
        }
    }
    assert!(
        position_counts.iter().flatten().all(|&c| c == 1),
        "each stimulus once per position"
    );
    for (a, row) in follow_counts.iter().enumerate() {
        for (b, &c) in row.iter().enumerate() {
            assert_eq!(c, usize::from(a != b), "{a} -> {b}");
        }
    }
    assert_eq!(
        order_for_participant(&d, 42, 0),
        orders[0],
        "participant 42 reuses row 0"
    );
}

#[test]
fn design_round_trips_through_json_and_rejects_dangling_references() {
    let d = paper();
    let back = StudyDesign::from_json("d.json", &d.to_json()).unwrap();
    assert_eq!(back, d);
    assert!(
        d.to_json().contains("\"minWatchSecs\""),
        "camelCase field names"
    );

    let mut bad = d.clone();
    if let StimulusKind::Filtered { input_id, .. } = &mut bad.stimuli[10].kind {
        *input_id = "nope".into();
    }
    let e = bad.validate().unwrap_err();
    assert_eq!(e.code(), "study.design");

    let check = |level| AttentionCheck {
        instruction: "choose Happy-looking".into(),
        scale_id: "emotion".into(),
        expected_level: level,
    };
    let mut bad = d.clone();
    bad.stimuli[41].attention_check = Some(check(5));
    assert!(
        matches!(bad.validate(), Err(StudyError::Design { reason }) if reason.contains("level out of range"))
    );
    let mut ok = d.clone();
    ok.stimuli[41].attention_check = Some(check(4));
    ok.validate().unwrap();

    // An input that outputs are compared with cannot be an attention check.
    let mut bad = d.clone();
    bad.stimuli[0].attention_check = Some(check(4));
    assert!(
        matches!(bad.validate(), Err(StudyError::Design { reason }) if reason.contains("not an analysed input"))
    );

    let mut bad = d.clone();
    bad.scales[1].scores = vec![-1.0, 0.0, 0.0, 0.5, 1.0];
    assert!(bad.validate().is_err(), "scores must be strictly monotone");

    let e = StudyDesign::from_json("d.json", "{\n  \"version\": 1,\n  \"id\": 3\n}").unwrap_err();
    match e {
        StudyError::Json { file, line, .. } => {
            assert_eq!(file, "d.json");
            assert_eq!(line, 3);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn completion_and_endpoint_urls_must_be_http_and_old_designs_still_read() {
    let mut d = paper();
    d.completion_code = Some("C0DE42".into());
    d.completion_url = Some("https://app.prolific.com/submissions/complete?cc=C0DE42".into());
    d.endpoint_url = Some("http://127.0.0.1:9000/answers".into());
    d.validate().unwrap();
    let back = StudyDesign::from_json("d.json", &d.to_json()).unwrap();
    assert_eq!(back, d);
    for bad_url in [
        "javascript:alert(1)",
        "data:text/html,x",
        "ftp://x/y",
        "https://",
        "https://a b",
    ] {
        let mut bad = d.clone();
        bad.completion_url = Some(bad_url.into());
        assert!(
            matches!(bad.validate(), Err(StudyError::Design { reason }) if reason.contains("completion URL")),
            "{bad_url} accepted as a completion URL"
        );
        let mut bad = d.clone();
        bad.endpoint_url = Some(bad_url.into());
        assert!(bad.validate().is_err(), "{bad_url} accepted as an endpoint");
    }
    // A design file written before these fields existed reads with none set.
    let mut old: serde_json::Value = serde_json::from_str(&paper().to_json()).unwrap();
    for key in ["completionCode", "completionUrl", "endpointUrl"] {
        old.as_object_mut().unwrap().remove(key);
    }
    let read = StudyDesign::from_json("old.json", &old.to_string()).unwrap();
    assert_eq!(read.endpoint_url, None);
    assert_eq!(read, paper());
}

#[test]
fn a_collector_url_must_be_http_and_designs_without_one_are_written_as_before() {
    let plain = paper().to_json();
    assert!(
        !plain.contains("collectorUrl"),
        "a design without a collector keeps its old JSON (and link)"
    );
    let mut d = paper();
    d.collector_url = Some("http://127.0.0.1:8081/".into());
    d.validate().unwrap();
    let back = StudyDesign::from_json("d.json", &d.to_json()).unwrap();
    assert_eq!(
        back.collector_url.as_deref(),
        Some("http://127.0.0.1:8081/")
    );
    d.collector_url = Some("javascript:alert(1)".into());
    assert!(
        matches!(d.validate(), Err(StudyError::Design { reason }) if reason.contains("collector URL")),
        "a javascript: collector accepted"
    );
}
