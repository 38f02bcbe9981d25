//! `stylefilter study ...`: the questionnaire core from the shell. The paper
//! design for a set of clips and filters, and the analysis of result files
//! into the same tables and figures the page shows.

use anyhow::{Context, Result};
use clap::Subcommand;
use std::path::{Path, PathBuf};
use stylefilter::study::tables::{means_csv, participants_csv, tests_csv};
use stylefilter::study::{
    analyse, paper_design, paper_figure_svg, read_result_file, AnalysisOptions, ClipRef,
    FilterSpec, InputSpec, PaperFigure, ResultSet, StudyDesign,
};

#[derive(Subcommand)]
pub enum StudyCommand {
    /// Write the paper's design: every input, and every input x filter output.
    PaperDesign {
        /// Input clips as `id=url` (the id names the stimulus).
        #[arg(long = "input", required = true)]
        inputs: Vec<String>,
        /// Filters as `id=attribute` (alpha 1.5) or `id=attribute@alpha`.
        #[arg(long = "filter", required = true)]
        filters: Vec<String>,
        /// Where to write the design JSON.
        #[arg(short, long)]
        out: PathBuf,
    },
    /// Analyse result files (CSV or JSON) against a design.
    Analyse {
        #[arg(long)]
        design: PathBuf,
        /// Significance level (p < alpha counts).
        #[arg(long, default_value_t = 0.05)]
        alpha: f64,
        /// Attention-check failures allowed before a participant is excluded.
        #[arg(long, default_value_t = 0)]
        max_failed_checks: usize,
        /// Folder for means.csv, tests.csv, participants.csv, analysis.json,
        /// fig8.svg and fig9.svg.
        #[arg(short, long)]
        out: PathBuf,
        /// A `stylefilter collect` database: its answers to this design's
        /// study are analysed (with any result files given too).
        #[arg(long)]
        db: Option<PathBuf>,
        #[arg(required_unless_present = "db")]
        results: Vec<PathBuf>,
    },
}

pub fn run(command: StudyCommand) -> Result<()> {
    match command {
        StudyCommand::PaperDesign {
            inputs,
            filters,
            out,
        } => {
            let inputs = inputs
                .iter()
                .map(|s| parse_input(s))
                .collect::<Result<Vec<_>>>()?;
            let filters = filters
                .iter()
                .map(|s| parse_filter(s))
                .collect::<Result<Vec<_>>>()?;
            let design = paper_design(&inputs, &filters)?;
            std::fs::write(&out, design.to_json())
                .with_context(|| format!("writing {}", out.display()))?;
            println!(
                "{} stimuli written to {}",
                design.stimuli.len(),
                out.display()
            );
            Ok(())
        }
        StudyCommand::Analyse {
            design,
            alpha,
            max_failed_checks,
            out,
            db,
            results,
        } => {
            let text = read(&design)?;
            let design = StudyDesign::from_json(&design.display().to_string(), &text)?;
            let mut sets = Vec::new();
            if let Some(path) = db {
                let db = crate::collect::open_existing(&path)?;
                let study = crate::collect::pick_study(&db, Some(design.id.clone()))?;
                sets.push(ResultSet {
                    file: path.display().to_string(),
                    responses: db.responses(&study)?,
                });
            }
            for path in &results {
                let name = path.display().to_string();
                let responses = read_result_file(&name, &read(path)?)?;
                sets.push(ResultSet {
                    file: name,
                    responses,
                });
            }
            let options = AnalysisOptions {
                alpha,
                max_failed_checks,
            };
            let analysis = analyse(&design, &sets, &options)?;
            std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
            let analysis_json = serde_json::to_string_pretty(&analysis)?;
            let mut files = vec![
                ("means.csv", means_csv(&analysis)),
                ("tests.csv", tests_csv(&analysis)),
                ("participants.csv", participants_csv(&analysis)),
                ("analysis.json", analysis_json),
            ];
            // The paper's figures exist only when the design has its scales.
            for (name, fig) in [
                ("fig8.svg", PaperFigure::GenderAge),
                ("fig9.svg", PaperFigure::GenderEmotion),
            ] {
                if let Ok(svg) = paper_figure_svg(&analysis, &design, fig) {
                    files.push((name, svg));
                }
            }
            for (name, body) in files {
                let path = out.join(name);
                std::fs::write(&path, body)
                    .with_context(|| format!("writing {}", path.display()))?;
            }
            for w in &analysis.warnings {
                eprintln!("warning: {w}");
            }
            println!(
                "{} participants ({} excluded); {} of {} outputs significant at p < {}",
                analysis.participants.len(),
                analysis.participants.len() - analysis.included_participants,
                analysis.significant_outputs,
                analysis.tested_outputs,
                alpha
            );
            Ok(())
        }
    }
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))
}

fn parse_input(spec: &str) -> Result<InputSpec> {
    let (id, url) = spec
        .split_once('=')
        .with_context(|| format!("--input {spec:?}: expected id=url"))?;
    let name = url.rsplit('/').next().unwrap_or(url).to_string();
    Ok(InputSpec {
        id: id.to_string(),
        label: id.to_string(),
        clip: ClipRef {
            name,
            url: Some(url.to_string()),
            embedded_bvh: None,
        },
    })
}

fn parse_filter(spec: &str) -> Result<FilterSpec> {
    let (id, rest) = spec
        .split_once('=')
        .with_context(|| format!("--filter {spec:?}: expected id=attribute"))?;
    let (attribute, alpha) = match rest.split_once('@') {
        Some((a, alpha)) => (
            a,
            alpha
                .parse::<f64>()
                .with_context(|| format!("--filter {spec:?}: alpha {alpha:?} is not a number"))?,
        ),
        None => (rest, stylefilter::study::design::PAPER_ALPHA),
    };
    Ok(FilterSpec {
        id: id.to_string(),
        attribute: attribute.to_string(),
        alpha,
        link: None,
    })
}
