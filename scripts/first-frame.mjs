#!/usr/bin/env node
// Navigation-to-first-frame of the default page (the first frame that shows
// a skeleton: body[data-first-frame-ms], www/main.js), for one or more copies of
// the app (each a folder with index.html, www/ and a built pkg/), measured
// in alternation so a busy machine slows every copy alike: for each round,
// backend and copy, a fresh browser profile loads the page, then reloads it.
// Prints every figure and each copy's median, with the page's performance
// marks (index.html and main.js set them) and when the page made its
// WebGPU calls (adapter, device, first getCurrentTexture), so a change can
// be seen where it acts.
//
//   node scripts/first-frame.mjs [--rounds N] [--backends webgl2,webgpu] [--query a=1&b=2] [ROOT[?QUERY]...]
//
// ROOT defaults to this repository. Compare a change with a baseline copy:
// `git archive main | tar -x -C /tmp/base`, build or copy its pkg/, then
// `node scripts/first-frame.mjs /tmp/base .`.
import { resolve } from 'node:path';
import { launch, waitForFrames } from '../tests/e2e/harness.mjs';
import { startServer } from './serve.mjs';
import { median, takeOption } from './args.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => takeOption(args, name, fallback);
const rounds = Number(option('--rounds', '3'));
const backends = option('--backends', 'webgl2,webgpu').split(',');
// Extra query parameters for the page (main.js lists them), e.g. nodemo=1.
const query = option('--query', '');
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
for (let round = 1; round <= rounds; round++) {
  for (const backend of backends) {
    for (const { path, own, label: root } of roots) {
      const { server, url } = await startServer({ root: path });
      const browser = await launch(backend);
      await browser.context.addInitScript(recordGpuCalls);
      const page = await browser.context.newPage();
      const errors = [];
      page.on('pageerror', (e) => errors.push(e.message));
      for (const load of ['first load', 'reload']) {
        if (load === 'first load') await page.goto(`${url}?backend=${backend}${query ? `&${query}` : ''}${own ? `&${own}` : ''}`);
        else await page.reload();
        // The requested backend's first frame, and the first skeleton frame
        // (body[data-first-frame-ms], main.js), which may come later.
        await waitForFrames(page, 1);
        await page.waitForFunction(() => document.body.dataset.firstFrameMs || document.body.dataset.error, null, { timeout: 60_000 });
        const state = await waitForFrames(page, 1);
        const detail = await page.evaluate(() => {
          const marks = performance.getEntriesByType('mark').filter((m) => m.name.startsWith('stylefilter:'))
            .map((m) => `${m.name.slice('stylefilter:'.length)} ${m.startTime.toFixed(0)}`);
          const calls = Object.entries(globalThis.firstFrameCalls ?? {}).map(([k, v]) => `${k} ${v}`);
          return [...marks, ...calls].join(', ');
        });
        const ms = Number(state.firstFrameMs);
        const key = `${backend} ${root} ${load}`;
        results.set(key, [...(results.get(key) ?? []), ms]);
        // A page that starts on WebGL2 while WebGPU opens (www/app/gpu-start.js)
        // stamps the requested backend's first frame apart.
        const final = state.finalFrameMs ? `, ${state.backend} from ${Number(state.finalFrameMs).toFixed(0)} ms` : '';
        const by = state.firstFrameBackend ? ` by ${state.firstFrameBackend}${final}` : '';
        if (state.finalFrameMs) {
          const fkey = `${backend} ${root} ${load} (${state.backend} frames)`;
          results.set(fkey, [...(results.get(fkey) ?? []), Number(state.finalFrameMs)]);
        }
        console.log(`round ${round} ${backend} ${root} ${load}: first frame ${ms.toFixed(0)} ms${by}` +
          `${state.error ? ` (error ${state.error}: ${state.banner})` : ''} (${detail})`);
      }
      if (errors.length) console.log(`  page errors: ${errors.join('; ')}`);
      await browser.close();
      server.close();
    }
  }
}
console.log(`medians of ${rounds} rounds (ms from navigation to the first drawn frame):`);
for (const [key, xs] of results) console.log(`  ${key}: ${median(xs).toFixed(0)} (${xs.map((x) => x.toFixed(0)).join(', ')})`);
