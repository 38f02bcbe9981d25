//! The regression part of a filter: `f_A(q) = offset + Σ_parts GP_part(q)`.
//!
//! The paper's filter is one part reading and writing every dimension with
//! a zero offset. Other presets split the body into parts (each part's GP
//! reads only its own joints, which carries better to unseen contents) and
//! learn a constant offset (the mean pose difference) with GPs on the rest.

use super::carry::CarryModel;
use crate::gp::multi::MultiGpPredictor;
use crate::gp::{BatchMeans, GpError, MultiGpModel};
use serde::{Deserialize, Serialize};

/// One GP block: reads `input_dims` of the pose, writes `output_dims` of
/// the delta (in the GP's output-column order).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ModelPart {
    pub input_dims: Vec<usize>,
    pub output_dims: Vec<usize>,
    pub gp: MultiGpModel,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FilterModel {
    /// Pose dimensions.
    pub dim: usize,
    /// Added to every prediction (zeros for the paper preset).
    pub offset: Vec<f64>,
    pub parts: Vec<ModelPart>,
    /// The transferable posture and amplitude change (the `carry` preset,
    /// `carry`): absent from filters of the other presets and from files
    /// written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub carry: Option<CarryModel>,
}

impl FilterModel {
    /// Factors every GP once; predictions then cost `O(N·D)` per frame.
    pub fn predictor(&self) -> Result<ModelPredictor, GpError> {
        if let Some(c) = &self.carry {
            if 3 * c.slots() != self.dim || c.gain.len() != c.slots() {
                return Err(GpError::Shape {
                    what: "carry model slots (3 dims each, one gain each)",
                    expected: self.dim,
                    found: 3 * c.slots(),
                });
            }
        }
        let parts = self
            .parts
            .iter()
            .map(|p| {
                let gp = p.gp.predictor()?;
                let batch = BatchMeans::from_multi(&gp)?;
                Ok(PartPredictor {
                    inputs: p.input_dims.clone(),
                    outputs: p.output_dims.clone(),
                    gp,
                    batch,
                })
            })
            .collect::<Result<Vec<_>, GpError>>()?;
        Ok(ModelPredictor {
            dim: self.dim,
            offset: self.offset.clone(),
            parts,
            carry: self.carry.clone(),
        })
    }
}

/// A [`FilterModel`] ready to predict.
#[derive(Clone, Debug)]
pub struct ModelPredictor {
    dim: usize,
    offset: Vec<f64>,
    parts: Vec<PartPredictor>,
    carry: Option<CarryModel>,
}

#[derive(Clone, Debug)]
struct PartPredictor {
    inputs: Vec<usize>,
    outputs: Vec<usize>,
    gp: MultiGpPredictor,
    /// The same GPs laid out for many frames at once.
    batch: BatchMeans,
}

impl ModelPredictor {
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// `out = f_A(q)`; `q` and `out` have `dim` values. A carry model
    /// sees the one pose as a clip of its own (its mean: the pose).
    pub fn delta_into(&self, q: &[f64], out: &mut [f64]) -> Result<(), GpError> {
        out.copy_from_slice(&self.offset);
        if let Some(carry) = &self.carry {
            carry.add_deltas(q, out);
        }
        let mut x = Vec::new();
        let mut y = Vec::new();
        for part in &self.parts {
            x.clear();
            x.extend(part.inputs.iter().map(|&i| q[i]));
            y.resize(part.outputs.len(), 0.0);
            part.gp.mean_into(&x, &mut y)?;
            for (&o, v) in part.outputs.iter().zip(&y) {
                out[o] += v;
            }
        }
        Ok(())
    }

    /// [`ModelPredictor::delta_into`] for every row of `q` (`rows × dim`,
    /// row-major) into `out` (same shape), each part's GPs batched as
    /// matrix products ([`BatchMeans`]); equal to the per-row form to
    /// rounding.
    pub fn deltas_into(&self, q: &[f64], out: &mut [f64]) -> Result<(), GpError> {
        let dim = self.dim;
        if dim == 0 {
            return Ok(());
        }
        let rows = q.len() / dim;
        if q.len() != rows * dim || out.len() != q.len() {
            return Err(GpError::Shape {
                what: "filter model rows (rows × dim, in and out alike)",
                expected: q.len(),
                found: out.len(),
            });
        }
        for row in out.chunks_exact_mut(dim) {
            row.copy_from_slice(&self.offset);
        }
        // The carry model reads the whole clip (its own mean pose).
        if let Some(carry) = &self.carry {
            carry.add_deltas(q, out);
        }
        let mut x = Vec::new();
        let mut y = Vec::new();
        for part in &self.parts {
            let (nin, nout) = (part.inputs.len(), part.outputs.len());
            x.clear();
            for row in q.chunks_exact(dim) {
                x.extend(part.inputs.iter().map(|&i| row[i]));
            }
            y.clear();
            y.resize(rows * nout, 0.0);
            part.batch.means(&x[..rows * nin], rows, &mut y)?;
            for (row, ys) in out.chunks_exact_mut(dim).zip(y.chunks_exact(nout.max(1))) {
                for (&o, v) in part.outputs.iter().zip(ys) {
                    row[o] += v;
                }
            }
        }
        Ok(())
    }
}
