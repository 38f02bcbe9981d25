// The bench page's Worker: fetches the bench inputs with the dataset
// loader, builds the suite in wasm (src/web/bench.rs, the same workloads as
// `stylefilter bench`), and times one workload per stepper slice
// (www/worker-host.js), posting each figure as it comes.
import { serve } from './worker-host.js';
import { MSG } from './protocol.js';
import { loadDataset } from './app/dataset.js';

serve(async (msg, { wasm, post, run, fail }) => {
  if (msg.type !== MSG.benchRun) throw Object.assign(new Error(`unknown message type ${msg.type}`), { code: 'protocol.envelope' });
  const stage = (name, detail) => post(MSG.benchStage, msg.id, { stage: name, detail });
  stage('fetch', msg.baseUrl);
  const [largest, ...walks] = await loadDataset({
    baseUrl: msg.baseUrl,
    names: [msg.largest, ...msg.walks],
    onProgress: ({ done, total, name }) => stage('fetch', `${done}/${total} ${name}`),
  });
  stage('setup', 'parsing and training the filter the apply figures use');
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
  let next = 0;
  run(() => {
    if (next === names.length) {
      session.free();
      post(MSG.benchDone, msg.id, { setupSecs, names });
      return false;
    }
    stage('time', `${next + 1}/${names.length} ${names[next]}`);
    next += 1;
    post(MSG.benchResult, msg.id, { result: session.runNext() });
    return true;
  }, (e) => fail(msg.id, e));
});
