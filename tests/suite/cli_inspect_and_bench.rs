//! `stylefilter inspect` (every file is reported, a bad one as
//! `file:line:col: message` on stderr with exit status 2) and `bench`.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_stylefilter");
const SEED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/fuzz/seeds/two_roots_mixed_orders.bvh"
);
const BAD: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/malformed/nan_in_frame.bvh"
);

#[test]
fn inspect_reports_good_files_and_exits_2_on_a_bad_one() {
    let out = Command::new(BIN)
        .args(["inspect", BAD, SEED])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("nan_in_frame.bvh:19:8: `nan` is not a finite number"),
        "{stderr}"
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("frames    2 at 120.000 fps"), "{stdout}");
    assert!(stdout.contains("mixamorig:Spine.1  rot XYZ"), "{stdout}");
}

#[test]
fn inspect_json_lists_each_file_with_overrides_applied() {
    let out = Command::new(BIN)
        .args(["inspect", "--json", "--unit", "m", "--up", "Z", SEED, BAD])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(json[0]["unit"]["value"], "Metres");
    assert_eq!(json[0]["unit"]["guessed"], false);
    assert_eq!(json[0]["up_axis"]["value"], "Z");
    assert_eq!(json[0]["channel_count"], 12);
    assert_eq!(json[1]["error"]["code"], "bvh.non_finite");
    assert_eq!(json[1]["error"]["line"], 19);
}

#[test]
fn inspect_rejects_an_unknown_unit_flag() {
    let out = Command::new(BIN)
        .args(["inspect", "--unit", "parsec", SEED])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown unit"));
}

/// `stylefilter bench --json ARGS --data fuzz/seeds` (tiny files: the
/// motion workloads only), which must succeed; its JSON.
fn bench_json_on_seeds(args: &[&str]) -> serde_json::Value {
    let seeds = concat!(env!("CARGO_MANIFEST_DIR"), "/fuzz/seeds");
    let out = Command::new(BIN)
        .args(["bench", "--json"])
        .args(args)
        .args(["--data", seeds])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn bench_times_the_largest_file_in_a_folder_and_prints_json() {
    let json = bench_json_on_seeds(&["--min-secs", "0"]);
    assert!(json["input"]
        .as_str()
        .unwrap()
        .ends_with("two_roots_mixed_orders.bvh"));
    assert_eq!(json["results"][0]["name"], "bvh_parse_0.00MB");
    assert!(json["results"][0]["throughput_mb_per_s"].as_f64().unwrap() > 0.0);
    assert_eq!(json["results"][1]["name"], "bvh_write_2x12");
}

#[test]
fn bench_cold_times_every_workload_exactly_once() {
    let json = bench_json_on_seeds(&["--cold"]);
    let results = json["results"].as_array().unwrap();
    assert!(results.len() >= 4, "{results:?}");
    for r in results {
        assert_eq!(r["iterations"], 1, "{r}");
        assert!(r["secs_per_iter"].as_f64().unwrap() >= 0.0, "{r}");
    }
}

#[test]
fn bench_cold_n_times_n_calls_and_reports_fastest_and_slowest() {
    let json = bench_json_on_seeds(&["--cold", "3"]);
    let results = json["results"].as_array().unwrap();
    assert!(results.len() >= 4, "{results:?}");
    for r in results {
        assert_eq!(r["iterations"], 3, "{r}");
        let fastest = r["secs_per_iter"].as_f64().unwrap();
        let slowest = r["slowest_secs"].as_f64().unwrap();
        assert!(0.0 <= fastest && fastest <= slowest, "{r}");
    }
}
