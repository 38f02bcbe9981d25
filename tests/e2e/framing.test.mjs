// The preview frames the moving body (issue 20, item 1), on both backends,
// with a real dataset clip whose BVH root stays at the floor origin while
// the hips carry the walk: the figure fills a good part of the view, no
// bone is drawn from the origin, the camera keeps following after the user
// orbits and zooms, F frames again; the legend and key hints are on the page.
import { describe, test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { BACKENDS, openPage, skeletonBox, skipWithoutShared, useServedBrowser } from './harness.mjs';
import { DATASET_DIR } from '../../scripts/serve.mjs';

const CLIP = 'dataset-1_walk_normal_001.bvh';
const skip = skipWithoutShared('the framing suite', DATASET_DIR);
const SUITE_BACKENDS = (process.env.APP_BACKENDS ?? BACKENDS.join(',')).split(',').filter((b) => BACKENDS.includes(b));

async function settle(page, n = 3) {
  const drawn = Number(await page.evaluate(() => document.body.dataset.framesDrawn));
  await page.waitForFunction((m) => Number(document.body.dataset.framesDrawn) >= m, drawn + n);
}

for (const backend of SUITE_BACKENDS) {
  describe(`framing on ${backend}`, { skip }, () => {
    const live = useServedBrowser(backend);

    test('a walker with a static origin root fills the view and stays in it after an orbit and a zoom', async () => {
      const { page, errors } = await openPage(live.browser.context, `${live.base}?backend=${backend}&nodemo=1`);
      await page.waitForFunction(() => document.body.dataset.worker === 'ready');
      assert.match(await page.locator('#legend').textContent(), /input.*output/s);
      assert.match(await page.locator('#key-hints').textContent(), /Space.*Home.*F/);
      assert.ok((await page.locator('#intro').textContent()).length > 40, 'a line says what the tool does');
      await page.locator('#file-input').setInputFiles([{ name: CLIP, mimeType: 'text/plain', buffer: readFileSync(join(DATASET_DIR, CLIP)) }]);
      await page.waitForFunction((name) => document.body.dataset.clip === name, CLIP, { timeout: 20_000 });
      await settle(page, 5);
      const first = await skeletonBox(page);
      assert.ok(first, 'the walker is drawn');
      console.log(`# ${backend}: figure ${(100 * first.height).toFixed(0)} % of the view's height`);
      assert.ok(first.height >= 0.4, `the figure fills at least 40 % of the height: ${(100 * first.height).toFixed(1)} %`);

      // Orbit (a drag) and zoom out (the wheel) while it plays; 3 s later
      // the walker, which has travelled meanwhile, is still in the view.
      const canvas = await page.locator('#view').boundingBox();
      const cx = canvas.x + canvas.width / 2, cy = canvas.y + canvas.height / 2;
      await page.mouse.move(cx, cy);
      await page.mouse.down();
      await page.mouse.move(cx + 120, cy + 30, { steps: 6 });
      await page.mouse.up();
      await page.mouse.wheel(0, 200);
      await page.waitForTimeout(3000);
      await settle(page);
      const later = await skeletonBox(page);
      assert.ok(later, 'the walker is still drawn 3 s after the orbit and zoom');
      assert.ok(later.left > 0.01 && later.right < 0.99 && later.top > 0.01 && later.bottom < 0.99, `inside the view: ${JSON.stringify(later)}`);

      // F frames again: back to the framed size.
      await page.locator('#view').focus();
      await page.keyboard.press('f');
      await settle(page);
      const framed = await skeletonBox(page);
      assert.ok(framed.height >= 0.4, `F frames the figure again: ${(100 * framed.height).toFixed(1)} %`);
      // Served with its data, the page reads the dataset from beside itself:
      // the dataset button's and the paper grid's folders need no network.
      await page.waitForFunction((u) => document.getElementById('dataset-url').value === u && document.getElementById('paper-base').value === u, `${live.base}dataset/`, { timeout: 15_000 });
      assert.deepEqual(errors, []);
      await page.close();
    });
  });
}
