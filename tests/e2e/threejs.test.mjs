// Joint and end-site world positions agree with an independent
// implementation: three.js BVHLoader (tests/e2e/pages/threejs.js explains
// the conventions), frame by frame, for every file of
// ../shared/data/bvh-dialects and a sample of bandai-namco-1.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readdir, readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { openPage, skipWithoutShared, useServedBrowser } from './harness.mjs';
import { REPO_ROOT, DATASET_DIR } from '../../scripts/serve.mjs';

// Absolute, in the file's units (cm for Bandai Namco); float32 keyframes in
// three cost about 1e-5.
const TOLERANCE = 1e-3;
const DIALECTS_DIR = join(REPO_ROOT, '..', 'shared', 'data', 'bvh-dialects');
// A sample across contents, including the largest file (dance-short).
const BANDAI_SAMPLE = [
  'dataset-1_walk_normal_001.bvh',
  'dataset-1_walk_old_002.bvh',
  'dataset-1_run_happy_001.bvh',
  'dataset-1_bow_sad_001.bvh',
  'dataset-1_kick_normal_001.bvh',
  'dataset-1_dance-short_normal_001.bvh',
];

const skip = skipWithoutShared('the three.js comparison', DIALECTS_DIR, DATASET_DIR);
// Only when the test runs: a skipped file starts no server or browser.
const live = skip ? null : useServedBrowser('webgl2');

test('every dialect file and a Bandai Namco sample match three.js BVHLoader within 1e-3', { skip }, async () => {
  const { page, errors } = await openPage(live.browser.context, `${live.base}tests/e2e/pages/threejs.html`);
  await page.waitForFunction(() => document.body.dataset.ready === 'true');
  // serve.mjs serves the repository and /dataset/ only, so the dialect files
  // go to the page as bytes (base64) and the page fetches them from a blob URL.
  const dialects = (await readdir(DIALECTS_DIR)).filter((f) => f.toLowerCase().endsWith('.bvh')).sort();
  assert.ok(dialects.length >= 4, `only ${dialects.length} dialect files`);
  const summaries = [];
  for (const file of dialects) {
    const b64 = (await readFile(join(DIALECTS_DIR, file))).toString('base64');
    summaries.push(
      await page.evaluate(
        async ([name, b64]) => {
          const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
          const url = URL.createObjectURL(new Blob([bytes]));
          try {
            return { ...(await window.compareWithThree(url)), name };
          } finally {
            URL.revokeObjectURL(url);
          }
        },
        [file, b64],
      ),
    );
  }
  for (const file of BANDAI_SAMPLE) {
    summaries.push(await page.evaluate((url) => window.compareWithThree(url), `${live.base}dataset/${file}`));
  }
  console.log(
    summaries
      .map((s) => `${s.name}: ${s.frames} frames x ${s.points} points, max |three - ours| ${s.maxDiff.toExponential(2)} (extent ${s.extent.toFixed(1)})` +
        (s.worst ? ` at frame ${s.worst.frame} ${s.worst.point}` : ''))
      .join('\n'),
  );
  for (const s of summaries) {
    assert.ok(s.frames > 0 && s.points > 0, `${s.name}: nothing compared`);
    assert.ok(s.maxDiff <= TOLERANCE, `${s.name}: ${s.maxDiff} at ${JSON.stringify(s.worst)}`);
  }
  assert.deepEqual(errors, []);
});
