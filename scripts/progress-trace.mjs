// How honest the page's "about N s left" is in wasm: the cases of
// `cargo run --release --example progress_trace` (examples/progress_trace.rs),
// trained through the Worker's own door (WorkerSession from pkg/, built by
// scripts/build-web.sh) and stepped as www/worker.js steps them: a budget
// sized by nextBudget to about 30 ms a step, the elapsed time read before
// each step. Prints per training the stage times and the estimate's error
// at 10, 25, 50 and 75 % of the run (the estimate shown then minus the time
// really left then; positive: the page said more was left).
//
// The clock is this process's CPU time (process.cpuUsage, user + system),
// so other work on a shared machine does not bend the figures; --wall
// uses performance.now() instead.
//
// --calibrate: one step per unit of work (a content's phase matching, a GP
// part; the Learner stops at the end of each), printing each unit's
// measured nanoseconds in the order `progress_trace --calibrate` prints the
// units and their sizes (the sizes are the same on both doors).
//
//   node scripts/progress-trace.mjs [DATA_DIR] [--trace] [--wall] [--calibrate]
import { readFileSync } from 'node:fs';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { PROTOCOL_VERSION } from '../www/protocol.js';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const trace = args.includes('--trace');
const dataDir = args.find((a) => !a.startsWith('--')) ?? join(root, '../shared/data/bandai-namco-1/data');
const TARGET_STEP_MS = 30; // www/worker.js
const MARKS = [0.1, 0.25, 0.5, 0.75];
const wall = args.includes('--wall');
/** Milliseconds on the chosen clock. */
const now = wall ? () => performance.now() : () => { const u = process.cpuUsage(); return (u.user + u.system) / 1000; };

globalThis.stylefilterPanic = (text) => { throw new Error(`wasm panic: ${text}`); };
const wasm = await import(join(root, 'pkg/stylefilter.js'));
await wasm.default({ module_or_path: readFileSync(join(root, 'pkg/stylefilter_bg.wasm')) });

let nextId = 1;
const header = (type, fields) => JSON.stringify({ ...fields, v: PROTOCOL_VERSION, id: nextId++, type });
function handle(session, type, fields, bytes) {
  const reply = JSON.parse(session.handle(header(type, fields), bytes).header);
  if (reply.type === 'error') throw new Error(`${type}: ${reply.code} ${reply.message}`);
  return reply;
}

function walkCase(style, attribute) {
  const takes = [['normal_001', null], ['normal_002', null], [`${style}_001`, attribute], [`${style}_002`, attribute]];
  return takes.map(([take, attr]) => {
    const name = `dataset-1_walk_${take}.bvh`;
    return {
      id: take,
      load: (s) => handle(s, 'loadClip', { clipId: take, name }, new Uint8Array(readFileSync(join(dataDir, name)))),
      role: attr ? { role: 'styled', attribute: attr } : { role: 'neutral' },
    };
  });
}
const demoCase = () => [
  ['demo_walk_neutral', { role: 'neutral' }],
  ['demo_walk_old', { role: 'styled', attribute: 'elderish' }],
].map(([name, role]) => ({ id: name, load: (s) => handle(s, 'demoClip', { clipId: name, name, cycles: 3 }), role }));

const CASES = [
  ['bench walks (normal, old)', walkCase('old', 'elderish')],
  ['sad walks (normal, sad)', walkCase('sad', 'sad')],
  ['demo walks (page)', demoCase()],
];

/** Trains one case to the end as the Worker does; every report. */
function run(clips, preset) {
  const session = new wasm.WorkerSession();
  for (const c of clips) c.load(session);
  const specs = clips.map((c) => ({ clipId: c.id, content: 'walk', ...c.role }));
  const out = session.handle(header('train', { jobId: 'j', clips: specs, params: { preset } }));
  if (!out.startJob) throw new Error(`train: ${out.header}`);
  const started = now();
  const reports = [];
  let budget = 1;
  let fractionBefore = 0;
  for (;;) {
    const t0 = now();
    const step = session.step('j', budget, (t0 - started) / 1000);
    const t1 = now();
    budget = wasm.nextBudget(budget, t1 - t0, TARGET_STEP_MS);
    const msg = JSON.parse(step.header);
    if (msg.type === 'error') throw new Error(`${msg.code} ${msg.message}`);
    const p = msg.progress;
    reports.push({ startSecs: (t0 - started) / 1000, endSecs: (t1 - started) / 1000, fraction: p.fractionDone, fractionBefore, stage: p.stage, estimate: p.estimatedRemainingSecs });
    fractionBefore = p.fractionDone;
    if (msg.type === 'trained') break;
  }
  session.free();
  return reports;
}

/** One step per unit; each step's nanoseconds. */
function calibrate(clips, preset) {
  const session = new wasm.WorkerSession();
  for (const c of clips) c.load(session);
  const specs = clips.map((c) => ({ clipId: c.id, content: 'walk', ...c.role }));
  session.handle(header('train', { jobId: 'j', clips: specs, params: { preset } }));
  const steps = [];
  for (;;) {
    const t0 = now();
    const msg = JSON.parse(session.step('j', 0xffffffff, 0).header);
    steps.push(Math.round((now() - t0) * 1e6));
    if (msg.type === 'error') throw new Error(`${msg.code} ${msg.message}`);
    if (msg.type === 'trained') break;
  }
  session.free();
  return steps;
}

// V8 compiles wasm functions again, optimised, once they run hot, on other
// threads whose CPU time process.cpuUsage counts: one untimed training
// per preset first, so the figures are of the code a page runs after
// its first seconds.
for (const preset of ['paper', 'unified']) run(demoCase(), preset);

if (args.includes('--calibrate')) {
  for (const [name, clips] of CASES) {
    for (const preset of ['paper', 'unified']) {
      for (const ns of calibrate(clips, preset)) console.log(`${name}\t${preset}\t${ns}`);
    }
  }
  process.exit(0);
}

/** src/app/protocol.rs estimate_remaining_secs, to compare both pairings on one run. */
function estimate(fraction, elapsedSecs) {
  if (fraction >= 1) return 0;
  return fraction >= 0.02 ? elapsedSecs * (1 - fraction) / fraction : null;
}

/** The estimate shown at mark·T minus the time really left then; `pairing`:
 *  'stepEnd' pairs the elapsed time read before a step with the step's own
 *  fraction (before ProgressPayload::estimated_from), 'clockRead' with the
 *  fraction when it was read, 'payload' takes the build's own estimate. */
function errorAt(reports, mark, pairing) {
  const total = reports.at(-1).endSecs;
  const at = mark * total;
  const shown = reports.findLast((r) => r.endSecs <= at);
  if (!shown) return null;
  const e = pairing === 'payload' ? shown.estimate
    : estimate(pairing === 'stepEnd' ? shown.fraction : shown.fractionBefore, shown.startSecs);
  return e == null ? null : e - (total - at);
}

console.log(`clock: ${wall ? 'wall' : 'process CPU time'}`);
console.log('case | preset | total s | phase s | error at 10/25/50/75 % (s) | mean |error| % of total | estimate from');
for (const [name, clips] of CASES) {
  for (const preset of ['paper', 'unified']) {
    const reports = run(clips, preset);
    const total = reports.at(-1).endSecs;
    const phaseEnd = reports.find((r) => r.stage !== 'phaseMatching')?.startSecs ?? total;
    for (const [pairing, label] of [['stepEnd', 'step-end fraction'], ['clockRead', 'fraction at clock read'], ['payload', 'this build\'s payload']]) {
      const errors = MARKS.map((m) => errorAt(reports, m, pairing));
      const known = errors.filter((e) => e !== null).map(Math.abs);
      const mean = known.reduce((a, b) => a + b, 0) / Math.max(known.length, 1);
      const shown = errors.map((e) => (e === null ? '-' : `${e >= 0 ? '+' : ''}${e.toFixed(2)}`));
      console.log(`${name} | ${preset} | ${total.toFixed(2)} | ${phaseEnd.toFixed(2)} (${(100 * phaseEnd / total).toFixed(0)} %) | ${shown.join(' ')} | ${(100 * mean / total).toFixed(0)} % | ${label}`);
    }
    if (trace) for (const r of reports) console.log(`  ${r.startSecs.toFixed(3)} ${r.endSecs.toFixed(3)} ${r.fraction.toFixed(4)} ${r.stage}`);
  }
}
