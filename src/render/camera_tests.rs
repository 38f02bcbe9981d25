use super::*;
use crate::render::geometry::{clip_from_world, project};

fn walker_box() -> Aabb {
    let mut b = Aabb::default();
    b.include(&Point3::new(-30.0, 0.0, -20.0));
    b.include(&Point3::new(30.0, 175.0, 260.0));
    b
}

const VIEW: Viewport = Viewport {
    width_px: 800.0,
    height_px: 500.0,
};

#[test]
fn framing_reproduces_the_auto_framed_camera() {
    let bounds = walker_box();
    let orbit = OrbitCamera::framing(&bounds, VIEW.aspect());
    let framed = frame_camera(&bounds, VIEW.aspect());
    let camera = orbit.camera();
    assert!((camera.eye_world - framed.eye_world).norm() < 1e-9 * orbit.distance);
    assert_eq!(camera.target_world, framed.target_world);
}

#[test]
fn right_and_up_are_an_orthonormal_screen_basis() {
    let mut orbit = OrbitCamera::framing(&walker_box(), 1.5);
    for (yaw, pitch) in [(0.0, 0.0), (1.0, 0.4), (-2.5, -1.2), (3.0, 1.49)] {
        orbit.yaw_rad = yaw;
        orbit.pitch_rad = pitch;
        let (right, up) = orbit.right_up();
        let back = orbit.direction();
        assert!((right.norm() - 1.0).abs() < 1e-12);
        assert!((up.norm() - 1.0).abs() < 1e-12);
        assert!(right.dot(&up).abs() < 1e-12 && right.dot(&back).abs() < 1e-12);
        assert!(right.y.abs() < 1e-12, "right stays level");
        assert!(up.y >= 0.0, "up points up");
    }
}

#[test]
fn orbit_keeps_the_target_and_distance_and_moves_the_eye() {
    let mut orbit = OrbitCamera::framing(&walker_box(), VIEW.aspect());
    let before = orbit.camera();
    orbit.orbit(120.0, -40.0, &VIEW);
    let after = orbit.camera();
    assert_eq!(after.target_world, before.target_world);
    let d = (after.eye_world - after.target_world).norm();
    assert!((d - orbit.distance).abs() < 1e-9 * d);
    assert!((after.eye_world - before.eye_world).norm() > 0.1 * d);
}

#[test]
fn orbit_pitch_stops_short_of_the_poles() {
    let mut orbit = OrbitCamera::framing(&walker_box(), VIEW.aspect());
    orbit.orbit(0.0, 1e6, &VIEW);
    assert_eq!(orbit.pitch_rad, MAX_PITCH_RAD);
    orbit.orbit(0.0, -1e6, &VIEW);
    assert_eq!(orbit.pitch_rad, -MAX_PITCH_RAD);
    orbit.orbit(f64::NAN, 3.0, &VIEW);
    assert!(orbit.yaw_rad.is_finite() && orbit.pitch_rad.is_finite());
}

#[test]
fn pan_moves_the_target_point_with_the_pointer() {
    // The target projects to the view centre; after a pan of (dx, dy)
    // pixels the old target must sit (dx, dy) pixels from the centre, within
    // 1% of the drag (exact at the target's depth up to perspective).
    let mut orbit = OrbitCamera::framing(&walker_box(), VIEW.aspect());
    let old_target = orbit.target_world;
    let (dx, dy) = (60.0, -30.0);
    orbit.pan(dx, dy, &VIEW);
    let m = clip_from_world(&orbit.camera(), VIEW.aspect());
    let ndc = project(&m, &old_target).unwrap();
    let px = (ndc.x * VIEW.width_px / 2.0, -ndc.y * VIEW.height_px / 2.0);
    assert!((px.0 - dx).abs() < 0.01 * dx.abs(), "{px:?}");
    assert!((px.1 - dy).abs() < 0.01 * dy.abs(), "{px:?}");
}

#[test]
fn zoom_scales_the_distance_within_limits() {
    let mut orbit = OrbitCamera::framing(&walker_box(), VIEW.aspect());
    let framed = orbit.distance;
    orbit.zoom(0.5);
    assert!((orbit.distance - 0.5 * framed).abs() < 1e-9 * framed);
    orbit.zoom(1e-9);
    assert!((orbit.distance - MIN_ZOOM * framed).abs() < 1e-9 * framed);
    orbit.zoom(1e9);
    assert!((orbit.distance - MAX_ZOOM * framed).abs() < 1e-9 * framed);
    let d = orbit.distance;
    orbit.zoom(f64::NAN);
    orbit.zoom(-2.0);
    assert_eq!(orbit.distance, d);
}

#[test]
fn wheel_away_zooms_out_and_toward_zooms_in() {
    let mut orbit = OrbitCamera::framing(&walker_box(), VIEW.aspect());
    let d0 = orbit.distance;
    orbit.wheel(100.0);
    assert!(orbit.distance > d0);
    orbit.wheel(-200.0);
    assert!(orbit.distance < d0);
}

#[test]
fn one_pointer_drag_orbits_and_a_pan_drag_pans() {
    let mut orbit = OrbitCamera::framing(&walker_box(), VIEW.aspect());
    let start = orbit;
    let mut gestures = PointerGestures::default();
    assert!(
        !gestures.moved(1, 10.0, 10.0, &mut orbit, &VIEW),
        "hover does nothing"
    );
    gestures.down(1, 100.0, 100.0, DragMode::Orbit);
    assert!(gestures.moved(1, 150.0, 100.0, &mut orbit, &VIEW));
    assert_ne!(orbit.yaw_rad, start.yaw_rad);
    assert_eq!(orbit.target_world, start.target_world);
    gestures.up(1);
    assert_eq!(gestures.active(), 0);

    let turned = orbit;
    gestures.down(2, 0.0, 0.0, DragMode::Pan);
    gestures.moved(2, 30.0, 0.0, &mut orbit, &VIEW);
    assert_eq!(orbit.yaw_rad, turned.yaw_rad);
    assert_ne!(orbit.target_world, turned.target_world);
}

#[test]
fn two_pointers_spreading_apart_zoom_in() {
    let mut orbit = OrbitCamera::framing(&walker_box(), VIEW.aspect());
    let d0 = orbit.distance;
    let mut gestures = PointerGestures::default();
    gestures.down(1, 300.0, 250.0, DragMode::Orbit);
    gestures.down(2, 400.0, 250.0, DragMode::Orbit);
    gestures.down(3, 500.0, 250.0, DragMode::Orbit);
    assert_eq!(gestures.active(), 2, "a third finger is ignored");
    gestures.moved(2, 500.0, 250.0, &mut orbit, &VIEW);
    // The span doubled: half the distance, within the float noise.
    assert!((orbit.distance - 0.5 * d0).abs() < 1e-9 * d0);
    assert_eq!(
        orbit.yaw_rad,
        OrbitCamera::framing(&walker_box(), VIEW.aspect()).yaw_rad
    );
}
