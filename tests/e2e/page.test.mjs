// The first page, on both GPU backends: it draws a skeleton, says which
// backend runs, and turns a Rust panic on either thread into a banner.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { BACKENDS, checkSkeletonPixels, openPage, useServedBrowser, waitForFrames } from './harness.mjs';

for (const backend of BACKENDS) {
  describe(`page on ${backend}`, () => {
    const live = useServedBrowser(backend);

    async function open(query) {
      return openPage(live.browser.context, `${live.base}?backend=${backend}${query}`);
    }

    test('draws the demo skeleton and reports the backend it got', async () => {
      const { page, errors } = await open('');
      // The demo clip arrives from the Worker a little after the first frames.
      await page.waitForFunction(() => document.body.dataset.clip || document.body.dataset.error, null, { timeout: 60_000 });
      const state = await waitForFrames(page, 5);
      assert.equal(state.error, undefined, `banner: ${state.banner}`);
      assert.equal(state.backend, backend);
      assert.equal(state.worker, 'ready');
      assert.match(state.clip, /^demo_walk_neutral$/);
      const label = await page.locator('#backend').textContent();
      assert.equal(label, backend === 'webgpu' ? 'WebGPU' : 'WebGL2');
      const pixels = await checkSkeletonPixels(page);
      assert.ok(pixels.hasSkeleton, `no skeleton on the canvas: ${JSON.stringify(pixels)}`);
      assert.ok(pixels.nonBackground > pixels.skeleton, 'the ground grid is drawn too');
      assert.deepEqual(errors, []);
    });

    test('the pixel check reports an empty canvas as no skeleton (negative control)', async () => {
      const { page, errors } = await open('&nodraw=1');
      const state = await waitForFrames(page, 5);
      assert.equal(state.backend, backend);
      const pixels = await checkSkeletonPixels(page);
      assert.equal(pixels.hasSkeleton, false, `check passed on a blank canvas: ${JSON.stringify(pixels)}`);
      assert.equal(pixels.skeleton, 0);
      assert.deepEqual(errors, []);
    });

    test('another demo clip (the wave) also draws', async () => {
      const { page, errors } = await open('&demo=demo_wave_happy');
      await page.waitForFunction(() => document.body.dataset.clip || document.body.dataset.error, null, { timeout: 60_000 });
      const state = await waitForFrames(page, 5);
      assert.equal(state.clip, 'demo_wave_happy');
      assert.ok((await checkSkeletonPixels(page)).hasSkeleton);
      assert.deepEqual(errors, []);
    });

    test('a panic on the main thread shows a banner', async () => {
      const { page, errors } = await open('&panic=main');
      await page.waitForFunction(() => document.body.dataset.error, null, { timeout: 60_000 });
      const banner = page.locator('#banner');
      assert.ok(await banner.isVisible());
      assert.match(await banner.textContent(), /panic.*deliberate panic requested by the page/s);
      assert.deepEqual(errors, []);
    });

    test('a panic in the worker shows a banner and the worker restarts', async () => {
      const { page, errors } = await open('&panic=worker');
      await page.waitForFunction(
        () => document.body.dataset.error === 'panic' && document.body.dataset.workerRestarts === '1'
          && document.body.dataset.worker === 'ready',
        null,
        { timeout: 60_000 },
      );
      assert.match(await page.locator('#banner').textContent(), /worker: .*deliberate panic requested by the worker/s);
      // The page itself keeps drawing (counted from the requested backend's
      // first frame, which may come after the banner: WebGL2 draws first).
      const drawn = Number((await waitForFrames(page, 1)).framesDrawn);
      await page.waitForFunction((n) => Number(document.body.dataset.framesDrawn) > n + 2, drawn);
      assert.deepEqual(errors, []);
    });
  });
}
