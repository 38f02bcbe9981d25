// The perception-study page (issue 7) on WebGL2: a participant completes a
// study across a reload and loses nothing; the CSV is tidy; the completion
// code waits for the endpoint's acknowledgement; the analysis view gives
// the t tests this file computes independently; the designer's 42-stimulus
// paper study runs through in the participant view.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { DATASET_DIR } from '../../scripts/serve.mjs';
import { inflateRawSync } from 'node:zlib';
import { checkSkeletonPixels, openPage, skipWithoutShared, useServedBrowser } from './harness.mjs';
import {
  PAPER_STYLES, trainedFilters, sideServer, studyFragment, baseDesign, inputStimulus, filteredStimulus,
  rateTrial, parseCsv, downloadText,
} from './study_support.mjs';

const BACKEND = 'webgl2'; // the study logic is backend-independent; page.test.mjs covers both

describe('study page', { skip: skipWithoutShared('the study suite', DATASET_DIR) }, () => {
  const live = useServedBrowser(BACKEND);
  let side, filters;

  before(async () => {
    filters = trainedFilters();
    side = await sideServer(Object.fromEntries(PAPER_STYLES.map((s) => [`${s}.json`, filters[s]])));
  });

  after(async () => {
    await side?.stop();
  });

  const dataset = (name) => `${live.base}dataset/${name}`;
  const studyUrl = (design, query = '') => `${live.base}study.html?backend=${BACKEND}${query}#s=${studyFragment(design)}`;

  test('a participant finishes across a reload with every answer kept, in a tidy CSV', async () => {
    const check = { ...inputStimulus('check', dataset('dataset-1_run_normal_001.bvh')), attentionCheck: { instruction: 'For this motion, choose Happy-looking.', scaleId: 'emotion', expectedLevel: 4 } };
    const practice = { ...inputStimulus('practice', 'demo:demo_walk_neutral'), practice: true }; // generated in the page
    // One output names its filter by file URL, one carries it as a #f= share link (made by the page's wasm).
    const { page: maker } = await openPage(live.browser.context, `${live.base}study.html`);
    await maker.waitForFunction(() => document.body.dataset.wasm === 'ready');
    const sadLink = await maker.evaluate(async (json) => {
      const wasm = await import('./pkg/stylefilter.js');
      return wasm.studyFilterShareLink('sad.json', json, location.href);
    }, readFileSync(filters.sad, 'utf8'));
    await maker.close();
    assert.match(sadLink, /#f=/);
    const design = baseDesign({
      id: 'e2e-reload', completionCode: 'CODE-7731',
      stimuli: [practice, inputStimulus('walk', dataset('dataset-1_walk_normal_002.bvh')),
        filteredStimulus('walk', 'old', 'old', `${side.url}filters/old.json`), filteredStimulus('walk', 'sad', 'sad', sadLink), check],
    });
    // Levels that differ between every two stimuli on each scale and between
    // the scales of each stimulus, so an answer lost, swapped between
    // stimuli or swapped between scales shows (the check must be Happy, 4).
    const LEVELS = {
      practice: { gender: 4, age: 1, emotion: 2 },
      walk: { gender: 1, age: 3, emotion: 0 },
      'walk+old': { gender: 2, age: 0, emotion: 3 },
      'walk+sad': { gender: 3, age: 4, emotion: 1 },
      check: { gender: 0, age: 2, emotion: 4 },
    };
    const levelsFor = (id) => {
      assert.ok(LEVELS[id], `a level table entry for stimulus ${id}`);
      return LEVELS[id];
    };
    const { page, errors } = await openPage(live.browser.context, studyUrl(design, '&PROLIFIC_PID=pp%2042&STUDY_ID=st1&SESSION_ID=se1&seed=99'));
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
    // One rating given on the third trial before the reload comes back with it.
    await page.waitForFunction(() => document.body.dataset.trial === '2' && document.querySelector('button.level:not([disabled])') !== null);
    const third = await page.evaluate(() => document.body.dataset.stimulus);
    const partial = levelsFor(third).gender;
    await page.click(`button.level[data-scale="gender"][data-level="${partial}"]`);
    await page.waitForFunction(() => document.body.dataset.draftSaved === '1');

    await page.reload(); // mid-study: two trials answered, one rating of the third given
    await page.waitForFunction(() => document.body.dataset.phase === 'trial');
    assert.equal(await page.evaluate(() => document.body.dataset.trial), '2', 'resumes at the first unanswered trial');
    assert.equal(await page.evaluate(() => document.body.dataset.stimulus), third);
    assert.equal(await page.getAttribute(`button.level[data-scale="gender"][data-level="${partial}"]`, 'aria-pressed'), 'true',
      'the rating given before the reload is shown again');
    seen.push(await rateTrial(page, 2, levelsFor));
    seen.push(await rateTrial(page, 3, levelsFor));
    seen.push(await rateTrial(page, 4, levelsFor));
    await page.waitForSelector('#completion-code');
    assert.equal(await page.textContent('#completion-code'), 'CODE-7731');
    assert.deepEqual([...seen].sort(), ['check', 'practice', 'walk', 'walk+old', 'walk+sad'].sort());

    const rows = parseCsv(await downloadText(page, '#download-csv'));
    assert.equal(rows.length, 5 * 3, 'one row per stimulus x scale');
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

  test('the completion code is withheld while the endpoint is down and given once it acknowledges', async () => {
    const endpoint = await sideServer();
    await endpoint.stop(); // down: connections to its port are refused
    const design = baseDesign({
      id: 'e2e-endpoint', completionCode: 'ACK-5150', endpointUrl: `${endpoint.url}answers`, minWatchSecs: 0.2,
      stimuli: [inputStimulus('walk', dataset('dataset-1_walk_normal_002.bvh')), inputStimulus('run', dataset('dataset-1_run_normal_001.bvh'))],
    });
    const { page, errors } = await openPage(live.browser.context, studyUrl(design, '&workerId=W1&assignmentId=A1&hitId=H1'));
    await page.click('#consent');
    await page.click('#start');
    await rateTrial(page, 0, () => ({ gender: 0, age: 1, emotion: 2 }));
    await rateTrial(page, 1, () => ({ gender: 3, age: 4, emotion: 0 }));
    await page.waitForFunction(() => document.body.dataset.phase === 'complete' && document.body.dataset.sendState === 'retrying');
    await page.waitForTimeout(1500); // a few retries while the server is down
    assert.equal(await page.locator('#completion-code').count(), 0, 'no code before the server acknowledged');
    assert.match(await page.textContent('.send-status'), /retrying in/);
    assert.equal(endpoint.received.length, 0);

    await endpoint.start(); // up again on the same port, acknowledging
    await page.waitForSelector('#completion-code', { timeout: 30_000 });
    assert.equal(await page.textContent('#completion-code'), 'ACK-5150');
    const rows = endpoint.received.flatMap((m) => m.rows);
    assert.equal(rows.length, 2 * 3, 'every answer reached the endpoint before the code showed');
    assert.ok(endpoint.received.every((m) => m.format === 'stylefilter-study-answer' && m.studyId === 'e2e-endpoint'));
    assert.ok(rows.every((r) => r.participantId === 'W1' && r.urlParams.assignmentId === 'A1' && r.urlParams.hitId === 'H1'));
    assert.equal(await page.evaluate(() => document.body.dataset.sendState), 'saved');
    await endpoint.stop();
    // The endpoint is down only while the page still retried: no console errors beyond the failed fetches.
    assert.deepEqual(errors.filter((e) => !/ERR_CONNECTION_REFUSED|Failed to load resource/.test(e)), []);
    await page.close();
  });

  test('three participants’ files analysed in the page give the independently computed t tests', async () => {
    const check = { ...inputStimulus('check', dataset('dataset-1_run_normal_001.bvh')), attentionCheck: { instruction: 'Choose Happy-looking.', scaleId: 'emotion', expectedLevel: 4 } };
    const design = baseDesign({
      id: 'e2e-analysis',
      stimuli: [inputStimulus('walk', dataset('dataset-1_walk_normal_002.bvh')),
        filteredStimulus('walk', 'old', 'old', `${side.url}filters/old.json`),
        filteredStimulus('walk', 'happy', 'happy', `${side.url}filters/happy.json`), check],
    });
    // Scores per participant: [p1, p2, p3, p4]; p4 fails the attention check.
    const scores = {
      walk: { gender: [0, 0, 0, 0], age: [0, 0.5, 0, 0], emotion: [0, -0.5, 0.5, 0] },
      'walk+old': { gender: [0, 0, 0, 0], age: [-0.5, -0.5, -1, 1], emotion: [0, -0.5, 0, 1] },
      'walk+happy': { gender: [0.5, 0, 0, -1], age: [0, 0.5, 0.5, -1], emotion: [1, 0.5, 0.5, -1] },
      check: { gender: [0, 0, 0, 0], age: [0, 0, 0, 0], emotion: [1, 1, 1, -1] },
    };
    const rowsOf = (p) => Object.entries(scores).flatMap(([stimulusId, byScale], trial) => Object.entries(byScale).map(([scale, v]) => ({
      participantId: `p${p + 1}`, participantIndex: p, studyId: 'e2e-analysis', trialIndex: trial, stimulusId, practice: false, scale,
      score: v[p], levelIndex: (v[p] + 1) * 2, responseTimeMs: 1234.5, seed: 7, attentionCheck: stimulusId === 'check', urlParams: { PROLIFIC_PID: `p${p + 1}` },
    })));
    const columns = ['participant_id', 'participant_index', 'study_id', 'trial_index', 'stimulus_id', 'practice', 'scale', 'score', 'level_index', 'response_time_ms', 'seed', 'attention_check', 'url.PROLIFIC_PID'];
    const csv = (rows) => [columns.join(','), ...rows.map((r) => [r.participantId, r.participantIndex, r.studyId, r.trialIndex, r.stimulusId, r.practice, r.scale, r.score, r.levelIndex, r.responseTimeMs, r.seed, r.attentionCheck, r.urlParams.PROLIFIC_PID].join(','))].join('\r\n');
    const files = [
      { name: 'p1.csv', mimeType: 'text/csv', buffer: Buffer.from(csv(rowsOf(0))) },
      { name: 'p2.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify({ format: 'stylefilter-study-results', version: 1, responses: rowsOf(1) })) },
      { name: 'p3.csv', mimeType: 'text/csv', buffer: Buffer.from(csv(rowsOf(2))) },
      { name: 'p4.csv', mimeType: 'text/csv', buffer: Buffer.from(csv(rowsOf(3))) },
    ];

    // Independent paired t test for n = 3 (df 2, where the t CDF is closed-form).
    const paired = (stimulus, scale, alternative) => {
      const d = [0, 1, 2].map((p) => scores[stimulus][scale][p] - scores.walk[scale][p]);
      const mean = d.reduce((a, b) => a + b, 0) / 3;
      const sd = Math.sqrt(d.reduce((a, b) => a + (b - mean) ** 2, 0) / 2);
      const t = mean / (sd / Math.sqrt(3));
      const cdf = 0.5 + t / (2 * Math.sqrt(2 + t * t));
      return { t, df: 2, p: alternative === 'less' ? cdf : 1 - cdf, dz: mean / sd };
    };
    const want = { 'walk+old': paired('walk+old', 'age', 'less'), 'walk+happy': paired('walk+happy', 'emotion', 'greater') };

    const { page, errors } = await openPage(live.browser.context, `${live.base}study.html?backend=${BACKEND}#analyse`);
    // Analyse with nothing given says what it needs.
    await page.waitForSelector('#analysis-run');
    await page.click('#analysis-run');
    assert.equal(await page.textContent('#analysis-hint'), 'Analysis needs the study’s design (its link or JSON) and at least one result file (CSV or JSON).');
    await page.fill('#analysis-design', `${live.base}study.html#s=${studyFragment(design)}`);
    await page.setInputFiles('#analysis-files', files);
    await page.waitForSelector('#analysis-tests tbody tr');
    assert.equal(await page.textContent('#analysis-hint'), '', 'the hint goes once both are there');
    const close = (a, b, what) => assert.ok(Math.abs(a - b) <= 1e-12 * Math.max(1, Math.abs(b)), `${what}: page ${a}, test ${b}`);
    for (const [stimulus, w] of Object.entries(want)) {
      const row = page.locator(`#analysis-tests tr[data-stimulus="${stimulus}"]`);
      const data = await row.evaluate((tr) => ({ ...tr.dataset }));
      close(Number(data.t), w.t, `${stimulus} t`);
      close(Number(data.df), w.df, `${stimulus} df`);
      close(Number(data.p), w.p, `${stimulus} p`);
      close(Number(data.dz), w.dz, `${stimulus} dz`);
      assert.equal(data.n, '3', 'p4 is excluded by the failed attention check');
      assert.equal(data.significant, String(w.p < 0.05));
    }
    const summary = await page.locator('#analysis-summary').evaluate((p) => ({ ...p.dataset }));
    assert.equal(summary.included, '3');
    assert.equal(summary.tested, '2');
    assert.equal(summary.significant, String(Object.values(want).filter((w) => w.p < 0.05).length));
    assert.equal(await page.getAttribute('#analysis-participants tr[data-participant="p4"]', 'data-excluded'), 'true');
    // Means of the included participants.
    const mean = await page.getAttribute('#analysis-means tr[data-stimulus="walk+old"] td[data-scale="age"]', 'data-mean');
    close(Number(mean), (-0.5 - 0.5 - 1) / 3, 'walk+old age mean');
    // Gender never moves under the old filter: the side-effect test is undefined, never NaN.
    const gender = page.locator('#analysis-side-effects tr[data-stimulus="walk+old"][data-scale="gender"]');
    assert.equal(await gender.getAttribute('data-undefined'), 'zeroVariance');
    assert.match(await gender.textContent(), /undefined: zero variance/);
    assert.doesNotMatch(await page.textContent('#analysis-output'), /NaN/);
    // Fig. 8 and Fig. 9 are inline SVG with an arrow per output.
    for (const fig of ['#fig8', '#fig9']) {
      assert.equal(await page.locator(`${fig} svg`).count(), 1);
      assert.ok(await page.locator(`${fig} svg [marker-end]`).count() >= 2, `${fig} draws input-to-output arrows`);
    }
    const tests = parseCsv(await downloadText(page, '#export-tests'));
    const oldTarget = tests.find((r) => r.stimulus_id === 'walk+old' && r.role === 'target');
    close(Number(oldTarget.t), want['walk+old'].t, 'exported t');
    assert.deepEqual(errors, []);
    await page.close();
  });

  test('the designer’s 42-stimulus paper study runs through in the participant view without a stall', async () => {
    const { page: designer, errors: designErrors } = await openPage(live.browser.context, `${live.base}study.html?backend=${BACKEND}#design`);
    await designer.waitForSelector('#paper-design');
    await designer.fill('#paper-filters', PAPER_STYLES.map((s) => `${s} ${s} ${side.url}filters/${s}.json 1.5`).join('\n'));
    await designer.click('#paper-design');
    await designer.waitForFunction(() => document.body.dataset.stimuli === '42');
    await designer.fill('#design-id', 'e2e-paper-42');
    await designer.fill('#design-minWatchSecs', '0.05');
    await designer.fill('#design-completionCode', 'PAPER-42');
    await designer.click('#make-link');
    await designer.waitForFunction(() => document.body.dataset.link === 'ready');
    const link = new URL(await designer.inputValue('#study-link'));
    link.searchParams.set('backend', BACKEND);
    assert.deepEqual(designErrors, []);

    const { page, errors } = await openPage(live.browser.context, link.href);
    await page.click('#consent');
    await page.click('#start');
    const seen = new Set();
    for (let k = 0; k < 42; k++) {
      // 20 s per trial is far above the time a trial needs: hitting it means the page stalled.
      seen.add(await rateTrial(page, k, () => ({ gender: k % 5, age: (k + 2) % 5, emotion: (k + 4) % 5 })));
    }
    assert.equal(seen.size, 42, 'every stimulus shown once');
    assert.equal(await page.textContent('#completion-code'), 'PAPER-42');
    const csvText = await downloadText(page, '#download-csv');
    const rows = parseCsv(csvText);
    assert.equal(rows.length, 42 * 3);
    assert.equal(rows.filter((r) => r.stimulus_id.includes('+')).length, 36 * 3, '36 filtered outputs');
    assert.deepEqual(errors, []);

    // The page's own file analysed: 36 target tests, each undefined with one participant.
    const { page: analysis, errors: analysisErrors } = await openPage(live.browser.context, `${live.base}study.html#analyse`);
    await analysis.fill('#analysis-design', link.href);
    await analysis.setInputFiles('#analysis-files', [{ name: 'p1.csv', mimeType: 'text/csv', buffer: Buffer.from(csvText) }]);
    await analysis.waitForSelector('#analysis-tests tbody tr');
    assert.equal(await analysis.locator('#analysis-tests tbody tr').count(), 36);
    assert.equal(await analysis.locator('#analysis-tests tbody tr[data-undefined="tooFewObservations"]').count(), 36);
    assert.equal(await analysis.getAttribute('#analysis-summary', 'data-tested'), '36');
    assert.doesNotMatch(await analysis.textContent('#analysis-output'), /NaN/);
    assert.deepEqual(analysisErrors, []);
    await analysis.close();
    await page.close();
    await designer.close();
  });

  test('the designer edits scales, practice, attention checks and demo clips, and the link carries them', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}study.html?backend=${BACKEND}#design`);
    // Before a link exists, the participant-view link says so (in a banner that stays in sight).
    await page.waitForFunction(() => document.body.dataset.wasm === 'ready');
    await page.click('#open-link');
    assert.equal(await page.evaluate(() => document.body.dataset.error), 'study.no_link');
    assert.equal(await page.locator('#banner').evaluate((b) => getComputedStyle(b).position), 'sticky');
    await page.fill('#paper-inputs', `walk ${live.base}dataset/dataset-1_walk_normal_002.bvh`);
    await page.fill('#paper-filters', `old old ${side.url}filters/old.json 2`);
    await page.click('#paper-design');
    await page.waitForFunction(() => document.body.dataset.stimuli === '2');
    // A three-level age scale instead of the paper's five.
    const age = page.locator('fieldset.scale-editor[data-index="1"]');
    await age.locator('[data-skey="levels"]').fill('Old\nNeither\nYoung');
    await age.locator('[data-skey="scores"]').fill('-1, 0, 1');
    await page.selectOption('#add-demo', 'demo_wave_happy');
    await page.click('text=Add demo clip');
    const demoRow = page.locator('#design-stimuli tbody tr[data-index="2"]');
    await demoRow.locator('[data-stkey="practice"]').check();
    await page.locator('#design-stimuli tbody tr[data-index="1"] [data-stkey="check"]').fill('emotion:4:Please choose Happy-looking.');
    await page.selectOption('#design-ordering', 'latinSquare');
    await page.fill('#design-consentText', 'Custom consent <b>not markup</b>');
    await page.click('#make-link');
    await page.waitForFunction(() => document.body.dataset.link === 'ready');
    const link = await page.inputValue('#study-link');
    // sfs2: base64url of raw-deflated {design, filterLinks}, read here with node's own zlib.
    const design = JSON.parse(inflateRawSync(Buffer.from(link.split('#s=sfs2.')[1], 'base64url')).toString('utf8')).design;
    assert.deepEqual(design.scales[1].levels, ['Old', 'Neither', 'Young']);
    assert.deepEqual(design.scales[1].scores, [-1, 0, 1]);
    assert.equal(design.stimuli.length, 3);
    assert.deepEqual(design.stimuli[2].kind.clip, { name: 'demo_wave_happy', url: 'demo:demo_wave_happy', embeddedBvh: null });
    assert.equal(design.stimuli[2].practice, true);
    assert.deepEqual(design.stimuli[1].attentionCheck, { scaleId: 'emotion', expectedLevel: 4, instruction: 'Please choose Happy-looking.' });
    assert.equal(design.stimuli[1].kind.alpha, 2);
    assert.deepEqual(design.ordering, { type: 'latinSquare' });
    // An invalid edit is refused with the core's message; the design stays.
    await age.locator('[data-skey="scores"]').fill('-1, 0, 0');
    await page.click('#make-link');
    await page.waitForFunction(() => document.body.dataset.error === 'study.design');
    assert.match(await page.textContent('#banner'), /strictly monotone/);
    assert.equal(await page.locator('#design-stimuli tbody tr').count(), 3);
    // The participant view shows the consent as text, the practice demo first.
    const { page: p, errors: pErrors } = await openPage(live.browser.context, link.replace('study.html#', `study.html?backend=${BACKEND}&pi=1#`));
    await p.waitForSelector('#consent');
    assert.match(await p.textContent('.prose'), /Custom consent <b>not markup<\/b>/);
    assert.equal(await p.locator('.prose b').count(), 0);
    await p.click('#consent');
    await p.click('#start');
    await p.waitForFunction(() => document.body.dataset.stimulus === 'demo_wave_happy-3');
    assert.match(await p.textContent('.trial-label'), /practice/);
    assert.equal(await p.locator('fieldset.scale[data-scale="age"] button.level').count(), 3);
    assert.deepEqual([...errors.filter((e) => !/strictly monotone/.test(e)), ...pErrors], []);
    await p.close();
    await page.close();
  });

  test('a stimulus whose filter file is missing shows the error as text and keeps the answers', async () => {
    const design = baseDesign({
      id: 'e2e-missing', ordering: { type: 'fixed' }, minWatchSecs: 0.1,
      stimuli: [inputStimulus('walk', dataset('dataset-1_walk_normal_002.bvh')),
        filteredStimulus('walk', 'gone', 'old', `${side.url}filters/missing.json`)],
    });
    const { page, errors } = await openPage(live.browser.context, studyUrl(design));
    await page.click('#consent');
    await page.click('#start');
    await rateTrial(page, 0, () => ({ gender: 2, age: 2, emotion: 2 }));
    await page.waitForFunction(() => document.body.dataset.error === 'study.fetch');
    assert.match(await page.textContent('#banner'), /missing\.json: HTTP 404/);
    assert.equal(await page.locator('#retry').count(), 1);
    assert.equal(await page.evaluate(() => document.body.dataset.trial), '1', 'still at the failing trial');
    await page.reload();
    await page.waitForFunction(() => document.body.dataset.phase === 'trial');
    assert.equal(await page.evaluate(() => document.body.dataset.trial), '1', 'the first answer survived');
    assert.deepEqual(errors.filter((e) => !/404|Failed to load resource/.test(e)), []);
    await page.close();
  });
});

describe('the one-click paper study, served by the project alone', { skip: skipWithoutShared('the study suite', DATASET_DIR) }, () => {
  const live = useServedBrowser(BACKEND);

  test('Paper design, Make study link: a participant goes through the first three trials with no error', async () => {
    const { page: designer, errors: designErrors } = await openPage(live.browser.context, `${live.base}study.html?backend=${BACKEND}#design`);
    await designer.waitForSelector('#paper-design');
    // The default filters are recipe links: no filter files to host.
    assert.match(await designer.inputValue('#paper-filters'), /^masculine masculine \S+#r=\S+ 1\.5$/m);
    await designer.click('#paper-design');
    await designer.waitForFunction(() => document.body.dataset.stimuli === '42');
    await designer.fill('#design-minWatchSecs', '0.05');
    await designer.click('#make-link');
    await designer.waitForFunction(() => document.body.dataset.link === 'ready', null, { timeout: 30_000 });
    assert.match(await designer.textContent('#study-link-info'), /All \d+ stimulus files can be fetched/);
    const link = new URL(await designer.inputValue('#study-link'));
    link.searchParams.set('backend', BACKEND);
    assert.deepEqual(designErrors, []);

    const { page, errors } = await openPage(live.browser.context, link.href);
    await page.click('#consent');
    await page.click('#start');
    // The first three trials, and on until a filtered output (its filter
    // trained from its recipe in the participant's page) has been rated.
    let filtered = 0;
    for (let k = 0; k < 3 || filtered === 0; k++) {
      assert.ok(k < 42);
      const id = await rateTrial(page, k, () => ({ gender: 1, age: 2, emotion: 3 }), 60_000);
      if (id.includes('+')) filtered++;
    }
    assert.equal(await page.evaluate(() => document.body.dataset.error), undefined);
    assert.deepEqual(errors, []);
    await page.close();

    // A stimulus whose file is missing: the designer refuses the link and names it.
    await designer.fill('#paper-filters', 'sad sad missing-sad.filter.json 1.5');
    await designer.click('#paper-design');
    await designer.waitForFunction(() => document.body.dataset.stimuli === '12');
    await designer.evaluate(() => { delete document.body.dataset.link; });
    await designer.click('#make-link');
    await designer.waitForFunction(() => /missing-sad\.filter\.json cannot be fetched \(HTTP 404\)/.test(document.body.textContent), null, { timeout: 20_000 });
    assert.equal(await designer.evaluate(() => document.body.dataset.link), undefined, 'no link is made');
    await designer.close();
  });
});
