//! Share format version 1: a [`StyleFilter`] in a few kilobytes.
//!
//! Body layout (before deflate), in order:
//!
//! 1. attribute label, motion root, joint names (the layout the model
//!    expects, in order), flags (bit 0: root tilt), up axis, step-size
//!    ratio and default α (f64);
//! 2. provenance: preset name, training clip names with roles (phase steps
//!    and training notes stay in the filter file);
//! 3. reference rotations (0 or one per pose slot), 16-bit;
//! 4. the model: offset; the parts' input and output dims, kernel widths
//!    kind and coupling; then ONE training-pose table for every part (all
//!    parts train on the same rows of the neutral mean motion, each reading
//!    its own columns) and every part's delta columns, both as truncated
//!    DCT series ([`compact`]); then the hyperparameters.
//!
//! The GP weights are not sent: decoding rebuilds each GP from its training
//! rows and hyperparameters ([`MultiGpModel::new`]), which re-solves them.

use super::compact::{get_qmat, get_qvec, put_qmat, put_qvec};
use super::error::{check_text, CodecError};
use super::limits::*;
use super::wire::{Reader, Writer};
use super::CompactOptions;
use crate::filter::{FilterModel, ModelPart, Provenance, StyleFilter, FILTER_FORMAT_VERSION};
use crate::gp::{GpParams, MultiGpModel, OutputCoupling, Prior, Widths};
use nalgebra::DMatrix;
use std::collections::BTreeMap;

/// Writes the version-1 body of `filter`.
pub fn encode(filter: &StyleFilter, options: &CompactOptions) -> Result<Vec<u8>, CodecError> {
    let mut w = Writer::default();
    w.str(&filter.attribute);
    w.str(&filter.motion_root);
    w.usize(filter.joints.len());
    for j in &filter.joints {
        w.str(j);
    }
    w.u8(u8::from(filter.include_root_tilt));
    for v in filter.up_axis {
        w.f64(v);
    }
    w.f64(filter.step_ratio);
    w.f64(filter.default_alpha);
    let p = &filter.provenance;
    w.str(&p.preset);
    w.usize(p.clips.len());
    for (name, role) in &p.clips {
        w.str(name);
        w.str(role);
    }
    let refs: Vec<f64> = filter
        .reference_rotations
        .iter()
        .flatten()
        .copied()
        .collect();
    w.usize(filter.reference_rotations.len());
    if !refs.is_empty() {
        put_qvec(&mut w, &refs, options.rotation_bits);
    }
    encode_model(&mut w, &filter.model, options)?;
    Ok(w.bytes)
}

fn encode_model(
    w: &mut Writer,
    model: &FilterModel,
    options: &CompactOptions,
) -> Result<(), CodecError> {
    let unsupported = |reason: String| Err(CodecError::Unsupported { reason });
    w.usize(model.dim);
    put_qvec(w, &model.offset, options.offset_bits);
    w.usize(model.parts.len());
    let rows = model.parts.first().map_or(0, |p| p.gp.x_train().nrows());
    // One column per pose dim read by any part; parts must agree on it.
    let mut pose_columns: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for part in &model.parts {
        let gp = &part.gp;
        if gp.x_train().nrows() != rows {
            return unsupported("the parts train on different numbers of rows".into());
        }
        if *gp.prior() != Prior::None {
            return unsupported("a GP has a hyperparameter prior".into());
        }
        for (c, &d) in part.input_dims.iter().enumerate() {
            let col: Vec<f64> = gp.x_train().column(c).iter().copied().collect();
            match pose_columns.get(&d) {
                Some(seen) if *seen != col => {
                    return unsupported(format!("parts disagree on the training poses of dim {d}"))
                }
                Some(_) => {}
                None => {
                    pose_columns.insert(d, col);
                }
            }
        }
        write_dims(w, &part.input_dims);
        write_dims(w, &part.output_dims);
        let widths = gp.params().first().map_or(Widths::Tied, |p| p.widths());
        w.u8(match widths {
            Widths::Ard => 0,
            Widths::Tied => 1,
        });
        w.u8(match gp.coupling() {
            OutputCoupling::Independent => 0,
            OutputCoupling::SharedHyperparameters => 1,
        });
    }
    let pose: Vec<Vec<f64>> = pose_columns.into_values().collect();
    let deltas: Vec<Vec<f64>> = model
        .parts
        .iter()
        .flat_map(|p| {
            (0..p.gp.outputs()).map(move |c| p.gp.t_train().column(c).iter().copied().collect())
        })
        .collect();
    w.usize(rows);
    if rows > 0 {
        put_qmat(w, &pose, rows, options.pose_coefficients, options.pose_bits);
        put_qmat(
            w,
            &deltas,
            rows,
            options.delta_coefficients,
            options.delta_bits,
        );
    }
    for part in &model.parts {
        for params in part.gp.params() {
            put_qvec(w, params.packed(), options.param_bits);
        }
    }
    Ok(())
}

fn write_dims(w: &mut Writer, dims: &[usize]) {
    w.usize(dims.len());
    for &d in dims {
        w.usize(d);
    }
}

/// Reads a version-1 body.
pub fn decode(body: &[u8]) -> Result<StyleFilter, CodecError> {
    let mut r = Reader::new(body);
    let attribute = text(&mut r, "attribute", MAX_LABEL_BYTES)?;
    let motion_root = text(&mut r, "motion root", MAX_NAME_BYTES)?;
    let n_joints = r.count("joint count", MAX_JOINTS)?;
    let mut joints = Vec::with_capacity(n_joints);
    for _ in 0..n_joints {
        let name = text(&mut r, "joint name", MAX_NAME_BYTES)?;
        if name == motion_root || joints.contains(&name) {
            return Err(CodecError::BadText {
                field: "joint name",
                value: name,
                reason: "duplicate",
            });
        }
        joints.push(name);
    }
    let flags = r.u8("flags")?;
    if flags > 1 {
        return Err(CodecError::Invalid {
            field: "flags",
            reason: format!("unknown flag bits {flags:#04x}"),
        });
    }
    let include_root_tilt = flags & 1 == 1;
    let up_axis = [r.f64("up axis")?, r.f64("up axis")?, r.f64("up axis")?];
    let up_norm = up_axis.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(0.5..=2.0).contains(&up_norm) {
        return Err(CodecError::Invalid {
            field: "up axis",
            reason: format!("length {up_norm} is not about 1"),
        });
    }
    let step_ratio = r.f64("step ratio")?;
    if !(MIN_STEP_RATIO..=MAX_STEP_RATIO).contains(&step_ratio) {
        return Err(CodecError::Invalid {
            field: "step ratio",
            reason: format!("{step_ratio} is outside [{MIN_STEP_RATIO}, {MAX_STEP_RATIO}]"),
        });
    }
    let default_alpha = r.f64("default alpha")?;
    if !(0.0..=10.0).contains(&default_alpha) {
        return Err(CodecError::Invalid {
            field: "default alpha",
            reason: format!("{default_alpha} is outside [0, 10]"),
        });
    }
    let preset = text(&mut r, "preset", MAX_NAME_BYTES)?;
    let n_clips = r.count("clip count", MAX_CLIPS)?;
    let mut clips = Vec::with_capacity(n_clips);
    for _ in 0..n_clips {
        let name = text(&mut r, "clip name", MAX_NAME_BYTES * 2)?;
        let role = text(&mut r, "clip role", MAX_LABEL_BYTES + 8)?;
        clips.push((name, role));
    }
    let dim = 3 * (joints.len() + usize::from(include_root_tilt));
    let n_refs = r.count("reference rotation count", dim / 3)?;
    let mut reference_rotations = Vec::with_capacity(n_refs);
    if n_refs > 0 {
        if n_refs != dim / 3 {
            return Err(CodecError::Invalid {
                field: "reference rotations",
                reason: format!("{n_refs} for {} pose slots", dim / 3),
            });
        }
        let values = get_qvec(&mut r, "reference rotations", 4 * n_refs)?;
        if values.len() != 4 * n_refs {
            return Err(shape("reference rotations", 4 * n_refs, values.len()));
        }
        for q in values.chunks_exact(4) {
            let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !(0.5..=2.0).contains(&norm) {
                return Err(CodecError::Invalid {
                    field: "reference rotations",
                    reason: format!("quaternion length {norm} is not about 1"),
                });
            }
            reference_rotations.push([q[0], q[1], q[2], q[3]]);
        }
    }
    let model = decode_model(&mut r, dim)?;
    r.finish()?;
    Ok(StyleFilter {
        format_version: FILTER_FORMAT_VERSION,
        attribute,
        motion_root,
        joints,
        include_root_tilt,
        up_axis,
        reference_rotations,
        model,
        step_ratio,
        default_alpha,
        provenance: Provenance {
            preset,
            clips,
            phase_steps_rad: Vec::new(),
            notes: Vec::new(),
        },
    })
}

fn text(r: &mut Reader, field: &'static str, max: usize) -> Result<String, CodecError> {
    let s = r.str(field, max)?;
    check_text(field, &s, max)?;
    Ok(s)
}

fn shape(field: &'static str, expected: usize, found: usize) -> CodecError {
    CodecError::Invalid {
        field,
        reason: format!("{found} values where {expected} belong"),
    }
}

struct PartHeader {
    inputs: Vec<usize>,
    outputs: Vec<usize>,
    widths: Widths,
    coupling: OutputCoupling,
}

fn read_dims(r: &mut Reader, field: &'static str, dim: usize) -> Result<Vec<usize>, CodecError> {
    let n = r.count(field, dim)?;
    let mut dims = Vec::with_capacity(n);
    for _ in 0..n {
        let d = r.count(field, dim.saturating_sub(1))?;
        if dims.contains(&d) {
            return Err(CodecError::Invalid {
                field,
                reason: format!("dim {d} listed twice"),
            });
        }
        dims.push(d);
    }
    Ok(dims)
}

fn decode_model(r: &mut Reader, dim: usize) -> Result<FilterModel, CodecError> {
    let stored_dim = r.count("model dim", MAX_DIM)?;
    if stored_dim != dim {
        return Err(CodecError::Invalid {
            field: "model dim",
            reason: format!("{stored_dim} does not match the {dim} of the joint layout"),
        });
    }
    let offset = get_qvec(r, "offset", dim)?;
    if offset.len() != dim {
        return Err(shape("offset", dim, offset.len()));
    }
    let n_parts = r.count("part count", MAX_PARTS)?;
    let mut headers = Vec::with_capacity(n_parts);
    for _ in 0..n_parts {
        let inputs = read_dims(r, "part input dims", dim)?;
        let outputs = read_dims(r, "part output dims", dim)?;
        if inputs.is_empty() {
            return Err(CodecError::Invalid {
                field: "part input dims",
                reason: "a part reads no dims".into(),
            });
        }
        let widths = match r.u8("kernel widths")? {
            0 => Widths::Ard,
            1 => Widths::Tied,
            other => {
                return Err(CodecError::Invalid {
                    field: "kernel widths",
                    reason: format!("unknown kind {other}"),
                })
            }
        };
        let coupling = match r.u8("output coupling")? {
            0 => OutputCoupling::Independent,
            1 => OutputCoupling::SharedHyperparameters,
            other => {
                return Err(CodecError::Invalid {
                    field: "output coupling",
                    reason: format!("unknown kind {other}"),
                })
            }
        };
        headers.push(PartHeader {
            inputs,
            outputs,
            widths,
            coupling,
        });
    }
    let rows = r.count("training rows", MAX_ROWS)?;
    let read: std::collections::BTreeSet<usize> = headers
        .iter()
        .flat_map(|h| h.inputs.iter().copied())
        .collect();
    let total_outputs: usize = headers.iter().map(|h| h.outputs.len()).sum();
    let mut parts = Vec::with_capacity(n_parts);
    if n_parts == 0 {
        // A model of the offset alone carries no training table.
        if rows != 0 {
            return Err(CodecError::Invalid {
                field: "training rows",
                reason: "a model without GP parts has no training rows".into(),
            });
        }
        return Ok(FilterModel { dim, offset, parts });
    }
    for h in &headers {
        let pairs = rows * rows.saturating_sub(1) / 2;
        if pairs.saturating_mul(h.inputs.len()) > MAX_PAIR_WORK {
            return Err(CodecError::TooLarge {
                field: "training rows × inputs",
                found: (pairs * h.inputs.len()) as u64,
                max: MAX_PAIR_WORK as u64,
            });
        }
    }
    let (pose_rows, pose) = get_qmat(r, "training poses", rows, read.len())?;
    let (delta_rows, deltas) = get_qmat(r, "training deltas", rows, total_outputs)?;
    if pose_rows != rows
        || delta_rows != rows
        || pose.len() != read.len()
        || deltas.len() != total_outputs
    {
        return Err(CodecError::Invalid {
            field: "training table",
            reason: format!(
                "{pose_rows}×{} poses and {delta_rows}×{} deltas for {rows} rows, {} inputs, {total_outputs} outputs",
                pose.len(),
                deltas.len(),
                read.len()
            ),
        });
    }
    let pose_of: BTreeMap<usize, &Vec<f64>> = read.iter().copied().zip(&pose).collect();
    let mut next_delta = 0;
    for h in headers {
        let nin = h.inputs.len();
        let x = DMatrix::from_fn(rows, nin, |i, c| pose_of[&h.inputs[c]][i]);
        let outs = h.outputs.len();
        let t = DMatrix::from_fn(rows, outs, |i, c| deltas[next_delta + c][i]);
        next_delta += outs;
        let sets = match h.coupling {
            OutputCoupling::Independent => outs,
            OutputCoupling::SharedHyperparameters => usize::from(outs > 0),
        };
        let packed_len = h.widths.packed_len(nin);
        let mut params = Vec::with_capacity(sets);
        for _ in 0..sets {
            let packed = get_qvec(r, "GP hyperparameters", packed_len)?;
            if packed.len() != packed_len {
                return Err(shape("GP hyperparameters", packed_len, packed.len()));
            }
            if let Some(v) = packed.iter().find(|v| v.abs() > MAX_LOG_PARAM) {
                return Err(CodecError::Invalid {
                    field: "GP hyperparameters",
                    reason: format!("log-parameter {v} is outside ±{MAX_LOG_PARAM}"),
                });
            }
            params.push(GpParams::from_packed(&packed, nin, h.widths).map_err(|e| {
                CodecError::Model {
                    reason: e.to_string(),
                }
            })?);
        }
        let gp = MultiGpModel::new(x, t, h.coupling, params, Prior::None).map_err(|e| {
            CodecError::Model {
                reason: e.to_string(),
            }
        })?;
        parts.push(ModelPart {
            input_dims: h.inputs,
            output_dims: h.outputs,
            gp,
        });
    }
    Ok(FilterModel { dim, offset, parts })
}
