//! `train`, `apply`, `evaluate`, `table` and `closure`: the learning
//! pipeline from the command line. File reading and timing live here; the
//! work is the core's.

use crate::shaping_args::{print_skate, ShapingArgs};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;
use stylefilter::app::experiment::{closure_table, Library, Training, PAPER_ATTRIBUTES};
use stylefilter::filter::contacts::foot_skate;
use stylefilter::filter::evaluate::{evaluate, EvalOptions};
use stylefilter::filter::roles::{guess_from_file_name, Role};
use stylefilter::filter::{
    FilterPredictor, LearnParams, LearnStage, Learner, NoiseFloor, Preset, SpeedMode, StyleFilter,
};
// Shared with the browser's Worker, so both write the same files.
use stylefilter::app::workspace::files::{
    apply_options, filter_file_bytes, filtered_bvh, read_filter_file, training_clips,
};
use stylefilter::codec::recipe::Recipe;
use stylefilter::codec::{decode_link, Shared};
use stylefilter::motion::bvh;
use stylefilter::Clip;

/// Reads and parses one BVH file; warnings go to stderr.
pub fn read_clip(path: &Path) -> Result<Clip> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let parsed = bvh::parse_bytes(&name, &bytes)?;
    for w in &parsed.warnings {
        eprintln!("warning: {w}");
    }
    Ok(parsed.clip)
}

/// A filter file, or a filter link given where a file would be: a share
/// link (`https://…#f=…`), its fragment (`#f=…`) or the bare `f=…` value.
/// A recipe link holds clips, not a filter, and says how to train it.
pub fn read_filter(path: &Path) -> Result<StyleFilter> {
    if let Some(link) = as_link(path) {
        return match read_link(link)? {
            Shared::Filter(f) => Ok(*f),
            Shared::Recipe(r) => Err(recipe_is_not_a_filter(link, &r)),
        };
    }
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    Ok(read_filter_file(&path.display().to_string(), &bytes)?)
}

/// The argument as a link, when it reads as one: an http(s) URL with a
/// fragment, a fragment, or a bare `f=`/`r=` value. A file path never
/// holds `#f=`/`#r=`, and one that does can be given as `./…`.
pub fn as_link(arg: &Path) -> Option<&str> {
    let text = arg.to_str()?;
    let is_link = text.contains("#f=")
        || text.contains("#r=")
        || ((text.starts_with("f=") || text.starts_with("r=")) && !arg.exists());
    is_link.then_some(text)
}

/// Decodes a filter or recipe link; an error names the link.
pub fn read_link(link: &str) -> Result<Shared> {
    decode_link(link).with_context(|| format!("reading the link {}", shorten(link)))
}

/// The refusal where a filter was asked for and a recipe link was given.
pub fn recipe_is_not_a_filter(link: &str, recipe: &Recipe) -> anyhow::Error {
    anyhow::anyhow!(
        "{} is a recipe link ({} clips under {}), not a filter: retrain it with \
         `stylefilter train --recipe LINK --data DIR -o FILTER`",
        shorten(link),
        recipe.clips.len(),
        recipe.base_url
    )
}

/// A link cut to a length an error message can show.
pub fn shorten(link: &str) -> String {
    const MAX_CHARS: usize = 60;
    if link.chars().count() <= MAX_CHARS {
        link.to_string()
    } else {
        format!("{}…", link.chars().take(MAX_CHARS).collect::<String>())
    }
}

/// Experiment knob `STYLEFILTER_NOISE_FLOOR`: `none`, `STD_RAD` or
/// `STD_RAD,LOG_VAR` (see `NoiseFloor`) overrides the preset's noise floor,
/// so the closure and share tables can compare floors on the same code.
pub fn noise_floor_knob(params: &mut LearnParams) -> Result<()> {
    let Ok(v) = std::env::var("STYLEFILTER_NOISE_FLOOR") else {
        return Ok(());
    };
    params.noise_floor = match v.as_str() {
        "none" => None,
        text => {
            let mut it = text.split(',').map(str::parse::<f64>);
            let std_rad = it.next().context("empty noise floor")??;
            let log_var = match it.next() {
                Some(v) => v?,
                None => NoiseFloor::DEFAULT_LOG_VAR,
            };
            Some(NoiseFloor { std_rad, log_var })
        }
    };
    eprintln!("noise floor: {:?}", params.noise_floor);
    Ok(())
}

/// Experiment knob `STYLEFILTER_MGPM`: comma-separated `raw` (phase
/// coordinates as stored), `whole` (every frame, not only the steady
/// part), `cycles=S1/FULL` (SCG cycles of the two stages), so the closure
/// and Table I can compare the MGPM fit settings on the same build.
pub fn mgpm_knob(params: &mut LearnParams) -> Result<()> {
    let Ok(v) = std::env::var("STYLEFILTER_MGPM") else {
        return Ok(());
    };
    for token in v.split(',').filter(|t| !t.is_empty()) {
        match token {
            "raw" => {
                params.mgpm.phase_coordinates = stylefilter::align::mgpm::PhaseCoordinates::Raw
            }
            "whole" => params.mgpm.steady_only = false,
            other => {
                let cycles = other
                    .strip_prefix("cycles=")
                    .with_context(|| format!("STYLEFILTER_MGPM: unknown {other:?}"))?;
                let (stage1, full) = cycles
                    .split_once('/')
                    .context("STYLEFILTER_MGPM: cycles=S1/FULL")?;
                params.mgpm.stage1_cycles = stage1.parse()?;
                params.mgpm.cycles = full.parse()?;
            }
        }
    }
    eprintln!(
        "mgpm: {:?}, steady only {}, cycles {} + {}",
        params.mgpm.phase_coordinates,
        params.mgpm.steady_only,
        params.mgpm.stage1_cycles,
        params.mgpm.cycles
    );
    Ok(())
}

pub fn parse_preset(name: &str) -> Result<Preset> {
    Preset::from_name(name).with_context(|| {
        let names: Vec<&str> = Preset::ALL.iter().map(|p| p.name()).collect();
        format!("unknown preset {name:?} ({})", names.join(", "))
    })
}

pub fn parse_speed(name: &str) -> Result<SpeedMode> {
    Ok(match name {
        "frametime" => SpeedMode::FrameTime,
        "resample" => SpeedMode::Resample,
        "keep" => SpeedMode::Keep,
        other => bail!("unknown speed mode {other:?} (frametime, resample, keep)"),
    })
}

/// The content `--content` gives one clip: a `FILE=CONTENT` entry naming
/// the path as given or its file name wins over a plain `CONTENT`.
fn content_for(path: &Path, contents: &[String]) -> Result<Option<String>> {
    let file_name = path.file_name().map(|n| n.to_string_lossy());
    let mut all = None;
    for entry in contents {
        match entry.split_once('=') {
            Some((file, content)) => {
                if Path::new(file) == path || file_name.as_deref() == Some(file) {
                    return Ok(Some(content.to_string()));
                }
            }
            None if all.is_some() => bail!(
                "--content: {entry:?} and {:?} both name every clip's content",
                all.unwrap_or_default()
            ),
            None => all = Some(entry.clone()),
        }
    }
    Ok(all)
}

/// `stylefilter train`.
pub fn train(
    neutral: &[PathBuf],
    styled: &[PathBuf],
    attribute: Option<String>,
    contents: &[String],
    preset: Preset,
    output: &Path,
) -> Result<()> {
    let started = Instant::now();
    // A FILE=CONTENT entry that names no clip is a typo, not a no-op.
    for entry in contents {
        if let Some((file, _)) = entry.split_once('=') {
            let named = neutral.iter().chain(styled).any(|p| {
                Path::new(file) == p.as_path()
                    || p.file_name().map(|n| n.to_string_lossy()).as_deref() == Some(file)
            });
            if !named {
                bail!("--content {entry:?}: {file} is not one of the --neutral or --styled clips");
            }
        }
    }
    let mut clips = Vec::new();
    for path in neutral {
        let content = content_for(path, contents)?;
        clips.push((read_clip(path)?, Role::Neutral, content));
    }
    for path in styled {
        let clip = read_clip(path)?;
        let attribute = attribute.clone().unwrap_or_else(|| {
            match guess_from_file_name(&clip.name).map(|g| g.role) {
                Some(Role::Styled { attribute }) => attribute,
                _ => "styled".to_string(),
            }
        });
        let content = content_for(path, contents)?;
        clips.push((clip, Role::Styled { attribute }, content));
    }
    let clips = training_clips(clips);
    let read_secs = started.elapsed().as_secs_f64();
    let learner = Learner::new(&clips, LearnParams::preset(preset))?;
    learn_and_write(learner, read_secs, output)
}

/// `stylefilter train --recipe LINK --data DIR`: the recipe's clips from
/// DIR, trained as the page trains a recipe link (the core's
/// [`Recipe::learner`], the page's clip names), so the same release writes
/// the same filter bytes.
pub fn train_recipe(link: &str, data: &Path, output: &Path) -> Result<()> {
    let started = Instant::now();
    let recipe = match read_link(link)? {
        Shared::Recipe(r) => r,
        Shared::Filter(f) => bail!(
            "{} is a filter link ({}): it holds its filter already; write it with \
             `stylefilter share decode LINK -o FILTER`",
            shorten(link),
            f.attribute
        ),
    };
    let mut clips = Vec::with_capacity(recipe.clips.len());
    for (i, c) in recipe.clips.iter().enumerate() {
        let name = c.file_name();
        let candidates = [data.join(&c.path), data.join(name)];
        let Some(path) = candidates.iter().find(|p| p.is_file()) else {
            bail!(
                "clip {} of {} of the recipe, {} ({}), is not in {}: looked for {}",
                i + 1,
                recipe.clips.len(),
                name,
                recipe.url(i).unwrap_or_default(),
                data.display(),
                candidates
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(" and ")
            );
        };
        // Either candidate's file name is the clip's page name.
        clips.push(read_clip(path)?);
    }
    eprintln!(
        "recipe: {} ({}), {} clips from {}",
        recipe.attribute,
        recipe.preset.name(),
        clips.len(),
        data.display()
    );
    let read_secs = started.elapsed().as_secs_f64();
    learn_and_write(recipe.learner(clips)?, read_secs, output)
}

/// Runs a learner to the end with a progress line, writes the filter file
/// and reports what training found and how long each stage took.
fn learn_and_write(mut learner: Learner, read_secs: f64, output: &Path) -> Result<()> {
    let train_started = Instant::now();
    let mut stage_started = Instant::now();
    let mut stage = LearnStage::PhaseMatching;
    let mut stage_secs = Vec::new();
    loop {
        let p = learner.step(20)?;
        eprint!(
            "\r{:?} {}/{} cycle {:>4} objective {:>14.6} {:>5.1}%   ",
            p.stage,
            p.unit + 1,
            p.units.max(1),
            p.cycle,
            p.objective,
            100.0 * p.fraction_done
        );
        if p.stage != stage {
            stage_secs.push((stage, stage_started.elapsed().as_secs_f64()));
            stage_started = Instant::now();
            stage = p.stage;
        }
        if p.stage == LearnStage::Done {
            break;
        }
    }
    eprintln!();
    let filter = learner.finish()?;
    let train_secs = train_started.elapsed().as_secs_f64();
    let json = filter_file_bytes(&filter)?;
    std::fs::write(output, &json).with_context(|| format!("writing {}", output.display()))?;
    eprintln!(
        "attribute {}, preset {}",
        filter.attribute, filter.provenance.preset
    );
    for (clip, step) in &filter.provenance.phase_steps_rad {
        eprintln!(
            "  phase step {step:.4} rad/frame (cycle {:.1} frames)  {clip}",
            std::f64::consts::TAU / step
        );
    }
    eprintln!("step-size ratio {:.4}", filter.step_ratio);
    if filter.provenance.notes.is_empty() {
        eprintln!("every optimisation stage converged");
    }
    for note in &filter.provenance.notes {
        eprintln!("note: {note}");
    }
    eprintln!("read {read_secs:.3} s");
    for (stage, secs) in stage_secs {
        eprintln!("{stage:?} {secs:.3} s");
    }
    // Features, phase matching, regression and the model's assembly.
    eprintln!("training {train_secs:.4} s");
    eprintln!("wrote {} ({} bytes)", output.display(), json.len());
    Ok(())
}

/// `stylefilter apply`.
pub fn apply(
    filter: &Path,
    input: &Path,
    output: &Path,
    alpha: Option<f64>,
    speed: SpeedMode,
    shaping: &ShapingArgs,
) -> Result<()> {
    let filter = read_filter(filter)?;
    let clip = read_clip(input)?;
    let options = apply_options(&filter, alpha, speed, Some(shaping.resolve(&filter)?));
    let applied = FilterPredictor::new(&filter)?.prepare(&clip)?;
    std::fs::write(output, filtered_bvh(&applied, &options)?)
        .with_context(|| format!("writing {}", output.display()))?;
    Ok(())
}

/// `stylefilter evaluate`.
pub fn evaluate_files(
    input: &Path,
    filtered: &Path,
    styled: &[PathBuf],
    subsequence: bool,
    json: bool,
) -> Result<()> {
    let p = read_clip(input)?;
    let f = read_clip(filtered)?;
    let s = styled
        .iter()
        .map(|s| read_clip(s))
        .collect::<Result<Vec<_>>>()?;
    let options = EvalOptions {
        subsequence,
        ..EvalOptions::default()
    };
    let e = evaluate(&p, &f, &s, &options)?;
    let skate = foot_skate(&p, &f, &options.up_axis.into())?;
    if json {
        // The evaluation's fields, and the skate beside them.
        let mut value = serde_json::to_value(&e)?;
        value["skate"] = serde_json::to_value(skate)?;
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        for (name, gap) in [
            ("rotation (deg)", e.rotation_deg),
            ("position", e.position),
            ("posture (deg)", e.posture_deg),
            ("dynamics (deg)", e.dynamics_deg),
        ] {
            println!(
                "{name:<16} input->styled {:>9.4}  filtered->styled {:>9.4}  closure {:>+7.3}",
                gap.input_to_styled, gap.filtered_to_styled, gap.closure
            );
        }
        print_skate(&skate);
    }
    Ok(())
}

/// `stylefilter evaluate --filter`: the filter applied to `input` at each
/// α (timing kept: closure aligns by DTW), each output judged against the
/// styled takes; prints rotation and position closure per α and the α
/// where rotation closure peaks.
pub fn evaluate_alphas(
    input: &Path,
    filter: &Path,
    alphas: &[f64],
    shaping: &ShapingArgs,
    styled: &[PathBuf],
    subsequence: bool,
    json: bool,
) -> Result<()> {
    let p = read_clip(input)?;
    let filter = read_filter(filter)?;
    let s = styled
        .iter()
        .map(|s| read_clip(s))
        .collect::<Result<Vec<_>>>()?;
    let applied = FilterPredictor::new(&filter)?.prepare(&p)?;
    let options = EvalOptions {
        up_axis: filter.up_axis,
        subsequence,
    };
    let shaping = shaping.resolve(&filter)?;
    let mut rows = Vec::new();
    for &alpha in alphas {
        let out = applied.output(&apply_options(
            &filter,
            Some(alpha),
            SpeedMode::Keep,
            Some(shaping),
        ))?;
        let skate = foot_skate(&p, &out, &options.up_axis.into())?;
        rows.push((alpha, evaluate(&p, &out, &s, &options)?, skate));
    }
    if json {
        let cells: Vec<_> = rows
            .iter()
            .map(|(alpha, e, skate)| {
                serde_json::json!({ "alpha": alpha, "evaluation": e, "skate": skate })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&cells)?);
        return Ok(());
    }
    println!(
        "{:>6} {:>9} {:>9} {:>9} {:>9} {:>11} {:>11} {:>9}",
        "alpha", "rotation", "position", "posture", "dynamics", "skate in", "skate out", "cm/frame"
    );
    // Skate per unit of root travel (`-` where the root stays put), and
    // the output's slide per contact frame.
    let ratio = |s: &stylefilter::filter::contacts::Skate| {
        s.per_root_travel
            .map_or("-".to_string(), |r| format!("{r:.4}"))
    };
    for (alpha, e, skate) in &rows {
        println!(
            "{alpha:>6.2} {:>+9.3} {:>+9.3} {:>+9.3} {:>+9.3} {:>11} {:>11} {:>9.4}",
            e.rotation_deg.closure,
            e.position.closure,
            e.posture_deg.closure,
            e.dynamics_deg.closure,
            ratio(&skate.input),
            ratio(&skate.output),
            skate.output.slide_per_frame
        );
    }
    if let Some((alpha, e, _)) = rows.iter().max_by(|a, b| {
        a.1.rotation_deg
            .closure
            .total_cmp(&b.1.rotation_deg.closure)
    }) {
        println!(
            "rotation closure peaks at alpha {alpha:.2} ({:+.3}); the filter's default is {:.2}",
            e.rotation_deg.closure, filter.default_alpha
        );
    }
    Ok(())
}

/// Every BVH file in `dir` (not recursive), as a library.
pub fn read_library(dir: &Path) -> Result<Library> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh")))
        .collect();
    paths.sort();
    let mut library = Library::default();
    for path in paths {
        library.add(read_clip(&path)?);
    }
    Ok(library)
}

/// `stylefilter table`: the paper's Table I, the phase step of each
/// attribute's mean motion, from the walks.
pub fn table(data: &Path, preset: Preset) -> Result<()> {
    let library = read_library(data)?;
    let mut neutral = Vec::new();
    println!("{:<16} {:>14} {:>12}", "attribute", "step [rad]", "ratio");
    let mut rows = Vec::new();
    for (style, attribute) in PAPER_ATTRIBUTES {
        let clips = library.training_set(style, &["walk"]);
        if clips.is_empty() {
            continue;
        }
        let mut learner = Learner::new(&clips, {
            let mut params = LearnParams::preset(preset);
            mgpm_knob(&mut params)?;
            params
        })?;
        learner.run()?;
        let means = learner.mean_motions();
        let m = means.first().context("no mean motion")?;
        neutral.push(m.dtheta_b_rad);
        rows.push((attribute, m.dtheta_a_rad, m.step_ratio));
    }
    let mean_neutral = neutral.iter().sum::<f64>() / neutral.len().max(1) as f64;
    println!("{:<16} {:>14.3} {:>12}", "neutral", mean_neutral, "1");
    for (attribute, step, ratio) in rows {
        println!("{attribute:<16} {step:>14.3} {ratio:>12.3}");
    }
    Ok(())
}

/// `stylefilter closure`: the closure table of the issue, all cells.
pub fn closure(
    data: &Path,
    preset: Preset,
    training: Training,
    alphas: &[f64],
    json: bool,
) -> Result<()> {
    let library = read_library(data)?;
    let started = Instant::now();
    let mut params = LearnParams::preset(preset);
    // Experiment knobs, for ablations in the closure table.
    if let Ok(v) = std::env::var("STYLEFILTER_REGRESSION") {
        params.regression = match v.as_str() {
            "none" => stylefilter::filter::Regression::None,
            "whole" => stylefilter::filter::Regression::WholePose,
            _ => stylefilter::filter::Regression::BodyParts,
        };
    }
    if let Ok(v) = std::env::var("STYLEFILTER_RELATIVE") {
        params.relative_to_reference = v == "1";
    }
    if let Ok(v) = std::env::var("STYLEFILTER_OFFSET") {
        params.mean_offset = v == "1";
    }
    if let Ok(v) = std::env::var("STYLEFILTER_CARRY_AMPLITUDE") {
        params.carry_amplitude = v == "1";
    }
    noise_floor_knob(&mut params)?;
    mgpm_knob(&mut params)?;
    let cells = closure_table(
        &library,
        &params,
        training,
        alphas,
        |a, c, _| match training {
            Training::InSample => eprintln!("trained {a} on {c}"),
            Training::Walks | Training::HeldOutTakes => eprintln!("trained {a} ({c})"),
            Training::LeaveOneContentOut => eprintln!("trained {a} (without {c})"),
        },
    )?;
    if json {
        println!("{}", serde_json::to_string_pretty(&cells)?);
        return Ok(());
    }
    println!(
        "{:<14} {:<11} {:>5} {:>9} {:>9} {:>9} {:>9}",
        "attribute", "content", "alpha", "rotation", "position", "posture", "dynamics"
    );
    for c in &cells {
        let e = &c.evaluation;
        println!(
            "{:<14} {:<11} {:>5.2} {:>+9.3} {:>+9.3} {:>+9.3} {:>+9.3}",
            c.attribute,
            c.content,
            c.alpha,
            e.rotation_deg.closure,
            e.position.closure,
            e.posture_deg.closure,
            e.dynamics_deg.closure
        );
    }
    for &alpha in alphas {
        let sel: Vec<_> = cells.iter().filter(|c| c.alpha == alpha).collect();
        let n = sel.len().max(1) as f64;
        let mean = |f: &dyn Fn(&stylefilter::filter::evaluate::Evaluation) -> f64| {
            sel.iter().map(|c| f(&c.evaluation)).sum::<f64>() / n
        };
        println!(
            "{:<14} {:<11} {:>5.2} {:>+9.3} {:>+9.3} {:>+9.3} {:>+9.3}",
            "MEAN",
            format!("{} cells", sel.len()),
            alpha,
            mean(&|e| e.rotation_deg.closure),
            mean(&|e| e.position.closure),
            mean(&|e| e.posture_deg.closure),
            mean(&|e| e.dynamics_deg.closure)
        );
    }
    // Per α: mean, the worst (attribute, content) pair and how many pairs
    // the filter did not push away from the styled take, for rotation and
    // position.
    println!(
        "{:<5} {:<9} {:>8} {:>8} {:>7}  {:<28}",
        "alpha", "measure", "mean", "min", ">=0", "worst pair"
    );
    for &alpha in alphas {
        let sel: Vec<_> = cells.iter().filter(|c| c.alpha == alpha).collect();
        type Pick = fn(&stylefilter::filter::evaluate::Evaluation) -> f64;
        let measures: [(&str, Pick); 2] = [
            ("rotation", |e| e.rotation_deg.closure),
            ("position", |e| e.position.closure),
        ];
        for (name, pick) in measures {
            let values: Vec<f64> = sel.iter().map(|c| pick(&c.evaluation)).collect();
            let mean = values.iter().sum::<f64>() / values.len().max(1) as f64;
            let worst = sel.iter().zip(&values).min_by(|a, b| a.1.total_cmp(b.1));
            let (min, pair) = worst.map_or((f64::NAN, String::new()), |(c, v)| {
                (*v, format!("{} / {}", c.attribute, c.content))
            });
            // ≥ 0 up to rounding (α = 0 gives ±1e-15, not exactly 0).
            let nonneg = values.iter().filter(|v| **v >= -1e-9).count();
            println!(
                "{alpha:<5.2} {name:<9} {mean:>+8.3} {min:>+8.3} {:>7}  {pair:<28}",
                format!("{nonneg}/{}", values.len())
            );
        }
    }
    eprintln!("{:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}
