//! The browser's dataset loader (`www/app/dataset.js`) spells the clip list
//! and the licence once more, so it runs without wasm; these tests pin that it
//! agrees with `stylefilter::app::dataset` and that every name is a real file of
//! `../shared/data/bandai-namco-1/data`.

use crate::common;

use stylefilter::app::dataset;

const LOADER_JS: &str = include_str!("../../www/app/dataset.js");

/// The quoted names between the BEGIN/END markers of `dataset.js`.
fn js_clip_names() -> Vec<String> {
    let begin = LOADER_JS
        .find("// BEGIN paper-clip-names")
        .expect("BEGIN marker in dataset.js");
    let end = LOADER_JS
        .find("// END paper-clip-names")
        .expect("END marker in dataset.js");
    let block = &LOADER_JS[begin..end];
    let list = &block[block.find('[').expect("array in the block")..];
    list.split('\'')
        .skip(1)
        .step_by(2)
        .map(String::from)
        .collect()
}

/// The value of `export const NAME = '...'` (single-quoted, possibly
/// concatenated over lines with `+`).
fn js_string_const(name: &str) -> String {
    let start = LOADER_JS
        .find(&format!("export const {name} ="))
        .unwrap_or_else(|| panic!("{name} in dataset.js"));
    let statement = &LOADER_JS[start..start + LOADER_JS[start..].find(";\n").unwrap()];
    statement.split('\'').skip(1).step_by(2).collect()
}

#[test]
fn loader_lists_the_same_clip_names_as_the_core_in_the_same_order() {
    assert_eq!(js_clip_names(), dataset::paper_clip_names());
}

#[test]
fn loader_spells_the_same_urls_licence_and_attribution() {
    assert_eq!(
        js_string_const("DEFAULT_BASE_URL"),
        dataset::DEFAULT_BASE_URL
    );
    assert_eq!(js_string_const("SOURCE_URL"), dataset::SOURCE_URL);
    assert_eq!(js_string_const("LICENCE"), dataset::LICENCE);
    assert_eq!(js_string_const("LICENCE_URL"), dataset::LICENCE_URL);
    assert_eq!(js_string_const("ATTRIBUTION"), dataset::ATTRIBUTION);
}

#[test]
fn loader_bench_walks_match_the_core() {
    let start = LOADER_JS.find("export const BENCH_WALKS").unwrap();
    let statement = &LOADER_JS[start..start + LOADER_JS[start..].find(");").unwrap()];
    let walks: Vec<&str> = statement.split('\'').skip(1).step_by(2).collect();
    assert_eq!(walks, dataset::BENCH_WALKS);
}

#[test]
fn every_paper_clip_name_is_a_file_of_the_shared_dataset() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let dir = shared.join("data/bandai-namco-1/data");
    let missing: Vec<String> = dataset::paper_clip_names()
        .into_iter()
        .filter(|n| !dir.join(n).is_file())
        .collect();
    assert!(
        missing.is_empty(),
        "missing under {}: {missing:?}",
        dir.display()
    );
}
