use super::*;
use crate::app::demo::{demo_clip, DEMO_CATALOG};
use crate::render::geometry::LINE_STYLE;

const CANVAS: Viewport = Viewport {
    width_px: 900.0,
    height_px: 500.0,
};

fn tracks() -> (PoseTrack, PoseTrack) {
    let (content, neutral) = DEMO_CATALOG[0];
    let (_, styled) = DEMO_CATALOG[1];
    (
        PoseTrack::from_clip(&demo_clip(content, neutral, 2)),
        PoseTrack::from_clip(&demo_clip(content, styled, 2)),
    )
}

fn count(vertices: &[Vertex], color: [f32; 4]) -> usize {
    vertices.iter().filter(|v| v.color_srgb == color).count()
}

fn options(layout: Layout, trails: bool) -> SceneOptions<'static> {
    SceneOptions {
        layout,
        trails,
        follow: false,
        style: &LINE_STYLE,
        marked_joints: &[],
        ghost: None,
    }
}

fn camera_for(layout: Layout, input: &PoseTrack, output: &PoseTrack) -> OrbitCamera {
    OrbitCamera::framing(
        &scene_bounds(input, Some(output)),
        framing_aspect(layout, true, &CANVAS),
    )
}

#[test]
fn overlay_draws_both_skeletons_in_one_pane_in_their_own_colours() {
    let (input, output) = tracks();
    let camera = camera_for(Layout::Overlay, &input, &output);
    let panes = scene_panes(
        Shown {
            track: &input,
            frame: 3,
        },
        Some(Shown {
            track: &output,
            frame: 3,
        }),
        &camera,
        &CANVAS,
        &options(Layout::Overlay, false),
    );
    assert_eq!(panes.len(), 1);
    assert_eq!(panes[0].rect.width_px, CANVAS.width_px);
    let v = &panes[0].vertices;
    let joints = input.joint_count() * 6;
    assert_eq!(count(v, INPUT_COLORS.joint), joints);
    assert_eq!(count(v, OUTPUT_COLORS.joint), joints);
    assert!(count(v, INPUT_COLORS.bone) > 0 && count(v, OUTPUT_COLORS.bone) > 0);
}

#[test]
fn side_by_side_splits_the_canvas_input_left_output_right() {
    let (input, output) = tracks();
    let camera = camera_for(Layout::SideBySide, &input, &output);
    let panes = scene_panes(
        Shown {
            track: &input,
            frame: 0,
        },
        Some(Shown {
            track: &output,
            frame: 0,
        }),
        &camera,
        &CANVAS,
        &options(Layout::SideBySide, false),
    );
    assert_eq!(panes.len(), 2);
    assert_eq!(panes[0].rect.x_px, 0.0);
    assert_eq!(panes[1].rect.x_px, 450.0);
    assert_eq!(
        panes[0].rect.width_px + panes[1].rect.width_px,
        CANVAS.width_px
    );
    assert!(count(&panes[0].vertices, INPUT_COLORS.bone) > 0);
    assert_eq!(count(&panes[0].vertices, OUTPUT_COLORS.bone), 0);
    assert!(count(&panes[1].vertices, OUTPUT_COLORS.bone) > 0);
    assert_eq!(count(&panes[1].vertices, INPUT_COLORS.bone), 0);
    // Each pane has its own grid.
    assert!(panes.iter().all(|p| count(&p.vertices, PALETTE.grid) > 0));
}

#[test]
fn side_by_side_without_an_output_keeps_one_full_pane() {
    let (input, _) = tracks();
    let camera = OrbitCamera::framing(&input.bounds, CANVAS.aspect());
    let panes = scene_panes(
        Shown {
            track: &input,
            frame: 0,
        },
        None,
        &camera,
        &CANVAS,
        &options(Layout::SideBySide, false),
    );
    assert_eq!(panes.len(), 1);
    assert_eq!(panes[0].rect.width_px, CANVAS.width_px);
    assert_eq!(
        framing_aspect(Layout::SideBySide, false, &CANVAS),
        CANVAS.aspect()
    );
    assert_eq!(
        framing_aspect(Layout::SideBySide, true, &CANVAS),
        450.0 / 500.0
    );
}

#[test]
fn trails_are_drawn_only_when_asked_one_quad_per_frame_step() {
    let (input, output) = tracks();
    let camera = camera_for(Layout::Overlay, &input, &output);
    let draw = |trails| {
        scene_panes(
            Shown {
                track: &input,
                frame: 0,
            },
            Some(Shown {
                track: &output,
                frame: 0,
            }),
            &camera,
            &CANVAS,
            &options(Layout::Overlay, trails),
        )
        .remove(0)
        .vertices
    };
    let (off, on) = (draw(false), draw(true));
    assert_eq!(count(&off, INPUT_COLORS.trail), 0);
    assert_eq!(
        count(&on, INPUT_COLORS.trail),
        6 * (input.frame_count() - 1)
    );
    assert_eq!(
        count(&on, OUTPUT_COLORS.trail),
        6 * (output.frame_count() - 1)
    );
}

/// sRGB bytes as the e2e pixel check sees them.
fn bytes(c: [f32; 4]) -> [i32; 3] {
    [0, 1, 2].map(|i| (c[i] * 255.0).round() as i32)
}

#[test]
fn every_drawn_colour_is_told_apart_by_the_pixel_check() {
    // tests/e2e/harness.mjs counts a pixel as a colour when every channel
    // is within 40; the canvas has no antialiasing, so a pixel of one colour
    // must miss every other colour's window: more than 40 apart somewhere.
    let colors = [
        ("background", PALETTE.background),
        ("grid", PALETTE.grid),
        ("input bone", INPUT_COLORS.bone),
        ("input joint", INPUT_COLORS.joint),
        ("input trail", INPUT_COLORS.trail),
        ("output bone", OUTPUT_COLORS.bone),
        ("output joint", OUTPUT_COLORS.joint),
        ("output trail", OUTPUT_COLORS.trail),
    ];
    for (i, (na, a)) in colors.iter().enumerate() {
        for (nb, b) in &colors[i + 1..] {
            let (a, b) = (bytes(*a), bytes(*b));
            let gap = (0..3).map(|k| (a[k] - b[k]).abs()).max().unwrap();
            assert!(gap > 40, "{na} {a:?} vs {nb} {b:?}: {gap}");
        }
    }
}

#[test]
fn the_output_frame_is_the_one_at_the_same_time() {
    let (input, mut output) = tracks();
    assert_eq!(output_frame_for(&input, 10, &output), 10);
    output.frame_time_secs = input.frame_time_secs * 2.0;
    assert_eq!(output_frame_for(&input, 10, &output), 5);
    assert_eq!(output_frame_for(&input, 11, &output), 5);
    assert_eq!(
        output_frame_for(&input, 100_000, &output),
        output.frame_count() - 1
    );
}

#[test]
fn layout_names_round_trip() {
    for layout in [Layout::Overlay, Layout::SideBySide] {
        assert_eq!(Layout::parse(layout.name()), Some(layout));
    }
    assert_eq!(Layout::parse("sideways"), None);
}

/// The vertices' x range in NDC for one colour.
fn ndc_x_range(vertices: &[Vertex], color: [f32; 4]) -> (f32, f32) {
    vertices
        .iter()
        .filter(|v| v.color_srgb == color)
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v.position_ndc[0]), hi.max(v.position_ndc[0]))
        })
}

#[test]
fn a_following_camera_keeps_the_figure_centred_as_it_travels() {
    let (input, _) = tracks();
    let camera = OrbitCamera::framing(&input.figure_bounds, CANVAS.aspect());
    let opts = SceneOptions {
        follow: true,
        ..options(Layout::Overlay, false)
    };
    let last = input.frame_count() - 1;
    let centre = |frame| {
        let panes = scene_panes(
            Shown {
                track: &input,
                frame,
            },
            None,
            &camera,
            &CANVAS,
            &opts,
        );
        let (lo, hi) = ndc_x_range(&panes[0].vertices, INPUT_COLORS.bone);
        assert!(
            lo >= -1.0 && hi <= 1.0,
            "frame {frame}: bones {lo}..{hi} leave the view"
        );
        0.5 * (lo + hi)
    };
    let (first, end) = (centre(0), centre(last));
    assert!(
        (first - end).abs() < 0.25,
        "the figure stays near the centre: {first} then {end}"
    );
    // The control: the same camera in world space loses the walker.
    let still = SceneOptions {
        follow: false,
        ..opts
    };
    let panes = scene_panes(
        Shown {
            track: &input,
            frame: last,
        },
        None,
        &camera,
        &CANVAS,
        &still,
    );
    let (lo, hi) = ndc_x_range(&panes[0].vertices, INPUT_COLORS.bone);
    assert!(
        lo > 1.0 || hi < -1.0 || (0.5 * (lo + hi) - first).abs() > 0.5,
        "without following, the walker has moved off: {lo}..{hi}"
    );
}

/// Issue 19: contact markers light the marked joints of both skeletons;
/// the ghost draws under the output in the output's pane, standing on the
/// output's ground point, and nowhere without an output.
#[test]
fn contact_marks_and_the_ghost_draw_where_they_belong() {
    let (input, output) = tracks();
    let ghost_track = output.clone();
    let camera = camera_for(Layout::SideBySide, &input, &output);
    let shown_in = Shown {
        track: &input,
        frame: 5,
    };
    let shown_out = Shown {
        track: &output,
        frame: 5,
    };
    let ghost = Shown {
        track: &ghost_track,
        frame: 40,
    };
    let marked = [input.joint_count() - 1, input.joint_count() - 2];
    let opts = SceneOptions {
        marked_joints: &marked,
        ghost: Some(ghost),
        ..options(Layout::SideBySide, false)
    };
    let panes = scene_panes(shown_in, Some(shown_out), &camera, &CANVAS, &opts);
    assert_eq!(panes.len(), 2);
    // Two marks per skeleton, 6 vertices each.
    for pane in &panes {
        assert_eq!(count(&pane.vertices, CONTACT_COLOR), 2 * 6);
    }
    assert_eq!(
        count(&panes[0].vertices, GHOST_COLORS.joint),
        0,
        "not beside the input"
    );
    let ghost_joints = count(&panes[1].vertices, GHOST_COLORS.joint);
    assert!(ghost_joints >= 6 * 10, "{ghost_joints}");
    // Under the output: every ghost vertex comes before the output's.
    let v = &panes[1].vertices;
    let last_ghost = v
        .iter()
        .rposition(|x| x.color_srgb == GHOST_COLORS.joint)
        .unwrap();
    let first_out = v
        .iter()
        .position(|x| x.color_srgb == OUTPUT_COLORS.bone)
        .unwrap();
    assert!(last_ghost < first_out);
    // No output, no ghost; no marks asked, none drawn.
    let alone = scene_panes(shown_in, None, &camera, &CANVAS, &opts);
    assert_eq!(count(&alone[0].vertices, GHOST_COLORS.joint), 0);
    let plain = scene_panes(
        shown_in,
        Some(shown_out),
        &camera,
        &CANVAS,
        &options(Layout::SideBySide, false),
    );
    assert_eq!(count(&plain[1].vertices, CONTACT_COLOR), 0);
}
