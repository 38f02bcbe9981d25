// "Reproduce the paper": the six filters trained with the paper's method
// on the real dataset walks (served by scripts/serve.mjs under /dataset/),
// applied to six test contents. The long run goes on WebGL2; WebGPU checks
// that the view opens. No console errors on either.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { DATASET_DIR } from '../../scripts/serve.mjs';
import { checkSkeletonPixels, countColors, decodePng, nativeBin, OUTPUT_COLORS, openPage, skipWithoutShared, useServedBrowser, waitForFrames } from './harness.mjs';

// The run is the paper's method in full (six filters, 36 cells). Measured
// on this 2-core machine while five other builds ran (load average 15-20):
// 91 s to 204 s; the timeout leaves room for such a loaded machine.
const RUN_TIMEOUT_MS = 420_000;

describe('paper grid on webgl2 (full run)', { skip: skipWithoutShared('the paper grid run', DATASET_DIR) }, () => {
  const live = useServedBrowser('webgl2');

  test('the grid fills: 36 pictures, closures where a styled take exists, open and export work', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=webgl2&paper=run&dataset=${live.base}dataset/`);
    await waitForFrames(page, 3);
    await page.waitForFunction(
      () => document.body.dataset.paper === 'done' || document.body.dataset.error,
      null,
      { timeout: RUN_TIMEOUT_MS, polling: 500 },
    );
    const state = await page.evaluate(() => ({ ...document.body.dataset, banner: document.getElementById('banner').textContent }));
    assert.equal(state.error, undefined, `banner: ${state.banner}`);
    console.log(`paper grid: ${state.paperCells} cells in ${state.paperSecs} s; slowest worker ${state.paperTiming} (${await page.locator('#paper-status').textContent()})`);
    assert.equal(await page.locator('#paper-file-errors li').count(), 0);

    const cells = await page.locator('#paper-grid td.cell').evaluateAll((tds) => tds.map((td) => ({
      attribute: td.dataset.attribute,
      content: td.dataset.content,
      state: td.dataset.state,
      error: td.querySelector('.cell-error')?.textContent ?? null,
      imageLoaded: (td.querySelector('img.thumb')?.naturalWidth ?? 0) > 0,
      closure: td.querySelector('.closure')?.dataset.closure ?? null,
      closureText: td.querySelector('.closure')?.textContent ?? null,
    })));
    assert.equal(cells.length, 36);
    for (const c of cells) {
      assert.equal(c.state, 'done', `${c.attribute} x ${c.content}: ${c.error}`);
      assert.ok(c.imageLoaded, `${c.attribute} x ${c.content}: thumbnail`);
      const hasStyled = !['kick', 'dance-short'].includes(c.content);
      if (hasStyled) {
        assert.ok(Number.isFinite(Number(c.closure)), `${c.attribute} x ${c.content}: ${c.closureText}`);
      } else {
        assert.equal(c.closure, null);
        assert.equal(c.closureText, 'no styled take');
      }
    }
    // The thumbnails are drawn: output-coloured strokes in the grid.
    const grid = decodePng(await page.locator('#paper-grid').screenshot());
    const outputPixels = countColors(grid, OUTPUT_COLORS);
    assert.ok(outputPixels > 36 * 20, `output strokes in the grid: ${outputPixels}`);
    // The grid (about 1,080 px) scrolls inside its section: the 1,000 px
    // window does not scroll sideways.
    const widths = await page.evaluate(() => ({ page: document.documentElement.scrollWidth, window: document.documentElement.clientWidth }));
    assert.ok(widths.page <= widths.window, `page ${widths.page} px wide in a ${widths.window} px window`);

    // Open one cell in the main preview: input and output both drawn.
    const cell = page.locator('#paper-grid td.cell[data-attribute="elderish"][data-content="run"]');
    await cell.locator('button.open').click();
    await page.waitForFunction(() => document.body.dataset.output === 'elderish|run');
    assert.equal(await page.evaluate(() => document.body.dataset.clip), 'dataset-1_run_normal_001.bvh');
    // The app's panel says what is on show and what its α acts on.
    assert.match(await page.locator('#app-status').textContent(), /^Showing the grid's elderish filter on dataset-1_run_normal_001\.bvh; α, speed and show act on/);
    const drawn = Number(await page.evaluate(() => document.body.dataset.framesDrawn));
    await waitForFrames(page, drawn + 3);
    assert.ok((await checkSkeletonPixels(page)).hasSkeleton, 'the input is drawn');

    // Export the cell's filtered clip as BVH.
    const [download] = await Promise.all([page.waitForEvent('download'), cell.locator('button.export-bvh').click()]);
    assert.equal(download.suggestedFilename(), 'run_elderish.bvh');
    const text = await (await download.createReadStream()).toArray().then((chunks) => Buffer.concat(chunks).toString('utf8'));
    assert.match(text, /^HIERARCHY\n/);
    assert.match(text, /\nMOTION\nFrames: \d+\nFrame Time: /);
    // The cell's closure is the closure of that output: the CLI's evaluate,
    // run on the exported file against the dataset's styled take, gives the
    // same number (to the BVH text's rounding), so the grid shows a real
    // measurement, not merely a finite one.
    const shown = Number(cells.find((c) => c.attribute === 'elderish' && c.content === 'run').closure);
    const tmp = mkdtempSync(join(tmpdir(), 'sf-paper-'));
    try {
      const exported = join(tmp, 'run_elderish.bvh');
      writeFileSync(exported, text);
      const json = JSON.parse(execFileSync(nativeBin(), ['evaluate', '--input', join(DATASET_DIR, 'dataset-1_run_normal_001.bvh'),
        '--filtered', exported, '--styled', join(DATASET_DIR, 'dataset-1_run_old_001.bvh'), '--json'], { encoding: 'utf8' }));
      const cli = json.rotation_deg?.closure;
      assert.ok(Number.isFinite(cli), `CLI evaluate gave ${JSON.stringify(json).slice(0, 200)}`);
      assert.ok(Math.abs(cli - shown) < 1e-3, `grid closure ${shown} vs CLI evaluate of the exported clip ${cli}`);
    } finally {
      rmSync(tmp, { recursive: true, force: true });
    }

    // α… takes the cell's filter and input clip into the app panel, where
    // α moves the output and Export writes it.
    // The grid's Open above already left view, clip and an α on the body:
    // only a new apply (the `applied` count) is the app panel's own.
    const appliedBefore = await page.evaluate(() => Number(document.body.dataset.applied ?? 0));
    await cell.locator('button.to-app').click();
    await page.waitForFunction((before) => Number(document.body.dataset.applied ?? 0) > before
      && document.body.dataset.view === 'output' && document.body.dataset.clip === 'dataset-1_run_normal_001.bvh', appliedBefore, { timeout: 30_000 });
    assert.equal(await page.locator('#filter option:checked').textContent(), 'elderish (paper grid)');
    assert.equal(await page.locator('#apply-clip option:checked').textContent(), 'dataset-1_run_normal_001.bvh (test)');
    const atOne = await page.evaluate(() => document.body.dataset.outputChecksum);
    await page.locator('#alpha').fill('0.5');
    await page.waitForFunction(() => document.body.dataset.outputAlpha === '0.5');
    assert.notEqual(await page.evaluate(() => document.body.dataset.outputChecksum), atOne, 'α moves the output');
    const [appBvh] = await Promise.all([page.waitForEvent('download'), page.locator('#export-bvh').click()]);
    assert.equal(appBvh.suggestedFilename(), 'dataset-1_run_normal_001.elderish.bvh');
    // Taken again: the listed clip is reused, not fetched and listed twice.
    const clipRows = await page.locator('#clip-rows tr').count();
    const applied = Number(await page.evaluate(() => document.body.dataset.applied));
    await cell.locator('button.to-app').click();
    await page.waitForFunction((n) => Number(document.body.dataset.applied) > n, applied, { timeout: 30_000 });
    assert.equal(await page.locator('#clip-rows tr').count(), clipRows);

    // The grid becomes the paper's questionnaire: the designer opens with
    // its 42 stimuli, filters carried as share links, inputs as dataset URLs.
    await page.click('#paper-study:not([disabled])');
    await page.waitForFunction(() => document.body.dataset.paperStudy === 'ready' || document.body.dataset.error);
    const href = await page.getAttribute('#paper-study-link', 'href');
    assert.match(href, /study\.html#design&s=sfs2\./);
    const { page: designer, errors: designerErrors } = await openPage(live.browser.context, href);
    await designer.waitForFunction(() => document.body.dataset.designFrom === 'link' || document.body.dataset.error);
    assert.equal(await designer.evaluate(() => document.body.dataset.stimuli), '42');
    const rows = await designer.locator('#design-stimuli tbody tr').count();
    assert.equal(rows, 42, 'every stimulus is listed for editing');
    await designer.click('#make-link');
    await designer.waitForFunction(() => document.body.dataset.link === 'ready');
    assert.match(await designer.inputValue('#study-link'), /study\.html#s=sfs2\./);
    assert.deepEqual(designerErrors, []);
    assert.deepEqual(errors, []);
  });
});

describe('paper grid on webgpu (the view opens)', () => {
  const live = useServedBrowser('webgpu');

  test('the grid shows six filters by six test motions, waiting to run', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=webgpu`);
    const state = await waitForFrames(page, 3);
    assert.equal(state.error, undefined, `banner: ${state.banner}`);
    assert.equal(state.paper, 'idle');
    assert.equal(await page.locator('#paper-grid td.cell').count(), 36);
    assert.equal(await page.locator('#paper-grid td.cell[data-state="pending"]').count(), 36);
    const heads = await page.locator('#paper-grid tr th').allTextContents();
    for (const word of ['masculine', 'feminine', 'elderish', 'childish', 'sad-looking', 'happy-looking', 'run', 'kick']) {
      assert.ok(heads.some((h) => h.includes(word)), `${word} in ${heads}`);
    }
    assert.ok(await page.locator('#paper-run').isEnabled());
    assert.match(await page.locator('#paper .licence').textContent(), /CC BY-NC 4\.0/);
    assert.deepEqual(errors, []);
  });

  test('a dataset folder that is not there: the status counts the failed cells, each missing file listed once', async () => {
    const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=webgpu&nodemo=1&dataset=${live.base}nowhere/`);
    await page.waitForSelector('#paper-run');
    await page.click('#paper-run');
    await page.waitForFunction(() => document.body.dataset.paper === 'done', null, { timeout: 20_000 });
    assert.equal(await page.locator('#paper-grid td.cell[data-state="failed"]').count(), 36);
    const listed = await page.locator('#paper-file-errors li').allTextContents();
    const names = listed.map((t) => t.split(':')[0]);
    assert.equal(new Set(names).size, names.length, `each file once: ${names.join(', ')}`);
    assert.ok(names.length > 0 && listed.every((t) => /HTTP 404/.test(t)), listed[0]);
    assert.match(await page.locator('#paper-status').textContent(),
      new RegExp(`^0 / 36 cells in [\\d.]+ s on \\d worker\\(s\\) · 36 failed \\(${names.length} dataset files could not be read: listed above the grid\\)$`));
    assert.equal(await page.evaluate(() => document.body.dataset.paperFailed), '36');
    // Nothing was made: no filter to export, no grid to make a study of.
    assert.equal(await page.locator('#paper-grid button.export-filter:enabled').count(), 0);
    assert.equal(await page.locator('#paper-study').isDisabled(), true);
    // The browser logs each refused fetch itself; nothing else may be logged.
    assert.deepEqual(errors.filter((e) => !/404|Failed to load resource/.test(e)), []);
  });
});
