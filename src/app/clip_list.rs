//! The page's clip list as the app decides it (issue 18): the clips listed,
//! the role each plays and where that role came from, their contents, which
//! of them train together, and the order the apply menu offers them in.
//!
//! The page's JS draws the rows and forwards what the user does; every
//! decision is here, in the same code the native tests run. Clip bytes,
//! summaries and frames stay with the page (they go to the Workers), so
//! this model holds only what the decisions read.
//!
//! Roles are guessed over the whole list, not file by file: the Worker's
//! summary guesses from the file name alone (`dataset-1_kick_normal_001`
//! says neutral, `..._Rep1` says styled "rep1"), and taken alone a dropped
//! kick would train as a neutral walk and an oddly named file would train
//! a filter of its own. A filter learns from neutral and styled takes of
//! one content, so a name's guess holds only while the list has both kinds
//! of that content; otherwise the clip is one to filter (test). Roles the
//! user set, or a source gave (the demo, the dataset button, a recipe), are
//! never touched, except that the demo's training clips make way for the
//! user's own (left in, the demo walker, another skeleton, joined their
//! training set and the job failed on a skeleton mismatch).

use crate::app::protocol::TrainClipSpec;
use crate::filter::roles::Role;
use serde::{Deserialize, Serialize};

/// Where a clip's role came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum RoleSource {
    /// The demo, the dataset button or a recipe said it.
    Given,
    /// Guessed from the file name over the list.
    Name,
    /// The user chose it in the clip's row.
    User,
}

/// What the Worker's summary says of a loaded clip's name.
#[derive(Clone, Debug, PartialEq)]
struct NameRole {
    /// The role the name alone gives (test when it says nothing).
    role: Role,
    /// The content the name gives, when it has the dataset's structure.
    content: Option<String>,
}

#[derive(Clone, Debug, PartialEq)]
struct ListedClip {
    id: String,
    name: String,
    demo: bool,
    role: Option<Role>,
    source: RoleSource,
    /// Typed by the user; None: decided by the core at training
    /// (`filter::roles::training_contents`).
    content: Option<String>,
    /// Set once the clip loaded.
    name_role: Option<NameRole>,
}

impl ListedClip {
    fn trains(&self) -> bool {
        matches!(self.role, Some(Role::Neutral | Role::Styled { .. }))
    }

    /// The name's training guess: (content, styled?) when the name has a
    /// content and says neutral or styled.
    fn name_guess(&self) -> Option<(&str, bool)> {
        let n = self.name_role.as_ref()?;
        let content = n.content.as_deref()?;
        match n.role {
            Role::Neutral => Some((content, false)),
            Role::Styled { .. } => Some((content, true)),
            Role::Test => None,
        }
    }
}

/// One clip's new role, for its row.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct RoleChange {
    pub clip_id: String,
    pub role: Role,
}

/// One filter to train: an attribute's styled clips with every neutral one.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct TrainingSet {
    pub attribute: String,
    pub clips: Vec<TrainClipSpec>,
    /// Equal for equal sets: a set already training or trained with the
    /// same parameters is not queued again (the page adds its parameters).
    pub key: String,
}

/// The apply menu: loaded clips, test clips first, and the one to select.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ApplyMenu {
    pub options: Vec<MenuOption>,
    pub selected: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MenuOption {
    pub clip_id: String,
    /// `name (role)`.
    pub label: String,
}

/// The page's clip list.
#[derive(Clone, Debug, Default)]
pub struct ClipList {
    clips: Vec<ListedClip>,
    next: u32,
    /// The user (or the app on their behalf) picked the apply clip; until
    /// then the list's first test clip is offered.
    chosen: bool,
}

impl ClipList {
    pub fn new() -> ClipList {
        ClipList::default()
    }

    /// Lists a clip (still loading) and returns its id: a demo clip's own
    /// name (one of each is listed at a time), else `c1`, `c2`, ...
    /// `given`: the role its source gives, if any.
    pub fn add(&mut self, name: &str, demo: bool, given: Option<Role>) -> String {
        let id = if demo {
            name.to_string()
        } else {
            self.next += 1;
            format!("c{}", self.next)
        };
        self.clips.retain(|c| c.id != id);
        self.clips.push(ListedClip {
            id: id.clone(),
            name: name.to_string(),
            demo,
            source: if given.is_some() {
                RoleSource::Given
            } else {
                RoleSource::Name
            },
            role: given,
            content: None,
            name_role: None,
        });
        id
    }

    /// The clip loaded: `name_role` is the summary's role (the name's
    /// guess, test when it says nothing) and `name_content` its guessed
    /// content. Returns every role that changed, this clip's first.
    pub fn loaded(
        &mut self,
        clip_id: &str,
        name_role: Role,
        name_content: Option<String>,
    ) -> Vec<RoleChange> {
        let mut changes = Vec::new();
        if let Some(c) = self.clips.iter_mut().find(|c| c.id == clip_id) {
            if c.role.is_none() {
                c.role = Some(name_role.clone());
            }
            c.name_role = Some(NameRole {
                role: name_role,
                content: name_content,
            });
            changes.push(RoleChange {
                clip_id: c.id.clone(),
                role: c.role.clone().unwrap_or(Role::Test),
            });
        }
        changes.extend(self.guess_roles());
        changes
    }

    /// The user set a role in the clip's row.
    pub fn set_role(&mut self, clip_id: &str, role: Role) {
        if let Some(c) = self.clips.iter_mut().find(|c| c.id == clip_id) {
            c.role = Some(role);
            c.source = RoleSource::User;
        }
    }

    /// The user typed a content (empty: none).
    pub fn set_content(&mut self, clip_id: &str, content: &str) {
        if let Some(c) = self.clips.iter_mut().find(|c| c.id == clip_id) {
            let content = content.trim();
            c.content = (!content.is_empty()).then(|| content.to_string());
        }
    }

    /// The clip left the list. Returns the roles that changed with it; a
    /// removed pick is no longer the user's choice.
    pub fn remove(&mut self, clip_id: &str, was_picked: bool) -> Vec<RoleChange> {
        self.clips.retain(|c| c.id != clip_id);
        if was_picked {
            self.chosen = false;
        }
        self.guess_roles()
    }

    /// The apply clip was picked (by the user, or for them: a link's clip,
    /// the demo's walk).
    pub fn choose(&mut self) {
        self.chosen = true;
    }

    pub fn role(&self, clip_id: &str) -> Option<&Role> {
        self.clips.iter().find(|c| c.id == clip_id)?.role.as_ref()
    }

    pub fn name(&self, clip_id: &str) -> Option<&str> {
        Some(&self.clips.iter().find(|c| c.id == clip_id)?.name)
    }

    pub fn role_source(&self, clip_id: &str) -> Option<RoleSource> {
        Some(self.clips.iter().find(|c| c.id == clip_id)?.source)
    }

    /// Name-guessed roles revised for the list as it is now (see the
    /// module doc); returns those that changed.
    fn guess_roles(&mut self) -> Vec<RoleChange> {
        // content -> (neutral named, styled named), over every loaded clip.
        let mut kinds: Vec<(String, bool, bool)> = Vec::new();
        for (content, styled) in self.clips.iter().filter_map(ListedClip::name_guess) {
            let at = match kinds.iter().position(|(c, ..)| c == content) {
                Some(i) => i,
                None => {
                    kinds.push((content.to_string(), false, false));
                    kinds.len() - 1
                }
            };
            if styled {
                kinds[at].2 = true;
            } else {
                kinds[at].1 = true;
            }
        }
        let paired = |c: &ListedClip| {
            c.name_guess().is_some_and(|(content, _)| {
                kinds
                    .iter()
                    .any(|(k, neutral, styled)| k == content && *neutral && *styled)
            })
        };
        let mut changes = Vec::new();
        let guessed: Vec<(usize, Role)> = self
            .clips
            .iter()
            .enumerate()
            .filter(|(_, c)| c.source == RoleSource::Name)
            .filter_map(|(i, c)| {
                let name_role = c.name_role.as_ref()?;
                let role = if paired(c) {
                    name_role.role.clone()
                } else {
                    Role::Test
                };
                Some((i, role))
            })
            .collect();
        for (i, role) in guessed {
            let c = &mut self.clips[i];
            if c.role.as_ref() != Some(&role) {
                c.role = Some(role.clone());
                changes.push(RoleChange {
                    clip_id: c.id.clone(),
                    role,
                });
            }
        }
        // The user's own training clips take over from the demo's.
        let own_training = self
            .clips
            .iter()
            .any(|c| c.name_role.is_some() && !c.demo && c.trains());
        if own_training {
            for c in &mut self.clips {
                if c.demo && c.source != RoleSource::User && c.trains() {
                    c.role = Some(Role::Test);
                    // A row still loading shows its role once loaded.
                    if c.name_role.is_some() {
                        changes.push(RoleChange {
                            clip_id: c.id.clone(),
                            role: Role::Test,
                        });
                    }
                }
            }
        }
        changes
    }

    /// One set per styled attribute, each with every neutral clip, over
    /// the loaded clips in list order (attributes in order of their first
    /// clip). Empty when nothing would train.
    pub fn training_sets(&self) -> Vec<TrainingSet> {
        let ready: Vec<&ListedClip> = self
            .clips
            .iter()
            .filter(|c| c.name_role.is_some() && c.role.is_some())
            .collect();
        let spec = |c: &ListedClip| TrainClipSpec {
            clip_id: c.id.clone(),
            role: c.role.clone().unwrap_or(Role::Test),
            content: c.content.clone(),
        };
        let neutral: Vec<TrainClipSpec> = ready
            .iter()
            .filter(|c| c.role == Some(Role::Neutral))
            .map(|c| spec(c))
            .collect();
        let mut attributes: Vec<&str> = Vec::new();
        for c in &ready {
            if let Some(Role::Styled { attribute }) = &c.role {
                if !attributes.contains(&attribute.as_str()) {
                    attributes.push(attribute);
                }
            }
        }
        attributes
            .into_iter()
            .map(|attribute| {
                let styled = ready.iter().filter(
                    |c| matches!(&c.role, Some(Role::Styled { attribute: a }) if a == attribute),
                );
                let clips: Vec<TrainClipSpec> = neutral
                    .iter()
                    .cloned()
                    .chain(styled.map(|c| spec(c)))
                    .collect();
                let key = set_key(attribute, &clips);
                TrainingSet {
                    attribute: attribute.to_string(),
                    clips,
                    key,
                }
            })
            .collect()
    }

    /// The apply menu with `current` the clip selected now: loaded clips,
    /// test clips first (they are what Apply is for); `current` stays
    /// selected if it is still listed and the user chose it, it is a test
    /// clip, or no test clip is listed; else the first is.
    pub fn apply_menu(&self, current: Option<&str>) -> ApplyMenu {
        let mut ready: Vec<&ListedClip> = self
            .clips
            .iter()
            .filter(|c| c.name_role.is_some())
            .collect();
        let is_test = |c: &ListedClip| c.role == Some(Role::Test);
        // Stable: list order within each group.
        ready.sort_by_key(|c| !is_test(c));
        let options = ready
            .iter()
            .map(|c| MenuOption {
                clip_id: c.id.clone(),
                label: format!("{} ({})", c.name, role_word(c.role.as_ref())),
            })
            .collect();
        let kept = current
            .and_then(|id| ready.iter().find(|c| c.id == id))
            .filter(|c| self.chosen || is_test(c) || !ready.first().is_some_and(|f| is_test(f)));
        ApplyMenu {
            options,
            selected: kept.or(ready.first()).map(|c| c.id.clone()),
        }
    }
}

/// [`TrainingSet::key`] of `attribute` over `clips`.
pub fn set_key(attribute: &str, clips: &[TrainClipSpec]) -> String {
    serde_json::to_string(&(attribute, clips)).unwrap_or_default()
}

fn role_word(role: Option<&Role>) -> &'static str {
    match role {
        Some(Role::Neutral) => "neutral",
        Some(Role::Styled { .. }) => "styled",
        Some(Role::Test) => "test",
        None => "?",
    }
}

#[cfg(test)]
#[path = "clip_list_tests.rs"]
mod tests;
