// Helpers for the study e2e tests: filter files trained by the real CLI,
// a small CORS file/endpoint server, a participant robot, and tidy-CSV
// parsing. (No test here; study.test.mjs uses these.)
import { createServer } from 'node:http';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { DATASET_DIR } from '../../scripts/serve.mjs';
import { nativeBin } from './harness.mjs';

/** The paper's six attributes as the dataset names them (file style names). */
export const PAPER_STYLES = ['masculinity', 'feminine', 'old', 'childish', 'sad', 'happy'];

/**
 * Trains one filter per style on the dataset's walks with the native CLI
 * (`stylefilter train`, built by `cargo test`/`cargo build`), cached in the
 * temp dir per binary build. Returns {style: path}.
 */
export function trainedFilters() {
  const exe = nativeBin();
  const dir = join(tmpdir(), `stylefilter-e2e-filters-${Math.round(statSync(exe).mtimeMs)}`);
  mkdirSync(dir, { recursive: true });
  const out = {};
  for (const style of PAPER_STYLES) {
    const path = join(dir, `${style}.json`);
    if (!existsSync(path)) {
      execFileSync(exe, ['train', '--neutral', join(DATASET_DIR, 'dataset-1_walk_normal_001.bvh'),
        '--styled', join(DATASET_DIR, `dataset-1_walk_${style}_001.bvh`), '--preset', 'unified', '-o', path], { stdio: 'pipe' });
    }
    out[style] = path;
  }
  return out;
}

const CORS = {
  'access-control-allow-origin': '*',
  'access-control-allow-methods': 'GET, HEAD, POST, OPTIONS',
  'access-control-allow-headers': 'content-type',
};

/**
 * A local server for filter files (GET /filters/<name>) and an answer
 * endpoint (POST /answers, recorded in `received`). `start()` may be called
 * again after `stop()` on the same port: the endpoint is "down" between.
 */
export async function sideServer(files = {}) {
  const received = [];
  const handler = (req, res) => {
    if (req.method === 'OPTIONS') return res.writeHead(204, CORS).end();
    if (req.method === 'POST' && req.url === '/answers') {
      let body = '';
      req.on('data', (c) => { body += c; });
      req.on('end', () => {
        received.push(JSON.parse(body));
        res.writeHead(200, { ...CORS, 'content-type': 'application/json' }).end('{"ok":true}');
      });
      return undefined;
    }
    const name = decodeURIComponent(req.url.replace(/^\/filters\//, ''));
    if ((req.method === 'GET' || req.method === 'HEAD') && files[name]) {
      return res.writeHead(200, { ...CORS, 'content-type': 'application/json' }).end(readFileSync(files[name]));
    }
    return res.writeHead(404, CORS).end('not found');
  };
  let server = null;
  let port = 0;
  const api = {
    received,
    get url() { return `http://127.0.0.1:${port}/`; },
    start: () => new Promise((ok, fail) => {
      server = createServer(handler);
      server.once('error', fail);
      server.listen(port, '127.0.0.1', () => { port = server.address().port; ok(); });
    }),
    stop: () => new Promise((ok) => {
      if (!server) return ok();
      server.closeAllConnections?.();
      server.close(() => ok());
      server = null;
    }),
  };
  await api.start();
  return api;
}

/** `sfs1.<base64url(JSON)>`: the study link format, built independently of the page. */
export function studyFragment(design) {
  return `sfs1.${Buffer.from(JSON.stringify(design)).toString('base64url')}`;
}

export function scale(id, left, right, leftAttrs, rightAttrs) {
  return {
    id, leftLabel: left, rightLabel: right,
    levels: [left, `Somewhat ${left.toLowerCase()}`, 'Neither', `Somewhat ${right.toLowerCase()}`, right],
    scores: [-1, -0.5, 0, 0.5, 1], leftAttributes: leftAttrs, rightAttributes: rightAttrs,
  };
}

export const PAPER_SCALES = [
  scale('gender', 'Masculine', 'Feminine', ['masculine', 'masculinity'], ['feminine']),
  scale('age', 'Elderish', 'Childish', ['elderish', 'old'], ['childish']),
  scale('emotion', 'Sad-looking', 'Happy-looking', ['sad'], ['happy']),
];

export function baseDesign(overrides) {
  return {
    version: 1, id: 'e2e-study', title: 'E2E study', consentText: 'Consent text.', instructionsText: 'Instructions.',
    endText: 'Thanks.', scales: PAPER_SCALES, stimuli: [], minWatchSecs: 0.3, loopPlayback: true, showProgress: true,
    ordering: { type: 'random' }, completionCode: null, completionUrl: null, endpointUrl: null, ...overrides,
  };
}

export function inputStimulus(id, url) {
  return { id, label: id, kind: { type: 'input', clip: { name: url.split('/').pop(), url, embeddedBvh: null } }, practice: false, attentionCheck: null };
}

export function filteredStimulus(inputId, filterId, attribute, filterLink, alpha = 1.5) {
  return { id: `${inputId}+${filterId}`, label: `${inputId} + ${attribute}`, kind: { type: 'filtered', inputId, filterId, filterLink, attribute, alpha }, practice: false, attentionCheck: null };
}

/**
 * Rates the current trial: waits for trial `position`, for the ratings to
 * unlock, clicks `levels(stimulusId)` (one level index per scale) and Next.
 * Returns the stimulus id.
 */
export async function rateTrial(page, position, levels, timeout = 20_000) {
  await page.waitForFunction((p) => document.body.dataset.phase === 'trial' && document.body.dataset.trial === String(p)
    && document.querySelector('button.level:not([disabled])') !== null, position, { timeout });
  const stimulus = await page.evaluate(() => document.body.dataset.stimulus);
  // Every trial screen is made of its parts only: no stray "null" or
  // "undefined" text where an optional part (an attention note) is absent.
  const stray = await page.evaluate(() => [...document.getElementById('study-root').querySelectorAll('*')].concat(document.getElementById('study-root'))
    .flatMap((n) => [...n.childNodes]).filter((n) => n.nodeType === 3 && /^(null|undefined)$/.test(n.textContent.trim())).length);
  if (stray) throw new Error(`trial ${position} (${stimulus}) shows ${stray} stray null/undefined text node(s)`);
  const chosen = levels(stimulus);
  for (const [scaleId, level] of Object.entries(chosen)) {
    await page.click(`button.level[data-scale="${scaleId}"][data-level="${level}"]`);
  }
  await page.click('#next:not([disabled])');
  // The page shows the next trial (or the end) only once the answer is in
  // IndexedDB, so waiting for that makes a following reload lose nothing.
  await page.waitForFunction((p) => document.body.dataset.phase !== 'trial' || document.body.dataset.trial !== String(p),
    position, { timeout });
  return stimulus;
}

/** RFC 4180 parsing for the test's own check of the tidy shape. */
export function parseCsv(text) {
  const rows = [];
  let row = [], field = '', quoted = false;
  for (let i = 0; i < text.length; i++) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') { field += '"'; i++; } else if (c === '"') quoted = false; else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ',') { row.push(field); field = ''; } else if (c === '\r') { /* CRLF */ } else if (c === '\n') { row.push(field); rows.push(row); row = []; field = ''; } else field += c;
  }
  if (field !== '' || row.length) { row.push(field); rows.push(row); }
  const [header, ...body] = rows;
  return body.map((r) => Object.fromEntries(header.map((h, i) => [h, r[i]])));
}

/** Reads the file a click downloads. */
export async function downloadText(page, selector) {
  const [download] = await Promise.all([page.waitForEvent('download'), page.click(selector)]);
  const path = await download.path();
  return readFileSync(path, 'utf8');
}
