// The bench page's module Worker: fetches the bench inputs with the dataset
// loader, builds the suite in wasm (src/web/bench.rs, the same workloads as
// `stylefilter bench`), and times one workload per step, posting each figure
// as it comes so the page shows progress.
import init, * as wasm from '../pkg/stylefilter.js';
import { message, checkEnvelope } from './protocol.js';
import { BENCH_MSG } from './bench-protocol.js';
import { loadDataset } from './app/dataset.js';

let panicked = false;
self.stylefilterPanic = (text) => {
  panicked = true;
  self.postMessage(message(BENCH_MSG.error, null, { code: 'panic', message: text }));
};

const ready = init();

async function run(msg) {
  const post = (type, fields) => self.postMessage(message(type, msg.id, fields));
  post(BENCH_MSG.stage, { stage: 'fetch', detail: msg.baseUrl });
  const files = await loadDataset({
    baseUrl: msg.baseUrl,
    names: [msg.largest, ...msg.walks],
    onProgress: ({ done, total, name }) => post(BENCH_MSG.stage, { stage: 'fetch', detail: `${done}/${total} ${name}` }),
  });
  await ready;
  const [largest, ...walks] = files;
  post(BENCH_MSG.stage, { stage: 'setup', detail: 'parsing and training the filter the apply figures use' });
  const setupStart = performance.now();
  const session = new wasm.BenchSession(
    largest.name,
    new Uint8Array(largest.bytes),
    walks.map((w) => w.name),
    walks.map((w) => new Uint8Array(w.bytes)),
    msg.minSecs,
    Number(msg.cold) || 0,
  );
  const setupSecs = (performance.now() - setupStart) / 1000;
  const names = session.names();
  for (let i = 0; i < names.length; i++) {
    post(BENCH_MSG.stage, { stage: 'time', detail: `${i + 1}/${names.length} ${names[i]}` });
    // Yield to the event loop between workloads so messages flow.
    await new Promise((r) => setTimeout(r, 0));
    post(BENCH_MSG.result, { result: session.runNext() });
  }
  session.free();
  post(BENCH_MSG.done, { setupSecs, names });
}

self.onmessage = async (event) => {
  const msg = event.data;
  const bad = checkEnvelope(msg);
  if (bad || msg.type !== BENCH_MSG.run) {
    self.postMessage(message(BENCH_MSG.error, msg?.id ?? null, { code: 'protocol.envelope', message: bad ?? `unknown message type ${msg.type}` }));
    return;
  }
  try {
    await run(msg);
  } catch (e) {
    if (panicked) return;
    self.postMessage(message(BENCH_MSG.error, msg.id, { code: e?.code ?? 'worker.exception', message: String(e?.message ?? e) }));
  }
};
