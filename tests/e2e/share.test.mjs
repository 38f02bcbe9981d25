// Share links in the page (issue 6): a filter trained from the dataset in
// one browser profile is shared as an exact #f= link, a compact QR-sized
// #f= link and a #r= recipe link; a fresh profile opening the exact link
// filters the same dropped clip to the same output, and opening the
// compact link to within 0.5° RMS joint rotation of it; the compact and
// recipe QR codes decode (jsQR) back to their links;
// a fresh profile opening the recipe retrains to bit-identical filter
// bytes from the local dataset (scripts/serve.mjs /dataset/); a clip with
// another skeleton is mapped by alias (Stop and Go on, prompts in turn); a hostile link
// shows its message as text and the page keeps working. The steps share
// the sender's state, in order. WebGL2 (the GPU plays no part in sharing)
// plus one WebGPU smoke check.
import { after, before, describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import jsQR from 'jsqr';
import { checkSkeletonPixels, launch, openPage, outputPixels, skipWithoutShared, useServedBrowser } from './harness.mjs';
import { DATASET_DIR, REPO_ROOT } from '../../scripts/serve.mjs';

const DIALECTS = join(REPO_ROOT, '..', 'shared', 'data', 'bvh-dialects');
const DIALECT = 'bvh-python_test_mocapbank.bvh'; // Collar/Hip/Knee names, no spine or toes
const TEST_CLIP = 'dataset-1_run_normal_001.bvh';
// A version-1 link kept in the repository (src/codec tests read it too).
const TINY_LINK = readFileSync(join(REPO_ROOT, 'tests', 'share_vectors', 'v1_tiny.link'), 'utf8').trim();
// The dataset button loads every walk; one attribute trains (the others
// become test clips) so the step stays short. 15 GP cycles: quick, and
// sharing does not depend on how well the filter is trained.
const OTHER_STYLES = ['masculinity', 'feminine', 'childish', 'sad', 'happy'];
const GP_CYCLES = 15;
// The exact link re-solves the same GP weights from the same table: the
// outputs agree to rounding (measured: identical f32 frames); 1e-6 rad / cm.
const OUTPUT_TOLERANCE = 1e-6;
const MIN_OUTPUT_PIXELS = 150;
// The compact form's promise (codec::QR_FORM_MAX_RMS_DEG): within 0.5° RMS
// joint rotation of the exact filter's output (measured on the dataset
// walks: 0.12-0.37° worst over every test content).
const COMPACT_MAX_RMS_DEG = 0.5;

/**
 * RMS over frames and rotating joints of the geodesic angle, in degrees,
 * between two outputs' local joint rotations: the frames are the clip's
 * channel values (rotations in radians, Euler, intrinsic in the joint's
 * declared channel order), as codec::fidelity::rotation_gap measures.
 */
function rotationRmsDeg(skeletonJson, a, b) {
  const { joints } = JSON.parse(skeletonJson);
  const width = joints.reduce((n, j) => n + j.channels.length, 0);
  const axes = { Xrotation: [1, 0, 0], Yrotation: [0, 1, 0], Zrotation: [0, 0, 1] };
  const mul = ([w1, x1, y1, z1], [w2, x2, y2, z2]) => [
    w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
    w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
    w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
    w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
  ];
  const rotation = (frames, f, joint) => {
    let q = [1, 0, 0, 0];
    joint.channels.forEach((c, k) => {
      if (!axes[c]) return;
      const half = frames[f * width + joint.first_channel + k] / 2;
      const s = Math.sin(half);
      q = mul(q, [Math.cos(half), ...axes[c].map((v) => v * s)]);
    });
    return q;
  };
  const rotating = joints.filter((j) => j.channels.some((c) => axes[c]));
  let sum = 0;
  let n = 0;
  for (let f = 0; f < a.length / width; f++) {
    for (const j of rotating) {
      const [p, q] = [rotation(a, f, j), rotation(b, f, j)];
      const dot = Math.abs(p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]);
      const angle = 2 * Math.acos(Math.min(1, dot / Math.hypot(...p) / Math.hypot(...q)));
      sum += angle * angle;
      n += 1;
    }
  }
  return Math.sqrt(sum / n) * 180 / Math.PI;
}

async function settle(page, n = 3) {
  const drawn = Number(await page.evaluate(() => document.body.dataset.framesDrawn));
  await page.waitForFunction((m) => Number(document.body.dataset.framesDrawn) >= m, drawn + n);
}

/** A synthetic drop of files fetched by the page, as a drag from the desktop. */
async function drop(page, files) {
  await page.evaluate(async (list) => {
    const transfer = new DataTransfer();
    for (const { name, url, text } of list) {
      const bytes = text !== undefined ? new TextEncoder().encode(text) : await (await fetch(url)).arrayBuffer();
      transfer.items.add(new File([bytes], name));
    }
    document.getElementById('drop').dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, bubbles: true, cancelable: true }));
  }, files);
}

const outputFrames = (page) => page.evaluate(() => Array.from(globalThis.stylefilterApp.view.output.frames));
const outputSkeleton = (page) => page.evaluate(() => globalThis.stylefilterApp.view.output.skeletonJson);
const filterSha = (page, id) => page.evaluate(async (filterId) => {
  const filter = globalThis.stylefilterApp.filters.get(filterId);
  const digest = await crypto.subtle.digest('SHA-256', filter.bytes);
  return [...new Uint8Array(digest)].map((b) => b.toString(16).padStart(2, '0')).join('');
}, id);
const sha = (buffer) => createHash('sha256').update(buffer).digest('hex');
/** The link opened on WebGL2: the backend knob goes before the fragment. */
const onWebgl2 = (link) => link.replace('#', '?backend=webgl2#');

const skip = skipWithoutShared('the share suite', DATASET_DIR, DIALECTS);

describe('share links', { skip }, () => {
  const live = useServedBrowser('webgl2');
  let page, errors;
  const sent = {};

  const row = (p, name) => p.locator(`#clip-rows tr:has(td.name:text-is("${name}"))`);

  test('a filter trained from the dataset offers its exact link, a compact link with a QR code, length, copy, file and a recipe link', async () => {
    ({ page, errors } = await openPage(live.browser.context, `${live.base}?backend=webgl2&nodemo=1&gpCycles=${GP_CYCLES}&dataset=${live.base}dataset/`));
    await live.browser.context.grantPermissions(['clipboard-read', 'clipboard-write'], { origin: live.base });
    await page.waitForFunction(() => document.body.dataset.worker === 'ready');
    await page.locator('#dataset-load').click();
    await page.waitForFunction(() => /clips loaded|HTTP|failed/.test(document.getElementById('dataset-status').textContent), null, { timeout: 20_000 });
    const total = Number((await page.locator('#dataset-status').textContent()).split(' ')[0]);
    await page.waitForFunction((n) => Number(document.body.dataset.clipsLoaded) === n, total, { timeout: 20_000 });
    for (const style of OTHER_STYLES) {
      for (const take of ['001', '002']) await row(page, `dataset-1_walk_${style}_${take}.bvh`).locator('.role-select').selectOption('test');
    }
    // The unified preset: its exact link is past a QR code and it has a
    // compact form (the carry default's fits a QR code as it is).
    await page.locator('#preset').selectOption('unified');
    await page.locator('#train').click();
    const job = page.locator('#jobs li').first();
    await page.waitForFunction(() => ['done', 'failed'].includes(document.querySelector('#jobs li')?.dataset.state), null, { timeout: 30_000 });
    assert.equal(await job.getAttribute('data-state'), 'done', await job.locator('.job-text').textContent());
    assert.equal(await page.locator('#jobs li').count(), 1, 'one attribute, one job');

    await page.locator('#apply-clip').selectOption({ label: `${TEST_CLIP} (test)` });
    await page.locator('#apply').click();
    await page.waitForFunction(() => document.body.dataset.view === 'output', null, { timeout: 15_000 });
    sent.frames = await outputFrames(page);
    sent.skeleton = await outputSkeleton(page);
    sent.sha = await filterSha(page, 'f-j1');

    await job.locator('.share-open').click();
    const filterBlock = job.locator('.share-filter');
    sent.link = await filterBlock.locator('.share-text').inputValue();
    assert.match(sent.link, new RegExp(`^${live.base.replace(/[.]/g, '\\.')}#f=[A-Za-z0-9_-]+$`));
    const bytes = Number(await filterBlock.getAttribute('data-bytes'));
    assert.equal(bytes, Buffer.byteLength(sent.link));
    assert.equal(await filterBlock.locator('.share-head').textContent(), `Exact filter link (bit for bit this filter): ${bytes.toLocaleString('en')} bytes`);
    // The exact filter of four dataset walks does not fit a QR code (2,953 bytes).
    assert.ok(bytes > 2953, `${bytes} bytes`);
    assert.equal(await filterBlock.locator('.share-qr').count(), 0);
    assert.match(await filterBlock.locator('.share-too-long').textContent(), /Too long for a QR code \(at most 2,953 bytes\): the compact link above has one/);

    // Trained under the unified preset's noise floor (gpCycles 15 too), the
    // filter has a compact QR-sized form, offered above the exact link.
    const compactBlock = job.locator('.share-compact');
    sent.compact = await compactBlock.locator('.share-text').inputValue();
    assert.match(sent.compact, new RegExp(`^${live.base.replace(/[.]/g, '\\.')}#f=[A-Za-z0-9_-]+$`));
    assert.notEqual(sent.compact, sent.link);
    const compactBytes = Number(await compactBlock.getAttribute('data-bytes'));
    assert.equal(compactBytes, Buffer.byteLength(sent.compact));
    assert.ok(compactBytes <= 2953, `compact link ${compactBytes} bytes`);
    assert.equal(await compactBlock.locator('.share-head').textContent(), `Compact link: ${compactBytes.toLocaleString('en')} bytes`);
    assert.match(await compactBlock.locator('.share-fidelity').textContent(), /^compact: within 0\.5° RMS joint rotation of this filter/);
    assert.equal(await compactBlock.locator('.share-qr').count(), 1);
    assert.equal(await compactBlock.locator('.share-too-long').count(), 0);
    const [download] = await Promise.all([page.waitForEvent('download'), filterBlock.locator('.share-download').click()]);
    assert.equal(download.suggestedFilename(), 'elderish.filter.json');
    assert.equal(sha(readFileSync(await download.path())), sent.sha, 'the offered file is the filter');

    await filterBlock.locator('.share-copy').click();
    await page.waitForFunction(() => document.querySelector('.share-filter .share-copied').dataset.copied);
    assert.equal(await filterBlock.locator('.share-copied').getAttribute('data-copied'), 'clipboard');
    assert.equal(await page.evaluate(() => navigator.clipboard.readText()), sent.link);

    const recipeBlock = job.locator('.share-recipe');
    sent.recipe = await recipeBlock.locator('.share-text').inputValue();
    const recipeBytes = Number(await recipeBlock.getAttribute('data-bytes'));
    assert.ok(recipeBytes < 500, `recipe link ${recipeBytes} bytes`);
    console.log(`# filter link ${bytes} bytes, compact link ${compactBytes} bytes, recipe link ${recipeBytes} bytes`);
    assert.deepEqual(errors, []);
  });

  test('the compact and recipe links\' QR codes, drawn from the page\'s SVG, decode back to their links', async () => {
    for (const [block, link] of [['.share-compact', sent.compact], ['.share-recipe', sent.recipe]]) {
      const image = await page.evaluate(async (selector) => {
        const img = document.querySelector(`${selector} .share-qr`);
        await img.decode();
        const canvas = document.createElement('canvas');
        canvas.width = img.naturalWidth;
        canvas.height = img.naturalHeight;
        const ctx = canvas.getContext('2d');
        ctx.drawImage(img, 0, 0);
        const { data, width, height } = ctx.getImageData(0, 0, canvas.width, canvas.height);
        // The code is black on white: one channel, as a binary string, is
        // a quarter of the RGBA and crosses to Node far faster than an array.
        let red = '';
        for (let i = 0; i < data.length; i += 4) red += String.fromCharCode(data[i]);
        return { red: btoa(red), width, height };
      }, block);
      assert.ok(image.width >= 100, `${block}: ${image.width} px`);
      const red = Buffer.from(image.red, 'base64');
      const rgba = new Uint8ClampedArray(red.length * 4);
      for (let i = 0; i < red.length; i++) rgba.fill(red[i], 4 * i, 4 * i + 3).fill(255, 4 * i + 3, 4 * i + 4);
      const code = jsQR(rgba, image.width, image.height);
      assert.ok(code, `jsQR finds the ${block} QR code`);
      assert.equal(code.data, link, block);
    }
  });

  describe('opened in a fresh profile', () => {
    let receiver, rpage, rerrors;

    before(async () => {
      receiver = await launch('webgl2');
    });

    after(async () => {
      await receiver?.close();
    });

    test('the filter link lists the filter, and the same dropped clip gives the same output', async () => {
      ({ page: rpage, errors: rerrors } = await openPage(receiver.context, onWebgl2(sent.link)));
      await rpage.waitForFunction(() => document.body.dataset.sharedFilter || document.querySelector('#share-status').dataset.code, null, { timeout: 20_000 });
      assert.equal(await rpage.evaluate(() => document.body.dataset.sharedFilter), 'elderish', await rpage.locator('#share-status').textContent());
      const listing = await rpage.locator('#shared-filter').textContent();
      assert.match(listing, /Shared filter: elderish/);
      assert.match(listing, /preset unified; trained on 4 clips/);
      assert.match(listing, /dataset-1_walk_old_001\.bvh \(styled:elderish\)/);
      assert.match(listing, /motion root Hips and 20 joints: Spine, Chest, .*Toes_R/);
      assert.equal(await rpage.evaluate(() => document.body.dataset.demo), undefined, 'no demo training');
      // Nothing to play yet: the transport is disabled, not offering Pause.
      await rpage.waitForSelector('#play:disabled', { timeout: 20_000 });
      assert.equal(await rpage.locator('#scrub').isDisabled(), true);
      await drop(rpage, [{ name: TEST_CLIP, url: `${live.base}dataset/${TEST_CLIP}` }]);
      await rpage.waitForFunction(() => document.body.dataset.view === 'output' || document.querySelector('#app-status').dataset.code, null, { timeout: 20_000 });
      assert.equal(await rpage.evaluate(() => document.body.dataset.view), 'output', await rpage.locator('#app-status').textContent());
      await rpage.waitForSelector('#play:enabled', { timeout: 5_000 });
      const got = await outputFrames(rpage);
      assert.equal(got.length, sent.frames.length);
      let worst = 0;
      for (let i = 0; i < got.length; i++) worst = Math.max(worst, Math.abs(got[i] - sent.frames[i]));
      console.log(`# received filter: largest output difference ${worst}`);
      assert.ok(worst <= OUTPUT_TOLERANCE, `largest output difference ${worst}`);
      await settle(rpage);
      assert.ok((await checkSkeletonPixels(rpage)).hasSkeleton, 'input drawn');
      assert.ok(await outputPixels(rpage) > MIN_OUTPUT_PIXELS, 'output drawn');
      assert.deepEqual(rerrors, []);
    });

    // Issue 19: a link of a filter with posture and parts set carries them,
    // and the page that opens it shows its controls as they were set.
    test('a link shared with posture and parts set opens with the controls as set; the output follows them', async () => {
      const shaped = await page.evaluate(async () => {
        const wasm = await import('/pkg/stylefilter.js');
        const app = globalThis.stylefilterApp;
        const filter = app.filters.get(document.getElementById('filter').value);
        const shaping = JSON.stringify({ strengths: { posture: 0.4, dynamics: 1.3 }, parts: { legs: 1, spineHead: 1, leftArm: 1, rightArm: 0 } });
        const bytes = wasm.filterWithShaping('f.filter.json', new Uint8Array(filter.bytes), shaping);
        return wasm.shareFilterLink('f.filter.json', bytes, location.href).link;
      });
      assert.notEqual(shaped, sent.link, 'the stored strengths change the link');
      const opened = await openPage(receiver.context, onWebgl2(shaped));
      const p = opened.page;
      await p.waitForFunction(() => document.body.dataset.sharedFilter, null, { timeout: 20_000 });
      await drop(p, [{ name: TEST_CLIP, url: `${live.base}dataset/${TEST_CLIP}` }]);
      await p.waitForFunction(() => document.body.dataset.view === 'output', null, { timeout: 20_000 });
      assert.equal(await p.locator('#posture').inputValue(), '0.4');
      assert.equal(await p.locator('#dynamics').inputValue(), '1.3');
      assert.equal(await p.locator('#part-right-arm').isChecked(), false);
      assert.equal(await p.locator('#part-left-arm').isChecked(), true);
      const got = await outputFrames(p);
      let worst = 0;
      for (let i = 0; i < got.length; i++) worst = Math.max(worst, Math.abs(got[i] - sent.frames[i]));
      assert.ok(worst > 1e-3, `the shaped filter gives other frames than the plain one (${worst})`);
      assert.deepEqual(opened.errors, []);
      await p.close();
    });

    test('a link from before links held strengths (the frozen v1 vector) still opens', async () => {
      const opened = await openPage(receiver.context, `${live.base}?backend=webgl2#f=${TINY_LINK.split('#f=')[1]}`);
      const p = opened.page;
      await p.waitForFunction(() => document.body.dataset.sharedFilter || document.body.dataset.shareError, null, { timeout: 20_000 });
      assert.ok(await p.evaluate(() => document.body.dataset.sharedFilter), await p.locator('#share-status').textContent());
      assert.equal(await p.evaluate(() => document.body.dataset.shareError), undefined);
      assert.deepEqual(opened.errors, []);
      await p.close();
    });

    test('clips with another skeleton are mapped by alias and asked in turn: Stop leaves one, Go on filters the other', async () => {
      const text = readFileSync(join(DIALECTS, DIALECT), 'utf8');
      const copy = DIALECT.replace('.bvh', '_copy.bvh');
      const applied = Number(await rpage.evaluate(() => document.body.dataset.applied));
      // Dropped together: the second prompt waits for the first answer.
      await drop(rpage, [{ name: DIALECT, text }, { name: copy, text }]);
      await rpage.waitForFunction((n) => document.body.dataset.mappingPrompt === n, DIALECT, { timeout: 15_000 });
      const prompt = rpage.locator('#share-mapping');
      assert.equal(await prompt.isVisible(), true);
      assert.equal(await prompt.locator('.mapping-unmapped').getAttribute('data-count'), '3');
      assert.match(await prompt.locator('.mapping-unmapped').textContent(), /Spine, Toes_L, Toes_R/);
      assert.match(await prompt.locator('.mapping-pairs').textContent(), /Shoulder_L ← LeftCollar, .*UpperLeg_L ← LeftHip/);
      await prompt.locator('.mapping-stop').click();
      await rpage.waitForFunction(() => document.querySelector('#share-status').dataset.code === 'share.mapping_stopped');
      assert.equal(Number(await rpage.evaluate(() => document.body.dataset.applied)), applied, 'Stop applies nothing');

      await rpage.waitForFunction((n) => document.body.dataset.mappingPrompt === n, copy, { timeout: 15_000 });
      assert.equal(await prompt.isVisible(), true, 'the second clip is asked about next');
      await prompt.locator('.mapping-go').click();
      const fitted = copy.replace('.bvh', '.mapped.bvh');
      await rpage.waitForFunction((n) => document.body.dataset.clip === n && document.body.dataset.view === 'output', fitted, { timeout: 20_000 });
      assert.equal(await prompt.isVisible(), false);
      assert.equal(Number(await rpage.evaluate(() => document.body.dataset.applied)), applied + 1);
      assert.match(await row(rpage, fitted).locator('td.skeleton').textContent(), /^22 joints/, '19 joints + 3 still leaves');
      await settle(rpage);
      assert.ok(await outputPixels(rpage) > MIN_OUTPUT_PIXELS, 'the mapped clip\'s output is drawn');
      assert.deepEqual(rerrors, []);
    });

    test('the compact link lists the same filter, and the same dropped clip gives output within 0.5° RMS', async () => {
      const opened = await openPage(receiver.context, onWebgl2(sent.compact));
      const p = opened.page;
      await p.waitForFunction(() => document.body.dataset.sharedFilter || document.querySelector('#share-status').dataset.code, null, { timeout: 20_000 });
      assert.equal(await p.evaluate(() => document.body.dataset.sharedFilter), 'elderish', await p.locator('#share-status').textContent());
      const listing = await p.locator('#shared-filter').textContent();
      assert.match(listing, /Shared filter: elderish/);
      assert.match(listing, /preset unified; trained on 4 clips/);
      assert.match(listing, /dataset-1_walk_old_001\.bvh \(styled:elderish\)/);
      assert.match(listing, /motion root Hips and 20 joints: Spine, Chest, .*Toes_R/);
      await drop(p, [{ name: TEST_CLIP, url: `${live.base}dataset/${TEST_CLIP}` }]);
      await p.waitForFunction(() => document.body.dataset.view === 'output' || document.querySelector('#app-status').dataset.code, null, { timeout: 20_000 });
      assert.equal(await p.evaluate(() => document.body.dataset.view), 'output', await p.locator('#app-status').textContent());
      const got = await outputFrames(p);
      assert.equal(got.length, sent.frames.length);
      assert.equal(await outputSkeleton(p), sent.skeleton, 'the same output skeleton');
      const rms = rotationRmsDeg(sent.skeleton, sent.frames, got);
      console.log(`# compact filter: RMS joint rotation difference ${rms.toFixed(4)}°`);
      assert.ok(rms <= COMPACT_MAX_RMS_DEG, `compact output ${rms}° RMS from the sender's`);
      await settle(p);
      assert.ok(await outputPixels(p) > MIN_OUTPUT_PIXELS, 'output drawn');
      assert.deepEqual(opened.errors, []);
      await p.close();
    });

    test('the recipe link downloads the clips and retrains to bit-identical filter bytes', async () => {
      const opened = await openPage(receiver.context, onWebgl2(sent.recipe));
      const p = opened.page;
      await p.waitForFunction(() => ['done', 'failed'].includes(document.body.dataset.recipe), null, { timeout: 30_000 });
      assert.equal(await p.evaluate(() => document.body.dataset.recipe), 'done', await p.locator('#share-status').textContent());
      assert.equal(await p.locator('#share-progress').evaluate((bar) => `${bar.value}/${bar.max}`), '4/4');
      const job = p.locator('#jobs li').first();
      assert.ok(Number(await job.getAttribute('data-progress-count')) >= 2, 'training reported progress');
      assert.equal(await filterSha(p, 'f-j1'), sent.sha, 'the same filter bytes as the sender\'s');
      assert.deepEqual(opened.errors, []);
      await p.close();
    });
  });

  // One smoke check on WebGPU (swiftshader): the link opens and filters
  // the dropped clip there too. SHARE_WEBGPU=0 skips it.
  test('on WebGPU too, the filter link filters a dropped clip', { skip: process.env.SHARE_WEBGPU === '0' }, async () => {
    const gpu = await launch('webgpu');
    try {
      const opened = await openPage(gpu.context, sent.link.replace('#', '?backend=webgpu#'));
      const p = opened.page;
      await p.waitForFunction(() => document.body.dataset.sharedFilter && document.body.dataset.backend, null, { timeout: 20_000 });
      assert.equal(await p.evaluate(() => document.body.dataset.backend), 'webgpu');
      await drop(p, [{ name: TEST_CLIP, url: `${live.base}dataset/${TEST_CLIP}` }]);
      await p.waitForFunction(() => document.body.dataset.view === 'output', null, { timeout: 20_000 });
      const got = await outputFrames(p);
      let worst = 0;
      for (let i = 0; i < got.length; i++) worst = Math.max(worst, Math.abs(got[i] - sent.frames[i]));
      assert.ok(got.length === sent.frames.length && worst <= OUTPUT_TOLERANCE, `largest output difference ${worst}`);
      await settle(p);
      assert.ok(await outputPixels(p) > MIN_OUTPUT_PIXELS, 'output drawn on WebGPU');
      assert.deepEqual(opened.errors, []);
    } finally {
      await gpu.close();
    }
  });

  test('a hostile or damaged link says so as text, with the reason one click away, and the page keeps working', async () => {
    const DAMAGED = /^This link is damaged or incomplete: copy it again\.$/;
    // Two characters changed in the middle of a real link.
    const payload = TINY_LINK.split('#f=')[1];
    const mid = Math.floor(payload.length / 2);
    const swap = (c) => (c === 'A' ? 'B' : 'A');
    const altered = `${payload.slice(0, mid)}${swap(payload[mid])}${swap(payload[mid + 1])}${payload.slice(mid + 2)}`;
    for (const [fragment, code, detail] of [
      ['#f=AAAAAAAAAAAA', 'codec.magic', /not a style filter link/],
      ['#r=%3Cimg%20src%3Dx%20onerror%3Dalert(1)%3E', 'codec.base64', /not base64url/],
      // A link cut short when copied.
      [`#f=${payload.slice(0, -1)}`, 'codec.truncated', /cut short/],
      [`#f=${altered}`, null, /./],
    ]) {
      const opened = await openPage(live.browser.context, `${live.base}?backend=webgl2${fragment}`);
      const p = opened.page;
      await p.waitForFunction(() => document.body.dataset.shareError, null, { timeout: 15_000 });
      const status = p.locator('#share-status');
      if (code) assert.equal(await status.getAttribute('data-code'), code);
      assert.match(await status.textContent(), DAMAGED, fragment);
      assert.equal(await status.locator('*').count(), 0, 'the message is text, not markup');
      const more = p.locator('#share-detail');
      assert.ok(await more.isVisible(), 'the decoder reason is offered');
      await more.locator('summary').click();
      assert.match(await p.locator('#share-detail-text').textContent(), detail);
      assert.equal(await p.locator('#share-detail-text *').count(), 0, 'the detail is text too');
      // The page carries on as without a link: the demo plays.
      await p.waitForFunction(() => ['input', 'output'].includes(document.body.dataset.demo), null, { timeout: 20_000 });
      assert.deepEqual(opened.errors, []);
      await p.close();
    }
  });
});
