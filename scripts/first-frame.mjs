#!/usr/bin/env node
// Navigation to the first frame of the default page that shows a skeleton,
// on screen (body[data-first-shown-ms]; when it was drawn,
// body[data-first-frame-ms], is printed beside it: www/main.js), for one
// or more copies of the app (each a folder with index.html, www/ and a
// built pkg/), measured in alternation so a busy machine slows every copy
// alike. For each round, backend and copy, a fresh browser profile shows an
// ordinary page first (tests/e2e/harness.mjs says why), then loads the app
// (its first visit) and reloads it; with --cold, another fresh browser also
// loads the app as its very first page. Prints every figure and each
// copy's median, with the page's performance marks (index.html and main.js
// set them) and when the page made its WebGPU calls (adapter, device,
// first getCurrentTexture), so a change can be seen where it acts.
//
//   node scripts/first-frame.mjs [--rounds N] [--backends webgl2,webgpu] [--query a=1&b=2] [--cold] [ROOT[?QUERY]...]
//
// ROOT defaults to this repository. Compare a change with a baseline copy:
// `git archive main | tar -x -C /tmp/base`, build or copy its pkg/, then
// `node scripts/first-frame.mjs /tmp/base .`.
import { resolve } from 'node:path';
import { launch, showOrdinaryPage, stylefilterMarks, waitForFrames } from '../tests/e2e/harness.mjs';
import { startServer } from './serve.mjs';
import { median, takeOption } from './args.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => takeOption(args, name, fallback);
const rounds = Number(option('--rounds', '3'));
const backends = option('--backends', 'webgl2,webgpu').split(',');
// Extra query parameters for the page (main.js lists them), e.g. nodemo=1.
const query = option('--query', '');
const cold = args.includes('--cold');
if (cold) args.splice(args.indexOf('--cold'), 1);
// A ROOT may end in ?QUERY, its own extra parameters (e.g. `.?early=0`
// beside `.`: one build, two ways to start).
const roots = (args.length ? args : ['.']).map((r) => {
  const [path, own = ''] = r.split('?');
  return { path: resolve(path), own, label: own ? `${resolve(path)}?${own}` : resolve(path) };
});

// Timestamps (performance.now(), ms from navigation) of the GPU calls that
// gate the first frame; wrapped before any page script runs.
function recordGpuCalls() {
  const calls = (globalThis.firstFrameCalls = {});
  const wrap = (proto, name, label = name) => {
    const f = proto?.[name];
    if (!f) return;
    proto[name] = function (...a) {
      const start = performance.now();
      const result = f.apply(this, a);
      if (result && typeof result.then === 'function') {
        result.then(() => { calls[label] ??= `${start.toFixed(0)}-${performance.now().toFixed(0)}`; }, () => {});
      } else calls[label] ??= start.toFixed(0);
      return result;
    };
  };
  if (globalThis.GPU) {
    wrap(GPU.prototype, 'requestAdapter', 'adapter');
    wrap(GPUAdapter.prototype, 'requestDevice', 'device');
    wrap(GPUCanvasContext.prototype, 'getCurrentTexture', 'texture');
  }
}

const results = new Map(); // `${backend} ${root} ${load}` -> [ms]
const record = (key, ms) => results.set(key, [...(results.get(key) ?? []), ms]);

/** One load of the app in `page` (already navigating or reloading): prints and records it. */
async function measure(page, { round, backend, root, load }) {
  await waitForFrames(page, 1);
  await page.waitForFunction(() => document.body.dataset.firstShownMs || document.body.dataset.error, null, { timeout: 60_000 });
  const state = await waitForFrames(page, 1);
  const calls = await page.evaluate(() => Object.entries(globalThis.firstFrameCalls ?? {}).map(([k, v]) => `${k} ${v}`));
  const detail = [...await stylefilterMarks(page), ...calls].join(', ');
  const ms = Number(state.firstShownMs);
  record(`${backend} ${root} ${load}`, ms);
  record(`${backend} ${root} ${load} (drawn)`, Number(state.firstFrameMs));
  // A page that starts on WebGL2 while WebGPU opens (www/app/gpu-start.js)
  // stamps the requested backend's first frame apart.
  const final = state.finalFrameMs ? `, ${state.backend} from ${Number(state.finalFrameMs).toFixed(0)} ms` : '';
  const by = state.firstFrameBackend ? ` by ${state.firstFrameBackend}${final}` : '';
  if (state.finalFrameMs) record(`${backend} ${root} ${load} (${state.backend} frames)`, Number(state.finalFrameMs));
  console.log(`round ${round} ${backend} ${root} ${load}: first frame shown ${ms.toFixed(0)} ms, drawn ${Number(state.firstFrameMs).toFixed(0)} ms${by}` +
    `${state.error ? ` (error ${state.error}: ${state.banner})` : ''} (${detail})`);
}

for (let round = 1; round <= rounds; round++) {
  for (const backend of backends) {
    for (const { path, own, label: root } of roots) {
      const { server, url } = await startServer({ root: path });
      const appUrl = `${url}?backend=${backend}${query ? `&${query}` : ''}${own ? `&${own}` : ''}`;
      const errors = [];
      const open = async () => {
        const browser = await launch(backend);
        await browser.context.addInitScript(recordGpuCalls);
        const page = await browser.context.newPage();
        page.on('pageerror', (e) => errors.push(e.message));
        return { browser, page };
      };
      if (cold) {
        const { browser, page } = await open();
        await page.goto(appUrl);
        await measure(page, { round, backend, root, load: 'freshly started browser' });
        await browser.close();
      }
      const { browser, page } = await open();
      const paintMs = await showOrdinaryPage(page);
      record(`${backend} ${root} ordinary page's first paint, fresh browser`, paintMs);
      await page.goto(appUrl);
      await measure(page, { round, backend, root, load: 'first visit' });
      await page.reload();
      await measure(page, { round, backend, root, load: 'reload' });
      if (errors.length) console.log(`  page errors: ${errors.join('; ')}`);
      await browser.close();
      server.close();
    }
  }
}
console.log(`medians of ${rounds} rounds (ms from navigation to the first frame shown, or as named):`);
for (const [key, xs] of results) console.log(`  ${key}: ${median(xs).toFixed(0)} (${xs.map((x) => x.toFixed(0)).join(', ')})`);
