//! The page's player: a clip's poses, a camera, and the wgpu renderer.
//!
//! The clip arrives from the Worker as a skeleton (JSON: small metadata) and
//! a flat Float32Array of channel values (bulk data, transferred). Poses are
//! computed once on load; drawing a frame is then only projection, so the
//! animation loop in JS stays cheap. JS passes the time: the core reads no
//! clock.

use super::js_error;
use crate::kinematics::pose_at;
use crate::motion::Clip;
use crate::render::geometry::{
    frame_camera, frame_vertices, Aabb, PosedSkeleton, Viewport, LINE_STYLE,
};
use crate::render::gpu::{BackendChoice, Renderer};
use crate::skeleton::Skeleton;
use wasm_bindgen::prelude::*;
use web_sys::HtmlCanvasElement;

struct LoadedClip {
    frame_time_secs: f64,
    poses: Vec<PosedSkeleton>,
    /// Over every frame, so the camera stays still while the clip plays.
    bounds: Aabb,
}

#[wasm_bindgen]
pub struct Player {
    renderer: Renderer,
    clip: Option<LoadedClip>,
    draw_skeleton: bool,
    frames_drawn: u32,
}

/// Opens the GPU on `canvas`. `backend` is `"auto"`, `"webgpu"` or `"webgl2"`.
#[wasm_bindgen(js_name = createPlayer)]
pub async fn create_player(canvas: HtmlCanvasElement, backend: String) -> Result<Player, JsValue> {
    let choice = BackendChoice::parse(&backend).ok_or_else(|| {
        js_error(
            "param.invalid",
            &format!("backend must be auto, webgpu or webgl2, not {backend:?}"),
        )
    })?;
    let (width, height) = (canvas.width(), canvas.height());
    let renderer = Renderer::new(wgpu::SurfaceTarget::Canvas(canvas), width, height, choice)
        .await
        .map_err(|e| js_error(e.code(), &e.to_string()))?;
    Ok(Player {
        renderer,
        clip: None,
        draw_skeleton: true,
        frames_drawn: 0,
    })
}

fn clip_from_parts(
    skeleton_json: &str,
    frame_time_secs: f64,
    frames: &[f32],
) -> Result<Clip, JsValue> {
    let skeleton: Skeleton = serde_json::from_str(skeleton_json)
        .map_err(|e| js_error("param.invalid", &format!("skeleton JSON: {e}")))?;
    let width = skeleton.channel_count();
    if width == 0 || frames.len() % width != 0 {
        return Err(js_error(
            "param.invalid",
            &format!(
                "{} values do not fill rows of {width} channels",
                frames.len()
            ),
        ));
    }
    if !(frame_time_secs.is_finite() && frame_time_secs > 0.0) {
        return Err(js_error(
            "param.invalid",
            &format!("frame time {frame_time_secs} s"),
        ));
    }
    Ok(Clip {
        name: "loaded".to_string(),
        skeleton,
        frame_time_secs,
        values: frames.iter().map(|&v| v as f64).collect(),
    })
}

#[wasm_bindgen]
impl Player {
    /// `"webgpu"` or `"webgl2"`, the backend actually running.
    pub fn backend(&self) -> String {
        self.renderer.backend_name().to_string()
    }

    /// Loads a clip; returns its frame count.
    #[wasm_bindgen(js_name = loadClip)]
    pub fn load_clip(
        &mut self,
        skeleton_json: &str,
        frame_time_secs: f64,
        frames: &[f32],
    ) -> Result<u32, JsValue> {
        let clip = clip_from_parts(skeleton_json, frame_time_secs, frames)?;
        let parents: Vec<Option<usize>> = clip.skeleton.joints.iter().map(|j| j.parent).collect();
        let mut bounds = Aabb::default();
        let poses: Vec<PosedSkeleton> = (0..clip.frame_count())
            .map(|f| {
                let pose = pose_at(&clip, f);
                let posed = PosedSkeleton {
                    parents: parents.clone(),
                    joints_world: pose.joint_positions().collect(),
                    end_sites_world: pose.end_site_positions,
                };
                posed.joints_world.iter().for_each(|p| bounds.include(p));
                posed
                    .end_sites_world
                    .iter()
                    .flatten()
                    .for_each(|p| bounds.include(p));
                posed
            })
            .collect();
        let count = poses.len() as u32;
        self.clip = Some(LoadedClip {
            frame_time_secs,
            poses,
            bounds,
        });
        Ok(count)
    }

    /// `false` draws only the background: the e2e suite's negative control.
    #[wasm_bindgen(js_name = setDrawSkeleton)]
    pub fn set_draw_skeleton(&mut self, on: bool) {
        self.draw_skeleton = on;
    }

    /// Follows the canvas's size in device pixels.
    pub fn resize(&mut self, width: u32, height: u32) {
        self.renderer.resize(width, height);
    }

    /// Draws the frame showing at `time_secs` (looping). Returns false when
    /// the surface skipped this frame.
    pub fn draw(&mut self, time_secs: f64) -> bool {
        let (width, height) = self.renderer.size();
        let viewport = Viewport {
            width_px: width as f64,
            height_px: height as f64,
        };
        let vertices = match (&self.clip, self.draw_skeleton) {
            (Some(clip), true) if !clip.poses.is_empty() => {
                let n = clip.poses.len() as f64;
                let index = (time_secs / clip.frame_time_secs).floor().rem_euclid(n);
                let pose = &clip.poses[(index as usize).min(clip.poses.len() - 1)];
                let camera = frame_camera(&clip.bounds, viewport.aspect());
                frame_vertices(pose, &clip.bounds, &camera, &viewport, &LINE_STYLE)
            }
            _ => Vec::new(),
        };
        let drawn = self.renderer.draw(&vertices);
        if drawn {
            self.frames_drawn += 1;
        }
        drawn
    }

    /// Frames presented so far (tests wait on it).
    #[wasm_bindgen(getter, js_name = framesDrawn)]
    pub fn frames_drawn(&self) -> u32 {
        self.frames_drawn
    }
}
