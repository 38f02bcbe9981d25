//! The preview's transport: play, pause, step, scrub, loop and speed, as a
//! pure state machine. JS passes the time (`tick(now_secs)`); the core reads
//! no clock.

/// Slowest and fastest playback rates the page offers.
pub const MIN_SPEED: f64 = 0.1;
pub const MAX_SPEED: f64 = 4.0;
/// The longest wall-clock step one tick may advance: a tab that slept for a
/// minute should resume where it was, not jump far ahead.
const MAX_TICK_SECS: f64 = 0.25;

#[derive(Clone, Debug, PartialEq)]
pub struct Playback {
    frame_count: usize,
    frame_time_secs: f64,
    /// Fractional frame position in `[0, frame_count)`.
    position_frames: f64,
    playing: bool,
    looping: bool,
    speed: f64,
    last_now_secs: Option<f64>,
}

impl Playback {
    /// Playing from frame 0, looping, at 1x.
    pub fn new(frame_count: usize, frame_time_secs: f64) -> Playback {
        Playback {
            frame_count,
            frame_time_secs: if frame_time_secs.is_finite() && frame_time_secs > 0.0 {
                frame_time_secs
            } else {
                1.0 / 30.0
            },
            position_frames: 0.0,
            playing: true,
            looping: true,
            speed: 1.0,
            last_now_secs: None,
        }
    }

    /// Keeps the position (clamped) when a clip of another length replaces
    /// the current one.
    pub fn set_clip(&mut self, frame_count: usize, frame_time_secs: f64) {
        let keep = self.clone();
        *self = Playback::new(frame_count, frame_time_secs);
        self.playing = keep.playing;
        self.looping = keep.looping;
        self.speed = keep.speed;
        self.seek_frame(keep.frame());
    }

    pub fn frame_count(&self) -> usize {
        self.frame_count
    }

    /// The frame on show.
    pub fn frame(&self) -> usize {
        // The epsilon keeps a sum of tick steps that lands a hair under a
        // whole frame (float noise) on that frame.
        ((self.position_frames + 1e-9).max(0.0) as usize).min(self.frame_count.saturating_sub(1))
    }

    /// Seconds into the clip of the frame on show.
    pub fn time_secs(&self) -> f64 {
        self.frame() as f64 * self.frame_time_secs
    }

    pub fn is_playing(&self) -> bool {
        self.playing
    }

    pub fn is_looping(&self) -> bool {
        self.looping
    }

    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Advances by the wall-clock time since the previous tick, times the
    /// speed. At the end a looping clip wraps; otherwise it stops on the
    /// last frame. Returns the frame on show.
    pub fn tick(&mut self, now_secs: f64) -> usize {
        if !now_secs.is_finite() {
            return self.frame();
        }
        let elapsed = self
            .last_now_secs
            .map_or(0.0, |last| (now_secs - last).clamp(0.0, MAX_TICK_SECS));
        self.last_now_secs = Some(now_secs);
        if self.playing && self.frame_count > 0 {
            let n = self.frame_count as f64;
            let next = self.position_frames + elapsed * self.speed / self.frame_time_secs;
            if self.looping {
                self.position_frames = next.rem_euclid(n);
            } else if next >= n - 1.0 {
                self.position_frames = n - 1.0;
                self.playing = false;
            } else {
                self.position_frames = next;
            }
        }
        self.frame()
    }

    /// Plays; at the last frame of a non-looping clip, from the start.
    pub fn play(&mut self) {
        if !self.looping && self.frame() + 1 >= self.frame_count {
            self.position_frames = 0.0;
        }
        self.playing = true;
    }

    pub fn pause(&mut self) {
        self.playing = false;
    }

    pub fn set_looping(&mut self, looping: bool) {
        self.looping = looping;
    }

    /// Sets the rate, clamped to `MIN_SPEED..=MAX_SPEED`; returns the rate
    /// in effect (a non-finite request changes nothing).
    pub fn set_speed(&mut self, speed: f64) -> f64 {
        if speed.is_finite() {
            self.speed = speed.clamp(MIN_SPEED, MAX_SPEED);
        }
        self.speed
    }

    /// Shows frame `frame` (clamped), as a scrub bar does; playing goes on
    /// from there if it was playing.
    pub fn seek_frame(&mut self, frame: usize) {
        self.position_frames = frame.min(self.frame_count.saturating_sub(1)) as f64;
    }

    /// Pauses and moves by `delta` frames, wrapping when looping.
    pub fn step(&mut self, delta: i64) {
        self.playing = false;
        if self.frame_count == 0 {
            return;
        }
        let n = self.frame_count as i64;
        let target = self.frame() as i64 + delta;
        let frame = if self.looping {
            target.rem_euclid(n)
        } else {
            target.clamp(0, n - 1)
        };
        self.position_frames = frame as f64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FT: f64 = 1.0 / 30.0;

    /// Ticks every 1/60 s for `secs` seconds starting at `t0`; returns the end time.
    fn run(p: &mut Playback, t0: f64, secs: f64) -> f64 {
        let steps = (secs * 60.0).round() as usize;
        for i in 0..=steps {
            p.tick(t0 + i as f64 / 60.0);
        }
        t0 + steps as f64 / 60.0
    }

    #[test]
    fn playing_at_1x_advances_one_frame_per_frame_time() {
        let mut p = Playback::new(100, FT);
        run(&mut p, 10.0, 1.0);
        assert_eq!(p.frame(), 30);
    }

    #[test]
    fn speed_scales_the_advance_and_is_clamped() {
        let mut p = Playback::new(1000, FT);
        assert_eq!(p.set_speed(2.0), 2.0);
        run(&mut p, 0.0, 1.0);
        assert_eq!(p.frame(), 60);
        assert_eq!(p.set_speed(100.0), MAX_SPEED);
        assert_eq!(p.set_speed(0.0), MIN_SPEED);
        assert_eq!(p.set_speed(f64::NAN), MIN_SPEED);
    }

    #[test]
    fn looping_wraps_and_not_looping_stops_on_the_last_frame() {
        let mut p = Playback::new(20, FT);
        run(&mut p, 0.0, 1.0);
        assert_eq!(p.frame(), 10, "30 frames into a 20-frame loop");
        let mut q = Playback::new(20, FT);
        q.set_looping(false);
        run(&mut q, 0.0, 1.0);
        assert_eq!(q.frame(), 19);
        assert!(!q.is_playing());
        q.play();
        assert_eq!(q.frame(), 0, "play at the end restarts");
    }

    #[test]
    fn pause_stops_the_frame_and_resuming_does_not_jump() {
        let mut p = Playback::new(300, FT);
        let t = run(&mut p, 0.0, 0.5);
        p.pause();
        let frozen = p.frame();
        let t = run(&mut p, t, 2.0);
        assert_eq!(p.frame(), frozen);
        p.play();
        run(&mut p, t, 0.1);
        assert_eq!(p.frame(), frozen + 3);
    }

    #[test]
    fn a_long_gap_between_ticks_advances_at_most_a_quarter_second() {
        let mut p = Playback::new(1000, FT);
        p.tick(0.0);
        p.tick(60.0);
        assert_eq!(p.frame(), (MAX_TICK_SECS / FT).floor() as usize);
        p.tick(f64::NAN);
        p.tick(30.0);
        assert_eq!(p.frame(), 7, "time going backwards advances nothing");
    }

    #[test]
    fn seek_clamps_and_step_pauses_and_wraps() {
        let mut p = Playback::new(10, FT);
        p.seek_frame(42);
        assert_eq!(p.frame(), 9);
        assert!(p.is_playing());
        p.step(1);
        assert_eq!(p.frame(), 0);
        assert!(!p.is_playing());
        p.step(-3);
        assert_eq!(p.frame(), 7);
        p.set_looping(false);
        p.step(100);
        assert_eq!(p.frame(), 9);
        assert!((p.time_secs() - 9.0 * FT).abs() < 1e-12);
    }

    #[test]
    fn replacing_the_clip_keeps_state_and_clamps_the_frame() {
        let mut p = Playback::new(100, FT);
        p.seek_frame(80);
        p.pause();
        p.set_speed(0.5);
        p.set_clip(50, FT);
        assert_eq!(p.frame(), 49);
        assert!(!p.is_playing());
        assert_eq!(p.speed(), 0.5);
        let mut empty = Playback::new(0, FT);
        assert_eq!(empty.tick(1.0), 0);
        empty.step(3);
        assert_eq!(empty.frame(), 0);
    }
}
