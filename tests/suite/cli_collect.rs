//! `stylefilter collect` as a real process: its refusals (each a clear
//! status and message, nothing stored), idempotent resends, answers and the
//! owner token surviving SIGKILL, the static files it serves (and the
//! database it never serves), `collect export` and `study analyse --db`.
//!
//! The requests are plain HTTP/1.1 over a TcpStream (one request per
//! connection): the test needs no HTTP client crate.

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use stylefilter::study::{write_csv, Response};

const EXE: &str = env!("CARGO_BIN_EXE_stylefilter");

fn scratch(name: &str) -> PathBuf {
    crate::common::fresh_dir(&format!("cli-collect-{name}"))
}

/// Two inputs (one an attention check) rated on two three-level scales.
fn design() -> Value {
    let scale = |id: &str| {
        json!({"id": id, "leftLabel": "<b>Left</b>", "rightLabel": "Right", "levels": ["l", "m", "r"],
               "scores": [-1.0, 0.0, 1.0], "leftAttributes": ["old"], "rightAttributes": ["childish"]})
    };
    let input = |id: &str, check: Value| {
        json!({"id": id, "label": id, "kind": {"type": "input", "clip": {"name": id, "url": format!("demo:demo_{id}_neutral"), "embeddedBvh": null}},
               "practice": false, "attentionCheck": check})
    };
    json!({"version": 1, "id": "refusals", "title": "T", "consentText": "c", "instructionsText": "i", "endText": "e",
           "scales": [scale("age"), scale("emotion")],
           "stimuli": [input("walk", Value::Null), input("run", json!({"instruction": "choose r", "scaleId": "age", "expectedLevel": 2}))],
           "minWatchSecs": 0.1, "loopPlayback": true, "showProgress": true, "ordering": {"type": "fixed"}})
}

fn row(participant: &str, trial: u32, stimulus: &str, scale: &str, level: u32) -> Value {
    let score = [-1.0, 0.0, 1.0][level as usize];
    json!({"participantId": participant, "participantIndex": 4, "studyId": "refusals", "trialIndex": trial,
           "stimulusId": stimulus, "practice": false, "scale": scale, "score": score,
           "levelIndex": level, "responseTimeMs": 1234.5, "seed": 77, "attentionCheck": stimulus == "run",
           "urlParams": {"PROLIFIC_PID": participant}})
}

fn message(participant: &str, rows: Vec<Value>) -> String {
    json!({"format": "stylefilter-study-answer", "version": 1, "studyId": "refusals", "participantId": participant, "rows": rows})
        .to_string()
}

struct Collector {
    child: Child,
    addr: String,
    owner: String,
    link: String,
}

impl Collector {
    /// Starts `collect` on `db` (port 0: a free one) and reads its banner.
    fn start(db: &Path, design: &Path, app: &Path) -> Collector {
        let mut child = Command::new(EXE)
            .args(["collect", "--port", "0", "--db"])
            .arg(db)
            .arg("--design")
            .arg(design)
            .arg("--app")
            .arg(app)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        let (mut addr, mut owner, mut link) = (None, None, None);
        for line in lines.by_ref() {
            let line = line.unwrap();
            if let Some(rest) = line.strip_prefix("serving ") {
                let url = rest.rsplit(" at ").next().unwrap();
                addr = Some(
                    url.trim_start_matches("http://")
                        .trim_end_matches('/')
                        .to_string(),
                );
            } else if let Some(t) = line.strip_prefix("owner token: ") {
                owner = Some(t.to_string());
            } else if let Some(l) = line.strip_prefix("participant link: ") {
                link = Some(l.to_string());
            } else if line.starts_with("analysis view: ") {
                break;
            }
        }
        // Later output is not read; the pipe stays open so printing never fails.
        std::mem::forget(lines);
        Collector {
            child,
            addr: addr.expect("the banner names the address"),
            owner: owner.expect("the banner prints the owner token"),
            link: link.expect("the banner prints the participant link"),
        }
    }

    fn request(&self, method: &str, path: &str, token: Option<&str>, body: &str) -> (u16, String) {
        let mut headers = String::new();
        if let Some(t) = token {
            headers.push_str(&format!("Authorization: Bearer {t}\r\n"));
        }
        http(&self.addr, method, path, &headers, body.as_bytes()).map_status_body()
    }

    /// Registers `participant` with `key`; returns (status, token or message).
    fn start_session(&self, participant: &str, key: &str) -> (u16, Value) {
        let (status, body) = self.request(
            "POST",
            "/api/studies/refusals/participants",
            None,
            &json!({"participantId": participant, "sessionKey": key}).to_string(),
        );
        (status, serde_json::from_str(&body).unwrap())
    }

    fn export_csv(&self) -> String {
        let (status, body) = self.request(
            "GET",
            "/api/studies/refusals/results?format=csv",
            Some(&self.owner.clone()),
            "",
        );
        assert_eq!(status, 200, "{body}");
        body
    }
}

impl Drop for Collector {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

struct Reply {
    status: u16,
    headers: String,
    body: Vec<u8>,
}

impl Reply {
    fn map_status_body(self) -> (u16, String) {
        (self.status, String::from_utf8(self.body).unwrap())
    }
}

fn http(addr: &str, method: &str, path: &str, headers: &str, body: &[u8]) -> Reply {
    let mut stream = TcpStream::connect(addr).unwrap();
    let head = format!(
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nContent-Type: application/json\r\nContent-Length: {}\r\n{headers}\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes()).unwrap();
    // A refused oversized body may close the connection before all of it is written.
    let _ = stream.write_all(body);
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw).unwrap();
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .expect("a response head");
    let head = String::from_utf8(raw[..split].to_vec()).unwrap();
    assert!(
        !head
            .to_ascii_lowercase()
            .contains("transfer-encoding: chunked"),
        "this little client reads only sized bodies: {head}"
    );
    let status = head.split(' ').nth(1).unwrap().parse().unwrap();
    Reply {
        status,
        headers: head.to_ascii_lowercase(),
        body: raw[split + 4..].to_vec(),
    }
}

fn error_of(body: &str) -> (String, String) {
    let v: Value = serde_json::from_str(body).unwrap_or_else(|_| panic!("not JSON: {body}"));
    (
        v["error"].as_str().unwrap().to_string(),
        v["message"].as_str().unwrap().to_string(),
    )
}

fn setup(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let dir = scratch(name);
    let design_path = dir.join("design.json");
    std::fs::write(&design_path, design().to_string()).unwrap();
    (dir.clone(), dir.join("answers.sqlite"), design_path)
}

fn rows_of(values: &[Value]) -> Vec<Response> {
    values
        .iter()
        .map(|v| serde_json::from_value(v.clone()).unwrap())
        .collect()
}

#[test]
fn collector_refuses_strangers_and_bad_answers_and_stores_nothing_of_them() {
    let (dir, db, design_path) = setup("refusals");
    let c = Collector::start(&db, &design_path, &dir);
    assert!(c.link.contains("/study.html#s=sfs2."), "{}", c.link);
    let (status, p1) = c.start_session("p1", "key-of-p1-0123456789");
    assert_eq!(status, 200, "{p1}");
    let t1 = p1["token"].as_str().unwrap().to_string();
    assert_eq!(t1.len(), 32, "128-bit hex token");
    let (_, p2) = c.start_session("p2", "key-of-p2-0123456789");
    let t2 = p2["token"].as_str().unwrap().to_string();
    let post = |token: Option<&str>, body: &str| {
        c.request("POST", "/api/studies/refusals/answers", token, body)
    };

    // Accepted, then the same message again: acknowledged, not stored twice.
    let first = vec![
        row("p1", 0, "walk", "age", 0),
        row("p1", 0, "walk", "emotion", 2),
    ];
    let (status, body) = post(Some(&t1), &message("p1", first.clone()));
    assert_eq!(
        (status, body.as_str()),
        (200, r#"{"duplicates":0,"stored":2}"#)
    );
    let (status, body) = post(Some(&t1), &message("p1", first.clone()));
    assert_eq!(
        (status, body.as_str()),
        (200, r#"{"duplicates":2,"stored":0}"#)
    );
    let stored = write_csv(&rows_of(&first));
    assert_eq!(c.export_csv(), stored);

    // Results: only with the owner token.
    let results = "/api/studies/refusals/results";
    let (status, body) = c.request("GET", results, None, "");
    assert_eq!(
        (status, error_of(&body).0.as_str()),
        (401, "collect.no_token")
    );
    let (status, body) = c.request("GET", results, Some(&t1), "");
    assert_eq!(
        (status, error_of(&body).0.as_str()),
        (403, "collect.wrong_token"),
        "a participant token is not the owner's"
    );
    let (status, body) = c.request("GET", results, Some("0123456789abcdef0123456789abcdef"), "");
    assert_eq!(
        (status, error_of(&body).0.as_str()),
        (403, "collect.wrong_token")
    );

    let next = vec![
        row("p1", 1, "run", "age", 2),
        row("p1", 1, "run", "emotion", 1),
    ];
    // Answers: only with a participant token, and only one's own.
    let (status, body) = post(None, &message("p1", next.clone()));
    assert_eq!(
        (status, error_of(&body).0.as_str()),
        (401, "collect.no_token")
    );
    let (status, body) = post(Some(&c.owner.clone()), &message("p1", next.clone()));
    assert_eq!(
        (status, error_of(&body).0.as_str()),
        (401, "collect.wrong_token")
    );
    let (status, body) = post(Some(&t2), &message("p1", next.clone()));
    let (code, text) = error_of(&body);
    assert_eq!(
        (status, code.as_str()),
        (403, "collect.not_yours"),
        "{text}"
    );
    assert!(text.contains("participantId \"p1\""), "{text}");
    let (status, body) = post(
        Some(&t2),
        &message(
            "p2",
            vec![
                row("p2", 1, "run", "age", 2),
                row("p1", 1, "run", "emotion", 1),
            ],
        ),
    );
    let (code, text) = error_of(&body);
    assert_eq!((status, code.as_str()), (403, "collect.not_yours"));
    assert!(text.contains("rows[1].participantId"), "{text}");

    // Oversized: refused before it is read whole.
    let padding = "x".repeat(70 * 1024);
    let mut big = row("p1", 1, "run", "age", 2);
    big["urlParams"]["pad"] = json!(padding);
    let (status, body) = post(Some(&t1), &message("p1", vec![big]));
    let (code, text) = error_of(&body);
    assert_eq!((status, code.as_str()), (413, "collect.too_large"));
    assert!(text.contains("65536 bytes"), "{text}");

    // Malformed: each names what is wrong.
    let (status, body) = post(Some(&t1), "{\"format\": ");
    let (code, text) = error_of(&body);
    assert_eq!((status, code.as_str()), (400, "collect.malformed"));
    assert!(text.contains("the answer message is not valid"), "{text}");
    let mut cases: Vec<(Value, &str)> = Vec::new();
    let mut r = row("p1", 1, "run", "age", 2);
    r["stimulusId"] = json!("nope");
    cases.push((r, "rows[0].stimulusId \"nope\" is not a stimulus"));
    let mut r = row("p1", 1, "run", "age", 2);
    r["levelIndex"] = json!(3);
    cases.push((r, "rows[0].levelIndex 3 is out of range for scale age"));
    let mut r = row("p1", 1, "run", "age", 2);
    r["score"] = json!(0.5);
    cases.push((r, "rows[0].score 0.5 is not the score of level 2"));
    let mut r = row("p1", 1, "run", "age", 2);
    r["scale"] = json!("height");
    cases.push((r, "rows[0].scale \"height\" is not a scale"));
    let mut r = row("p1", 1, "run", "age", 2);
    r["responseTimeMs"] = json!(-3.0);
    cases.push((r, "rows[0].responseTimeMs -3 is not a time >= 0"));
    for (bad, expected) in cases {
        let (status, body) = post(
            Some(&t1),
            &message("p1", vec![row("p1", 1, "run", "emotion", 1), bad]),
        );
        let (code, text) = error_of(&body);
        assert_eq!(
            (status, code.as_str()),
            (422, "collect.malformed"),
            "{text}"
        );
        assert!(
            text.contains(expected.replace("rows[0]", "rows[1]").as_str()),
            "{text} should say {expected}"
        );
    }
    let wrong_format = message("p1", next.clone()).replace("stylefilter-study-answer", "other");
    let (status, body) = post(Some(&t1), &wrong_format);
    assert_eq!(status, 422);
    assert!(error_of(&body).1.contains("format \"other\""), "{body}");
    // A different value under a stored key: refused, the first kept, and
    // none of the message's other rows stored.
    let (status, body) = post(
        Some(&t1),
        &message(
            "p1",
            vec![
                row("p1", 1, "run", "age", 2),
                row("p1", 0, "walk", "age", 1),
            ],
        ),
    );
    let (code, text) = error_of(&body);
    assert_eq!((status, code.as_str()), (409, "collect.conflict"));
    assert!(text.contains("trial 0, scale age"), "{text}");
    assert_eq!(
        c.export_csv(),
        stored,
        "nothing of a refused request is stored"
    );

    // A participant id is one browser's: another session key is refused.
    let (status, body) = c.start_session("p1", "another-key-0123456789");
    assert_eq!(
        (status, body["error"].as_str().unwrap()),
        (409, "collect.participant_taken")
    );

    // Closing (from the shell, while the server runs) turns away new
    // participants; started ones finish.
    let out = Command::new(EXE)
        .args(["collect", "close", "--study", "refusals", "--db"])
        .arg(&db)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (status, body) = c.start_session("p3", "key-of-p3-0123456789");
    assert_eq!(
        (status, body["error"].as_str().unwrap()),
        (403, "collect.closed"),
        "{body}"
    );
    assert_eq!(body["message"], "this study is closed to new participants");
    let (status, again) = c.start_session("p1", "key-of-p1-0123456789");
    assert_eq!(status, 200, "a started participant may ask again: {again}");
    let t1 = again["token"].as_str().unwrap().to_string();
    let (status, body) = post(Some(&t1), &message("p1", next.clone()));
    assert_eq!(status, 200, "{body}");
    let all: Vec<Value> = first.iter().chain(&next).cloned().collect();
    assert_eq!(c.export_csv(), write_csv(&rows_of(&all)));

    // The shell's export is the API's, byte for byte.
    let out = Command::new(EXE)
        .args(["collect", "export", "--db"])
        .arg(&db)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        String::from_utf8(out.stdout).unwrap(),
        write_csv(&rows_of(&all))
    );
    let out = Command::new(EXE)
        .args(["collect", "export", "--study", "other", "--db"])
        .arg(&db)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("no study \"other\" in the database (it holds: refusals)"));
}

#[test]
fn answers_and_the_owner_token_survive_sigkill() {
    let (dir, db, design_path) = setup("sigkill");
    let c = Collector::start(&db, &design_path, &dir);
    let owner = c.owner.clone();
    let (_, p1) = c.start_session("p1", "key-of-p1-0123456789");
    let t1 = p1["token"].as_str().unwrap().to_string();
    let answered = vec![
        row("p1", 0, "walk", "age", 1),
        row("p1", 0, "walk", "emotion", 0),
    ];
    let (status, _) = c.request(
        "POST",
        "/api/studies/refusals/answers",
        Some(&t1),
        &message("p1", answered.clone()),
    );
    assert_eq!(status, 200);
    drop(c); // Child::kill is SIGKILL: no shutdown code runs

    let c = Collector::start(&db, &design_path, &dir);
    assert_eq!(c.owner, owner, "the owner token is kept in the database");
    assert_eq!(c.export_csv(), write_csv(&rows_of(&answered)));
    let more = vec![
        row("p1", 1, "run", "age", 2),
        row("p1", 1, "run", "emotion", 2),
    ];
    let (status, body) = c.request(
        "POST",
        "/api/studies/refusals/answers",
        Some(&t1),
        &message("p1", more.clone()),
    );
    assert_eq!(status, 200, "the participant's token still works: {body}");
    let all: Vec<Value> = answered.iter().chain(&more).cloned().collect();
    assert_eq!(c.export_csv(), write_csv(&rows_of(&all)));
}

#[test]
fn collector_serves_the_page_with_its_types_and_never_the_database() {
    let (dir, db, design_path) = setup("static");
    std::fs::create_dir_all(dir.join("pkg")).unwrap();
    std::fs::create_dir_all(dir.join("www")).unwrap();
    std::fs::write(dir.join("study.html"), "<!doctype html><title>s</title>").unwrap();
    std::fs::write(dir.join("pkg/stylefilter_bg.wasm"), b"\0asm\x01\0\0\0").unwrap();
    std::fs::write(dir.join("pkg/stylefilter.js"), "export default 1;").unwrap();
    std::fs::write(dir.join("www/style.css"), "body{}").unwrap();
    let c = Collector::start(&db, &design_path, &dir);
    for (path, kind) in [
        ("/study.html", "text/html"),
        ("/pkg/stylefilter_bg.wasm", "application/wasm"),
        ("/pkg/stylefilter.js", "text/javascript"),
        ("/www/style.css", "text/css"),
    ] {
        let reply = http(&c.addr, "GET", path, "", b"");
        assert_eq!(reply.status, 200, "{path}");
        assert!(
            reply.headers.contains(&format!("content-type: {kind}")),
            "{path}: {}",
            reply.headers
        );
        assert!(
            reply.headers.contains("x-content-type-options: nosniff"),
            "{path}"
        );
    }
    // The database sits in the app folder here: it is never a static file.
    for path in [
        "/answers.sqlite",
        "/www/../answers.sqlite",
        "/pkg/..%2fanswers.sqlite",
        "/design.json",
    ] {
        assert_eq!(http(&c.addr, "GET", path, "", b"").status, 404, "{path}");
    }
}

#[test]
fn study_analyse_reads_the_collector_database() {
    let (dir, db, design_path) = setup("analyse");
    let c = Collector::start(&db, &design_path, &dir);
    for (p, level) in [("p1", 0), ("p2", 2)] {
        let (_, s) = c.start_session(p, &format!("key-of-{p}-0123456789"));
        let t = s["token"].as_str().unwrap().to_string();
        let rows = vec![
            row(p, 0, "walk", "age", level),
            row(p, 0, "walk", "emotion", 1),
            row(p, 1, "run", "age", 2),
            row(p, 1, "run", "emotion", 1),
        ];
        let (status, body) = c.request(
            "POST",
            "/api/studies/refusals/answers",
            Some(&t),
            &message(p, rows),
        );
        assert_eq!(status, 200, "{body}");
    }
    let csv_path = dir.join("export.csv");
    std::fs::write(&csv_path, c.export_csv()).unwrap();
    drop(c);
    let analyse = |out: &Path, source: &[&std::ffi::OsStr]| {
        let o = Command::new(EXE)
            .args(["study", "analyse", "--design"])
            .arg(&design_path)
            .arg("--out")
            .arg(out)
            .args(source)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let summary = analyse(&dir.join("from-db"), &["--db".as_ref(), db.as_os_str()]);
    assert!(
        summary.starts_with("2 participants (0 excluded)"),
        "{summary}"
    );
    analyse(&dir.join("from-csv"), &[csv_path.as_os_str()]);
    for table in ["means.csv", "tests.csv"] {
        assert_eq!(
            std::fs::read_to_string(dir.join("from-db").join(table)).unwrap(),
            std::fs::read_to_string(dir.join("from-csv").join(table)).unwrap(),
            "{table}: the database and its export analyse the same"
        );
    }
}

#[test]
fn the_owner_registers_closes_and_reopens_a_study_over_the_api() {
    let (dir, db, design_path) = setup("owner-api");
    let c = Collector::start(&db, &design_path, &dir);
    let owner = c.owner.clone();
    let mut second = design();
    second["id"] = json!("second");
    let text = second.to_string();
    let (status, body) = c.request("PUT", "/api/studies/second", None, &text);
    assert_eq!(
        (status, error_of(&body).0.as_str()),
        (401, "collect.no_token")
    );
    let (status, body) = c.request("PUT", "/api/studies/other-id", Some(&owner), &text);
    let (code, message) = error_of(&body);
    assert_eq!((status, code.as_str()), (422, "collect.design"));
    assert!(
        message.contains("\"second\" is not the study id in the URL \"other-id\""),
        "{message}"
    );
    let (status, body) = c.request(
        "PUT",
        "/api/studies/second",
        Some(&owner),
        "{\"version\": 1}",
    );
    assert_eq!(
        (status, error_of(&body).0.as_str()),
        (422, "collect.design")
    );
    let (status, body) = c.request("PUT", "/api/studies/second", Some(&owner), &text);
    assert_eq!(status, 201, "{body}");
    let (status, body) = c.request("PUT", "/api/studies/second", Some(&owner), &text);
    assert_eq!(
        (status, body.contains("\"unchanged\"")),
        (200, true),
        "{body}"
    );

    let start = |participant: &str| {
        c.request(
            "POST",
            "/api/studies/second/participants",
            None,
            &json!({"participantId": participant, "sessionKey": "a-session-key-0123456789"})
                .to_string(),
        )
    };
    let (status, body) = c.request("POST", "/api/studies/second/close", Some("wrong"), "");
    assert_eq!(
        (status, error_of(&body).0.as_str()),
        (403, "collect.wrong_token")
    );
    assert_eq!(start("a").0, 200, "still open");
    assert_eq!(
        c.request("POST", "/api/studies/second/close", Some(&owner), "")
            .0,
        200
    );
    assert_eq!(start("b").0, 403);
    assert_eq!(
        c.request("POST", "/api/studies/second/open", Some(&owner), "")
            .0,
        200
    );
    assert_eq!(start("b").0, 200);
    let (status, body) = c.request("POST", "/api/studies/nope/close", Some(&owner), "");
    assert_eq!(
        (status, error_of(&body).0.as_str()),
        (404, "collect.unknown_study")
    );
}
