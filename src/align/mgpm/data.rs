//! Training data for the MGPM: checked, centred, optionally subsampled
//! pose rows with their motion and frame of origin; and the serde form of
//! matrices used by the results.

use super::MgpmError;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Training frames: centred poses and where each row came from. Rows keep
/// their original frame index, so subsampling leaves Δθ per original frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MgpmData {
    /// N × D, centred by `mean`.
    #[serde(with = "matrix_rows")]
    pub y: DMatrix<f64>,
    /// Mean pose over every frame of every motion (before subsampling).
    pub mean: Vec<f64>,
    pub motion_of_row: Vec<usize>,
    pub frame_of_row: Vec<usize>,
    /// T_m of each motion before subsampling.
    pub frames_per_motion: Vec<usize>,
    /// Group label per motion; the lowest label is the neutral group B.
    pub groups: Vec<usize>,
    /// The largest of `strides`.
    pub stride: usize,
    /// Every how many frames each motion was sampled (empty in data
    /// stored before per-motion strides: then `stride` for all).
    #[serde(default)]
    pub strides: Vec<usize>,
}

impl MgpmData {
    /// Checks shapes and values, centres over all frames, keeps every
    /// `stride`-th frame of each motion (frames 0, s, 2s, ...).
    pub fn new(
        motions: &[DMatrix<f64>],
        groups: &[usize],
        stride: usize,
    ) -> Result<MgpmData, MgpmError> {
        MgpmData::with_strides(motions, groups, &vec![stride; motions.len()])
    }

    /// [`MgpmData::new`] with a stride per motion, so a short clip can keep
    /// every frame while long ones are thinned.
    pub fn with_strides(
        motions: &[DMatrix<f64>],
        groups: &[usize],
        strides: &[usize],
    ) -> Result<MgpmData, MgpmError> {
        let whole: Vec<(usize, usize)> = motions.iter().map(|m| (0, m.nrows())).collect();
        MgpmData::with_spans(motions, groups, strides, &whole)
    }

    /// [`MgpmData::with_strides`] keeping only frames `start..end` of each
    /// motion (its steady part, `steady.rs`), every stride-th from
    /// `start`. Rows keep their frame index in the whole clip, and the
    /// mean is still over every frame.
    pub fn with_spans(
        motions: &[DMatrix<f64>],
        groups: &[usize],
        strides: &[usize],
        spans: &[(usize, usize)],
    ) -> Result<MgpmData, MgpmError> {
        validate_motions(motions, groups)?;
        if spans.len() != motions.len()
            || spans
                .iter()
                .zip(motions)
                .any(|(&(start, end), m)| start >= end || end > m.nrows())
        {
            return Err(MgpmError::Shape(format!(
                "spans {spans:?} do not fit {} motions",
                motions.len()
            )));
        }
        if strides.len() != motions.len() {
            return Err(MgpmError::Shape(format!(
                "{} strides for {} motions",
                strides.len(),
                motions.len()
            )));
        }
        if strides.contains(&0) {
            return Err(MgpmError::Option {
                name: "stride",
                reason: "must be at least 1".into(),
            });
        }
        let dims = motions[0].ncols();
        let total: usize = motions.iter().map(|m| m.nrows()).sum();
        let mut mean = vec![0.0; dims];
        for motion in motions {
            for (d, mean_d) in mean.iter_mut().enumerate() {
                *mean_d += motion.column(d).sum();
            }
        }
        for mean_d in &mut mean {
            *mean_d /= total as f64;
        }
        let mut motion_of_row = Vec::new();
        let mut frame_of_row = Vec::new();
        for (m, &(start, end)) in spans.iter().enumerate() {
            for t in (start..end).step_by(strides[m]) {
                motion_of_row.push(m);
                frame_of_row.push(t);
            }
        }
        let y = DMatrix::from_fn(motion_of_row.len(), dims, |n, d| {
            motions[motion_of_row[n]][(frame_of_row[n], d)] - mean[d]
        });
        Ok(MgpmData {
            y,
            mean,
            motion_of_row,
            frame_of_row,
            frames_per_motion: motions.iter().map(|m| m.nrows()).collect(),
            groups: groups.to_vec(),
            stride: strides.iter().copied().max().unwrap_or(1),
            strides: strides.to_vec(),
        })
    }

    pub fn rows(&self) -> usize {
        self.y.nrows()
    }
    pub fn dims(&self) -> usize {
        self.y.ncols()
    }
    pub fn motions(&self) -> usize {
        self.frames_per_motion.len()
    }
    /// The motion whose θ0 is held at 0: the first one of the lowest group.
    pub fn gauge_motion(&self) -> usize {
        let lowest = self.groups.iter().copied().min().unwrap_or(0);
        self.groups.iter().position(|&g| g == lowest).unwrap_or(0)
    }
}

/// Shared input checks: at least one motion, equal widths, a label each,
/// at least two frames each, finite values.
pub(crate) fn validate_motions(
    motions: &[DMatrix<f64>],
    groups: &[usize],
) -> Result<(), MgpmError> {
    if motions.is_empty() {
        return Err(MgpmError::Shape("no motion given".into()));
    }
    if groups.len() != motions.len() {
        return Err(MgpmError::Shape(format!(
            "{} group labels for {} motions",
            groups.len(),
            motions.len()
        )));
    }
    let dims = motions[0].ncols();
    if dims == 0 {
        return Err(MgpmError::Shape("motions have no column".into()));
    }
    for (m, motion) in motions.iter().enumerate() {
        if motion.ncols() != dims {
            return Err(MgpmError::Shape(format!(
                "motion {m} has {} columns, motion 0 has {dims}",
                motion.ncols()
            )));
        }
        if motion.nrows() < 2 {
            return Err(MgpmError::TooFewFrames {
                motion: m,
                frames: motion.nrows(),
                needed: 2,
            });
        }
        for frame in 0..motion.nrows() {
            for column in 0..dims {
                if !motion[(frame, column)].is_finite() {
                    return Err(MgpmError::NotFinite {
                        motion: m,
                        frame,
                        column,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Serialises a matrix as a list of rows, so results stay plain JSON
/// without nalgebra's serde feature.
pub(crate) mod matrix_rows {
    use nalgebra::DMatrix;
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
        let rows: Vec<Vec<f64>> = m
            .row_iter()
            .map(|row| row.iter().copied().collect())
            .collect();
        rows.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<DMatrix<f64>, D::Error> {
        let rows: Vec<Vec<f64>> = Vec::deserialize(d)?;
        let cols = rows.first().map_or(0, |r| r.len());
        if rows.iter().any(|r| r.len() != cols) {
            return Err(D::Error::custom("matrix rows differ in length"));
        }
        Ok(DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn spans_keep_whole_clip_frame_indices_and_bad_spans_are_shape_errors() {
        let motions: Vec<DMatrix<f64>> = [20usize, 12]
            .iter()
            .map(|&frames| DMatrix::from_fn(frames, 2, |t, d| (t + d) as f64))
            .collect();
        let data = MgpmData::with_spans(&motions, &[0, 1], &[3, 1], &[(5, 20), (0, 12)]).unwrap();
        let first: Vec<usize> = data
            .motion_of_row
            .iter()
            .zip(&data.frame_of_row)
            .filter(|(&m, _)| m == 0)
            .map(|(_, &t)| t)
            .collect();
        assert_eq!(first, vec![5, 8, 11, 14, 17]);
        assert_eq!(data.rows(), 5 + 12);
        for bad in [[(5, 21), (0, 12)], [(4, 4), (0, 12)]] {
            let err = MgpmData::with_spans(&motions, &[0, 1], &[1, 1], &bad).unwrap_err();
            assert_eq!(err.code(), "mgpm.shape");
        }
    }

    fn toy_data(stride: usize) -> MgpmData {
        let motions: Vec<DMatrix<f64>> = [17usize, 15, 19]
            .iter()
            .map(|&frames| {
                DMatrix::from_fn(frames, 4, |t, d| {
                    (2.0 * PI * t as f64 / frames as f64 + d as f64).sin()
                })
            })
            .collect();
        MgpmData::new(&motions, &[0, 0, 1], stride).unwrap()
    }

    #[test]
    fn data_rejects_mismatched_shapes_and_non_finite_values() {
        let a = DMatrix::from_element(5, 3, 0.1);
        let b = DMatrix::from_element(5, 2, 0.1);
        let err = MgpmData::new(&[a.clone(), b], &[0, 1], 1).unwrap_err();
        assert_eq!(err.code(), "mgpm.shape");
        assert_eq!(
            MgpmData::new(std::slice::from_ref(&a), &[0, 1], 1)
                .unwrap_err()
                .code(),
            "mgpm.shape"
        );
        let mut c = a.clone();
        c[(2, 1)] = f64::NAN;
        let err = MgpmData::new(&[a.clone(), c], &[0, 1], 1).unwrap_err();
        assert_eq!(
            err,
            MgpmError::NotFinite {
                motion: 1,
                frame: 2,
                column: 1
            }
        );
        let short = DMatrix::from_element(1, 3, 0.1);
        assert_eq!(
            MgpmData::new(&[short], &[0], 1).unwrap_err().code(),
            "mgpm.too_few_frames"
        );
    }

    #[test]
    fn subsampling_keeps_original_frame_indices() {
        let data = toy_data(4);
        assert_eq!(data.frames_per_motion, vec![17, 15, 19]);
        let first: Vec<usize> = (0..data.rows())
            .filter(|&n| data.motion_of_row[n] == 0)
            .map(|n| data.frame_of_row[n])
            .collect();
        assert_eq!(first, vec![0, 4, 8, 12, 16]);
        let motions = [17usize, 15].map(|frames| DMatrix::from_element(frames, 2, 0.5));
        let mixed = MgpmData::with_strides(&motions, &[0, 1], &[5, 1]).unwrap();
        let frames_of = |m: usize| -> Vec<usize> {
            (0..mixed.rows())
                .filter(|&n| mixed.motion_of_row[n] == m)
                .map(|n| mixed.frame_of_row[n])
                .collect()
        };
        assert_eq!(frames_of(0), vec![0, 5, 10, 15]);
        assert_eq!(frames_of(1), (0..15).collect::<Vec<_>>());
        assert_eq!((mixed.stride, mixed.strides.clone()), (5, vec![5, 1]));
        let err = MgpmData::with_strides(&motions, &[0, 1], &[1]).unwrap_err();
        assert_eq!(err.code(), "mgpm.shape");
    }
}
