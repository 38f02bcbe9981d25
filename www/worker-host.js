// The one stepper every Worker runs (the app's and the paper grid's
// www/worker.js, the study page's www/study/worker.js, the bench page's
// www/bench-worker.js): it starts the wasm, checks each message's envelope,
// hands it to the Worker's handler, posts replies with their bulk buffers
// transferred, steps long jobs in slices of about TARGET_STEP_MS (a
// macrotask between slices, so a cancel or an apply queued meanwhile is
// read), and reports a Rust panic as an `error` with code `panic`.
import init, * as wasm from '../pkg/stylefilter.js';
import { MSG, message, checkEnvelope } from './protocol.js';

const TARGET_STEP_MS = 30;

/** The buffers of the typed arrays in `msg` and one level down (a paper cell's frames). */
function transferOf(msg) {
  const buffers = new Set();
  const visit = (value, depth) => {
    if (value instanceof ArrayBuffer) buffers.add(value);
    else if (ArrayBuffer.isView(value)) buffers.add(value.buffer);
    else if (depth < 2 && value && typeof value === 'object' && !Array.isArray(value)) {
      for (const v of Object.values(value)) visit(v, depth + 1);
    }
  };
  visit(msg, 0);
  return [...buffers];
}

/**
 * Serves this Worker with `handle(msg, host)` (may be async). `host`:
 * {wasm, post(type, id, fields) -> message, send(message), run(step, onError),
 * fail(id, error, fields)}. `run` steps a job: `step(budget)` does about a
 * slice's work (`budget` grows or shrinks to keep a slice near
 * TARGET_STEP_MS) and returns whether work remains.
 */
export function serve(handle) {
  let panicked = false;
  // The Rust panic hook calls this (src/web/panic.rs); the trap that follows
  // is then already reported.
  self.stylefilterPanic = (text) => {
    panicked = true;
    self.postMessage(message(MSG.error, null, { code: 'panic', message: text }));
  };
  // `?module` in this script's URL: the page posts the wasm module it
  // already compiled as the first message, so this Worker does not compile
  // the same 3 MB again while the page starts (where that compile competed
  // with the GPU's start for the cores). Without it, or if the page's
  // compile failed, init fetches and compiles.
  let receiveModule = null;
  const ready = new URL(self.location.href).searchParams.has('module')
    ? new Promise((resolve) => { receiveModule = resolve; }).then((module) => init({ module_or_path: module }))
    : init();
  const send = (msg) => {
    self.postMessage(msg, transferOf(msg));
    return msg;
  };
  const host = {
    wasm,
    send,
    post: (type, id, fields) => send(message(type, id, fields)),
    fail(id, e, fields = {}) {
      if (!panicked) send(message(MSG.error, id, { code: e?.code ?? 'worker.exception', ...fields, message: String(e?.message ?? e) }));
    },
    run(step, onError) {
      let budget = 1;
      const slice = () => {
        if (panicked) return;
        const t0 = performance.now();
        let more;
        try {
          more = step(budget);
        } catch (e) {
          onError(e);
          return;
        }
        budget = wasm.nextBudget(budget, performance.now() - t0, TARGET_STEP_MS);
        if (more) setTimeout(slice, 0);
      };
      setTimeout(slice, 0);
    },
  };
  self.onmessage = async (event) => {
    const msg = event.data;
    if (receiveModule && msg && typeof msg === 'object' && 'wasmModule' in msg) {
      receiveModule(msg.wasmModule instanceof WebAssembly.Module ? msg.wasmModule : undefined);
      receiveModule = null;
      return;
    }
    const bad = checkEnvelope(msg);
    if (bad) {
      host.post(MSG.error, msg?.id ?? null, { code: 'protocol.envelope', message: bad });
      return;
    }
    try {
      await ready;
      await handle(msg, host);
    } catch (e) {
      host.fail(msg.id, e);
    }
  };
}
