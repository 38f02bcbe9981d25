//! The Worker protocol: what the page and a Worker say to each other.
//!
//! Every message is a small JSON-shaped header `{v, id, type, ...fields}`
//! plus, for bulk data, one transferred buffer beside it (clip bytes,
//! filter bytes, output frames as a Float32Array, a prepared output's
//! parts as a Float64Array): numbers in bulk never
//! travel as JSON arrays. `id` pairs a reply with its request; unsolicited
//! messages (progress, a panic report) carry the id of the request that
//! started the work, or null.
//!
//! Every Worker's kinds are spelled once, here ([`Kind`]): the app's
//! session, the paper grid's run (same Worker), the study page's and the
//! bench page's Workers. JS reads the names from the build
//! (`pkg/protocol.js`, written by `scripts/web-gen.mjs` from
//! `web::worker_protocol`), never spells them. Incoming headers are
//! validated here ([`parse_request`]): a wrong version, an unknown kind or a
//! missing field is an error value with a stable code, never a panic.

use crate::filter::roles::Role;
use crate::filter::{LearnProgress, LearnStage, Preset, Shaping, SpeedMode};
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Bumped whenever a kind or a payload changes meaning (4: `removeClip` and
/// `clipRemoved` came; a page and a Worker of different releases now say so
/// instead of one ignoring the other's removals; 6: the bench kinds lost
/// their dots, `bench.run` is `benchRun`, so every name is a JS key).
pub const PROTOCOL_VERSION: u32 = 6;

/// Who sends a kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    ToWorker,
    ToPage,
}

/// Which handler serves a kind: the app's session (`workspace::session`),
/// the paper grid's run in the same Worker (`web::paper`), the study
/// page's Worker (`web::study`) or the bench page's (`web::bench`).
/// `error` is everyone's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Service {
    Session,
    Paper,
    Study,
    Bench,
}

macro_rules! kinds {
    ($($variant:ident = $name:literal, $direction:ident, $service:ident;)*) => {
        /// Every message kind, with its name on the wire.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Kind { $($variant),* }

        impl Kind {
            pub const ALL: &'static [Kind] = &[$(Kind::$variant),*];

            pub fn name(self) -> &'static str {
                match self { $(Kind::$variant => $name),* }
            }

            pub fn direction(self) -> Direction {
                match self { $(Kind::$variant => Direction::$direction),* }
            }

            pub fn service(self) -> Service {
                match self { $(Kind::$variant => Service::$service),* }
            }
        }
    };
}

kinds! {
    Hello = "hello", ToWorker, Session;
    DemoClip = "demoClip", ToWorker, Session;
    LoadClip = "loadClip", ToWorker, Session;
    RemoveClip = "removeClip", ToWorker, Session;
    Train = "train", ToWorker, Session;
    Cancel = "cancel", ToWorker, Session;
    LoadFilter = "loadFilter", ToWorker, Session;
    Apply = "apply", ToWorker, Session;
    Prepare = "prepare", ToWorker, Session;
    ExportBvh = "exportBvh", ToWorker, Session;
    Evaluate = "evaluate", ToWorker, Session;
    DebugPanic = "debugPanic", ToWorker, Session;
    Ready = "ready", ToPage, Session;
    ClipLoaded = "clipLoaded", ToPage, Session;
    ClipRemoved = "clipRemoved", ToPage, Session;
    Progress = "progress", ToPage, Session;
    Trained = "trained", ToPage, Session;
    FilterLoaded = "filterLoaded", ToPage, Session;
    Cancelled = "cancelled", ToPage, Session;
    Applied = "applied", ToPage, Session;
    Prepared = "prepared", ToPage, Session;
    Exported = "exported", ToPage, Session;
    Evaluated = "evaluated", ToPage, Session;
    Error = "error", ToPage, Session;
    // The paper grid ("Reproduce the paper"), served beside the session.
    PaperStart = "paperStart", ToWorker, Paper;
    PaperCancel = "paperCancel", ToWorker, Paper;
    PaperExport = "paperExport", ToWorker, Paper;
    PaperFile = "paperFile", ToPage, Paper;
    PaperProgress = "paperProgress", ToPage, Paper;
    PaperCell = "paperCell", ToPage, Paper;
    PaperDone = "paperDone", ToPage, Paper;
    PaperCancelled = "paperCancelled", ToPage, Paper;
    PaperExported = "paperExported", ToPage, Paper;
    // The study page's stimulus Worker.
    StudyStimulus = "studyStimulus", ToWorker, Study;
    StudyStimulusDone = "studyStimulusDone", ToPage, Study;
    // The bench page's Worker.
    BenchRun = "benchRun", ToWorker, Bench;
    BenchStage = "benchStage", ToPage, Bench;
    BenchResult = "benchResult", ToPage, Bench;
    BenchDone = "benchDone", ToPage, Bench;
}

impl Kind {
    pub fn from_name(name: &str) -> Option<Kind> {
        Kind::ALL.iter().copied().find(|k| k.name() == name)
    }
}

/// Training settings the page may choose; everything else is the preset's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct TrainParams {
    pub preset: Preset,
    /// Caps the GP optimiser's cycles (quick previews, tests).
    #[serde(default)]
    pub gp_cycles: Option<usize>,
    #[serde(default)]
    pub max_gp_rows: Option<usize>,
}

/// One clip of a training job, with the role the user gave it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct TrainClipSpec {
    pub clip_id: String,
    #[serde(flatten)]
    pub role: Role,
    /// The kind of motion; guessed from the file name when absent.
    #[serde(default)]
    pub content: Option<String>,
}

/// A request from the page. Bulk data (clip or filter bytes) comes beside
/// the header, not in it. On the wire each field is camelCase
/// (`clip_id` is `clipId`); read by `protocol_decode.rs`.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    Hello,
    /// Generate a demo clip (`src/app/demo.rs`) and keep it as `clip_id`.
    DemoClip {
        clip_id: String,
        name: String,
        /// 2 when absent.
        cycles: u32,
    },
    /// Parse BVH bytes (bulk) named `name` and keep the clip as `clip_id`.
    LoadClip {
        clip_id: String,
        name: String,
    },
    /// Forget clip `clip_id` and every prepared output made from it (the
    /// user took it out of the list). Filters trained from it stay, and a
    /// running training job keeps the copies it took when it started.
    RemoveClip {
        clip_id: String,
    },
    /// Start training `job_id`; the Worker then steps it and posts progress.
    Train {
        job_id: String,
        clips: Vec<TrainClipSpec>,
        params: TrainParams,
    },
    Cancel {
        job_id: String,
    },
    /// Keep a filter file (bulk bytes, the JSON `stylefilter train` writes).
    LoadFilter {
        filter_id: String,
    },
    /// Filter a clip; the output frames come back as a Float32Array. Only
    /// the first call for a (filter, clip) pair computes the deltas.
    Apply {
        filter_id: String,
        clip_id: String,
        /// Absent or null: none.
        alpha: Option<f64>,
        speed: SpeedMode,
        /// Strengths, parts and contacts (`filter::Shaping`); absent or
        /// null: the filter's stored ones, contacts off.
        shaping: Option<Shaping>,
    },
    /// The parts that rebuild a (filter, clip) pair's prepared output on
    /// the page (`filter::AppliedParts`), so the α slider computes each
    /// output there without a round trip. Computes the deltas on first use.
    Prepare {
        filter_id: String,
        clip_id: String,
    },
    /// The filtered clip as BVH bytes, as `stylefilter apply` writes it.
    ExportBvh {
        filter_id: String,
        clip_id: String,
        /// Absent or null: none.
        alpha: Option<f64>,
        speed: SpeedMode,
        /// As in `apply`.
        shaping: Option<Shaping>,
    },
    /// How far the filter at `alpha` carries clip `clip_id` toward the
    /// real styled takes of its content that this Worker holds
    /// (`Workspace::evaluate`).
    Evaluate {
        filter_id: String,
        clip_id: String,
        /// Absent or null: the filter's.
        alpha: Option<f64>,
        /// As in `apply`.
        shaping: Option<Shaping>,
    },
    DebugPanic,
}

fn default_cycles() -> u32 {
    2
}

/// A parsed request with its id.
#[derive(Clone, Debug, PartialEq)]
pub struct Incoming {
    pub id: Option<u64>,
    pub request: Request,
}

/// A BVH warning as the clip list shows it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct WarningPayload {
    pub line: usize,
    pub code: String,
    pub message: String,
}

/// What the file name says, for the clip list's role guess.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct GuessPayload {
    pub content: String,
    pub style: String,
    pub take: Option<u32>,
}

/// One row of the clip list.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ClipSummary {
    pub clip_id: String,
    pub name: String,
    pub frame_count: usize,
    pub frame_time_secs: f64,
    pub fps: f64,
    pub duration_secs: f64,
    pub joint_count: usize,
    pub channel_count: usize,
    pub root: String,
    /// e.g. `22 joints, 132 channels, root Hips`.
    pub skeleton_text: String,
    pub warnings: Vec<WarningPayload>,
    pub guess: Option<GuessPayload>,
    /// The guessed role (test when the name says nothing); the user edits it.
    pub role: Role,
    /// The skeleton as JSON, for the player (small: no frames).
    pub skeleton_json: String,
}

/// Training progress.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ProgressPayload {
    pub stage: LearnStage,
    pub unit: usize,
    pub units: usize,
    pub iteration: usize,
    /// None before the first optimiser cycle (the stepper reports NaN).
    pub objective: Option<f64>,
    pub fraction_done: f64,
    pub elapsed_secs: f64,
    pub estimated_remaining_secs: Option<f64>,
}

impl ProgressPayload {
    pub fn new(p: &LearnProgress, elapsed_secs: f64) -> ProgressPayload {
        ProgressPayload {
            stage: p.stage,
            unit: p.unit,
            units: p.units,
            iteration: p.cycle,
            objective: Some(p.objective).filter(|o| o.is_finite()),
            fraction_done: p.fraction_done,
            elapsed_secs,
            estimated_remaining_secs: estimate_remaining_secs(p.fraction_done, elapsed_secs),
        }
    }

    /// The estimate from `fraction_at_elapsed`, the fraction reached when
    /// `elapsed_secs` was read. The Worker reads its clock before a step
    /// and the step's own fraction comes after it: paired with that later
    /// fraction, the estimate fell short by the step's time × (1 − f) / f,
    /// 0.27 s at 10 % with 30 ms steps, and "0 s left" after a first step
    /// that did a whole DTW matching. The estimate is then one step old
    /// when shown (at most a step's time too high). `None` (the job is
    /// not running) leaves the estimate as it was.
    pub fn estimated_from(mut self, fraction_at_elapsed: Option<f64>) -> ProgressPayload {
        if let (Some(f), false) = (fraction_at_elapsed, self.stage == LearnStage::Done) {
            self.estimated_remaining_secs = estimate_remaining_secs(f, self.elapsed_secs);
        }
        self
    }
}

/// Linear extrapolation of the time left; None until there is enough
/// progress (2 %) for the rate to mean anything.
pub fn estimate_remaining_secs(fraction_done: f64, elapsed_secs: f64) -> Option<f64> {
    if !(fraction_done.is_finite() && elapsed_secs.is_finite()) || elapsed_secs < 0.0 {
        return None;
    }
    if fraction_done >= 1.0 {
        return Some(0.0);
    }
    (fraction_done >= 0.02).then(|| elapsed_secs * (1.0 - fraction_done) / fraction_done)
}

/// An error as the page shows it: a stable code, a message, and where it
/// applies (the file position of a BVH error, the joints a skeleton lacks).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ErrorPayload {
    pub code: String,
    pub message: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub column: Option<usize>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub missing_joints: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clip_id: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub job_id: Option<String>,
}

impl ErrorPayload {
    pub fn new(code: &str, message: impl Into<String>) -> ErrorPayload {
        ErrorPayload {
            code: code.to_string(),
            message: message.into(),
            ..ErrorPayload::default()
        }
    }

    /// From a core error, keeping its position and missing joints.
    pub fn from_error(e: &crate::Error) -> ErrorPayload {
        let mut payload = ErrorPayload::new(e.code(), e.to_string());
        match e {
            crate::Error::Bvh(b) => {
                payload.file = Some(b.file.clone());
                payload.line = Some(b.line);
                payload.column = Some(b.column);
            }
            crate::Error::Filter(crate::filter::FilterError::SkeletonMismatch {
                missing, ..
            }) => payload.missing_joints = missing.clone(),
            _ => {}
        }
        payload
    }
}

/// A reply or report from a Worker.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(
    tag = "type",
    rename_all = "camelCase",
    rename_all_fields = "camelCase"
)]
pub enum Reply {
    Ready {
        version: String,
        demos: Vec<String>,
    },
    /// Bulk: the clip's frames (Float32Array, radians) for the player.
    ClipLoaded {
        summary: ClipSummary,
    },
    /// The clip is gone from this Worker; `prepared_dropped` (filter, clip)
    /// pairs of prepared output went with it.
    ClipRemoved {
        clip_id: String,
        prepared_dropped: usize,
    },
    Progress {
        job_id: String,
        progress: ProgressPayload,
    },
    /// Bulk: the filter file's bytes.
    Trained {
        job_id: String,
        attribute: String,
        step_ratio: f64,
        notes: Vec<String>,
        progress: ProgressPayload,
    },
    FilterLoaded {
        filter_id: String,
        attribute: String,
        step_ratio: f64,
        notes: Vec<String>,
    },
    Cancelled {
        job_id: String,
    },
    /// Bulk: the output frames (Float32Array, radians).
    Applied {
        filter_id: String,
        clip_id: String,
        alpha: f64,
        frame_time_secs: f64,
        frame_count: usize,
        channel_count: usize,
    },
    /// Bulk: the parts' values (Float64Array: the clip's channels, then
    /// the deltas; `parts`, a `filter::PartsHeader` as JSON text, says how
    /// many of each).
    Prepared {
        filter_id: String,
        clip_id: String,
        parts: String,
    },
    /// Bulk: the file's bytes.
    Exported {
        file_name: String,
    },
    /// Style gap closure (`evaluate`) of the pair at `alpha` against the
    /// `styled` takes (their names); both closures are null when the
    /// Worker holds no styled take of the clip's content.
    Evaluated {
        filter_id: String,
        clip_id: String,
        alpha: f64,
        styled: Vec<String>,
        rotation_closure: Option<f64>,
        position_closure: Option<f64>,
        /// The first styled take aligned to the output's frames, its
        /// frames as the bulk Float32Array: the page's "real take" ghost.
        #[serde(skip_serializing_if = "Option::is_none")]
        ghost: Option<GhostHeader>,
    },
    Error(ErrorPayload),
}

/// What the page's player needs beside a ghost's frames.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct GhostHeader {
    pub name: String,
    pub skeleton_json: String,
    pub frame_time_secs: f64,
}

impl Reply {
    pub fn kind(&self) -> Kind {
        match self {
            Reply::Ready { .. } => Kind::Ready,
            Reply::ClipLoaded { .. } => Kind::ClipLoaded,
            Reply::ClipRemoved { .. } => Kind::ClipRemoved,
            Reply::Progress { .. } => Kind::Progress,
            Reply::Trained { .. } => Kind::Trained,
            Reply::FilterLoaded { .. } => Kind::FilterLoaded,
            Reply::Cancelled { .. } => Kind::Cancelled,
            Reply::Applied { .. } => Kind::Applied,
            Reply::Prepared { .. } => Kind::Prepared,
            Reply::Exported { .. } => Kind::Exported,
            Reply::Evaluated { .. } => Kind::Evaluated,
            Reply::Error(_) => Kind::Error,
        }
    }

    /// The header as JSON: `{v, id, type, ...}`.
    pub fn to_json(&self, id: Option<u64>) -> String {
        let mut value = serde_json::to_value(self).unwrap_or_else(|e| {
            // Only a non-string map key could fail here; there is none.
            serde_json::json!({"type": "error", "code": "protocol.encode", "message": e.to_string()})
        });
        if let Value::Object(map) = &mut value {
            map.insert("v".into(), PROTOCOL_VERSION.into());
            map.insert("id".into(), id.map_or(Value::Null, Value::from));
        }
        value.to_string()
    }
}

/// A request that could not be read, with the id when one was found.
#[derive(Clone, Debug, PartialEq)]
pub struct ProtocolError {
    pub id: Option<u64>,
    /// Boxed: the error path is rare and the Ok value small.
    pub payload: Box<ErrorPayload>,
}

fn protocol_error(id: Option<u64>, code: &str, message: String) -> ProtocolError {
    ProtocolError {
        id,
        payload: Box::new(ErrorPayload::new(code, message)),
    }
}

/// Validates and decodes a request header. Codes: `protocol.json`,
/// `protocol.envelope`, `protocol.version`, `protocol.unknown_kind`,
/// `protocol.direction`, `protocol.missing_field`, `protocol.bad_field`.
pub fn parse_request(json: &str) -> Result<Incoming, ProtocolError> {
    let value: Value = serde_json::from_str(json)
        .map_err(|e| protocol_error(None, "protocol.json", format!("not JSON: {e}")))?;
    let Value::Object(map) = &value else {
        return Err(protocol_error(
            None,
            "protocol.envelope",
            "message is not an object".into(),
        ));
    };
    let id = match map.get("id") {
        Some(Value::Null) | None => None,
        Some(v) => Some(v.as_u64().ok_or_else(|| {
            protocol_error(
                None,
                "protocol.envelope",
                format!("id {v} is not a non-negative integer"),
            )
        })?),
    };
    match map.get("v") {
        Some(v) if v.as_u64() == Some(u64::from(PROTOCOL_VERSION)) => {}
        Some(v) => {
            return Err(protocol_error(
                id,
                "protocol.version",
                format!("protocol version {v}, expected {PROTOCOL_VERSION}"),
            ))
        }
        None => {
            return Err(protocol_error(
                id,
                "protocol.version",
                format!("message has no protocol version (expected v: {PROTOCOL_VERSION})"),
            ))
        }
    }
    let name = match map.get("type") {
        Some(Value::String(s)) => s.as_str(),
        _ => {
            return Err(protocol_error(
                id,
                "protocol.missing_field",
                "message has no type".into(),
            ))
        }
    };
    let kind = Kind::from_name(name).ok_or_else(|| {
        protocol_error(
            id,
            "protocol.unknown_kind",
            format!("unknown message type {name:?}"),
        )
    })?;
    // Another handler's kind is unknown to the session, as before it had one.
    if kind.service() != Service::Session {
        return Err(protocol_error(
            id,
            "protocol.unknown_kind",
            format!("unknown message type {name:?}"),
        ));
    }
    if kind.direction() != Direction::ToWorker {
        return Err(protocol_error(
            id,
            "protocol.direction",
            format!("{name:?} is sent by a Worker, not to one"),
        ));
    }
    let request = decode::request(kind, map).map_err(|e| {
        let code = match e {
            decode::FieldError::Missing(_) => "protocol.missing_field",
            decode::FieldError::Bad(..) => "protocol.bad_field",
        };
        protocol_error(id, code, format!("{name}: {e}"))
    })?;
    Ok(Incoming { id, request })
}

#[path = "protocol_decode.rs"]
mod decode;

#[cfg(test)]
#[path = "protocol_tests.rs"]
mod tests;
