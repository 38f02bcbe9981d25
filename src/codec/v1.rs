//! Share formats 1 and 2: a [`StyleFilter`] in a few kilobytes.
//!
//! Version 2 differs from 1 only in the model's blocks: the training table
//! as every DCT coefficient on an absolute grid ([`super::stepped`]) and
//! the hyperparameters as four blocks by kind (biases, noises, inweights,
//! fpars) instead of one block per GP. Version 1 is still written for the
//! exact and the truncated forms, and read forever.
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
//! A hyperparameter prior (the learner's noise floor) only shaped training
//! and is not sent: the decoded GPs carry `Prior::None` and predict the
//! same.

use super::compact::{get_qmat, get_qvec, put_qmat, put_qvec};
use super::error::{check_text, CodecError};
use super::limits::*;
use super::stepped::{get_stepped, put_stepped};
use super::wire::{Reader, Writer};
use super::CompactOptions;
use crate::filter::carry::{CarryModel, ContentAnchor};
use crate::filter::{
    ContactMode, FilterModel, ModelPart, PartStrengths, Provenance, Shaping, Strengths,
    StyleFilter, FILTER_FORMAT_VERSION,
};
use crate::gp::{GpParams, MultiGpModel, OutputCoupling, Prior, Widths};
use crate::motion::math::Libm;
use nalgebra::DMatrix;
use std::collections::BTreeMap;

/// Writes the body of `filter`: version 2 when `options.steps` asks for
/// the stepped table, else version 1. Returns (version, body).
pub fn encode(filter: &StyleFilter, options: &CompactOptions) -> Result<(u8, Vec<u8>), CodecError> {
    let mut w = Writer::default();
    w.str(&filter.attribute);
    w.str(&filter.motion_root);
    w.usize(filter.joints.len());
    for j in &filter.joints {
        w.str(j);
    }
    // Bit 1: a carry block follows the model (the `carry` preset's
    // posture and gains). Filters without one keep their old bytes, and
    // readers older than it refuse the bit rather than drop the block.
    let carry = filter.model.carry.as_ref();
    // Bit 2: a shaping block ends the body (the filter's stored posture,
    // dynamics and body-part strengths, issue 19); links without them keep
    // their bytes, and readers older than it refuse the bit.
    let shaping = filter.default_shaping();
    let shaped = filter.default_strengths.is_some() || filter.default_parts.is_some();
    w.u8(u8::from(filter.include_root_tilt)
        | (u8::from(carry.is_some()) << 1)
        | (u8::from(shaped) << 2));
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
    if let Some(carry) = carry {
        encode_carry(&mut w, carry, filter.model.dim, options)?;
    }
    if shaped {
        // Six numbers, exact: a user's slider settings come back as set.
        let (s, p) = (shaping.strengths, shaping.parts);
        for v in [
            s.posture,
            s.dynamics,
            p.legs,
            p.spine_head,
            p.left_arm,
            p.right_arm,
        ] {
            w.f64(v);
        }
    }
    Ok((if options.steps.is_some() { 2 } else { 1 }, w.bytes))
}

/// The carry block: per slot the posture change `log Δ` (3 values), per
/// slot `ln g`, then the content GP (width, and per content its
/// signature and weights).
fn encode_carry(
    w: &mut Writer,
    carry: &CarryModel,
    dim: usize,
    options: &CompactOptions,
) -> Result<(), CodecError> {
    if 3 * carry.slots() != dim || carry.gain.len() != carry.slots() {
        return Err(CodecError::Unsupported {
            reason: format!(
                "a carry model of {} slots and {} gains for {dim} dims",
                carry.slots(),
                carry.gain.len()
            ),
        });
    }
    // A few hundred numbers at most: 16 bits (or exact) whatever the
    // form, since the GP-free carry filter's link is small anyway.
    let bits = if options.rotation_bits == super::compact::EXACT {
        super::compact::EXACT
    } else {
        16
    };
    let posture: Vec<f64> = carry.posture.iter().flatten().copied().collect();
    put_qvec(w, &posture, bits);
    let log_gain: Vec<f64> = carry.gain.iter().map(|g| g.ln_libm()).collect();
    put_qvec(w, &log_gain, bits);
    // The content GP: its width, then per content the signature (a mean
    // pose, at the rotation bits) and the weights (offset bits).
    w.usize(carry.contents.len());
    if !carry.contents.is_empty() {
        w.f64(carry.length_scale);
    }
    for a in &carry.contents {
        if a.signature.len() != dim || a.weights.len() != carry.slots() {
            return Err(CodecError::Unsupported {
                reason: "a carry content of the wrong size".into(),
            });
        }
        put_qvec(w, &a.signature, bits);
        let weights: Vec<f64> = a.weights.iter().flatten().copied().collect();
        put_qvec(w, &weights, bits);
    }
    Ok(())
}

/// Largest |ln g| a link may carry: a tenfold amplitude change.
const MAX_LOG_GAIN: f64 = std::f64::consts::LN_10;

/// The shaping block: posture, dynamics, then the legs, spine and head,
/// left arm and right arm strengths, each checked as an apply checks them.
fn decode_shaping(r: &mut Reader) -> Result<Shaping, CodecError> {
    let mut v = [0.0; 6];
    for x in &mut v {
        *x = r.f64("shaping")?;
    }
    let shaping = Shaping {
        strengths: Strengths {
            posture: v[0],
            dynamics: v[1],
        },
        parts: PartStrengths {
            legs: v[2],
            spine_head: v[3],
            left_arm: v[4],
            right_arm: v[5],
        },
        contacts: ContactMode::Off,
    };
    shaping.check().map_err(|e| CodecError::Invalid {
        field: "shaping",
        reason: e.to_string(),
    })?;
    Ok(shaping)
}

fn decode_carry(r: &mut Reader, dim: usize) -> Result<CarryModel, CodecError> {
    let slots = dim / 3;
    let posture = get_qvec(r, "carry posture", dim)?;
    if posture.len() != dim {
        return Err(shape("carry posture", dim, posture.len()));
    }
    if let Some(v) = posture
        .iter()
        .find(|v| !(v.is_finite() && v.abs() <= std::f64::consts::PI + 1e-6))
    {
        return Err(CodecError::Invalid {
            field: "carry posture",
            reason: format!("{v} rad is not a rotation vector component"),
        });
    }
    let log_gain = get_qvec(r, "carry gains", slots)?;
    if log_gain.len() != slots {
        return Err(shape("carry gains", slots, log_gain.len()));
    }
    if let Some(v) = log_gain
        .iter()
        .find(|v| !(v.is_finite() && v.abs() <= MAX_LOG_GAIN + 1e-9))
    {
        return Err(CodecError::Invalid {
            field: "carry gains",
            reason: format!("ln gain {v} is outside ±ln 10"),
        });
    }
    let n = r.count("carry contents", MAX_CLIPS)?;
    let length_scale = if n > 0 {
        r.f64("carry length scale")?
    } else {
        0.0
    };
    if n > 0 && !(length_scale.is_finite() && length_scale > 0.0 && length_scale < 1e3) {
        return Err(CodecError::Invalid {
            field: "carry length scale",
            reason: format!("{length_scale} is not a width"),
        });
    }
    let mut contents = Vec::with_capacity(n);
    for _ in 0..n {
        let signature = get_qvec(r, "carry content signature", dim)?;
        if signature.len() != dim {
            return Err(shape("carry content signature", dim, signature.len()));
        }
        let weights = get_qvec(r, "carry content weights", dim)?;
        if weights.len() != dim {
            return Err(shape("carry content weights", dim, weights.len()));
        }
        if let Some(v) = signature
            .iter()
            .chain(&weights)
            .find(|v| !(v.is_finite() && v.abs() <= 4.0 * std::f64::consts::PI))
        {
            return Err(CodecError::Invalid {
                field: "carry content",
                reason: format!("{v} rad is out of range"),
            });
        }
        contents.push(ContentAnchor {
            signature,
            weights: weights
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
        });
    }
    Ok(CarryModel {
        posture: posture
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
        gain: log_gain.iter().map(|l| l.exp_libm()).collect(),
        contents,
        length_scale,
    })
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
    if let Some(steps) = options.steps {
        if rows > 0 {
            put_stepped(w, &pose, rows, steps.pose_step_rad);
            let deltas = if steps.correct_targets {
                corrected_targets(model, &pose, rows, steps.pose_step_rad)?
            } else {
                deltas
            };
            put_stepped(w, &deltas, rows, steps.delta_step_rad);
        }
        let kinds = params_by_kind(model);
        for values in kinds {
            put_qvec(w, &values, options.param_bits);
        }
        return Ok(());
    }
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
            put_qvec(w, &floored_log_params(params.packed()), options.param_bits);
        }
    }
    Ok(())
}

/// Version 2's hyperparameters, one block per kind so each block's grid
/// spans like values: every GP's bias, every noise, every inweight, every
/// fpar (in part order, then parameter-set order).
fn params_by_kind(model: &FilterModel) -> [Vec<f64>; 4] {
    let mut kinds: [Vec<f64>; 4] = Default::default();
    for part in &model.parts {
        for params in part.gp.params() {
            let p = floored_log_params(params.packed());
            let last = p.len() - 1;
            kinds[0].push(p[0]);
            kinds[1].push(p[1]);
            kinds[2].extend_from_slice(&p[2..last]);
            kinds[3].push(p[last]);
        }
    }
    kinds
}

/// The delta columns to send so that the decoded GPs, which train on the
/// decoded (moved) poses `x̃`, see the original function's values there:
/// `t + f(x̃) − f(x)` per part. The original targets `t` keep the noise
/// the GP smoothed away; the correction moves them with the inputs.
fn corrected_targets(
    model: &FilterModel,
    pose: &[Vec<f64>],
    rows: usize,
    pose_step_rad: f64,
) -> Result<Vec<Vec<f64>>, CodecError> {
    let moved = super::stepped::round_trip(pose, rows, f64::from(pose_step_rad as f32));
    let read: Vec<usize> = model
        .parts
        .iter()
        .flat_map(|p| p.input_dims.iter().copied())
        .collect::<std::collections::BTreeSet<usize>>()
        .into_iter()
        .collect();
    let column_of: BTreeMap<usize, usize> = read.iter().enumerate().map(|(i, &d)| (d, i)).collect();
    let model_err = |e: crate::gp::GpError| CodecError::Model {
        reason: e.to_string(),
    };
    let mut out = Vec::new();
    for part in &model.parts {
        let gp = &part.gp;
        let x_moved = DMatrix::from_fn(rows, part.input_dims.len(), |i, c| {
            moved[column_of[&part.input_dims[c]]][i]
        });
        let predictor = gp.predictor().map_err(model_err)?;
        let (at_moved, _) = predictor.predict(&x_moved).map_err(model_err)?;
        let (at_original, _) = predictor.predict(gp.x_train()).map_err(model_err)?;
        for c in 0..gp.outputs() {
            out.push(
                (0..rows)
                    .map(|i| gp.t_train()[(i, c)] + at_moved[(i, c)] - at_original[(i, c)])
                    .collect(),
            );
        }
    }
    Ok(out)
}

/// Log-parameters below `−MAX_LOG_PARAM` written as `−MAX_LOG_PARAM`, the
/// decoder's bound. A GP trained under a noise floor can drive the signal
/// of an output it explains as noise towards `exp(−∞)` (measured: −120 on
/// a walk filter); at `e^−100` such a term is already 40 orders of
/// magnitude under the noise, so the output does not change.
pub(super) fn floored_log_params(packed: &[f64]) -> Vec<f64> {
    packed.iter().map(|&v| v.max(-MAX_LOG_PARAM)).collect()
}

fn write_dims(w: &mut Writer, dims: &[usize]) {
    w.usize(dims.len());
    for &d in dims {
        w.usize(d);
    }
}

/// Reads a version-1 or version-2 body (they differ in the model's table
/// and hyperparameter blocks only).
pub fn decode(version: u8, body: &[u8]) -> Result<StyleFilter, CodecError> {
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
    if flags > 7 {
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
    let mut model = decode_model(&mut r, dim, version)?;
    if flags & 2 == 2 {
        model.carry = Some(decode_carry(&mut r, dim)?);
    }
    let shaping = if flags & 4 == 4 {
        Some(decode_shaping(&mut r)?)
    } else {
        None
    };
    r.finish()?;
    let mut filter = StyleFilter {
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
        default_strengths: None,
        default_parts: None,
        provenance: Provenance {
            preset,
            clips,
            phase_steps_rad: Vec::new(),
            notes: Vec::new(),
        },
    };
    if let Some(shaping) = shaping {
        filter.set_default_shaping(&shaping);
    }
    Ok(filter)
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

/// Hyperparameter sets of a part: one per output, or one shared.
fn param_sets(h: &PartHeader) -> usize {
    match h.coupling {
        OutputCoupling::Independent => h.outputs.len(),
        OutputCoupling::SharedHyperparameters => usize::from(!h.outputs.is_empty()),
    }
}

fn decode_model(r: &mut Reader, dim: usize, version: u8) -> Result<FilterModel, CodecError> {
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
        // Version 2 writes its four hyperparameter blocks even when they
        // are empty (a link that ended here never decoded: it had bytes
        // left over).
        if version >= 2 {
            for field in ["GP biases", "GP noises", "GP inweights", "GP fpars"] {
                let values = get_qvec(r, field, 0)?;
                if !values.is_empty() {
                    return Err(shape(field, 0, values.len()));
                }
            }
        }
        return Ok(FilterModel {
            dim,
            offset,
            parts,
            carry: None,
        });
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
    let ((pose_rows, pose), (delta_rows, deltas)) = if version >= 2 {
        (
            get_stepped(r, "training poses", rows, read.len())?,
            get_stepped(r, "training deltas", rows, total_outputs)?,
        )
    } else {
        (
            get_qmat(r, "training poses", rows, read.len())?,
            get_qmat(r, "training deltas", rows, total_outputs)?,
        )
    };
    // Version 2: the hyperparameters by kind (see `params_by_kind`).
    let mut kinds = if version >= 2 {
        let sets: usize = headers.iter().map(param_sets).sum();
        let inweights: usize = headers
            .iter()
            .map(|h| param_sets(h) * (h.widths.packed_len(h.inputs.len()) - 3))
            .sum();
        let mut kinds = Vec::with_capacity(4);
        for (field, n) in [
            ("GP biases", sets),
            ("GP noises", sets),
            ("GP inweights", inweights),
            ("GP fpars", sets),
        ] {
            let values = get_qvec(r, field, n)?;
            if values.len() != n {
                return Err(shape(field, n, values.len()));
            }
            kinds.push(values.into_iter());
        }
        Some(kinds)
    } else {
        None
    };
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
        let sets = param_sets(&h);
        let packed_len = h.widths.packed_len(nin);
        let mut params = Vec::with_capacity(sets);
        for _ in 0..sets {
            let packed = match kinds.as_mut() {
                // Lengths were checked above, so every `next` has a value.
                Some(k) => {
                    let mut p = Vec::with_capacity(packed_len);
                    p.extend(k[0].next());
                    p.extend(k[1].next());
                    p.extend(k[2].by_ref().take(packed_len - 3));
                    p.extend(k[3].next());
                    p
                }
                None => get_qvec(r, "GP hyperparameters", packed_len)?,
            };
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
    Ok(FilterModel {
        dim,
        offset,
        parts,
        carry: None,
    })
}
