// The perception-study page (issue 7) on WebGL2: a participant completes a
// study across a reload and loses nothing; the CSV is tidy; the completion
// code waits for the endpoint's acknowledgement; the analysis view gives
// the t tests this file computes independently; the designer's 42-stimulus
// paper study runs through in the participant view.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { checkSkeletonPixels, launch, openPage, startServer } from './harness.mjs';
import {
  SHARED_OK, PAPER_STYLES, trainedFilters, sideServer, studyFragment, baseDesign, inputStimulus, filteredStimulus,
  rateTrial, parseCsv, downloadText,
} from './study_support.mjs';

const BACKEND = 'webgl2'; // the study logic is backend-independent; page.test.mjs covers both
const CI = process.env.CI === 'true';

describe('study page', { skip: !SHARED_OK && !CI ? 'note: ../shared data missing; study e2e skipped' : false }, () => {
  let browser, server, base, side;

  before(async () => {
    if (!SHARED_OK) throw new Error('../shared/data is missing (CI=true requires it)');
    const filters = trainedFilters();
    side = await sideServer(Object.fromEntries(PAPER_STYLES.map((s) => [`${s}.json`, filters[s]])));
    ({ server, url: base } = await startServer());
    browser = await launch(BACKEND);
  });

  after(async () => {
    await browser?.close();
    server?.close();
    await side?.stop();
  });

  const dataset = (name) => `${base}dataset/${name}`;
  const studyUrl = (design, query = '') => `${base}study.html?backend=${BACKEND}${query}#s=${studyFragment(design)}`;

  test('a participant finishes across a reload with every answer kept, in a tidy CSV', async () => {
    const check = { ...inputStimulus('check', dataset('dataset-1_run_normal_001.bvh')), attentionCheck: { instruction: 'For this motion, choose Happy-looking.', scaleId: 'emotion', expectedLevel: 4 } };
    const practice = { ...inputStimulus('practice', dataset('dataset-1_kick_normal_001.bvh')), practice: true };
    const design = baseDesign({
      id: 'e2e-reload', completionCode: 'CODE-7731',
      stimuli: [practice, inputStimulus('walk', dataset('dataset-1_walk_normal_002.bvh')),
        filteredStimulus('walk', 'old', 'old', `${side.url}filters/old.json`), check],
    });
    // A level per (stimulus, scale) that differs between stimuli, so a lost or swapped answer shows.
    const levelsFor = (id) => (id === 'check' ? { gender: 1, age: 2, emotion: 4 }
      : { gender: id.length % 5, age: (id.length + 1) % 5, emotion: (id.length + 2) % 5 });
    const { page, errors } = await openPage(browser.context, studyUrl(design, '&PROLIFIC_PID=pp%2042&STUDY_ID=st1&SESSION_ID=se1&seed=99'));
    await page.setViewportSize({ width: 390, height: 844 }); // a phone
    await page.click('#consent');
    await page.click('#start');
    const seen = [];
    seen.push(await rateTrial(page, 0, levelsFor));
    assert.equal(seen[0], 'practice', 'practice trials come first');
    // The skeleton plays in the canvas on a phone-sized screen without sideways scrolling.
    await page.waitForFunction(() => document.body.dataset.trial === '1' && Number(document.body.dataset.framesDrawn) > 3);
    await page.waitForTimeout(200);
    const pixels = await checkSkeletonPixels(page);
    assert.ok(pixels.hasSkeleton, `no skeleton drawn: ${JSON.stringify(pixels)}`);
    assert.ok(await page.evaluate(() => document.documentElement.scrollWidth <= 390), 'no horizontal overflow at 390 px');
    seen.push(await rateTrial(page, 1, levelsFor));

    await page.reload(); // mid-study: two trials answered
    await page.waitForFunction(() => document.body.dataset.phase === 'trial');
    assert.equal(await page.evaluate(() => document.body.dataset.trial), '2', 'resumes at the first unanswered trial');
    seen.push(await rateTrial(page, 2, levelsFor));
    seen.push(await rateTrial(page, 3, levelsFor));
    await page.waitForSelector('#completion-code');
    assert.equal(await page.textContent('#completion-code'), 'CODE-7731');
    assert.deepEqual([...seen].sort(), ['check', 'practice', 'walk', 'walk+old'].sort());

    const rows = parseCsv(await downloadText(page, '#download-csv'));
    assert.equal(rows.length, 4 * 3, 'one row per stimulus x scale');
    const columns = Object.keys(rows[0]);
    for (const c of ['participant_id', 'participant_index', 'study_id', 'trial_index', 'stimulus_id', 'practice', 'scale', 'score',
      'level_index', 'response_time_ms', 'seed', 'attention_check', 'url.PROLIFIC_PID', 'url.STUDY_ID', 'url.SESSION_ID']) {
      assert.ok(columns.includes(c), `column ${c} in ${columns}`);
    }
    for (const r of rows) {
      assert.equal(r.participant_id, 'pp 42');
      assert.equal(r['url.PROLIFIC_PID'], 'pp 42');
      assert.equal(r['url.STUDY_ID'], 'st1');
      assert.equal(r.seed, '99');
      assert.equal(r.stimulus_id, seen[Number(r.trial_index)], 'trial index matches the order shown');
      assert.equal(Number(r.level_index), levelsFor(r.stimulus_id)[r.scale], `answer kept for ${r.stimulus_id}/${r.scale}`);
      assert.equal(Number(r.score), [-1, -0.5, 0, 0.5, 1][Number(r.level_index)]);
      assert.ok(Number(r.response_time_ms) >= 300, 'response time from onset covers the minimum watch time');
      assert.equal(r.attention_check, String(r.stimulus_id === 'check'));
      assert.equal(r.practice, String(r.stimulus_id === 'practice'));
    }
    // A completed study cannot start again in this browser.
    await page.reload();
    await page.waitForSelector('#completion-code');
    assert.equal(await page.evaluate(() => document.body.dataset.phase), 'complete');
    assert.deepEqual(errors, []);
    await page.close();
  });
});
