// A user's own files train with the roles set by hand, whatever their names
// (issue 20, item 0): real dataset walks dropped as me_walking.bvh,
// me_walking2.bvh and grandpa.bvh, and in Xia's naming; a content typed
// into the rows groups by hand. Training is backend-independent (the
// Worker), so WebGL2 only.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { openPage, skipWithoutShared, useServedBrowser } from './harness.mjs';
import { DATASET_DIR } from '../../scripts/serve.mjs';

const QUERY = '?backend=webgl2&nodemo=1&gpCycles=15';
const skip = skipWithoutShared('the own-files suite', DATASET_DIR);

const renamed = (name, from) => ({ name, mimeType: 'text/plain', buffer: readFileSync(join(DATASET_DIR, from)) });

async function load(page, files) {
  await page.locator('#file-input').setInputFiles(files);
  await page.waitForFunction((n) => Number(document.body.dataset.clipsLoaded) === n, files.length, { timeout: 20_000 });
}

const row = (page, name) => page.locator(`#clip-rows tr:has(td.name:text-is("${name}"))`);

async function setRole(page, name, role, attribute) {
  await row(page, name).locator('.role-select').selectOption(role);
  if (attribute) await row(page, name).locator('.attribute').fill(attribute);
}

/** Presses Train and waits for the last job row to end; its state and text. */
async function train(page) {
  const before = await page.locator('#jobs li').count();
  await page.locator('#train').click();
  await page.waitForFunction((n) => {
    const rows = document.querySelectorAll('#jobs li');
    return rows.length > n && ['done', 'failed'].includes(rows[rows.length - 1].dataset.state);
  }, before, { timeout: 60_000 });
  const job = page.locator('#jobs li').last();
  return { state: await job.getAttribute('data-state'), text: await job.locator('.job-text').textContent() };
}

describe('own files train with roles set by hand', { skip }, () => {
  const live = useServedBrowser('webgl2');

  test('uninformative names: two neutral walks and an elderly one train a filter', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}${QUERY}`);
    await page.waitForFunction(() => document.body.dataset.worker === 'ready');
    await load(page, [
      renamed('me_walking.bvh', 'dataset-1_walk_normal_001.bvh'),
      renamed('me_walking2.bvh', 'dataset-1_walk_normal_002.bvh'),
      renamed('grandpa.bvh', 'dataset-1_walk_old_001.bvh'),
    ]);
    await setRole(page, 'me_walking.bvh', 'neutral');
    await setRole(page, 'me_walking2.bvh', 'neutral');
    await setRole(page, 'grandpa.bvh', 'styled', 'elderly');
    const job = await train(page);
    assert.equal(job.state, 'done', job.text);
    assert.match(await page.locator('#filter').textContent(), /elderly/);
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('Xia naming trains; contents typed in the rows group by hand and a split says what is missing', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}${QUERY}`);
    await page.waitForFunction(() => document.body.dataset.worker === 'ready');
    await load(page, [
      renamed('neutral_01_000.bvh', 'dataset-1_walk_normal_001.bvh'),
      renamed('old_13_000.bvh', 'dataset-1_walk_old_001.bvh'),
    ]);
    await setRole(page, 'neutral_01_000.bvh', 'neutral');
    await setRole(page, 'old_13_000.bvh', 'styled', 'old');
    let job = await train(page);
    assert.equal(job.state, 'done', job.text);

    // Two different contents by hand: nothing pairs, and the row says why.
    await row(page, 'neutral_01_000.bvh').locator('.content').fill('walk');
    await row(page, 'old_13_000.bvh').locator('.content').fill('run');
    job = await train(page);
    assert.equal(job.state, 'failed');
    assert.match(job.text, /content "walk" has only neutral clips \(neutral_01_000\.bvh\)/);
    assert.match(job.text, /content "run" has only styled clips \(old_13_000\.bvh\)/);
    // One content by hand: it trains again.
    await row(page, 'old_13_000.bvh').locator('.content').fill('walk');
    job = await train(page);
    assert.equal(job.state, 'done', job.text);
    assert.deepEqual(errors, []);
    await page.close();
  });
});

describe('a filter says how close it comes', { skip }, () => {
  const live = useServedBrowser('webgl2');

  test('applied to a run with a real elderly run loaded, the job row shows the closure', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}${QUERY}`);
    await page.waitForFunction(() => document.body.dataset.worker === 'ready');
    const names = ['dataset-1_walk_normal_001.bvh', 'dataset-1_walk_old_001.bvh', 'dataset-1_run_normal_001.bvh', 'dataset-1_run_old_001.bvh'];
    await load(page, names.map((n) => renamed(n, n)));
    // The runs are for testing, not training.
    await setRole(page, names[2], 'test');
    await setRole(page, names[3], 'test');
    const job = await train(page);
    assert.equal(job.state, 'done', job.text);
    await page.locator('#apply-clip').selectOption({ label: `${names[2]} (test)` });
    await page.locator('#apply').click();
    const line = page.locator('#jobs li .job-closure');
    await line.waitFor({ timeout: 30_000 });
    assert.match(await line.textContent(), /closure on dataset-1_run_normal_001\.bvh at α 1\.00: rotation [+-]\d\.\d\d, position [+-]\d\.\d\d \(vs dataset-1_run_old_001\.bvh/);
    const rotation = Number(await line.getAttribute('data-rotation'));
    assert.ok(Number.isFinite(rotation) && rotation > -1 && rotation < 1, `closure ${rotation}`);
    assert.deepEqual(errors, []);
    await page.close();
  });
});
