// WebGPU that fails: under the webgpu launch flags, an init script makes
// every `navigator.gpu.requestAdapter` resolve null (no adapter) or reject
// (a broken GPU process), and the page asks for WebGPU by name. The WebGL2
// player that starts on the stacked canvas while WebGPU opens
// (www/app/gpu-start.js) must stay the player, draw the demo clip, and the
// page must say WebGL2, with no banner and no console error.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { checkSkeletonPixels, openPage, useServedBrowser, waitForFrames } from './harness.mjs';

const FAILURES = {
  // What a machine without a usable adapter answers.
  null: () => {
    GPU.prototype.requestAdapter = () => Promise.resolve(null);
  },
  rejected: () => {
    GPU.prototype.requestAdapter = () => Promise.reject(new DOMException('adapter request failed (test)', 'OperationError'));
  },
};

for (const [failure, script] of Object.entries(FAILURES)) {
  describe(`WebGPU requested, requestAdapter ${failure}`, () => {
    const live = useServedBrowser('webgpu');

    test('the early WebGL2 player stays, draws, and the page says WebGL2', async () => {
      await live.browser.context.addInitScript(script);
      const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=webgpu&demo=demo_walk_neutral`);
      const state = await waitForFrames(page, 5, 20_000);
      assert.equal(state.error, undefined, `no banner: ${state.banner}`);
      assert.equal(state.backend, 'webgl2', 'the backend that draws is reported');
      assert.equal(state.firstFrameBackend, 'webgl2');
      assert.equal(await page.locator('#backend').textContent(), 'WebGL2');
      // The stacked canvas's player was kept (no second WebGL2 context on #view).
      assert.equal(await page.locator('#view-early').count(), 1, 'the stacked WebGL2 canvas stays');
      await page.waitForFunction(() => document.body.dataset.clip === 'demo_walk_neutral', null, { timeout: 20_000 });
      let drawn;
      for (let i = 0; i < 50 && !drawn?.hasSkeleton; i++) {
        drawn = await checkSkeletonPixels(page, '#view-early');
        if (!drawn.hasSkeleton) await page.waitForTimeout(100);
      }
      assert.ok(drawn.hasSkeleton, `WebGL2 draws the demo clip: ${JSON.stringify(drawn)}`);
      const frames = Number(await page.evaluate(() => document.body.dataset.framesDrawn));
      await page.waitForFunction((n) => Number(document.body.dataset.framesDrawn) > n + 2, frames, { timeout: 10_000 });
      assert.deepEqual(errors, []);
      await page.close();
    });
  });
}
