//! The page's model: the clip list ([`ClipList`]), the
//! training jobs run over it (the job and run ids, each job's state, the
//! set and settings it trains, whether Train queues a set again, which
//! Worker slot a run goes to, and what a job's row says when a run ends),
//! the filter menu ([`FilterMenu`]) and the α path's bookkeeping
//! ([`AlphaPath`]).
//!
//! The page's JS draws the rows, reads the settings fields, measures time
//! and posts the Worker messages; every decision is here, in code the
//! native tests run. Pure Rust over `app::clip_list`, `app::filter_menu`,
//! `app::alpha_path` and the protocol's types: no clock (the page passes the seconds it
//! measured), no Worker.
//!
//! A job is one set trained again and again: Retrain starts a new run of
//! the same job, under a new run id (`j3.2`), so a late message of an
//! earlier, cancelled run is told apart and cannot touch the new one.

use crate::app::alpha_path::AlphaPath;
use crate::app::clip_list::{set_key, ClipList};
use crate::app::filter_menu::FilterMenu;
use crate::app::protocol::{TrainClipSpec, TrainParams};
use crate::filter::roles::Role;
use serde::Serialize;

/// Where a job stands, as its row shows it (`data-state`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum JobState {
    Running,
    Done,
    Cancelled,
    Failed,
}

/// One clip of a job: its training spec with the clip's name, kept so a
/// retrain can say which clip was removed from the list meanwhile.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct JobClip {
    pub clip_id: String,
    pub name: String,
    #[serde(flatten)]
    pub role: Role,
    pub content: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct Job {
    pub id: String,
    pub attribute: String,
    pub specs: Vec<JobClip>,
    /// Runs started so far; the current run is `{id}.{runs}` (`run_id`).
    pub runs: u32,
    pub run_id: String,
    /// The Worker slot of the current run.
    pub slot: usize,
    /// The settings of the current run (the filter's, for its recipe).
    pub run_params: Option<TrainParams>,
    pub state: JobState,
    /// What the job's row says (progress aside: the page writes that).
    pub text: String,
    /// The filter a run trains, listed under this id and label (a retrain
    /// replaces its job's filter).
    pub filter_id: String,
    pub label: String,
    /// A recipe's settings; None: each run takes the page's.
    #[serde(skip)]
    fixed: Option<TrainParams>,
    /// The clip list's key of the set ([`set_key`]).
    #[serde(skip)]
    set_key: String,
}

impl Job {
    /// Trains the same set with the same settings as `key` and `params`.
    fn same_work(&self, key: &str, params: &TrainParams) -> bool {
        self.set_key == key && self.run_params.as_ref() == Some(params)
    }
}

/// A line for the page's status, with the code tests and behaviour key on
/// (empty: not a failure).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Note {
    pub text: String,
    pub code: &'static str,
}

/// What Train does with the list as it is.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct TrainPlan {
    /// New jobs, to run now.
    pub jobs: Vec<String>,
    pub note: Option<Note>,
    /// The filter of a set already trained so: selected instead.
    pub select_filter: Option<String>,
}

/// The page's model.
#[derive(Clone, Debug, Default)]
pub struct PageModel {
    pub clips: ClipList,
    pub filters: FilterMenu,
    pub alpha: AlphaPath,
    jobs: Vec<Job>,
    next_job: u32,
}

impl PageModel {
    pub fn new() -> PageModel {
        PageModel::default()
    }

    pub fn jobs(&self) -> &[Job] {
        &self.jobs
    }

    pub fn job(&self, job_id: &str) -> Option<&Job> {
        self.jobs.iter().find(|j| j.id == job_id)
    }

    /// Train pressed with the page's settings `params`: a job for each of
    /// the list's training sets, except sets that already train or trained
    /// with these settings. One running would only queue the same work
    /// twice (new settings train anew); one trained gives the same filter,
    /// so its filter is selected rather than twinned (Retrain in the
    /// job's row trains it anew on purpose).
    pub fn train(&mut self, params: &TrainParams) -> TrainPlan {
        let sets = self.clips.training_sets();
        if sets.is_empty() {
            return TrainPlan {
                jobs: Vec::new(),
                note: Some(Note {
                    text: "Training needs neutral clips and styled clips (set their roles in the list).".into(),
                    code: "app.no_training_set",
                }),
                select_filter: None,
            };
        }
        let with = |state: JobState, key: &str| {
            self.jobs
                .iter()
                .rev()
                .find(|j| j.state == state && j.same_work(key, params))
                .map(|j| j.id.clone())
        };
        let trained: Vec<Option<String>> =
            sets.iter().map(|s| with(JobState::Done, &s.key)).collect();
        let running: Vec<bool> = sets
            .iter()
            .map(|s| with(JobState::Running, &s.key).is_some())
            .collect();
        let attributes = |pick: &dyn Fn(usize) -> bool| {
            (0..sets.len())
                .filter(|&i| pick(i))
                .map(|i| sets[i].attribute.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let fresh = |i: usize| !running[i] && trained[i].is_none();
        let mut plan = TrainPlan {
            jobs: Vec::new(),
            note: None,
            select_filter: None,
        };
        if let Some(job) = trained.iter().flatten().next() {
            plan.select_filter = Some(filter_id(job));
            plan.note = Some(Note {
                text: format!("Already trained: {} on these clips with these settings (its filter is listed; Retrain in its row trains it anew).", attributes(&|i| trained[i].is_some())),
                code: "app.already_trained",
            });
        } else if running.iter().any(|&r| r) {
            plan.note = Some(Note {
                text: format!(
                    "Already training: {} (cancel it or wait to retrain).",
                    attributes(&|i| !fresh(i))
                ),
                code: "app.already_training",
            });
        }
        for (i, set) in sets.iter().enumerate() {
            if !fresh(i) {
                continue;
            }
            let id = self.add_job(&set.attribute, set.clips.clone(), None);
            plan.jobs.push(id);
        }
        plan
    }

    /// A new job (not yet running) for `specs` of listed clips; `fixed`
    /// fixes its settings (a recipe's), else each run takes the page's.
    /// Keyed as the list keys its sets, so Train then sees a recipe's
    /// clips as trained.
    pub fn add_job(
        &mut self,
        attribute: &str,
        specs: Vec<TrainClipSpec>,
        fixed: Option<TrainParams>,
    ) -> String {
        self.next_job += 1;
        let id = format!("j{}", self.next_job);
        let set_key = set_key(attribute, &specs);
        let specs = specs
            .into_iter()
            .map(|s| JobClip {
                name: self.clips.name(&s.clip_id).unwrap_or_default().to_string(),
                clip_id: s.clip_id,
                role: s.role,
                content: s.content,
            })
            .collect();
        self.jobs.push(Job {
            id: id.clone(),
            attribute: attribute.to_string(),
            set_key,
            specs,
            runs: 0,
            run_id: String::new(),
            slot: 0,
            run_params: None,
            state: JobState::Running,
            text: String::new(),
            filter_id: filter_id(&id),
            label: format!("{attribute} ({id})"),
            fixed,
        });
        id
    }

    /// Starts (or restarts) a run of `job_id` with the page's settings
    /// `params` (unless the job has its own) on the slot
    /// [`training_slot`] picks from `slot_loads`.
    pub fn start_run(
        &mut self,
        job_id: &str,
        params: TrainParams,
        slot_loads: &[i32],
    ) -> Option<&Job> {
        let job = self.jobs.iter_mut().find(|j| j.id == job_id)?;
        job.runs += 1;
        job.run_id = format!("{}.{}", job.id, job.runs);
        job.slot = training_slot(slot_loads);
        job.state = JobState::Running;
        job.text = "starting…".into();
        job.run_params = Some(job.fixed.clone().unwrap_or(params));
        Some(job)
    }

    /// The run still is its job's current one (its progress is shown).
    pub fn is_current(&self, run_id: &str) -> bool {
        self.current(run_id).is_some()
    }

    fn current(&self, run_id: &str) -> Option<usize> {
        self.jobs
            .iter()
            .position(|j| j.runs > 0 && j.run_id == run_id)
    }

    /// The current run of `job_id` while it runs (to cancel it).
    pub fn running_run(&self, job_id: &str) -> Option<String> {
        self.job(job_id)
            .filter(|j| j.state == JobState::Running && j.runs > 0)
            .map(|j| j.run_id.clone())
    }

    /// Run `run_id` trained in `secs` (the page measured them); None when
    /// a later run replaced it.
    pub fn trained(
        &mut self,
        run_id: &str,
        secs: f64,
        step_ratio: f64,
        notes: &[String],
    ) -> Option<&Job> {
        let at = self.current(run_id)?;
        let job = &mut self.jobs[at];
        job.state = JobState::Done;
        let notes = if notes.is_empty() {
            String::new()
        } else {
            format!(" · {}", notes.join("; "))
        };
        job.text = format!("trained in {secs:.2} s · step ratio {step_ratio:.3}{notes}");
        Some(job)
    }

    /// Run `run_id` ended without a filter: cancelled (`filter.cancelled`)
    /// or failed with `code` and `message`; None when a later run replaced it.
    pub fn failed(&mut self, run_id: &str, code: &str, message: &str) -> Option<&Job> {
        let at = self.current(run_id)?;
        let job = &mut self.jobs[at];
        let cancelled = code == "filter.cancelled";
        job.state = if cancelled {
            JobState::Cancelled
        } else {
            JobState::Failed
        };
        // A retrain of a set one of whose clips was removed (the pool
        // refuses to send it again): Train trains the list as it is now.
        let hint = if code == "app.clip_removed" {
            "; Train trains on the list as it is now"
        } else {
            ""
        };
        job.text = if cancelled {
            "cancelled".into()
        } else {
            format!("failed: {message}{hint}")
        };
        Some(job)
    }

    /// The job leaves the page (the demo's, making way); a late message
    /// of its run is then no one's.
    pub fn remove_job(&mut self, job_id: &str) {
        self.jobs.retain(|j| j.id != job_id);
    }
}

/// The filter id of job `job_id`'s trained filter.
pub fn filter_id(job_id: &str) -> String {
    format!("f-{job_id}")
}

/// The Worker slot a new run goes to: the least loaded, the lowest index
/// among equals. `loads[i]`: the runs slot `i` trains now, or -1 when its
/// Worker has not started. Slot 0 also serves the page (parsing, applying,
/// exporting), so it counts as half busy; a Worker still to start costs a
/// quarter (its start), so a started idle one goes first.
pub fn training_slot(loads: &[i32]) -> usize {
    let load = |i: usize, busy: i32| {
        let page = if i == 0 { 0.5 } else { 0.0 };
        let start = if busy < 0 { 0.25 } else { 0.0 };
        f64::from(busy.max(0)) + page + start
    };
    loads
        .iter()
        .enumerate()
        .map(|(i, &busy)| (i, load(i, busy)))
        .fold(None, |best: Option<(usize, f64)>, (i, l)| match best {
            Some((_, b)) if b <= l => best,
            _ => Some((i, l)),
        })
        .map_or(0, |(i, _)| i)
}

#[cfg(test)]
#[path = "page_model_tests.rs"]
mod tests;
