use clap::{Parser, Subcommand};
use std::process::ExitCode;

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
        Command::Study { command } => crate::study_cmd::run(command),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
