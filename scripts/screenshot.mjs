// The README's picture: the real page (WebGL2, the embedded demo playing
// its filtered output) screenshotted to docs/app.png. Needs the built app
// (scripts/build-web.sh) and chromium. Usage: node scripts/screenshot.mjs [OUT.png]
import { launch, openPage, startServer } from '../tests/e2e/harness.mjs';
import { REPO_ROOT } from './serve.mjs';
import { join } from 'node:path';

const out = process.argv[2] ?? join(REPO_ROOT, 'docs', 'app.png');
const { server, url } = await startServer();
const browser = await launch('webgl2');
try {
  const { page } = await openPage(browser.context, `${url}?backend=webgl2`);
  // Tall enough for the α and shaping rows under the preview.
  await page.setViewportSize({ width: 1000, height: 850 });
  await page.waitForFunction(() => document.body.dataset.demo === 'output', null, { timeout: 60_000 });
  await page.waitForTimeout(1200); // a few strides into the loop
  await page.screenshot({ path: out });
  console.log(`screenshot: ${out}`);
} finally {
  await browser.close();
  server.close();
}
