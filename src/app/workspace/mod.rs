//! A working session of the app: clips by id, filters by id, training jobs
//! as steppers, and the prepared deltas of each (filter, clip) pair so the
//! strength slider only recomputes the output.
//!
//! One `Workspace` lives in each Worker. The page owns the source of truth
//! (clip bytes, roles, filter bytes) and can always re-send it, so a Worker
//! that dies loses nothing; the workspace is a cache of parsed forms.
//! [`session::Session`] puts the Worker protocol on top of it.

pub mod files;
pub mod local;
pub mod session;

use crate::app::protocol::{ClipSummary, GuessPayload, TrainClipSpec, TrainParams, WarningPayload};
use crate::filter::evaluate::{evaluate_with_take, EvalOptions, Evaluation};
use crate::filter::roles::{guess_from_file_name, Role};
use crate::filter::AppliedParts;
use crate::filter::{Applied, FilterPredictor, LearnParams, LearnProgress, LearnStage, Learner};
use crate::filter::{Shaping, SpeedMode, StyleFilter};
use crate::motion::bvh::{self, BvhWarning};
use crate::{Clip, Error};
use std::collections::BTreeMap;
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum WorkspaceError {
    #[error("no clip with id {id:?} is loaded")]
    UnknownClip { id: String },
    #[error("no filter with id {id:?} is loaded")]
    UnknownFilter { id: String },
    #[error("a training job {id:?} is already running")]
    DuplicateJob { id: String },
    #[error("unknown demo clip {name:?}")]
    UnknownDemo { name: String },
    #[error("prepared output parts: {reason}")]
    Parts { reason: String },
}

impl WorkspaceError {
    pub fn code(&self) -> &'static str {
        match self {
            WorkspaceError::UnknownClip { .. } => "workspace.unknown_clip",
            WorkspaceError::UnknownFilter { .. } => "workspace.unknown_filter",
            WorkspaceError::DuplicateJob { .. } => "workspace.duplicate_job",
            WorkspaceError::UnknownDemo { .. } => "workspace.unknown_demo",
            WorkspaceError::Parts { .. } => "workspace.parts",
        }
    }
}

struct ClipEntry {
    clip: Clip,
    summary: ClipSummary,
}

/// What one training step gave.
pub enum TrainingStep {
    Running(LearnProgress),
    /// The job is finished and removed; `bytes` is the filter file.
    Done {
        filter: Box<StyleFilter>,
        bytes: Vec<u8>,
        progress: LearnProgress,
    },
}

#[derive(Default)]
pub struct Workspace {
    clips: BTreeMap<String, ClipEntry>,
    filters: BTreeMap<String, FilterPredictor>,
    /// Deltas per (filter id, clip id): moving α reuses them.
    applied: BTreeMap<(String, String), Applied>,
    jobs: BTreeMap<String, Learner>,
}

/// The clip list's row for a clip.
pub fn summarize(clip_id: &str, clip: &Clip, warnings: &[BvhWarning]) -> ClipSummary {
    let skeleton = &clip.skeleton;
    let root = skeleton
        .roots()
        .next()
        .map_or_else(String::new, |r| skeleton.joints[r].name.clone());
    let guess = guess_from_file_name(&clip.name);
    let skeleton_json = serde_json::to_string(skeleton).unwrap_or_default();
    ClipSummary {
        clip_id: clip_id.to_string(),
        name: clip.name.clone(),
        frame_count: clip.frame_count(),
        frame_time_secs: clip.frame_time_secs,
        fps: clip.fps(),
        duration_secs: clip.duration_secs(),
        joint_count: skeleton.joints.len(),
        channel_count: clip.channel_count(),
        skeleton_text: format!(
            "{} joints, {} channels, root {root}",
            skeleton.joints.len(),
            clip.channel_count()
        ),
        root,
        warnings: warnings
            .iter()
            .map(|w| WarningPayload {
                line: w.line,
                code: w.code().to_string(),
                message: w.to_string(),
            })
            .collect(),
        role: guess.as_ref().map_or(Role::Test, |g| g.role.clone()),
        guess: guess.map(|g| GuessPayload {
            content: g.content,
            style: g.style,
            take: g.take,
        }),
        skeleton_json,
    }
}

impl Workspace {
    pub fn new() -> Workspace {
        Workspace::default()
    }

    /// Parses BVH bytes named `file_name` and keeps the clip as `clip_id`
    /// (replacing any clip of that id). A parse error keeps nothing.
    pub fn load_clip(
        &mut self,
        clip_id: &str,
        file_name: &str,
        bytes: &[u8],
    ) -> Result<&ClipSummary, Error> {
        let parsed = bvh::parse_bytes(file_name, bytes)?;
        Ok(self.insert_clip(clip_id, parsed.clip, &parsed.warnings))
    }

    /// Keeps an already parsed (or generated) clip.
    pub fn insert_clip(
        &mut self,
        clip_id: &str,
        clip: Clip,
        warnings: &[BvhWarning],
    ) -> &ClipSummary {
        self.drop_clip(clip_id);
        let summary = summarize(clip_id, &clip, warnings);
        let entry = self
            .clips
            .entry(clip_id.to_string())
            .or_insert(ClipEntry { clip, summary });
        &entry.summary
    }

    /// Forgets a clip and its prepared outputs, returning how many prepared
    /// (filter, clip) pairs went with it; None when it was not there.
    /// Filters trained from the clip stay (they hold what they learnt), and
    /// so do running jobs: [`Workspace::start_training`] gave each learner
    /// its own copy of the clips.
    pub fn drop_clip(&mut self, clip_id: &str) -> Option<usize> {
        let before = self.applied.len();
        self.applied.retain(|(_, c), _| c != clip_id);
        let dropped = before - self.applied.len();
        self.clips.remove(clip_id).map(|_| dropped)
    }

    /// [`Workspace::drop_clip`] for a request: an unknown id is an error.
    pub fn remove_clip(&mut self, clip_id: &str) -> Result<usize, Error> {
        self.drop_clip(clip_id)
            .ok_or_else(|| WorkspaceError::UnknownClip { id: clip_id.into() }.into())
    }

    /// How many clips are loaded.
    pub fn clip_count(&self) -> usize {
        self.clips.len()
    }

    /// How many (filter, clip) pairs hold prepared output.
    pub fn prepared_count(&self) -> usize {
        self.applied.len()
    }

    pub fn clip(&self, clip_id: &str) -> Result<&Clip, Error> {
        self.clips
            .get(clip_id)
            .map(|e| &e.clip)
            .ok_or_else(|| WorkspaceError::UnknownClip { id: clip_id.into() }.into())
    }

    pub fn summary(&self, clip_id: &str) -> Option<&ClipSummary> {
        self.clips.get(clip_id).map(|e| &e.summary)
    }

    /// Starts a training job over loaded clips with the given roles.
    pub fn start_training(
        &mut self,
        job_id: &str,
        specs: &[TrainClipSpec],
        params: &TrainParams,
    ) -> Result<LearnProgress, Error> {
        if self.jobs.contains_key(job_id) {
            return Err(WorkspaceError::DuplicateJob { id: job_id.into() }.into());
        }
        let clips = specs
            .iter()
            .map(|s| {
                // A copy: the learner owns its clips (and then only their
                // features), so a clip removed from the list meanwhile
                // leaves the job running.
                let clip = self.clip(&s.clip_id)?.clone();
                Ok((clip, s.role.clone(), s.content.clone()))
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let clips = files::training_clips(clips);
        let mut learn = LearnParams::preset(params.preset);
        if let Some(cycles) = params.gp_cycles {
            learn.gp_cycles = cycles;
        }
        if let Some(rows) = params.max_gp_rows {
            learn.max_gp_rows = rows;
        }
        let learner = Learner::new(&clips, learn)?;
        let progress = learner.progress();
        self.jobs.insert(job_id.to_string(), learner);
        Ok(progress)
    }

    /// Runs about `budget` optimiser cycles of a job (`Learner::step`). `Ok(None)`: there
    /// is no such job (it was cancelled); on an error the job is dropped.
    pub fn step_training(
        &mut self,
        job_id: &str,
        budget: usize,
    ) -> Result<Option<TrainingStep>, Error> {
        // Out of the map while it steps: an error or the end drops it.
        let Some(mut learner) = self.jobs.remove(job_id) else {
            return Ok(None);
        };
        let progress = learner.step(budget)?;
        if progress.stage != LearnStage::Done {
            self.jobs.insert(job_id.to_string(), learner);
            return Ok(Some(TrainingStep::Running(progress)));
        }
        let filter = learner.finish()?;
        let bytes = files::filter_file_bytes(&filter)?;
        Ok(Some(TrainingStep::Done {
            filter: Box::new(filter),
            bytes,
            progress,
        }))
    }

    /// Stops a job between steps; false when there was none.
    pub fn cancel(&mut self, job_id: &str) -> bool {
        self.jobs.remove(job_id).is_some()
    }

    /// A running job's `fraction_done` now, before its next step.
    pub fn training_fraction(&self, job_id: &str) -> Option<f64> {
        self.jobs.get(job_id).map(|l| l.progress().fraction_done)
    }

    pub fn running_jobs(&self) -> usize {
        self.jobs.len()
    }

    /// Keeps a filter file's filter as `filter_id`.
    pub fn load_filter(&mut self, filter_id: &str, bytes: &[u8]) -> Result<&StyleFilter, Error> {
        let filter = files::read_filter_file(filter_id, bytes)?;
        self.insert_filter(filter_id, &filter)
    }

    pub fn insert_filter(
        &mut self,
        filter_id: &str,
        filter: &StyleFilter,
    ) -> Result<&StyleFilter, Error> {
        let predictor = FilterPredictor::new(filter)?;
        self.applied.retain(|(f, _), _| f != filter_id);
        self.filters.insert(filter_id.to_string(), predictor);
        Ok(self.filters[filter_id].filter())
    }

    pub fn filter(&self, filter_id: &str) -> Result<&StyleFilter, Error> {
        self.predictor(filter_id).map(|p| p.filter())
    }

    fn predictor(&self, filter_id: &str) -> Result<&FilterPredictor, Error> {
        self.filters.get(filter_id).ok_or_else(|| {
            WorkspaceError::UnknownFilter {
                id: filter_id.into(),
            }
            .into()
        })
    }

    /// The prepared deltas of a (filter, clip) pair, computed on first use.
    /// A clip whose skeleton lacks the filter's joints fails here, naming them.
    pub fn prepared(&mut self, filter_id: &str, clip_id: &str) -> Result<&Applied, Error> {
        let key = (filter_id.to_string(), clip_id.to_string());
        if !self.applied.contains_key(&key) {
            let applied = self.predictor(filter_id)?.prepare(self.clip(clip_id)?)?;
            self.applied.insert(key.clone(), applied);
        }
        Ok(&self.applied[&key])
    }

    /// The filtered clip for strength `alpha` (the filter's default when
    /// None): only the output is recomputed when the pair was prepared.
    pub fn apply(
        &mut self,
        filter_id: &str,
        clip_id: &str,
        alpha: Option<f64>,
        speed: SpeedMode,
        shaping: Option<Shaping>,
    ) -> Result<Clip, Error> {
        let options = files::apply_options(self.filter(filter_id)?, alpha, speed, shaping);
        self.prepared(filter_id, clip_id)?.output(&options)
    }

    /// [`Workspace::apply`]'s channel values into `values` (reused across
    /// calls: the α slider's path allocates nothing once it has the size),
    /// returning the output's frame time.
    pub fn apply_into(
        &mut self,
        filter_id: &str,
        clip_id: &str,
        alpha: Option<f64>,
        speed: SpeedMode,
        shaping: Option<Shaping>,
        values: &mut Vec<f64>,
    ) -> Result<f64, Error> {
        let options = files::apply_options(self.filter(filter_id)?, alpha, speed, shaping);
        self.prepared(filter_id, clip_id)?
            .output_into(&options, values)
    }

    /// The parts that rebuild the pair's prepared output elsewhere (the
    /// page: [`local::LocalOutput`]), the deltas computed on first use.
    pub fn output_parts(&mut self, filter_id: &str, clip_id: &str) -> Result<AppliedParts, Error> {
        self.prepared(filter_id, clip_id)?;
        let applied = &self.applied[&(filter_id.to_string(), clip_id.to_string())];
        Ok(AppliedParts::new(self.filter(filter_id)?, applied))
    }

    /// The filtered clip as BVH text with its file name: what
    /// `stylefilter apply` writes for this filter file and clip.
    pub fn export_bvh(
        &mut self,
        filter_id: &str,
        clip_id: &str,
        alpha: Option<f64>,
        speed: SpeedMode,
        shaping: Option<Shaping>,
    ) -> Result<(String, String), Error> {
        let filter = self.filter(filter_id)?;
        let options = files::apply_options(filter, alpha, speed, shaping);
        let name = files::export_file_name(&self.clip(clip_id)?.name, &filter.attribute);
        let text = files::filtered_bvh(self.prepared(filter_id, clip_id)?, &options)?;
        Ok((name, text))
    }
}

/// What [`Workspace::evaluate`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct PairEvaluation {
    /// The strength evaluated (the filter's default when none was given).
    pub alpha: f64,
    /// Names of the styled takes compared against.
    pub styled: Vec<String>,
    /// None when the workspace holds no styled take of the clip's content.
    pub evaluation: Option<Evaluation>,
    /// The first styled take aligned to the output's frames
    /// (`filter::evaluate::evaluate_with_take`): the page's "real take" ghost.
    pub ghost: Option<Clip>,
}

impl Workspace {
    /// How far the filter at `alpha` carries clip `clip_id` toward the real
    /// styled takes of its content held here: clips whose file names give
    /// the input's content (`roles::guess_from_file_name`) and a style of
    /// the filter's attribute, other than the clips the filter was trained
    /// on. Timing is kept (closure is measured after DTW alignment).
    pub fn evaluate(
        &mut self,
        filter_id: &str,
        clip_id: &str,
        alpha: Option<f64>,
        shaping: Option<Shaping>,
    ) -> Result<PairEvaluation, Error> {
        let filter = self.filter(filter_id)?;
        let options = files::apply_options(filter, alpha, SpeedMode::Keep, shaping);
        let trained_on: Vec<&str> = filter
            .provenance
            .clips
            .iter()
            .map(|(name, _)| name.as_str())
            .collect();
        let attribute = filter.attribute.clone();
        let up_axis = filter.up_axis;
        let input = self.clip(clip_id)?;
        let Some(content) = guess_from_file_name(&input.name).map(|g| g.content) else {
            return Ok(PairEvaluation {
                alpha: options.alpha,
                styled: Vec::new(),
                evaluation: None,
                ghost: None,
            });
        };
        let styled: Vec<Clip> = self
            .clips
            .values()
            .map(|e| &e.clip)
            .filter(|c| !trained_on.contains(&c.name.as_str()))
            .filter(|c| {
                guess_from_file_name(&c.name).is_some_and(|g| {
                    g.content == content
                        && matches!(&g.role, Role::Styled { attribute: a } if *a == attribute)
                })
            })
            .cloned()
            .collect();
        let names: Vec<String> = styled.iter().map(|c| c.name.clone()).collect();
        if styled.is_empty() {
            return Ok(PairEvaluation {
                alpha: options.alpha,
                styled: names,
                evaluation: None,
                ghost: None,
            });
        }
        let input = input.clone();
        let output = self.prepared(filter_id, clip_id)?.output(&options)?;
        let eval = EvalOptions {
            up_axis,
            subsequence: false,
        };
        // The ghost: the first take on the output's frames (the input's
        // timing: evaluate applies with the speed kept).
        let (evaluation, ghost) = evaluate_with_take(&input, &output, &styled, &eval)?;
        Ok(PairEvaluation {
            alpha: options.alpha,
            evaluation: Some(evaluation),
            ghost: Some(ghost),
            styled: names,
        })
    }
}

#[cfg(test)]
mod tests;
