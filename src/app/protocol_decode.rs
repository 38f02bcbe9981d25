//! A request's fields, read one by one from the header's JSON object once
//! its kind is known ([`super::parse_request`] checked the envelope).
//!
//! Why not `#[derive(Deserialize)]` on [`Request`] with `tag = "type"`: an
//! internally tagged enum buffers the whole object into serde's `Content`
//! and instantiates a visitor per variant over it; in the wasm that one
//! function was 34.5 kB of code, the largest of the crate (measured with
//! scripts/wasm-breakdown.mjs). The nested values that have their own
//! derives (a training job's clips and params, the speed mode) still go
//! through serde. Semantics are the derive's: unknown fields are ignored,
//! a missing required field is [`FieldError::Missing`] (its message names
//! the field as serde did), a field of the wrong type is
//! [`FieldError::Bad`].

use super::{Kind, Request};
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

/// Why a field could not be read (the caller turns it into a code).
#[derive(Debug)]
pub(super) enum FieldError {
    /// `protocol.missing_field`.
    Missing(&'static str),
    /// `protocol.bad_field`: the field and what was wrong with it.
    Bad(&'static str, String),
}

impl std::fmt::Display for FieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FieldError::Missing(name) => write!(f, "missing field `{name}`"),
            FieldError::Bad(name, why) => write!(f, "field `{name}`: {why}"),
        }
    }
}

/// The header's fields (camelCase names, as on the wire).
struct Fields<'a>(&'a Map<String, Value>);

impl Fields<'_> {
    /// A present, non-null field.
    fn get(&self, name: &'static str) -> Option<&Value> {
        self.0.get(name).filter(|v| !v.is_null())
    }

    fn string(&self, name: &'static str) -> Result<String, FieldError> {
        match self.0.get(name) {
            None => Err(FieldError::Missing(name)),
            Some(Value::String(s)) => Ok(s.clone()),
            Some(other) => Err(FieldError::Bad(
                name,
                format!("expected a string, not {other}"),
            )),
        }
    }

    /// Absent or null: `None` (serde's `#[serde(default)]` on an Option).
    fn optional_f64(&self, name: &'static str) -> Result<Option<f64>, FieldError> {
        match self.get(name) {
            None => Ok(None),
            Some(v) => v
                .as_f64()
                .map(Some)
                .ok_or_else(|| FieldError::Bad(name, format!("expected a number, not {v}"))),
        }
    }

    /// A non-negative integer that fits a u32; `default` when absent.
    fn u32_or(&self, name: &'static str, default: u32) -> Result<u32, FieldError> {
        match self.0.get(name) {
            None => Ok(default),
            Some(v) => v
                .as_u64()
                .and_then(|n| u32::try_from(n).ok())
                .ok_or_else(|| {
                    FieldError::Bad(name, format!("expected an integer in 0..2^32, not {v}"))
                }),
        }
    }

    /// An optional field with its own serde derive; absent or null: None.
    fn optional_parsed<T: DeserializeOwned>(
        &self,
        name: &'static str,
    ) -> Result<Option<T>, FieldError> {
        self.get(name)
            .map(|v| T::deserialize(v).map_err(|e| FieldError::Bad(name, e.to_string())))
            .transpose()
    }

    /// A required field with its own serde derive.
    fn parsed<T: DeserializeOwned>(&self, name: &'static str) -> Result<T, FieldError> {
        let value = self.0.get(name).ok_or(FieldError::Missing(name))?;
        T::deserialize(value).map_err(|e| FieldError::Bad(name, e.to_string()))
    }
}

/// The request of kind `kind` (a kind sent to a Worker) from its header.
pub(super) fn request(kind: Kind, map: &Map<String, Value>) -> Result<Request, FieldError> {
    let f = Fields(map);
    Ok(match kind {
        Kind::Hello => Request::Hello,
        Kind::DemoClip => Request::DemoClip {
            clip_id: f.string("clipId")?,
            name: f.string("name")?,
            cycles: f.u32_or("cycles", super::default_cycles())?,
        },
        Kind::LoadClip => Request::LoadClip {
            clip_id: f.string("clipId")?,
            name: f.string("name")?,
        },
        Kind::RemoveClip => Request::RemoveClip {
            clip_id: f.string("clipId")?,
        },
        Kind::Train => Request::Train {
            job_id: f.string("jobId")?,
            clips: f.parsed("clips")?,
            params: f.parsed("params")?,
        },
        Kind::Cancel => Request::Cancel {
            job_id: f.string("jobId")?,
        },
        Kind::LoadFilter => Request::LoadFilter {
            filter_id: f.string("filterId")?,
        },
        Kind::Apply => Request::Apply {
            filter_id: f.string("filterId")?,
            clip_id: f.string("clipId")?,
            alpha: f.optional_f64("alpha")?,
            speed: f.parsed("speed")?,
            shaping: f.optional_parsed("shaping")?,
        },
        Kind::Prepare => Request::Prepare {
            filter_id: f.string("filterId")?,
            clip_id: f.string("clipId")?,
        },
        Kind::ExportBvh => Request::ExportBvh {
            filter_id: f.string("filterId")?,
            clip_id: f.string("clipId")?,
            alpha: f.optional_f64("alpha")?,
            speed: f.parsed("speed")?,
            shaping: f.optional_parsed("shaping")?,
        },
        Kind::Evaluate => Request::Evaluate {
            filter_id: f.string("filterId")?,
            clip_id: f.string("clipId")?,
            alpha: f.optional_f64("alpha")?,
            shaping: f.optional_parsed("shaping")?,
        },
        Kind::DebugPanic => Request::DebugPanic,
        // parse_request lets only the session's kinds sent to a Worker through.
        _ => {
            return Err(FieldError::Bad(
                "type",
                format!("{:?} is not sent to the session", kind.name()),
            ))
        }
    })
}
