//! The α slider's output on the page's own thread (issue 5: the slider
//! redraws within one frame for a 1,000-frame clip).
//!
//! Before, every α move asked the Worker for the output and waited for its
//! frames (37-74 ms from input to redraw on a 2-core machine, the round
//! trip dominating). Now the Worker sends a (filter, clip) pair's prepared
//! parts once ([`crate::app::protocol::Reply::Prepared`]: the clip's channels
//! and the model's deltas as one Float64Array, the rest as a JSON
//! [`PartsHeader`]), the page rebuilds the `Applied` here
//! ([`crate::filter::Applied::from_parts`]) and each α move runs
//! `Applied::output_into` and the f32 narrowing in the page's wasm, with
//! buffers reused. The frames are exactly the Worker's `apply` reply at the
//! same α (same code, same f64 numbers; tested below), and BVH export still
//! goes through the Worker.

use super::WorkspaceError;
use crate::filter::{Applied, ApplyOptions, PartsHeader, Shaping, SpeedMode};
use crate::motion::frames_f32_into;
use crate::motion::skeleton::Skeleton;
use crate::Error;

/// A rebuilt prepared output and the buffers of its last α.
#[derive(Debug)]
pub struct LocalOutput {
    applied: Applied,
    skeleton: Skeleton,
    default_alpha: f64,
    /// The filter's stored strengths and parts (contacts off).
    default_shaping: Shaping,
    /// The last output's channels (f64, radians) and the same narrowed to
    /// f32 (what the player draws and the Worker would have sent).
    values: Vec<f64>,
    /// The next output's buffer (the previous one's, recycled).
    spare: Vec<f64>,
    frames: Vec<f32>,
    frame_time_secs: f64,
    alpha: f64,
}

impl LocalOutput {
    /// From a `prepared` reply: its `parts` header (JSON text) and values.
    pub fn from_json(header_json: &str, values: &[f64]) -> Result<LocalOutput, Error> {
        let header: PartsHeader =
            serde_json::from_str(header_json).map_err(|e| WorkspaceError::Parts {
                reason: format!("header: {e}"),
            })?;
        LocalOutput::from_parts(&header, values)
    }

    pub fn from_parts(header: &PartsHeader, values: &[f64]) -> Result<LocalOutput, Error> {
        Ok(LocalOutput {
            applied: Applied::from_parts(header, values)?,
            skeleton: header.skeleton.clone(),
            default_alpha: header.spec.default_alpha,
            default_shaping: header.spec.default_shaping(),
            values: Vec::new(),
            spare: Vec::new(),
            frames: Vec::new(),
            frame_time_secs: header.frame_time_secs,
            alpha: f64::NAN,
        })
    }

    /// The output at `alpha` (the filter's default when None): the same
    /// options `Workspace::apply` builds. Returns its frame time; the
    /// frames are then in [`LocalOutput::frames`]. On an error (α out of
    /// range, a non-finite pose) the previous output is kept.
    pub fn compute(
        &mut self,
        alpha: Option<f64>,
        speed: SpeedMode,
        shaping: Option<Shaping>,
    ) -> Result<f64, Error> {
        let options = ApplyOptions {
            alpha: alpha.unwrap_or(self.default_alpha),
            speed,
            shaping: shaping.unwrap_or(self.default_shaping),
        };
        // Into the spare buffer, swapped in on success, so a failed move
        // leaves the last good output (f64 and f32) as it was.
        let frame_time_secs = self.applied.output_into(&options, &mut self.spare)?;
        std::mem::swap(&mut self.values, &mut self.spare);
        frames_f32_into(&self.values, &mut self.frames);
        self.frame_time_secs = frame_time_secs;
        self.alpha = options.alpha;
        Ok(frame_time_secs)
    }

    /// The last output's frames, `frame_count × channel_count` f32.
    pub fn frames(&self) -> &[f32] {
        &self.frames
    }

    /// An order-sensitive sum of the last frames in f64, each value times
    /// `(i mod 7) + 1` for its index `i`, summed in order: the e2e tests
    /// tell outputs apart by it without the page copying the frames out
    /// on every α move.
    pub fn checksum(&self) -> f64 {
        self.frames.iter().enumerate().fold(0.0, |sum, (i, &v)| {
            sum + f64::from(v) * ((i % 7) + 1) as f64
        })
    }

    /// The last output's channels as computed (f64).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    pub fn frame_time_secs(&self) -> f64 {
        self.frame_time_secs
    }

    /// The α of the last output (NaN before the first).
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// The filter's stored strengths and parts, what `compute` uses
    /// without a shaping of its own.
    pub fn default_shaping(&self) -> &Shaping {
        &self.default_shaping
    }

    pub fn channel_count(&self) -> usize {
        self.skeleton.channel_count()
    }

    pub fn frame_count(&self) -> usize {
        self.frames
            .len()
            .checked_div(self.channel_count())
            .unwrap_or(0)
    }

    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::protocol::{Kind, PROTOCOL_VERSION};
    use crate::app::workspace::session::{Bulk, Session};
    use serde_json::Value;

    fn header(kind: &str, id: u64, fields: &str) -> String {
        format!(r#"{{"v":{PROTOCOL_VERSION},"id":{id},"type":"{kind}"{fields}}}"#)
    }

    /// A session with the demo walks, a quickly trained filter `f`, and
    /// the demo run as clip `r`.
    fn session_with_filter() -> Session {
        let mut s = Session::new();
        for (id, name) in [
            ("n", "demo_walk_neutral"),
            ("o", "demo_walk_old"),
            ("r", "demo_run_neutral"),
        ] {
            let fields = format!(r#","clipId":"{id}","name":"{name}","cycles":2"#);
            let out = s.handle_json(&header("demoClip", 1, &fields), None);
            assert_eq!(out.kind, Kind::ClipLoaded, "{}", out.json);
        }
        let train = r#","jobId":"j","clips":[{"clipId":"n","role":"neutral"},{"clipId":"o","role":"styled","attribute":"elderish"}],"params":{"preset":"unified","gpCycles":3,"maxGpRows":60}"#;
        assert_eq!(
            s.handle_json(&header("train", 2, train), None).kind,
            Kind::Progress
        );
        let bytes = loop {
            let out = s.step("j", 50, 0.0).expect("the job runs");
            match out.bulk {
                Bulk::Bytes(b) if out.kind == Kind::Trained => break b,
                _ => assert_eq!(out.kind, Kind::Progress, "{}", out.json),
            }
        };
        let out = s.handle_json(&header("loadFilter", 3, r#","filterId":"f""#), Some(&bytes));
        assert_eq!(out.kind, Kind::FilterLoaded, "{}", out.json);
        s
    }

    /// The `prepared` reply as the page gets it: the parts header's JSON
    /// text and the values.
    fn prepared(s: &mut Session, clip_id: &str) -> (String, Vec<f64>) {
        let out = s.handle_json(
            &header(
                "prepare",
                4,
                &format!(r#","filterId":"f","clipId":"{clip_id}""#),
            ),
            None,
        );
        assert_eq!(out.kind, Kind::Prepared, "{}", out.json);
        let v: Value = serde_json::from_str(&out.json).unwrap();
        assert_eq!(
            (v["filterId"].as_str(), v["clipId"].as_str()),
            (Some("f"), Some(clip_id))
        );
        let Bulk::Values(values) = out.bulk else {
            panic!("prepared carries its values as f64 bulk");
        };
        (
            v["parts"]
                .as_str()
                .expect("parts is the header's JSON text")
                .to_string(),
            values,
        )
    }

    #[test]
    fn the_page_output_equals_the_worker_apply_at_every_alpha_and_speed() {
        let mut s = session_with_filter();
        let (json, values) = prepared(&mut s, "r");
        let mut local = LocalOutput::from_json(&json, &values).unwrap();
        let mut last_frames: Option<Vec<f32>> = None;
        for (alpha, speed) in [
            (0.0, "frameTime"),
            (0.6, "frameTime"),
            (1.0, "keep"),
            (2.5, "resample"),
            (-1.0, "frameTime"),
        ] {
            let fields =
                format!(r#","filterId":"f","clipId":"r","alpha":{alpha},"speed":"{speed}""#);
            let out = s.handle_json(&header("apply", 5, &fields), None);
            assert_eq!(out.kind, Kind::Applied, "{}", out.json);
            let v: Value = serde_json::from_str(&out.json).unwrap();
            let Bulk::Frames(worker_frames) = &out.bulk else {
                panic!("apply carries frames");
            };
            let speed_mode: SpeedMode = serde_json::from_value(Value::from(speed)).unwrap();
            let frame_time = local.compute(Some(alpha), speed_mode, None).unwrap();
            assert_eq!(
                v["frameTimeSecs"].as_f64().unwrap().to_bits(),
                frame_time.to_bits()
            );
            assert_eq!(
                v["frameCount"].as_u64().unwrap() as usize,
                local.frame_count()
            );
            let bits = |f: &[f32]| f.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert!(
                bits(worker_frames) == bits(local.frames()),
                "α {alpha} {speed}: the page's frames are the Worker's, bit for bit"
            );
            // The f64 channels too: the Worker's own workspace output.
            let mut worker_values = Vec::new();
            let ws_time = s_apply_values(&mut s, alpha, speed_mode, &mut worker_values);
            assert_eq!(ws_time.to_bits(), frame_time.to_bits());
            assert!(
                worker_values
                    .iter()
                    .map(|x| x.to_bits())
                    .eq(local.values().iter().map(|x| x.to_bits())),
                "α {alpha} {speed}: the same f64 channels"
            );
            assert_eq!(local.alpha(), alpha);
            if let Some(previous) = &last_frames {
                assert_ne!(previous, local.frames(), "α {alpha}: the output moved");
            }
            last_frames = Some(local.frames().to_vec());
        }
    }

    /// Every control of the page's shaping row (posture, dynamics, a
    /// masked part, contacts kept) gives the Worker's `apply` reply with
    /// the same shaping, bit for bit, and each moves the output.
    #[test]
    fn shaped_outputs_are_the_workers_bit_for_bit() {
        let mut s = session_with_filter();
        let (json, values) = prepared(&mut s, "r");
        let mut local = LocalOutput::from_json(&json, &values).unwrap();
        local
            .compute(Some(1.0), SpeedMode::FrameTime, None)
            .unwrap();
        let plain = local.frames().to_vec();
        let shapings = [
            r#"{"strengths":{"posture":0.0,"dynamics":1.0}}"#,
            r#"{"strengths":{"posture":1.0,"dynamics":2.0}}"#,
            r#"{"parts":{"legs":1.0,"spineHead":1.0,"leftArm":0.0,"rightArm":1.0}}"#,
            r#"{"contacts":"keep"}"#,
        ];
        for text in shapings {
            let shaping: Shaping = serde_json::from_str(text).unwrap();
            local
                .compute(Some(1.0), SpeedMode::FrameTime, Some(shaping))
                .unwrap();
            assert_ne!(local.frames(), plain.as_slice(), "{text} moves the output");
            let fields = format!(
                r#","filterId":"f","clipId":"r","alpha":1,"speed":"frameTime","shaping":{text}"#
            );
            let out = s.handle_json(&header("apply", 6, &fields), None);
            assert_eq!(out.kind, Kind::Applied, "{}", out.json);
            let Bulk::Frames(worker_frames) = &out.bulk else {
                panic!("apply carries frames");
            };
            let bits = |f: &[f32]| f.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert!(
                bits(worker_frames) == bits(local.frames()),
                "{text}: the page's frames are the Worker's, bit for bit"
            );
        }
        // A shaping the Worker cannot read is refused, naming the field.
        let fields = r#","filterId":"f","clipId":"r","alpha":1,"speed":"keep","shaping":{"contacts":"glue"}"#;
        let out = s.handle_json(&header("apply", 7, fields), None);
        assert_eq!(out.kind, Kind::Error);
        assert!(out.json.contains("shaping"), "{}", out.json);
    }

    /// The Worker's f64 output through a workspace that loaded the same
    /// clip and filter (a `Session` only replies with f32 frames).
    fn s_apply_values(s: &mut Session, alpha: f64, speed: SpeedMode, out: &mut Vec<f64>) -> f64 {
        let ws = s.workspace_mut();
        ws.apply_into("f", "r", Some(alpha), speed, None, out)
            .unwrap()
    }

    #[test]
    fn the_checksum_weights_each_frame_value_by_its_index_mod_7() {
        let mut s = session_with_filter();
        let (json, values) = prepared(&mut s, "r");
        let mut local = LocalOutput::from_json(&json, &values).unwrap();
        local.compute(Some(0.5), SpeedMode::Keep, None).unwrap();
        let mut sum = 0.0;
        for (i, &v) in local.frames().iter().enumerate() {
            sum += f64::from(v) * ((i % 7) + 1) as f64;
        }
        assert_eq!(local.checksum().to_bits(), sum.to_bits());
        let at_half = local.checksum();
        local.compute(Some(1.5), SpeedMode::Keep, None).unwrap();
        assert_ne!(local.checksum(), at_half, "another α, another checksum");
    }

    #[test]
    fn an_alpha_out_of_range_is_an_error_and_keeps_the_last_output() {
        let mut s = session_with_filter();
        let (json, values) = prepared(&mut s, "r");
        let mut local = LocalOutput::from_json(&json, &values).unwrap();
        local.compute(None, SpeedMode::FrameTime, None).unwrap();
        let default_alpha = s.workspace().filter("f").unwrap().default_alpha;
        assert_eq!(
            local.alpha(),
            default_alpha,
            "None is the filter's default α"
        );
        let kept = local.frames().to_vec();
        let e = local
            .compute(Some(11.0), SpeedMode::FrameTime, None)
            .unwrap_err();
        assert_eq!(e.code(), "filter.param");
        assert_eq!(local.frames(), kept.as_slice());
        assert_eq!(local.values().len(), kept.len());
        assert_eq!(local.alpha(), default_alpha);
    }

    #[test]
    fn broken_parts_are_errors_with_codes() {
        let mut s = session_with_filter();
        let (json, values) = prepared(&mut s, "r");
        let e = LocalOutput::from_json("{", &values).unwrap_err();
        assert_eq!(e.code(), "workspace.parts");
        let e = LocalOutput::from_json(&json, &values[1..]).unwrap_err();
        assert_eq!(e.code(), "filter.param");
        // An unknown pair is the workspace's error, as for apply.
        let out = s.handle_json(
            &header("prepare", 9, r#","filterId":"f","clipId":"zz""#),
            None,
        );
        assert_eq!(out.kind, Kind::Error);
        assert!(out.json.contains("workspace.unknown_clip"), "{}", out.json);
    }
}
