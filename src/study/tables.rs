//! The analysis tables as CSV, for the page's "export" buttons. Same
//! quoting and formula neutralisation as the result files; an undefined
//! test leaves t, p and dz empty and says why in `note`, never "NaN".

use super::analysis::{Analysis, ScaleTest};
use super::csv::quote_field;
use super::responses::neutralise_formula;
use super::stats::{Alternative, TestResult};

fn push_row(out: &mut String, fields: &[String]) {
    let quoted: Vec<String> = fields.iter().map(|f| quote_field(f)).collect();
    out.push_str(&quoted.join(","));
    out.push_str("\r\n");
}

fn num(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| v.to_string())
}

fn text(s: &str) -> String {
    neutralise_formula(s)
}

/// One row per stimulus x scale: n, mean, sd.
pub fn means_csv(analysis: &Analysis) -> String {
    let mut out = String::new();
    let header = [
        "stimulus_id",
        "label",
        "input_id",
        "attribute",
        "scale",
        "n",
        "mean",
        "sd",
    ];
    push_row(&mut out, &header.map(String::from));
    for s in &analysis.stimuli {
        for m in &s.scales {
            push_row(
                &mut out,
                &[
                    text(&s.stimulus_id),
                    text(&s.label),
                    text(s.input_id.as_deref().unwrap_or("")),
                    text(s.attribute.as_deref().unwrap_or("")),
                    text(&m.scale_id),
                    m.n.to_string(),
                    num(m.mean),
                    num(m.sd),
                ],
            );
        }
    }
    out
}

/// One row per output x scale: the target test (one-tailed) and the side
/// effects (two-sided).
pub fn tests_csv(analysis: &Analysis) -> String {
    let mut out = String::new();
    let header = [
        "stimulus_id",
        "label",
        "input_id",
        "filter_id",
        "attribute",
        "filter_alpha",
        "scale",
        "role",
        "alternative",
        "n",
        "mean_diff",
        "sd_diff",
        "t",
        "df",
        "p",
        "cohens_dz",
        "significant",
        "shifted_towards",
        "note",
    ];
    push_row(&mut out, &header.map(String::from));
    for o in &analysis.outputs {
        let rows = o
            .target
            .iter()
            .map(|t| ("target", t))
            .chain(o.side_effects.iter().map(|t| ("side_effect", t)));
        for (role, st) in rows {
            let mut fields = vec![
                text(&o.stimulus_id),
                text(&o.label),
                text(&o.input_id),
                text(&o.filter_id),
                text(&o.attribute),
                o.filter_alpha.to_string(),
                text(&st.scale_id),
                role.to_string(),
            ];
            fields.extend(test_fields(st));
            push_row(&mut out, &fields);
        }
    }
    out
}

fn test_fields(st: &ScaleTest) -> Vec<String> {
    let alternative = match st.alternative {
        Alternative::Less => "less",
        Alternative::Greater => "greater",
        Alternative::TwoSided => "two-sided",
    };
    let note = match st.test.result {
        TestResult::Defined { .. } => String::new(),
        TestResult::Undefined { reason, .. } => reason.describe().to_string(),
    };
    vec![
        alternative.to_string(),
        st.test.n.to_string(),
        num(st.test.mean_diff),
        num(st.test.sd_diff),
        num(st.test.result.t()),
        num(st.test.result.df()),
        num(st.test.result.p()),
        num(st.test.cohens_dz),
        st.significant.to_string(),
        text(st.shifted_towards.as_deref().unwrap_or("")),
        note,
    ]
}

/// One row per participant: files, ratings, attention checks, exclusion.
pub fn participants_csv(analysis: &Analysis) -> String {
    let mut out = String::new();
    let header = [
        "participant_id",
        "files",
        "ratings",
        "checks_answered",
        "checks_failed",
        "excluded",
    ];
    push_row(&mut out, &header.map(String::from));
    for p in &analysis.participants {
        push_row(
            &mut out,
            &[
                text(&p.participant_id),
                text(&p.files.join(";")),
                p.ratings.to_string(),
                p.checks_answered.to_string(),
                p.checks_failed.to_string(),
                p.excluded.to_string(),
            ],
        );
    }
    out
}
