// The Worker side of "Reproduce the paper": fetches the dataset files its
// rows need, feeds them to a wasm PaperSession, and has the stepper
// (www/worker-host.js) step it, posting progress and each finished cell
// (frames transferred). A paperCancel is read between slices.
import { MSG } from '../protocol.js';
import { loadDataset } from './dataset.js';

// Optimiser cycles per core step: small, so a slice can stop on time.
const CYCLES_PER_STEP = 2;

let session = null;
let cancelled = false;

// One file per call to the app's loader (name checks, size cap, errors
// with URL and status): a missing file then fails only its own cells.
async function fetchFile(baseUrl, name) {
  const [{ bytes }] = await loadDataset({ baseUrl, names: [name], concurrency: 1 });
  return new Uint8Array(bytes);
}

async function run(msg, { wasm, post, run: step, fail }) {
  cancelled = false;
  session?.free();
  session = new wasm.PaperSession(Uint32Array.from(msg.rows));
  const names = wasm.paperFileNames(Uint32Array.from(msg.rows));
  const startMs = performance.now();
  // Fetch in parallel; parse in order as they arrive.
  const loads = names.map((name) => fetchFile(msg.baseUrl, name).then((bytes) => ({ name, bytes }), (error) => ({ name, error })));
  for (const load of loads) {
    const { name, bytes, error } = await load;
    let fileError = error;
    if (!fileError) {
      try {
        session.addClip(name, bytes);
      } catch (e) {
        fileError = e;
      }
    }
    post(MSG.paperFile, msg.id, {
      name,
      ok: !fileError,
      code: fileError?.code ?? null,
      error: fileError ? String(fileError.message ?? fileError) : null,
    });
  }
  const loadedMs = performance.now();
  // Wall time split by what a step did: a step that finished a cell was
  // applying and measuring closure, any other one was training.
  let trainMs = 0, applyMs = 0, cellsBefore = 0;
  const ours = session;
  step((budget) => {
    if (ours !== session) return false; // a newer run replaced this one
    if (cancelled) {
      post(MSG.paperCancelled, msg.id);
      return false;
    }
    let progress;
    for (let i = 0; i < budget && !progress?.done; i++) {
      const t0 = performance.now();
      progress = session.step(CYCLES_PER_STEP);
      const dt = performance.now() - t0;
      if (progress.cellsDone > cellsBefore) applyMs += dt;
      else trainMs += dt;
      cellsBefore = progress.cellsDone;
    }
    for (const cell of session.takeCells()) post(MSG.paperCell, msg.id, { cell });
    post(MSG.paperProgress, msg.id, { progress });
    if (!progress.done) return true;
    const endMs = performance.now();
    post(MSG.paperDone, msg.id, {
      rows: msg.rows,
      fetchSecs: (loadedMs - startMs) / 1000,
      computeSecs: (endMs - loadedMs) / 1000,
      trainSecs: trainMs / 1000,
      applySecs: applyMs / 1000,
    });
    return false;
  }, (e) => fail(msg.id, e));
}

/** Handles the paper* messages; returns true when `msg` was one. */
export function handlePaper(msg, host) {
  switch (msg.type) {
    case MSG.paperStart:
      run(msg, host).catch((e) => host.fail(msg.id, e));
      return true;
    case MSG.paperCancel:
      cancelled = true;
      return true;
    case MSG.paperExport: {
      if (!session) throw Object.assign(new Error('no paper run in this worker'), { code: 'paper.state' });
      const text = msg.what === 'filter'
        ? session.filterJson(msg.attribute)
        : session.cellBvh(msg.attribute, msg.content);
      host.post(MSG.paperExported, msg.id, { what: msg.what ?? 'bvh', bytes: new TextEncoder().encode(text) });
      return true;
    }
    default:
      return false;
  }
}
