// Time from navigation to the first frame of the default page that shows a
// skeleton, on screen, on localhost, on both backends: main.js stamps
// performance.now() (relative to the navigation's time origin) into
// body[data-first-frame-ms] when that frame is drawn (the demo walk, which
// the page makes itself: body[data-first-frame-clip]) and into
// body[data-first-shown-ms] once it was swapped to the screen (main.js says
// how it knows). Three loads: a first visit (a fresh profile, in a browser
// that showed an ordinary page first: tests/e2e/harness.mjs says why), its
// reload, and a freshly started browser's very first page. Printed, not
// asserted against a goal (machine-dependent); asserted only to be finite
// times after the document arrived, shown no earlier than drawn. On WebGPU
// the page asks for one adapter and one device (index.html, once WebGL2 has
// drawn: www/app/gpu-start.js), and wgpu draws with those.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { BACKENDS, launch, openPage, showOrdinaryPage, stylefilterMarks, useServedBrowser, waitForFrames } from './harness.mjs';

// Counts the page's adapter and device requests (www/app/early-gpu.js
// hands wgpu the ones index.html made as the page began), and records when
// html[data-ui] (the controls under the preview held back: index.html)
// changed.
function recordStart() {
  globalThis.gpuRequests = { adapter: 0, device: 0 };
  globalThis.uiChanges = [];
  const note = () => uiChanges.push({ value: document.documentElement?.dataset.ui ?? null, ms: performance.now() });
  new MutationObserver(note).observe(document, { subtree: true, attributes: true, attributeFilter: ['data-ui'] });
  if (!globalThis.GPU) return;
  const adapter = GPU.prototype.requestAdapter;
  GPU.prototype.requestAdapter = function (...a) { gpuRequests.adapter++; return adapter.apply(this, a); };
  const device = GPUAdapter.prototype.requestDevice;
  GPUAdapter.prototype.requestDevice = function (...a) { gpuRequests.device++; return device.apply(this, a); };
}

/** Waits for the load in `page` to show its first frame; checks it and returns its line. */
async function measureLoad(page, backend, label) {
  await waitForFrames(page, 1);
  await page.waitForFunction(() => document.body.dataset.firstShownMs || document.body.dataset.error);
  const state = await waitForFrames(page, 1);
  assert.equal(state.error, undefined, `banner: ${state.banner}`);
  // The frame counted showed the demo clip, not only the background.
  assert.equal(state.firstFrameClip, 'demo_walk_neutral', label);
  const drawnMs = Number(state.firstFrameMs);
  const shownMs = Number(state.firstShownMs);
  const nav = await page.evaluate(() => {
    const n = performance.getEntriesByType('navigation')[0];
    const wasm = performance.getEntriesByType('resource').find((r) => r.name.endsWith('.wasm'));
    return { responseEnd: n.responseEnd, domContentLoaded: n.domContentLoadedEventEnd, wasmEnd: wasm?.responseEnd ?? null };
  });
  // main.js and index.html mark the way there (wasm, adapter, GPU open).
  const marks = await stylefilterMarks(page);
  assert.ok(Number.isFinite(drawnMs) && drawnMs > nav.responseEnd, `drawn ${state.firstFrameMs} ms`);
  assert.ok(Number.isFinite(shownMs) && shownMs >= drawnMs, `shown ${state.firstShownMs} ms, drawn ${state.firstFrameMs} ms`);
  // The controls were held back until that frame was on screen (or the
  // 1.5 s limit), then painted.
  const ui = await page.evaluate(() => globalThis.uiChanges);
  assert.equal(ui[0]?.value, 'pending', `${label}: ${JSON.stringify(ui)}`);
  const shownAt = ui.find((c) => c.value === 'shown');
  assert.ok(shownAt && shownAt.ms >= Math.min(shownMs, 1500) - 1, `${label}: controls shown ${JSON.stringify(ui)}, frame on screen ${shownMs} ms`);
  assert.equal(await page.locator('#train').isVisible(), true);
  // One adapter and one device, asked for by index.html: wgpu's own
  // requests got those (each took 0.2 to 1 s more on a busy page).
  const requests = await page.evaluate(() => globalThis.gpuRequests);
  assert.deepEqual(requests, backend === 'webgpu' ? { adapter: 1, device: 1 } : { adapter: 0, device: 0 }, label);
  // On WebGPU, WebGL2 draws on a stacked canvas until the WebGPU device
  // opens (www/app/gpu-start.js): both times are printed.
  const by = state.firstFrameBackend === backend ? '' : ` by ${state.firstFrameBackend}, ${backend} from ${Number(state.finalFrameMs).toFixed(0)} ms`;
  assert.equal(state.backend, backend);
  assert.equal(await page.locator('#view-early').count(), 0, 'no stacked canvas once the requested backend draws');
  if (backend === 'webgpu') assert.ok(Number(state.finalFrameMs) >= drawnMs, `final ${state.finalFrameMs} ms`);
  return `${label}: first frame on screen ${shownMs.toFixed(0)} ms (drawn ${drawnMs.toFixed(0)} ms${by}; document ${nav.responseEnd.toFixed(0)} ms, ` +
    `DOMContentLoaded ${nav.domContentLoaded.toFixed(0)} ms, wasm fetched ${nav.wasmEnd?.toFixed(0)} ms; ${marks.join(', ')})`;
}

for (const backend of BACKENDS) {
  describe(`load time on ${backend}`, () => {
    // A freshly started browser, whose first page is the app.
    const live = useServedBrowser(backend);
    // A browser that showed an ordinary page before the app's first visit
    // (started once the first one's load was measured: two starting at
    // once slowed each other).
    let running = null;
    before(async () => {
      await live.browser.context.addInitScript(recordStart);
    });
    after(async () => {
      await running?.close();
    });

    test('first frame on screen is stamped and printed (first visit, reload, freshly started browser)', async () => {
      const lines = [];
      const { page: cold, errors: coldErrors } = await openPage(live.browser.context, `${live.base}?backend=${backend}`);
      const coldLine = await measureLoad(cold, backend, 'freshly started browser');
      await cold.close();

      running = await launch(backend);
      await running.context.addInitScript(recordStart);

      const { page, errors } = await openPage(running.context, 'about:blank');
      const paintMs = await showOrdinaryPage(page);
      await page.goto(`${live.base}?backend=${backend}`);
      lines.push(await measureLoad(page, backend, 'first visit'));
      await page.reload();
      lines.push(await measureLoad(page, backend, 'reload'));
      lines.push(coldLine);
      console.log(`navigation to first frame on screen on ${backend}, 127.0.0.1: ${lines.join('; ')}` +
        ` (an ordinary page's first paint in the fresh browser before the first visit: ${paintMs.toFixed(0)} ms)`);
      assert.deepEqual(errors, []);
      assert.deepEqual(coldErrors, []);
      await page.close();
    });

    test('a share link holds no controls back (no demo frame comes first)', async () => {
      const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=${backend}#f=AAAA`);
      await page.waitForFunction(() => document.documentElement.dataset.ui === 'shown');
      const ui = await page.evaluate(() => globalThis.uiChanges.map((c) => c.value));
      assert.ok(!ui.includes('pending'), JSON.stringify(ui));
      await page.waitForFunction(() => document.getElementById('share-status').textContent !== '');
      assert.equal(await page.locator('#share-status').isVisible(), true);
      assert.deepEqual(errors, []);
      await page.close();
    });
  });
}
