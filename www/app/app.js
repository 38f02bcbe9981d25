// The app's core loop on the page: clips in (drop, picker, demo), roles,
// training jobs on the Worker pool with progress and cancel, apply with a
// live strength slider (computed on this thread: see localOutput), and
// exports. The page holds the clip bytes and the filter bytes; Workers
// only cache parsed forms (see pool.js).
import { download } from '../dom.js';
import { MSG } from '../protocol.js';
import { addClipRow, clearClipNote, setRole, showClipError, showSummary } from './clips.js';
import { addJobRow, showProgress } from './job-rows.js';
import { attachRemoval } from './remove.js';
import { attachMapJoints, cancelMapping, jointNames } from './map-joints.js';
import { ATTRIBUTION, DEFAULT_BASE_URL, PAPER_CLIP_NAMES, SOURCE_URL, loadDataset } from './dataset.js';
import { offerShare } from './share.js';
import { attachShareOpen, linkInLocation } from './share-open.js';
import { sessionStudyLink } from './to-study.js';

// The dataset button's files: every walk (neutral and styled, the training
// set) and the neutral take of each test content.
const DATASET_NAMES = PAPER_CLIP_NAMES.filter((n) => n.startsWith('dataset-1_walk_') || n.includes('_normal_'));

const $ = (id) => document.getElementById(id);

/** Demo clips for the page with no files, with the roles they play. */
const DEMO_CLIPS = [
  { name: 'demo_walk_neutral', role: { role: 'neutral' } },
  { name: 'demo_walk_old', role: { role: 'styled', attribute: 'elderish' } },
  { name: 'demo_run_neutral', role: { role: 'test' } },
  { name: 'demo_wave_neutral', role: { role: 'test' } },
];

const demoSource = (d) => ({ kind: 'demo', name: d.name, cycles: 3 });
/** Gait cycles of the clip `?demo=NAME` shows. */
const NAMED_DEMO_CYCLES = 2;

/**
 * Starts generating the first demo clip on Worker 0 while the page still
 * opens the GPU (the demo must play within 3 s); `startApp` then finds it
 * loaded. Does nothing when the page will not play the demo.
 */
export function prefetchDemo(pool, params) {
  if (params.get('demo') || params.get('output') || params.get('nodemo') === '1' || linkInLocation()) return;
  const first = DEMO_CLIPS[0];
  pool.ensureClip(0, { id: first.name, name: first.name, source: demoSource(first) }).catch(() => {});
}

/**
 * The demo clip this page will show first, `{name, cycles}` as the app asks
 * the Worker for it (so the page can draw the same clip before the Worker
 * answers: main.js), or null when the page starts with no demo clip.
 */
export function firstDemo(params) {
  if (params.get('output') || linkInLocation()) return null;
  if (params.get('demo')) return { name: params.get('demo'), cycles: NAMED_DEMO_CYCLES };
  if (params.get('nodemo') === '1') return null;
  return { name: DEMO_CLIPS[0].name, cycles: demoSource(DEMO_CLIPS[0]).cycles };
}

export function startApp({ pool, player, params, setStatus, wasm }) {
  const body = document.body;
  // Roles, training sets, the apply menu and the training jobs are
  // decided in Rust (src/app/page_model.rs); `clips` keeps each clip's
  // row, bytes and frames, and reads its role from the model.
  const model = new wasm.PageModel();
  const clips = new Map(); // id -> {id, name, source, row, summary, frames, role (from the list)}
  const filters = new Map(); // id -> {id, attribute, bytes, params?, specs?}
  const jobRows = new Map(); // jobId -> its row
  // The output on show is the model's (src/app/alpha_path.rs); `output`
  // here is what the tests read of it.
  const view = { mode: 'input', input: null, get output() { return model.outputShown() ? outputView() : null; } };

  // --- the player shows the input, and the filtered output beside or over it ---
  let inputShown;
  const inputPromise = new Promise((resolve) => { inputShown = resolve; });

  // `player` may still be a promise: the GPU opens in parallel (seconds on
  // WebGPU under swiftshader) while clips, drops and training already work.
  // Until it opens, `view` holds what to show, and it is shown on opening.
  let gpuPlayer = null;
  Promise.resolve(player).then((p) => {
    gpuPlayer = p;
    gpuPlayer.setContactMarkers($('contact-markers').checked);
    gpuPlayer.setGhostVisible($('ghost').checked);
    if (view.input) showInput(view.input.clip, true);
    show(view.mode);
  }, () => {}); // main.js reports a GPU that fails to open

  function show(mode) {
    view.mode = mode;
    $('view-mode').value = mode;
    const output = mode === 'output' && model.outputShown();
    body.dataset.view = output ? 'output' : 'input';
    if (!gpuPlayer) return;
    if (output) prepared.showIn(gpuPlayer);
    else gpuPlayer.clearOutput();
  }

  /** `opened`: the player just opened and gets the input it missed. */
  function showInput(clip, opened = false) {
    // The paper grid may have put its own clip in the player meanwhile.
    if (!opened && view.input?.id === clip.id && (!gpuPlayer || gpuPlayer.inputName === clip.name)) return;
    if (!opened) {
      view.input = { id: clip.id, name: clip.name, clip };
      model.hideOutput();
      body.dataset.clip = clip.name;
      body.dataset.view = 'input';
    }
    if (!gpuPlayer) return;
    gpuPlayer.setInput(clip.name, clip.summary.skeletonJson, clip.summary.frameTimeSecs, clip.frames);
    performance.mark('stylefilter:input-set');
    inputShown();
  }

  function note(text, code = '') {
    const line = $('app-status');
    line.textContent = text;
    line.dataset.code = code;
  }

  // --- clips ---
  function addClip(name, source, role) {
    const id = model.add(name, source.kind === 'demo', role ? JSON.stringify(role) : undefined);
    const clip = { id, name, source, summary: null, frames: null, get role() { return JSON.parse(model.role(id) ?? 'null') ?? undefined; } };
    clip.row = addClipRow($('clip-rows'), clip, (clipId, r) => {
      model.setRole(clipId, JSON.stringify(r));
      refreshSelects();
    }, (clipId) => removal.removeClip(clipId), (clipId, content) => model.setContent(clipId, content));
    clips.set(id, clip);
    removal.listChanged();
    const loaded = pool.ensureClip(0, clip).then((msg) => {
      // Removed while it loaded: the Worker dropped it too (pool.removeClip).
      if (clip.removed) return null;
      clip.summary = msg.summary;
      clip.frames = msg.frames;
      const [own, ...others] = JSON.parse(model.loaded(id, JSON.stringify(msg.summary.role), msg.summary.guess?.content ?? undefined));
      showSummary(clip.row, msg.summary, own.role);
      showRoles(others);
      refreshSelects();
      countLoaded();
      // Dropped files show at once when nothing else is on show (no demo,
      // no grid cell, no link's clip yet): a user sees what they loaded.
      if (!view.input && !gpuPlayer?.inputName) showInput(clip);
      shareOpen.clipLoaded(clip).catch((e) => note(e.message, e.code ?? 'share'));
      return clip;
    }, (e) => {
      if (clip.removed) return null;
      showClipError(clip.row, e);
      body.dataset.clipErrors = String(Number(body.dataset.clipErrors ?? 0) + 1);
      return null;
    });
    return loaded;
  }

  /** Files from the picker, a drop or the dataset loader: [{name, bytes, role?, url?}]
   *  (`url`: where a public file came from, so a study can point at it and
   *  its filters can share a recipe link). */
  async function addFiles(files) {
    const added = files.map((f) => addClip(f.name, { kind: 'bytes', bytes: f.bytes, url: f.url ?? null }, f.role));
    return Promise.all(added);
  }

  async function addFileList(fileList) {
    const files = await Promise.all([...fileList].map(async (f) => ({ name: f.name, bytes: await f.arrayBuffer() })));
    await retireDemo();
    return addFiles(files);
  }

  // --- the demo makes way for the user's files ---
  // The default demo's clips and filter leave the list when the user's
  // first files come (left in, they were offered for a skeleton they do
  // not fit and a second Train trained them again); "Show the demo" in the
  // clip list's bar brings both back.
  const demoSet = { clips: [], filter: null, jobId: null, retired: false };
  const demoAgain = document.createElement('button');
  demoAgain.id = 'demo-again';
  demoAgain.textContent = 'Show the demo';
  demoAgain.title = 'Bring back the demo clips and their elderish filter';
  demoAgain.hidden = true;
  $('clip-list-controls').append(demoAgain);

  async function retireDemo() {
    // A demo clip removed while it loaded resolved to null.
    const shown = demoSet.clips.filter((c) => c && clips.get(c.id) === c);
    if (!shown.length && !demoSet.filter) return;
    demoSet.retired = true;
    const run = demoSet.jobId && model.runningRun(demoSet.jobId);
    if (run) pool.cancel(run);
    if (demoSet.filter && filters.has(demoSet.filter.id)) removeFilterEntry(demoSet.filter.id);
    if (demoSet.jobId) {
      jobRows.get(demoSet.jobId)?.remove();
      jobRows.delete(demoSet.jobId);
      model.removeJob(demoSet.jobId);
    }
    await removal.retire(shown);
    demoAgain.hidden = false;
    $('clip-list-controls').hidden = false;
    body.dataset.demo = 'retired';
  }

  demoAgain.addEventListener('click', async () => {
    demoAgain.hidden = true;
    demoSet.retired = false;
    if (demoSet.filter) addFilterEntry(demoSet.filter.id, demoSet.filter.attribute, demoSet.filter.bytes, demoSet.filter.label);
    demoSet.clips = await Promise.all(DEMO_CLIPS.map((d) => addClip(d.name, demoSource(d), d.role)));
    refreshSelects();
    body.dataset.demo = 'back';
  });

  function countLoaded() {
    body.dataset.clipsLoaded = String([...clips.values()].filter((c) => c.summary).length);
  }

  /** `clip` left the list (remove.js): nothing on the page shows or uses
   *  it from now on. If it was on show, `next` (a loaded clip) is shown
   *  instead, else no clip, as on a page with none loaded. */
  function clipGone(clip, next) {
    // A joint-mapping prompt about it closes; queued ones go on.
    for (const id of ['clip-mapping', 'share-mapping']) cancelMapping($(id), clip.id);
    if (model.dropClip(clip.id)) freePrepared(false);
    if (view.input?.id === clip.id) {
      if (next) {
        showInput(next);
        show('input');
      } else {
        view.input = null;
        model.hideOutput();
        delete body.dataset.clip;
        show('input');
        gpuPlayer?.clearInput();
      }
    }
    // The apply list's pick follows the preview to the clip shown instead.
    const picked = $('apply-clip').value === clip.id;
    showRoles(JSON.parse(model.remove(clip.id, picked)));
    refreshSelects();
    if (picked && next && view.input?.id === next.id) chooseClip(next.id);
    countLoaded();
  }

  const removal = attachRemoval({ pool, clips, clipGone, note });
  // A clip whose skeleton a filter lacks joints of: "Map joints…" in its
  // row fits a copy to the filter (map-joints.js), as a shared link does.
  const mapJoints = attachMapJoints({ wasm, box: $('clip-mapping'), status: note, addFiles, applyTo });

  /** Roles the list revised (src/app/clip_list.rs), shown in their rows. */
  function showRoles(changes) {
    for (const { clipId, role } of changes) {
      const c = clips.get(clipId);
      if (c?.summary) setRole(c.row, role);
    }
  }

  /** Puts `clipId` in the apply select as the user's choice. */
  function chooseClip(clipId) {
    $('apply-clip').value = clipId;
    model.choose();
    showFilters();
  }

  function refreshSelects() {
    const select = $('apply-clip');
    const menu = JSON.parse(model.applyMenu(select.value || undefined));
    select.replaceChildren(...menu.options.map(({ clipId, label }) => {
      const option = document.createElement('option');
      option.value = clipId;
      option.textContent = label;
      return option;
    }));
    if (menu.selected) select.value = menu.selected;
    showFilters();
  }

  // --- training: the jobs and their runs are the model's (src/app/page_model.rs) ---
  function trainParams() {
    const params = { preset: $('preset').value };
    // Empty: the preset's GP optimiser cycles; a number caps them (quick runs).
    const cycles = Number($('gp-cycles').value);
    if (cycles > 0) params.gpCycles = Math.round(cycles);
    return params;
  }

  /** A job's clip as the pool sends it: the listed clip, or (removed
   *  since) a stand-in the pool refuses with the clip's name. */
  const clipOf = (spec) => clips.get(spec.clipId) ?? { id: spec.clipId, name: spec.name, removed: true };

  /** Train: a job for each of the list's sets that is not training or
   *  trained with these settings; returns [{jobId, done}]. */
  function startTraining() {
    const plan = JSON.parse(model.train(JSON.stringify(trainParams())));
    if (plan.selectFilter && filters.has(plan.selectFilter)) $('filter').value = plan.selectFilter;
    if (plan.note) note(plan.note.text, plan.note.code);
    return plan.jobs.map(newJob);
  }

  /** The job's row and first run; `done` resolves with its filter or null. */
  function newJob(jobId) {
    const { attribute } = JSON.parse(model.jobs()).find((j) => j.id === jobId);
    jobRows.set(jobId, addJobRow($('jobs'), jobId, attribute, { pool, onRetrain: () => runJob(jobId) }));
    return { jobId, done: runJob(jobId) };
  }

  /** Trains one job with fixed params (a recipe's, `specs` [{clip, role,
   *  attribute?, content?}]); resolves with its filter or null. */
  function trainJob(attribute, specs, params) {
    const clipsJson = JSON.stringify(specs.map((s) => ({ clipId: s.clip.id, role: s.role, ...(s.role === 'styled' ? { attribute: s.attribute } : {}), content: s.content ?? null })));
    return newJob(model.addJob(attribute, clipsJson, JSON.stringify(params))).done;
  }

  /** Shows what the model says of a job in its row. */
  function showJobState(row, job) {
    Object.assign(row.dataset, { runs: String(job.runs), runId: job.runId, state: job.state, slot: String(job.slot) });
    row.querySelector('.job-text').textContent = job.text;
  }

  /** Runs (or reruns) a job; resolves with its filter or null. */
  function runJob(jobId) {
    const row = jobRows.get(jobId);
    const job = JSON.parse(model.startRun(jobId, JSON.stringify(trainParams()), Int32Array.from(pool.slotLoads())) ?? 'null');
    if (!job) return Promise.resolve(null);
    showJobState(row, job);
    row.querySelector('progress').value = 0;
    const startedMs = performance.now();
    const specs = job.specs.map((s) => ({ ...s, clip: clipOf(s) }));
    const done = pool.train(job.runId, job.slot, specs, job.runParams, (p) => {
      if (model.isCurrent(job.runId)) showProgress(row, p);
    });
    return done.then((msg) => {
      const secs = (performance.now() - startedMs) / 1000;
      const now = JSON.parse(model.trained(job.runId, secs, msg.stepRatio, JSON.stringify(msg.notes)) ?? 'null');
      if (!now) return null;
      showProgress(row, msg.progress);
      showJobState(row, now);
      row.dataset.trainSecs = secs.toFixed(3);
      const filter = addFilterEntry(now.filterId, msg.attribute, msg.bytes, now.label, { params: now.runParams, specs });
      offerShare(row, wasm, filter);
      return filter;
    }, (e) => {
      const now = JSON.parse(model.failed(job.runId, e.code ?? '', e.message) ?? 'null');
      if (!now) return null;
      showJobState(row, now);
      row.dataset.code = e.code ?? '';
      return null;
    });
  }

  /** Lists a filter (trained, or opened from a share link) under `id`. */
  function addFilterEntry(id, attribute, bytes, label, meta = {}) {
    // A retrained job replaces its filter; Workers reload it on next use.
    for (const slot of pool.slots) slot?.filters.delete(id);
    // The page's own output of the replaced filter goes with it, so the
    // player never shows frames of a filter no longer listed.
    const dropped = model.dropFilter(id);
    if (dropped) freePrepared(dropped === 'shown');
    filters.set(id, { id, attribute, bytes, label, ...meta, shareBytes: () => shapedBytes(filters.get(id)) });
    model.listFilter(id, label, `${attribute}.filter.json`, new Uint8Array(bytes));
    showFilters(id);
    return filters.get(id);
  }

  /** The filter menu as the model has it (src/app/filter_menu.rs), with
   *  `selected` selected: a filter the chosen clip's skeleton does not fit
   *  says "needs Map joints…" (offered, but not as if it would just apply). */
  function showFilters(selected = $('filter').value) {
    const clip = clips.get($('apply-clip').value);
    const loaded = clip?.summary ? clip : null;
    const menu = JSON.parse(model.filterMenu(loaded?.name, loaded ? JSON.stringify(jointNames(loaded)) : undefined, selected || undefined));
    $('filter').replaceChildren(...menu.options.map(({ filterId, label, fits }) => {
      const option = document.createElement('option');
      option.value = filterId;
      option.textContent = label;
      option.dataset.fits = String(fits);
      return option;
    }));
    if (menu.selected) $('filter').value = menu.selected;
    body.dataset.filters = String(menu.options.length);
  }

  /** Takes filter `id` out of the menu (the demo's, making way). */
  function removeFilterEntry(id) {
    if (model.dropFilter(id)) freePrepared(true);
    filters.delete(id);
    model.removeFilter(id);
    for (const slot of pool.slots) slot?.filters.delete(id);
    showFilters();
  }

  // --- apply, live α ---
  /** Selects a filter and a clip and applies (a shared link's clips). */
  function applyTo(filterId, clipId) {
    $('filter').value = filterId;
    chooseClip(clipId);
    return applyNow();
  }

  function applyRequest() {
    const filter = filters.get($('filter').value);
    const clip = clips.get($('apply-clip').value);
    if (!filter || !clip?.summary) return null;
    return { filter, clip, alpha: Number($('alpha').value), speed: $('speed-mode').value, shaping: shapingNow() };
  }

  // --- how much and where: posture, dynamics, parts, feet (filter::Shaping) ---
  const PARTS = { legs: 'part-legs', spineHead: 'part-spine', leftArm: 'part-left-arm', rightArm: 'part-right-arm' };
  /** The controls as a Shaping; a ticked part keeps the strength its filter stored. */
  function shapingNow() {
    const parts = {};
    for (const [key, id] of Object.entries(PARTS)) parts[key] = $(id).checked ? Number($(id).dataset.strength ?? 1) : 0;
    return { strengths: { posture: Number($('posture').value), dynamics: Number($('dynamics').value) }, parts, contacts: $('contacts').value };
  }
  /** A newly chosen filter's stored strengths and parts on the controls (feet stay the user's). */
  function showShaping({ strengths, parts }) {
    $('posture').value = strengths.posture;
    $('dynamics').value = strengths.dynamics;
    for (const [key, id] of Object.entries(PARTS)) {
      $(id).checked = parts[key] > 0;
      $(id).dataset.strength = String(parts[key] > 0 ? parts[key] : 1);
    }
    showShapingValues();
  }
  function showShapingValues() {
    for (const id of ['posture', 'dynamics']) $(`${id}-value`).textContent = Number($(id).value).toFixed(2);
  }
  /** The filter file as Export filter and Share give it: the selected filter with the controls' strengths and parts. */
  function shapedBytes(filter) {
    if (filter.id !== $('filter').value) return filter.bytes;
    return wasm.filterWithShaping(`${filter.attribute}.filter.json`, new Uint8Array(filter.bytes), JSON.stringify(shapingNow())).buffer;
  }

  // The α path is the page's own (issue 5: redrawn within one frame): one
  // `prepare` request per (filter, clip) pair brings the Worker's deltas
  // and the clip as one Float64Array, the page's wasm rebuilds the
  // prepared output from them (wasm.AlphaOutput, src/app/workspace/local.rs),
  // and each α or speed change computes the output here and hands it to
  // the player, with no Worker round trip: the next animation frame draws
  // it. The frames equal the Worker's `apply` reply at the same α. Which
  // pair `prepared` is, and whether it is on show, is the model's.
  let prepared = null; // the prepared pair's wasm.AlphaOutput

  /** The model dropped the prepared output; `shown`: it leaves the player. */
  function freePrepared(shown) {
    if (shown) show(view.mode);
    prepared?.free();
    prepared = null;
  }

  /** The pair's AlphaOutput, asking the Worker only for a new pair; null
   *  when its filter was listed again or its clip left meanwhile. */
  async function localOutput(req) {
    const [f, c] = [req.filter.id, req.clip.id];
    if (model.isPrepared(f, c)) return prepared;
    model.preparing(f, c);
    await Promise.all([pool.ensureClip(0, req.clip), pool.ensureFilter(0, req.filter)]);
    const msg = await pool.request(0, MSG.prepare, { filterId: f, clipId: c });
    const output = new wasm.AlphaOutput(msg.parts, msg.values);
    if (!model.preparedFilterIs(f)) showShaping(JSON.parse(output.defaultShaping));
    const wasShown = model.outputShown();
    const held = model.came(f, c);
    freePrepared(wasShown);
    if (held) prepared = output;
    else output.free();
    return prepared;
  }

  /** How close the applied filter comes to a real styled take of the
   *  clip's content, when one is loaded (the Worker picks the takes by
   *  name: src/app/workspace/mod.rs `evaluate`): shown in the filter's job
   *  row, else in the status line. */
  async function showClosure(req) {
    let msg;
    try {
      msg = await pool.request(0, MSG.evaluate, { filterId: req.filter.id, clipId: req.clip.id, alpha: req.alpha, shaping: req.shaping });
    } catch {
      return; // the apply itself reported any problem
    }
    // The real take, time-aligned to this output, under it in the preview.
    if (view.input?.id === req.clip.id && gpuPlayer) {
      if (msg.ghost && msg.frames) gpuPlayer.setGhost(msg.ghost.name, msg.ghost.skeletonJson, msg.ghost.frameTimeSecs, msg.frames);
      else gpuPlayer.clearGhost();
      body.dataset.ghost = gpuPlayer.ghostName;
    }
    if (msg.rotationClosure === null || msg.rotationClosure === undefined) return;
    const sign = (v) => `${v >= 0 ? '+' : ''}${v.toFixed(2)}`;
    const text = `closure on ${req.clip.name} at α ${msg.alpha.toFixed(2)}: rotation ${sign(msg.rotationClosure)}, position ${sign(msg.positionClosure)} (vs ${msg.styled.join(', ')}; 1 = the real take, 0 = no change)`;
    const row = jobRows.get(req.filter.id.replace(/^f-/, ''));
    if (!row) {
      note(text, '');
      return;
    }
    let line = row.querySelector('.job-closure');
    if (!line) {
      line = document.createElement('div');
      line.className = 'job-closure';
      row.append(line);
    }
    line.textContent = text;
    line.dataset.rotation = String(msg.rotationClosure);
    line.dataset.position = String(msg.positionClosure);
  }

  /** The output on show as the tests read it; `frames`: a copy. */
  function outputView() {
    const output = prepared;
    return {
      skeletonJson: clips.get(model.preparedClip())?.summary.skeletonJson,
      frameTimeSecs: output.frameTimeSecs,
      get frames() { return output.frames(); },
    };
  }

  /** Computes the output at the request's α and speed on this thread and
   *  shows it (the rAF loop draws it next). */
  function showAlpha(req, output) {
    // The output beside its own input: the paper grid or a picked clip
    // may have put another in the player meanwhile.
    showInput(req.clip);
    output.compute(req.alpha, req.speed, JSON.stringify(req.shaping));
    model.showOutput();
    show('output');
    body.dataset.outputAlpha = String(output.alpha);
    body.dataset.outputFrames = String(output.frameCount);
    // An order-sensitive sum of the frames (tests tell outputs apart by
    // it), summed in wasm: no copy of the frames per move.
    body.dataset.outputChecksum = output.checksum().toPrecision(12);
    body.dataset.applied = String(Number(body.dataset.applied ?? 0) + 1);
    note(`${req.clip.name} filtered by ${req.filter.attribute} at α ${output.alpha}`);
    return { alpha: output.alpha, frameTimeSecs: output.frameTimeSecs, frameCount: output.frameCount };
  }

  async function applyNow() {
    const req = applyRequest();
    if (!req) {
      note('Apply needs a trained filter and a loaded clip.', 'app.nothing_to_apply');
      return null;
    }
    // One at a time: another asked for meanwhile runs after (finally).
    if (!model.applyBegin()) return null;
    try {
      // A new pair needs a Worker round trip (seconds while that Worker
      // also trains): said meanwhile, replaced by the result's line.
      if (!model.isPrepared(req.filter.id, req.clip.id)) {
        // (No code: a code marks a failure, and tests wait on that.)
        note(`Preparing ${req.clip.name} for ${req.filter.attribute}…`);
      }
      const output = await localOutput(req);
      // Removed while its parts came: its output goes with it.
      if (req.clip.removed) {
        clipGone(req.clip, null);
        return null;
      }
      clearClipNote(req.clip.row);
      // The slider may have moved while the parts came: its value now.
      const now = applyRequest();
      // This pair's output is not drawn once another pair is chosen. A
      // filter retrained for the same clip is applied next (in finally); a
      // clip picked meanwhile stays on show as the input and waits for
      // Apply (or an α move).
      if (!model.settle(req.filter.id, req.clip.id, now?.filter.id, now?.clip.id)) return null;
      const shown = showAlpha(now, output);
      showClosure(now);
      return shown;
    } catch (e) {
      // A clip removed meanwhile: its removal said so already.
      if (req.clip.removed) return null;
      showClipError(req.clip.row, e);
      if (e.code === 'filter.skeleton_mismatch') mapJoints.offer(req.clip, req.filter);
      note(e.message, e.code ?? '');
      return null;
    } finally {
      if (model.applyEnd()) applyNow();
    }
  }

  /** An α or speed change: at once on this thread when the pair on show
   *  is prepared, else through applyNow. */
  function moveAlpha() {
    if (!model.outputShown()) {
      // Said, not silent: the slider sits under the preview, whatever shows.
      note('α and speed act on a filtered clip: choose a filter and a clip, then Apply.', 'app.alpha_no_output');
      return;
    }
    const req = applyRequest();
    if (!req || model.applyInFlight() || !model.isPrepared(req.filter.id, req.clip.id)) {
      applyNow();
      return;
    }
    try {
      showAlpha(req, prepared);
    } catch (e) {
      note(e.message, e.code ?? '');
    }
  }

  async function exportBvh() {
    const req = applyRequest();
    if (!req) return note('Export needs a trained filter and a loaded clip.', 'app.nothing_to_export');
    try {
      await Promise.all([pool.ensureClip(0, req.clip), pool.ensureFilter(0, req.filter)]);
      const msg = await pool.request(0, MSG.exportBvh, { filterId: req.filter.id, clipId: req.clip.id, alpha: req.alpha, speed: req.speed, shaping: req.shaping });
      download(msg.fileName, msg.bytes, 'text/plain');
    } catch (e) {
      showClipError(req.clip.row, e);
      note(e.message, e.code ?? '');
    }
  }

  function exportFilter() {
    const filter = filters.get($('filter').value);
    if (!filter) return note('No filter trained yet.', 'app.nothing_to_export');
    try {
      download(`${filter.attribute}.filter.json`, shapedBytes(filter), 'application/json');
    } catch (e) {
      note(e.message, e.code ?? 'app.export');
    }
  }

  // --- this session as a perception study (www/app/to-study.js) ---
  function designStudy() {
    try {
      const out = sessionStudyLink(wasm, { clips, filters, alpha: Number($('alpha').value), appUrl: `${location.origin}${location.pathname}` });
      const a = $('design-study-link');
      a.href = out.href;
      a.textContent = `Open the study designer: ${out.inputs} inputs and ${out.outputs} filtered outputs (link of ${out.length} characters)`
        + (out.skipped.length ? `; left out, too large to embed: ${out.skipped.join(', ')}` : '');
      a.hidden = false;
      body.dataset.sessionStudy = 'ready';
    } catch (e) {
      note(e.message, e.code ?? 'app.study');
    }
  }

  // --- the dataset button: the same path as dropped files ---
  async function loadDatasetClips() {
    const button = $('dataset-load');
    const status = $('dataset-status');
    button.disabled = true;
    status.dataset.code = '';
    try {
      const files = await loadDataset({
        baseUrl: $('dataset-url').value,
        names: DATASET_NAMES,
        onProgress: ({ done, total }) => { status.textContent = `fetched ${done} / ${total}`; },
      });
      // Walks train; the other contents are what the filters are for.
      const withRoles = files.map((f) => (f.name.startsWith('dataset-1_walk_') ? f : { ...f, role: { role: 'test' } }));
      await retireDemo();
      await addFiles(withRoles);
      status.textContent = `${files.length} clips loaded`;
    } catch (e) {
      status.textContent = e.message;
      status.dataset.code = e.code ?? 'dataset';
    } finally {
      button.disabled = false;
    }
  }

  // --- wiring ---
  $('dataset-url').value = params.get('dataset') ?? DEFAULT_BASE_URL;
  $('gp-cycles').value = params.get('gpCycles') ?? '';
  $('dataset-licence').textContent = `${ATTRIBUTION} Source: ${SOURCE_URL}`;
  $('dataset-load').addEventListener('click', loadDatasetClips);
  $('file-input').addEventListener('change', (e) => {
    addFileList(e.target.files);
    e.target.value = '';
  });
  const drop = $('drop');
  drop.addEventListener('dragover', (e) => {
    e.preventDefault();
    drop.classList.add('over');
  });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    drop.classList.remove('over');
    if (e.dataTransfer?.files?.length) addFileList(e.dataTransfer.files);
  });
  $('train').addEventListener('click', startTraining);
  $('apply').addEventListener('click', () => {
    // The preview is above the panel: bring it into sight to show the result.
    if (applyRequest()) document.getElementById('view').scrollIntoView({ block: 'nearest' });
    applyNow();
  });
  // Picking a clip shows it at once (its output comes with Apply).
  $('apply-clip').addEventListener('change', () => {
    model.choose();
    showFilters();
    const clip = clips.get($('apply-clip').value);
    if (clip?.summary) {
      showInput(clip);
      show('input');
    }
  });
  $('alpha').addEventListener('input', () => {
    $('alpha-value').textContent = Number($('alpha').value).toFixed(2);
    moveAlpha();
  });
  $('speed-mode').addEventListener('change', moveAlpha);
  for (const id of ['posture', 'dynamics']) {
    $(id).addEventListener('input', () => {
      showShapingValues();
      moveAlpha();
    });
  }
  for (const id of [...Object.values(PARTS), 'contacts']) $(id).addEventListener('change', moveAlpha);
  $('contact-markers').addEventListener('change', (e) => gpuPlayer?.setContactMarkers(e.target.checked));
  $('ghost').addEventListener('change', (e) => gpuPlayer?.setGhostVisible(e.target.checked));
  showShapingValues();
  $('view-mode').addEventListener('change', () => show($('view-mode').value));
  $('export-bvh').addEventListener('click', exportBvh);
  $('export-filter').addEventListener('click', exportFilter);
  $('design-study').addEventListener('click', designStudy);
  $('alpha-value').textContent = Number($('alpha').value).toFixed(2);

  // --- the embedded default: demo clips, a demo filter, input then output ---
  async function startDemo() {
    body.dataset.demo = 'loading';
    const [first, ...rest] = DEMO_CLIPS;
    const walk = await addClip(first.name, demoSource(first), first.role);
    demoSet.clips.push(walk);
    if (walk) {
      showInput(walk);
      // Playing once the player has it (the GPU may still be opening);
      // stamped since navigation started: the 3 s goal for a playing demo.
      inputPromise.then(() => {
        if (body.dataset.demo !== 'loading') return;
        body.dataset.demo = 'input';
        body.dataset.demoInputMs = performance.now().toFixed(0);
      });
    }
    const others = await Promise.all(rest.map((d) => addClip(d.name, demoSource(d), d.role)));
    demoSet.clips.push(...others);
    // The user's files came while the demo loaded: it stays retired.
    if (demoSet.retired) return retireDemo();
    refreshSelects();
    chooseClip(first.name);
    const [job] = startTraining();
    if (!job) return;
    demoSet.jobId = job.jobId;
    const filter = await job.done;
    if (filter) demoSet.filter = { ...filter, label: `${filter.attribute} (demo)` };
    if (demoSet.retired) return retireDemo();
    if (filter && clips.has(first.name)) {
      chooseClip(first.name);
      const msg = await applyNow();
      if (msg) {
        await inputPromise;
        body.dataset.demo = 'output';
        body.dataset.demoOutputMs = performance.now().toFixed(0);
      }
    }
    return others;
  }

  // --- share links: #f= / #r= in the URL replace the demo ---
  const shareOpen = attachShareOpen({
    wasm,
    app: { addFiles, addFilterEntry, applyTo, trainJob, filters, offerShareOn: (row, f) => offerShare(row, wasm, f) },
  });
  const startDefault = () => {
    if (params.get('nodemo') !== '1') startDemo().catch((e) => note(e.message, e.code ?? 'app.demo'));
  };
  // A link pasted into the address bar of the open page.
  window.addEventListener('hashchange', () => {
    const link = linkInLocation();
    if (link) shareOpen.open(link);
  });

  // ?output= (the preview tests) shows a fixed pair: no demo training.
  const demo = params.get('demo') ?? (params.get('output') ? 'demo_walk_neutral' : null);
  const link = linkInLocation();
  if (link) {
    // A broken link shows its message; the page then starts as without one.
    shareOpen.open(link).then((ok) => { if (!ok) startDefault(); });
  } else if (demo) {
    addClip(demo, { kind: 'demo', name: demo, cycles: NAMED_DEMO_CYCLES }).then((clip) => {
      if (clip) showInput(clip);
      else setStatus(`no demo clip ${demo}`);
    });
  } else {
    startDefault();
  }

  /** The paper grid put one of its cells in the player (www/app/paper.js). */
  function gridShown(cell) {
    // The player now holds the grid's clips: what this app had on show is
    // no longer there (α and show start again from the app's own Apply).
    view.input = null;
    model.hideOutput();
    view.mode = 'output';
    body.dataset.view = 'output';
    $('view-mode').value = 'output';
    note(`Showing the grid's ${cell.attribute} filter on ${cell.inputName}; α, speed and show act on the filter and clip chosen here (Apply, or the cell's α… button).`);
  }

  /** A grid cell's filter and input clip taken into this panel (paper.js
   *  "α…"): listed as a filter and a test clip (the clip fetched from the
   *  dataset folder unless a fetched copy is listed) and applied, so α,
   *  speed, show and Export act on them. */
  async function fromGrid({ attribute, filterBytes, clipName, baseUrl }) {
    const id = `grid-${attribute}`;
    addFilterEntry(id, attribute, filterBytes.slice().buffer, `${attribute} (paper grid)`);
    let clip = [...clips.values()].find((c) => c.name === clipName && c.source.url && c.summary && !c.removed);
    if (!clip) {
      note(`Fetching ${clipName} for the grid's ${attribute} filter…`);
      const [file] = await loadDataset({ baseUrl, names: [clipName], concurrency: 1 });
      [clip] = await addFiles([{ ...file, role: { role: 'test' } }]);
    }
    if (!clip) return null; // its row says why it did not load
    return applyTo(id, clip.id);
  }

  return {
    pool, addFiles, clips, filters, view, startTraining, applyNow, show, gridShown, fromGrid, inputShown: inputPromise,
    /** The model's jobs with each spec's clip (the tests read them). */
    get jobs() { return new Map(JSON.parse(model.jobs()).map((j) => [j.id, { ...j, specs: j.specs.map((s) => ({ ...s, clip: clipOf(s) })) }])); },
  };
}
