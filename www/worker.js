// Module Worker running the same wasm as the page. The protocol lives in
// Rust (src/app/workspace/session.rs): this file only moves headers and bulk
// buffers across and steps training jobs between messages, so a cancel is
// read within one step (each step is sized to about TARGET_STEP_MS).
import init, * as wasm from '../pkg/stylefilter.js';
import { MSG, message, checkEnvelope } from './protocol.js';
import { handlePaper } from './app/paper-worker.js';

const TARGET_STEP_MS = 30;

let panicked = false;

// The Rust panic hook calls this (see src/web/panic.rs); the trap that
// follows is then already reported.
self.stylefilterPanic = (text) => {
  panicked = true;
  self.postMessage(message(MSG.error, null, { code: 'panic', message: text }));
};

// `?module` in this script's URL: the page posts the wasm module it already
// compiled (index.html starts that as the page begins) as the first
// message, so this Worker does not compile the same 3 MB again while the
// page starts, where that compile competed with the GPU's start for the
// cores. Without it (or if the page's compile failed) init fetches and
// compiles as before.
let receiveModule = null;
const ready = new URL(import.meta.url).searchParams.has('module')
  ? new Promise((resolve) => { receiveModule = resolve; }).then((module) => init({ module_or_path: module }))
  : init();
let session = null;
/** jobId -> {startedMs, budget}; a job leaves when it ends or is cancelled. */
const jobs = new Map();

/** Posts a session result: the header plus its bulk data, transferred. */
function post(out) {
  const msg = JSON.parse(out.header);
  const transfer = [];
  if (out.frames) {
    msg.frames = out.frames;
    transfer.push(out.frames.buffer);
  }
  if (out.bytes) {
    msg.bytes = out.bytes.buffer;
    transfer.push(msg.bytes);
  }
  if (out.values) {
    msg.values = out.values;
    transfer.push(out.values.buffer);
  }
  self.postMessage(msg, transfer);
  return msg;
}

// A macrotask per step lets queued messages (cancel, apply) run in between.
function schedule(jobId) {
  setTimeout(() => stepJob(jobId), 0);
}

function stepJob(jobId) {
  const job = jobs.get(jobId);
  if (!job || panicked) return;
  const t0 = performance.now();
  let out;
  try {
    out = session.step(jobId, job.budget, (t0 - job.startedMs) / 1000);
  } catch (e) {
    jobs.delete(jobId);
    if (!panicked) self.postMessage(message(MSG.error, null, { code: 'worker.exception', jobId, message: String(e?.message ?? e) }));
    return;
  }
  if (!out) {
    jobs.delete(jobId);
    return;
  }
  job.budget = wasm.nextBudget(job.budget, performance.now() - t0, TARGET_STEP_MS);
  const msg = post(out);
  if (msg.type === MSG.progress && jobs.has(jobId)) schedule(jobId);
  else jobs.delete(jobId);
}

self.onmessage = async (event) => {
  const msg = event.data;
  if (receiveModule && msg && typeof msg === 'object' && 'wasmModule' in msg) {
    receiveModule(msg.wasmModule instanceof WebAssembly.Module ? msg.wasmModule : undefined);
    receiveModule = null;
    return;
  }
  const bad = checkEnvelope(msg);
  if (bad) {
    self.postMessage(message(MSG.error, msg?.id ?? null, { code: 'protocol.envelope', message: bad }));
    return;
  }
  try {
    await ready;
    // The paper grid's long run posts many replies; its handler owns them.
    if (handlePaper(wasm, msg, (reply, transfer = []) => self.postMessage(reply, transfer))) return;
    session ??= new wasm.WorkerSession();
    if (msg.type === MSG.cancel) jobs.delete(msg.jobId);
    const { bytes, ...header } = msg;
    const out = session.handle(JSON.stringify(header), bytes ? new Uint8Array(bytes) : undefined);
    post(out);
    if (out.startJob) {
      jobs.set(out.startJob, { startedMs: performance.now(), budget: 1 });
      schedule(out.startJob);
    }
  } catch (e) {
    if (panicked) return;
    self.postMessage(message(MSG.error, msg.id, { code: e?.code ?? 'worker.exception', message: String(e?.message ?? e) }));
  }
};
