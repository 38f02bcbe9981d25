// The page's side of the study Worker: asks for a stimulus's clip, keeps
// each answer (a promise) so a trial shown twice or prepared ahead is
// computed once, and restarts the Worker after a panic.
import { MSG, message, checkEnvelope } from '../protocol.js';

export class StimulusLoader {
  constructor(design, { base = location.href, onPanic = () => {} } = {}) {
    this.design = design;
    this.base = base;
    this.onPanic = onPanic;
    this.cache = new Map();
    this.pending = new Map();
    this.nextId = 1;
    this.start();
  }

  start() {
    this.worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    this.worker.onmessage = (event) => {
      const msg = event.data;
      if (checkEnvelope(msg)) return;
      if (msg.type === MSG.error && msg.code === 'panic') {
        this.onPanic(msg.message);
        this.restart();
        return;
      }
      const waiter = this.pending.get(msg.id);
      this.pending.delete(msg.id);
      if (!waiter) return;
      if (msg.type === MSG.error) waiter.reject(Object.assign(new Error(msg.message), { code: msg.code }));
      else waiter.resolve(msg);
    };
  }

  restart() {
    this.worker.terminate();
    for (const w of this.pending.values()) w.reject(Object.assign(new Error('stimulus worker restarted'), { code: 'worker.restart' }));
    this.pending.clear();
    this.cache.clear();
    this.start();
  }

  /** The clip for stimulus `id`: {name, skeletonJson, frameTimeSecs, frameCount, frames}. */
  clip(id) {
    if (!this.cache.has(id)) {
      const stimulus = this.design.stimuli.find((s) => s.id === id);
      const input = stimulus.kind.type === 'filtered'
        ? this.design.stimuli.find((s) => s.id === stimulus.kind.inputId).kind.clip
        : null;
      const reqId = this.nextId++;
      const p = new Promise((resolve, reject) => {
        this.pending.set(reqId, { resolve, reject });
        this.worker.postMessage(message(MSG.studyStimulus, reqId, { stimulus, input, base: this.base }));
      });
      p.catch(() => this.cache.delete(id)); // failed: the next ask tries again
      this.cache.set(id, p);
    }
    return this.cache.get(id);
  }

  /** Frames are transferred, so the Player copy is the only one: keep a small window. */
  forget(id) {
    this.cache.delete(id);
  }
}
