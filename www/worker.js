// Module Worker running the same wasm as the page: long work happens here,
// bulk results go back as transferred typed arrays.
import init, * as wasm from '../pkg/stylefilter.js';
import { MSG, message, checkEnvelope } from './protocol.js';
import { handlePaper } from './app/paper-worker.js';

let panicked = false;

// The Rust panic hook calls this (see src/web/panic.rs); the trap that
// follows is then already reported.
self.stylefilterPanic = (text) => {
  panicked = true;
  self.postMessage(message(MSG.error, null, { code: 'panic', message: text }));
};

const ready = init();

function handle(msg) {
  switch (msg.type) {
    case MSG.hello:
      return [message(MSG.ready, msg.id, { version: wasm.version(), demos: wasm.demoNames() }), []];
    case MSG.demoClip: {
      const clip = wasm.demoClip(msg.name, msg.cycles ?? 2);
      const reply = message(MSG.demoClipDone, msg.id, {
        name: clip.name,
        skeletonJson: clip.skeletonJson,
        frameTimeSecs: clip.frameTimeSecs,
        channelCount: clip.channelCount,
        frameCount: clip.frameCount,
        frames: clip.frames,
      });
      return [reply, [clip.frames.buffer]];
    }
    case MSG.debugPanic:
      wasm.debugPanic('worker');
      return [null, []];
    default:
      return [message(MSG.error, msg.id, { code: 'protocol.unknown_type', message: `unknown message type ${msg.type}` }), []];
  }
}

self.onmessage = async (event) => {
  const msg = event.data;
  const bad = checkEnvelope(msg);
  if (bad) {
    self.postMessage(message(MSG.error, msg?.id ?? null, { code: 'protocol.envelope', message: bad }));
    return;
  }
  try {
    await ready;
    // The paper grid's long run posts many replies; its handler owns them.
    if (handlePaper(wasm, msg, (reply, transfer = []) => self.postMessage(reply, transfer))) return;
    const [reply, transfer] = handle(msg);
    if (reply) self.postMessage(reply, transfer);
  } catch (e) {
    if (panicked) return;
    self.postMessage(message(MSG.error, msg.id, { code: e?.code ?? 'worker.exception', message: String(e?.message ?? e) }));
  }
};
