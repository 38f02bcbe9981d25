//! Every native integration test, one module per area, in one test binary:
//! one link of the crate and its dependencies instead of one per file (the
//! cold test time). Run one area with `cargo test --test suite -- AREA::`,
//! e.g. `cargo test --test suite -- codec_hostile::`.
//!
//! `common` and `netlab_fixtures` are shared helpers; tests that need
//! `../shared` fail under CI when it is missing (`common::under_ci`).

mod app_export_cli;
mod bvh_malformed;
mod bvh_parse;
mod bvh_real_files;
mod cli_collect;
mod cli_inspect_and_bench;
mod cli_study;
mod codec_fidelity;
mod codec_hostile;
mod common;
mod dataset_names;
mod expmap_fixture;
mod filter_carry;
mod filter_netlab_toy;
mod filter_real_walks;
mod filter_synthetic;
mod foot_contacts;
mod mgpm_fixture;
mod module_graph;
mod motion_data;
mod netlab_fixtures;
mod netlab_gp;
mod netlab_scg_noise;
mod paper_preset;
mod rotation_props;
mod study_analysis;
mod study_design;
mod study_responses;
mod ttest_fixtures;
mod user_files_train;
