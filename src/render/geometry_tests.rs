use super::*;

fn walker_box() -> Aabb {
    let mut b = Aabb::default();
    b.include(&Point3::new(-30.0, 0.0, -20.0));
    b.include(&Point3::new(30.0, 175.0, 260.0));
    b
}

fn corners(b: &Aabb) -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    for &x in &[b.min.x, b.max.x] {
        for &y in &[b.min.y, b.max.y] {
            for &z in &[b.min.z, b.max.z] {
                out.push(Point3::new(x, y, z));
            }
        }
    }
    out
}

#[test]
fn frame_camera_keeps_every_corner_of_the_bounds_in_view() {
    let bounds = walker_box();
    for aspect in [0.5, 1.0, 1.6, 3.0] {
        let camera = frame_camera(&bounds, aspect);
        let m = clip_from_world(&camera, aspect);
        for corner in corners(&bounds) {
            let ndc = project(&m, &corner).expect("corner in front of the eye");
            assert!(
                ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0,
                "aspect {aspect}: {ndc:?}"
            );
            assert!(ndc.z > 0.0 && ndc.z < 1.0, "depth {}", ndc.z);
        }
    }
}

#[test]
fn frame_camera_fills_a_fair_part_of_the_view() {
    // Too loose a fit would draw a speck; the sphere fit with a 10% margin
    // must reach at least 40% of the half-width on some corner.
    let bounds = walker_box();
    let camera = frame_camera(&bounds, 1.6);
    let m = clip_from_world(&camera, 1.6);
    let reach = corners(&bounds)
        .iter()
        .filter_map(|c| project(&m, c))
        .map(|p| p.x.abs().max(p.y.abs()))
        .fold(0.0, f64::max);
    assert!(reach > 0.4, "reach {reach}");
}

#[test]
fn clip_from_world_maps_the_target_to_the_view_centre() {
    let camera = frame_camera(&walker_box(), 1.3);
    let ndc = project(&clip_from_world(&camera, 1.3), &camera.target_world).unwrap();
    assert!(ndc.x.abs() < 1e-12 && ndc.y.abs() < 1e-12, "{ndc:?}");
}

#[test]
fn project_rejects_points_behind_the_eye() {
    let camera = frame_camera(&walker_box(), 1.0);
    let behind = camera.eye_world + (camera.eye_world - camera.target_world);
    assert_eq!(project(&clip_from_world(&camera, 1.0), &behind), None);
}

#[test]
fn empty_bounds_still_give_a_finite_camera_and_no_grid() {
    let bounds = Aabb::default();
    assert!(bounds.is_empty());
    let camera = frame_camera(&bounds, 1.0);
    assert!(clip_from_world(&camera, 1.0).iter().all(|v| v.is_finite()));
    assert!(ground_grid(&bounds).is_empty());
}

#[test]
fn aabb_ignores_non_finite_points() {
    let mut b = Aabb::default();
    b.include(&Point3::new(f64::NAN, 0.0, 0.0));
    assert!(b.is_empty());
    b.include(&Point3::new(1.0, 2.0, 3.0));
    assert_eq!(b.min, b.max);
}

#[test]
fn bone_segments_join_children_to_parents_and_end_sites() {
    let parents = [None, Some(0), Some(1)];
    let joints = [
        Point3::origin(),
        Point3::new(0.0, 1.0, 0.0),
        Point3::new(0.0, 2.0, 0.0),
    ];
    let ends = [None, None, Some(Point3::new(0.0, 3.0, 0.0))];
    let segments = bone_segments(&parents, &joints, &ends);
    assert_eq!(
        segments,
        vec![
            [joints[0], joints[1]],
            [joints[1], joints[2]],
            [joints[2], Point3::new(0.0, 3.0, 0.0)],
        ]
    );
}

#[test]
fn bone_segments_skip_out_of_range_parents() {
    let segments = bone_segments(&[Some(7)], &[Point3::origin()], &[None]);
    assert!(segments.is_empty());
}

/// A camera on +Z looking at the origin, so world X is screen right.
fn front_camera() -> Camera {
    Camera {
        eye_world: Point3::new(0.0, 0.0, 10.0),
        target_world: Point3::origin(),
        fov_y_rad: 0.8,
        near: 0.1,
        far: 100.0,
    }
}

#[test]
fn segment_quad_is_the_requested_pixel_width_with_square_caps() {
    let viewport = Viewport {
        width_px: 800.0,
        height_px: 400.0,
    };
    let m = clip_from_world(&front_camera(), viewport.aspect());
    let a = Point3::new(-1.0, 0.0, 0.0);
    let b = Point3::new(1.0, 0.0, 0.0);
    let mut out = Vec::new();
    push_segment_quads(&mut out, &[[a, b]], &m, &viewport, 6.0, PALETTE.bone);
    assert_eq!(out.len(), 6);
    let ys: Vec<f64> = out.iter().map(|v| v.position_ndc[1] as f64).collect();
    let height_px = (ys.iter().cloned().fold(f64::MIN, f64::max)
        - ys.iter().cloned().fold(f64::MAX, f64::min))
        * viewport.height_px
        / 2.0;
    assert!((height_px - 6.0).abs() < 1e-3, "height {height_px}px");
    let xs: Vec<f64> = out.iter().map(|v| v.position_ndc[0] as f64).collect();
    let width_px = (xs.iter().cloned().fold(f64::MIN, f64::max)
        - xs.iter().cloned().fold(f64::MAX, f64::min))
        * viewport.width_px
        / 2.0;
    let ax = project(&m, &a).unwrap().x;
    let bx = project(&m, &b).unwrap().x;
    let length_px = (bx - ax) * viewport.width_px / 2.0;
    assert!(
        (width_px - (length_px + 6.0)).abs() < 1e-3,
        "{width_px} vs {length_px}"
    );
    assert!(out.iter().all(|v| v.color_srgb == PALETTE.bone));
}

#[test]
fn segment_seen_end_on_becomes_a_square() {
    let viewport = Viewport {
        width_px: 500.0,
        height_px: 500.0,
    };
    let m = clip_from_world(&front_camera(), 1.0);
    let p = Point3::new(0.5, 0.5, 0.0);
    let q = Point3::new(0.5, 0.5, -3.0);
    let mut out = Vec::new();
    // Both ends project to different depths but (nearly) the same pixel.
    push_segment_quads(&mut out, &[[p, p]], &m, &viewport, 4.0, PALETTE.bone);
    assert_eq!(out.len(), 6);
    assert!(out
        .iter()
        .all(|v| v.position_ndc.iter().all(|c| c.is_finite())));
    let mut far = Vec::new();
    push_segment_quads(&mut far, &[[p, q]], &m, &viewport, 4.0, PALETTE.bone);
    assert_eq!(far.len(), 6);
}

#[test]
fn point_squares_have_the_requested_side() {
    let viewport = Viewport {
        width_px: 640.0,
        height_px: 480.0,
    };
    let m = clip_from_world(&front_camera(), viewport.aspect());
    let mut out = Vec::new();
    push_point_squares(
        &mut out,
        &[Point3::origin()],
        &m,
        &viewport,
        10.0,
        PALETTE.joint,
    );
    assert_eq!(out.len(), 6);
    let xs: Vec<f32> = out.iter().map(|v| v.position_ndc[0]).collect();
    let side_px = (xs.iter().cloned().fold(f32::MIN, f32::max)
        - xs.iter().cloned().fold(f32::MAX, f32::min)) as f64
        * viewport.width_px
        / 2.0;
    assert!((side_px - 10.0).abs() < 1e-3, "side {side_px}");
}

#[test]
fn grid_spacing_is_a_one_two_five_step() {
    assert_eq!(grid_spacing(80.0), 10.0);
    assert_eq!(grid_spacing(100.0), 20.0);
    assert_eq!(grid_spacing(300.0), 50.0);
    assert_eq!(grid_spacing(2.0), 0.5);
}

#[test]
fn ground_grid_lies_on_the_lowest_plane_and_covers_the_footprint() {
    let bounds = walker_box();
    let lines = ground_grid(&bounds);
    assert!(lines.len() >= 4);
    assert!(lines.iter().flatten().all(|p| p.y == bounds.min.y));
    let min_x = lines.iter().flatten().map(|p| p.x).fold(f64::MAX, f64::min);
    let max_z = lines.iter().flatten().map(|p| p.z).fold(f64::MIN, f64::max);
    assert!(min_x < bounds.min.x && max_z > bounds.max.z);
}

#[test]
fn frame_vertices_draw_grid_then_bones_then_joints() {
    let pose = PosedSkeleton {
        parents: vec![None, Some(0)],
        joints_world: vec![Point3::new(0.0, 90.0, 0.0), Point3::new(0.0, 150.0, 0.0)],
        end_sites_world: vec![None, Some(Point3::new(0.0, 170.0, 0.0))],
    };
    let mut bounds = Aabb::default();
    for p in &pose.joints_world {
        bounds.include(p);
    }
    bounds.include(&Point3::new(0.0, 0.0, 0.0));
    let viewport = Viewport {
        width_px: 640.0,
        height_px: 480.0,
    };
    let camera = frame_camera(&bounds, viewport.aspect());
    let v = frame_vertices(&pose, &bounds, &camera, &viewport, &LINE_STYLE);
    let grid = ground_grid(&bounds).len() * 6;
    assert_eq!(v.len(), grid + 2 * 6 + 2 * 6);
    assert!(v[..grid].iter().all(|x| x.color_srgb == PALETTE.grid));
    assert!(v[grid..grid + 12]
        .iter()
        .all(|x| x.color_srgb == PALETTE.bone));
    assert!(v[grid + 12..].iter().all(|x| x.color_srgb == PALETTE.joint));
}

#[test]
fn every_demo_frame_draws_its_bones_inside_the_view() {
    use crate::app::demo::{demo_clip, DEMO_CATALOG};
    use crate::motion::kinematics::pose_at;
    let viewport = Viewport {
        width_px: 960.0,
        height_px: 540.0,
    };
    for (content, style) in DEMO_CATALOG {
        let clip = demo_clip(content, style, 2);
        let parents: Vec<_> = clip.skeleton.joints.iter().map(|j| j.parent).collect();
        let poses: Vec<PosedSkeleton> = (0..clip.frame_count())
            .map(|f| {
                let pose = pose_at(&clip, f);
                PosedSkeleton {
                    parents: parents.clone(),
                    joints_world: pose.joint_positions().collect(),
                    end_sites_world: pose.end_site_positions,
                }
            })
            .collect();
        let mut bounds = Aabb::default();
        for p in &poses {
            p.joints_world
                .iter()
                .chain(p.end_sites_world.iter().flatten())
                .for_each(|q| bounds.include(q));
        }
        let camera = frame_camera(&bounds, viewport.aspect());
        for (f, pose) in poses.iter().enumerate() {
            let v = frame_vertices(pose, &bounds, &camera, &viewport, &LINE_STYLE);
            let skeleton: Vec<_> = v.iter().filter(|x| x.color_srgb != PALETTE.grid).collect();
            // 20 bones + 5 end sites (head, hands, toes), each a quad; 21 joint squares.
            assert_eq!(skeleton.len(), (20 + 5 + 21) * 6, "{} frame {f}", clip.name);
            // Caps and squares may poke out by a few pixels: allow 2%.
            assert!(
                skeleton
                    .iter()
                    .all(|x| x.position_ndc[0].abs() <= 1.02 && x.position_ndc[1].abs() <= 1.02),
                "{} frame {f} leaves the view",
                clip.name
            );
        }
    }
}
