// Time from navigation to the first presented frame of the default page on
// localhost, on both backends: main.js stamps performance.now() (relative to
// the navigation's time origin) into body[data-first-frame-ms] at the first
// drawn frame that shows a skeleton (the demo walk, which the page makes
// itself: body[data-first-frame-clip]). Printed, not asserted against a goal
// (machine-dependent); asserted only to be a finite positive time after the
// document arrived. On WebGPU the page asks for one adapter and one device
// (index.html, once WebGL2 has drawn: www/app/gpu-start.js), and wgpu draws
// with those.
import { before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { BACKENDS, openPage, useServedBrowser, waitForFrames } from './harness.mjs';

for (const backend of BACKENDS) {
  describe(`load time on ${backend}`, () => {
    const live = useServedBrowser(backend);
    before(async () => {
      // Counts the page's adapter and device requests (www/app/early-gpu.js
      // hands wgpu the ones index.html made as the page began).
      await live.browser.context.addInitScript(() => {
        globalThis.gpuRequests = { adapter: 0, device: 0 };
        if (!globalThis.GPU) return;
        const adapter = GPU.prototype.requestAdapter;
        GPU.prototype.requestAdapter = function (...a) { gpuRequests.adapter++; return adapter.apply(this, a); };
        const device = GPUAdapter.prototype.requestDevice;
        GPUAdapter.prototype.requestDevice = function (...a) { gpuRequests.device++; return device.apply(this, a); };
      });
    });

    test('first frame time is stamped and printed (fresh profile, then a reload)', async () => {
      const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=${backend}`);
      const times = [];
      for (const label of ['first load', 'reload']) {
        if (label === 'reload') await page.reload();
        await waitForFrames(page, 1);
        await page.waitForFunction(() => document.body.dataset.firstFrameMs || document.body.dataset.error);
        const state = await waitForFrames(page, 1);
        assert.equal(state.error, undefined, `banner: ${state.banner}`);
        // The frame counted showed the demo clip, not only the background.
        assert.equal(state.firstFrameClip, 'demo_walk_neutral', label);
        const firstFrameMs = Number(state.firstFrameMs);
        const nav = await page.evaluate(() => {
          const n = performance.getEntriesByType('navigation')[0];
          const wasm = performance.getEntriesByType('resource').find((r) => r.name.endsWith('.wasm'));
          // main.js and index.html mark the way there (wasm, adapter, GPU open).
          const marks = performance.getEntriesByType('mark').filter((m) => m.name.startsWith('stylefilter:'))
            .map((m) => `${m.name.slice('stylefilter:'.length)} ${m.startTime.toFixed(0)}`);
          return { responseEnd: n.responseEnd, domContentLoaded: n.domContentLoadedEventEnd, wasmEnd: wasm?.responseEnd ?? null, marks };
        });
        assert.ok(Number.isFinite(firstFrameMs) && firstFrameMs > nav.responseEnd, `first frame ${state.firstFrameMs} ms`);
        // One adapter and one device, asked for by index.html: wgpu's own
        // requests got those (each took 0.2 to 1 s more on a busy page).
        const requests = await page.evaluate(() => globalThis.gpuRequests);
        assert.deepEqual(requests, backend === 'webgpu' ? { adapter: 1, device: 1 } : { adapter: 0, device: 0 }, label);
        // On WebGPU, WebGL2 draws on a stacked canvas until the WebGPU
        // device opens (www/app/gpu-start.js): both times are printed.
        const by = state.firstFrameBackend === backend ? '' : ` by ${state.firstFrameBackend}, ${backend} from ${Number(state.finalFrameMs).toFixed(0)} ms`;
        assert.equal(state.backend, backend);
        assert.equal(await page.locator('#view-early').count(), 0, 'no stacked canvas once the requested backend draws');
        if (backend === 'webgpu') assert.ok(Number(state.finalFrameMs) >= firstFrameMs, `final ${state.finalFrameMs} ms`);
        times.push(`${label}: first frame ${firstFrameMs.toFixed(0)} ms${by} (document ${nav.responseEnd.toFixed(0)} ms, ` +
          `DOMContentLoaded ${nav.domContentLoaded.toFixed(0)} ms, wasm fetched ${nav.wasmEnd?.toFixed(0)} ms; ${nav.marks.join(', ')})`);
      }
      console.log(`navigation to first drawn frame on ${backend}, 127.0.0.1: ${times.join('; ')}`);
      assert.deepEqual(errors, []);
    });
  });
}
