// Shared e2e helpers: a fresh Debian chromium per backend, the repo served
// on a free port, error collection, and the canvas pixel check.
import { chromium } from 'playwright-core';
import { after, before } from 'node:test';
import { existsSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { inflateSync } from 'node:zlib';
import { REPO_ROOT, startServer } from '../../scripts/serve.mjs';

export { startServer };

/**
 * For the enclosing `describe` (or the file): serves the repository on a
 * free port and opens a fresh browser on `backend` before its tests, and
 * closes both after them. The returned object's `server`, `base` (the
 * served URL) and `browser` are filled when the before hook has run.
 */
export function useServedBrowser(backend) {
  const live = { server: undefined, base: undefined, browser: undefined };
  before(async () => {
    const { server, url } = await startServer();
    live.server = server;
    live.base = url;
    live.browser = await launch(backend);
  });
  after(async () => {
    await live.browser?.close();
    live.server?.close();
  });
  return live;
}

/**
 * `describe`'s skip option for a suite that reads files from ../shared:
 * false when every path exists. A missing path fails loudly under CI (`CI`
 * set to anything but empty, `false` or `0`: the rule of the Rust tests'
 * `under_ci` too) and elsewhere skips the suite with a note.
 */
export function underCi() {
  const v = (process.env.CI ?? '').trim();
  return v !== '' && v !== 'false' && v !== '0';
}

export function skipWithoutShared(suite, ...paths) {
  const missing = paths.filter((p) => !existsSync(p));
  if (missing.length === 0) return false;
  const what = `${missing.join(', ')} missing`;
  if (underCi()) throw new Error(`${what}: CI must provide ../shared (${suite})`);
  return `note: ${what}; ${suite} skipped`;
}

export const CHROMIUM = process.env.CHROMIUM_PATH ?? '/usr/bin/chromium';

// No network here but package registries; keep chromium from trying.
const COMMON_FLAGS = [
  '--no-sandbox',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--no-first-run',
  '--disable-quic',
  '--disable-dev-shm-usage',
];

// Measured on this machine: headless WebGPU draws only with all four, and
// never with --disable-gpu (with a subset the canvas stays blank, silently).
const WEBGPU_FLAGS = [
  '--enable-unsafe-webgpu',
  '--enable-features=Vulkan',
  '--use-vulkan=swiftshader',
  '--use-angle=swiftshader',
];

export const BACKENDS = ['webgl2', 'webgpu'];

/**
 * The native CLI the suite runs (bench ratios, collect, evaluate):
 * STYLEFILTER_BIN, else the one `cargo test` built just before this suite
 * in scripts/test.sh (<CARGO_TARGET_DIR or target>/debug/stylefilter, the
 * test profile). Never a release binary found lying in the target dir: a
 * warm cache can hold one from an older tree.
 */
const NATIVE_BIN = process.env.STYLEFILTER_BIN
  ?? join(process.env.CARGO_TARGET_DIR ?? join(REPO_ROOT, 'target'), 'debug', 'stylefilter');

/** NATIVE_BIN, or an error that says how to build it (never a silent build). */
export function nativeBin() {
  if (!existsSync(NATIVE_BIN)) {
    throw new Error(`${NATIVE_BIN} is missing: cargo test builds it (scripts/test.sh does), or set STYLEFILTER_BIN`);
  }
  return NATIVE_BIN;
}

/** A persistent context on a fresh profile; close() also deletes it. */
export async function launch(backend) {
  const profiles = join(REPO_ROOT, 'tests', 'e2e', '.profiles');
  mkdirSync(profiles, { recursive: true });
  const dir = mkdtempSync(join(profiles, `${backend}-`));
  const context = await chromium.launchPersistentContext(dir, {
    executablePath: CHROMIUM,
    headless: true,
    args: [...COMMON_FLAGS, ...(backend === 'webgpu' ? WEBGPU_FLAGS : [])],
    viewport: { width: 1000, height: 700 },
  });
  return {
    context,
    async close() {
      await context.close();
      rmSync(dir, { recursive: true, force: true });
    },
  };
}

// An ordinary page from elsewhere (another origin, text and a link; no
// canvas, no script), which a freshly started browser shows before the app
// in the load figures: the app's first visit then starts in a running
// browser, as a visitor's does. Measured here: under the WebGPU flags a
// freshly started chromium takes 0.62 to 0.68 s to first paint even this
// page (0.12 to 0.14 s on the next navigation; 0.1 s without the Vulkan
// flags): that is the browser's own start (its compositor's first frames
// on swiftshader), paid once, not the app's.
const ORDINARY_PAGE = 'data:text/html,' + encodeURIComponent(
  '<!doctype html><title>elsewhere</title><h1>Another page</h1><p>Some text with a <a href="#more">link</a>.</p>');

/**
 * Shows ORDINARY_PAGE in `page` until it has painted, then for `idleMs`
 * more; resolves to its first contentful paint (ms from its navigation).
 */
export async function showOrdinaryPage(page, idleMs = 500) {
  await page.goto(ORDINARY_PAGE);
  await page.waitForFunction(() => performance.getEntriesByName('first-contentful-paint').length > 0, null, { timeout: 30_000 });
  const paintMs = await page.evaluate(() => performance.getEntriesByName('first-contentful-paint')[0].startTime);
  await new Promise((resolve) => setTimeout(resolve, idleMs));
  return paintMs;
}

/** The page's performance marks of its way to the first frame (index.html
 *  and main.js set them), as ["NAME ms", ...] in time order. */
export function stylefilterMarks(page) {
  return page.evaluate(() => performance.getEntriesByType('mark').filter((m) => m.name.startsWith('stylefilter:'))
    .map((m) => `${m.name.slice('stylefilter:'.length)} ${m.startTime.toFixed(0)}`));
}

/** Opens `url` collecting console errors and uncaught exceptions. */
export async function openPage(context, url) {
  const page = await context.newPage();
  const errors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console.error: ${m.text()}`);
  });
  page.on('pageerror', (e) => errors.push(`uncaught: ${e.message}`));
  page.on('crash', () => errors.push('page crashed'));
  await page.goto(url);
  return { page, errors };
}

/** Waits until the page has presented `frames` frames or shows an error. */
export async function waitForFrames(page, frames = 5, timeout = 60_000) {
  await page.waitForFunction(
    (n) => Number(document.body.dataset.framesDrawn ?? 0) >= n || document.body.dataset.error,
    frames,
    { timeout },
  );
  return page.evaluate(() => ({ ...document.body.dataset, banner: document.getElementById('banner').textContent }));
}

// --- PNG decoding (8-bit RGB/RGBA, non-interlaced: what Chromium writes). ---
export function decodePng(buffer) {
  const signature = '89504e470d0a1a0a';
  if (buffer.subarray(0, 8).toString('hex') !== signature) throw new Error('not a PNG');
  let offset = 8;
  let width = 0, height = 0, colorType = 0;
  const idat = [];
  while (offset < buffer.length) {
    const length = buffer.readUInt32BE(offset);
    const type = buffer.toString('latin1', offset + 4, offset + 8);
    const data = buffer.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      const bitDepth = data[8];
      colorType = data[9];
      if (bitDepth !== 8 || (colorType !== 2 && colorType !== 6) || data[12] !== 0) {
        throw new Error(`unsupported PNG: depth ${bitDepth}, colour type ${colorType}, interlace ${data[12]}`);
      }
    } else if (type === 'IDAT') {
      idat.push(data);
    } else if (type === 'IEND') {
      break;
    }
    offset += 12 + length;
  }
  const channels = colorType === 6 ? 4 : 3;
  const stride = width * channels;
  const raw = inflateSync(Buffer.concat(idat));
  const out = Buffer.alloc(width * height * 4);
  const prev = Buffer.alloc(stride);
  const line = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let i = 0; i < stride; i++) {
      const a = i >= channels ? line[i - channels] : 0;
      const b = prev[i];
      const c = i >= channels ? prev[i - channels] : 0;
      let v = src[i];
      if (filter === 1) v += a;
      else if (filter === 2) v += b;
      else if (filter === 3) v += (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c;
        const pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      } else if (filter !== 0) throw new Error(`bad PNG filter ${filter}`);
      line[i] = v & 0xff;
    }
    for (let x = 0; x < width; x++) {
      for (let k = 0; k < 3; k++) out[(y * width + x) * 4 + k] = line[x * channels + k];
      out[(y * width + x) * 4 + 3] = channels === 4 ? line[x * channels + 3] : 255;
    }
    line.copy(prev);
  }
  return { width, height, rgba: out };
}

// The palette of src/render/geometry.rs (PALETTE), as sRGB bytes.
export const BACKGROUND = [18, 20, 24];
export const SKELETON_COLORS = [
  [242, 140, 41], // bone
  [89, 199, 242], // joint
];
// The filtered output's colours (src/render/scene.rs OUTPUT_COLORS, sRGB).
export const OUTPUT_COLORS = [[120, 219, 89], [230, 79, 199]];
const MATCH_TOLERANCE = 40; // per channel: absorbs colour management, not hue changes
const BACKGROUND_TOLERANCE = 12;
/** Fewer skeleton-coloured pixels than this means no skeleton is shown. */
export const MIN_SKELETON_PIXELS = 400;

function near(rgba, i, color, tolerance) {
  return Math.abs(rgba[i] - color[0]) <= tolerance
    && Math.abs(rgba[i + 1] - color[1]) <= tolerance
    && Math.abs(rgba[i + 2] - color[2]) <= tolerance;
}

/** Counts non-background and skeleton-coloured pixels of a decoded image. */
export function countPixels({ width, height, rgba }) {
  let nonBackground = 0, skeleton = 0;
  for (let i = 0; i < width * height * 4; i += 4) {
    if (!near(rgba, i, BACKGROUND, BACKGROUND_TOLERANCE)) nonBackground++;
    if (SKELETON_COLORS.some((c) => near(rgba, i, c, MATCH_TOLERANCE))) skeleton++;
  }
  return { width, height, nonBackground, skeleton };
}

/** Pixels of a decoded image within the match tolerance of any of `colors`. */
export function countColors({ width, height, rgba }, colors) {
  let n = 0;
  for (let i = 0; i < width * height * 4; i += 4) {
    if (colors.some((c) => near(rgba, i, c, MATCH_TOLERANCE))) n++;
  }
  return n;
}

/** Per pixel of a screenshot of `selector`, 1 where it has an output colour:
 *  two masks differ where the drawn output moved. */
export async function outputMask(page, selector = '#view') {
  const { width, height, rgba } = decodePng(await page.locator(selector).screenshot());
  const mask = new Uint8Array(width * height);
  for (let p = 0; p < width * height; p++) {
    mask[p] = OUTPUT_COLORS.some((c) => near(rgba, 4 * p, c, MATCH_TOLERANCE)) ? 1 : 0;
  }
  return mask;
}

/** Output-coloured pixels on the canvas `selector` (a screenshot). */
export async function outputPixels(page, selector = '#view') {
  return countColors(decodePng(await page.locator(selector).screenshot()), OUTPUT_COLORS);
}

/**
 * The pixel check: screenshots the canvas (robust where WebGPU or a
 * non-preserved drawing buffer reads back empty) and reports whether a
 * skeleton is visible. It returns a verdict rather than asserting, so the
 * negative control can show that it does fail on an empty canvas.
 */
export async function checkSkeletonPixels(page, selector = '#view') {
  const png = await page.locator(selector).screenshot();
  const counts = countPixels(decodePng(png));
  return { ...counts, hasSkeleton: counts.skeleton >= MIN_SKELETON_PIXELS };
}

/**
 * The box of the skeleton-coloured pixels (input colours, or `colors`) in
 * a screenshot of `selector`, as fractions of the canvas: {top, bottom,
 * left, right, height, width, count}; null when there are fewer than
 * MIN_SKELETON_PIXELS of them.
 */
export async function skeletonBox(page, selector = '#view', colors = SKELETON_COLORS) {
  const { width, height, rgba } = decodePng(await page.locator(selector).screenshot());
  let top = height, bottom = -1, left = width, right = -1, count = 0;
  for (let y = 0; y < height; y++) {
    for (let x = 0; x < width; x++) {
      if (!colors.some((c) => near(rgba, 4 * (y * width + x), c, MATCH_TOLERANCE))) continue;
      count++;
      top = Math.min(top, y); bottom = Math.max(bottom, y);
      left = Math.min(left, x); right = Math.max(right, x);
    }
  }
  if (count < MIN_SKELETON_PIXELS) return null;
  return { top: top / height, bottom: (bottom + 1) / height, left: left / width, right: (right + 1) / width, height: (bottom + 1 - top) / height, width: (right + 1 - left) / width, count };
}
