//! The "Reproduce the paper" grid: six attribute filters trained from the
//! dataset walks (the paper's §IV), each applied to six test contents, with
//! the style gap closure (`evaluate`) where the dataset has a real styled
//! take of that content.
//!
//! The paper tested walking, running, jumping, kicking, picking and
//! dancing. Bandai Namco dataset 1 has no jump or pick, and its walks with
//! styles are the training clips, so the grid uses the nearest contents it
//! has (see [`GRID_CONTENTS`]). Kick and dance have only a neutral take:
//! their cells show the filtered motion without a closure number, as the
//! paper's did (it judged them by questionnaire).
//!
//! [`PaperRun`] is a stepper over the whole grid (or some of its rows, for
//! a pool of Workers): train one filter with [`Learner::step`], then one
//! cell per step, so a Worker can post progress and each cell as it lands.

use crate::app::dataset::{clip_file_name, NEUTRAL_STYLE, WALK_TAKES};
use crate::app::experiment::{Library, PAPER_ATTRIBUTES};
use crate::filter::evaluate::{evaluate, EvalOptions, Evaluation};
use crate::filter::{
    ApplyOptions, FilterPredictor, LearnParams, LearnProgress, LearnStage, Learner, SpeedMode,
    StyleFilter,
};
use crate::motion::Clip;
use crate::study::design::{
    paper_design, ClipRef, FilterSpec, InputSpec, StudyDesign, PAPER_ALPHA,
};
use crate::study::StudyError;
use crate::Error;
use serde::{Deserialize, Serialize};

/// One column of the grid: a dataset content and the paper's test motion
/// it stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GridContent {
    pub content: &'static str,
    pub paper_motion: &'static str,
    /// The dataset has takes of this content in the six styles.
    pub has_styled_takes: bool,
}

/// The six test contents, in the paper's order.
pub const GRID_CONTENTS: [GridContent; 6] = [
    // The walks themselves train the filters; a sideways walk is the
    // closest walk the filters never saw.
    GridContent {
        content: "walk-left",
        paper_motion: "walking",
        has_styled_takes: true,
    },
    GridContent {
        content: "run",
        paper_motion: "running",
        has_styled_takes: true,
    },
    // No jump in the dataset: the dash is its other fast, airborne motion.
    GridContent {
        content: "dash",
        paper_motion: "jumping",
        has_styled_takes: true,
    },
    GridContent {
        content: "kick",
        paper_motion: "kicking",
        has_styled_takes: false,
    },
    // No pick: the bow bends the trunk forward as picking up does.
    GridContent {
        content: "bow",
        paper_motion: "picking",
        has_styled_takes: true,
    },
    GridContent {
        content: "dance-short",
        paper_motion: "dancing",
        has_styled_takes: false,
    },
];

const NEUTRAL: &str = NEUTRAL_STYLE;
const TRAINING_CONTENT: &str = "walk";

/// Every file the rows `styles` (dataset style words) need: neutral and
/// styled walks, each content's neutral take, and the styled take of each
/// content that has one. No duplicates, walks first so training can start
/// while the rest arrive.
pub fn grid_file_names(styles: &[&str]) -> Vec<String> {
    let mut names = Vec::new();
    let mut push = |name: String| {
        if !names.contains(&name) {
            names.push(name);
        }
    };
    for take in 1..=WALK_TAKES {
        push(clip_file_name(TRAINING_CONTENT, NEUTRAL, take));
    }
    for style in styles {
        for take in 1..=WALK_TAKES {
            push(clip_file_name(TRAINING_CONTENT, style, take));
        }
    }
    for c in GRID_CONTENTS {
        push(clip_file_name(c.content, NEUTRAL, 1));
    }
    for style in styles {
        for c in GRID_CONTENTS.iter().filter(|c| c.has_styled_takes) {
            push(clip_file_name(c.content, style, 1));
        }
    }
    names
}

/// The paper's questionnaire over this grid: the neutral take of every
/// grid content (fetched from `base_url`, the folder the grid read) and its
/// output through every filter at the paper's α, 6 + 36 = 42 stimuli.
/// `filter_links` pairs each attribute with its filter's `#f=` share link,
/// so the study page rebuilds the very filters the grid trained.
pub fn grid_study_design(
    base_url: &str,
    filter_links: &[(String, String)],
) -> Result<StudyDesign, StudyError> {
    let folder = if base_url.ends_with('/') {
        base_url.to_string()
    } else {
        format!("{base_url}/")
    };
    let inputs: Vec<InputSpec> = GRID_CONTENTS
        .iter()
        .map(|c| {
            let name = clip_file_name(c.content, NEUTRAL, 1);
            InputSpec {
                id: c.content.to_string(),
                label: format!("{} ({})", c.content, c.paper_motion),
                clip: ClipRef {
                    url: Some(format!("{folder}{name}")),
                    name,
                    embedded_bvh: None,
                },
            }
        })
        .collect();
    let filters: Vec<FilterSpec> = filter_links
        .iter()
        .map(|(attribute, link)| FilterSpec {
            id: attribute.clone(),
            attribute: attribute.clone(),
            alpha: PAPER_ALPHA,
            link: Some(link.clone()),
        })
        .collect();
    paper_design(&inputs, &filters)
}

/// One finished cell.
#[derive(Clone, Debug)]
pub struct GridCell {
    /// The paper's attribute name, e.g. `elderish`.
    pub attribute: String,
    /// The dataset style word, e.g. `old`.
    pub style: String,
    pub content: String,
    pub input: Clip,
    pub output: Clip,
    /// `None` where the dataset has no styled take of the content.
    pub evaluation: Option<Evaluation>,
}

/// Applies the filter (α = 1, timing kept) to the neutral take of
/// `content` and, where styled takes of it exist, measures the closure.
/// `predictor` is the filter factored once ([`FilterPredictor::new`]): a row
/// shares it over its six cells.
pub fn grid_cell(
    library: &Library,
    predictor: &FilterPredictor,
    style: &str,
    content: &str,
    params: &LearnParams,
) -> Result<GridCell, Error> {
    let input = library
        .find(content, NEUTRAL)
        .first()
        .copied()
        .ok_or_else(|| Error::Param {
            name: "library",
            reason: format!("no neutral take of {content}"),
        })?;
    let output = predictor.apply(
        input,
        &ApplyOptions {
            alpha: 1.0,
            speed: SpeedMode::Keep,
            ..Default::default()
        },
    )?;
    let styled: Vec<Clip> = library.find(content, style).into_iter().cloned().collect();
    let evaluation = if styled.is_empty() {
        None
    } else {
        let options = EvalOptions {
            up_axis: params.up_axis,
            subsequence: false,
        };
        Some(evaluate(input, &output, &styled, &options)?)
    };
    Ok(GridCell {
        attribute: crate::filter::roles::attribute_for_style(style),
        style: style.to_string(),
        content: content.to_string(),
        input: input.clone(),
        output,
        evaluation,
    })
}

/// A cell that could not be made (a missing file, a failed fit): the grid
/// shows the message in that cell and carries on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellFailure {
    pub attribute: String,
    pub content: String,
    pub code: String,
    pub message: String,
}

pub type CellOutcome = Result<GridCell, CellFailure>;

/// Where a [`PaperRun`] is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct PaperProgress {
    /// The attribute being trained or applied; empty when done.
    pub attribute: String,
    pub rows_done: usize,
    pub rows: usize,
    pub cells_done: usize,
    pub cells: usize,
    /// Training progress of the current filter, while it trains.
    pub learn: Option<LearnProgress>,
    pub done: bool,
}

enum RowState {
    Training(Box<Learner>),
    Applying {
        predictor: Box<FilterPredictor>,
        next: usize,
    },
}

/// The grid stepper for some rows.
pub struct PaperRun {
    library: Library,
    params: LearnParams,
    styles: Vec<&'static str>,
    row: usize,
    state: Option<RowState>,
    ready: Vec<CellOutcome>,
    cells_done: usize,
    last_learn: Option<LearnProgress>,
    /// Every filter trained so far, by attribute, for export.
    filters: Vec<(String, StyleFilter)>,
}

impl PaperRun {
    /// Rows `rows` (indices into [`PAPER_ATTRIBUTES`]; out-of-range ones are
    /// an error) from the clips in `library`.
    pub fn new(library: Library, params: LearnParams, rows: &[usize]) -> Result<PaperRun, Error> {
        let styles = rows
            .iter()
            .map(|&r| {
                PAPER_ATTRIBUTES
                    .get(r)
                    .map(|(style, _)| *style)
                    .ok_or_else(|| Error::Param {
                        name: "rows",
                        reason: format!("row {r} is outside 0..{}", PAPER_ATTRIBUTES.len()),
                    })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(PaperRun {
            library,
            params,
            styles,
            row: 0,
            state: None,
            ready: Vec::new(),
            cells_done: 0,
            last_learn: None,
            filters: Vec::new(),
        })
    }

    /// Does a bounded piece of work: at most `budget` optimiser cycles of
    /// training, or one cell (apply and closure).
    pub fn step(&mut self, budget: usize) -> PaperProgress {
        let Some(&style) = self.styles.get(self.row) else {
            return self.progress();
        };
        match self.state.take() {
            None => match Learner::new(
                &self.library.training_set(style, &[TRAINING_CONTENT]),
                self.params.clone(),
            ) {
                Ok(learner) => self.state = Some(RowState::Training(Box::new(learner))),
                Err(e) => self.fail_row(style, &e),
            },
            Some(RowState::Training(mut learner)) => match learner.step(budget) {
                Ok(p) if p.stage == LearnStage::Done => match learner.finish() {
                    Ok(filter) => {
                        self.last_learn = None;
                        match FilterPredictor::new(&filter) {
                            Ok(predictor) => {
                                self.state = Some(RowState::Applying {
                                    predictor: Box::new(predictor),
                                    next: 0,
                                })
                            }
                            Err(e) => self.fail_row(style, &e),
                        }
                        self.filters
                            .push((crate::filter::roles::attribute_for_style(style), filter));
                    }
                    Err(e) => self.fail_row(style, &e),
                },
                Ok(p) => {
                    self.last_learn = Some(p);
                    self.state = Some(RowState::Training(learner));
                }
                Err(e) => self.fail_row(style, &e),
            },
            Some(RowState::Applying { predictor, next }) => {
                let content = GRID_CONTENTS[next].content;
                let outcome = grid_cell(&self.library, &predictor, style, content, &self.params)
                    .map_err(|e| failure(style, content, &e));
                self.push(outcome);
                if next + 1 < GRID_CONTENTS.len() {
                    self.state = Some(RowState::Applying {
                        predictor,
                        next: next + 1,
                    });
                } else {
                    self.row += 1;
                }
            }
        }
        self.progress()
    }

    fn push(&mut self, outcome: CellOutcome) {
        self.cells_done += 1;
        self.ready.push(outcome);
    }

    /// Every cell of the row fails with the training error.
    fn fail_row(&mut self, style: &str, error: &Error) {
        for c in GRID_CONTENTS {
            self.push(Err(failure(style, c.content, error)));
        }
        self.last_learn = None;
        self.row += 1;
    }

    /// The trained filter of `attribute` (the paper's name), once trained.
    pub fn filter(&self, attribute: &str) -> Option<&StyleFilter> {
        self.filters
            .iter()
            .find(|(a, _)| a == attribute)
            .map(|(_, f)| f)
    }

    /// Cells finished since the last call.
    pub fn take_cells(&mut self) -> Vec<CellOutcome> {
        std::mem::take(&mut self.ready)
    }

    pub fn progress(&self) -> PaperProgress {
        let done = self.row >= self.styles.len();
        PaperProgress {
            attribute: self
                .styles
                .get(self.row)
                .map(|s| crate::filter::roles::attribute_for_style(s))
                .unwrap_or_default(),
            rows_done: self.row,
            rows: self.styles.len(),
            cells_done: self.cells_done,
            cells: self.styles.len() * GRID_CONTENTS.len(),
            learn: self.last_learn.clone(),
            done,
        }
    }

    /// Steps to the end, collecting every cell (batch use and tests).
    pub fn run(&mut self, budget: usize) -> Vec<CellOutcome> {
        let mut cells = Vec::new();
        while !self.step(budget).done {
            cells.extend(self.take_cells());
        }
        cells.extend(self.take_cells());
        cells
    }
}

fn failure(style: &str, content: &str, error: &Error) -> CellFailure {
    CellFailure {
        attribute: crate::filter::roles::attribute_for_style(style),
        content: content.to_string(),
        code: error.code().to_string(),
        message: error.to_string(),
    }
}

#[cfg(test)]
#[path = "paper_tests.rs"]
mod tests;
