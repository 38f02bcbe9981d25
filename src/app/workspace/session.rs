//! The Worker protocol on top of a [`Workspace`]: a request header (JSON)
//! and its bulk bytes in, a reply header and its bulk data out. Pure Rust,
//! so the whole exchange is tested natively; `src/web/worker_api.rs` only
//! moves the bytes across.

use super::{TrainingStep, Workspace};
use crate::app::demo::{demo_clip, demo_name, find_demo, DEMO_CATALOG};
use crate::app::protocol::{
    parse_request, ErrorPayload, GhostHeader, Incoming, Kind, ProgressPayload, Reply, Request,
};
use crate::motion::{frames_f32, frames_f32_into};
use crate::Error;
use std::collections::BTreeMap;

/// The bulk data beside a reply header; the Worker transfers it.
#[derive(Clone, Debug, PartialEq)]
pub enum Bulk {
    None,
    /// Channel values, frame-major, rotations in radians (for the player).
    Frames(Vec<f32>),
    /// A file's bytes (filter JSON, exported BVH).
    Bytes(Vec<u8>),
    /// f64 numbers the page rebuilds from (a prepared output's parts).
    Values(Vec<f64>),
}

/// One message for the page.
#[derive(Clone, Debug, PartialEq)]
pub struct Outgoing {
    pub kind: Kind,
    /// The header: `{v, id, type, ...}`.
    pub json: String,
    pub bulk: Bulk,
    /// Set on the reply to `train`: the Worker steps this job from now on.
    pub start_job: Option<String>,
    /// Set for `debugPanic`: the door panics on purpose (tests of the
    /// panic banner); the core itself never does.
    pub panic_requested: bool,
}

impl Outgoing {
    fn new(id: Option<u64>, reply: Reply, bulk: Bulk) -> Outgoing {
        Outgoing {
            kind: reply.kind(),
            json: reply.to_json(id),
            bulk,
            start_job: None,
            panic_requested: false,
        }
    }

    fn error(id: Option<u64>, payload: ErrorPayload) -> Outgoing {
        Outgoing::new(id, Reply::Error(payload), Bulk::None)
    }
}

/// A Worker's session: the workspace plus which request started each job,
/// so progress reports carry that request's id.
#[derive(Default)]
pub struct Session {
    workspace: Workspace,
    job_requests: BTreeMap<String, Option<u64>>,
    /// The α slider's buffers, reused by every `apply`: the output's f64
    /// channels, and the f32 frames the last reply carried, handed back by
    /// the door once copied out ([`Session::recycle_frames`]).
    apply_values: Vec<f64>,
    spare_frames: Vec<f32>,
}

impl Session {
    pub fn new() -> Session {
        Session::default()
    }

    /// Takes back the frames of a reply once the door has copied them
    /// out, so the next `apply` fills the same buffer (no allocation per α
    /// change).
    pub fn recycle_frames(&mut self, frames: Vec<f32>) {
        if frames.capacity() > self.spare_frames.capacity() {
            self.spare_frames = frames;
        }
    }

    pub fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    /// For tests that set a session's workspace up directly.
    #[cfg(test)]
    pub(crate) fn workspace_mut(&mut self) -> &mut Workspace {
        &mut self.workspace
    }

    /// Validates and handles one request header with its bulk bytes.
    pub fn handle_json(&mut self, json: &str, bulk: Option<&[u8]>) -> Outgoing {
        match parse_request(json) {
            Ok(incoming) => self.handle(incoming, bulk),
            Err(e) => Outgoing::error(e.id, *e.payload),
        }
    }

    pub fn handle(&mut self, incoming: Incoming, bulk: Option<&[u8]>) -> Outgoing {
        let id = incoming.id;
        let ws = &mut self.workspace;
        match incoming.request {
            Request::Hello => Outgoing::new(
                id,
                Reply::Ready {
                    version: env!("CARGO_PKG_VERSION").to_string(),
                    demos: DEMO_CATALOG
                        .into_iter()
                        .map(|(c, s)| demo_name(c, s))
                        .collect(),
                },
                Bulk::None,
            ),
            Request::DemoClip {
                clip_id,
                name,
                cycles,
            } => {
                let Some((content, style)) = find_demo(&name) else {
                    let e = Error::from(super::WorkspaceError::UnknownDemo { name });
                    return clip_error(id, &clip_id, &e);
                };
                let clip = demo_clip(content, style, cycles.clamp(1, 64) as usize);
                let frames = frames_f32(&clip.values);
                let summary = ws.insert_clip(&clip_id, clip, &[]).clone();
                Outgoing::new(id, Reply::ClipLoaded { summary }, Bulk::Frames(frames))
            }
            Request::LoadClip { clip_id, name } => {
                let Some(bytes) = bulk else {
                    return missing_bulk(id, "loadClip");
                };
                match ws.load_clip(&clip_id, &name, bytes) {
                    Ok(summary) => {
                        let summary = summary.clone();
                        let frames = ws
                            .clip(&clip_id)
                            .map_or_else(|_| Vec::new(), |c| frames_f32(&c.values));
                        Outgoing::new(id, Reply::ClipLoaded { summary }, Bulk::Frames(frames))
                    }
                    Err(e) => clip_error(id, &clip_id, &e),
                }
            }
            Request::RemoveClip { clip_id } => match ws.remove_clip(&clip_id) {
                Ok(prepared_dropped) => Outgoing::new(
                    id,
                    Reply::ClipRemoved {
                        clip_id,
                        prepared_dropped,
                    },
                    Bulk::None,
                ),
                Err(e) => clip_error(id, &clip_id, &e),
            },
            Request::Train {
                job_id,
                clips,
                params,
            } => match ws.start_training(&job_id, &clips, &params) {
                Ok(progress) => {
                    self.job_requests.insert(job_id.clone(), id);
                    let mut out = Outgoing::new(
                        id,
                        Reply::Progress {
                            job_id: job_id.clone(),
                            progress: ProgressPayload::new(&progress, 0.0),
                        },
                        Bulk::None,
                    );
                    out.start_job = Some(job_id);
                    out
                }
                Err(e) => job_error(id, &job_id, &e),
            },
            Request::Cancel { job_id } => {
                ws.cancel(&job_id);
                self.job_requests.remove(&job_id);
                Outgoing::new(id, Reply::Cancelled { job_id }, Bulk::None)
            }
            Request::LoadFilter { filter_id } => {
                let Some(bytes) = bulk else {
                    return missing_bulk(id, "loadFilter");
                };
                match ws.load_filter(&filter_id, bytes) {
                    Ok(filter) => {
                        let reply = Reply::FilterLoaded {
                            filter_id: filter_id.clone(),
                            attribute: filter.attribute.clone(),
                            step_ratio: filter.step_ratio,
                            notes: filter.provenance.notes.clone(),
                        };
                        Outgoing::new(id, reply, Bulk::None)
                    }
                    Err(e) => Outgoing::error(id, ErrorPayload::from_error(&e)),
                }
            }
            Request::Apply {
                filter_id,
                clip_id,
                alpha,
                speed,
                shaping,
            } => {
                let used_alpha =
                    alpha.or_else(|| ws.filter(&filter_id).ok().map(|f| f.default_alpha));
                let values = &mut self.apply_values;
                match ws.apply_into(&filter_id, &clip_id, alpha, speed, shaping, values) {
                    Ok(frame_time_secs) => {
                        let channel_count = ws.clip(&clip_id).map_or(0, |c| c.channel_count());
                        let mut frames = std::mem::take(&mut self.spare_frames);
                        frames_f32_into(values, &mut frames);
                        let reply = Reply::Applied {
                            filter_id,
                            clip_id,
                            alpha: used_alpha.unwrap_or(f64::NAN),
                            frame_time_secs,
                            frame_count: frames.len().checked_div(channel_count).unwrap_or(0),
                            channel_count,
                        };
                        Outgoing::new(id, reply, Bulk::Frames(frames))
                    }
                    Err(e) => clip_error(id, &clip_id, &e),
                }
            }
            Request::Prepare { filter_id, clip_id } => {
                // The header travels as its own JSON text, read back by
                // the page's wasm as written (a JS parse and re-stringify
                // would turn -0.0 into 0).
                let parts = ws.output_parts(&filter_id, &clip_id).and_then(|parts| {
                    let header = serde_json::to_string(&parts.header).map_err(|e| {
                        Error::from(super::WorkspaceError::Parts {
                            reason: format!("header: {e}"),
                        })
                    })?;
                    Ok((header, parts.values))
                });
                match parts {
                    Ok((parts, values)) => {
                        let reply = Reply::Prepared {
                            filter_id,
                            clip_id,
                            parts,
                        };
                        Outgoing::new(id, reply, Bulk::Values(values))
                    }
                    Err(e) => clip_error(id, &clip_id, &e),
                }
            }
            Request::ExportBvh {
                filter_id,
                clip_id,
                alpha,
                speed,
                shaping,
            } => match ws.export_bvh(&filter_id, &clip_id, alpha, speed, shaping) {
                Ok((file_name, text)) => Outgoing::new(
                    id,
                    Reply::Exported { file_name },
                    Bulk::Bytes(text.into_bytes()),
                ),
                Err(e) => clip_error(id, &clip_id, &e),
            },
            Request::Evaluate {
                filter_id,
                clip_id,
                alpha,
                shaping,
            } => match ws.evaluate(&filter_id, &clip_id, alpha, shaping) {
                Ok(e) => {
                    let ghost = e.ghost.as_ref().map(|g| GhostHeader {
                        name: g.name.clone(),
                        skeleton_json: serde_json::to_string(&g.skeleton).unwrap_or_default(),
                        frame_time_secs: g.frame_time_secs,
                    });
                    let bulk = e
                        .ghost
                        .as_ref()
                        .map_or(Bulk::None, |g| Bulk::Frames(frames_f32(&g.values)));
                    Outgoing::new(
                        id,
                        Reply::Evaluated {
                            filter_id,
                            clip_id,
                            alpha: e.alpha,
                            styled: e.styled,
                            rotation_closure: e.evaluation.as_ref().map(|v| v.rotation_deg.closure),
                            position_closure: e.evaluation.as_ref().map(|v| v.position.closure),
                            ghost,
                        },
                        bulk,
                    )
                }
                Err(e) => clip_error(id, &clip_id, &e),
            },
            Request::DebugPanic => {
                let mut out = Outgoing::error(
                    id,
                    ErrorPayload::new("worker.debug_panic", "a deliberate panic was requested"),
                );
                out.panic_requested = true;
                out
            }
        }
    }

    /// One step of a running job: progress, the finished filter (bulk: the
    /// filter file), or an error. None when the job no longer exists
    /// (cancelled): the Worker stops stepping it.
    pub fn step(&mut self, job_id: &str, budget: usize, elapsed_secs: f64) -> Option<Outgoing> {
        let id = self.job_requests.get(job_id).copied().flatten();
        // Where the job was when the Worker read `elapsed_secs`.
        let fraction_at_elapsed = self.workspace.training_fraction(job_id);
        match self.workspace.step_training(job_id, budget) {
            Ok(None) => {
                self.job_requests.remove(job_id);
                None
            }
            Ok(Some(TrainingStep::Running(p))) => Some(Outgoing::new(
                id,
                Reply::Progress {
                    job_id: job_id.to_string(),
                    progress: ProgressPayload::new(&p, elapsed_secs)
                        .estimated_from(fraction_at_elapsed),
                },
                Bulk::None,
            )),
            Ok(Some(TrainingStep::Done {
                filter,
                bytes,
                progress,
            })) => {
                self.job_requests.remove(job_id);
                let reply = Reply::Trained {
                    job_id: job_id.to_string(),
                    attribute: filter.attribute.clone(),
                    step_ratio: filter.step_ratio,
                    notes: filter.provenance.notes.clone(),
                    progress: ProgressPayload::new(&progress, elapsed_secs),
                };
                Some(Outgoing::new(id, reply, Bulk::Bytes(bytes)))
            }
            Err(e) => {
                self.job_requests.remove(job_id);
                Some(job_error(id, job_id, &e))
            }
        }
    }
}

fn missing_bulk(id: Option<u64>, kind: &str) -> Outgoing {
    Outgoing::error(
        id,
        ErrorPayload::new(
            "protocol.missing_bulk",
            format!("{kind} needs the file's bytes beside the header"),
        ),
    )
}

fn clip_error(id: Option<u64>, clip_id: &str, e: &Error) -> Outgoing {
    let mut payload = ErrorPayload::from_error(e);
    payload.clip_id = Some(clip_id.to_string());
    Outgoing::error(id, payload)
}

fn job_error(id: Option<u64>, job_id: &str, e: &Error) -> Outgoing {
    let mut payload = ErrorPayload::from_error(e);
    payload.job_id = Some(job_id.to_string());
    Outgoing::error(id, payload)
}

/// The next step's cycle budget, so that one step takes about `target_ms`
/// (the Worker reads messages, e.g. a cancel, only between steps). Grows by
/// at most 2x and shrinks in proportion; 1 to 10,000 cycles.
pub fn next_budget(budget: usize, last_step_ms: f64, target_ms: f64) -> usize {
    let budget = budget.max(1);
    if !(last_step_ms.is_finite() && target_ms > 0.0) || last_step_ms < 0.0 {
        return 1;
    }
    let next = if last_step_ms <= 0.0 {
        (budget * 2) as f64
    } else {
        (budget as f64 * target_ms / last_step_ms).min((budget * 2) as f64)
    };
    (next.floor() as usize).clamp(1, 10_000)
}
