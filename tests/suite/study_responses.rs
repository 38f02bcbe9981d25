//! Result files: CSV and JSON round-trip every row exactly, including hostile
//! text (quotes, commas, line ends, spreadsheet formulas); malformed files
//! fail with the file, line and column.

use std::collections::BTreeMap;
use stylefilter::study::responses::{read_csv, read_json, CSV_COLUMNS};
use stylefilter::study::{read_result_file, write_csv, write_json, Response, StudyError};

fn rows() -> Vec<Response> {
    let mut params = BTreeMap::new();
    params.insert("PROLIFIC_PID".to_string(), "5f1d,\"x\"".to_string());
    params.insert(
        "STUDY_ID".to_string(),
        "=HYPERLINK(\"http://evil\")".to_string(),
    );
    params.insert("SESSION_ID".to_string(), "line\r\nbreak".to_string());
    let mut other = BTreeMap::new();
    other.insert("workerId".to_string(), "'already quoted".to_string());
    vec![
        Response {
            participant_id: "+p1".into(),
            participant_index: 0,
            study_id: "paper-replication".into(),
            trial_index: 0,
            stimulus_id: "walk+f-elderish".into(),
            practice: false,
            scale: "age".into(),
            score: -0.5,
            level_index: 1,
            response_time_ms: 4321.25,
            seed: u32::MAX,
            attention_check: false,
            url_params: params,
        },
        Response {
            participant_id: "@p2".into(),
            participant_index: 1,
            study_id: "paper-replication".into(),
            trial_index: 41,
            stimulus_id: "-dance".into(),
            practice: true,
            scale: "gender".into(),
            score: 1.0,
            level_index: 4,
            response_time_ms: 0.0,
            seed: 7,
            attention_check: true,
            url_params: other,
        },
    ]
}

#[test]
fn csv_round_trips_rows_exactly() {
    let rows = rows();
    let csv = write_csv(&rows);
    assert_eq!(read_csv("r.csv", &csv).unwrap(), rows);
    assert_eq!(read_result_file("r.csv", &csv).unwrap(), rows);
}

#[test]
fn json_round_trips_rows_exactly() {
    let rows = rows();
    let json = write_json(&rows);
    assert_eq!(read_json("r.json", &json).unwrap(), rows);
    assert_eq!(read_result_file("r.json", &json).unwrap(), rows);
    let bare = serde_json::to_string(&rows).unwrap();
    assert_eq!(read_result_file("bare.json", &bare).unwrap(), rows);
    assert!(json.contains("\"responseTimeMs\""), "camelCase field names");
}

#[test]
fn csv_is_tidy_with_sorted_url_columns_and_neutralised_formulas() {
    let csv = write_csv(&rows());
    let header = csv.lines().next().unwrap();
    let mut want: Vec<String> = CSV_COLUMNS.iter().map(|s| s.to_string()).collect();
    for k in ["PROLIFIC_PID", "SESSION_ID", "STUDY_ID", "workerId"] {
        want.push(format!("url.{k}"));
    }
    assert_eq!(header, want.join(","));
    // No field may start with a formula character once written.
    for field in [
        "'+p1",
        "'@p2",
        "'-dance",
        "\"'=HYPERLINK(\"\"http://evil\"\")\"",
        "''already quoted",
    ] {
        assert!(csv.contains(field), "{field} missing in\n{csv}");
    }
    // Numbers are left alone: a score of -0.5 is a number, not a formula.
    assert!(csv.contains(",-0.5,"));
    assert!(csv.ends_with("\r\n"));
}

#[test]
fn csv_reader_names_file_line_and_column_of_a_bad_number() {
    let mut csv = write_csv(&rows()[..1]);
    csv = csv.replace(",-0.5,", ",minus half,");
    let e = read_csv("results-3.csv", &csv).unwrap_err();
    match &e {
        StudyError::Csv {
            file,
            line,
            column,
            reason,
        } => {
            assert_eq!(file, "results-3.csv");
            assert_eq!(*line, 2);
            let row = csv.lines().nth(1).unwrap();
            assert_eq!(*column, row.find("minus").unwrap() + 1);
            assert!(reason.contains("score"), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(e.code(), "study.csv");
    assert!(e.to_string().starts_with("results-3.csv:2:"), "{e}");
}

#[test]
fn csv_reader_rejects_missing_columns_ragged_rows_and_non_finite_scores() {
    let e = read_csv("a.csv", "participant_id,score\r\np,1\r\n").unwrap_err();
    assert!(
        matches!(&e, StudyError::Csv { line: 1, reason, .. } if reason.contains("participant_index")),
        "{e:?}"
    );

    let csv = write_csv(&rows()[..1]);
    let ragged = format!("{csv}x,y\r\n");
    let e = read_csv("b.csv", &ragged).unwrap_err();
    assert!(matches!(e, StudyError::Csv { line: 4, .. }), "{e:?}");

    let nan = csv.replace(",-0.5,", ",NaN,");
    assert!(matches!(
        read_csv("c.csv", &nan),
        Err(StudyError::Csv { line: 2, .. })
    ));
    assert!(
        read_csv("d.csv", "").is_err(),
        "an empty file has no header"
    );
}

#[test]
fn json_reader_rejects_foreign_formats_with_the_file_name() {
    let e = read_json("x.json", r#"{"format":"other","version":1,"responses":[]}"#).unwrap_err();
    assert!(
        matches!(&e, StudyError::Response { file, .. } if file == "x.json"),
        "{e:?}"
    );
    let e = read_json("y.json", "{\"format\": ").unwrap_err();
    assert!(
        matches!(&e, StudyError::Json { file, line: 1, .. } if file == "y.json"),
        "{e:?}"
    );
}
