//! Every BVH file in `../shared/data` parses, and read-write-read gives the
//! same skeleton and the same channel values within 1e-6 (radians for
//! rotations, file units for positions).

use crate::common;

use stylefilter::motion::bvh;

const ROUND_TRIP_TOLERANCE: f64 = 1e-6;

#[test]
fn every_shared_bvh_file_parses_and_round_trips_within_1e_6() {
    let files = common::all_bvh_files();
    if files.is_empty() {
        return;
    }
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let bytes = std::fs::read(path).unwrap();
        let first = bvh::parse_bytes(&name, &bytes).unwrap_or_else(|e| panic!("{e}"));
        let clip = &first.clip;
        assert!(clip.frame_count() > 0, "{name}: no frames");
        let text = bvh::write(clip);
        let second = bvh::parse(&name, &text).unwrap_or_else(|e| panic!("rewritten {e}"));
        assert!(second.warnings.is_empty(), "{name}: {:?}", second.warnings);
        let again = &second.clip;
        assert_eq!(again.skeleton.names(), clip.skeleton.names(), "{name}");
        for (a, b) in clip.skeleton.joints.iter().zip(&again.skeleton.joints) {
            assert_eq!(a.channels, b.channels, "{name}: {}", a.name);
            assert_eq!(a.parent, b.parent, "{name}: {}", a.name);
            assert_eq!(a.end_site.is_some(), b.end_site.is_some(), "{name}");
            for k in 0..3 {
                assert!((a.offset[k] - b.offset[k]).abs() <= ROUND_TRIP_TOLERANCE);
            }
        }
        assert_eq!(again.frame_time_secs, clip.frame_time_secs, "{name}");
        assert_eq!(again.values.len(), clip.values.len(), "{name}");
        let worst = clip
            .values
            .iter()
            .zip(&again.values)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst <= ROUND_TRIP_TOLERANCE, "{name}: worst {worst}");
        // Writing is a fixed point after one cycle: same clip, same bytes.
        assert_eq!(bvh::write(again), text, "{name}: write is not stable");
    }
    eprintln!("{} files round-tripped", files.len());
}
