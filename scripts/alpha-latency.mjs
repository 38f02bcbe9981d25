#!/usr/bin/env node
// The α slider's latency on the app page, for one or more copies of the app
// (folders with index.html, www/ and a built pkg/), measured in alternation:
// a 1,000-frame clip (dataset-1_walk_normal_001.bvh's frames repeated, as
// the bench suite's apply workloads do) is filtered by a quickly trained
// filter (the four bench walks, unified preset, a few GP cycles), then the
// slider is moved ROUNDS times. Per move: `ready`, from the slider's input
// event to the player holding the new output (the page's data-applied
// counter, seen by a MutationObserver, not a polling loop), and `drawn`,
// to the first frame presented after that. Prints medians per copy.
//
//   node scripts/alpha-latency.mjs [--moves N] [--backend webgl2|webgpu] [ROOT...]
//
// Needs ../shared (the dataset, served under /dataset/).
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { launch, waitForFrames } from '../tests/e2e/harness.mjs';
import { DATASET_DIR, startServer } from './serve.mjs';

const args = process.argv.slice(2);
function option(name, fallback) {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  const value = args[i + 1];
  args.splice(i, 2);
  return value;
}
const moves = Number(option('--moves', '30'));
const backend = option('--backend', 'webgl2');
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

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
for (const root of roots) {
  const { server, url } = await startServer({ root });
  const browser = await launch(backend);
  const page = await browser.context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await page.goto(`${url}?backend=${backend}&nodemo=1&gpCycles=3`);
  await waitForFrames(page, 1);
  const result = await page.evaluate(async ({ files, moves }) => {
    const app = globalThis.stylefilterApp;
    const enc = new TextEncoder();
    await app.addFiles(files.map((f) => ({ name: f.name, bytes: enc.encode(f.text).buffer, ...(f.test ? { role: { role: 'test' } } : {}) })));
    const [jobId] = app.startTraining();
    const filter = await app.jobs.get(jobId).done;
    if (!filter) throw new Error('training failed');
    const clip = [...app.clips.values()].find((c) => c.name === 'walk_1000f.bvh');
    document.getElementById('apply-clip').value = clip.id;
    await app.applyNow();
    const body = document.body;
    // Resolves at the first change of body[data-<attr>] after the call.
    const changed = (attr) => new Promise((ok) => {
      const obs = new MutationObserver(() => { obs.disconnect(); ok(performance.now()); });
      obs.observe(body, { attributes: true, attributeFilter: [attr] });
    });
    const slider = document.getElementById('alpha');
    const ready = [], drawn = [];
    for (let i = 0; i < moves; i++) {
      const alpha = (0.5 + (i % 10) * 0.1).toFixed(2);
      const applied = changed('data-applied');
      const t0 = performance.now();
      slider.value = alpha;
      slider.dispatchEvent(new Event('input'));
      const tReady = await applied;
      const tDrawn = await changed('data-frames-drawn');
      ready.push(tReady - t0);
      drawn.push(tDrawn - t0);
    }
    return { ready, drawn, frames: body.dataset.outputFrames };
  }, { files, moves });
  console.log(`${root} (${backend}, ${result.frames} output frames): ready median ${median(result.ready).toFixed(2)} ms, ` +
    `drawn median ${median(result.drawn).toFixed(2)} ms; ready ${result.ready.map((x) => x.toFixed(1)).join(' ')}`);
  if (errors.length) console.log(`  page errors: ${errors.join('; ')}`);
  await browser.close();
  server.close();
}
