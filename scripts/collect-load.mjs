// Load test of `stylefilter collect` (a script, not a timed assertion):
// N simulated participants (default 200) answer the paper's 42 stimuli on
// its 3 scales at once against a real collector process, each answer POSTed
// as the page does (one message per trial, the participant's bearer
// token), some sent twice in a row and some twice at once, as retries
// are. The owner's JSON export is then checked against what was sent:
// every answer there once, with the value given. Prints answers per second
// and the latency percentiles of the answer requests.
//
// Usage: node scripts/collect-load.mjs [--participants 200] [--bin PATH]
// (default bin: $STYLEFILTER_BIN, else <CARGO_TARGET_DIR or target>/release/stylefilter).
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { createInterface } from 'node:readline';
import { fileURLToPath } from 'node:url';
import { takeOption } from './args.mjs';

export const REPO_ROOT = resolve(fileURLToPath(new URL('..', import.meta.url)));

/** The release CLI the e2e suite and this script run. */
export function collectorBin() {
  const targetDir = process.env.CARGO_TARGET_DIR ?? join(REPO_ROOT, 'target');
  return process.env.STYLEFILTER_BIN ?? join(targetDir, 'release', 'stylefilter');
}

/**
 * Starts `stylefilter collect` and reads its banner. Resolves to {child,
 * url, port, owner, links, stop()} once it serves (stop() is SIGKILL).
 */
export function startCollector({ bin = collectorBin(), db, designs = [], port = 0, app = REPO_ROOT, extra = [] }) {
  const args = ['collect', '--db', db, '--port', String(port), '--app', app, ...designs.flatMap((d) => ['--design', d]), ...extra];
  const child = spawn(bin, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  child.stderr.on('data', (c) => { stderr += c; });
  return new Promise((ok, fail) => {
    // A killed child has a signalCode and no exitCode: stopping it again
    // (a test's `after` hook after a mid-test stop) must not wait for an
    // exit that already happened.
    const exited = () => child.exitCode !== null || child.signalCode !== null;
    const info = { child, links: [], stop: () => new Promise((r) => { if (exited()) r(); else { child.once('exit', r); child.kill('SIGKILL'); } }) };
    child.once('error', fail);
    child.once('exit', (code) => fail(new Error(`collector exited (${code}) before serving: ${stderr}`)));
    createInterface({ input: child.stdout }).on('line', (line) => {
      const serving = line.match(/^serving .* at (http:\/\/[^/]+:(\d+)\/)$/);
      if (serving) { info.url = serving[1]; info.port = Number(serving[2]); }
      if (line.startsWith('owner token: ')) info.owner = line.slice('owner token: '.length);
      if (line.startsWith('participant link: ')) info.links.push(line.slice('participant link: '.length));
      if (line.startsWith('analysis view: ')) { child.removeAllListeners('exit'); ok(info); }
    });
  });
}

const scale = (id, left, right, leftAttributes, rightAttributes) => ({
  id, leftLabel: left, rightLabel: right, levels: [left, `Somewhat ${left.toLowerCase()}`, 'Neither', `Somewhat ${right.toLowerCase()}`, right],
  scores: [-1, -0.5, 0, 0.5, 1], leftAttributes, rightAttributes,
});

/** The paper's shape: 6 inputs and their 36 outputs through 6 filters, on 3 scales. */
export function paperShapedDesign(id = 'load') {
  const inputs = ['walk', 'run', 'wave', 'walk2', 'run2', 'wave2'];
  const filters = [['masc', 'masculine'], ['fem', 'feminine'], ['old', 'old'], ['child', 'childish'], ['sad', 'sad'], ['happy', 'happy']];
  const stimuli = inputs.map((i) => ({ id: i, label: i, kind: { type: 'input', clip: { name: i, url: `demo:demo_${i.replace('2', '')}_neutral`, embeddedBvh: null } }, practice: false, attentionCheck: null }));
  for (const i of inputs) {
    for (const [f, attribute] of filters) {
      stimuli.push({ id: `${i}+${f}`, label: `${i} + ${attribute}`, kind: { type: 'filtered', inputId: i, filterId: f, filterLink: null, attribute, alpha: 1.5 }, practice: false, attentionCheck: null });
    }
  }
  return {
    version: 1, id, title: 'Load', consentText: 'c', instructionsText: 'i', endText: 'e',
    scales: [scale('gender', 'Masculine', 'Feminine', ['masculine'], ['feminine']), scale('age', 'Elderish', 'Childish', ['old'], ['childish']), scale('emotion', 'Sad-looking', 'Happy-looking', ['sad'], ['happy'])],
    stimuli, minWatchSecs: 0, loopPlayback: true, showProgress: true, ordering: { type: 'random' },
  };
}

const percentile = (sorted, q) => sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];

/**
 * Runs the load and checks the export. Resolves to {answers, lost,
 * duplicated, wrong, answersPerSec, p50Ms, p99Ms, resends}.
 */
export async function runLoad({ participants = 200, bin = collectorBin(), log = console.log, seed = 1 } = {}) {
  const dir = mkdtempSync(join(tmpdir(), 'stylefilter-collect-load-'));
  const design = paperShapedDesign();
  const designPath = join(dir, 'design.json');
  writeFileSync(designPath, JSON.stringify(design));
  const collector = await startCollector({ bin, db: join(dir, 'answers.sqlite'), designs: [designPath] });
  // A small deterministic generator: the same answers on every run.
  let state = seed >>> 0;
  const random = () => { state = (state * 1664525 + 1013904223) >>> 0; return state / 2 ** 32; };
  const api = `${collector.url}api/studies/${design.id}/`;
  const expected = new Map(); // participant|trial|scale -> row
  const latenciesMs = [];
  let resends = 0;
  const post = async (path, body, token) => {
    const started = performance.now();
    const response = await fetch(`${api}${path}`, {
      method: 'POST', body: JSON.stringify(body),
      headers: { 'content-type': 'application/json', ...(token ? { authorization: `Bearer ${token}` } : {}) },
    });
    const text = await response.text();
    if (path === 'answers') latenciesMs.push(performance.now() - started);
    if (!response.ok) throw new Error(`${path}: HTTP ${response.status} ${text}`);
    return JSON.parse(text);
  };
  async function participant(p) {
    const participantId = `load-${p}`;
    const { token } = await post('participants', { participantId, sessionKey: `session-key-of-${participantId}` });
    const order = design.stimuli.map((s, i) => [random(), i]).sort((a, b) => a[0] - b[0]).map(([, i]) => i);
    for (const [trialIndex, k] of order.entries()) {
      const stimulus = design.stimuli[k];
      const rows = design.scales.map((s) => {
        const levelIndex = Math.floor(random() * 5);
        return {
          participantId, participantIndex: p, studyId: design.id, trialIndex, stimulusId: stimulus.id, practice: false, scale: s.id,
          score: s.scores[levelIndex], levelIndex, responseTimeMs: Math.round(random() * 5e5) / 100, seed, attentionCheck: false,
          urlParams: { PROLIFIC_PID: participantId },
        };
      });
      for (const r of rows) expected.set(`${participantId}|${trialIndex}|${r.scale}`, r);
      const message = { format: 'stylefilter-study-answer', version: 1, studyId: design.id, participantId, rows };
      const roll = random();
      if (roll < 0.05) {
        resends++; // a retry racing the first send (a reply lost, the page sent again)
        await Promise.all([post('answers', message, token), post('answers', message, token)]);
      } else {
        await post('answers', message, token);
        if (roll < 0.15) { resends++; await post('answers', message, token); } // a retry after a lost reply
      }
    }
  }
  try {
    const started = performance.now();
    await Promise.all(Array.from({ length: participants }, (_, p) => participant(p)));
    const seconds = (performance.now() - started) / 1000;
    const response = await fetch(`${api}results?format=json`, { headers: { authorization: `Bearer ${collector.owner}` } });
    if (!response.ok) throw new Error(`results: HTTP ${response.status}`);
    const stored = (await response.json()).responses;
    const seen = new Map();
    for (const r of stored) {
      const key = `${r.participantId}|${r.trialIndex}|${r.scale}`;
      seen.set(key, (seen.get(key) ?? 0) + 1);
    }
    const lost = [...expected.keys()].filter((k) => !seen.has(k)).length;
    const duplicated = [...seen.values()].reduce((n, c) => n + (c - 1), 0);
    const wrong = stored.filter((r) => JSON.stringify(r) !== JSON.stringify(expected.get(`${r.participantId}|${r.trialIndex}|${r.scale}`))).length;
    const sorted = [...latenciesMs].sort((a, b) => a - b);
    const result = {
      participants, answers: expected.size, stored: stored.length, lost, duplicated, wrong, resends,
      answersPerSec: expected.size / seconds, p50Ms: percentile(sorted, 0.5), p99Ms: percentile(sorted, 0.99),
    };
    log(`collect load: ${participants} participants x ${design.stimuli.length} stimuli x ${design.scales.length} scales = ${result.answers} answers `
      + `(${resends} messages resent) in ${seconds.toFixed(2)} s: ${result.answersPerSec.toFixed(0)} answers/s; `
      + `answer requests p50 ${result.p50Ms.toFixed(1)} ms, p99 ${result.p99Ms.toFixed(1)} ms; `
      + `stored ${result.stored}, lost ${lost}, duplicated ${duplicated}, wrong ${wrong}`);
    return result;
  } finally {
    await collector.stop();
    rmSync(dir, { recursive: true, force: true });
  }
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  const participants = Number(takeOption(args, '--participants', '200'));
  const bin = takeOption(args, '--bin', collectorBin());
  const result = await runLoad({ participants, bin });
  process.exitCode = result.lost || result.duplicated || result.wrong ? 1 : 0;
}
