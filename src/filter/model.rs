//! The regression part of a filter: `f_A(q) = offset + Σ_parts GP_part(q)`.
//!
//! The paper's filter is one part reading and writing every dimension with
//! a zero offset. Other presets split the body into parts (each part's GP
//! reads only its own joints, which carries better to unseen contents) and
//! learn a constant offset (the mean pose difference) with GPs on the rest.

use crate::gp::multi::MultiGpPredictor;
use crate::gp::{GpError, MultiGpModel};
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
}

impl FilterModel {
    /// Factors every GP once; predictions then cost `O(N·D)` per frame.
    pub fn predictor(&self) -> Result<ModelPredictor, GpError> {
        let parts = self
            .parts
            .iter()
            .map(|p| {
                Ok((
                    p.input_dims.clone(),
                    p.output_dims.clone(),
                    p.gp.predictor()?,
                ))
            })
            .collect::<Result<Vec<_>, GpError>>()?;
        Ok(ModelPredictor {
            dim: self.dim,
            offset: self.offset.clone(),
            parts,
        })
    }
}

/// A [`FilterModel`] ready to predict.
#[derive(Clone, Debug)]
pub struct ModelPredictor {
    dim: usize,
    offset: Vec<f64>,
    parts: Vec<(Vec<usize>, Vec<usize>, MultiGpPredictor)>,
}

impl ModelPredictor {
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// `out = f_A(q)`; `q` and `out` have `dim` values.
    pub fn delta_into(&self, q: &[f64], out: &mut [f64]) -> Result<(), GpError> {
        out.copy_from_slice(&self.offset);
        let mut x = Vec::new();
        let mut y = Vec::new();
        for (inputs, outputs, gp) in &self.parts {
            x.clear();
            x.extend(inputs.iter().map(|&i| q[i]));
            y.resize(outputs.len(), 0.0);
            gp.mean_into(&x, &mut y)?;
            for (&o, v) in outputs.iter().zip(&y) {
                out[o] += v;
            }
        }
        Ok(())
    }
}
