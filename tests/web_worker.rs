//! wasm-bindgen tests inside a dedicated Worker: the Worker's half of the
//! app (demo generation) runs there with no DOM.
#![cfg(target_arch = "wasm32")]

use stylefilter::web::{
    demo_clip, demo_names, version, worker_protocol, AlphaOutput, WorkerSession,
};
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_dedicated_worker);

#[wasm_bindgen_test]
fn runs_in_a_dedicated_worker_scope() {
    assert!(js_sys::global()
        .dyn_into::<web_sys::DedicatedWorkerGlobalScope>()
        .is_ok());
}

#[wasm_bindgen_test]
fn every_demo_clip_generates_in_a_worker() {
    assert_eq!(version(), env!("CARGO_PKG_VERSION"));
    for name in demo_names() {
        let clip = demo_clip(&name, 1).unwrap();
        let frames: js_sys::Float32Array = js_sys::Reflect::get(&clip, &"frames".into())
            .unwrap()
            .dyn_into()
            .unwrap();
        assert!(frames.length() > 0, "{name}");
        // A transfer needs the array to own its buffer, not view wasm memory.
        assert_eq!(
            frames.byte_length(),
            frames.buffer().byte_length(),
            "{name}"
        );
    }
}

/// What the build writes into pkg/protocol.js: every kind, named as
/// itself, and the version the session checks.
#[wasm_bindgen_test]
fn the_worker_protocol_lists_every_kind_with_the_version() {
    use stylefilter::app::protocol::{Kind, PROTOCOL_VERSION};
    let protocol = worker_protocol();
    assert_eq!(
        get(&protocol, "version").as_f64(),
        Some(f64::from(PROTOCOL_VERSION))
    );
    let kinds: js_sys::Object = get(&protocol, "kinds").dyn_into().unwrap();
    assert_eq!(
        js_sys::Object::keys(&kinds).length() as usize,
        Kind::ALL.len()
    );
    for kind in Kind::ALL {
        assert_eq!(
            get(&kinds, kind.name()).as_string().as_deref(),
            Some(kind.name())
        );
    }
}

fn get(object: &js_sys::Object, key: &str) -> wasm_bindgen::JsValue {
    js_sys::Reflect::get(object, &key.into()).unwrap()
}

fn header_of(out: &js_sys::Object) -> serde_json::Value {
    serde_json::from_str(&get(out, "header").as_string().unwrap()).unwrap()
}

/// The α slider's page-side path through the JS-facing types: a trained
/// filter's `prepared` reply carries its values as a Float64Array that owns
/// its buffer (transferable), and an `AlphaOutput` rebuilt from it gives the
/// frames of the session's own `apply` reply at the same α, bit for bit.
#[wasm_bindgen_test]
fn a_prepared_reply_rebuilds_on_the_page_and_matches_apply() {
    let v = stylefilter::app::protocol::PROTOCOL_VERSION;
    let h = |id: u32, kind: &str, fields: &str| {
        format!(r#"{{"v":{v},"id":{id},"type":"{kind}"{fields}}}"#)
    };
    let mut session = WorkerSession::new();
    for (id, name) in [
        ("n", "demo_walk_neutral"),
        ("o", "demo_walk_old"),
        ("r", "demo_run_neutral"),
    ] {
        let out = session.handle(
            &h(
                1,
                "demoClip",
                &format!(r#","clipId":"{id}","name":"{name}""#),
            ),
            None,
        );
        assert_eq!(header_of(&out)["type"], "clipLoaded");
    }
    let train = r#","jobId":"j","clips":[{"clipId":"n","role":"neutral"},{"clipId":"o","role":"styled","attribute":"elderish"}],"params":{"preset":"unified","gpCycles":3,"maxGpRows":60}"#;
    session.handle(&h(2, "train", train), None);
    let filter_bytes = loop {
        let out = session.step("j", 50, 0.0).expect("the job runs");
        let header = header_of(&out);
        if header["type"] == "trained" {
            break get(&out, "bytes")
                .dyn_into::<js_sys::Uint8Array>()
                .unwrap()
                .to_vec();
        }
        assert_eq!(header["type"], "progress", "{header}");
    };
    let out = session.handle(
        &h(3, "loadFilter", r#","filterId":"f""#),
        Some(filter_bytes),
    );
    assert_eq!(header_of(&out)["type"], "filterLoaded");

    let out = session.handle(&h(4, "prepare", r#","filterId":"f","clipId":"r""#), None);
    let header = header_of(&out);
    assert_eq!(header["type"], "prepared", "{header}");
    let values: js_sys::Float64Array = get(&out, "values").dyn_into().unwrap();
    assert_eq!(
        values.byte_length(),
        values.buffer().byte_length(),
        "owns its buffer"
    );
    let mut local = AlphaOutput::new(header["parts"].as_str().unwrap(), &values.to_vec()).unwrap();
    local.compute(Some(0.8), "frameTime", None).unwrap();

    let out = session.handle(
        &h(
            5,
            "apply",
            r#","filterId":"f","clipId":"r","alpha":0.8,"speed":"frameTime""#,
        ),
        None,
    );
    let frames: js_sys::Float32Array = get(&out, "frames").dyn_into().unwrap();
    let (worker, page) = (frames.to_vec(), local.frames().to_vec());
    assert!(!page.is_empty());
    assert!(
        worker
            .iter()
            .map(|x| x.to_bits())
            .eq(page.iter().map(|x| x.to_bits())),
        "the page's frames are the Worker's"
    );
    assert_eq!(
        local.frame_time_secs(),
        header_of(&out)["frameTimeSecs"].as_f64().unwrap()
    );
    // A speed mode that is not one is an error value, not a panic.
    assert!(local.compute(Some(0.8), "fast", None).is_err());
    // The page's shaping row: kept contacts and the legs masked give the
    // Worker's apply with the same shaping, bit for bit, in the wasm too.
    let shaping =
        r#"{"parts":{"legs":0,"spineHead":1,"leftArm":1,"rightArm":0.5},"contacts":"keep"}"#;
    local
        .compute(Some(0.8), "frameTime", Some(shaping.to_string()))
        .unwrap();
    let shaped = local.frames().to_vec();
    assert!(shaped != page, "the shaping moves the output");
    let out = session.handle(
        &h(
            6,
            "apply",
            &format!(r#","filterId":"f","clipId":"r","alpha":0.8,"speed":"frameTime","shaping":{shaping}"#),
        ),
        None,
    );
    let frames: js_sys::Float32Array = get(&out, "frames").dyn_into().unwrap();
    assert!(
        frames
            .to_vec()
            .iter()
            .map(|x| x.to_bits())
            .eq(shaped.iter().map(|x| x.to_bits())),
        "shaped: the page's frames are the Worker's"
    );
    // A shaping that does not read is an error value naming it.
    assert!(local
        .compute(
            Some(0.8),
            "frameTime",
            Some("{\"contacts\":\"glue\"}".into())
        )
        .is_err());
}

#[wasm_bindgen_test]
fn the_worker_session_answers_headers_with_transferable_bulk() {
    let v = stylefilter::app::protocol::PROTOCOL_VERSION;
    let mut session = WorkerSession::new();
    let out = session.handle(
        &format!(r#"{{"v":{v},"id":1,"type":"demoClip","clipId":"n","name":"demo_walk_neutral"}}"#),
        None,
    );
    let header: serde_json::Value =
        serde_json::from_str(&get(&out, "header").as_string().unwrap()).unwrap();
    assert_eq!(header["type"], "clipLoaded");
    let frames: js_sys::Float32Array = get(&out, "frames").dyn_into().unwrap();
    assert_eq!(frames.byte_length(), frames.buffer().byte_length());
    // A bad header is an error reply, not a throw.
    let out = session.handle(r#"{"v":0,"id":2,"type":"hello"}"#, None);
    let header: serde_json::Value =
        serde_json::from_str(&get(&out, "header").as_string().unwrap()).unwrap();
    assert_eq!(header["code"], "protocol.version");
    // No such job: stepping ends.
    assert!(session.step("none", 1, 0.0).is_none());
}

/// In wasm the independent GPs train in lockstep through `gp::lanes`'s
/// simd128 operations; every output must equal its own single-GP NETLAB
/// run bit for bit there too (ARD and tied widths; six outputs, so a full
/// batch of four and a padded one), as the native test
/// `gp::multi::tests::lockstep_outputs_equal_their_own_runs_across_batches`
/// checks with AVX2. Inputs are exact rationals, so no libm is involved in
/// making them.
#[wasm_bindgen_test]
fn lockstep_gp_training_equals_single_runs_bit_for_bit_in_wasm() {
    use nalgebra::{DMatrix, DVector};
    use stylefilter::gp::{
        GpModel, GpParams, MultiGpConfig, MultiGpTrainer, Prior, ScgOptions, Widths,
    };
    let (n, nin, outputs) = (12, 5, 6);
    let x = DMatrix::from_fn(n, nin, |i, l| ((i * 7 + l * 3) % 11) as f64 / 11.0 - 0.5);
    let t = DMatrix::from_fn(n, outputs, |i, d| {
        ((i * 5 + d * 3 + i * i) % 13) as f64 / 13.0 - 0.5
    });
    for widths in [Widths::Ard, Widths::Tied] {
        let config = MultiGpConfig {
            widths,
            prior: Prior::Gaussian {
                mean: 0.0,
                var: 3.0,
            },
            scg: ScgOptions {
                max_cycles: 30,
                ..ScgOptions::default()
            },
            ..MultiGpConfig::default()
        };
        let mut trainer = MultiGpTrainer::new(x.clone(), t.clone(), config.clone()).unwrap();
        while !trainer.step(7).finished {}
        let (model, reports) = trainer.finish().unwrap();
        for (d, report_d) in reports.iter().enumerate() {
            let td = DVector::from_column_slice(t.column(d).as_slice());
            let p0 = GpParams::zeros(nin, widths);
            let mut single = GpModel::new(x.clone(), td, p0, config.prior.clone()).unwrap();
            let report = single.train(config.scg).unwrap();
            assert_eq!(single.params(), &model.params()[d], "{widths:?} output {d}");
            assert_eq!(report.cycles, report_d.cycles);
            assert_eq!(report.f_final.to_bits(), report_d.f_final.to_bits());
        }
    }
}

/// In wasm the MGPM gradient's products and L⁻¹ Ŷ run in simd128
/// register tiles (`mgpm::products::tiled`, `ProductForm::Tiled`); the
/// analytic gradient must still match central differences there (h =
/// 1e-6, within 1e-5 · max(1, |g|), as the native model tests), at a
/// size that is not a multiple of the tile (51 rows, 5 dimensions).
#[wasm_bindgen_test]
fn mgpm_gradient_from_tiled_products_matches_central_differences_in_wasm() {
    use nalgebra::DMatrix;
    use stylefilter::align::mgpm::{MgpmData, MgpmObjective, Priors};
    let specs = [(17usize, 0usize, 0.0f64), (15, 0, 0.6), (19, 1, -0.5)];
    let motions: Vec<DMatrix<f64>> = specs
        .iter()
        .map(|&(frames, group, phase0)| {
            DMatrix::from_fn(frames, 5, |t, d| {
                let phi = phase0 + std::f64::consts::TAU * t as f64 / frames as f64;
                let wobble = ((t * 7 + d * 3) % 11) as f64 / 110.0;
                (phi + d as f64).sin() + 0.3 * group as f64 * d as f64 + wobble
            })
        })
        .collect();
    let groups: Vec<usize> = specs.iter().map(|s| s.1).collect();
    let data = MgpmData::new(&motions, &groups, 1).unwrap();
    let mut objective = MgpmObjective::new(data, 2, Priors::default());
    let layout = objective.layout;
    let mut params = vec![0.0; layout.len()];
    for m in 0..layout.motions {
        for k in 0..layout.style_dim {
            params[layout.xi(m, k)] = if k == 0 { 1.0 } else { 0.0 } + 0.1 * (m + k) as f64;
        }
        params[layout.theta0(m)] = 0.2 * m as f64;
        params[layout.dtheta(m)] = 0.37 + 0.02 * m as f64;
    }
    params[layout.ln_gamma()] = 0.1;
    params[layout.ln_beta()] = 2.1;
    for d in 0..layout.dims {
        params[layout.ln_w(d)] = 0.05 * d as f64;
    }
    let mut grad = vec![0.0; params.len()];
    assert!(objective.gradient(&params, &mut grad).is_finite());
    let h = 1e-6;
    for (i, g) in grad.iter().enumerate() {
        let (mut plus, mut minus) = (params.clone(), params.clone());
        plus[i] += h;
        minus[i] -= h;
        let central = (objective.value(&plus) - objective.value(&minus)) / (2.0 * h);
        assert!(
            (g - central).abs() <= 1e-5 * g.abs().max(1.0),
            "param {i}: analytic {g}, central {central}"
        );
    }
}

/// The four bench walks (neutral 001/002, old 001/002) and an unseen run,
/// embedded from ../shared at compile time: a missing file fails the build,
/// loudly.
const BENCH_CLIPS: [(&str, &str); 5] = [
    (
        "dataset-1_walk_normal_001.bvh",
        include_str!("../../shared/data/bandai-namco-1/data/dataset-1_walk_normal_001.bvh"),
    ),
    (
        "dataset-1_walk_normal_002.bvh",
        include_str!("../../shared/data/bandai-namco-1/data/dataset-1_walk_normal_002.bvh"),
    ),
    (
        "dataset-1_walk_old_001.bvh",
        include_str!("../../shared/data/bandai-namco-1/data/dataset-1_walk_old_001.bvh"),
    ),
    (
        "dataset-1_walk_old_002.bvh",
        include_str!("../../shared/data/bandai-namco-1/data/dataset-1_walk_old_002.bvh"),
    ),
    (
        "dataset-1_run_normal_001.bvh",
        include_str!("../../shared/data/bandai-namco-1/data/dataset-1_run_normal_001.bvh"),
    ),
];

/// Clip `i` of [`BENCH_CLIPS`].
fn bench_clip(i: usize) -> stylefilter::Clip {
    stylefilter::motion::bvh::parse(BENCH_CLIPS[i].0, BENCH_CLIPS[i].1)
        .unwrap()
        .clip
}

/// The paper preset is a well-conditioned function of its data, so the wasm
/// build trains the same filter as the native one: trained here on the
/// bench walks (embedded from ../shared at compile time; a missing file
/// fails the build, loudly) and compared, by its output on an unseen run,
/// with the filter `examples/paper_check --write` recorded natively
/// (tests/fixtures/paper_bench_walks.filter.json): within 0.01° mean per
/// joint.
#[wasm_bindgen_test]
fn paper_preset_trains_in_wasm_the_filter_the_native_build_recorded() {
    use stylefilter::filter::{ApplyOptions, FilterPredictor, LearnParams, Preset, SpeedMode};
    let training =
        stylefilter::app::bench_suite::walk_training_clips((0..4).map(bench_clip).collect())
            .unwrap();
    let wasm_filter =
        stylefilter::app::experiment::train(&training, LearnParams::preset(Preset::Paper)).unwrap();
    let native: stylefilter::filter::StyleFilter =
        serde_json::from_str(include_str!("fixtures/paper_bench_walks.filter.json")).unwrap();
    let run = bench_clip(4);
    let options = ApplyOptions {
        alpha: 1.0,
        speed: SpeedMode::Keep,
        ..Default::default()
    };
    let out = |f: &stylefilter::filter::StyleFilter| {
        FilterPredictor::new(f)
            .unwrap()
            .apply(&run, &options)
            .unwrap()
    };
    let (mean_deg, worst_deg) = stylefilter::app::experiment::joint_rotation_difference_deg(
        &out(&wasm_filter),
        &out(&native),
    )
    .unwrap();
    assert!(
        mean_deg < 0.01,
        "wasm and native paper filters differ by {mean_deg}° mean per joint (worst {worst_deg}°)"
    );
    assert!(
        (wasm_filter.step_ratio - native.step_ratio).abs() < 1e-4,
        "step ratios {} vs {}",
        wasm_filter.step_ratio,
        native.step_ratio
    );
    // Not to the byte: its training rows differ by ~1e-7 rad. The likely
    // cause (not isolated): natively nalgebra's large matrix products run
    // matrixmultiply's AVX/FMA kernels, picked at run time, which round
    // differently from wasm's. The carry preset is byte-identical (below).
}

/// Panics with the first differing stretch of two filter files.
fn assert_bytes_equal(what: &str, wasm: &[u8], native: &[u8]) {
    if wasm == native {
        return;
    }
    let (wasm, native) = (
        String::from_utf8_lossy(wasm),
        String::from_utf8_lossy(native),
    );
    let at = wasm
        .bytes()
        .zip(native.bytes())
        .position(|(a, b)| a != b)
        .unwrap_or(wasm.len().min(native.len()));
    let around = |s: &str| {
        s.get(at.saturating_sub(40)..(at + 40).min(s.len()))
            .unwrap_or("")
            .to_string()
    };
    panic!(
        "wasm and native {what} filters differ at byte {at} ({} vs {} bytes): wasm …{}… native …{}…",
        wasm.len(),
        native.len(),
        around(&wasm),
        around(&native)
    );
}

/// The carry preset (the default) has no optimiser and no chaotic step, so
/// the browser trains the very bytes the native build writes: the bench
/// walks' filter, compared with tests/fixtures/carry_bench_walks.filter.json
/// (kept current by tests/filter_carry.rs). A recipe link retrained in the
/// page and by `stylefilter train --recipe` therefore gives one file.
#[wasm_bindgen_test]
fn carry_preset_trains_in_wasm_the_bytes_the_native_build_recorded() {
    use stylefilter::filter::{LearnParams, Preset};
    let training =
        stylefilter::app::bench_suite::walk_training_clips((0..4).map(bench_clip).collect())
            .unwrap();
    let filter =
        stylefilter::app::experiment::train(&training, LearnParams::preset(Preset::Carry)).unwrap();
    let bytes = stylefilter::app::workspace::files::filter_file_bytes(&filter).unwrap();
    assert_bytes_equal(
        "carry",
        &bytes,
        include_bytes!("fixtures/carry_bench_walks.filter.json"),
    );
}
