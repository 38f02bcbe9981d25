// Startup order: the app takes clips while the GPU is still opening, which
// takes seconds on WebGPU under swiftshader. The app used to be wired only
// once createPlayer had resolved, while the page already said its Worker
// was ready: files picked in that window were dropped without a word (the
// "app on webgpu" flow's file rows never appeared). Here the GPU is held
// closed on purpose (the page's requestAdapter waits on a gate the test
// opens), so the window is as long as the test needs, not a race.
import { before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { checkSkeletonPixels, openPage, skipWithoutShared, useServedBrowser, waitForFrames } from './harness.mjs';
import { DATASET_DIR } from '../../scripts/serve.mjs';

const PICKED = ['dataset-1_walk_normal_001.bvh', 'dataset-1_walk_old_001.bvh'];

describe('startup while the GPU opens (webgpu)', { skip: skipWithoutShared('the startup suite', DATASET_DIR) }, () => {
  const live = useServedBrowser('webgpu');

  before(async () => {
    // Every adapter request waits until the test calls releaseGpu().
    await live.browser.context.addInitScript(() => {
      const request = GPU.prototype.requestAdapter;
      let release;
      const gate = new Promise((resolve) => { release = resolve; });
      globalThis.releaseGpu = release;
      GPU.prototype.requestAdapter = function (...args) {
        return gate.then(() => request.apply(this, args));
      };
    });
  });

  test('files picked before the GPU opens load, and the demo clip shows once it opens', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=webgpu&demo=demo_walk_neutral`);
    await page.waitForFunction(() => document.body.dataset.worker === 'ready', null, { timeout: 20_000 });
    await page.locator('#file-input').setInputFiles(
      PICKED.map((name) => ({ name, mimeType: 'text/plain', buffer: readFileSync(join(DATASET_DIR, name)) })),
    );
    // The demo clip and both files, parsed by the Worker, listed with roles.
    await page.waitForFunction(() => Number(document.body.dataset.clipsLoaded) === 3, null, { timeout: 20_000 });
    const closed = await page.evaluate(() => ({ ...document.body.dataset }));
    assert.equal(closed.backend, undefined, 'the GPU was still closed while the clips loaded');
    assert.equal(Number(closed.framesDrawn ?? 0), 0, 'no frame of the requested backend yet');
    assert.equal(closed.clip, 'demo_walk_neutral', 'the app chose its input before the player existed');
    const row = page.locator(`#clip-rows tr:has(td.name:text-is("${PICKED[1]}"))`);
    assert.equal(await row.locator('.role-select').inputValue(), 'styled');
    // Meanwhile WebGL2 draws the clip on the canvas stacked over #view
    // (www/app/gpu-start.js), and the label says so.
    await page.waitForFunction(() => document.body.dataset.firstFrameBackend, null, { timeout: 20_000 });
    assert.equal(await page.locator('#backend').textContent(), 'WebGL2 (WebGPU opening…)');
    await page.waitForFunction(() => document.body.dataset.view && document.body.dataset.clip, null, { timeout: 20_000 });
    let early;
    for (let i = 0; i < 50 && !early?.hasSkeleton; i++) {
      early = await checkSkeletonPixels(page, '#view-early');
      if (!early.hasSkeleton) await page.waitForTimeout(100);
    }
    assert.ok(early.hasSkeleton, `WebGL2 draws the input while WebGPU opens: ${JSON.stringify(early)}`);

    await page.evaluate(() => globalThis.releaseGpu());
    const state = await waitForFrames(page, 3, 20_000);
    assert.equal(state.error, undefined, `banner: ${state.banner}`);
    assert.equal(state.backend, 'webgpu');
    assert.equal(await page.locator('#backend').textContent(), 'WebGPU');
    assert.equal(await page.locator('#view-early').count(), 0, 'the stacked WebGL2 canvas left at the handover');
    assert.ok((await checkSkeletonPixels(page)).hasSkeleton, 'the input chosen earlier is drawn');
    assert.deepEqual(errors, []);
  });
});
