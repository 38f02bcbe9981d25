// The preview on both GPU backends: input and filtered output in two
// colours, overlay vs side by side, orbit and zoom, scrub, pause. The
// output here is the demo's old-style walk beside the neutral one
// (?output=demo_walk_old): two different real clips through the same
// Player path the app uses for a filtered clip.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { BACKENDS, decodePng, openPage, OUTPUT_COLORS, SKELETON_COLORS, useServedBrowser, waitForFrames } from './harness.mjs';

// The input is drawn in the skeleton palette, the output in OUTPUT_COLORS.
const INPUT = SKELETON_COLORS;
const OUTPUT = OUTPUT_COLORS;
const TOLERANCE = 40; // as harness.mjs: absorbs colour management, not hue changes
const MIN_PIXELS = 150; // a 22-joint skeleton at this size covers thousands

function near(rgba, i, c) {
  return Math.abs(rgba[i] - c[0]) <= TOLERANCE && Math.abs(rgba[i + 1] - c[1]) <= TOLERANCE
    && Math.abs(rgba[i + 2] - c[2]) <= TOLERANCE;
}

/** Pixels of each colour group, overall and in the left and right halves. */
function colourCounts(image) {
  const out = { input: 0, output: 0, inputLeft: 0, inputRight: 0, outputLeft: 0, outputRight: 0 };
  const { width, height, rgba } = image;
  for (let y = 0; y < height; y++) {
    for (let x = 0; x < width; x++) {
      const i = (y * width + x) * 4;
      const side = x < width / 2 ? 'Left' : 'Right';
      if (INPUT.some((c) => near(rgba, i, c))) { out.input++; out[`input${side}`]++; }
      if (OUTPUT.some((c) => near(rgba, i, c))) { out.output++; out[`output${side}`]++; }
    }
  }
  return out;
}

async function shot(page) {
  return decodePng(await page.locator('#view').screenshot());
}

/** Pixels whose colour differs by more than 24 in some channel. */
function differingPixels(a, b) {
  assert.equal(a.width, b.width);
  let n = 0;
  for (let i = 0; i < a.rgba.length; i += 4) {
    if ([0, 1, 2].some((k) => Math.abs(a.rgba[i + k] - b.rgba[i + k]) > 24)) n++;
  }
  return n;
}

async function framesDrawn(page) {
  return Number(await page.evaluate(() => document.body.dataset.framesDrawn ?? 0));
}

/** Waits until `n` more frames were presented, so a change is on screen. */
async function settle(page, n = 3) {
  await waitForFrames(page, (await framesDrawn(page)) + n);
}

for (const backend of BACKENDS) {
  describe(`preview on ${backend}`, () => {
    const live = useServedBrowser(backend);

    async function open(query = '') {
      const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=${backend}&output=demo_walk_old${query}`);
      // The output clip comes from the Worker, which may answer after the
      // GPU opened and the first frames were drawn: wait for it, then for
      // frames that show it.
      await page.waitForFunction(() => document.body.dataset.output || document.body.dataset.error, null, { timeout: 30_000 });
      await waitForFrames(page, 5);
      await settle(page);
      const state = await waitForFrames(page, 0);
      assert.equal(state.error, undefined, `banner: ${state.banner}`);
      assert.equal(state.backend, backend);
      assert.equal(state.output, 'demo_walk_old');
      return { page, errors };
    }

    async function pause(page) {
      if ((await page.locator('#play').textContent()) === 'Pause') await page.locator('#play').click();
      // The label follows the Player on the next animation frame.
      await page.waitForFunction(() => document.getElementById('play').textContent === 'Play', null, { timeout: 10_000 });
      await settle(page);
    }

    test('input and output are drawn in two colours, counted separately', async () => {
      const { page, errors } = await open();
      const counts = colourCounts(await shot(page));
      assert.ok(counts.input > MIN_PIXELS, `input pixels: ${JSON.stringify(counts)}`);
      assert.ok(counts.output > MIN_PIXELS, `output pixels: ${JSON.stringify(counts)}`);
      assert.deepEqual(errors, []);
    });

    test('side by side changes the picture: input left, output right', async () => {
      const { page, errors } = await open();
      await pause(page);
      const overlay = await shot(page);
      await page.locator('#layout').selectOption('side');
      await settle(page);
      const side = await shot(page);
      assert.ok(differingPixels(overlay, side) > 1000, 'the layout changed the picture');
      const c = colourCounts(side);
      assert.ok(c.inputLeft > MIN_PIXELS && c.outputRight > MIN_PIXELS, JSON.stringify(c));
      assert.equal(c.outputLeft, 0, JSON.stringify(c));
      assert.equal(c.inputRight, 0, JSON.stringify(c));
      assert.deepEqual(errors, []);
    });

    test('orbit (drag) and zoom (wheel) change the picture', async () => {
      const { page, errors } = await open();
      await pause(page);
      const box = await page.locator('#view').boundingBox();
      const before = await shot(page);
      await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
      await page.mouse.down();
      await page.mouse.move(box.x + box.width / 2 + 150, box.y + box.height / 2 + 40, { steps: 5 });
      await page.mouse.up();
      await settle(page);
      const orbited = await shot(page);
      assert.ok(differingPixels(before, orbited) > 1000, 'the drag turned the view');
      await page.mouse.wheel(0, -600);
      await settle(page);
      const zoomed = await shot(page);
      assert.ok(differingPixels(orbited, zoomed) > 1000, 'the wheel zoomed');
      // Zooming in makes the skeletons bigger.
      const [a, b] = [colourCounts(orbited), colourCounts(zoomed)];
      assert.ok(b.input + b.output > a.input + a.output, `${JSON.stringify(a)} -> ${JSON.stringify(b)}`);
      assert.deepEqual(errors, []);
    });

    test('scrubbing to a frame shows that frame number', async () => {
      const { page, errors } = await open();
      await pause(page);
      const total = await page.evaluate(() => Number(document.getElementById('scrub').max) + 1);
      assert.ok(total > 40, `frames: ${total}`);
      await page.locator('#scrub').evaluate((el) => {
        el.value = '37';
        el.dispatchEvent(new Event('input', { bubbles: true }));
      });
      await settle(page);
      assert.equal(await page.locator('#frame-counter').textContent(), `38 / ${total}`);
      assert.equal(await page.locator('#frame-counter').getAttribute('data-frame'), '37');
      await page.locator('#step-forward').click();
      await settle(page);
      assert.equal(await page.locator('#frame-counter').getAttribute('data-frame'), '38');
      assert.deepEqual(errors, []);
    });

    test('setOutput of a 1,000-frame clip (FK of every frame) is timed and reported', async () => {
      const { page, errors } = await open();
      const result = await page.evaluate(async (backend) => {
        const wasm = await import('/pkg/stylefilter.js'); // the page's instance, already started
        const canvas = Object.assign(document.createElement('canvas'), { width: 64, height: 64 });
        const player = await wasm.createPlayer(canvas, backend);
        const clip = wasm.demoClip('demo_walk_old', 1);
        const frames = new Float32Array(1000 * clip.channelCount);
        for (let i = 0; i < frames.length; i++) frames[i] = clip.frames[i % clip.frames.length];
        player.setInput('walk', clip.skeletonJson, clip.frameTimeSecs, frames);
        const times = [];
        let count = 0;
        for (let k = 0; k < 20; k++) {
          const t0 = performance.now();
          count = player.setOutput(clip.skeletonJson, clip.frameTimeSecs, frames);
          times.push(performance.now() - t0);
        }
        times.sort((a, b) => a - b);
        player.free();
        return { count, joints: JSON.parse(clip.skeletonJson).joints.length, medianMs: times[10], minMs: times[0] };
      }, backend);
      console.log(`setOutput 1000 frames x ${result.joints} joints (${backend}): median ${result.medianMs.toFixed(2)} ms, min ${result.minMs.toFixed(2)} ms`);
      assert.equal(result.count, 1000);
      assert.deepEqual(errors, []);
    });

    test('keys: Space pauses and plays, arrows step a frame (Shift: ten), Home goes to the first; the page stays put', async () => {
      const { page, errors } = await open();
      const counter = (f) => page.waitForFunction((n) => document.getElementById('frame-counter').dataset.frame === String(n), f, { timeout: 10_000 });
      await page.locator('#view').click();
      assert.equal(await page.evaluate(() => document.activeElement?.id), 'view', 'a click on the canvas gives it the keys');
      const scrollY = await page.evaluate(() => scrollY);
      await page.keyboard.press('Space');
      await page.waitForFunction(() => document.getElementById('play').textContent === 'Play', null, { timeout: 10_000 });
      await page.keyboard.press('Home');
      await counter(0);
      await page.keyboard.press('ArrowRight');
      await counter(1);
      await page.keyboard.press('Shift+ArrowRight');
      await counter(11);
      await page.keyboard.press('ArrowLeft');
      await counter(10);
      assert.equal(await page.evaluate(() => scrollY), scrollY, 'Space and the arrows do not scroll the page');
      await page.keyboard.press('Space');
      await page.waitForFunction(() => document.getElementById('frame-counter').dataset.frame !== '10', null, { timeout: 10_000 });
      // In a form control the keys keep their own meaning.
      await page.locator('#speed').focus();
      await page.keyboard.press('Space');
      await settle(page);
      assert.equal(await page.locator('#play').textContent(), 'Pause', 'Space on the speed select does not pause');
      assert.deepEqual(errors, []);
    });

    test('pause stops the frames changing and play resumes them', async () => {
      const { page, errors } = await open();
      await pause(page);
      const frame = await page.locator('#frame-counter').getAttribute('data-frame');
      const still = await shot(page);
      const drawsPaused = await page.evaluate(() => globalThis.stylefilterPlayer.draws);
      await page.waitForTimeout(400);
      await settle(page, 5);
      assert.equal(await page.locator('#frame-counter').getAttribute('data-frame'), frame);
      assert.equal(differingPixels(still, await shot(page)), 0, 'a paused picture stays put');
      // ... and is not drawn again: the frames shown went on, the GPU drew none.
      assert.equal(await page.evaluate(() => globalThis.stylefilterPlayer.draws), drawsPaused, 'a paused picture is not redrawn');
      await page.locator('#play').click();
      await page.waitForFunction(
        (f) => document.getElementById('frame-counter').dataset.frame !== f,
        frame,
        { timeout: 10_000 },
      );
      await settle(page, 5);
      assert.ok(await page.evaluate(() => globalThis.stylefilterPlayer.draws) > drawsPaused, 'playing draws again');
      assert.deepEqual(errors, []);
    });
  });
}
