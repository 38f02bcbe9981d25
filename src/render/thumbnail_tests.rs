use super::*;
use crate::app::demo::{demo_clip, DEMO_CATALOG};

fn tracks() -> (PoseTrack, PoseTrack) {
    let (content, neutral) = DEMO_CATALOG[0];
    let (_, styled) = DEMO_CATALOG[1];
    (
        PoseTrack::from_clip(&demo_clip(content, neutral, 1)),
        PoseTrack::from_clip(&demo_clip(content, styled, 1)),
    )
}

/// Every (x, y) in the `d` attributes of paths with `class="{role}"`.
fn path_points(svg: &str, role: &str) -> Vec<(f64, f64)> {
    let marker = format!(r#"<path class="{role}" d=""#);
    let mut points = Vec::new();
    for chunk in svg.split(&marker).skip(1) {
        let d = &chunk[..chunk.find('"').unwrap()];
        let numbers: Vec<f64> = d
            .split(['M', 'L', ' '])
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().unwrap())
            .collect();
        points.extend(numbers.chunks(2).map(|c| (c[0], c[1])));
    }
    points
}

#[test]
fn key_frames_spread_from_first_to_last() {
    assert_eq!(key_frame_indices(100, 3), vec![0, 49, 99]);
    assert_eq!(key_frame_indices(100, 1), vec![50]);
    assert_eq!(key_frame_indices(2, 5), vec![0, 1]);
    assert!(key_frame_indices(0, 3).is_empty());
    assert_eq!(key_frame_indices(1000, 1000).len(), MAX_KEY_FRAMES);
}

#[test]
fn side_by_side_puts_input_left_and_output_right_inside_the_picture() {
    let (input, output) = tracks();
    let options = ThumbnailOptions::default();
    let svg = thumbnail_svg(&input, Some(&output), &options);
    assert!(svg.starts_with("<svg xmlns=\"http://www.w3.org/2000/svg\""));
    assert!(svg.ends_with("</svg>"));
    let (w, h) = (options.width_px as f64, options.height_px as f64);
    let left = path_points(&svg, "input");
    let right = path_points(&svg, "output");
    assert!(!left.is_empty() && !right.is_empty());
    // Within the panel, with the 0.5 px rounding of one decimal.
    assert!(left
        .iter()
        .all(|&(x, y)| (0.0..=w / 2.0 + 0.05).contains(&x) && (0.0..=h).contains(&y)));
    assert!(right
        .iter()
        .all(|&(x, y)| (w / 2.0 - 0.05..=w).contains(&x) && (0.0..=h).contains(&y)));
    // The figures fill a fair part of the height (FILL = 0.88 of the
    // tighter dimension).
    let span = |pts: &[(f64, f64)]| {
        let ys = pts.iter().map(|p| p.1);
        ys.clone().fold(f64::NEG_INFINITY, f64::max) - ys.fold(f64::INFINITY, f64::min)
    };
    assert!(span(&left).max(span(&right)) > 0.3 * h);
    assert_eq!(svg.matches(r#"class="input""#).count(), options.key_frames);
    assert!(svg.contains(&hex(INPUT_COLORS.bone)) && svg.contains(&hex(OUTPUT_COLORS.bone)));
}

#[test]
fn overlay_draws_both_in_one_panel_on_one_scale() {
    let (input, _) = tracks();
    let options = ThumbnailOptions {
        layout: Layout::Overlay,
        ..ThumbnailOptions::default()
    };
    // The same clip as input and output must land on the same pixels.
    let svg = thumbnail_svg(&input, Some(&input), &options);
    assert_eq!(path_points(&svg, "input"), path_points(&svg, "output"));
    assert_eq!(svg.matches(r#"class="ground""#).count(), 1);
}

#[test]
fn input_only_uses_the_input_colour_and_the_whole_width() {
    let (input, _) = tracks();
    let svg = thumbnail_svg(&input, None, &ThumbnailOptions::default());
    assert!(!svg.contains(&hex(OUTPUT_COLORS.bone)));
    let xs: Vec<f64> = path_points(&svg, "input").iter().map(|p| p.0).collect();
    let mid = xs.iter().sum::<f64>() / xs.len() as f64;
    assert!(
        (mid - 80.0).abs() < 30.0,
        "centred in the 160 px width: {mid}"
    );
}

#[test]
fn the_title_is_escaped() {
    let (input, _) = tracks();
    let options = ThumbnailOptions {
        title: "<script>alert('x')</script> & \"q\"\u{7}".to_string(),
        ..ThumbnailOptions::default()
    };
    let svg = thumbnail_svg(&input, None, &options);
    assert!(svg.contains(
        "<title>&lt;script&gt;alert(&apos;x&apos;)&lt;/script&gt; &amp; &quot;q&quot;</title>"
    ));
    assert!(!svg.contains("<script"));
}

#[test]
fn non_finite_poses_and_empty_clips_give_valid_pictures() {
    let (content, style) = DEMO_CATALOG[0];
    let mut clip = demo_clip(content, style, 1);
    clip.values
        .iter_mut()
        .step_by(7)
        .for_each(|v| *v = f64::NAN);
    let broken = PoseTrack::from_clip(&clip);
    let svg = thumbnail_svg(&broken, None, &ThumbnailOptions::default());
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
    clip.values.clear();
    let empty = PoseTrack::from_clip(&clip);
    let svg = thumbnail_svg(&empty, Some(&empty), &ThumbnailOptions::default());
    assert!(svg.ends_with("</svg>") && !svg.contains("<path"));
}
