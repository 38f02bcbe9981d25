// Removing clips from the list, on both GPU backends, with real dataset
// clips: a broken file's row, a training clip while its job runs (the job
// finishes, its filter stays), the clip on show with a prepared output
// (the preview falls back to the next clip, focus moves to the next
// Remove), a clip removed while its output is prepared, a retrain that would need a removed clip, a Worker restarted
// after a panic (the removed clips stay gone), and Clear list with its
// confirm step. The Workers' own state is asked directly: a request naming
// a removed clip is refused with workspace.unknown_clip by every Worker.
// The steps of one backend share a page, in order.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { BACKENDS, checkSkeletonPixels, openPage, outputPixels, skipWithoutShared, useServedBrowser } from './harness.mjs';
import { DATASET_DIR } from '../../scripts/serve.mjs';

const NEUTRAL = ['dataset-1_walk_normal_001.bvh', 'dataset-1_walk_normal_002.bvh'];
const STYLED = ['dataset-1_walk_old_001.bvh', 'dataset-1_walk_old_002.bvh'];
const TEST_CLIP = 'dataset-1_run_normal_001.bvh';
const WRONG = 'dataset-1_bow_normal_001.bvh'; // a file dropped by mistake
const LATE = 'dataset-1_kick_normal_001.bvh'; // removed while its output is prepared
const REMOVED_WALK = STYLED[1];
const BROKEN = { name: 'broken.bvh', text: 'HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 zero\n' };
const LOADED = [...NEUTRAL, ...STYLED, TEST_CLIP, WRONG];
const QUERY = '&nodemo=1&gpCycles=15';
const MIN_OUTPUT_PIXELS = 150;

const file = (name) => ({ name, mimeType: 'text/plain', buffer: readFileSync(join(DATASET_DIR, name)) });

async function settle(page, n = 3) {
  const drawn = Number(await page.evaluate(() => document.body.dataset.framesDrawn));
  await page.waitForFunction((m) => Number(document.body.dataset.framesDrawn) >= m, drawn + n);
}

/**
 * Asks every running Worker to apply the listed filter to clip `clipId`
 * (the filter sent first, as the app does): [{slot, code}] with the error
 * code each gave, or 'applied'.
 */
function askEveryWorker(page, clipId) {
  return page.evaluate(async (id) => {
    const { pool, filters } = globalThis.stylefilterApp;
    const filter = filters.get(document.getElementById('filter').value);
    const answers = [];
    for (const slot of pool.slots.filter(Boolean)) {
      await pool.ensureFilter(slot.index, filter);
      try {
        await pool.request(slot.index, 'apply', { filterId: filter.id, clipId: id, speed: 'keep' });
        answers.push({ slot: slot.index, code: 'applied' });
      } catch (e) {
        answers.push({ slot: slot.index, code: e.code });
      }
    }
    return answers;
  }, clipId);
}

const skip = skipWithoutShared('the clip removal suite', DATASET_DIR);
const SUITE_BACKENDS = (process.env.APP_BACKENDS ?? BACKENDS.join(',')).split(',').filter((b) => BACKENDS.includes(b));

for (const backend of SUITE_BACKENDS) {
  describe(`clip removal on ${backend}`, { skip }, () => {
    const live = useServedBrowser(backend);
    let page, errors, ids;
    const row = (name) => page.locator(`#clip-rows tr:has(td.name:text-is("${name}"))`);
    const removeButton = (name) => page.getByRole('button', { name: `Remove ${name}`, exact: true });
    const rowNames = () => page.locator('#clip-rows td.name').allTextContents();
    /** The Workers' replies seen so far: [{slot, type, clipId, jobId, preparedDropped}]. */
    const seen = () => page.evaluate(() => globalThis.seen);

    test('each row has a Remove button; a broken file\'s row goes without a Worker message', async () => {
      ({ page, errors } = await openPage(live.browser.context, `${live.base}?backend=${backend}${QUERY}`));
      await page.waitForFunction(() => document.body.dataset.worker === 'ready');
      // Every Worker reply passes through here (a restarted Worker's too).
      await page.evaluate(() => {
        const { pool } = globalThis.stylefilterApp;
        const receive = pool.receive.bind(pool);
        globalThis.seen = [];
        pool.receive = (slot, msg) => {
          globalThis.seen.push({ slot: slot.index, type: msg?.type, clipId: msg?.clipId ?? null, jobId: msg?.jobId ?? null, preparedDropped: msg?.preparedDropped ?? null });
          return receive(slot, msg);
        };
      });
      assert.equal(await page.locator('#clip-list-controls').isVisible(), false, 'no Clear list for an empty list');
      await page.locator('#file-input').setInputFiles([...LOADED.map(file), { name: BROKEN.name, mimeType: 'text/plain', buffer: Buffer.from(BROKEN.text) }]);
      await page.waitForFunction((n) => Number(document.body.dataset.clipsLoaded) === n && Number(document.body.dataset.clipErrors) === 1, LOADED.length, { timeout: 30_000 });
      ids = await page.evaluate(() => Object.fromEntries([...globalThis.stylefilterApp.clips.values()].map((c) => [c.name, c.id])));
      for (const name of [...LOADED, BROKEN.name]) assert.equal(await removeButton(name).count(), 1, `a Remove button named for ${name}`);
      assert.equal(await page.locator('#clear-clips').isVisible(), true);

      const before = (await seen()).length;
      await removeButton(BROKEN.name).click();
      assert.equal(await row(BROKEN.name).count(), 0, 'the broken row is gone');
      assert.deepEqual(await rowNames(), LOADED);
      assert.deepEqual(await page.evaluate((id) => globalThis.stylefilterApp.pool.slotsHolding(id), ids[BROKEN.name]), []);
      // A round trip to every Worker first: a clipRemoved for the broken
      // file would come before its answer (each Worker replies in order).
      const workers = await page.evaluate(async () => {
        const { pool } = globalThis.stylefilterApp;
        const slots = pool.slots.filter(Boolean);
        for (const slot of slots) await pool.request(slot.index, 'removeClip', { clipId: 'no-such-clip' }).catch(() => {});
        return slots.length;
      });
      const since = (await seen()).slice(before);
      assert.equal(since.length, workers, `only the round trip's answers: ${JSON.stringify(since)}`);
      assert.equal(since.filter((m) => m.type === 'clipRemoved').length, 0, 'no Worker held the broken file');
      assert.equal(await page.locator('#app-status').textContent(), `Removed ${BROKEN.name} from the list.`);
      assert.deepEqual(errors, []);
    });

    test('a training clip removed while its job runs: the job finishes, its filter stays, every Worker forgets the clip', async () => {
      // The paper preset at 100 GP cycles (seconds here): the query's 15
      // cycles of the unified preset can end before the removal reaches
      // the Worker (seen in CI), and then nothing ran on after it.
      await page.locator('#preset').selectOption('paper');
      await page.locator('#gp-cycles').fill('100');
      await page.locator('#train').click();
      const job = page.locator('#jobs li').first();
      await page.waitForFunction(() => Number(document.querySelector('#jobs li')?.dataset.progressCount) >= 1, null, { timeout: 20_000 });
      const slot = Number(await job.getAttribute('data-slot'));
      await removeButton(REMOVED_WALK).click();
      assert.equal(await row(REMOVED_WALK).count(), 0);
      await page.waitForFunction(() => ['done', 'failed'].includes(document.querySelector('#jobs li').dataset.state), null, { timeout: 60_000 });
      assert.equal(await job.getAttribute('data-state'), 'done', await job.locator('.job-text').textContent());
      assert.equal(await page.locator('#filter option').count(), 1, 'the filter trained with the removed clip is listed');

      // The job's own Worker read the removal before it sent the filter:
      // the job ran on after its clip was gone (the learner's own copies).
      const replies = await seen();
      const runId = await job.getAttribute('data-run-id');
      const removedAt = replies.findIndex((m) => m.slot === slot && m.type === 'clipRemoved' && m.clipId === ids[REMOVED_WALK]);
      const trainedAt = replies.findIndex((m) => m.slot === slot && m.type === 'trained' && m.jobId === runId);
      assert.ok(removedAt >= 0, `Worker ${slot}, which trains, was told: ${JSON.stringify(replies.filter((m) => m.type === 'clipRemoved'))}`);
      assert.ok(removedAt < trainedAt, `Worker ${slot} removed the clip (reply ${removedAt}) before the job ended (reply ${trainedAt})`);
      const told = replies.filter((m) => m.type === 'clipRemoved' && m.clipId === ids[REMOVED_WALK]).map((m) => m.slot).sort();
      assert.deepEqual(told, [...new Set([0, slot])].sort(), 'the page\'s Worker and the training one were told');

      const answers = await askEveryWorker(page, ids[REMOVED_WALK]);
      assert.ok(answers.length >= 2, JSON.stringify(answers));
      for (const a of answers) assert.equal(a.code, 'workspace.unknown_clip', `Worker ${a.slot} no longer has the clip`);
      const kept = await askEveryWorker(page, ids[NEUTRAL[0]]);
      assert.ok(kept.some((a) => a.slot === slot && a.code === 'applied'), `the clips left still apply on Worker ${slot}: ${JSON.stringify(kept)}`);
      // The later steps train quickly again.
      await page.locator('#preset').selectOption('unified');
      await page.locator('#gp-cycles').fill('15'); // the query's
      assert.deepEqual(errors, []);
    });

    test('the clip on show, with its prepared output, removed from the keyboard: preview, lists and focus move on', async () => {
      await page.locator('#apply-clip').selectOption({ label: `${WRONG} (test)` });
      await page.waitForFunction((name) => document.body.dataset.clip === name, WRONG);
      const applied = Number(await page.evaluate(() => document.body.dataset.applied ?? 0));
      await page.locator('#apply').click();
      await page.waitForFunction((n) => Number(document.body.dataset.applied ?? 0) > n && document.body.dataset.view === 'output', applied, { timeout: 20_000 });
      const before = (await seen()).length;

      await removeButton(WRONG).focus();
      await page.keyboard.press('Enter');
      assert.equal(await row(WRONG).count(), 0);
      // Focus: the next row's Remove (WRONG was last: the row before it).
      assert.equal(await page.evaluate(() => document.activeElement.getAttribute('aria-label')), `Remove ${TEST_CLIP}`);
      const state = await page.evaluate(() => {
        const app = globalThis.stylefilterApp;
        return {
          clip: document.body.dataset.clip,
          view: document.body.dataset.view,
          output: app.view.output,
          applyClip: document.getElementById('apply-clip').selectedOptions[0]?.textContent,
          options: [...document.getElementById('apply-clip').options].map((o) => o.textContent),
          trainingNames: [...app.clips.values()].map((c) => c.name),
        };
      });
      assert.equal(state.clip, TEST_CLIP, 'the next clip is on show');
      assert.equal(state.view, 'input');
      assert.equal(state.output, null, 'the removed clip\'s output is not shown');
      assert.equal(state.applyClip, `${TEST_CLIP} (test)`);
      assert.ok(!state.options.some((o) => o.startsWith(WRONG)), `the apply list forgot it: ${state.options}`);
      assert.ok(!state.trainingNames.includes(WRONG));
      await settle(page);
      assert.ok((await checkSkeletonPixels(page)).hasSkeleton, 'the next clip is drawn');
      assert.ok(await outputPixels(page) < MIN_OUTPUT_PIXELS, 'no output of the removed clip is drawn');

      await page.waitForFunction(({ n, id }) => globalThis.seen.slice(n).some((m) => m.type === 'clipRemoved' && m.clipId === id), { n: before, id: ids[WRONG] });
      const reply = (await seen()).slice(before).find((m) => m.type === 'clipRemoved' && m.clipId === ids[WRONG]);
      assert.deepEqual([reply.slot, reply.preparedDropped], [0, 1], 'Worker 0 dropped the prepared output with it');
      for (const a of await askEveryWorker(page, ids[WRONG])) assert.equal(a.code, 'workspace.unknown_clip', `Worker ${a.slot}`);
      assert.deepEqual(errors, []);
    });

    test('a clip removed while its output is prepared for it: the output on show goes too, nothing stale is drawn', async () => {
      // The pair on show: the test clip's output.
      await page.locator('#apply-clip').selectOption({ label: `${TEST_CLIP} (test)` });
      let applied = Number(await page.evaluate(() => document.body.dataset.applied ?? 0));
      await page.locator('#apply').click();
      await page.waitForFunction((n) => Number(document.body.dataset.applied ?? 0) > n && document.body.dataset.view === 'output', applied, { timeout: 20_000 });
      await settle(page);
      assert.ok(await outputPixels(page) >= MIN_OUTPUT_PIXELS, 'the output is drawn');
      await page.locator('#file-input').setInputFiles([file(LATE)]);
      await page.waitForFunction((name) => [...globalThis.stylefilterApp.clips.values()].some((c) => c.name === name && c.summary), LATE);
      const lateId = await page.evaluate((name) => [...globalThis.stylefilterApp.clips.values()].find((c) => c.name === name).id, LATE);
      // The Worker's prepare reply is held until the clip is gone. The new
      // pair is asked for the way the paper grid's α… and Map joints… do
      // (the apply clip set, Apply run), so the old output stays on show
      // while the new pair is prepared.
      await page.evaluate(() => {
        const { pool } = globalThis.stylefilterApp;
        const request = pool.request;
        let release;
        const gate = new Promise((resolve) => { release = resolve; });
        globalThis.heldPrepare = { sent: false, release, restore: () => { pool.request = request; } };
        pool.request = function (i, type, ...rest) {
          const reply = request.call(this, i, type, ...rest);
          if (type !== 'prepare') return reply;
          globalThis.heldPrepare.sent = true;
          return reply.then(async (msg) => { await gate; return msg; });
        };
      });
      applied = Number(await page.evaluate(() => document.body.dataset.applied ?? 0));
      await page.evaluate((id) => {
        document.getElementById('apply-clip').value = id;
        globalThis.stylefilterApp.applyNow();
      }, lateId);
      await page.waitForFunction(() => globalThis.heldPrepare.sent);
      assert.equal(await page.evaluate(() => document.body.dataset.view), 'output', 'the old output is on show meanwhile');
      await removeButton(LATE).click();
      assert.equal(await row(LATE).count(), 0);
      await page.evaluate(() => { globalThis.heldPrepare.release(); globalThis.heldPrepare.restore(); });
      // Applying ends (its line goes), with nothing shown for the gone clip.
      await page.waitForFunction(() => !/^Preparing/.test(document.getElementById('app-status').textContent));
      await settle(page);
      const state = await page.evaluate(() => ({
        clip: document.body.dataset.clip,
        view: document.body.dataset.view,
        output: globalThis.stylefilterApp.view.output,
        applied: Number(document.body.dataset.applied ?? 0),
      }));
      assert.deepEqual(state, { clip: TEST_CLIP, view: 'input', output: null, applied }, 'the input stays, no output');
      assert.ok(await outputPixels(page) < MIN_OUTPUT_PIXELS, 'no stale output is drawn');
      assert.ok((await checkSkeletonPixels(page)).hasSkeleton, 'the input is drawn');
      // Apply works again afterwards.
      await page.locator('#apply-clip').selectOption({ label: `${TEST_CLIP} (test)` });
      await page.locator('#apply').click();
      await page.waitForFunction((n) => Number(document.body.dataset.applied ?? 0) > n && document.body.dataset.view === 'output', applied, { timeout: 20_000 });
      assert.deepEqual(errors, []);
    });

    test('a retrain that needs a removed clip says so; Train trains the list as it is', async () => {
      const first = page.locator('#jobs li').first();
      await first.locator('.job-retrain').click();
      await page.waitForFunction(() => document.querySelector('#jobs li').dataset.state !== 'running', null, { timeout: 10_000 });
      assert.equal(await first.getAttribute('data-state'), 'failed');
      assert.equal(await first.getAttribute('data-code'), 'app.clip_removed');
      assert.match(await first.locator('.job-text').textContent(), new RegExp(`${REMOVED_WALK.replace(/\./g, '\\.')} was removed from the clip list`));
      assert.deepEqual(await page.evaluate((id) => globalThis.stylefilterApp.pool.slotsHolding(id), ids[REMOVED_WALK]), [], 'not sent again');

      await page.locator('#train').click();
      const second = page.locator('#jobs li').nth(1);
      const specs = await page.evaluate(() => [...globalThis.stylefilterApp.jobs.values()].at(-1).specs.map((s) => `${s.clip.name}:${s.role}`));
      assert.deepEqual(specs, [...NEUTRAL.map((n) => `${n}:neutral`), `${STYLED[0]}:styled`]);
      await page.waitForFunction(() => ['done', 'failed'].includes(document.querySelectorAll('#jobs li')[1]?.dataset.state), null, { timeout: 60_000 });
      assert.equal(await second.getAttribute('data-state'), 'done', await second.locator('.job-text').textContent());

      const applied = Number(await page.evaluate(() => document.body.dataset.applied));
      await page.locator('#apply').click();
      await page.waitForFunction((n) => Number(document.body.dataset.applied) > n, applied, { timeout: 20_000 });
      await settle(page);
      const out = await outputPixels(page);
      assert.ok(out > MIN_OUTPUT_PIXELS, `the clip left filters and draws (${out} output pixels)`);
      assert.deepEqual(errors, []);
    });

    test('a Worker restarted after a panic gets the clips it needs again, never a removed one', async () => {
      await page.evaluate(() => globalThis.stylefilterApp.pool.post(0, 'debugPanic'));
      await page.waitForFunction(() => document.body.dataset.workerRestarts === '1' && document.body.dataset.worker === 'ready', null, { timeout: 20_000 });
      // The export needs the clip and filter on the fresh Worker: the page re-sends them.
      const [bvh] = await Promise.all([page.waitForEvent('download', { timeout: 20_000 }), page.locator('#export-bvh').click()]);
      assert.match(bvh.suggestedFilename(), /^dataset-1_run_normal_001\.elderish\.bvh$/);
      for (const name of [REMOVED_WALK, WRONG]) {
        assert.deepEqual(await page.evaluate((id) => globalThis.stylefilterApp.pool.slotsHolding(id), ids[name]), [], name);
        for (const a of await askEveryWorker(page, ids[name])) assert.equal(a.code, 'workspace.unknown_clip', `${name} on Worker ${a.slot}`);
      }
      assert.deepEqual(errors, []);
    });

    test('Clear list asks first, then empties the list and the Workers; filters stay and new files load', async () => {
      const rows = await page.locator('#clip-rows tr').count();
      await page.locator('#clear-clips').click();
      assert.equal(await page.locator('#clear-confirm').isVisible(), true);
      assert.match(await page.locator('#clear-confirm').textContent(), new RegExp(`Remove all ${rows} clips from the list\\? Trained filters stay\\.`));
      assert.equal(await page.evaluate(() => document.activeElement.id), 'clear-confirm-no', 'the safe answer has the focus');
      await page.keyboard.press('Enter');
      assert.equal(await page.locator('#clip-rows tr').count(), rows, 'Keep keeps the list');
      assert.equal(await page.evaluate(() => document.activeElement.id), 'clear-clips');

      await page.locator('#clear-clips').click();
      await page.locator('#clear-confirm-yes').click();
      assert.equal(await page.locator('#clip-rows tr').count(), 0);
      const state = await page.evaluate(() => ({ ...document.body.dataset, focus: document.activeElement.id, filters: document.getElementById('filter').options.length, controls: document.getElementById('clip-list-controls').hidden }));
      assert.equal(state.clipsLoaded, '0');
      assert.equal(state.clip, undefined, 'no clip on show');
      assert.equal(state.filters, 2, 'both trained filters stay');
      assert.equal(state.focus, 'drop', 'focus goes where new files come in');
      assert.equal(state.controls, true, 'no Clear list for an empty list');
      await settle(page);
      const pixels = await checkSkeletonPixels(page);
      assert.equal(pixels.hasSkeleton, false, `the preview is empty (${pixels.skeleton} skeleton pixels)`);
      for (const name of [NEUTRAL[0], TEST_CLIP]) {
        for (const a of await askEveryWorker(page, ids[name])) assert.equal(a.code, 'workspace.unknown_clip', `${name} on Worker ${a.slot}`);
      }

      // The emptied list takes files again; a kept filter applies to them.
      await page.locator('#file-input').setInputFiles([file(TEST_CLIP)]);
      await page.waitForFunction(() => document.body.dataset.clipsLoaded === '1', null, { timeout: 20_000 });
      const applied = Number(await page.evaluate(() => document.body.dataset.applied));
      await page.locator('#apply').click();
      await page.waitForFunction((n) => Number(document.body.dataset.applied) > n, applied, { timeout: 20_000 });
      await settle(page);
      assert.ok((await checkSkeletonPixels(page)).hasSkeleton, 'the new clip is drawn');
      assert.ok(await outputPixels(page) > MIN_OUTPUT_PIXELS, 'and filtered by a filter kept through the clear');
      assert.deepEqual(errors, []);
      await page.close();
    });
  });
}
