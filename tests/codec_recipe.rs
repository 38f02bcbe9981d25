//! A recipe link retrains to a bit-identical filter: the walk recipe is
//! encoded, decoded, and its clips (read from the dataset as the page
//! would download them) trained twice from the same bytes; the two filter
//! files are byte-identical, and so are their exact share links. The GP
//! runs 5 SCG cycles (a recipe knob) to keep the test short; determinism
//! does not depend on the cycle count.

mod common;

use stylefilter::bvh;
use stylefilter::codec::recipe::{decode, encode, Recipe, RecipeClip, RecipeRole};
use stylefilter::codec::{encode_filter, CompactOptions};
use stylefilter::filter::Preset;

fn walk_recipe() -> Recipe {
    let clip = |style: &str, take: &str, role| RecipeClip {
        path: format!("dataset-1_walk_{style}_{take}.bvh"),
        content: "walk".into(),
        role,
    };
    Recipe {
        attribute: "elderish".into(),
        preset: Preset::Unified,
        gp_cycles: Some(5),
        base_url: "http://127.0.0.1:8080/dataset/".into(),
        clips: vec![
            clip("normal", "001", RecipeRole::Neutral),
            clip("normal", "002", RecipeRole::Neutral),
            clip("old", "001", RecipeRole::Styled),
            clip("old", "002", RecipeRole::Styled),
        ],
    }
}

#[test]
fn a_recipe_link_retrains_to_a_bit_identical_filter() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let data = shared.join("data/bandai-namco-1/data");
    let payload = encode(&walk_recipe()).expect("encode");
    assert!(
        payload.len() < 400,
        "recipe payload {} bytes",
        payload.len()
    );
    let recipe = decode(&payload).expect("decode");
    let bytes: Vec<(String, Vec<u8>)> = recipe
        .clips
        .iter()
        .map(|c| {
            (
                c.path.clone(),
                std::fs::read(data.join(&c.path)).expect("clip"),
            )
        })
        .collect();
    let train = || {
        let clips = bytes
            .iter()
            .map(|(name, b)| bvh::parse_bytes(name, b).expect("parse").clip)
            .collect();
        let mut learner = recipe.learner(clips).expect("learner");
        learner.run().expect("train");
        learner.finish().expect("filter")
    };
    let (a, b) = (train(), train());
    let (ja, jb) = (
        serde_json::to_vec(&a).unwrap(),
        serde_json::to_vec(&b).unwrap(),
    );
    assert!(ja == jb, "two trainings from the same bytes differ");
    let exact = CompactOptions::exact();
    assert_eq!(
        encode_filter(&a, &exact).unwrap(),
        encode_filter(&b, &exact).unwrap()
    );
    assert_eq!(a.attribute, "elderish");
    assert_eq!(a.provenance.preset, "unified");
}
