//! Everything the analysis view shows, from the texts of dropped files in
//! one call: each file read (CSV or JSON), the analysis, its three CSV
//! tables and the paper's two figures. A file that cannot be read is listed
//! with its error (file:line:column and code) and the rest are still
//! analysed, so one bad upload never hides the others.

use super::analysis::{analyse, Analysis, AnalysisOptions, ResultSet};
use super::design::StudyDesign;
use super::plot::{paper_figure_svg, PaperFigure};
use super::responses::read_result_file;
use super::tables::{means_csv, participants_csv, tests_csv};
use super::StudyError;
use serde::{Deserialize, Serialize};

/// A dropped file: its name and its text.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct ResultText {
    pub file: String,
    pub text: String,
}

/// A file that could not be read.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct FileProblem {
    pub file: String,
    pub code: String,
    pub message: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Report {
    pub analysis: Analysis,
    /// Files read, with their row counts.
    pub files_read: Vec<(String, usize)>,
    pub file_problems: Vec<FileProblem>,
    pub means_csv: String,
    pub tests_csv: String,
    pub participants_csv: String,
    /// Fig. 8 (gender x age) and Fig. 9 (gender x emotion); `None` when the
    /// design lacks those scales (a custom study).
    pub fig8_svg: Option<String>,
    pub fig9_svg: Option<String>,
}

/// Reads every file, analyses those that read, and renders the tables and
/// figures. Fails only when the design or the options are invalid.
pub fn analyse_texts(
    design: &StudyDesign,
    files: &[ResultText],
    options: &AnalysisOptions,
) -> Result<Report, StudyError> {
    let mut sets = Vec::new();
    let mut file_problems = Vec::new();
    for f in files {
        match read_result_file(&f.file, &f.text) {
            Ok(responses) => sets.push(ResultSet {
                file: f.file.clone(),
                responses,
            }),
            Err(e) => file_problems.push(FileProblem {
                file: f.file.clone(),
                code: e.code().to_string(),
                message: e.to_string(),
            }),
        }
    }
    let analysis = analyse(design, &sets, options)?;
    let figure = |fig| paper_figure_svg(&analysis, design, fig).ok();
    Ok(Report {
        files_read: sets
            .iter()
            .map(|s| (s.file.clone(), s.responses.len()))
            .collect(),
        file_problems,
        means_csv: means_csv(&analysis),
        tests_csv: tests_csv(&analysis),
        participants_csv: participants_csv(&analysis),
        fig8_svg: figure(PaperFigure::GenderAge),
        fig9_svg: figure(PaperFigure::GenderEmotion),
        analysis,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::design::{paper_design, ClipRef, FilterSpec, InputSpec};
    use crate::study::responses::{write_csv, write_json, Response};
    use std::collections::BTreeMap;

    fn design() -> StudyDesign {
        let inputs = [InputSpec {
            id: "walk".into(),
            label: "walk".into(),
            clip: ClipRef {
                name: "walk.bvh".into(),
                url: Some("https://example.org/walk.bvh".into()),
                embedded_bvh: None,
            },
        }];
        let filters = [FilterSpec {
            id: "old".into(),
            attribute: "elderish".into(),
            alpha: 1.5,
            link: None,
        }];
        paper_design(&inputs, &filters).unwrap()
    }

    /// Participant p rates the input 0 on age and the output -0.5 - p/4.
    fn rows(design: &StudyDesign, p: u32) -> Vec<Response> {
        let mut out = Vec::new();
        for (trial, (stimulus, age)) in [("walk", 0.0), ("walk+old", -0.5 - p as f64 / 4.0)]
            .into_iter()
            .enumerate()
        {
            for scale in &design.scales {
                let score = if scale.id == "age" { age } else { 0.5 };
                out.push(Response {
                    participant_id: format!("p{p}"),
                    participant_index: p,
                    study_id: design.id.clone(),
                    trial_index: trial as u32,
                    stimulus_id: stimulus.into(),
                    practice: false,
                    scale: scale.id.clone(),
                    score,
                    level_index: scale.scores.iter().position(|&s| s == score).unwrap_or(0) as u32,
                    response_time_ms: 1000.0,
                    seed: 1,
                    attention_check: false,
                    url_params: BTreeMap::new(),
                });
            }
        }
        out
    }

    #[test]
    fn report_reads_csv_and_json_lists_bad_files_and_renders_both_figures() {
        let d = design();
        let files = vec![
            ResultText {
                file: "p0.csv".into(),
                text: write_csv(&rows(&d, 0)),
            },
            ResultText {
                file: "p1.json".into(),
                text: write_json(&rows(&d, 1)),
            },
            ResultText {
                file: "p2.csv".into(),
                text: write_csv(&rows(&d, 2)),
            },
            ResultText {
                file: "broken.csv".into(),
                text: "participant_id\n\"open".into(),
            },
        ];
        let report = analyse_texts(&d, &files, &AnalysisOptions::default()).unwrap();
        assert_eq!(report.files_read.len(), 3);
        assert_eq!(report.files_read[0], ("p0.csv".to_string(), 6));
        assert_eq!(report.file_problems.len(), 1);
        assert_eq!(report.file_problems[0].code, "study.csv");
        assert!(report.file_problems[0]
            .message
            .starts_with("broken.csv:2:1"));
        assert_eq!(report.analysis.included_participants, 3);
        // Differences -0.5, -0.75, -1: mean -0.75, sd 0.25, t = -0.75 / (0.25 / sqrt 3).
        let target = report.analysis.outputs[0].target.as_ref().unwrap();
        let t = target.test.result.t().unwrap();
        assert!((t - (-0.75 / (0.25 / 3f64.sqrt()))).abs() < 1e-12, "t {t}");
        assert_eq!(report.analysis.significant_outputs, 1);
        // Gender and emotion never move (0.5 everywhere): undefined, not NaN.
        assert!(report.tests_csv.contains("undefined: zero variance"));
        assert!(!report.tests_csv.contains("NaN"));
        assert!(report.fig8_svg.as_deref().unwrap().starts_with("<svg"));
        assert!(report.fig9_svg.is_some());
    }

    #[test]
    fn a_custom_design_without_the_paper_scales_has_no_figures() {
        let mut d = design();
        d.scales.retain(|s| s.id == "age");
        let files = [ResultText {
            file: "p0.csv".into(),
            text: write_csv(&rows(&design(), 0)),
        }];
        let report = analyse_texts(&d, &files, &AnalysisOptions::default()).unwrap();
        assert_eq!(report.fig8_svg, None);
        assert_eq!(report.fig9_svg, None);
        assert!(report.means_csv.starts_with("stimulus_id,"));
    }
}
