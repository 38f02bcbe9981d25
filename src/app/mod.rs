//! The application around the method: the session the page's Worker drives
//! ([`workspace`], over the message [`protocol`]), the embedded demo, the
//! paper's experiment and grid, the dataset's names, benchmarks, and the
//! crate [`error`] that every door converts to a code.
//!
//! The top of the core: it may use every layer below; only `web` and
//! `bin` (the doors) use it.

pub mod alpha_path;
pub mod bench;
pub mod bench_suite;
pub mod clip_list;
pub mod dataset;
pub mod demo;
pub mod error;
pub mod experiment;
pub mod filter_menu;
pub mod page_model;
pub mod paper;
pub mod protocol;
pub mod workspace;
