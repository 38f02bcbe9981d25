use crate::learning;
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use stylefilter::app::experiment::Training;

#[derive(Parser)]
#[command(
    name = "stylefilter",
    version,
    about = "Learn and apply style translation filters to BVH motion"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the crate version and the core's build target.
    Version,
    /// Describe BVH files: joints, channel layout, frames, fps, unit and up-axis guesses, warnings.
    Inspect(crate::inspect::InspectArgs),
    /// Run the core's benchmarks (parse throughput on the largest BVH file, ...).
    Bench(crate::bench::BenchArgs),
    /// Learn a style filter from neutral and styled BVH clips.
    Train {
        /// Neutral clips (the paper's group B).
        #[arg(long, num_args = 1.., required_unless_present = "recipe")]
        neutral: Vec<PathBuf>,
        /// Styled clips (group A); their attribute comes from --attribute or the file names.
        #[arg(long, num_args = 1.., required_unless_present = "recipe")]
        styled: Vec<PathBuf>,
        /// A recipe link (`#r=`): retrain it from local copies of its clips
        /// (--data), to the same filter the page trains from the link.
        #[arg(long, requires = "data", conflicts_with_all = ["neutral", "styled", "attribute", "content", "preset"])]
        recipe: Option<String>,
        /// The folder holding the recipe's clips: each as its path below
        /// the recipe's base URL, or by its file name.
        #[arg(long, requires = "recipe")]
        data: Option<PathBuf>,
        #[arg(long)]
        attribute: Option<String>,
        /// The content the clips perform, for phase matching: `CONTENT` for
        /// every clip, or `FILE=CONTENT` for one (FILE as given or its file
        /// name). Without it, file names such as `x_walk_old_001.bvh` group
        /// clips where they pair a neutral with a styled take; all other
        /// clips train together as one content.
        #[arg(long, num_args = 1..)]
        content: Vec<String>,
        /// carry (the default: per-joint posture and amplitude change, which
        /// carries to contents unlike the training ones), paper (the paper's
        /// method exactly) or unified.
        #[arg(long, default_value = "carry")]
        preset: String,
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Apply a filter to a BVH clip: q_out = q_in + alpha f(q_in).
    Apply {
        filter: PathBuf,
        input: PathBuf,
        #[arg(short, long)]
        output: PathBuf,
        /// Strength (default: the filter's).
        #[arg(long)]
        alpha: Option<f64>,
        /// frametime (the paper), resample (keep the fps) or keep.
        #[arg(long, default_value = "frametime")]
        speed: String,
        #[command(flatten)]
        shaping: crate::shaping_args::ShapingArgs,
    },
    /// Style gap closure of a filtered clip against real styled takes.
    Evaluate {
        #[arg(long)]
        input: PathBuf,
        /// The filtered clip to judge; or give --filter instead.
        #[arg(long, required_unless_present = "filter", conflicts_with = "filter")]
        filtered: Option<PathBuf>,
        /// A filter file: apply it to --input at each --alpha and judge each
        /// output (closure across α: where it peaks).
        #[arg(long)]
        filter: Option<PathBuf>,
        #[arg(long, value_delimiter = ',', default_value = "0,0.5,1,1.5,2")]
        alpha: Vec<f64>,
        /// With --filter: the shaping each output is made with.
        #[command(flatten)]
        shaping: crate::shaping_args::ShapingArgs,
        #[arg(long, num_args = 1.., required = true)]
        styled: Vec<PathBuf>,
        /// Align the shorter clip to a stretch of the longer (cyclic clips).
        #[arg(long)]
        subsequence: bool,
        #[arg(long)]
        json: bool,
    },
    /// The paper's Table I: phase step of each attribute's mean walk.
    Table {
        #[arg(long, default_value = "../shared/data/bandai-namco-1/data")]
        data: PathBuf,
        /// carry (default), paper or unified.
        #[arg(long, default_value = "carry")]
        preset: String,
    },
    /// Closure table: six filters applied to every other content of the dataset.
    Closure {
        #[arg(long, default_value = "../shared/data/bandai-namco-1/data")]
        data: PathBuf,
        /// carry (default), paper or unified.
        #[arg(long, default_value = "carry")]
        preset: String,
        /// walks (the paper: each attribute's walks in, every other content
        /// out), loco (leave one content out), takes (walk take 001 in,
        /// take 002 out, and the reverse) or self (each content's own
        /// takes in: the most the preset reaches when it has seen the
        /// content, a ceiling for the others).
        #[arg(long, default_value = "walks")]
        training: String,
        #[arg(long, value_delimiter = ',', default_value = "1,1.5")]
        alpha: Vec<f64>,
        #[arg(long)]
        json: bool,
    },
    /// Filters as links and QR codes: encode, decode, qr, table, recipe.
    Share {
        #[command(subcommand)]
        command: crate::share_cmd::ShareCommand,
    },
    /// Run a study online: serve the page, keep answers in SQLite (export, close, open).
    Collect(crate::collect::CollectArgs),
    /// Questionnaire: write the paper's design, analyse result files.
    Study {
        #[command(subcommand)]
        command: crate::study_cmd::StudyCommand,
    },
}

pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: anyhow::Result<()> = match cli.command {
        Command::Version => {
            println!("stylefilter {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        Command::Inspect(args) => match crate::inspect::run(&args) {
            // Each bad file was already reported as `file:line:col: message`.
            Ok(false) => return ExitCode::from(2),
            other => other.map(|_| ()),
        },
        Command::Bench(args) => crate::bench::run(&args),
        Command::Collect(args) => crate::collect::run(args),
        Command::Study { command } => crate::study_cmd::run(command),
        Command::Share { command } => crate::share_cmd::run(command),
        Command::Train {
            recipe: Some(recipe),
            data: Some(data),
            output,
            ..
        } => learning::train_recipe(&recipe, &data, &output),
        Command::Train {
            neutral,
            styled,
            attribute,
            content,
            preset,
            output,
            ..
        } => learning::parse_preset(&preset)
            .and_then(|p| learning::train(&neutral, &styled, attribute, &content, p, &output)),
        Command::Apply {
            filter,
            input,
            output,
            alpha,
            speed,
            shaping,
        } => learning::parse_speed(&speed)
            .and_then(|s| learning::apply(&filter, &input, &output, alpha, s, &shaping)),
        Command::Evaluate {
            input,
            filtered,
            filter,
            alpha,
            shaping,
            styled,
            subsequence,
            json,
        } => match (filtered, filter) {
            (Some(filtered), _) => {
                learning::evaluate_files(&input, &filtered, &styled, subsequence, json)
            }
            (None, Some(filter)) => learning::evaluate_alphas(
                &input,
                &filter,
                &alpha,
                &shaping,
                &styled,
                subsequence,
                json,
            ),
            (None, None) => unreachable!("clap requires --filtered or --filter"),
        },
        Command::Table { data, preset } => {
            learning::parse_preset(&preset).and_then(|p| learning::table(&data, p))
        }
        Command::Closure {
            data,
            preset,
            training,
            alpha,
            json,
        } => learning::parse_preset(&preset).and_then(|p| {
            let training = match training.as_str() {
                "walks" => Training::Walks,
                "loco" => Training::LeaveOneContentOut,
                "takes" => Training::HeldOutTakes,
                "self" => Training::InSample,
                other => anyhow::bail!("unknown training {other:?} (walks, loco, takes, self)"),
            };
            learning::closure(&data, p, training, &alpha, json)
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
