//! The bookkeeping of the page's α path (issue 5, issue 18): which
//! (filter, clip) pair the page holds a prepared output of, whether that
//! output is on show, which pair the Worker is preparing, and whether an
//! Apply is in flight with another one asked for meanwhile.
//!
//! The page holds the prepared output itself (a `web::AlphaOutput`, one
//! wasm handle) and draws it; this model decides when it is still the
//! pair asked for, when it must go, and when Apply runs again. Pure Rust,
//! ids only; used by [`crate::app::page_model`].
//!
//! A pair is told by ids, and a filter listed again under its id (a
//! retrain) or a clip leaving the list ends whatever the page holds or is
//! preparing of it: the bytes behind the id changed.

#[derive(Clone, Debug, PartialEq, Eq)]
struct Pair {
    filter_id: String,
    clip_id: String,
}

impl Pair {
    fn new(filter_id: &str, clip_id: &str) -> Pair {
        Pair {
            filter_id: filter_id.to_string(),
            clip_id: clip_id.to_string(),
        }
    }

    fn is(&self, filter_id: &str, clip_id: &str) -> bool {
        self.filter_id == filter_id && self.clip_id == clip_id
    }
}

/// What the page must do with the output it holds after a filter or clip
/// changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dropped {
    /// Nothing of it was held.
    Nothing,
    /// Free the held output; it was not on show.
    Hidden,
    /// Free it and take it off the player.
    Shown,
}

#[derive(Clone, Debug, Default)]
pub struct AlphaPath {
    prepared: Option<Pair>,
    /// The held output is in the player (the page's "output" view).
    shown: bool,
    /// Asked of the Worker, not yet come.
    preparing: Option<Pair>,
    in_flight: bool,
    /// An Apply or a move came while one was in flight: run again.
    dirty: bool,
}

impl AlphaPath {
    pub fn is_prepared(&self, filter_id: &str, clip_id: &str) -> bool {
        self.prepared
            .as_ref()
            .is_some_and(|p| p.is(filter_id, clip_id))
    }

    /// The held output is of filter `filter_id` (a newly chosen filter's
    /// stored strengths go on the controls, not a re-prepared one's).
    pub fn prepared_filter_is(&self, filter_id: &str) -> bool {
        self.prepared
            .as_ref()
            .is_some_and(|p| p.filter_id == filter_id)
    }

    pub fn prepared_clip(&self) -> Option<&str> {
        self.prepared.as_ref().map(|p| p.clip_id.as_str())
    }

    pub fn output_shown(&self) -> bool {
        self.shown && self.prepared.is_some()
    }

    pub fn in_flight(&self) -> bool {
        self.in_flight
    }

    /// An Apply begins; false while one is in flight (it runs again once
    /// that one ends, with the controls as they are then).
    pub fn begin(&mut self) -> bool {
        if self.in_flight {
            self.dirty = true;
            return false;
        }
        self.in_flight = true;
        true
    }

    /// The Apply in flight ended; true when it must run again.
    pub fn end(&mut self) -> bool {
        self.in_flight = false;
        std::mem::take(&mut self.dirty)
    }

    /// The Worker is asked to prepare the pair.
    pub fn preparing(&mut self, filter_id: &str, clip_id: &str) {
        self.preparing = Some(Pair::new(filter_id, clip_id));
    }

    /// The pair's parts came and the page built its output: the one held
    /// before goes (off the player too: a freed pair's output must not
    /// stay drawn with nothing behind it). True when the new one is held;
    /// false when its filter was listed again or its clip left meanwhile,
    /// and the page frees it too.
    pub fn came(&mut self, filter_id: &str, clip_id: &str) -> bool {
        let wanted = self
            .preparing
            .take()
            .is_some_and(|p| p.is(filter_id, clip_id));
        self.shown = false;
        self.prepared = wanted.then(|| Pair::new(filter_id, clip_id));
        wanted
    }

    /// After the parts came: whether the asked pair's output goes on show,
    /// with `now` the pair the controls choose now. Not once another pair
    /// is chosen; the same clip with another (or a retrained) filter is
    /// applied next (Apply runs again); a clip picked meanwhile waits for
    /// Apply or an α move.
    pub fn settle(&mut self, filter_id: &str, clip_id: &str, now: Option<(&str, &str)>) -> bool {
        let same = now == Some((filter_id, clip_id)) && self.is_prepared(filter_id, clip_id);
        if !same && now.is_some_and(|(_, clip)| clip == clip_id) {
            self.dirty = true;
        }
        same
    }

    /// The held output went into the player.
    pub fn show(&mut self) {
        self.shown = self.prepared.is_some();
    }

    /// The player shows something else (another input, the paper grid).
    pub fn hide(&mut self) {
        self.shown = false;
    }

    /// Filter `filter_id` was listed again (retrained) or left the menu.
    pub fn drop_filter(&mut self, filter_id: &str) -> Dropped {
        self.drop_where(|p| p.filter_id == filter_id)
    }

    /// Clip `clip_id` left the list.
    pub fn drop_clip(&mut self, clip_id: &str) -> Dropped {
        self.drop_where(|p| p.clip_id == clip_id)
    }

    fn drop_where(&mut self, of: impl Fn(&Pair) -> bool) -> Dropped {
        if self.preparing.as_ref().is_some_and(&of) {
            self.preparing = None;
        }
        if !self.prepared.as_ref().is_some_and(&of) {
            return Dropped::Nothing;
        }
        self.prepared = None;
        if std::mem::take(&mut self.shown) {
            Dropped::Shown
        } else {
            Dropped::Hidden
        }
    }
}

#[cfg(test)]
#[path = "alpha_path_tests.rs"]
mod tests;
