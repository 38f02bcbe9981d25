use super::*;

fn styled(attribute: &str) -> Role {
    Role::Styled {
        attribute: attribute.into(),
    }
}

/// Adds and loads a clip whose name says `role` for `content`.
fn load(list: &mut ClipList, name: &str, role: Role, content: Option<&str>) -> String {
    let id = list.add(name, false, None);
    list.loaded(&id, role, content.map(String::from));
    id
}

#[test]
fn a_names_guess_holds_only_while_the_list_pairs_its_content() {
    let mut list = ClipList::new();
    let kick = load(
        &mut list,
        "x_kick_normal_001.bvh",
        Role::Neutral,
        Some("kick"),
    );
    assert_eq!(
        list.role(&kick),
        Some(&Role::Test),
        "a lone neutral kick is to filter"
    );
    let walk = load(
        &mut list,
        "x_walk_normal_001.bvh",
        Role::Neutral,
        Some("walk"),
    );
    let old_id = list.add("x_walk_old_001.bvh", false, None);
    let changes = list.loaded(&old_id, styled("elderish"), Some("walk".into()));
    assert_eq!(list.role(&walk), Some(&Role::Neutral));
    assert_eq!(list.role(&old_id), Some(&styled("elderish")));
    // The new clip's own role first, then the walk it paired with.
    assert_eq!(changes[0].clip_id, old_id);
    assert!(changes
        .iter()
        .any(|c| c.clip_id == walk && c.role == Role::Neutral));
    // A name without the dataset's structure is a test clip.
    let odd = load(&mut list, "pymo_Rep1.bvh", styled("rep1"), None);
    assert_eq!(list.role(&odd), Some(&Role::Test));
    // The walk's styled take leaves: the neutral walk is to filter again.
    let changes = list.remove(&old_id, false);
    assert_eq!(
        changes,
        vec![RoleChange {
            clip_id: walk.clone(),
            role: Role::Test
        }]
    );
}

#[test]
fn roles_the_user_set_or_a_source_gave_are_never_guessed_over() {
    let mut list = ClipList::new();
    let given = list.add("dataset-1_run_normal_001.bvh", false, Some(Role::Neutral));
    list.loaded(&given, Role::Neutral, Some("run".into()));
    assert_eq!(
        list.role(&given),
        Some(&Role::Neutral),
        "given, unpaired, kept"
    );
    assert_eq!(list.role_source(&given), Some(RoleSource::Given));
    let mine = load(&mut list, "grandpa.bvh", Role::Test, None);
    list.set_role(&mine, styled("elderly"));
    load(
        &mut list,
        "y_jump_normal_001.bvh",
        Role::Neutral,
        Some("jump"),
    );
    assert_eq!(list.role(&mine), Some(&styled("elderly")));
    assert_eq!(list.role_source(&mine), Some(RoleSource::User));
}

#[test]
fn the_demos_training_clips_make_way_for_the_users_own() {
    let mut list = ClipList::new();
    let walk = list.add("demo_walk_neutral", true, Some(Role::Neutral));
    let old = list.add("demo_walk_old", true, Some(styled("elderish")));
    list.loaded(&walk, Role::Neutral, Some("walk".into()));
    list.loaded(&old, styled("elderish"), Some("walk".into()));
    assert_eq!(walk, "demo_walk_neutral", "a demo clip's id is its name");
    assert_eq!(list.training_sets().len(), 1);
    // The user's test clip changes nothing; their training clip does.
    load(&mut list, "mine_run.bvh", Role::Test, None);
    assert_eq!(list.role(&walk), Some(&Role::Neutral));
    list.set_role(&old, styled("elderish"));
    // The demo's walks name the content too, so the user's neutral walk
    // pairs at once, and the demo walk makes way.
    let a = list.add("me_walk_normal_1.bvh", false, None);
    let changes = list.loaded(&a, Role::Neutral, Some("walk".into()));
    assert_eq!(list.role(&a), Some(&Role::Neutral));
    assert_eq!(
        list.role(&walk),
        Some(&Role::Test),
        "the demo walk makes way"
    );
    assert!(changes
        .iter()
        .any(|c| c.clip_id == walk && c.role == Role::Test));
    let b_id = load(
        &mut list,
        "me_walk_old_1.bvh",
        styled("elderish"),
        Some("walk"),
    );
    assert_eq!(
        list.role(&old),
        Some(&styled("elderish")),
        "the user's choice stays"
    );
    let sets = list.training_sets();
    assert_eq!(sets.len(), 1);
    let ids: Vec<&str> = sets[0].clips.iter().map(|s| s.clip_id.as_str()).collect();
    assert_eq!(ids, [a.as_str(), old.as_str(), b_id.as_str()]);
}

#[test]
fn each_attribute_trains_with_every_neutral_clip_and_equal_sets_share_a_key() {
    let mut list = ClipList::new();
    let n1 = load(
        &mut list,
        "d_walk_normal_001.bvh",
        Role::Neutral,
        Some("walk"),
    );
    let o1 = load(
        &mut list,
        "d_walk_old_001.bvh",
        styled("elderish"),
        Some("walk"),
    );
    let c1 = load(
        &mut list,
        "d_walk_childish_001.bvh",
        styled("childish"),
        Some("walk"),
    );
    let n2 = load(
        &mut list,
        "d_walk_normal_002.bvh",
        Role::Neutral,
        Some("walk"),
    );
    // Still loading: not in any set.
    list.add("d_walk_old_002.bvh", false, None);
    list.set_content(&n2, "  stroll ");
    let sets = list.training_sets();
    let shape: Vec<(&str, Vec<&str>)> = sets
        .iter()
        .map(|s| {
            (
                s.attribute.as_str(),
                s.clips.iter().map(|c| c.clip_id.as_str()).collect(),
            )
        })
        .collect();
    assert_eq!(
        shape,
        vec![
            ("elderish", vec![n1.as_str(), n2.as_str(), o1.as_str()]),
            ("childish", vec![n1.as_str(), n2.as_str(), c1.as_str()]),
        ]
    );
    assert_eq!(sets[0].clips[1].content.as_deref(), Some("stroll"));
    assert_eq!(sets[0].clips[0].content, None);
    assert_ne!(sets[0].key, sets[1].key);
    assert_eq!(
        list.training_sets()[0].key,
        sets[0].key,
        "same list, same key"
    );
    list.set_content(&n2, "");
    assert_ne!(
        list.training_sets()[0].key,
        sets[0].key,
        "a content is part of the set"
    );
    // Nothing trains without a styled clip.
    let mut lone = ClipList::new();
    load(
        &mut lone,
        "d_walk_normal_001.bvh",
        Role::Neutral,
        Some("walk"),
    );
    assert!(lone.training_sets().is_empty());
}

#[test]
fn the_apply_menu_offers_test_clips_first_and_keeps_the_users_pick() {
    let mut list = ClipList::new();
    let n = load(
        &mut list,
        "d_walk_normal_001.bvh",
        Role::Neutral,
        Some("walk"),
    );
    load(
        &mut list,
        "d_walk_old_001.bvh",
        styled("elderish"),
        Some("walk"),
    );
    let menu = list.apply_menu(None);
    assert_eq!(
        menu.selected.as_deref(),
        Some(n.as_str()),
        "no test clip: the first"
    );
    assert_eq!(menu.options[0].label, "d_walk_normal_001.bvh (neutral)");
    // A test clip arrives: it is offered first and taken over an unpicked
    // training clip.
    let run = load(&mut list, "d_run_normal_001.bvh", Role::Test, Some("run"));
    let menu = list.apply_menu(Some(&n));
    assert_eq!(menu.options[0].clip_id, run);
    assert_eq!(menu.options[0].label, "d_run_normal_001.bvh (test)");
    assert_eq!(menu.selected.as_deref(), Some(run.as_str()));
    // Picked by the user, a training clip stays selected.
    list.choose();
    assert_eq!(
        list.apply_menu(Some(&n)).selected.as_deref(),
        Some(n.as_str())
    );
    // The pick removed: the first test clip again, and no longer a pick.
    list.remove(&n, true);
    let kept = load(
        &mut list,
        "d_walk_normal_002.bvh",
        Role::Neutral,
        Some("walk"),
    );
    assert_eq!(
        list.apply_menu(Some(&kept)).selected.as_deref(),
        Some(run.as_str())
    );
    // A clip still loading is not offered.
    list.add("e.bvh", false, None);
    assert_eq!(list.apply_menu(None).options.len(), 3);
}

#[test]
fn roles_set_by_hand_or_given_still_count_as_what_their_names_say() {
    let mut list = ClipList::new();
    // Given neutral by its source, its name says walk old: it pairs.
    let given = list.add("d_walk_old_001.bvh", false, Some(Role::Neutral));
    list.loaded(&given, styled("elderish"), Some("walk".into()));
    let walk = load(
        &mut list,
        "d_walk_normal_001.bvh",
        Role::Neutral,
        Some("walk"),
    );
    assert_eq!(list.role(&walk), Some(&Role::Neutral));
    assert_eq!(
        list.role(&given),
        Some(&Role::Neutral),
        "its own role stays"
    );
    // Set by hand to test, it still names a styled walk.
    list.set_role(&given, Role::Test);
    list.remove("nothing", false);
    assert_eq!(list.role(&walk), Some(&Role::Neutral));
    // A clip still loading names nothing.
    let mut lone = ClipList::new();
    lone.add("d_walk_old_002.bvh", false, None);
    let n = load(
        &mut lone,
        "d_walk_normal_002.bvh",
        Role::Neutral,
        Some("walk"),
    );
    assert_eq!(lone.role(&n), Some(&Role::Test));
}
