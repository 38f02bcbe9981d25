//! The page's filter menu (issue 18): the filters listed (trained, opened
//! from a link, taken from the paper grid), in the order they came, with
//! their labels and the joints each expects; which one is selected; and
//! which the chosen clip's skeleton does not fit. Such a filter is still
//! offered, but marked "needs Map joints…", not as if it would just apply.
//!
//! Pure Rust, names only: the page keeps the filter bytes (they go to the
//! Workers) and reads the expected joints from them once, as it lists the
//! filter (`codec::page::filter_file_expected_joints`, in `web`). Used by
//! [`crate::app::page_model`].

use serde::Serialize;

#[derive(Clone, Debug, PartialEq)]
struct ListedFilter {
    id: String,
    label: String,
    /// Empty when the file gave none (then it fits every clip).
    expected_joints: Vec<String>,
}

/// One entry of the menu as the page shows it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct MenuFilter {
    pub filter_id: String,
    pub label: String,
    pub fits: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Menu {
    pub options: Vec<MenuFilter>,
    pub selected: Option<String>,
}

/// A loaded clip the menu is for: its name and its skeleton's joint names.
#[derive(Clone, Copy, Debug)]
pub struct ChosenClip<'a> {
    pub name: &'a str,
    pub joints: &'a [String],
}

#[derive(Clone, Debug, Default)]
pub struct FilterMenu {
    listed: Vec<ListedFilter>,
}

impl FilterMenu {
    /// Lists filter `id`; listed again (a retrain), it keeps its place
    /// with its new label and joints.
    pub fn list(&mut self, id: &str, label: &str, expected_joints: Vec<String>) {
        let filter = ListedFilter {
            id: id.to_string(),
            label: label.to_string(),
            expected_joints,
        };
        match self.listed.iter_mut().find(|f| f.id == id) {
            Some(f) => *f = filter,
            None => self.listed.push(filter),
        }
    }

    pub fn remove(&mut self, id: &str) {
        self.listed.retain(|f| f.id != id);
    }

    pub fn len(&self) -> usize {
        self.listed.len()
    }

    pub fn is_empty(&self) -> bool {
        self.listed.is_empty()
    }

    /// The menu for `clip` (None: no loaded clip chosen, every filter
    /// fits) with `current` selected now: it stays selected while listed,
    /// else the first filter is (as a select does when its option goes).
    pub fn menu(&self, clip: Option<ChosenClip>, current: Option<&str>) -> Menu {
        let options = self
            .listed
            .iter()
            .map(|f| {
                let fits =
                    clip.is_none_or(|c| f.expected_joints.iter().all(|j| c.joints.contains(j)));
                let label = match clip {
                    Some(c) if !fits => format!("{}: needs Map joints… for {}", f.label, c.name),
                    _ => f.label.clone(),
                };
                MenuFilter {
                    filter_id: f.id.clone(),
                    label,
                    fits,
                }
            })
            .collect::<Vec<_>>();
        let selected = current
            .filter(|id| self.listed.iter().any(|f| f.id == *id))
            .map(String::from)
            .or_else(|| options.first().map(|o| o.filter_id.clone()));
        Menu { options, selected }
    }
}

#[cfg(test)]
#[path = "filter_menu_tests.rs"]
mod tests;
