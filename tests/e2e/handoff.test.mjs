// The app's session becomes a perception study: the default page trains
// its demo filter, "Design a study" opens the designer with the test clips
// alone and through the filter (filters as #f= links, demo clips by name),
// and a participant rates every trial of the resulting study in a tidy CSV.
// No dataset needed: the demo motions are the project's own.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { openPage, useServedBrowser } from './harness.mjs';
import { rateTrial, parseCsv, downloadText } from './study_support.mjs';

describe('app session to study', () => {
  const live = useServedBrowser('webgl2');

  test('Design a study carries the session\'s test clips and filter into the designer and a participant run', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=webgl2`);
    await page.waitForFunction(() => document.body.dataset.demo === 'output' || document.body.dataset.error, null, { timeout: 60_000 });
    await page.click('#design-study');
    await page.waitForFunction(() => document.body.dataset.sessionStudy === 'ready' || document.getElementById('app-status').dataset.code);
    const href = await page.getAttribute('#design-study-link', 'href');
    assert.match(href, /study\.html#design&s=sfs2\./, await page.textContent('#app-status'));
    // The demo's test clips: demo_run_neutral and demo_wave_neutral, one filter.
    assert.match(await page.textContent('#design-study-link'), /2 inputs and 2 filtered outputs/);

    const { page: designer, errors: designerErrors } = await openPage(live.browser.context, href);
    await designer.waitForFunction(() => document.body.dataset.designFrom === 'link' || document.body.dataset.error);
    assert.equal(await designer.evaluate(() => document.body.dataset.stimuli), '4');
    await designer.fill('#design-minWatchSecs', '0.3');
    await designer.click('#make-link');
    await designer.waitForFunction(() => document.body.dataset.link === 'ready');
    const studyHref = await designer.inputValue('#study-link');

    const { page: participant, errors: participantErrors } = await openPage(live.browser.context, `${studyHref.replace('study.html#', 'study.html?backend=webgl2#')}`);
    await participant.click('#consent');
    await participant.click('#start');
    const seen = [];
    for (let i = 0; i < 4; i++) seen.push(await rateTrial(participant, i, () => ({ gender: 1, age: 2, emotion: 3 }), 30_000));
    await participant.waitForFunction(() => document.body.dataset.phase === 'complete' && document.body.dataset.saved === 'yes');
    assert.deepEqual([...seen].sort(), ['demo_run_neutral', 'demo_run_neutral+elderish', 'demo_wave_neutral', 'demo_wave_neutral+elderish']);
    const rows = parseCsv(await downloadText(participant, '#download-csv'));
    assert.equal(rows.length, 4 * 3, 'one row per stimulus x scale');
    assert.deepEqual(errors, []);
    assert.deepEqual(designerErrors, []);
    assert.deepEqual(participantErrors, []);
  });
});
