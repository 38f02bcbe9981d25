// The browser bench page: runs the bench suite (src/app/bench_suite.rs, the
// same workloads `stylefilter bench` runs natively) inside a Worker and
// prints each figure as it arrives. Query parameters: dataset=<folder URL>
// (default: the public copy), min_secs=<seconds timed per workload,
// default 1>, cold=N (each workload timed as N separate calls with no
// warm-up, the fastest shown: quick runs; cold=1 is the first call alone).
// When finished, body[data-bench="done"] is set and
// window.benchFigures holds {setupSecs, results} for tests/e2e/bench.test.mjs.
import { MSG, message, checkEnvelope } from './protocol.js';
import { BENCH_LARGEST, BENCH_WALKS, DEFAULT_BASE_URL, ATTRIBUTION, SOURCE_URL } from './app/dataset.js';

const params = new URLSearchParams(location.search);
const baseUrl = params.get('dataset') ?? DEFAULT_BASE_URL;
const minSecs = Number(params.get('min_secs') ?? 1);
const cold = Math.max(0, Math.floor(Number(params.get('cold') ?? 0)) || 0);
const body = document.body;
const statusLine = document.getElementById('status');
const banner = document.getElementById('banner');
const rows = document.querySelector('#figures tbody');

document.getElementById('about').textContent =
  `Inputs from ${baseUrl}: ${BENCH_LARGEST} (parse, write, kinematics, features) and the walks ` +
  `${BENCH_WALKS.join(', ')} (one elderish filter, paper preset). ` +
  (cold === 1 ? 'Each workload timed once, cold (no warm-up)' : cold > 1 ? `Each workload timed as ${cold} separate calls, the first cold (no warm-up run), the fastest shown (slowest in brackets)` : `Each workload: one untimed warm-up, then at least ${minSecs} s timed`) +
  '; figures are time per iteration inside a Worker.';
document.getElementById('licence').textContent = `${ATTRIBUTION} Source: ${SOURCE_URL}`;

function showError(code, text) {
  banner.hidden = false;
  banner.textContent = `Error (${code}): ${text}`;
  body.dataset.error = code;
  statusLine.textContent = 'failed';
}

// Per-second rates the issues quote: frames per second for kinematics and
// features (the name ends in <frames>x<joints>), files per second otherwise.
function perSecond(result) {
  const frames = /_(\d+)x\d+$/.exec(result.name);
  const rate = 1 / result.secs_per_iter;
  return frames ? `${Math.round(rate * Number(frames[1])).toLocaleString('en')} frames/s` : `${rate.toFixed(2)} /s`;
}

function addRow(result) {
  const tr = document.createElement('tr');
  const cells = result.error
    ? [result.name, 'failed', result.error, '', '']
    : [
        result.name,
        String(result.iterations),
        (result.secs_per_iter * 1e3).toFixed(3) + (result.slowest_secs == null ? '' : ` (${(result.slowest_secs * 1e3).toFixed(3)})`),
        result.throughput_mb_per_s == null ? '–' : result.throughput_mb_per_s.toFixed(1),
        perSecond(result),
      ];
  for (const text of cells) {
    const td = document.createElement('td');
    td.textContent = text;
    tr.append(td);
  }
  rows.append(tr);
}

const results = [];
const worker = new Worker(new URL('./bench-worker.js', import.meta.url), { type: 'module' });
worker.onerror = (e) => {
  e.preventDefault();
  showError('worker', e.message || 'the bench worker failed to start');
};
worker.onmessage = (event) => {
  const msg = event.data;
  const bad = checkEnvelope(msg);
  if (bad) return showError('protocol.envelope', bad);
  switch (msg.type) {
    case MSG.benchStage:
      statusLine.textContent = `${msg.stage}: ${msg.detail}`;
      break;
    case MSG.benchResult:
      results.push(msg.result);
      addRow(msg.result);
      break;
    case MSG.benchDone:
      window.benchFigures = { setupSecs: msg.setupSecs, results };
      statusLine.textContent = `done: ${results.length} workloads; setup (parse + one training) ${msg.setupSecs.toFixed(2)} s`;
      body.dataset.bench = 'done';
      break;
    case MSG.error:
      showError(msg.code, msg.message);
      break;
    default:
      showError('protocol.unknown_type', `unknown message type ${msg.type}`);
  }
};
worker.postMessage(message(MSG.benchRun, 1, { baseUrl, largest: BENCH_LARGEST, walks: [...BENCH_WALKS], minSecs, cold }));
