// The Worker side of "Reproduce the paper": fetches the dataset files its
// rows need, feeds them to a wasm PaperSession, and steps it, posting
// progress and each finished cell (frames transferred). Between steps it
// yields to the event loop, so a paperCancel arrives within one step
// (a step is bounded to STEP_BUDGET_MS of work).
import { MSG, message } from '../protocol.js';
import { PAPER_MSG } from './paper-protocol.js';
import { loadDataset } from './dataset.js';

// One batch of steps runs this long before posting progress and yielding.
const STEP_BUDGET_MS = 40;
// Optimiser cycles per core step: small, so a batch can stop on time.
const CYCLES_PER_STEP = 2;

let session = null;
let cancelled = false;

const yieldToEvents = () => new Promise((resolve) => setTimeout(resolve, 0));

// One file per call to the app's loader (name checks, size cap, errors
// with URL and status): a missing file then fails only its own cells.
async function fetchFile(baseUrl, name) {
  const [{ bytes }] = await loadDataset({ baseUrl, names: [name], concurrency: 1 });
  return new Uint8Array(bytes);
}

async function run(wasm, msg, post) {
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
    post(message(PAPER_MSG.paperFile, msg.id, {
      name,
      ok: !fileError,
      code: fileError?.code ?? null,
      error: fileError ? String(fileError.message ?? fileError) : null,
    }));
  }
  const loadedMs = performance.now();
  let progress = null;
  // Wall time split by what a step did: a step that finished a cell was
  // applying and measuring closure, any other one was training.
  let trainMs = 0, applyMs = 0, cellsBefore = 0;
  while (!cancelled) {
    const batchStart = performance.now();
    do {
      const t0 = performance.now();
      progress = session.step(CYCLES_PER_STEP);
      const dt = performance.now() - t0;
      if (progress.cellsDone > cellsBefore) applyMs += dt;
      else trainMs += dt;
      cellsBefore = progress.cellsDone;
    } while (!progress.done && performance.now() - batchStart < STEP_BUDGET_MS);
    for (const cell of session.takeCells()) {
      const transfer = cell.ok ? [cell.inputFrames.buffer, cell.outputFrames.buffer] : [];
      post(message(PAPER_MSG.paperCell, msg.id, { cell }), transfer);
    }
    post(message(PAPER_MSG.paperProgress, msg.id, { progress }));
    if (progress.done) break;
    await yieldToEvents();
  }
  const endMs = performance.now();
  if (cancelled) {
    post(message(PAPER_MSG.paperCancelled, msg.id));
    return;
  }
  post(message(PAPER_MSG.paperDone, msg.id, {
    rows: msg.rows,
    fetchSecs: (loadedMs - startMs) / 1000,
    computeSecs: (endMs - loadedMs) / 1000,
    trainSecs: trainMs / 1000,
    applySecs: applyMs / 1000,
  }));
}

/**
 * Handles the paper* messages; returns true when `msg` was one. `post`
 * posts a message (with an optional transfer list).
 */
export function handlePaper(wasm, msg, post) {
  switch (msg.type) {
    case PAPER_MSG.paperStart:
      run(wasm, msg, post).catch((e) => {
        post(message(MSG.error, msg.id, { code: e?.code ?? 'worker.exception', message: String(e?.message ?? e) }));
      });
      return true;
    case PAPER_MSG.paperCancel:
      cancelled = true;
      return true;
    case PAPER_MSG.paperExport: {
      if (!session) throw Object.assign(new Error('no paper run in this worker'), { code: 'paper.state' });
      const text = msg.what === 'filter'
        ? session.filterJson(msg.attribute)
        : session.cellBvh(msg.attribute, msg.content);
      const bytes = new TextEncoder().encode(text);
      post(message(PAPER_MSG.paperExported, msg.id, { what: msg.what ?? 'bvh', bytes }), [bytes.buffer]);
      return true;
    }
    default:
      return false;
  }
}
