// The app's Worker (and the paper grid's, www/app/paper-worker.js): the
// protocol lives in Rust (src/app/workspace/session.rs); this hands it each
// header with its bulk bytes and steps the training jobs it starts.
import { serve } from './worker-host.js';
import { MSG } from './protocol.js';
import { handlePaper } from './app/paper-worker.js';

let session = null;

/** A session result as a message: the header plus its bulk data. */
function reply(out) {
  const msg = JSON.parse(out.header);
  for (const key of ['frames', 'values']) if (out[key]) msg[key] = out[key];
  if (out.bytes) msg.bytes = out.bytes.buffer;
  return msg;
}

serve((msg, host) => {
  if (handlePaper(msg, host)) return;
  session ??= new host.wasm.WorkerSession();
  const { bytes, ...header } = msg;
  const out = session.handle(JSON.stringify(header), bytes ? new Uint8Array(bytes) : undefined);
  host.send(reply(out));
  const jobId = out.startJob;
  if (!jobId) return;
  const startedMs = performance.now();
  host.run((budget) => {
    // Undefined once the job is gone (finished or cancelled).
    const step = session.step(jobId, budget, (performance.now() - startedMs) / 1000);
    return Boolean(step) && host.send(reply(step)).type === MSG.progress;
  }, (e) => host.fail(null, e, { code: 'worker.exception', jobId }));
});
