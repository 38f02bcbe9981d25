//! Shared helpers for integration tests that read `../shared` (data and
//! fixtures live outside the repository and are never copied in).
//! Copy this module as is; keep it small and stable.
#![allow(dead_code)]

use std::path::PathBuf;

/// The one rule every test that reads `../shared` follows (the core's own
/// tests in `src/app/dataset.rs` and the browser suite's `harness.mjs` too):
/// under CI, meaning `CI` set to anything but empty, `false` or `0`, missing
/// shared data fails the test instead of skipping it.
pub fn under_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| !matches!(v.trim(), "" | "false" | "0"))
}

/// `../shared` beside the crate. `None` (with a note) when it is missing;
/// under CI (env `CI` set) a missing folder is a failure, not a skip.
pub fn shared_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared"));
    if dir.is_dir() {
        return Some(dir);
    }
    if under_ci() {
        panic!(
            "{} is missing: CI must provide the shared data and fixtures",
            dir.display()
        );
    }
    eprintln!("note: {} is missing; skipping this test", dir.display());
    None
}

/// Every `.bvh` under `shared/data/*/` and `shared/data/*/data/`, sorted.
/// Empty only when `shared_dir()` is `None`; panics if the folder exists but
/// holds no BVH files (a broken checkout must not pass silently).
pub fn all_bvh_files() -> Vec<PathBuf> {
    let Some(shared) = shared_dir() else {
        return Vec::new();
    };
    let data = shared.join("data");
    let mut files = Vec::new();
    let mut dirs = vec![data.clone()];
    while let Some(dir) = dirs.pop() {
        let entries = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
        for entry in entries {
            let path = entry
                .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
                .path();
            if path.is_dir() {
                dirs.push(path);
            } else if path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("bvh"))
            {
                files.push(path);
            }
        }
    }
    files.sort();
    assert!(!files.is_empty(), "no .bvh files under {}", data.display());
    files
}

/// The Bandai Namco dataset 1's BVH folder under `../shared` (`None` with a
/// note where `../shared` is missing outside CI; a failure under CI).
pub fn dataset_dir() -> Option<PathBuf> {
    let dir = shared_dir()?.join("data/bandai-namco-1/data");
    assert!(dir.is_dir(), "{} is missing", dir.display());
    Some(dir)
}

/// One BVH file of `dir`, parsed under its file name; panics naming it.
pub fn read_clip(dir: &std::path::Path, name: &str) -> stylefilter::Clip {
    let path = dir.join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    stylefilter::motion::bvh::parse_bytes(name, &bytes)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
        .clip
}

/// An empty scratch folder `stylefilter-TAG-PID` under the system's temp
/// folder (emptied first: a crashed earlier run leaves nothing in it). All
/// suite modules share one process, so each caller's tag is its own.
pub fn fresh_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("stylefilter-{tag}-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
