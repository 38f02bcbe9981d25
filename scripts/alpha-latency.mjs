#!/usr/bin/env node
// The α slider's latency on the app page, for one or more copies of the app
// (folders with index.html, www/ and a built pkg/), measured in alternation:
// a 1,000-frame clip (dataset-1_walk_normal_001.bvh's frames repeated, as
// the bench suite's apply workloads do) is filtered by a quickly trained
// filter (the four bench walks, unified preset, a few GP cycles), then the
// slider is moved ROUNDS times. Per move: `ready`, from the slider's input
// event to the player holding the new output (the page's data-applied
// counter, seen by a MutationObserver, not a polling loop), and `drawn`,
// to the first frame presented after that, with which frame after the
// input that was (1: the next frame). Each move comes after a random
// delay of up to one frame gap, as a person's input does. Prints medians
// per copy. Since issue 5's page-side α path (www/app/app.js,
// src/app/workspace/local.rs) the page computes the output itself in the
// input event, so `ready` is that work and `drawn` adds the wait for the
// next animation frame; a copy from before sends each move to the Worker
// (its round trip is timed apart below, as are the page's own compute and
// showIn when the copy has them).
//
//   node scripts/alpha-latency.mjs [--moves N] [--backend webgl2|webgpu]
//       [--contacts off|keep|input] [--slider alpha|posture|dynamics] [ROOT...]
//
// --contacts sets the page's feet control before the clip is applied (keep:
// every move also pins the feet with the two-bone IK, issue 19); --slider
// picks the control that is moved (each recombines the same deltas).
//
// Needs ../shared (the dataset, served under /dataset/).
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { launch, waitForFrames } from '../tests/e2e/harness.mjs';
import { DATASET_DIR, startServer } from './serve.mjs';
import { median, takeOption } from './args.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => takeOption(args, name, fallback);
const moves = Number(option('--moves', '30'));
const backend = option('--backend', 'webgl2');
const contacts = option('--contacts', 'off');
const sliderId = option('--slider', 'alpha');
const FRAMES = 1000;
const roots = (args.length ? args : ['.']).map((r) => resolve(r));

/** `name`'s MOTION rows repeated to `frames` rows: a valid BVH text. */
function repeatedBvh(name, frames) {
  const text = readFileSync(join(DATASET_DIR, name), 'utf8');
  const at = text.search(/^Frames:/m);
  const lines = text.slice(at).split('\n');
  const rows = lines.slice(2).filter((l) => l.trim());
  const out = Array.from({ length: frames }, (_, i) => rows[i % rows.length]);
  return `${text.slice(0, at)}Frames: ${frames}\n${lines[1]}\n${out.join('\n')}\n`;
}

const WALKS = ['dataset-1_walk_normal_001.bvh', 'dataset-1_walk_normal_002.bvh', 'dataset-1_walk_old_001.bvh', 'dataset-1_walk_old_002.bvh'];
const files = [
  ...WALKS.map((name) => ({ name, text: readFileSync(join(DATASET_DIR, name), 'utf8') })),
  { name: 'walk_1000f.bvh', text: repeatedBvh(WALKS[0], FRAMES), test: true },
];

for (const root of roots) {
  const { server, url } = await startServer({ root });
  const browser = await launch(backend);
  const page = await browser.context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(`${url}?backend=${backend}&nodemo=1&gpCycles=3`);
  await waitForFrames(page, 1);
  const result = await page.evaluate(async ({ files, moves, contacts, sliderId }) => {
    const app = globalThis.stylefilterApp;
    const enc = new TextEncoder();
    await app.addFiles(files.map((f) => ({ name: f.name, bytes: enc.encode(f.text).buffer, ...(f.test ? { role: { role: 'test' } } : {}) })));
    const [jobId] = app.startTraining();
    const filter = await app.jobs.get(jobId).done;
    if (!filter) throw new Error('training failed');
    const clip = [...app.clips.values()].find((c) => c.name === 'walk_1000f.bvh');
    document.getElementById('apply-clip').value = clip.id;
    // Copies from before the feet control have no #contacts.
    if (document.getElementById('contacts')) document.getElementById('contacts').value = contacts;
    await app.applyNow();
    const body = document.body;
    // Resolves at the first change of body[data-<attr>] after the call.
    const changed = (attr) => new Promise((ok) => {
      const obs = new MutationObserver(() => { obs.disconnect(); ok(performance.now()); });
      obs.observe(body, { attributes: true, attributeFilter: [attr] });
    });
    // The animation frames' pace on this machine, for scale: `drawn`
    // waits for the next one.
    const gaps = [];
    for (let i = 0, last = await new Promise(requestAnimationFrame); i < 30; i++) {
      const now = await new Promise(requestAnimationFrame);
      gaps.push(now - last);
      last = now;
    }
    const gap = [...gaps].sort((a, b) => a - b)[Math.floor(gaps.length / 2)];
    const slider = document.getElementById(sliderId);
    const ready = [], drawn = [], handler = [], framesLate = [];
    for (let i = 0; i < moves; i++) {
      const alpha = (0.5 + (i % 10) * 0.1).toFixed(2);
      // A person's input comes at any time in a frame, not just after one
      // was drawn (where the last move's wait left off): a random delay of
      // up to one frame gap before each move.
      await new Promise((ok) => setTimeout(ok, Math.random() * gap));
      const applied = changed('data-applied');
      const framesAtInput = Number(body.dataset.framesDrawn);
      const t0 = performance.now();
      slider.value = alpha;
      slider.dispatchEvent(new Event('input'));
      // The input handler itself (on the page's path: all of the work).
      handler.push(performance.now() - t0);
      const tReady = await applied;
      const tDrawn = await changed('data-frames-drawn');
      ready.push(tReady - t0);
      drawn.push(tDrawn - t0);
      // Which frame after the input first showed the new output (1: the
      // next one, i.e. within one frame).
      framesLate.push(Number(body.dataset.framesDrawn) - framesAtInput);
    }
    // The parts: the Worker's apply round trip alone, and the Player's
    // setOutput alone, each timed on its own.
    const filterId = document.getElementById('filter').value;
    const trip = [], set = [];
    let last = null;
    for (let i = 0; i < moves; i++) {
      const t0 = performance.now();
      last = await app.pool.request(0, 'apply', { filterId, clipId: clip.id, alpha: 0.5 + (i % 10) * 0.1, speed: 'frameTime' });
      trip.push(performance.now() - t0);
    }
    // main.js's handle (absent in older copies: then only the round trip).
    const player = globalThis.stylefilterPlayer ?? null;
    if (player) {
      for (let i = 0; i < moves; i++) {
        const t0 = performance.now();
        player.setOutput(clip.summary.skeletonJson, last.frameTimeSecs, last.frames);
        set.push(performance.now() - t0);
      }
    }
    const pageWasm = await import('/pkg/stylefilter.js');
    const wasmHasAlphaOutput = typeof pageWasm.AlphaOutput === 'function';
    // The page-side path's two parts (copies with wasm.AlphaOutput).
    const compute = [], showIn = [];
    const local = app.view.output?.local ?? null;
    if (local && player) {
      for (let i = 0; i < moves; i++) {
        const t0 = performance.now();
        local.compute(0.5 + (i % 10) * 0.1, 'frameTime', JSON.stringify({ contacts }));
        const t1 = performance.now();
        local.showIn(player);
        compute.push(t1 - t0);
        showIn.push(performance.now() - t1);
      }
    }
    // Once per (filter, clip) pair on the page-side path: the Worker's
    // `prepare` reply (the pair is cached there: its parts copied out and
    // transferred) and the page's rebuild of the prepared output from it.
    const prepareTrip = [], rebuild = [];
    let partsBytes = 0;
    if (wasmHasAlphaOutput) {
      for (let i = 0; i < Math.min(moves, 10); i++) {
        const t0 = performance.now();
        const parts = await app.pool.request(0, 'prepare', { filterId, clipId: clip.id });
        const t1 = performance.now();
        const output = new pageWasm.AlphaOutput(parts.parts, parts.values);
        rebuild.push(performance.now() - t1);
        prepareTrip.push(t1 - t0);
        partsBytes = parts.values.byteLength;
        output.free();
      }
    }
    // The Worker's wasm work alone: the same session API on this thread.
    const wasm = await import('/pkg/stylefilter.js');
    const session = new wasm.WorkerSession();
    const { PROTOCOL_VERSION } = await import('/www/protocol.js');
    const header = (type, id, fields) => JSON.stringify({ v: PROTOCOL_VERSION, id, type, ...fields });
    const clipBytes = new Uint8Array(clip.source.bytes);
    session.handle(header('loadClip', 1, { clipId: 'c', name: clip.name }), clipBytes);
    session.handle(header('loadFilter', 2, { filterId: 'f' }), new Uint8Array(app.filters.get(filterId).bytes));
    const handle = [];
    for (let i = 0; i < moves; i++) {
      const t0 = performance.now();
      const out = session.handle(header('apply', 3 + i, { filterId: 'f', clipId: 'c', alpha: 0.5 + (i % 10) * 0.1, speed: 'frameTime' }));
      handle.push(performance.now() - t0);
      if (!out.frames) throw new Error(out.header);
    }
    session.free();
    return { prepareTrip, rebuild, partsBytes, ready, drawn, handler, gaps, framesLate, trip, set, compute, showIn, handle, frames: body.dataset.outputFrames };
  }, { files, moves, contacts, sliderId });
  console.log(`${root} (${backend}, ${result.frames} output frames, ${sliderId} moved, contacts ${contacts}): ready median ${median(result.ready).toFixed(2)} ms, ` +
    `drawn median ${median(result.drawn).toFixed(2)} ms, input handler median ${median(result.handler).toFixed(2)} ms ` +
    `(animation frame gap median ${median(result.gaps).toFixed(1)} ms), drawn in frame ${median(result.framesLate)} after the input (median; ` +
    `within the next frame ${result.framesLate.filter((n) => n <= 1).length} of ${result.framesLate.length}); Worker apply round trip median ${median(result.trip).toFixed(2)} ms` +
    `${result.set.length ? `, setOutput median ${median(result.set).toFixed(2)} ms` : ''}` +
    `${result.compute.length ? `, page AlphaOutput.compute median ${median(result.compute).toFixed(2)} ms, showIn median ${median(result.showIn).toFixed(2)} ms` : ''}` +
    `, session apply on the page's thread median ${median(result.handle).toFixed(2)} ms` +
    `${result.rebuild.length ? `; once per pair: prepare round trip median ${median(result.prepareTrip).toFixed(2)} ms (${result.partsBytes} bytes of parts), page rebuild median ${median(result.rebuild).toFixed(2)} ms` : ''}` +
    `; ready ${result.ready.map((x) => x.toFixed(1)).join(' ')}`);
  if (errors.length) console.log(`  page errors: ${errors.join('; ')}`);
  await browser.close();
  server.close();
}
