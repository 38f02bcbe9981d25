// A pool of module Workers, each running the wasm with its own session.
// Slot 0 serves the page (parsing, applying, exporting); training jobs go
// to the slot the page's model picks (the least busy, preferring the
// others: src/app/page_model.rs), so several filters train at once.
// Workers start on first use, up to the pool size.
//
// The page owns everything a Worker holds (clip bytes, filter bytes): a
// Worker that panics is restarted with empty caches, and `ensureClip` /
// `ensureFilter` re-send what the next request needs. A clip the user
// removed (`removeClip`) is marked so on the page's clip object, and
// `ensureClip` refuses it: no path (a retrain, a restarted Worker, a late
// apply) can send it to a Worker again.
import { MSG, message, checkEnvelope } from '../protocol.js';

/** Pool size from the machine: every core, at least 2, at most 8. */
export function poolSize(hardwareConcurrency = navigator.hardwareConcurrency) {
  return Math.max(2, Math.min(8, Number(hardwareConcurrency) || 2));
}

function removedError(clip) {
  return Object.assign(new Error(`${clip.name} was removed from the clip list`), { code: 'app.clip_removed', clipId: clip.id });
}

export class WorkerPool {
  /**
   * @param {{size?: number, workerUrl: URL, wasmModule?: Promise<WebAssembly.Module|undefined>, onPanic: (slot: number, text: string) => void,
   *          onRestart: (slot: number) => void, onError: (code: string, text: string) => void}} options
   */
  constructor({ size = poolSize(), workerUrl, wasmModule, onPanic, onRestart, onError }) {
    this.size = size;
    this.workerUrl = workerUrl;
    /** The page's compiled wasm (a promise of a WebAssembly.Module, or
     * undefined): each Worker gets it instead of compiling its own. */
    this.wasmModule = wasmModule;
    this.onPanic = onPanic;
    this.onRestart = onRestart;
    this.onError = onError;
    this.slots = [];
    this.nextId = 1;
    /** jobId -> {slot, onProgress, resolve, reject} */
    this.jobs = new Map();
  }

  /** Starts slot `i` (or restarts it); resolves with its `ready` reply. */
  start(i) {
    let url = this.workerUrl;
    if (this.wasmModule) {
      url = new URL(this.workerUrl);
      url.searchParams.set('module', '1');
    }
    const worker = new Worker(url, { type: 'module' });
    const slot = { index: i, worker, pending: new Map(), clips: new Map(), filters: new Map(), jobs: new Set() };
    this.slots[i] = slot;
    // First in the Worker's queue once compiled; requests posted meanwhile
    // wait in the Worker for it (worker.js).
    if (this.wasmModule) {
      Promise.resolve(this.wasmModule).then((module) => worker.postMessage({ wasmModule: module }), () => worker.postMessage({ wasmModule: undefined }));
    }
    worker.onmessage = (event) => this.receive(slot, event.data);
    worker.onerror = (e) => {
      e.preventDefault();
      this.onError('worker', e.message || 'worker failed to start');
    };
    slot.ready = this.request(i, MSG.hello);
    return slot.ready;
  }

  slot(i) {
    if (!this.slots[i]) this.start(i);
    return this.slots[i];
  }

  receive(slot, msg) {
    if (this.slots[slot.index] !== slot) return; // a terminated Worker's last words
    const bad = checkEnvelope(msg);
    if (bad) return this.onError('protocol.envelope', bad);
    if (msg.type === MSG.error && msg.code === 'panic') {
      this.onPanic(slot.index, msg.message);
      this.restart(slot.index);
      return;
    }
    const job = msg.jobId ? this.jobs.get(msg.jobId) : undefined;
    const waiter = slot.pending.get(msg.id);
    if (waiter) slot.pending.delete(msg.id);
    if (job && job.slot === slot.index && [MSG.progress, MSG.trained, MSG.error, MSG.cancelled].includes(msg.type)) {
      if (msg.type === MSG.progress) job.onProgress(msg.progress);
      else this.endJob(msg.jobId, msg);
      return;
    }
    if (!waiter) {
      if (msg.type === MSG.error) this.onError(msg.code, msg.message);
      return;
    }
    if (msg.type === MSG.error) waiter.reject(Object.assign(new Error(msg.message), msg));
    else waiter.resolve(msg);
  }

  endJob(jobId, msg) {
    const job = this.jobs.get(jobId);
    if (!job) return;
    this.jobs.delete(jobId);
    this.slots[job.slot]?.jobs.delete(jobId);
    if (msg.type === MSG.trained) job.resolve(msg);
    else if (msg.type === MSG.cancelled) job.reject(Object.assign(new Error('training was cancelled'), { code: 'filter.cancelled' }));
    else job.reject(Object.assign(new Error(msg.message), msg));
  }

  /** Terminates slot `i` and starts a fresh Worker; its work is rejected. */
  restart(i) {
    const old = this.slots[i];
    old.worker.terminate();
    const gone = Object.assign(new Error('the worker was restarted'), { code: 'worker.restarted' });
    for (const waiter of old.pending.values()) waiter.reject(gone);
    for (const jobId of old.jobs) this.endJob(jobId, { type: MSG.error, message: gone.message, code: gone.code });
    this.start(i).then(() => this.onRestart(i), () => {});
  }

  /** Sends a request to slot `i`; resolves with the reply message. */
  request(i, type, fields = {}, transfer = []) {
    const slot = this.slot(i);
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      slot.pending.set(id, { resolve, reject });
      slot.worker.postMessage(message(type, id, fields), transfer);
    });
  }

  /** Fire and forget (e.g. a deliberate panic for the tests). */
  post(i, type, fields = {}) {
    this.slot(i).worker.postMessage(message(type, this.nextId++, fields));
  }

  /**
   * Makes sure slot `i` holds clip `clip` ({id, name, source}); a copy of
   * the page's bytes is transferred, so the page keeps its own.
   */
  ensureClip(i, clip) {
    if (clip.removed) return Promise.reject(removedError(clip));
    const slot = this.slot(i);
    let loaded = slot.clips.get(clip.id);
    if (!loaded) {
      loaded = clip.source.kind === 'demo'
        ? this.request(i, MSG.demoClip, { clipId: clip.id, name: clip.source.name, cycles: clip.source.cycles })
        : (() => {
          const copy = clip.source.bytes.slice(0);
          return this.request(i, MSG.loadClip, { clipId: clip.id, name: clip.name, bytes: copy }, [copy]);
        })();
      slot.clips.set(clip.id, loaded);
      loaded.catch(() => slot.clips.delete(clip.id));
    }
    return loaded;
  }

  /**
   * Takes clip `clip` out of every Worker that holds it or is loading it
   * (a `removeClip` queued behind the `loadClip` still in that Worker's
   * queue removes what it loads), and marks it removed so ensureClip never
   * sends it again. Slots that never had it, or a Worker restarted since,
   * get nothing: theirs is already clean. Resolves with
   * [{slot, preparedDropped}] once every Worker has answered; a slot whose
   * load failed (a broken file) answers `workspace.unknown_clip`, which
   * counts as removed.
   */
  removeClip(clip) {
    clip.removed = true;
    const replies = [];
    for (const slot of this.slots) {
      if (!slot?.clips.has(clip.id)) continue;
      slot.clips.delete(clip.id);
      const reply = this.request(slot.index, MSG.removeClip, { clipId: clip.id }).then(
        (msg) => ({ slot: slot.index, preparedDropped: msg.preparedDropped }),
        (e) => {
          // Not there (its load failed) or its Worker restarted: gone either way.
          if (e.code === 'workspace.unknown_clip' || e.code === 'worker.restarted') return { slot: slot.index, preparedDropped: 0 };
          throw e;
        },
      );
      replies.push(reply);
    }
    return Promise.all(replies);
  }

  /** Which slots the page believes hold clip `clipId` (tests). */
  slotsHolding(clipId) {
    return this.slots.filter((s) => s?.clips.has(clipId)).map((s) => s.index);
  }

  /** Makes sure slot `i` holds filter `filter` ({id, bytes}). */
  ensureFilter(i, filter) {
    const slot = this.slot(i);
    let loaded = slot.filters.get(filter.id);
    if (!loaded) {
      const copy = filter.bytes.slice(0);
      loaded = this.request(i, MSG.loadFilter, { filterId: filter.id, bytes: copy }, [copy]);
      slot.filters.set(filter.id, loaded);
      loaded.catch(() => slot.filters.delete(filter.id));
    }
    return loaded;
  }

  /** Each slot's running jobs, -1 for a Worker not started: what
   *  src/app/page_model.rs `training_slot` picks a job's slot from. */
  slotLoads() {
    return Array.from({ length: this.size }, (_, i) => (this.slots[i] ? this.slots[i].jobs.size : -1));
  }

  /**
   * Trains one filter on slot `i`. `clips`: [{clip, clipId, role,
   * attribute?, content?}] with `clip` as for ensureClip. Resolves with the
   * `trained` message (bytes: the filter file); rejects on error, cancel
   * or a Worker restart.
   */
  async train(jobId, i, clips, params, onProgress) {
    const slot = this.slot(i);
    slot.jobs.add(jobId);
    const done = new Promise((resolve, reject) => {
      this.jobs.set(jobId, { slot: i, onProgress, resolve, reject });
    });
    try {
      await Promise.all(clips.map((c) => this.ensureClip(i, c.clip)));
      // Removed while its bytes went to the Worker: the removal went first.
      const gone = clips.find((c) => c.clip.removed);
      if (gone) throw removedError(gone.clip);
    } catch (e) {
      this.endJob(jobId, { type: MSG.error, message: e.message, code: e.code });
      return done;
    }
    if (!this.jobs.has(jobId)) return done; // cancelled while loading
    // A share recipe names each clip's content; else the Worker guesses it.
    const specs = clips.map(({ clip, name, ...spec }) => spec);
    slot.worker.postMessage(message(MSG.train, this.nextId++, { jobId, clips: specs, params }));
    return done;
  }

  /**
   * Cancels a job: the page forgets it at once and the Worker drops it
   * before its next step. Resolves with the milliseconds until the Worker
   * confirmed (it reads messages only between steps).
   */
  cancel(jobId) {
    const job = this.jobs.get(jobId);
    if (!job) return Promise.resolve(null);
    const startedMs = performance.now();
    const ack = this.request(job.slot, MSG.cancel, { jobId }).then(() => performance.now() - startedMs);
    this.endJob(jobId, { type: MSG.cancelled });
    return ack;
  }
}
