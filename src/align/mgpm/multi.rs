//! Mean motions for several attributes against one neutral set, with the
//! phase matcher chosen by the caller, as one stepper.
//!
//! - `Mgpm`: one MGPM over every motion of every group (styles start at
//!   e0 for B and e0 + e_k for attribute k), then [`synthesize`] per pair.
//! - `MgpmTwoStage`: the seed paper's footnote 1. Stage 1 fits one MGPM
//!   per group and synthesises that group's mean motion (one cycle at the
//!   group's mean Δθ); stage 2 fits one MGPM to the mean motions, one per
//!   group, and synthesises each (B, A_k) pair on B's phase sequence. The
//!   step-size ratio keeps the paper's definition (eqs. 6-8): the mean Δθ
//!   of the original motions of each group, from stage 1.
//! - `Dtw`: [`dtw_mean_motions`] per pair; no GP, no stepping needed.

use super::data::validate_motions;
use super::fit::{distinct_labels, FitProgress, MgpmFitter};
use super::options::MgpmOptions;
use super::synth::{
    mean_dtheta_rad, mean_style, predict_poses, shared_phase_sequence, synthesize, MeanMotions,
};
use super::MgpmError;
use crate::align::mgpm::dtw_means::dtw_mean_motions;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PhaseMatcher {
    Mgpm,
    MgpmTwoStage,
    Dtw,
}

/// The mean motions of one attribute group against the neutral group.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AttributeMeans {
    pub attribute: usize,
    pub means: MeanMotions,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MatchPhase {
    /// The single MGPM over all motions.
    Joint,
    /// Two-stage, stage 1: the MGPM of one group.
    GroupMean {
        group: usize,
    },
    /// Two-stage, stage 2: the MGPM over the groups' mean motions.
    Combined,
    Done,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatchProgress {
    pub phase: MatchPhase,
    /// The running fit's progress (None once done).
    pub fit: Option<FitProgress>,
}

#[derive(Clone, Debug)]
enum State {
    Joint(Box<MgpmFitter>),
    GroupMeans {
        index: usize,
        fitter: Box<MgpmFitter>,
        /// Per finished group: its mean motion and mean Δθ.
        means: Vec<(DMatrix<f64>, f64)>,
    },
    Combined {
        fitter: Box<MgpmFitter>,
        dthetas: Vec<f64>,
    },
    Done(Vec<AttributeMeans>),
}

/// Mean motions of every attribute group against `neutral`, as a stepper.
#[derive(Clone, Debug)]
pub struct MeanMotionFitter {
    motions: Vec<DMatrix<f64>>,
    groups: Vec<usize>,
    neutral: usize,
    /// Neutral first, then the attribute labels ascending.
    order: Vec<usize>,
    options: MgpmOptions,
    state: State,
}

impl MeanMotionFitter {
    pub fn new(
        motions: Vec<DMatrix<f64>>,
        groups: Vec<usize>,
        neutral: usize,
        matcher: PhaseMatcher,
        options: MgpmOptions,
    ) -> Result<MeanMotionFitter, MgpmError> {
        validate_motions(&motions, &groups)?;
        options.check(motions.len())?;
        if !groups.contains(&neutral) {
            return Err(MgpmError::EmptyGroup(neutral));
        }
        let mut order = vec![neutral];
        order.extend(
            distinct_labels(&groups)
                .into_iter()
                .filter(|&g| g != neutral),
        );
        if order.len() < 2 {
            return Err(MgpmError::Shape(
                "no attribute group besides the neutral one".into(),
            ));
        }
        // Relabel so the neutral group is the lowest label, which is the
        // one the MGPM gauge and style initialisation treat as B.
        let rank = |g: usize| order.iter().position(|&o| o == g).unwrap_or(0);
        let state = match matcher {
            PhaseMatcher::Mgpm => {
                let ranked: Vec<usize> = groups.iter().map(|&g| rank(g)).collect();
                State::Joint(Box::new(MgpmFitter::new(
                    &motions,
                    &ranked,
                    options.clone(),
                )?))
            }
            PhaseMatcher::MgpmTwoStage => State::GroupMeans {
                index: 0,
                fitter: Box::new(group_fitter(&motions, &groups, order[0], &options)?),
                means: Vec::new(),
            },
            PhaseMatcher::Dtw => {
                let lengths = options.cycle_lengths_frames.as_deref();
                let results = order[1..]
                    .iter()
                    .map(|&attribute| {
                        Ok(AttributeMeans {
                            attribute,
                            means: dtw_mean_motions(
                                &motions, &groups, neutral, attribute, lengths,
                            )?,
                        })
                    })
                    .collect::<Result<_, MgpmError>>()?;
                State::Done(results)
            }
        };
        Ok(MeanMotionFitter {
            motions,
            groups,
            neutral,
            order,
            options,
            state,
        })
    }

    pub fn is_done(&self) -> bool {
        matches!(self.state, State::Done(_))
    }

    /// The results once done.
    pub fn results(&self) -> Option<&[AttributeMeans]> {
        match &self.state {
            State::Done(results) => Some(results),
            _ => None,
        }
    }

    /// Runs up to `budget` SCG cycles of the current fit, moving on to the
    /// next fit (or the results) when it finishes.
    pub fn step(&mut self, budget: usize) -> Result<MatchProgress, MgpmError> {
        let next = match &mut self.state {
            State::Done(_) => None,
            State::Joint(fitter) => {
                let progress = fitter.step(budget);
                if !fitter.is_done() {
                    return Ok(MatchProgress {
                        phase: MatchPhase::Joint,
                        fit: Some(progress),
                    });
                }
                let model = fitter.model()?;
                let results = (1..self.order.len())
                    .map(|rank| {
                        Ok(AttributeMeans {
                            attribute: self.order[rank],
                            means: synthesize(&model, 0, rank)?,
                        })
                    })
                    .collect::<Result<_, MgpmError>>()?;
                Some(State::Done(results))
            }
            State::GroupMeans {
                index,
                fitter,
                means,
            } => {
                let group = self.order[*index];
                let progress = fitter.step(budget);
                if !fitter.is_done() {
                    return Ok(MatchProgress {
                        phase: MatchPhase::GroupMean { group },
                        fit: Some(progress),
                    });
                }
                let model = fitter.model()?;
                let dtheta = mean_dtheta_rad(&model, group)?;
                let phases = shared_phase_sequence(dtheta)?;
                means.push((
                    predict_poses(&model, &mean_style(&model, group)?, &phases)?,
                    dtheta,
                ));
                if *index + 1 < self.order.len() {
                    *index += 1;
                    **fitter = group_fitter(
                        &self.motions,
                        &self.groups,
                        self.order[*index],
                        &self.options,
                    )?;
                    None
                } else {
                    let mean_motions: Vec<DMatrix<f64>> =
                        means.iter().map(|m| m.0.clone()).collect();
                    let dthetas: Vec<f64> = means.iter().map(|m| m.1).collect();
                    let options = MgpmOptions {
                        cycle_lengths_frames: Some(dthetas.iter().map(|d| 2.0 * PI / d).collect()),
                        ..self.options.clone()
                    };
                    let labels: Vec<usize> = (0..mean_motions.len()).collect();
                    Some(State::Combined {
                        fitter: Box::new(MgpmFitter::new(&mean_motions, &labels, options)?),
                        dthetas,
                    })
                }
            }
            State::Combined { fitter, dthetas } => {
                let progress = fitter.step(budget);
                if !fitter.is_done() {
                    return Ok(MatchProgress {
                        phase: MatchPhase::Combined,
                        fit: Some(progress),
                    });
                }
                let model = fitter.model()?;
                let results = (1..self.order.len())
                    .map(|rank| {
                        let paired = synthesize(&model, 0, rank)?;
                        Ok(AttributeMeans {
                            attribute: self.order[rank],
                            means: MeanMotions::new(
                                paired.phase_rad,
                                paired.q_b,
                                paired.q_a,
                                dthetas[0],
                                dthetas[rank],
                            ),
                        })
                    })
                    .collect::<Result<_, MgpmError>>()?;
                Some(State::Done(results))
            }
        };
        if let Some(state) = next {
            self.state = state;
        }
        Ok(self.progress())
    }

    /// Runs to the end and returns the results.
    pub fn run(&mut self) -> Result<Vec<AttributeMeans>, MgpmError> {
        while !self.is_done() {
            self.step(usize::MAX)?;
        }
        Ok(self
            .results()
            .map(<[AttributeMeans]>::to_vec)
            .unwrap_or_default())
    }

    /// The neutral group label this fitter compares against.
    pub fn neutral(&self) -> usize {
        self.neutral
    }

    fn progress(&self) -> MatchProgress {
        match &self.state {
            State::Done(_) => MatchProgress {
                phase: MatchPhase::Done,
                fit: None,
            },
            State::Joint(_) => MatchProgress {
                phase: MatchPhase::Joint,
                fit: None,
            },
            State::GroupMeans { index, .. } => MatchProgress {
                phase: MatchPhase::GroupMean {
                    group: self.order[*index],
                },
                fit: None,
            },
            State::Combined { .. } => MatchProgress {
                phase: MatchPhase::Combined,
                fit: None,
            },
        }
    }
}

/// Stage 1 of the two-stage fit: the MGPM of one group's motions alone.
fn group_fitter(
    motions: &[DMatrix<f64>],
    groups: &[usize],
    group: usize,
    options: &MgpmOptions,
) -> Result<MgpmFitter, MgpmError> {
    let members: Vec<usize> = (0..motions.len()).filter(|&m| groups[m] == group).collect();
    let subset: Vec<DMatrix<f64>> = members.iter().map(|&m| motions[m].clone()).collect();
    let options = MgpmOptions {
        cycle_lengths_frames: options
            .cycle_lengths_frames
            .as_ref()
            .map(|lengths| members.iter().map(|&m| lengths[m]).collect()),
        ..options.clone()
    };
    MgpmFitter::new(&subset, &vec![group; subset.len()], options)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Group g adds 0.15·g·d to column d and changes the cycle length.
    fn clip(frames: usize, period: f64, phase0: f64, group: usize) -> DMatrix<f64> {
        DMatrix::from_fn(frames, 4, |t, d| {
            let phi = phase0 + 2.0 * PI * t as f64 / period;
            0.15 * (group * d) as f64
                + (phi + 0.7 * d as f64).sin()
                + 0.15 * (2.0 * phi + d as f64).cos()
        })
    }

    fn three_groups() -> (Vec<DMatrix<f64>>, Vec<usize>) {
        // Labels need not start at 0 or be contiguous: neutral is 5 here.
        let motions = vec![
            clip(70, 30.0, 0.0, 0),
            clip(60, 31.0, 1.5, 0),
            clip(75, 36.0, 2.0, 1),
            clip(70, 35.0, -1.0, 1),
            clip(60, 26.0, 0.5, 2),
            clip(55, 27.0, -2.0, 2),
        ];
        (motions, vec![5, 5, 7, 7, 9, 9])
    }

    fn check(results: &[AttributeMeans], tolerance: f64) {
        assert_eq!(
            results.iter().map(|r| r.attribute).collect::<Vec<_>>(),
            vec![7, 9]
        );
        let ratios = [
            (1.0 / 36.0 + 1.0 / 35.0) / (1.0 / 30.0 + 1.0 / 31.0),
            (1.0 / 26.0 + 1.0 / 27.0) / (1.0 / 30.0 + 1.0 / 31.0),
        ];
        for (k, result) in results.iter().enumerate() {
            let level = (k + 1) as f64;
            assert!(
                (result.means.step_ratio - ratios[k]).abs() < 0.03,
                "ratio {}",
                result.means.step_ratio
            );
            for d in 0..4 {
                let mean_dq = result.means.dq.column(d).mean();
                assert!(
                    (mean_dq - 0.15 * level * d as f64).abs() < tolerance,
                    "attribute {k} column {d}: {mean_dq}"
                );
            }
        }
    }

    fn options() -> MgpmOptions {
        MgpmOptions {
            stage1_cycles: 10,
            cycles: 40,
            ..MgpmOptions::default()
        }
    }

    #[test]
    fn joint_mgpm_gives_each_attribute_its_offset_and_ratio() {
        let (motions, groups) = three_groups();
        let mut fitter =
            MeanMotionFitter::new(motions, groups, 5, PhaseMatcher::Mgpm, options()).unwrap();
        check(&fitter.run().unwrap(), 0.1);
    }

    #[test]
    fn two_stage_mgpm_gives_each_attribute_its_offset_and_ratio() {
        let (motions, groups) = three_groups();
        let mut fitter =
            MeanMotionFitter::new(motions, groups, 5, PhaseMatcher::MgpmTwoStage, options())
                .unwrap();
        let first = fitter.step(5).unwrap();
        assert_eq!(first.phase, MatchPhase::GroupMean { group: 5 });
        let mut phases = vec![first.phase];
        while !fitter.is_done() {
            let p = fitter.step(25).unwrap();
            if phases.last() != Some(&p.phase) {
                phases.push(p.phase);
            }
        }
        assert_eq!(
            phases,
            vec![
                MatchPhase::GroupMean { group: 5 },
                MatchPhase::GroupMean { group: 7 },
                MatchPhase::GroupMean { group: 9 },
                MatchPhase::Combined,
                MatchPhase::Done
            ]
        );
        check(fitter.results().unwrap(), 0.1);
    }

    #[test]
    fn dtw_matcher_gives_each_attribute_its_offset_and_ratio() {
        let (motions, groups) = three_groups();
        let options = MgpmOptions {
            cycle_lengths_frames: Some(vec![30.0, 31.0, 36.0, 35.0, 26.0, 27.0]),
            ..options()
        };
        let fitter = MeanMotionFitter::new(motions, groups, 5, PhaseMatcher::Dtw, options).unwrap();
        assert!(fitter.is_done());
        check(fitter.results().unwrap(), 0.1);
    }

    #[test]
    fn matcher_rejects_a_missing_neutral_group_or_no_attribute() {
        let (motions, groups) = three_groups();
        let err = MeanMotionFitter::new(motions.clone(), groups, 4, PhaseMatcher::Dtw, options())
            .unwrap_err();
        assert_eq!(err, MgpmError::EmptyGroup(4));
        let err = MeanMotionFitter::new(
            motions[..2].to_vec(),
            vec![5, 5],
            5,
            PhaseMatcher::Mgpm,
            options(),
        )
        .unwrap_err();
        assert_eq!(err.code(), "mgpm.shape");
    }
}
