//! Phase alignment: putting neutral and styled clips of one content in
//! step. The paper's multifactor GP with circle dynamics ([`mgpm`]) and
//! dynamic time warping ([`dtw`]), which also aligns clips for the closure
//! measure.
//!
//! Uses `motion` and `features`; the GP regression above (`gp`) and the
//! filter use it.

pub mod dtw;
pub mod mgpm;
