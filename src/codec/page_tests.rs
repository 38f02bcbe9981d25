use super::*;
use crate::app::demo::{demo_clip, demo_walk_filter, DemoContent, DemoStyle};
use crate::codec::{decode_filter, encode_filter, CompactOptions};
use crate::filter::{ApplyOptions, FilterPredictor, LearnParams, SpeedMode};
use std::sync::OnceLock;

const PAGE: &str = "http://127.0.0.1:8080/index.html?nodemo=1&gpCycles=15#f=old";

/// A demo filter, trained once for the module (5 SCG cycles: quick, and
/// sharing does not depend on how well it is trained).
fn demo_filter() -> &'static StyleFilter {
    static FILTER: OnceLock<StyleFilter> = OnceLock::new();
    FILTER.get_or_init(|| {
        let mut params = LearnParams::preset(Preset::Unified);
        params.gp_cycles = 5;
        demo_walk_filter("elderish", params)
    })
}

fn apply(filter: &StyleFilter, clip: &Clip) -> Result<Clip, Error> {
    FilterPredictor::new(filter)?.apply(
        clip,
        &ApplyOptions {
            alpha: 1.0,
            speed: SpeedMode::Keep,
            ..Default::default()
        },
    )
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn links_open_the_plain_app_page() {
    assert_eq!(app_origin(PAGE), "http://127.0.0.1:8080/index.html");
    assert_eq!(
        app_origin("https://a.example/x/#r=1"),
        "https://a.example/x/"
    );
    assert_eq!(app_origin("https://a.example/"), "https://a.example/");
}

#[test]
fn a_filter_file_link_opens_as_the_same_filter_with_its_listing() {
    let filter = demo_filter();
    let bytes = filter_file_bytes(filter).unwrap();
    let share = filter_file_share("elderish.filter.json", &bytes, PAGE)
        .unwrap()
        .exact;
    assert!(share
        .link
        .link
        .starts_with("http://127.0.0.1:8080/index.html#f="));
    assert_eq!(share.link.bytes, share.link.link.len());
    assert_eq!(share.qr_svg.is_some(), share.link.fits_qr);
    let Opened::Filter(opened) = open_link(&share.link.link).unwrap() else {
        panic!("a filter link opens as a filter");
    };
    assert_eq!(opened.attribute, "elderish");
    assert_eq!(opened.preset, "unified");
    assert_eq!(opened.clips, filter.provenance.clips);
    assert_eq!(opened.expected_joints[0], filter.motion_root);
    assert_eq!(opened.expected_joints.len(), filter.joints.len() + 1);
    // The opened filter file gives the sender's output: the exact form
    // re-solves the same weights from the same table (1e-9 rad / cm).
    let received = read_filter_file("link", &opened.file_bytes).unwrap();
    let input = demo_clip(DemoContent::Run, DemoStyle::Neutral, 2);
    let sent = apply(filter, &input).unwrap();
    let got = apply(&received, &input).unwrap();
    let worst = max_abs_diff(&sent.values, &got.values);
    assert!(worst < 1e-9, "largest output difference {worst}");
}

#[test]
fn a_floored_filter_also_gets_a_compact_qr_link_that_opens_within_half_a_degree() {
    let filter = demo_filter();
    let bytes = filter_file_bytes(filter).unwrap();
    let share = filter_file_share("elderish.filter.json", &bytes, PAGE).unwrap();
    assert!(
        !share.exact.link.fits_qr,
        "the exact demo filter is too long"
    );
    let compact = share
        .compact
        .expect("a unified (floored) filter has a QR form");
    assert!(compact.link.fits_qr && compact.link.bytes <= super::super::QR_MAX_BYTES);
    assert_eq!(compact.link.bytes, compact.link.link.len());
    assert!(compact
        .link
        .link
        .starts_with("http://127.0.0.1:8080/index.html#f="));
    let svg = compact
        .qr_svg
        .as_deref()
        .expect("the compact link has a QR code");
    assert!(svg.starts_with("<svg"), "{}", &svg[..40.min(svg.len())]);
    // It opens with the exact link's listing...
    let Opened::Filter(opened) = open_link(&compact.link.link).unwrap() else {
        panic!("a compact link opens as a filter");
    };
    let Opened::Filter(exact) = open_link(&share.exact.link.link).unwrap() else {
        panic!("an exact link opens as a filter");
    };
    assert_eq!(opened.attribute, exact.attribute);
    assert_eq!(opened.preset, exact.preset);
    assert_eq!(opened.clips, exact.clips);
    assert_eq!(opened.expected_joints, exact.expected_joints);
    // ...and its output on another content stays within the bound the
    // page states (QR_FORM_MAX_RMS_DEG, 0.5° RMS joint rotation).
    let received = read_filter_file("link", &opened.file_bytes).unwrap();
    let input = demo_clip(DemoContent::Run, DemoStyle::Neutral, 2);
    let sent = apply(filter, &input).unwrap();
    let got = apply(&received, &input).unwrap();
    let gap = crate::codec::fidelity::rotation_gap(&sent, &got).unwrap();
    assert!(
        gap.rms_deg <= crate::codec::QR_FORM_MAX_RMS_DEG,
        "compact output {gap:?} off"
    );
}

#[test]
fn a_filter_without_a_noise_floor_has_no_compact_link() {
    let mut params = LearnParams::preset(Preset::Unified);
    params.gp_cycles = 5;
    params.noise_floor = None;
    let filter = demo_walk_filter("elderish", params);
    let bytes = filter_file_bytes(&filter).unwrap();
    let share = filter_file_share("f.json", &bytes, PAGE).unwrap();
    assert!(!share.exact.link.fits_qr);
    assert_eq!(share.compact, None);
}

#[test]
fn a_link_too_long_for_a_qr_code_has_no_qr_code() {
    let filter = demo_filter();
    let bytes = filter_file_bytes(filter).unwrap();
    let long_page = format!("https://example.org/{}/", "a".repeat(3000));
    let share = filter_file_share("f.json", &bytes, &long_page).unwrap();
    let exact = share.exact;
    assert!(!exact.link.fits_qr && exact.link.bytes > super::super::QR_MAX_BYTES);
    assert_eq!(exact.qr_svg, None);
    // The compact form does not fit behind such an origin either.
    assert_eq!(share.compact, None);
}

#[test]
fn a_broken_filter_file_or_link_is_an_error_value_with_its_code() {
    let e = filter_file_share("x.json", b"{not json", PAGE).unwrap_err();
    assert_eq!(e.code(), "filter.file");
    for (link, code) in [
        ("https://a.example/", "codec.no_fragment"),
        ("https://a.example/#f=%%%", "codec.base64"),
        ("https://a.example/#f=AAAAAAAA", "codec.magic"),
        ("https://a.example/#r=AAAAAAAA", "codec.magic"),
    ] {
        let e = open_link(link).unwrap_err();
        assert_eq!(e.code(), code, "{link}: {e}");
    }
}

fn job(urls: &[&str]) -> Vec<JobClip> {
    urls.iter()
        .enumerate()
        .map(|(i, u)| JobClip {
            url: u.to_string(),
            role: if i < urls.len() / 2 {
                RecipeRole::Neutral
            } else {
                RecipeRole::Styled
            },
            content: None,
        })
        .collect()
}

#[test]
fn a_job_from_one_folder_becomes_a_recipe_of_paths_below_it() {
    let d = "http://127.0.0.1:8080/dataset/";
    let clips = job(&[
        &format!("{d}dataset-1_walk_normal_001.bvh"),
        &format!("{d}dataset-1_walk_normal_002.bvh"),
        &format!("{d}dataset-1_walk_old_001.bvh"),
        &format!("{d}dataset-1_walk_old_002.bvh"),
    ]);
    let recipe = job_recipe("elderish", Preset::Unified, Some(15), &clips).unwrap();
    assert_eq!(recipe.base_url, d);
    assert_eq!(recipe.clips[2].path, "dataset-1_walk_old_001.bvh");
    assert_eq!(recipe.clips[2].content, "walk");
    assert_eq!(recipe.clips[2].role, RecipeRole::Styled);
    assert_eq!(recipe.url(3).unwrap(), clips[3].url);
    let share = job_recipe_share(&recipe, PAGE).unwrap();
    assert!(share
        .link
        .link
        .starts_with("http://127.0.0.1:8080/index.html#r="));
    assert!(share.link.bytes < 400, "{} bytes", share.link.bytes);
    assert!(share.qr_svg.is_some());
    assert_eq!(open_link(&share.link.link).unwrap(), Opened::Recipe(recipe));
}

#[test]
fn job_clips_in_sibling_folders_share_their_parent_and_other_sites_are_refused() {
    let clips = job(&[
        "https://a.example/d/x/walk_normal_1.bvh",
        "https://a.example/d/y/walk_old_1.bvh",
    ]);
    let recipe = job_recipe("old", Preset::Paper, None, &clips).unwrap();
    assert_eq!(recipe.base_url, "https://a.example/d/");
    assert_eq!(recipe.clips[1].path, "y/walk_old_1.bvh");
    let clips = job(&[
        "https://a.example/walk_normal_1.bvh",
        "https://b.example/walk_old_1.bvh",
    ]);
    let e = job_recipe("old", Preset::Paper, None, &clips).unwrap_err();
    assert_eq!(e.code(), "codec.invalid");
    // A URL the recipe format refuses (markup) fails on encoding.
    let clips = job(&["https://a.example/\"x.bvh", "https://a.example/y.bvh"]);
    let recipe = job_recipe("old", Preset::Paper, None, &clips).unwrap();
    assert_eq!(
        job_recipe_share(&recipe, PAGE).unwrap_err().code(),
        "codec.bad_text"
    );
}

/// The demo walk with three joints renamed: two to aliases the mapper
/// knows, one to a name it cannot read.
fn dialect_walk() -> Clip {
    let mut clip = demo_clip(DemoContent::Walk, DemoStyle::Neutral, 2);
    for (from, to) in [
        ("Hips", "pelvis"),
        ("LeftUpLeg", "l_thigh"),
        ("Spine", "XSpineX"),
    ] {
        let i = clip.skeleton.find(from).unwrap();
        clip.skeleton.joints[i].name = to.into();
    }
    clip.name = "dialect.bvh".into();
    clip
}

#[test]
fn a_clip_with_other_names_is_mapped_and_fitted_so_the_filter_applies() {
    let filter = demo_filter();
    let expected = expected_joints(filter);
    let clip = dialect_walk();
    let mapping = map_clip_joints(&expected, &clip);
    assert!(!mapping.is_identity());
    assert_eq!(mapping.unmapped, vec!["Spine".to_string()]);
    assert!(mapping.pairs.contains(&("Hips".into(), "pelvis".into())));
    assert!(mapping
        .pairs
        .contains(&("LeftUpLeg".into(), "l_thigh".into())));
    assert_eq!(
        apply(filter, &clip).unwrap_err().code(),
        "filter.skeleton_mismatch"
    );

    let fitted = fit_clip(&clip, &mapping);
    assert_eq!(fitted.name, "dialect.mapped.bvh");
    assert_eq!(fitted.skeleton.joints.len(), clip.skeleton.joints.len() + 1);
    assert_eq!(fitted.channel_count(), clip.channel_count() + 3);
    assert_eq!(fitted.frame_count(), clip.frame_count());
    // The clip's own channels are untouched; the added leaf is still.
    let (old, new) = (clip.channel_count(), fitted.channel_count());
    for f in 0..clip.frame_count() {
        assert_eq!(&fitted.values[f * new..f * new + old], clip.frame(f));
        assert_eq!(&fitted.values[f * new + old..(f + 1) * new], &[0.0; 3]);
    }
    // It survives the BVH round trip the page sends it through.
    let reparsed = crate::motion::bvh::parse("fitted.bvh", &crate::motion::bvh::write(&fitted))
        .unwrap()
        .clip;
    assert_eq!(
        map_clip_joints(&expected, &reparsed).unmapped,
        Vec::<String>::new()
    );
    let out = apply(filter, &reparsed).unwrap();
    assert!(out.values.iter().all(|v| v.is_finite()));
    let moved = max_abs_diff(&out.values, &reparsed.values);
    assert!(moved > 1e-3, "the filter moves the fitted clip ({moved})");
}

/// The page's own filters list their joints from the filter file, as a
/// link does; a damaged file is an error naming it, not an empty list.
#[test]
fn a_filter_file_lists_the_joints_a_link_would() {
    let filter = demo_filter();
    let bytes = filter_file_bytes(filter).unwrap();
    assert_eq!(
        filter_file_expected_joints("elderish.filter.json", &bytes).unwrap(),
        expected_joints(filter)
    );
    let err =
        filter_file_expected_joints("broken.filter.json", &bytes[..bytes.len() / 2]).unwrap_err();
    assert!(err.to_string().contains("broken.filter.json"), "{err}");
}

#[test]
fn a_clip_with_the_filters_own_names_needs_no_fitting() {
    let filter = demo_filter();
    let clip = demo_clip(DemoContent::Run, DemoStyle::Neutral, 1);
    let mapping = map_clip_joints(&expected_joints(filter), &clip);
    assert!(mapping.is_identity());
    assert_eq!(fit_clip(&clip, &mapping).values, clip.values);
}

/// A carry filter from the demo walks and runs: two contents, so the
/// link carries the content GP's anchors as well as the pooled change.
fn carry_filter(contents: &[DemoContent]) -> StyleFilter {
    use crate::filter::roles::Role;
    use crate::filter::{Learner, TrainingClip};
    let mut clips = Vec::new();
    for &content in contents {
        let name = format!("{content:?}").to_lowercase();
        clips.push(TrainingClip {
            clip: demo_clip(content, DemoStyle::Neutral, 3),
            content: name.clone(),
            role: Role::Neutral,
        });
        clips.push(TrainingClip {
            clip: demo_clip(content, DemoStyle::Old, 3),
            content: name,
            role: Role::Styled {
                attribute: "elderish".into(),
            },
        });
    }
    let mut learner = Learner::new(&clips, LearnParams::preset(Preset::Carry)).unwrap();
    learner.run().unwrap();
    learner.finish().unwrap()
}

#[test]
fn a_carry_filter_goes_through_every_link_form_and_back() {
    let run = demo_clip(DemoContent::Run, DemoStyle::Neutral, 2);
    for contents in [
        &[DemoContent::Walk][..],
        &[DemoContent::Walk, DemoContent::Run][..],
    ] {
        let filter = carry_filter(contents);
        let carry = filter.model.carry.as_ref().expect("a carry model");
        assert_eq!(carry.contents.len(), contents.len(), "{contents:?}");
        assert!(filter.model.parts.is_empty());
        let original = apply(&filter, &run).unwrap();
        let moved = max_abs_diff(&original.values, &run.values);
        assert!(moved > 1e-3, "the filter changes the run: {moved}");
        for (form, options, tolerance) in [
            ("exact", CompactOptions::exact(), 0.0),
            ("fine", CompactOptions::fine(), 2e-3),
            ("default", CompactOptions::default(), 2e-3),
            ("qr", CompactOptions::qr(), 2e-3),
        ] {
            let payload = encode_filter(&filter, &options).unwrap();
            let decoded = decode_filter(&payload).unwrap();
            assert_eq!(decoded.provenance.preset, "carry");
            let back = decoded.model.carry.as_ref().expect("the carry block");
            assert_eq!(back.contents.len(), carry.contents.len());
            if form == "exact" {
                assert_eq!(back, carry, "exact: the same numbers");
            }
            let out = apply(&decoded, &run).unwrap();
            // Channels as angles: ±2π is the same rotation.
            let d = out
                .values
                .iter()
                .zip(&original.values)
                .map(|(a, b)| crate::motion::rotation::wrap_angle(a - b).abs())
                .fold(0.0, f64::max);
            assert!(d <= tolerance, "{form} {contents:?}: {d} rad");
        }
    }
}

#[test]
fn links_refuse_unknown_flags_and_a_cut_carry_block() {
    let filter = carry_filter(&[DemoContent::Walk]);
    let (version, body) = crate::codec::v1::encode(&filter, &CompactOptions::exact()).unwrap();
    assert!(crate::codec::v1::decode(version, &body).is_ok());
    // Without its last byte the carry block is short.
    assert!(crate::codec::v1::decode(version, &body[..body.len() - 1]).is_err());
    // The same filter without the block decodes as a filter without it,
    // so a carry block is what the flag bit announces.
    let mut plain = filter.clone();
    plain.model.carry = None;
    let (v, b) = crate::codec::v1::encode(&plain, &CompactOptions::exact()).unwrap();
    assert!(crate::codec::v1::decode(v, &b)
        .unwrap()
        .model
        .carry
        .is_none());
    assert!(b.len() < body.len());
    // A recipe names the preset too.
    let clips = job(&[
        "https://a.example/d/walk_normal_1.bvh",
        "https://a.example/d/walk_old_1.bvh",
    ]);
    let recipe = job_recipe("old", Preset::Carry, None, &clips).unwrap();
    let payload = recipe::encode(&recipe).unwrap();
    assert_eq!(recipe::decode(&payload).unwrap().preset, Preset::Carry);
}

/// Issue 19: a filter's stored strengths and parts ride in every link form
/// exactly (a user's slider settings come back as set); a filter without
/// them keeps today's bytes; a link whose block is out of range or cut is
/// refused.
#[test]
fn stored_strengths_and_parts_ride_in_links_and_plain_filters_keep_their_bytes() {
    use crate::filter::{ContactMode, PartStrengths, Shaping, Strengths};
    let plain = carry_filter(&[DemoContent::Walk]);
    let shaping = Shaping {
        strengths: Strengths {
            posture: 0.35,
            dynamics: 1.7,
        },
        parts: PartStrengths::parse("left-arm=0,legs=1.25").unwrap(),
        contacts: ContactMode::Off,
    };
    let mut shaped = plain.clone();
    shaped.set_default_shaping(&shaping);
    for options in [
        CompactOptions::exact(),
        CompactOptions::default(),
        CompactOptions::qr(),
    ] {
        let payload = encode_filter(&shaped, &options).unwrap();
        let back = decode_filter(&payload).unwrap();
        assert_eq!(back.default_shaping(), shaping, "the same six numbers");
        let plain_back = decode_filter(&encode_filter(&plain, &options).unwrap()).unwrap();
        assert_eq!(
            (plain_back.default_strengths, plain_back.default_parts),
            (None, None)
        );
    }
    let (version, body) = crate::codec::v1::encode(&shaped, &CompactOptions::exact()).unwrap();
    let (plain_version, plain_body) =
        crate::codec::v1::encode(&plain, &CompactOptions::exact()).unwrap();
    assert_eq!(version, plain_version);
    assert_eq!(body.len(), plain_body.len() + 6 * 8, "one block of six f64");
    // The rest is the plain body but for the flags byte's bit 2.
    let differing: Vec<(u8, u8)> = body[..plain_body.len()]
        .iter()
        .zip(&plain_body)
        .filter(|(a, b)| a != b)
        .map(|(&a, &b)| (a, b))
        .collect();
    assert_eq!(differing.len(), 1, "{differing:?}");
    assert_eq!(differing[0].0, differing[0].1 | 4);
    // Cut: the block is short.
    assert!(crate::codec::v1::decode(version, &body[..body.len() - 1]).is_err());
    // A part strength of 5 (the last f64 is the right arm) is refused.
    let mut hostile = body.clone();
    let n = hostile.len();
    hostile[n - 8..].copy_from_slice(&5.0f64.to_le_bytes());
    let e = crate::codec::v1::decode(version, &hostile).unwrap_err();
    assert_eq!(e.code(), "codec.invalid", "{e}");
    assert!(e.to_string().contains("shaping"), "{e}");
}
