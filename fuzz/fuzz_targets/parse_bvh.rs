//! Any bytes: the parser returns a value (never panics, never hangs), and a
//! file it accepts writes back to text that parses to the same structure
//! and values (relative 1e-6, as degrees go through radians).
#![no_main]

use libfuzzer_sys::fuzz_target;
use stylefilter::motion::bvh;

fuzz_target!(|data: &[u8]| {
    let limits = bvh::ParseLimits {
        max_joints: 200,
        max_channels: 1_200,
        max_frames: 10_000,
        max_values: 1_000_000,
    };
    let parsed = match bvh::parse_bytes_with_limits("fuzz.bvh", data, &limits) {
        Ok(parsed) => parsed,
        Err(e) => {
            let message = e.to_string();
            assert!(message.starts_with("fuzz.bvh:"), "{message}");
            assert!(e.line >= 1 && e.column >= 1, "{message}");
            assert!(e.code().starts_with("bvh."));
            return;
        }
    };
    for w in &parsed.warnings {
        let _ = w.to_string();
        assert!(w.code().starts_with("bvh."));
    }
    let clip = &parsed.clip;
    let text = bvh::write(clip);
    let again = match bvh::parse("fuzz.bvh", &text) {
        Ok(again) => again.clip,
        Err(e) => panic!("written text does not parse: {e}\n{text}"),
    };
    assert_eq!(again.skeleton.joints.len(), clip.skeleton.joints.len());
    for (a, b) in clip.skeleton.joints.iter().zip(&again.skeleton.joints) {
        assert_eq!(a.channels, b.channels);
        assert_eq!(a.parent, b.parent);
        assert_eq!(a.end_site.is_some(), b.end_site.is_some());
    }
    assert_eq!(again.frame_time_secs, clip.frame_time_secs);
    assert_eq!(again.values.len(), clip.values.len());
    for (a, b) in clip.values.iter().zip(&again.values) {
        assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "{a} vs {b}");
    }
});
