use super::*;
use crate::filter::learn::Preset;

fn styled(attribute: &str) -> Role {
    Role::Styled {
        attribute: attribute.into(),
    }
}

fn params(gp_cycles: Option<usize>) -> TrainParams {
    TrainParams {
        preset: Preset::Paper,
        gp_cycles,
        max_gp_rows: None,
    }
}

/// A page whose list has a neutral walk and an elderly one.
fn walks() -> PageModel {
    let mut page = PageModel::new();
    for (name, role) in [
        ("walk_n.bvh", Role::Neutral),
        ("walk_old.bvh", styled("old")),
    ] {
        let id = page.clips.add(name, false, Some(role.clone()));
        page.clips.loaded(&id, role, Some("walk".into()));
    }
    page
}

/// Starts a job's run on a page with two idle Workers.
fn run(page: &mut PageModel, job: &str, p: &TrainParams) -> Job {
    page.start_run(job, p.clone(), &[0, 0])
        .expect("the job is listed")
        .clone()
}

#[test]
fn train_with_nothing_to_train_says_so_and_queues_nothing() {
    let mut page = PageModel::new();
    let plan = page.train(&params(None));
    assert!(plan.jobs.is_empty());
    assert_eq!(plan.note.map(|n| n.code), Some("app.no_training_set"));
    assert!(page.jobs().is_empty());
}

#[test]
fn a_job_trains_the_lists_set_with_the_clip_names() {
    let mut page = walks();
    let plan = page.train(&params(None));
    assert_eq!(plan.jobs, vec!["j1".to_string()]);
    assert_eq!(plan.note, None);
    let r = run(&mut page, "j1", &params(None));
    assert_eq!(r.run_id, "j1.1");
    assert_eq!((r.slot, r.text.as_str()), (1, "starting…"));
    let names: Vec<(&str, &Role)> = r.specs.iter().map(|s| (s.name.as_str(), &s.role)).collect();
    assert_eq!(
        names,
        vec![
            ("walk_n.bvh", &Role::Neutral),
            ("walk_old.bvh", &styled("old"))
        ]
    );
    assert_eq!(page.job("j1").map(|j| j.state), Some(JobState::Running));
}

#[test]
fn train_again_while_the_set_trains_queues_nothing_unless_the_settings_changed() {
    let mut page = walks();
    let first = page.train(&params(None)).jobs;
    run(&mut page, &first[0], &params(None));
    let again = page.train(&params(None));
    assert!(again.jobs.is_empty());
    let note = again.note.expect("said");
    assert_eq!(note.code, "app.already_training");
    assert!(note.text.contains("old"), "{}", note.text);
    // New settings are new work.
    let other = page.train(&params(Some(3)));
    assert_eq!(other.jobs, vec!["j2".to_string()]);
}

#[test]
fn train_again_on_a_trained_set_selects_its_filter_instead_of_a_twin() {
    let mut page = walks();
    let job = page.train(&params(None)).jobs.remove(0);
    let r = run(&mut page, &job, &params(None));
    let end = page.trained(&r.run_id, 1.234, 0.5, &[]).expect("current");
    assert_eq!(end.filter_id, "f-j1");
    assert_eq!(end.label, "old (j1)");
    assert_eq!(end.text, "trained in 1.23 s · step ratio 0.500");
    let again = page.train(&params(None));
    assert!(again.jobs.is_empty(), "no twin job");
    assert_eq!(again.select_filter.as_deref(), Some("f-j1"));
    assert_eq!(again.note.map(|n| n.code), Some("app.already_trained"));
    // The set changes (a second elderly take): it trains anew.
    let id = page.clips.add("walk_old2.bvh", false, Some(styled("old")));
    page.clips.loaded(&id, styled("old"), Some("walk".into()));
    assert_eq!(page.train(&params(None)).jobs, vec!["j2".to_string()]);
}

#[test]
fn a_cancelled_run_leaves_the_set_free_to_train_again() {
    let mut page = walks();
    let job = page.train(&params(None)).jobs.remove(0);
    let r = run(&mut page, &job, &params(None));
    assert_eq!(page.running_run(&job), Some(r.run_id.clone()));
    let end = page
        .failed(&r.run_id, "filter.cancelled", "training was cancelled")
        .expect("current");
    assert_eq!(
        (end.state, end.text.as_str()),
        (JobState::Cancelled, "cancelled")
    );
    assert_eq!(page.running_run(&job), None);
    assert_eq!(page.train(&params(None)).jobs.len(), 1);
}

#[test]
fn a_late_message_of_an_earlier_run_touches_nothing() {
    let mut page = walks();
    let job = page.train(&params(None)).jobs.remove(0);
    let first = run(&mut page, &job, &params(None));
    page.failed(&first.run_id, "filter.cancelled", "");
    // Retrain: a new run of the same job.
    let second = run(&mut page, &job, &params(None));
    assert_eq!((second.run_id.as_str(), second.runs), ("j1.2", 2));
    assert!(!page.is_current(&first.run_id));
    assert!(page.is_current(&second.run_id));
    assert!(page.trained(&first.run_id, 1.0, 1.0, &[]).is_none());
    assert!(page
        .failed(&first.run_id, "worker.restarted", "x")
        .is_none());
    assert_eq!(page.job(&job).map(|j| j.state), Some(JobState::Running));
}

#[test]
fn a_failed_retrain_of_a_removed_clip_points_at_train() {
    let mut page = walks();
    let job = page.train(&params(None)).jobs.remove(0);
    let r = run(&mut page, &job, &params(None));
    let end = page
        .failed(
            &r.run_id,
            "app.clip_removed",
            "walk_n.bvh was removed from the clip list",
        )
        .expect("current");
    assert_eq!(end.state, JobState::Failed);
    assert_eq!(
        end.text,
        "failed: walk_n.bvh was removed from the clip list; Train trains on the list as it is now"
    );
    let other = page.failed(&r.run_id, "gp.not_positive_definite", "bad");
    assert_eq!(other.map(|e| e.text.as_str()), Some("failed: bad"));
}

#[test]
fn notes_of_a_trained_run_follow_its_step_ratio() {
    let mut page = walks();
    let job = page.train(&params(None)).jobs.remove(0);
    let r = run(&mut page, &job, &params(None));
    let notes = vec!["one".to_string(), "two".to_string()];
    let end = page.trained(&r.run_id, 0.5, 1.0, &notes).expect("current");
    assert_eq!(end.text, "trained in 0.50 s · step ratio 1.000 · one; two");
}

#[test]
fn a_recipe_job_keeps_its_settings_and_counts_as_the_lists_set() {
    let mut page = walks();
    let sets = page.clips.training_sets();
    let specs = sets[0].clips.clone();
    let fixed = params(Some(7));
    let job = page.add_job("old", specs, Some(fixed.clone()));
    let r = run(&mut page, &job, &params(None));
    assert_eq!(
        r.run_params,
        Some(fixed.clone()),
        "the recipe's settings, not the page's"
    );
    page.trained(&r.run_id, 1.0, 1.0, &[]);
    let again = page.train(&fixed);
    assert!(
        again.jobs.is_empty(),
        "Train sees the recipe's clips as trained"
    );
    assert_eq!(again.select_filter.as_deref(), Some("f-j1"));
}

#[test]
fn a_removed_job_is_gone_with_its_runs() {
    let mut page = walks();
    let job = page.train(&params(None)).jobs.remove(0);
    let r = run(&mut page, &job, &params(None));
    page.remove_job(&job);
    assert!(page.jobs().is_empty());
    assert!(page.trained(&r.run_id, 1.0, 1.0, &[]).is_none());
    assert!(page.start_run(&job, params(None), &[0]).is_none());
}

#[test]
fn a_recipe_jobs_clips_keep_their_names_from_the_list() {
    let mut page = walks();
    let specs = page.clips.training_sets().remove(0).clips;
    let job = page.add_job("old", specs, Some(params(None)));
    let names: Vec<&str> = page
        .job(&job)
        .unwrap()
        .specs
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    assert_eq!(names, vec!["walk_n.bvh", "walk_old.bvh"]);
}

#[test]
fn runs_go_to_the_least_busy_worker_sparing_the_pages_own() {
    // Nothing started: slot 1 (slot 0 serves the page).
    assert_eq!(training_slot(&[-1, -1, -1]), 1);
    // Slot 0 started and idle, 1 not yet: 0 is half busy, 1 a quarter.
    assert_eq!(training_slot(&[0, -1]), 1);
    // Slot 1 trains one run: a fresh Worker (2) before it.
    assert_eq!(training_slot(&[0, 1, -1]), 2);
    // Every slot trains one: slot 1 (lowest among equals), not the page's.
    assert_eq!(training_slot(&[1, 1, 1]), 1);
    // Slot 0 idle against two busy Workers: it takes the run.
    assert_eq!(training_slot(&[0, 1, 1]), 0);
    assert_eq!(training_slot(&[]), 0);
}
