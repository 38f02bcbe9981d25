//! `stylefilter share`: filters as links and QR codes (the core's `codec`).
//! Files are read here; encoding, decoding and drawing are the core's.

use crate::learning::{read_clip, read_filter};
use anyhow::{bail, Context, Result};
use clap::Subcommand;
use std::path::{Path, PathBuf};
use stylefilter::app::experiment::{train, PAPER_ATTRIBUTES, TEST_CONTENTS};
use stylefilter::app::workspace::files::filter_file_bytes;
use stylefilter::codec::fidelity::{
    candidate_options, format_summary, format_table, measure, AttributeSummary,
};
use stylefilter::codec::qr::qr_svg;
use stylefilter::codec::recipe::{self, Recipe, RecipeClip, RecipeRole};
use stylefilter::codec::{filter_link_with, CompactOptions, Kind, ShareLink, Shared};
use stylefilter::filter::{FilterPredictor, LearnParams};

/// The origin links are written for when none is given.
const DEFAULT_ORIGIN: &str = "https://example.org/stylefilter/";

#[derive(Subcommand)]
pub enum ShareCommand {
    /// Print the share link of a filter file and its length.
    Encode {
        filter: PathBuf,
        #[arg(long, default_value = DEFAULT_ORIGIN)]
        origin: String,
        /// exact (default: the same filter bit for bit), fine (16-bit),
        /// compact (truncated, approximate) or qr (format 2, what the page's
        /// compact link uses; QR-sized for floored filters: see `share table`).
        #[arg(long, default_value = "exact")]
        form: String,
    },
    /// Print what a link (filter or recipe) holds; with -o, write a filter
    /// link's filter as a filter file (the bytes `train` writes).
    Decode {
        link: String,
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Write the QR code of a link as SVG to stdout.
    Qr {
        link: String,
        #[arg(long, default_value_t = 4)]
        module_px: usize,
    },
    /// Size/fidelity table of the link forms on the dataset's test contents:
    /// of one filter file (per clip), or, without --filter, of the six
    /// attributes' walk filters trained here (per attribute).
    Table {
        /// The dataset's data folder (bandai-namco-1/data).
        data: PathBuf,
        /// A filter file (trained on the walks); its forms are compared.
        #[arg(long)]
        filter: Option<PathBuf>,
        /// Presets to train when no --filter is given (carry, paper, unified).
        #[arg(long, value_delimiter = ',', default_value = "paper,unified")]
        preset: Vec<String>,
        #[arg(long, default_value_t = DEFAULT_ORIGIN.len())]
        origin_bytes: usize,
    },
    /// Print a recipe link: clips under a base URL, then how to train.
    Recipe {
        #[arg(long)]
        base_url: String,
        /// Neutral clip paths under the base URL.
        #[arg(long, num_args = 1.., required = true)]
        neutral: Vec<String>,
        #[arg(long, num_args = 1.., required = true)]
        styled: Vec<String>,
        #[arg(long)]
        attribute: String,
        #[arg(long, default_value = "walk")]
        content: String,
        /// carry (the default, as in `train` and the page), paper or unified.
        #[arg(long, default_value = "carry")]
        preset: String,
        #[arg(long, default_value = DEFAULT_ORIGIN)]
        origin: String,
    },
}

fn form(name: &str) -> Result<CompactOptions> {
    Ok(match name {
        "exact" => CompactOptions::exact(),
        "fine" => CompactOptions::fine(),
        "compact" => CompactOptions::default(),
        "qr" => CompactOptions::qr(),
        other => bail!("unknown form {other:?} (exact, fine, compact, qr)"),
    })
}

fn print_link(link: &ShareLink) {
    println!("{}", link.link);
    eprintln!(
        "{} bytes; {}",
        link.bytes,
        if link.fits_qr {
            "fits a QR code".to_string()
        } else {
            format!(
                "too long for a QR code ({} max): share the link or the file",
                stylefilter::codec::QR_MAX_BYTES
            )
        }
    );
}

pub fn run(command: ShareCommand) -> Result<()> {
    match command {
        ShareCommand::Encode {
            filter,
            origin,
            form: name,
        } => {
            let f = read_filter(&filter)?;
            print_link(&filter_link_with(&origin, &f, &form(&name)?)?);
        }
        ShareCommand::Decode { link, output } => match crate::learning::read_link(&link)? {
            Shared::Recipe(r) if output.is_some() => {
                return Err(crate::learning::recipe_is_not_a_filter(&link, &r))
            }
            Shared::Filter(f) => {
                FilterPredictor::new(&f)?;
                if let Some(path) = output {
                    let bytes = filter_file_bytes(&f)?;
                    std::fs::write(&path, &bytes)
                        .with_context(|| format!("writing {}", path.display()))?;
                    eprintln!("wrote {} ({} bytes)", path.display(), bytes.len());
                }
                println!("filter: {}", f.attribute);
                println!("preset: {}", f.provenance.preset);
                for (clip, role) in &f.provenance.clips {
                    println!("  trained on {clip} ({role})");
                }
                println!(
                    "expects: motion root {}, {} joints{}: {}",
                    f.motion_root,
                    f.joints.len(),
                    if f.include_root_tilt {
                        " + root tilt"
                    } else {
                        ""
                    },
                    f.joints.join(", ")
                );
                println!(
                    "step-size ratio {:.4}, default alpha {}",
                    f.step_ratio, f.default_alpha
                );
                println!(
                    "model: {} dims, {} GP parts",
                    f.model.dim,
                    f.model.parts.len()
                );
            }
            Shared::Recipe(r) => {
                println!("recipe: {} ({})", r.attribute, r.preset.name());
                for (i, c) in r.clips.iter().enumerate() {
                    println!(
                        "  {:?} {} {}",
                        c.role,
                        c.content,
                        r.url(i).unwrap_or_default()
                    );
                }
            }
        },
        ShareCommand::Qr { link, module_px } => println!("{}", qr_svg(&link, module_px)?),
        ShareCommand::Table {
            data,
            filter: Some(filter),
            origin_bytes,
            ..
        } => table(&data, &filter, origin_bytes)?,
        ShareCommand::Table {
            data,
            filter: None,
            preset,
            origin_bytes,
        } => attribute_table(&data, &preset, origin_bytes)?,
        ShareCommand::Recipe {
            base_url,
            neutral,
            styled,
            attribute,
            content,
            preset,
            origin,
        } => {
            let preset = crate::learning::parse_preset(&preset)?;
            let clip = |path: &String, role| RecipeClip {
                path: path.clone(),
                content: content.clone(),
                role,
            };
            let mut clips: Vec<RecipeClip> = neutral
                .iter()
                .map(|p| clip(p, RecipeRole::Neutral))
                .collect();
            clips.extend(styled.iter().map(|p| clip(p, RecipeRole::Styled)));
            let r = Recipe {
                attribute,
                preset,
                gp_cycles: None,
                base_url,
                clips,
            };
            print_link(&ShareLink::new(&origin, Kind::Recipe, &recipe::encode(&r)?));
        }
    }
    Ok(())
}

fn test_clips(data: &Path) -> Result<Vec<stylefilter::Clip>> {
    TEST_CONTENTS
        .iter()
        .map(|c| read_clip(&data.join(format!("dataset-1_{c}_normal_001.bvh"))))
        .collect()
}

/// Trains each attribute's walk filter (both takes of normal and the
/// style) per preset, then prints the per-attribute table.
fn attribute_table(data: &Path, presets: &[String], origin_bytes: usize) -> Result<()> {
    let presets = presets
        .iter()
        .map(|p| crate::learning::parse_preset(p))
        .collect::<Result<Vec<_>>>()?;
    let library = crate::learning::read_library(data)?;
    let clips = test_clips(data)?;
    let forms = forms_knob()?;
    let mut summaries = Vec::new();
    for preset in presets {
        for (style, attribute) in PAPER_ATTRIBUTES {
            let set = library.training_set(style, &["walk"]);
            if set.is_empty() {
                eprintln!("{attribute}: no walk clips of style {style}; skipped");
                continue;
            }
            eprintln!("training {attribute} ({})", preset.name());
            let mut params = LearnParams::preset(preset);
            crate::learning::noise_floor_knob(&mut params)?;
            let filter = train(&set, params)?;
            summaries.push(AttributeSummary::measure_forms(&filter, &clips, &forms)?);
        }
    }
    print!("{}", format_summary(origin_bytes, &summaries));
    for s in &summaries {
        let (qr, faithful) = s.best(origin_bytes, 0.5);
        let describe = |r: Option<&stylefilter::codec::fidelity::FidelityRow>| {
            r.map_or("none".to_string(), |r| {
                format!(
                    "{} ({} bytes, worst {:.3} deg)",
                    r.representation,
                    origin_bytes + 3 + r.payload_bytes,
                    r.worst_rms_deg()
                )
            })
        };
        println!(
            "{} {}: smallest QR-sized form {}; smallest within 0.5 deg {}",
            s.attribute,
            s.preset,
            describe(qr),
            describe(faithful)
        );
    }
    Ok(())
}

/// Experiment knob `STYLEFILTER_SHARE_FORMS`: forms to compare instead of
/// the candidate list, `;`-separated, each `POSE_K/POSE_BITS/DELTA_K/DELTA_BITS/PARAM_BITS`
/// (K 0: every coefficient).
fn forms_knob() -> Result<Vec<(String, CompactOptions)>> {
    let Ok(text) = std::env::var("STYLEFILTER_SHARE_FORMS") else {
        return Ok(candidate_options());
    };
    text.split(';')
        .map(|f| {
            // `s/POSE_STEP_RAD/DELTA_STEP_RAD/PARAM_BITS/CORRECT(0|1)`: format 2.
            if let Some(rest) = f.strip_prefix("s/") {
                let v: Vec<f64> = rest
                    .split('/')
                    .map(str::parse)
                    .collect::<Result<_, _>>()
                    .with_context(|| format!("form {f:?}"))?;
                let [pose, delta, bits, correct] = v[..] else {
                    bail!("form {f:?} needs s/ and 4 numbers");
                };
                return Ok((
                    f.to_string(),
                    CompactOptions {
                        param_bits: bits as u8,
                        steps: Some(stylefilter::codec::TableSteps {
                            pose_step_rad: pose,
                            delta_step_rad: delta,
                            correct_targets: correct == 1.0,
                        }),
                        ..CompactOptions::default()
                    },
                ));
            }
            let v: Vec<usize> = f
                .split('/')
                .map(str::parse)
                .collect::<Result<_, _>>()
                .with_context(|| format!("form {f:?}"))?;
            let [pk, pb, dk, db, parb] = v[..] else {
                bail!("form {f:?} needs 5 numbers");
            };
            let k = |k: usize| if k == 0 { usize::MAX } else { k };
            Ok((
                f.to_string(),
                CompactOptions {
                    pose_coefficients: k(pk),
                    pose_bits: pb as u8,
                    delta_coefficients: k(dk),
                    delta_bits: db as u8,
                    param_bits: parb as u8,
                    ..CompactOptions::default()
                },
            ))
        })
        .collect()
}

fn table(data: &Path, filter: &Path, origin_bytes: usize) -> Result<()> {
    let f = read_filter(filter)?;
    let clips = test_clips(data)?;
    let mut rows = Vec::new();
    for (label, options) in candidate_options() {
        rows.push(measure(&label, &f, &options, &clips)?);
    }
    print!(
        "{}",
        format_table(&filter.display().to_string(), origin_bytes, &rows)
    );
    Ok(())
}
