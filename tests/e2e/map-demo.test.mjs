// "Map joints…" for a demo clip: the page's own demo walker (another
// skeleton than the dataset's) filtered by a filter trained on dropped
// dataset walks. A demo clip has no file, so it is fitted from its BVH text
// (wasm.demoBvh, the frames the list holds). WebGL2 only: nothing here
// depends on the GPU backend (app.test.mjs covers a file's mapping on both).
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { openPage, outputPixels, skipWithoutShared, useServedBrowser } from './harness.mjs';
import { DATASET_DIR } from '../../scripts/serve.mjs';

const WALKS = ['dataset-1_walk_normal_001.bvh', 'dataset-1_walk_old_001.bvh'];
const DEMO = 'demo_run_neutral';
const MAPPED = `${DEMO}.mapped.bvh`;
const MIN_OUTPUT_PIXELS = 150;

const skip = skipWithoutShared('the demo clip mapping suite', DATASET_DIR);

describe('Map joints for a demo clip', { skip }, () => {
  const live = useServedBrowser('webgl2');

  test('a demo clip that a dataset filter does not fit is mapped and filtered; its row stays', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=webgl2&demo=${DEMO}&gpCycles=15`);
    const row = (name) => page.locator(`#clip-rows tr:has(td.name:text-is("${name}"))`);
    await page.waitForFunction(() => document.body.dataset.worker === 'ready');
    await page.waitForFunction((name) => document.body.dataset.clip === name, DEMO, { timeout: 20_000 });
    await page.locator('#file-input').setInputFiles(WALKS.map((name) => ({ name, mimeType: 'text/plain', buffer: readFileSync(join(DATASET_DIR, name)) })));
    await page.waitForFunction(() => Number(document.body.dataset.clipsLoaded) === 3, null, { timeout: 20_000 });
    await page.locator('#train').click();
    await page.waitForFunction(() => document.querySelector('#jobs li')?.dataset.state === 'done', null, { timeout: 60_000 });

    await page.locator('#apply-clip').selectOption({ label: `${DEMO} (test)` });
    // The filter is offered for the demo clip, marked as needing the mapping.
    assert.match(await page.locator('#filter option:checked').textContent(), new RegExp(`needs Map joints… for ${DEMO}`));
    await page.locator('#apply').click();
    await page.waitForFunction(() => document.querySelector('#app-status').dataset.code === 'filter.skeleton_mismatch', null, { timeout: 20_000 });
    const demo = row(DEMO);
    assert.equal(await demo.getAttribute('data-state'), 'mismatch');
    await demo.locator('.clip-map').click();
    const prompt = page.locator('#clip-mapping');
    await page.waitForFunction((n) => document.body.dataset.mappingPrompt === n, DEMO, { timeout: 10_000 });
    assert.match(await prompt.locator('.mapping-head').textContent(), new RegExp(`${DEMO} has another skeleton than the elderish filter expects`));
    // The walker's Mixamo-style names map onto the dataset's (src/codec/joint_map.rs).
    assert.match(await prompt.locator('.mapping-pairs').textContent(), /UpperLeg_R ← RightUpLeg/);
    await prompt.locator('.mapping-go').click();
    await page.waitForFunction((n) => document.body.dataset.clip === n && document.body.dataset.view === 'output', MAPPED, { timeout: 20_000 });
    assert.equal(await row(MAPPED).getAttribute('data-state'), 'ok');
    // The copy has the listed demo clip's frames, not another take of it.
    assert.equal(await row(MAPPED).locator('td.frames').textContent(), await demo.locator('td.frames').textContent());
    assert.equal(await demo.getAttribute('data-state'), 'mismatch', 'the demo clip\'s row stays as it was');
    const drawn = Number(await page.evaluate(() => document.body.dataset.framesDrawn));
    await page.waitForFunction((m) => Number(document.body.dataset.framesDrawn) >= m, drawn + 3);
    assert.ok(await outputPixels(page) > MIN_OUTPUT_PIXELS, 'the mapped copy\'s output is drawn');
    assert.deepEqual(errors, []);
  });
});
