use super::*;

/// A path holding (f1, c1)'s output, on show.
fn showing() -> AlphaPath {
    let mut path = AlphaPath::default();
    path.preparing("f1", "c1");
    assert!(path.came("f1", "c1"));
    path.show();
    path
}

#[test]
fn a_prepared_pair_is_held_until_another_comes() {
    let mut path = showing();
    assert!(path.is_prepared("f1", "c1"));
    assert!(path.output_shown());
    assert!(!path.is_prepared("f1", "c2"));
    assert!(path.prepared_filter_is("f1"));
    path.preparing("f1", "c2");
    // Until the new pair comes the old one stays on show.
    assert!(path.output_shown());
    assert!(path.came("f1", "c2"));
    assert!(!path.output_shown(), "the old output left the player");
    assert!(path.is_prepared("f1", "c2"));
    assert_eq!(path.prepared_clip(), Some("c2"));
}

#[test]
fn an_apply_in_flight_makes_the_next_one_wait_and_run_once_after() {
    let mut path = AlphaPath::default();
    assert!(path.begin());
    assert!(path.in_flight());
    assert!(!path.begin(), "a second Apply waits");
    assert!(!path.begin());
    assert!(path.end(), "and runs once after");
    assert!(!path.in_flight());
    assert!(path.begin());
    assert!(!path.end(), "nothing came meanwhile");
}

#[test]
fn a_filter_retrained_while_its_pair_is_prepared_is_not_shown_and_applies_again() {
    let mut path = AlphaPath::default();
    assert!(path.begin());
    path.preparing("f1", "c1");
    // The job of f1 trained again meanwhile: listed anew under its id.
    assert_eq!(path.drop_filter("f1"), Dropped::Nothing);
    assert!(
        !path.came("f1", "c1"),
        "the parts of the old filter are not held"
    );
    assert!(!path.settle("f1", "c1", Some(("f1", "c1"))));
    assert!(
        path.end(),
        "the same clip is applied again with the new filter"
    );
}

#[test]
fn a_clip_picked_while_the_parts_came_stays_the_input_and_waits() {
    let mut path = AlphaPath::default();
    assert!(path.begin());
    path.preparing("f1", "c1");
    assert!(path.came("f1", "c1"));
    assert!(!path.settle("f1", "c1", Some(("f1", "c2"))));
    assert!(!path.end(), "no Apply of its own for the picked clip");
    // The pair stays prepared for when it is chosen again.
    assert!(path.is_prepared("f1", "c1"));
    assert!(!path.output_shown());
}

#[test]
fn another_filter_chosen_for_the_same_clip_is_applied_next() {
    let mut path = AlphaPath::default();
    assert!(path.begin());
    path.preparing("f1", "c1");
    assert!(path.came("f1", "c1"));
    assert!(!path.settle("f1", "c1", Some(("f2", "c1"))));
    assert!(path.end());
    // Nothing chosen now (the filter left the menu): no rerun.
    assert!(path.begin());
    assert!(!path.settle("f1", "c1", None));
    assert!(!path.end());
}

#[test]
fn the_pair_asked_is_shown_when_it_is_still_the_one_chosen() {
    let mut path = AlphaPath::default();
    assert!(path.begin());
    path.preparing("f1", "c1");
    assert!(path.came("f1", "c1"));
    assert!(path.settle("f1", "c1", Some(("f1", "c1"))));
    path.show();
    assert!(path.output_shown());
    assert!(!path.end());
}

#[test]
fn a_removed_clip_or_filter_takes_its_output_off_the_player() {
    let mut path = showing();
    assert_eq!(path.drop_clip("c2"), Dropped::Nothing);
    assert_eq!(path.drop_filter("f2"), Dropped::Nothing);
    assert_eq!(path.drop_clip("c1"), Dropped::Shown);
    assert!(!path.output_shown());
    assert!(!path.is_prepared("f1", "c1"));
    let mut path = showing();
    path.hide();
    assert!(!path.output_shown());
    assert_eq!(path.drop_filter("f1"), Dropped::Hidden, "held, not on show");
    assert_eq!(path.drop_filter("f1"), Dropped::Nothing);
}

#[test]
fn a_clip_removed_while_its_pair_is_prepared_is_not_held_when_it_comes() {
    let mut path = showing();
    path.preparing("f1", "c2");
    assert_eq!(
        path.drop_clip("c2"),
        Dropped::Nothing,
        "the held pair is another"
    );
    assert!(!path.came("f1", "c2"));
    assert!(
        !path.output_shown(),
        "and the old one left the player all the same"
    );
    assert!(!path.is_prepared("f1", "c1"));
}

#[test]
fn show_without_a_held_output_shows_nothing() {
    let mut path = AlphaPath::default();
    path.show();
    assert!(!path.output_shown());
}
