use super::*;

fn joints(names: &[&str]) -> Vec<String> {
    names.iter().map(|n| n.to_string()).collect()
}

fn labels(menu: &Menu) -> Vec<(&str, bool)> {
    menu.options
        .iter()
        .map(|o| (o.label.as_str(), o.fits))
        .collect()
}

#[test]
fn filters_are_offered_in_the_order_they_came_and_a_retrain_keeps_its_place() {
    let mut menu = FilterMenu::default();
    menu.list("f-j1", "old (j1)", joints(&["Hips"]));
    menu.list("shared-1", "old (shared link)", joints(&["Hips"]));
    menu.list("f-j1", "old (j1) again", joints(&["Hips"]));
    assert_eq!(menu.len(), 2);
    let m = menu.menu(None, Some("f-j1"));
    assert_eq!(
        labels(&m),
        vec![("old (j1) again", true), ("old (shared link)", true)]
    );
    assert_eq!(m.selected.as_deref(), Some("f-j1"));
}

#[test]
fn a_filter_the_clips_skeleton_does_not_fit_says_it_needs_a_mapping() {
    let mut menu = FilterMenu::default();
    menu.list("a", "walker", joints(&["Hips", "Spine"]));
    menu.list("b", "other", joints(&["hip", "chest"]));
    // A file that gave no joints fits any clip.
    menu.list("c", "unread", Vec::new());
    let clip_joints = joints(&["Hips", "Spine", "Head"]);
    let clip = ChosenClip {
        name: "run.bvh",
        joints: &clip_joints,
    };
    let m = menu.menu(Some(clip), None);
    assert_eq!(
        labels(&m),
        vec![
            ("walker", true),
            ("other: needs Map joints… for run.bvh", false),
            ("unread", true)
        ]
    );
}

#[test]
fn the_selection_stays_while_listed_else_the_first_filter_is_selected() {
    let mut menu = FilterMenu::default();
    assert_eq!(menu.menu(None, None).selected, None, "nothing to select");
    menu.list("a", "a", Vec::new());
    menu.list("b", "b", Vec::new());
    assert_eq!(menu.menu(None, Some("b")).selected.as_deref(), Some("b"));
    menu.remove("b");
    assert_eq!(menu.menu(None, Some("b")).selected.as_deref(), Some("a"));
    assert_eq!(menu.menu(None, None).selected.as_deref(), Some("a"));
    menu.remove("a");
    assert!(menu.is_empty());
    assert_eq!(menu.menu(None, Some("a")).options, Vec::new());
}
