//! The questionnaire core (issue 7): the paper's evidence (§IV-C), made
//! repeatable. A [`design::StudyDesign`] lists stimuli (inputs and filter
//! outputs with their α) and bipolar rating scales; [`order`] gives each
//! participant a deterministic trial order; a [`session::ParticipantSession`]
//! walks one participant through consent, trials and end, producing
//! [`responses::Response`] rows (tidy CSV or JSON); [`analysis`] merges
//! result files, excludes failed attention checks and runs the paper's
//! one-tailed paired t tests ([`stats`]); [`tables`] exports the results as
//! CSV and [`plot`] draws Fig. 8 / Fig. 9 style SVG scatters. [`share`]
//! carries a design in a link fragment.
//!
//! Pure Rust: no DOM, storage, clock or network (the page owns those). Every
//! type the page needs is serde with stable camelCase field names.

pub mod analysis;
pub mod csv;
pub mod design;
pub mod error;
pub mod order;
pub mod plot;
pub mod report;
pub mod responses;
pub mod session;
pub mod share;
pub mod stats;
pub mod stimulus;
pub mod tables;

pub use analysis::{analyse, Analysis, AnalysisOptions, OutputTest, ResultSet, ScaleTest};
pub use design::{
    paper_design, ClipRef, FilterSpec, InputSpec, Ordering, Scale, Stimulus, StimulusKind,
    StudyDesign,
};
pub use error::StudyError;
pub use order::order_for_participant;
pub use plot::{paper_figure_svg, scatter_svg, PaperFigure};
pub use report::{analyse_texts, FileProblem, Report, ResultText};
pub use responses::{read_result_file, write_csv, write_json, Response};
pub use session::{url_params_from_query, ParticipantSession, Phase, Rating, TrialView};
pub use share::{design_from_fragment, design_to_fragment};
pub use stats::{
    paired_t_test, welch_t_test, Alternative, PairedTest, TestResult, UndefinedReason,
};
