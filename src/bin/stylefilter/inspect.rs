//! `stylefilter inspect FILE...`: the file system side of `crate::inspect`.

use std::path::PathBuf;
use stylefilter::motion::inspect::{inspect, Overrides};
use stylefilter::motion::metadata::{LengthUnit, UpAxis};

#[derive(clap::Args)]
pub struct InspectArgs {
    /// BVH files to describe.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Print one JSON array (one object per file) instead of text.
    #[arg(long)]
    json: bool,
    /// Length unit to use instead of the guess: mm, cm, m, in or ft.
    #[arg(long, value_parser = parse_unit)]
    unit: Option<LengthUnit>,
    /// Up axis to use instead of the guess: Y or Z.
    #[arg(long, value_parser = parse_up)]
    up: Option<UpAxis>,
}

fn parse_unit(s: &str) -> Result<LengthUnit, String> {
    LengthUnit::from_symbol(s)
        .ok_or_else(|| format!("unknown unit `{s}` (use mm, cm, m, in or ft)"))
}

fn parse_up(s: &str) -> Result<UpAxis, String> {
    UpAxis::from_symbol(s).ok_or_else(|| format!("unknown up axis `{s}` (use Y or Z)"))
}

/// Every file is inspected even when one fails; `Ok(false)` if any failed,
/// so the CLI exits 2 after reporting them all.
pub fn run(args: &InspectArgs) -> anyhow::Result<bool> {
    let overrides = Overrides {
        unit: args.unit,
        up_axis: args.up,
    };
    let mut all_ok = true;
    let mut json = Vec::new();
    for path in &args.files {
        let name = path.display().to_string();
        let result = std::fs::read(path)
            .map_err(|e| (format!("{name}: cannot read: {e}"), None))
            .and_then(|bytes| {
                inspect(&name, &bytes, overrides).map_err(|e| (e.to_string(), Some(e)))
            });
        match result {
            Ok(report) => {
                if args.json {
                    json.push(serde_json::to_value(&report)?);
                } else {
                    print!("{}", report.to_text());
                }
            }
            Err((message, bvh_error)) => {
                all_ok = false;
                eprintln!("{message}");
                if args.json {
                    let (code, line, column) =
                        bvh_error.map_or(("io", 0, 0), |e| (e.code(), e.line, e.column));
                    json.push(serde_json::json!({
                        "file": name,
                        "error": { "code": code, "line": line, "column": column, "message": message },
                    }));
                }
            }
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&json)?);
    }
    Ok(all_ok)
}
