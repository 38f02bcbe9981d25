// The browser bench page (www/bench.html) and the native CLI bench time the
// same suite (src/app/bench_suite.rs) on the same files, in one run: this test
// prints both and the wasm/native ratio of each workload. No timed
// assertions (figures depend on the machine); only that every figure is a
// finite positive number and both sides ran the same workloads.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFile } from 'node:child_process';
import { promisify } from 'node:util';
import { nativeBin, openPage, skipWithoutShared, useServedBrowser } from './harness.mjs';
import { DATASET_DIR } from '../../scripts/serve.mjs';

const run = promisify(execFile);
// CI default: each workload timed as three separate calls on both sides,
// the first cold (no warm-up run), the fastest kept: usually a later call,
// warmed by the ones before (training takes about a second per call; one
// cold call alone swung the training ratio from 1.37 to 1.73 between
// runs). BENCH_CALLS=<n> changes the count; BENCH_COLD=0 with
// BENCH_MIN_SECS=<s> gives warmed, repeated figures instead.
const COLD = process.env.BENCH_COLD !== '0';
const CALLS = Math.max(1, Math.floor(Number(process.env.BENCH_CALLS ?? 3)) || 3);
const MIN_SECS = Number(process.env.BENCH_MIN_SECS ?? 0.3);

// The native side is the harness's nativeBin(): in scripts/test.sh the
// test-profile CLI `cargo test` built, which proves both sides run the same
// workloads; its ratios are not release ratios. scripts/bench-web.sh
// builds the release CLI and the release wasm and runs this file with
// STYLEFILTER_BIN set: those are the figures to quote.
const NATIVE_LABEL = process.env.STYLEFILTER_BIN ? `native CLI ${process.env.STYLEFILTER_BIN}` : 'native test-profile CLI (not release ratios: scripts/bench-web.sh gives those)';

const skip = skipWithoutShared('the bench comparison', DATASET_DIR);
// Only when the test runs: a skipped file starts no server or browser.
const live = skip ? null : useServedBrowser('webgl2');

function checkFigures(side, results) {
  assert.ok(results.length >= 8, `${side}: only ${results.length} workloads`);
  for (const r of results) {
    assert.equal(r.error, null, `${side} ${r.name} failed: ${r.error}`);
    assert.ok(Number.isFinite(r.secs_per_iter) && r.secs_per_iter > 0, `${side} ${r.name}: ${r.secs_per_iter}`);
    assert.ok(r.iterations >= 1, `${side} ${r.name}: ${r.iterations} iterations`);
    if (r.throughput_mb_per_s !== null) {
      assert.ok(Number.isFinite(r.throughput_mb_per_s) && r.throughput_mb_per_s > 0, `${side} ${r.name} MB/s`);
    }
  }
}

test('bench page and native CLI time the same workloads; prints wasm/native ratios', { skip }, async () => {
  const bin = nativeBin();
  const { page, errors } = await openPage(live.browser.context, `${live.base}www/bench.html?dataset=/dataset/&min_secs=${MIN_SECS}${COLD ? `&cold=${CALLS}` : ''}`);
  await page.waitForFunction(() => document.body.dataset.bench === 'done' || document.body.dataset.error, null, {
    timeout: 240_000,
  });
  const state = await page.evaluate(() => ({
    error: document.body.dataset.error,
    banner: document.getElementById('banner').textContent,
    figures: window.benchFigures,
    rows: document.querySelectorAll('#figures tbody tr').length,
  }));
  assert.equal(state.error, undefined, `bench page: ${state.banner}`);
  const wasm = state.figures.results;
  checkFigures('wasm', wasm);
  assert.equal(state.rows, wasm.length, 'one table row per figure');
  assert.ok(state.figures.setupSecs > 0);

  // Same folder as the page's /dataset/ route: same largest file, same walks.
  const { stdout } = await run(bin, ['bench', '--json', '--data', DATASET_DIR, '--min-secs', String(MIN_SECS), ...(COLD ? ['--cold', String(CALLS)] : [])], {
    maxBuffer: 1 << 20,
  });
  const nativeReport = JSON.parse(stdout);
  assert.ok(nativeReport.input.endsWith('dataset-1_dance-short_normal_001.bvh'), nativeReport.input);
  const native = nativeReport.results;
  checkFigures('native', native);
  assert.deepEqual(wasm.map((r) => r.name), native.map((r) => r.name));

  const lines = [`wasm (Chromium Worker, setup ${state.figures.setupSecs.toFixed(2)} s) vs ${NATIVE_LABEL}, ${COLD ? `fastest of ${CALLS} calls, no warm-up (slowest in brackets)` : `warm-up then min ${MIN_SECS} s each`}:`];
  lines.push(`${'workload'.padEnd(30)} ${'wasm ms'.padStart(22)} ${'native ms'.padStart(22)} ${'wasm/native'.padStart(12)}`);
  const ms = (r) => (r.secs_per_iter * 1e3).toFixed(3) + (r.slowest_secs == null ? '' : ` (${(r.slowest_secs * 1e3).toFixed(1)})`);
  for (let i = 0; i < wasm.length; i++) {
    const ratio = wasm[i].secs_per_iter / native[i].secs_per_iter;
    lines.push(`${wasm[i].name.padEnd(30)} ${ms(wasm[i]).padStart(22)} ${ms(native[i]).padStart(22)} ${ratio.toFixed(2).padStart(12)}`);
  }
  console.log(lines.join('\n'));
  assert.deepEqual(errors, []);
});
