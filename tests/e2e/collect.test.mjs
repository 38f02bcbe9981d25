// `stylefilter collect` with the real server process (the harness's
// nativeBin(): the CLI `cargo test` built) and the participant page in
// Chromium: the server is SIGKILLed twice mid-study and restarted on the
// same port and database; the participant goes on, reloads once, and the
// completion code waits while the server is down. At the end the database
// holds every answer exactly once and its export is the participant's own
// CSV, byte for byte. Then the page's analysis view loads the results with
// the owner token, and a small load run (20 participants) loses and
// duplicates nothing.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { launch, nativeBin, openPage } from './harness.mjs';
import { baseDesign, inputStimulus, rateTrial, parseCsv, downloadText } from './study_support.mjs';
import { runLoad, startCollector } from '../../scripts/collect-load.mjs';

describe('stylefilter collect', () => {
  let browser, dir, collector;
  const design = baseDesign({
    // Markup in a design's text stays text on the participant's screen.
    id: 'e2e-collect', title: '<img src=x onerror="document.body.dataset.injected=1">Collect', completionCode: 'COLLECT-4242', minWatchSecs: 0.2, ordering: { type: 'fixed' },
    stimuli: ['demo_walk_neutral', 'demo_run_neutral', 'demo_wave_neutral', 'demo_walk_old', 'demo_walk_happy', 'demo_wave_happy']
      .map((name) => inputStimulus(name.replace('demo_', ''), `demo:${name}`)),
  });
  const levelsFor = (id) => { const c = [...id].reduce((a, ch) => a + ch.charCodeAt(0), 0); return { gender: c % 5, age: (c + 1) % 5, emotion: (c + 2) % 5 }; };

  before(async () => {
    dir = mkdtempSync(join(tmpdir(), 'stylefilter-e2e-collect-'));
    writeFileSync(join(dir, 'design.json'), JSON.stringify(design));
    browser = await launch('webgl2');
  });
  after(async () => {
    await collector?.stop();
    await browser?.close();
    rmSync(dir, { recursive: true, force: true });
  });
  const start = (port = 0) => startCollector({ bin: nativeBin(), db: join(dir, 'answers.sqlite'), designs: [join(dir, 'design.json')], port });

  test('a participant finishes across two SIGKILLs and a reload; every answer is stored once and the export is theirs', async () => {
    collector = await start();
    const { port, owner } = collector;
    const [link] = collector.links;
    assert.ok(link.startsWith(`${collector.url}study.html#s=`), link);
    const url = link.replace('#', '?backend=webgl2&PROLIFIC_PID=pp-collect#');
    const { page, errors } = await openPage(browser.context, url);
    await page.click('#consent');
    await page.click('#start');
    assert.equal(await page.textContent('#study-root h2'), design.title);
    assert.equal(await page.locator('#study-root img').count(), 0, 'the title is text, not markup');
    for (const position of [0, 1, 2]) await rateTrial(page, position, levelsFor);
    await page.waitForFunction(() => document.body.dataset.sendState === 'saved');

    await collector.stop(); // SIGKILL mid-study
    await rateTrial(page, 3, levelsFor); // kept in IndexedDB, queued
    await page.waitForFunction(() => document.body.dataset.sendState === 'retrying');

    collector = await start(port);
    assert.equal(collector.owner, owner, 'the same owner token after a restart');
    await page.reload(); // once, mid-study: resumes at the first unanswered trial
    await page.waitForFunction(() => document.body.dataset.phase === 'trial');
    assert.equal(await page.evaluate(() => document.body.dataset.trial), '4');
    await rateTrial(page, 4, levelsFor);
    await page.waitForFunction(() => document.body.dataset.sendState === 'saved');

    await collector.stop(); // down again for the last answer
    await rateTrial(page, 5, levelsFor);
    await page.waitForFunction(() => document.body.dataset.phase === 'complete' && document.body.dataset.sendState === 'retrying');
    await page.waitForTimeout(1500); // a few retries while it is down
    assert.equal(await page.locator('#completion-code').count(), 0, 'no completion code before the server acknowledged every answer');
    assert.notEqual(await page.evaluate(() => document.body.dataset.completion), 'shown');

    collector = await start(port);
    await page.waitForSelector('#completion-code', { timeout: 30_000 });
    assert.equal(await page.textContent('#completion-code'), 'COLLECT-4242');

    const given = await downloadText(page, '#download-csv');
    const response = await fetch(`${collector.url}api/studies/e2e-collect/results?format=csv`, { headers: { authorization: `Bearer ${owner}` } });
    assert.equal(response.status, 200);
    const exported = await response.text();
    assert.equal(exported, given, 'the export is byte for byte the CSV the participant downloads');
    const rows = parseCsv(exported);
    assert.equal(rows.length, 6 * 3, 'six trials x three scales');
    assert.equal(new Set(rows.map((r) => `${r.participant_id}|${r.trial_index}|${r.scale}`)).size, rows.length, 'each answer once');
    for (const r of rows) {
      assert.equal(r.participant_id, 'pp-collect');
      assert.equal(Number(r.level_index), levelsFor(r.stimulus_id)[r.scale], `${r.stimulus_id}/${r.scale}`);
    }
    // The page's own errors: none but the refused connections while the server was down.
    assert.deepEqual(errors.filter((e) => !/ERR_CONNECTION_REFUSED|Failed to load resource/.test(e)), []);
    await page.close();
  });

  test('the analysis view loads the results from the collector with the owner token, and refuses a wrong one', async () => {
    const { page, errors } = await openPage(browser.context, `${collector.url}study.html#analyse`);
    await page.waitForSelector('#analysis-load-collector');
    await page.fill('#analysis-design', JSON.stringify(design));
    await page.fill('#analysis-token', 'not-the-owner-token');
    await page.click('#analysis-load-collector');
    await page.waitForFunction(() => document.body.dataset.error === 'collect.wrong_token');
    assert.match(await page.textContent('#banner'), /not this collector's owner token/);
    await page.fill('#analysis-token', collector.owner);
    await page.click('#analysis-load-collector');
    await page.waitForFunction(() => Number(document.body.dataset.analysed ?? 0) >= 1);
    assert.equal(await page.getAttribute('#analysis-participants tr[data-participant="pp-collect"]', 'data-excluded'), 'false');
    assert.deepEqual(errors.filter((e) => !/Failed to load resource/.test(e)), []);
    await page.close();
  });

  test('a closed study turns a new participant away before consent', async () => {
    await collector.stop();
    const { execFileSync } = await import('node:child_process');
    execFileSync(nativeBin(), ['collect', 'close', '--db', join(dir, 'answers.sqlite'), '--study', 'e2e-collect']);
    collector = await start();
    const { page } = await openPage(browser.context, collector.links[0].replace('#', '?backend=webgl2&PROLIFIC_PID=latecomer#'));
    await page.waitForFunction(() => document.body.dataset.phase === 'refused');
    assert.equal(await page.evaluate(() => document.body.dataset.refused), 'collect.closed');
    assert.match(await page.textContent('#refused'), /closed to new participants/);
    assert.equal(await page.locator('#consent').count(), 0);
    await page.close();
  });

  test('20 simulated participants answering at once: nothing lost, nothing duplicated', async () => {
    const result = await runLoad({ participants: 20, bin: nativeBin() });
    assert.equal(result.answers, 20 * 42 * 3);
    assert.equal(result.stored, result.answers);
    assert.equal(result.lost, 0);
    assert.equal(result.duplicated, 0);
    assert.equal(result.wrong, 0);
    assert.ok(result.resends > 0, 'some messages were sent twice');
  });
});
