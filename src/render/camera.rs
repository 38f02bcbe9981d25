//! The preview's orbit camera and the pointer gestures that drive it: pure
//! maths, so a drag's effect is tested natively and the page only forwards
//! pointer events.
//!
//! The eye sits at `target + distance * d(yaw, pitch)` with
//! `d = (cos pitch sin yaw, sin pitch, cos pitch cos yaw)` (Y up; yaw 0
//! looks from +Z). Dragging one pointer orbits, a right/middle-button or
//! shift drag pans, two touches pinch to zoom and pan by their midpoint, the
//! wheel zooms.

use super::geometry::{frame_camera, Aabb, Camera, Viewport};
use nalgebra::{Point2, Point3, Vector3};

/// Radians of orbit per pixel of drag, scaled by the viewport height so a
/// drag across the whole view turns the camera about half a turn.
const ORBIT_RAD_PER_VIEW_HEIGHT: f64 = std::f64::consts::PI;
/// Just short of straight up or down, where `look_at` loses its up vector.
const MAX_PITCH_RAD: f64 = 1.5;
/// Zoom range relative to the auto-framed distance.
const MIN_ZOOM: f64 = 0.05;
const MAX_ZOOM: f64 = 20.0;
/// Wheel zoom: `factor = exp(delta_px * WHEEL_ZOOM_PER_PX)`.
const WHEEL_ZOOM_PER_PX: f64 = 0.0015;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    pub target_world: Point3<f64>,
    pub yaw_rad: f64,
    pub pitch_rad: f64,
    pub distance: f64,
    pub fov_y_rad: f64,
    /// Radius of the framed scene: sets near/far and the zoom limits.
    pub scene_radius: f64,
    /// The distance auto-framing chose.
    pub framed_distance: f64,
}

impl OrbitCamera {
    /// The auto-framed view of `bounds` ([`frame_camera`]) as an orbit.
    pub fn framing(bounds: &Aabb, aspect: f64) -> OrbitCamera {
        let camera = frame_camera(bounds, aspect);
        let offset = camera.eye_world - camera.target_world;
        let distance = offset.norm();
        let radius = if bounds.is_empty() {
            1.0
        } else {
            bounds.radius().max(1e-3)
        };
        OrbitCamera {
            target_world: camera.target_world,
            yaw_rad: offset.x.atan2(offset.z),
            pitch_rad: (offset.y / distance).clamp(-1.0, 1.0).asin(),
            distance,
            fov_y_rad: camera.fov_y_rad,
            scene_radius: radius,
            framed_distance: distance,
        }
    }

    /// Unit vector from the target to the eye.
    pub fn direction(&self) -> Vector3<f64> {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        Vector3::new(cp * sy, sp, cp * cy)
    }

    /// Screen right and up in world space.
    pub fn right_up(&self) -> (Vector3<f64>, Vector3<f64>) {
        let back = self.direction();
        let right = Vector3::y().cross(&back).normalize();
        (right, back.cross(&right))
    }

    /// The camera the geometry code projects with. Near and far bracket the
    /// scene sphere so depth precision is spent where the skeleton is.
    pub fn camera(&self) -> Camera {
        let r = self.scene_radius;
        let d = self.distance;
        Camera {
            eye_world: self.target_world + self.direction() * d,
            target_world: self.target_world,
            fov_y_rad: self.fov_y_rad,
            near: (d - 4.0 * r).max(d * 0.01),
            far: d + 4.0 * r,
        }
    }

    /// Turns the eye around the target by a drag of `dx_px`, `dy_px`
    /// (screen pixels, y down): dragging right swings the scene right,
    /// dragging down looks from higher up.
    pub fn orbit(&mut self, dx_px: f64, dy_px: f64, viewport: &Viewport) {
        let per_px = ORBIT_RAD_PER_VIEW_HEIGHT / viewport.height_px.max(1.0);
        if dx_px.is_finite() && dy_px.is_finite() {
            self.yaw_rad -= dx_px * per_px;
            self.pitch_rad = (self.pitch_rad + dy_px * per_px).clamp(-MAX_PITCH_RAD, MAX_PITCH_RAD);
        }
    }

    /// Moves the target so the point under the pointer follows it (exact at
    /// the target's depth).
    pub fn pan(&mut self, dx_px: f64, dy_px: f64, viewport: &Viewport) {
        if !(dx_px.is_finite() && dy_px.is_finite()) {
            return;
        }
        let world_per_px =
            2.0 * self.distance * (self.fov_y_rad / 2.0).tan() / viewport.height_px.max(1.0);
        let (right, up) = self.right_up();
        self.target_world += (-right * dx_px + up * dy_px) * world_per_px;
    }

    /// Multiplies the distance by `factor` (below 1 comes closer), within
    /// the zoom limits.
    pub fn zoom(&mut self, factor: f64) {
        if factor.is_finite() && factor > 0.0 {
            let lo = self.framed_distance * MIN_ZOOM;
            let hi = self.framed_distance * MAX_ZOOM;
            self.distance = (self.distance * factor).clamp(lo, hi);
        }
    }

    /// A wheel turn of `delta_y_px` (positive: away from the user, zoom out).
    pub fn wheel(&mut self, delta_y_px: f64) {
        self.zoom((delta_y_px.clamp(-500.0, 500.0) * WHEEL_ZOOM_PER_PX).exp());
    }
}

/// Which gesture a single pointer performs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DragMode {
    Orbit,
    Pan,
}

/// The pointers currently down, by pointer id, with their last positions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointerGestures {
    pointers: Vec<(i32, Point2<f64>, DragMode)>,
}

impl PointerGestures {
    pub fn active(&self) -> usize {
        self.pointers.len()
    }

    /// A pointer went down at `x, y` (CSS or device pixels, as long as the
    /// viewport uses the same).
    pub fn down(&mut self, id: i32, x: f64, y: f64, mode: DragMode) {
        self.pointers.retain(|(p, _, _)| *p != id);
        // A third finger is ignored: two define pinch and pan completely.
        if self.pointers.len() < 2 {
            self.pointers.push((id, Point2::new(x, y), mode));
        }
    }

    pub fn up(&mut self, id: i32) {
        self.pointers.retain(|(p, _, _)| *p != id);
    }

    /// A pointer moved; updates `camera` and returns whether it changed.
    /// Moves of pointers that are not down (hover) do nothing.
    pub fn moved(
        &mut self,
        id: i32,
        x: f64,
        y: f64,
        camera: &mut OrbitCamera,
        viewport: &Viewport,
    ) -> bool {
        let new = Point2::new(x, y);
        if !(x.is_finite() && y.is_finite()) {
            return false;
        }
        let Some(index) = self.pointers.iter().position(|(p, _, _)| *p == id) else {
            return false;
        };
        let old = self.pointers[index].1;
        match self.pointers.len() {
            1 => {
                let d = new - old;
                match self.pointers[index].2 {
                    DragMode::Orbit => camera.orbit(d.x, d.y, viewport),
                    DragMode::Pan => camera.pan(d.x, d.y, viewport),
                }
            }
            _ => {
                let other = self.pointers[1 - index].1;
                let (old_span, new_span) = ((old - other).norm(), (new - other).norm());
                if old_span > 1.0 && new_span > 1.0 {
                    camera.zoom(old_span / new_span);
                }
                // The midpoint moves by half the moving finger's step.
                let d = (new - old) * 0.5;
                camera.pan(d.x, d.y, viewport);
            }
        }
        self.pointers[index].1 = new;
        true
    }
}

#[cfg(test)]
#[path = "camera_tests.rs"]
mod tests;
