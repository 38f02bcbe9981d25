use super::*;

fn header(kind: &str, fields: &str) -> String {
    format!(r#"{{"v":{PROTOCOL_VERSION},"id":7,"type":"{kind}"{fields}}}"#)
}

/// Every `.js` file under `www/`, with its text.
fn www_js_files() -> Vec<(std::path::PathBuf, String)> {
    let mut out = Vec::new();
    let mut dirs = vec![std::path::PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/www"
    ))];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(&dir).expect("www/ is in the repository") {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "js") {
                let text = std::fs::read_to_string(&path).unwrap();
                out.push((path, text));
            }
        }
    }
    out
}

/// The identifier at the start of `text`.
fn ident(text: &str) -> &str {
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    &text[..end]
}

/// JS takes the kinds from the build (`pkg/protocol.js`, written from the
/// wasm's `workerProtocol`, i.e. from [`Kind::ALL`]): every `MSG.x` in
/// `www/` must be a kind here, and no file spells a kind as a literal
/// where a message type goes (a second, hand-kept spelling).
#[test]
fn www_names_kinds_only_through_msg() {
    let mut uses = 0;
    for (path, text) in www_js_files() {
        for (at, _) in text.match_indices("MSG.") {
            let before = text[..at].chars().next_back();
            if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
                continue; // another object's field, e.g. FOO_MSG.
            }
            let name = ident(&text[at + 4..]);
            assert!(
                Kind::from_name(name).is_some(),
                "{}: MSG.{name} is no kind of src/app/protocol.rs",
                path.display()
            );
            uses += 1;
        }
        for pattern in ["type: '", "type === '", "type !== '", "case '"] {
            for (at, _) in text.match_indices(pattern) {
                let name = ident(&text[at + pattern.len()..]);
                assert!(
                    Kind::from_name(name).is_none(),
                    "{}: the kind {name:?} is spelled by hand; use MSG.{name}",
                    path.display()
                );
            }
        }
    }
    // The scan itself must find the page's and the Workers' uses.
    assert!(uses >= 40, "only {uses} MSG uses found in www/");
}

#[test]
fn kind_names_round_trip_and_are_unique() {
    for &k in Kind::ALL {
        assert_eq!(Kind::from_name(k.name()), Some(k));
    }
    let mut names: Vec<&str> = Kind::ALL.iter().map(|k| k.name()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), Kind::ALL.len());
    assert_eq!(Kind::from_name("Hello"), None, "names are case-sensitive");
}

#[test]
fn a_train_request_decodes_with_roles_and_params() {
    let json = header(
        "train",
        r#","jobId":"j1","params":{"preset":"unified","gpCycles":5},
        "clips":[{"clipId":"a","role":"neutral"},
                 {"clipId":"b","role":"styled","attribute":"elderish","content":"walk"}]"#,
    );
    let incoming = parse_request(&json).unwrap();
    assert_eq!(incoming.id, Some(7));
    let Request::Train {
        job_id,
        clips,
        params,
    } = incoming.request
    else {
        panic!("not a train request");
    };
    assert_eq!(job_id, "j1");
    assert_eq!(params.preset, Preset::Unified);
    assert_eq!(params.gp_cycles, Some(5));
    assert_eq!(clips[0].role, Role::Neutral);
    assert_eq!(
        clips[1].role,
        Role::Styled {
            attribute: "elderish".into()
        }
    );
    assert_eq!(clips[1].content.as_deref(), Some("walk"));
}

#[test]
fn apply_takes_speed_and_optional_alpha() {
    let r = parse_request(&header(
        "apply",
        r#","filterId":"f","clipId":"c","speed":"frameTime""#,
    ))
    .unwrap();
    assert_eq!(
        r.request,
        Request::Apply {
            filter_id: "f".into(),
            clip_id: "c".into(),
            alpha: None,
            speed: SpeedMode::FrameTime,
            shaping: None,
        }
    );
}

fn code_of(json: &str) -> String {
    parse_request(json).unwrap_err().payload.code
}

#[test]
fn bad_envelopes_are_error_values_with_stable_codes() {
    assert_eq!(code_of("{"), "protocol.json");
    assert_eq!(code_of("[1,2]"), "protocol.envelope");
    assert_eq!(
        code_of(r#"{"v":2,"id":-1,"type":"hello"}"#),
        "protocol.envelope"
    );
    assert_eq!(
        code_of(r#"{"v":1,"id":1,"type":"hello"}"#),
        "protocol.version"
    );
    assert_eq!(code_of(r#"{"id":1,"type":"hello"}"#), "protocol.version");
    assert_eq!(
        code_of(&format!(r#"{{"v":{PROTOCOL_VERSION},"id":1}}"#)),
        "protocol.missing_field"
    );
    assert_eq!(code_of(&header("frobnicate", "")), "protocol.unknown_kind");
    assert_eq!(code_of(&header("progress", "")), "protocol.direction");
    assert_eq!(
        code_of(&header("loadClip", r#","clipId":"c""#)),
        "protocol.missing_field"
    );
    assert_eq!(
        code_of(&header(
            "apply",
            r#","filterId":"f","clipId":"c","speed":"warp""#
        )),
        "protocol.bad_field"
    );
    // The id survives so the page can reject the right request.
    let e = parse_request(&header("cancel", "")).unwrap_err();
    assert_eq!(e.id, Some(7));
    assert!(e.payload.message.contains("jobId"), "{}", e.payload.message);
}

#[test]
fn replies_carry_version_id_and_type() {
    let reply = Reply::Cancelled { job_id: "j".into() };
    let v: Value = serde_json::from_str(&reply.to_json(Some(3))).unwrap();
    assert_eq!(v["v"], PROTOCOL_VERSION);
    assert_eq!(v["id"], 3);
    assert_eq!(v["type"], Kind::Cancelled.name());
    assert_eq!(v["jobId"], "j");
    let e = Reply::Error(ErrorPayload::new("x.y", "m")).to_json(None);
    let v: Value = serde_json::from_str(&e).unwrap();
    assert_eq!(v["type"], "error");
    assert_eq!(v["code"], "x.y");
    assert!(v["id"].is_null());
    assert!(v.get("line").is_none(), "absent positions are left out");
}

#[test]
fn every_reply_kind_serialises_under_its_kind_name() {
    let p = ProgressPayload::new(
        &LearnProgress {
            stage: LearnStage::Regression,
            unit: 0,
            units: 1,
            cycle: 4,
            objective: f64::NAN,
            fraction_done: 0.5,
        },
        1.0,
    );
    assert_eq!(
        p.objective, None,
        "NaN objective is absent, not invalid JSON"
    );
    let reply = Reply::Progress {
        job_id: "j".into(),
        progress: p,
    };
    let v: Value = serde_json::from_str(&reply.to_json(None)).unwrap();
    assert_eq!(v["type"], reply.kind().name());
    assert_eq!(v["progress"]["stage"], "regression");
    assert_eq!(v["progress"]["estimatedRemainingSecs"], 1.0);
    assert_eq!(reply.kind().direction(), Direction::ToPage);
}

#[test]
fn the_estimate_can_come_from_the_fraction_when_the_clock_was_read() {
    let progress = |fraction_done| LearnProgress {
        stage: LearnStage::Regression,
        unit: 0,
        units: 1,
        cycle: 4,
        objective: f64::NAN,
        fraction_done,
    };
    let p = ProgressPayload::new(&progress(0.5), 1.0);
    assert_eq!(p.estimated_remaining_secs, Some(1.0));
    let earlier = p.clone().estimated_from(Some(0.25));
    assert_eq!(earlier.estimated_remaining_secs, Some(3.0));
    assert_eq!(
        earlier.fraction_done, 0.5,
        "the shown fraction is the step's"
    );
    assert_eq!(p.clone().estimated_from(None), p);
    assert_eq!(p.estimated_from(Some(0.0)).estimated_remaining_secs, None);
}

#[test]
fn remaining_time_extrapolates_linearly_once_progress_is_measurable() {
    assert_eq!(estimate_remaining_secs(0.0, 1.0), None);
    assert_eq!(estimate_remaining_secs(0.01, 1.0), None);
    let r = estimate_remaining_secs(0.25, 2.0).unwrap();
    assert!((r - 6.0).abs() < 1e-12, "{r}");
    assert_eq!(estimate_remaining_secs(1.0, 5.0), Some(0.0));
    assert_eq!(estimate_remaining_secs(f64::NAN, 5.0), None);
}

#[test]
fn a_prepare_request_names_its_pair_and_needs_both_ids() {
    let incoming = parse_request(&header("prepare", r#","filterId":"f","clipId":"c""#)).unwrap();
    assert_eq!(
        incoming.request,
        Request::Prepare {
            filter_id: "f".into(),
            clip_id: "c".into()
        }
    );
    let e = parse_request(&header("prepare", r#","filterId":"f""#)).unwrap_err();
    assert_eq!(e.payload.code, "protocol.missing_field");
    assert_eq!(e.id, Some(7));
    let e = parse_request(&header("prepared", r#","filterId":"f","clipId":"c""#)).unwrap_err();
    assert_eq!(
        e.payload.code, "protocol.direction",
        "prepared is the Worker's reply"
    );
}

// Field by field as the serde derive read them (protocol_decode.rs).
#[test]
fn request_fields_keep_the_derives_defaults_and_codes() {
    let demo = parse_request(&header(
        "demoClip",
        r#","clipId":"c","name":"demo_walk_neutral","extra":1"#,
    ))
    .unwrap();
    assert_eq!(
        demo.request,
        Request::DemoClip {
            clip_id: "c".into(),
            name: "demo_walk_neutral".into(),
            cycles: 2
        },
        "cycles defaults to 2 and unknown fields are ignored"
    );
    let apply = |alpha: &str| {
        parse_request(&header(
            "apply",
            &format!(r#","filterId":"f","clipId":"c","speed":"keep"{alpha}"#),
        ))
    };
    let alpha_of = |alpha: &str| match apply(alpha).unwrap().request {
        Request::Apply { alpha, .. } => alpha,
        other => panic!("not apply: {other:?}"),
    };
    assert_eq!(alpha_of(""), None);
    assert_eq!(alpha_of(r#","alpha":null"#), None);
    assert_eq!(
        alpha_of(r#","alpha":1"#),
        Some(1.0),
        "an integer is a number"
    );
    assert_eq!(alpha_of(r#","alpha":0.25"#), Some(0.25));
    let e = apply(r#","alpha":"big""#).unwrap_err();
    assert_eq!(e.payload.code, "protocol.bad_field");
    assert!(e.payload.message.contains("alpha"), "{}", e.payload.message);
    for cycles in ["-1", "2.5", "4294967296", "null", r#""3""#] {
        let json = header(
            "demoClip",
            &format!(r#","clipId":"c","name":"n","cycles":{cycles}"#),
        );
        assert_eq!(code_of(&json), "protocol.bad_field", "cycles {cycles}");
    }
    for clip_id in ["1", "null", "[]"] {
        let json = header("loadClip", &format!(r#","clipId":{clip_id},"name":"n""#));
        let e = parse_request(&json).unwrap_err();
        assert_eq!(e.payload.code, "protocol.bad_field", "clipId {clip_id}");
        assert!(
            e.payload.message.contains("clipId"),
            "{}",
            e.payload.message
        );
    }
    let missing = parse_request(&header("apply", r#","filterId":"f","clipId":"c""#)).unwrap_err();
    assert_eq!(missing.payload.code, "protocol.missing_field");
    assert!(
        missing.payload.message.contains("speed"),
        "{}",
        missing.payload.message
    );
    let bad_clips = header(
        "train",
        r#","jobId":"j","clips":[{"clipId":"a"}],"params":{"preset":"unified"}"#,
    );
    assert_eq!(
        code_of(&bad_clips),
        "protocol.bad_field",
        "a clip without a role"
    );
    let bad_params = header(
        "train",
        r#","jobId":"j","clips":[],"params":{"preset":"unified","x":1}"#,
    );
    assert_eq!(
        code_of(&bad_params),
        "protocol.bad_field",
        "params deny unknown fields"
    );
}

#[test]
fn a_remove_clip_request_names_its_clip_and_its_reply_goes_to_the_page() {
    let incoming = parse_request(&header("removeClip", r#","clipId":"c3""#)).unwrap();
    assert_eq!(incoming.id, Some(7));
    assert_eq!(
        incoming.request,
        Request::RemoveClip {
            clip_id: "c3".into()
        }
    );
    let e = parse_request(&header("removeClip", "")).unwrap_err();
    assert_eq!(e.payload.code, "protocol.missing_field");
    assert!(
        e.payload.message.contains("clipId"),
        "{}",
        e.payload.message
    );
    assert_eq!(e.id, Some(7), "the page can tell which removal failed");
    assert_eq!(
        code_of(&header("removeClip", r#","clipId":3"#)),
        "protocol.bad_field"
    );
    assert_eq!(
        code_of(&header("clipRemoved", r#","clipId":"c3""#)),
        "protocol.direction",
        "clipRemoved is the Worker's reply"
    );
    let wrong_version = r#"{"v":3,"id":1,"type":"removeClip","clipId":"c"}"#;
    assert_eq!(
        code_of(wrong_version),
        "protocol.version",
        "a page of the release before removal is told so"
    );

    let reply = Reply::ClipRemoved {
        clip_id: "c3".into(),
        prepared_dropped: 2,
    };
    assert_eq!(reply.kind(), Kind::ClipRemoved);
    assert_eq!(reply.kind().direction(), Direction::ToPage);
    let v: Value = serde_json::from_str(&reply.to_json(Some(5))).unwrap();
    assert_eq!(
        (&v["type"], &v["id"], &v["clipId"], &v["preparedDropped"]),
        (
            &Value::from("clipRemoved"),
            &Value::from(5),
            &Value::from("c3"),
            &Value::from(2)
        )
    );
}
