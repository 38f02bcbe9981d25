//! The page's player: an input clip, an optional filtered output, a camera,
//! a transport, and the wgpu renderer.
//!
//! Clips arrive as a skeleton (JSON: small metadata) and a flat Float32Array
//! of channel values (bulk data, transferred from the Worker). Forward
//! kinematics runs once per clip ([`PoseTrack`]), so drawing a frame is only
//! projection. Everything here converts and delegates: the camera, gestures,
//! transport and layout are pure modules in `render/`, tested natively. JS
//! passes the time (`tick(nowSecs)`); the core reads no clock.
//!
//! JS-facing API (see each method):
//! `setInput(name, skeletonJson, frameTimeSecs, frames)`,
//! `setOutput(skeletonJson, frameTimeSecs, frames)`, `clearOutput()`,
//! `setLayout('overlay'|'side')`, `setTrails(bool)`, `setContactMarkers(bool)`,
//! `setGhost(name, skeletonJson, frameTimeSecs, frames)`, `clearGhost()`,
//! `setGhostVisible(bool)`, `tick(nowSecs)`,
//! `play()`, `pause()`, `stepFrames(n)`, `seekFrame(i)`, `setSpeed(x)`,
//! `setLoop(bool)`, getters `frame`, `frameCount`, `playing`, `speed`,
//! `looping`, `layout`, `hasOutput`, `framesDrawn`, `draws`; pointer input
//! `pointerDown(id, x, y, button, shift)`, `pointerMove(id, x, y)`,
//! `pointerUp(id)`, `wheel(deltaY)`, `resetCamera()` (positions in device
//! pixels relative to the canvas's top left).

use super::js_error;
use crate::filter::contacts::{detect_contacts, FootContacts};
use crate::motion::kinematics::Pose;
use crate::motion::skeleton::Skeleton;
use crate::motion::Clip;
use crate::render::camera::{DragMode, OrbitCamera, PointerGestures};
use crate::render::geometry::{Viewport, LINE_STYLE};
use crate::render::gpu::{BackendChoice, Renderer};
use crate::render::playback::Playback;
use crate::render::scene::{
    figure_bounds, framing_aspect, output_frame_for, scene_bounds, scene_panes, Layout, Pane,
    SceneOptions, Shown,
};
use crate::render::track::PoseTrack;
use js_sys::Float32Array;
use nalgebra::Vector3;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::HtmlCanvasElement;

#[wasm_bindgen]
pub struct Player {
    renderer: Renderer,
    input_name: String,
    input: Option<PoseTrack>,
    output: Option<PoseTrack>,
    /// The last output: its skeleton's JSON (α changes resend the same
    /// skeleton, and skipping the parse keeps `setOutput` cheap) and the
    /// clip and buffers `setOutput` refills in place, so an α change
    /// allocates nothing (see [`OutputBuffers`]).
    output_buffers: Option<OutputBuffers>,
    playback: Playback,
    camera: OrbitCamera,
    /// Once the user orbits, pans or zooms, auto-framing stops until
    /// `resetCamera` or a new input (the camera still follows the figure).
    camera_moved: bool,
    /// The camera's target moves with the figure (`render::scene`).
    follow: bool,
    gestures: PointerGestures,
    layout: Layout,
    trails: bool,
    draw_skeleton: bool,
    /// Animation frames whose picture is on screen: drawn, or the same as
    /// the last drawn one (`framesDrawn`, what tests wait on).
    frames_shown: u32,
    /// Frames actually drawn on the GPU (`draws`).
    draws: u32,
    /// What the last drawn frame drew; None when the surface may no longer
    /// hold it (a new renderer, a skipped or lost frame).
    last_drawn: Option<Vec<Pane>>,
    /// The input clip as given, for its foot contacts (found on the first
    /// draw with markers on).
    input_clip: Option<Clip>,
    /// Per leg, per foot joint, per input frame: in contact
    /// (`filter::contacts::detect_contacts`, as the IK keeps them).
    contacts: Option<Vec<FootContacts>>,
    markers: bool,
    /// A real styled take aligned to the output's frames (`setGhost`).
    ghost: Option<PoseTrack>,
    ghost_name: String,
    ghost_visible: bool,
}

/// A renderer opened on a canvas, not yet in a player: the page opens the
/// WebGPU one while a WebGL2 player already draws on a stacked canvas, then
/// hands it over ([`Player::set_renderer`]).
/// (No methods: the page asks the player it goes into for its backend.)
#[wasm_bindgen]
pub struct GpuRenderer {
    renderer: Renderer,
}

/// Opens the GPU on `canvas` (see [`create_player`] for `backend`).
#[wasm_bindgen(js_name = openRenderer)]
pub async fn open_renderer(
    canvas: HtmlCanvasElement,
    backend: String,
) -> Result<GpuRenderer, JsValue> {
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
    Ok(GpuRenderer { renderer })
}

/// Opens the GPU on `canvas`. `backend` is `"auto"`, `"webgpu"` or `"webgl2"`;
/// `"auto"` asks the browser for one more adapter to detect WebGPU, so a
/// page that already asked for one (www/main.js) names the backend instead.
#[wasm_bindgen(js_name = createPlayer)]
pub async fn create_player(canvas: HtmlCanvasElement, backend: String) -> Result<Player, JsValue> {
    Ok(player_with_renderer(open_renderer(canvas, backend).await?))
}

/// A player drawing with `renderer` (one [`open_renderer`] opened).
#[wasm_bindgen(js_name = playerWithRenderer)]
pub fn player_with_renderer(renderer: GpuRenderer) -> Player {
    let renderer = renderer.renderer;
    let (width, height) = renderer.size();
    let aspect = f64::from(width.max(1)) / f64::from(height.max(1));
    Player {
        renderer,
        input_name: String::new(),
        input: None,
        output: None,
        output_buffers: None,
        playback: Playback::new(0, 1.0 / 30.0),
        camera: OrbitCamera::framing(&Default::default(), aspect),
        camera_moved: false,
        follow: true,
        gestures: PointerGestures::default(),
        layout: Layout::Overlay,
        trails: false,
        draw_skeleton: true,
        frames_shown: 0,
        draws: 0,
        last_drawn: None,
        input_clip: None,
        contacts: None,
        markers: false,
        ghost: None,
        ghost_name: String::new(),
        ghost_visible: true,
    }
}

/// What `setOutput` reuses from one call to the next.
struct OutputBuffers {
    skeleton_json: String,
    /// The output as a clip (its values refilled from the frames).
    clip: Clip,
    /// The frames copied out of JS, before widening to f64.
    frames_f32: Vec<f32>,
    /// Forward kinematics' per-frame scratch.
    pose: Pose,
    /// The track of the previous output, refilled in place.
    spare_track: Option<PoseTrack>,
}

fn parse_skeleton(skeleton_json: &str) -> Result<Skeleton, JsValue> {
    super::from_json("skeleton JSON", skeleton_json)
}

/// Rejects frames that do not fill whole rows of `skeleton`, or a frame
/// time that is not a positive number.
fn check_frames(skeleton: &Skeleton, frame_time_secs: f64, len: usize) -> Result<(), JsValue> {
    let width = skeleton.channel_count();
    if width == 0 || len % width != 0 {
        return Err(js_error(
            "param.invalid",
            &format!("{len} values do not fill rows of {width} channels"),
        ));
    }
    if !(frame_time_secs.is_finite() && frame_time_secs > 0.0) {
        return Err(js_error(
            "param.invalid",
            &format!("frame time {frame_time_secs} s"),
        ));
    }
    Ok(())
}

fn clip_from_parts(
    name: &str,
    skeleton: Skeleton,
    frame_time_secs: f64,
    frames: &[f32],
) -> Result<Clip, JsValue> {
    check_frames(&skeleton, frame_time_secs, frames.len())?;
    Ok(Clip {
        name: name.to_string(),
        skeleton,
        frame_time_secs,
        values: frames.iter().map(|&v| f64::from(v)).collect(),
    })
}

/// A clip from the page's parts and its track (forward kinematics of
/// every frame, once).
fn track_from_parts(
    name: &str,
    skeleton_json: &str,
    frame_time_secs: f64,
    frames: &[f32],
) -> Result<(Clip, PoseTrack), JsValue> {
    let clip = clip_from_parts(
        name,
        parse_skeleton(skeleton_json)?,
        frame_time_secs,
        frames,
    )?;
    let track = PoseTrack::from_clip(&clip);
    Ok((clip, track))
}

impl Player {
    /// [`Player::set_output`] for frames already in wasm memory (the
    /// page's own α output, `super::alpha`): no copy out to JS and back.
    pub(super) fn set_output_frames(
        &mut self,
        skeleton_json: &str,
        frame_time_secs: f64,
        frames: &[f32],
    ) -> Result<u32, JsValue> {
        self.refill_output(skeleton_json, frame_time_secs, frames.len(), |dst| {
            dst.copy_from_slice(frames)
        })
    }

    /// `setOutput`'s work: `fill` writes the `len` f32 frames into the
    /// reused buffer, then FK of every frame into the previous track.
    fn refill_output(
        &mut self,
        skeleton_json: &str,
        frame_time_secs: f64,
        len: usize,
        fill: impl FnOnce(&mut [f32]),
    ) -> Result<u32, JsValue> {
        let mut buffers = match self.output_buffers.take() {
            Some(b) if b.skeleton_json == skeleton_json => b,
            _ => {
                let skeleton = parse_skeleton(skeleton_json)?;
                OutputBuffers {
                    skeleton_json: skeleton_json.to_string(),
                    pose: Pose::with_capacity_for(&skeleton),
                    clip: Clip {
                        name: "output".into(),
                        skeleton,
                        frame_time_secs,
                        values: Vec::new(),
                    },
                    frames_f32: Vec::new(),
                    spare_track: None,
                }
            }
        };
        let checked = check_frames(&buffers.clip.skeleton, frame_time_secs, len);
        if let Err(e) = checked {
            self.output_buffers = Some(buffers);
            return Err(e);
        }
        buffers.frames_f32.resize(len, 0.0);
        fill(&mut buffers.frames_f32);
        buffers.clip.values.clear();
        buffers
            .clip
            .values
            .extend(buffers.frames_f32.iter().map(|&v| f64::from(v)));
        buffers.clip.frame_time_secs = frame_time_secs;
        // Refill the shown track in place, else the one `clearOutput` kept.
        let mut track = match (self.output.take(), buffers.spare_track.take()) {
            (Some(t), _) | (None, Some(t)) => t,
            (None, None) => PoseTrack::from_clip(&Clip {
                values: Vec::new(),
                ..buffers.clip.clone()
            }),
        };
        track.refill(&buffers.clip, &mut buffers.pose);
        let count = track.frame_count() as u32;
        self.output = Some(track);
        self.output_buffers = Some(buffers);
        Ok(count)
    }

    fn viewport(&self) -> Viewport {
        let (width, height) = self.renderer.size();
        Viewport {
            width_px: f64::from(width),
            height_px: f64::from(height),
        }
    }

    /// Draws `input_frame` of the input (and the output at the same time).
    fn render(&mut self, input_frame: usize) -> bool {
        let canvas = self.viewport();
        let panes = match (&self.input, self.draw_skeleton) {
            (Some(input), true) if input.frame_count() > 0 => {
                let output = self.output.as_ref().filter(|o| o.frame_count() > 0);
                if !self.camera_moved {
                    let aspect = framing_aspect(self.layout, output.is_some(), &canvas);
                    let scene = scene_bounds(input, output);
                    self.camera = if self.follow {
                        let mut camera =
                            OrbitCamera::framing(&figure_bounds(input, output), aspect);
                        // Near and far hold the whole path's grid, not
                        // only the figure.
                        camera.scene_radius = camera.scene_radius.max(scene.radius());
                        camera
                    } else {
                        OrbitCamera::framing(&scene, aspect)
                    };
                }
                let shown_out = output.map(|o| Shown {
                    track: o,
                    frame: output_frame_for(input, input_frame, o),
                });
                if self.markers && self.contacts.is_none() {
                    self.contacts = self
                        .input_clip
                        .as_ref()
                        .map(|clip| detect_contacts(clip, &Vector3::y()));
                }
                let mut marked = Vec::new();
                if self.markers {
                    for leg in self.contacts.iter().flatten() {
                        for (k, joint) in leg.chain.foot_joints().enumerate() {
                            if leg.joint_contacts[k].get(input_frame) == Some(&true) {
                                marked.push(joint);
                            }
                        }
                    }
                }
                let ghost = self
                    .ghost
                    .as_ref()
                    .filter(|g| self.ghost_visible && g.frame_count() > 0)
                    .map(|g| Shown {
                        track: g,
                        frame: output_frame_for(input, input_frame, g),
                    });
                let options = SceneOptions {
                    layout: self.layout,
                    trails: self.trails,
                    follow: self.follow,
                    style: &LINE_STYLE,
                    marked_joints: &marked,
                    ghost,
                };
                let shown_in = Shown {
                    track: input,
                    frame: input_frame,
                };
                scene_panes(shown_in, shown_out, &self.camera, &canvas, &options)
            }
            _ => Vec::new(),
        };
        // A picture the canvas already shows is not drawn again: both
        // canvas kinds keep showing their last presented frame, and most
        // animation frames change nothing (a 30 fps clip on a 60 or 120 Hz
        // display, a paused or empty view). Measured on the demo page under
        // swiftshader: redrawing every frame kept 70 % (WebGL2) to 93 %
        // (WebGPU) of two cores busy.
        if self.last_drawn.as_ref() == Some(&panes) {
            self.frames_shown += 1;
            return true;
        }
        let drawn = self.renderer.draw_panes(&panes);
        if drawn {
            self.frames_shown += 1;
            self.draws += 1;
            self.last_drawn = Some(panes);
        } else {
            self.last_drawn = None;
        }
        drawn
    }
}

#[wasm_bindgen]
impl Player {
    /// `"webgpu"` or `"webgl2"`, the backend actually running.
    pub fn backend(&self) -> String {
        self.renderer.backend_name().to_string()
    }

    /// Draws with `renderer` from now on (the WebGPU one, once it opened,
    /// after a WebGL2 start): clips, transport, camera and layout stay;
    /// the previous renderer is dropped, releasing its surface. The next
    /// `resize` sizes it.
    #[wasm_bindgen(js_name = setRenderer)]
    pub fn set_renderer(&mut self, renderer: GpuRenderer) {
        self.renderer = renderer.renderer;
        self.last_drawn = None;
    }

    /// Shows a new input clip (FK of every frame, once); drops any output
    /// (it was filtered from the previous input) and re-enables
    /// auto-framing. Keeps play/pause, loop and speed. Returns the frame
    /// count. `frames` holds `frameCount × channelCount` values, rotations
    /// in radians.
    #[wasm_bindgen(js_name = setInput)]
    pub fn set_input(
        &mut self,
        name: &str,
        skeleton_json: &str,
        frame_time_secs: f64,
        frames: &[f32],
    ) -> Result<u32, JsValue> {
        let (clip, track) = track_from_parts(name, skeleton_json, frame_time_secs, frames)?;
        let count = track.frame_count() as u32;
        self.playback
            .set_clip(track.frame_count(), track.frame_time_secs);
        self.input = Some(track);
        self.input_name = name.to_string();
        self.input_clip = Some(clip);
        self.contacts = None;
        self.clear_ghost();
        self.clear_output();
        self.camera_moved = false;
        Ok(count)
    }

    /// Shows no clip, as a page with none loaded: the last clip on show
    /// was removed from the list. Keeps play/pause, loop and speed for the
    /// next `setInput`; the transport reads 0 frames meanwhile.
    #[wasm_bindgen(js_name = clearInput)]
    pub fn clear_input(&mut self) {
        self.playback.set_clip(0, 1.0 / 30.0);
        self.input = None;
        self.input_name.clear();
        self.input_clip = None;
        self.contacts = None;
        self.clear_ghost();
        self.clear_output();
        self.camera_moved = false;
    }

    /// The first API: `setInput("loaded", ...)`.
    #[wasm_bindgen(js_name = loadClip)]
    pub fn load_clip(
        &mut self,
        skeleton_json: &str,
        frame_time_secs: f64,
        frames: &[f32],
    ) -> Result<u32, JsValue> {
        self.set_input("loaded", skeleton_json, frame_time_secs, frames)
    }

    /// The input's name as given to `setInput`.
    #[wasm_bindgen(getter, js_name = inputName)]
    pub fn input_name(&self) -> String {
        self.input_name.clone()
    }

    /// Replaces only the filtered output (call it on every α change): the
    /// skeleton JSON is parsed only when it differs from the last one, then
    /// FK of every frame into the previous output's buffers (no allocation
    /// once they have the size). `frames` is a Float32Array of
    /// `frameCount × channelCount` values. The output frame shown is the
    /// one at the input frame's time, so a retimed output stays in step.
    /// Returns its frame count.
    #[wasm_bindgen(js_name = setOutput)]
    pub fn set_output(
        &mut self,
        skeleton_json: &str,
        frame_time_secs: f64,
        frames: JsValue,
    ) -> Result<u32, JsValue> {
        let frames: Float32Array = frames
            .dyn_into()
            .map_err(|_| js_error("param.invalid", "setOutput: frames must be a Float32Array"))?;
        let len = frames.length() as usize;
        self.refill_output(skeleton_json, frame_time_secs, len, |dst| {
            frames.copy_to(dst)
        })
    }

    /// Shows the input alone (the output's buffers are kept for the next
    /// `setOutput`).
    #[wasm_bindgen(js_name = clearOutput)]
    pub fn clear_output(&mut self) {
        if let (Some(track), Some(buffers)) = (self.output.take(), self.output_buffers.as_mut()) {
            buffers.spare_track = Some(track);
        }
    }

    #[wasm_bindgen(getter, js_name = hasOutput)]
    pub fn has_output(&self) -> bool {
        self.output.is_some()
    }

    /// `"overlay"` (one view, two colours) or `"side"` (input left, output
    /// right, one shared camera).
    #[wasm_bindgen(js_name = setLayout)]
    pub fn set_layout(&mut self, layout: &str) -> Result<(), JsValue> {
        self.layout = Layout::parse(layout).ok_or_else(|| {
            js_error(
                "param.invalid",
                &format!("layout must be overlay or side, not {layout:?}"),
            )
        })?;
        Ok(())
    }

    #[wasm_bindgen(getter)]
    pub fn layout(&self) -> String {
        self.layout.name().to_string()
    }

    /// Marks each foot joint of the input and the output while it stands
    /// in the input (the contacts the feet control keeps).
    #[wasm_bindgen(js_name = setContactMarkers)]
    pub fn set_contact_markers(&mut self, on: bool) {
        self.markers = on;
    }

    /// A real styled take of the input's content, aligned to the output's
    /// frames (the Worker's `evaluated` reply): drawn faintly under the
    /// output while one is shown. Dropped with the input it was aligned
    /// for. Returns its frame count.
    #[wasm_bindgen(js_name = setGhost)]
    pub fn set_ghost(
        &mut self,
        name: &str,
        skeleton_json: &str,
        frame_time_secs: f64,
        frames: &[f32],
    ) -> Result<u32, JsValue> {
        let (_, track) = track_from_parts(name, skeleton_json, frame_time_secs, frames)?;
        let count = track.frame_count() as u32;
        self.ghost = Some(track);
        self.ghost_name = name.to_string();
        Ok(count)
    }

    #[wasm_bindgen(js_name = clearGhost)]
    pub fn clear_ghost(&mut self) {
        self.ghost = None;
        self.ghost_name.clear();
    }

    /// Shows or hides the ghost (kept either way).
    #[wasm_bindgen(js_name = setGhostVisible)]
    pub fn set_ghost_visible(&mut self, on: bool) {
        self.ghost_visible = on;
    }

    /// The ghost's name ("" without one).
    #[wasm_bindgen(getter, js_name = ghostName)]
    pub fn ghost_name(&self) -> String {
        self.ghost_name.clone()
    }

    /// Root trails on the ground, one per skeleton.
    #[wasm_bindgen(js_name = setTrails)]
    pub fn set_trails(&mut self, on: bool) {
        self.trails = on;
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

    /// Advances the transport to `now_secs` (any monotonic clock, e.g.
    /// `requestAnimationFrame`'s time / 1000) and draws. Returns false when
    /// the surface skipped this frame.
    pub fn tick(&mut self, now_secs: f64) -> bool {
        let frame = self.playback.tick(now_secs);
        self.render(frame)
    }

    /// Draws the frame showing at `time_secs` into the input (looping),
    /// leaving the transport alone.
    pub fn draw(&mut self, time_secs: f64) -> bool {
        let frame = self.input.as_ref().map_or(0, |input| {
            let n = input.frame_count().max(1) as f64;
            let index = (time_secs / input.frame_time_secs).floor().rem_euclid(n);
            if index.is_finite() {
                index as usize
            } else {
                0
            }
        });
        self.render(frame)
    }

    pub fn play(&mut self) {
        self.playback.play();
    }

    pub fn pause(&mut self) {
        self.playback.pause();
    }

    #[wasm_bindgen(getter)]
    pub fn playing(&self) -> bool {
        self.playback.is_playing()
    }

    /// Pauses and moves `delta` frames (negative: back), wrapping when looping.
    #[wasm_bindgen(js_name = stepFrames)]
    pub fn step_frames(&mut self, delta: i32) {
        self.playback.step(i64::from(delta));
    }

    /// Shows input frame `frame` (clamped), as the scrub bar does.
    #[wasm_bindgen(js_name = seekFrame)]
    pub fn seek_frame(&mut self, frame: u32) {
        self.playback.seek_frame(frame as usize);
    }

    /// The input frame on show (0-based).
    #[wasm_bindgen(getter)]
    pub fn frame(&self) -> u32 {
        self.playback.frame() as u32
    }

    #[wasm_bindgen(getter, js_name = frameCount)]
    pub fn frame_count(&self) -> u32 {
        self.playback.frame_count() as u32
    }

    /// Sets the playback rate, clamped to 0.1..4; returns the rate in effect.
    #[wasm_bindgen(js_name = setSpeed)]
    pub fn set_speed(&mut self, speed: f64) -> f64 {
        self.playback.set_speed(speed)
    }

    #[wasm_bindgen(getter)]
    pub fn speed(&self) -> f64 {
        self.playback.speed()
    }

    #[wasm_bindgen(js_name = setLoop)]
    pub fn set_loop(&mut self, looping: bool) {
        self.playback.set_looping(looping);
    }

    #[wasm_bindgen(getter)]
    pub fn looping(&self) -> bool {
        self.playback.is_looping()
    }

    /// A pointer went down on the canvas. Button 0 drags to orbit; other
    /// buttons or shift drag to pan; two touches pinch and pan.
    #[wasm_bindgen(js_name = pointerDown)]
    pub fn pointer_down(&mut self, id: i32, x: f64, y: f64, button: i32, shift: bool) {
        let mode = if button != 0 || shift {
            DragMode::Pan
        } else {
            DragMode::Orbit
        };
        self.gestures.down(id, x, y, mode);
    }

    /// A pointer moved; returns whether the camera changed.
    #[wasm_bindgen(js_name = pointerMove)]
    pub fn pointer_move(&mut self, id: i32, x: f64, y: f64) -> bool {
        let viewport = self.viewport();
        let changed = self.gestures.moved(id, x, y, &mut self.camera, &viewport);
        self.camera_moved |= changed;
        changed
    }

    /// A pointer went up, left, or was cancelled.
    #[wasm_bindgen(js_name = pointerUp)]
    pub fn pointer_up(&mut self, id: i32) {
        self.gestures.up(id);
    }

    /// A wheel turn (`WheelEvent.deltaY` in pixels; positive zooms out).
    pub fn wheel(&mut self, delta_y: f64) {
        self.camera.wheel(delta_y);
        self.camera_moved = true;
    }

    /// Back to auto-framing.
    #[wasm_bindgen(js_name = resetCamera)]
    pub fn reset_camera(&mut self) {
        self.camera_moved = false;
    }

    /// Whether the camera follows the figure (on by default); switching
    /// frames again, since the framed box changes.
    #[wasm_bindgen(js_name = setFollow)]
    pub fn set_follow(&mut self, follow: bool) {
        self.follow = follow;
        self.camera_moved = false;
    }

    #[wasm_bindgen(getter)]
    pub fn follow(&self) -> bool {
        self.follow
    }

    /// Animation frames whose picture is on screen so far, drawn or
    /// unchanged since the last drawn one (tests wait on it: a frame after
    /// a change shows the change).
    #[wasm_bindgen(getter, js_name = framesDrawn)]
    pub fn frames_drawn(&self) -> u32 {
        self.frames_shown
    }

    /// Frames actually drawn on the GPU so far: an unchanged picture is
    /// not drawn again.
    #[wasm_bindgen(getter)]
    pub fn draws(&self) -> u32 {
        self.draws
    }
}
