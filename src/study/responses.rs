//! Response rows and the result files that carry them: tidy CSV (one row per
//! participant x stimulus x scale) and JSON. Both read back into the same
//! rows; errors name the file, line and column.
//!
//! CSV follows RFC 4180: fields holding a comma, quote, CR or LF are quoted
//! and quotes doubled; rows end in CRLF. Spreadsheet formula injection
//! (OWASP "CSV injection"): a participant-controlled text field (ids, URL
//! parameters) starting with `=`, `+`, `-`, `@`, tab or CR would run as a
//! formula in Excel or Sheets, so the writer prefixes it with an apostrophe.
//! To keep the mapping exact, a text field already starting with an
//! apostrophe gets one more, and the reader strips exactly one leading
//! apostrophe from every text field. Numbers we format ourselves are never
//! prefixed (a score of -0.5 stays a number).

use super::csv::{parse_records, quote_field};
use super::StudyError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One rating: a participant's answer on one scale for one stimulus.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Response {
    pub participant_id: String,
    /// Position among participants; picks the Latin square row.
    pub participant_index: u32,
    pub study_id: String,
    /// 0-based position of the trial in this participant's order.
    pub trial_index: u32,
    pub stimulus_id: String,
    pub practice: bool,
    /// Scale id (`gender`, `age`, `emotion`).
    pub scale: String,
    pub score: f64,
    pub level_index: u32,
    /// From stimulus onset to the answer.
    pub response_time_ms: f64,
    /// The seed this participant's order was shuffled from.
    pub seed: u32,
    pub attention_check: bool,
    /// Recruitment-platform parameters (PROLIFIC_PID, STUDY_ID, SESSION_ID, ...).
    pub url_params: BTreeMap<String, String>,
}

/// The JSON result file. The reader also accepts a bare array of responses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ResultFile {
    pub format: String,
    pub version: u32,
    pub responses: Vec<Response>,
}

pub const RESULT_FORMAT: &str = "stylefilter-study-results";
pub const RESULT_VERSION: u32 = 1;

/// Fixed CSV columns, in order; `url.<name>` columns follow, sorted.
pub const CSV_COLUMNS: [&str; 12] = [
    "participant_id",
    "participant_index",
    "study_id",
    "trial_index",
    "stimulus_id",
    "practice",
    "scale",
    "score",
    "level_index",
    "response_time_ms",
    "seed",
    "attention_check",
];

const URL_PREFIX: &str = "url.";

/// A text field made safe for spreadsheets (see the module doc).
pub fn neutralise_formula(field: &str) -> String {
    match field.chars().next() {
        Some('=' | '+' | '-' | '@' | '\t' | '\r' | '\'') => format!("'{field}"),
        _ => field.to_string(),
    }
}

fn restore_text(field: &str) -> String {
    field.strip_prefix('\'').unwrap_or(field).to_string()
}

/// Tidy CSV of `rows`, header first, CRLF line ends.
pub fn write_csv(rows: &[Response]) -> String {
    let url_keys: Vec<&String> = {
        let mut keys: Vec<&String> = rows.iter().flat_map(|r| r.url_params.keys()).collect();
        keys.sort();
        keys.dedup();
        keys
    };
    let mut out = String::new();
    let header: Vec<String> = CSV_COLUMNS
        .iter()
        .map(|c| c.to_string())
        .chain(
            url_keys
                .iter()
                .map(|k| neutralise_formula(&format!("{URL_PREFIX}{k}"))),
        )
        .collect();
    push_row(&mut out, &header);
    for r in rows {
        let text = |s: &str| neutralise_formula(s);
        let mut fields = vec![
            text(&r.participant_id),
            r.participant_index.to_string(),
            text(&r.study_id),
            r.trial_index.to_string(),
            text(&r.stimulus_id),
            r.practice.to_string(),
            text(&r.scale),
            r.score.to_string(),
            r.level_index.to_string(),
            r.response_time_ms.to_string(),
            r.seed.to_string(),
            r.attention_check.to_string(),
        ];
        fields.extend(
            url_keys
                .iter()
                .map(|k| text(r.url_params.get(*k).map_or("", |v| v))),
        );
        push_row(&mut out, &fields);
    }
    out
}

fn push_row(out: &mut String, fields: &[String]) {
    for (i, f) in fields.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&quote_field(f));
    }
    out.push_str("\r\n");
}

/// Reads a tidy CSV written by [`write_csv`] (or edited in a spreadsheet).
/// Unknown columns are ignored; missing fixed columns are an error.
pub fn read_csv(file: &str, text: &str) -> Result<Vec<Response>, StudyError> {
    let records = parse_records(file, text)?;
    let Some((header, rest)) = records.split_first() else {
        return Err(csv_error(file, 1, 1, "empty file: no header row".into()));
    };
    let names: Vec<String> = header
        .fields
        .iter()
        .map(|f| restore_text(&f.text))
        .collect();
    let mut index = [0usize; CSV_COLUMNS.len()];
    for (slot, col) in index.iter_mut().zip(CSV_COLUMNS) {
        *slot = names
            .iter()
            .position(|n| n == col)
            .ok_or_else(|| csv_error(file, header.line, 1, format!("missing column {col}")))?;
    }
    let url_cols: Vec<(usize, String)> = names
        .iter()
        .enumerate()
        .filter_map(|(i, n)| n.strip_prefix(URL_PREFIX).map(|k| (i, k.to_string())))
        .collect();
    let mut rows = Vec::with_capacity(rest.len());
    for rec in rest {
        if rec.fields.len() == 1 && rec.fields[0].text.is_empty() {
            continue;
        }
        if rec.fields.len() != names.len() {
            return Err(csv_error(
                file,
                rec.line,
                1,
                format!(
                    "row has {} fields, header has {}",
                    rec.fields.len(),
                    names.len()
                ),
            ));
        }
        let field = |k: usize| &rec.fields[index[k]];
        let text = |k: usize| restore_text(&field(k).text);
        let parse_err = |k: usize, what: &str| {
            let f = field(k);
            csv_error(
                file,
                f.line,
                f.column,
                format!("column {}: {:?} is not {what}", CSV_COLUMNS[k], f.text),
            )
        };
        let uint = |k: usize| {
            field(k)
                .text
                .trim()
                .parse::<u32>()
                .map_err(|_| parse_err(k, "a whole number"))
        };
        let real = |k: usize| {
            field(k)
                .text
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| parse_err(k, "a finite number"))
        };
        let flag = |k: usize| match field(k).text.trim() {
            "true" | "TRUE" | "1" => Ok(true),
            "false" | "FALSE" | "0" => Ok(false),
            _ => Err(parse_err(k, "true or false")),
        };
        let response_time_ms = real(9)?;
        if response_time_ms < 0.0 {
            return Err(parse_err(9, "a time >= 0"));
        }
        let url_params = url_cols
            .iter()
            .filter(|(i, _)| !rec.fields[*i].text.is_empty())
            .map(|(i, k)| (k.clone(), restore_text(&rec.fields[*i].text)))
            .collect();
        rows.push(Response {
            participant_id: text(0),
            participant_index: uint(1)?,
            study_id: text(2),
            trial_index: uint(3)?,
            stimulus_id: text(4),
            practice: flag(5)?,
            scale: text(6),
            score: real(7)?,
            level_index: uint(8)?,
            response_time_ms,
            seed: uint(10)?,
            attention_check: flag(11)?,
            url_params,
        });
    }
    Ok(rows)
}

fn csv_error(file: &str, line: usize, column: usize, reason: String) -> StudyError {
    StudyError::Csv {
        file: file.to_string(),
        line,
        column,
        reason,
    }
}

/// The JSON result file for `rows`.
pub fn write_json(rows: &[Response]) -> String {
    let file = ResultFile {
        format: RESULT_FORMAT.to_string(),
        version: RESULT_VERSION,
        responses: rows.to_vec(),
    };
    serde_json::to_string_pretty(&file).expect("responses hold only strings and finite numbers")
}

/// Reads a JSON result file (or a bare array of responses).
pub fn read_json(file: &str, text: &str) -> Result<Vec<Response>, StudyError> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Either {
        File(ResultFile),
        Rows(Vec<Response>),
    }
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| StudyError::json(file, &e))?;
    let rows = match serde_json::from_value::<Either>(value).map_err(|e| StudyError::Json {
        file: file.to_string(),
        line: 0,
        column: 0,
        reason: format!("not a result file or an array of responses: {e}"),
    })? {
        Either::Rows(rows) => rows,
        Either::File(f) if f.format == RESULT_FORMAT && f.version == RESULT_VERSION => f.responses,
        Either::File(f) => {
            return Err(StudyError::Response {
                file: file.to_string(),
                reason: format!(
                    "unsupported result format {} version {}",
                    f.format, f.version
                ),
            })
        }
    };
    for (i, r) in rows.iter().enumerate() {
        if !r.score.is_finite() || !r.response_time_ms.is_finite() || r.response_time_ms < 0.0 {
            return Err(StudyError::Response {
                file: file.to_string(),
                reason: format!(
                    "response {} has a non-finite score or a negative time",
                    i + 1
                ),
            });
        }
    }
    Ok(rows)
}

/// Reads either format: JSON when the text starts with `{` or `[`.
pub fn read_result_file(file: &str, text: &str) -> Result<Vec<Response>, StudyError> {
    match text
        .trim_start_matches('\u{feff}')
        .trim_start()
        .chars()
        .next()
    {
        Some('{' | '[') => read_json(file, text),
        _ => read_csv(file, text),
    }
}
