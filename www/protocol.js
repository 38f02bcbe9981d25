// The one place JS spells Worker message kinds (src/app/protocol.rs is the
// other; a native test checks the two list the same kinds). Every message
// is {v, id, type, ...}; `id` pairs a reply with its request (progress
// carries the id of the train request; null when unsolicited, e.g. a panic
// report). Bulk data travels beside the header as one transferred buffer:
// `bytes` (ArrayBuffer: clip or filter file), `frames` (Float32Array) or
// `values` (Float64Array: a prepared output's parts, rebuilt on the page).

export const PROTOCOL_VERSION = 5;

export const MSG = Object.freeze({
  // main -> worker
  hello: 'hello',
  demoClip: 'demoClip',
  loadClip: 'loadClip',
  removeClip: 'removeClip',
  train: 'train',
  cancel: 'cancel',
  loadFilter: 'loadFilter',
  apply: 'apply',
  prepare: 'prepare',
  exportBvh: 'exportBvh',
  evaluate: 'evaluate',
  debugPanic: 'debugPanic',
  // worker -> main
  ready: 'ready',
  clipLoaded: 'clipLoaded',
  clipRemoved: 'clipRemoved',
  progress: 'progress',
  trained: 'trained',
  filterLoaded: 'filterLoaded',
  cancelled: 'cancelled',
  applied: 'applied',
  prepared: 'prepared',
  exported: 'exported',
  evaluated: 'evaluated',
  error: 'error',
});

/** Builds a message; `fields` must not override v, id or type. */
export function message(type, id, fields = {}) {
  return { ...fields, v: PROTOCOL_VERSION, id, type };
}

/** Checks the envelope; returns an error string or null. */
export function checkEnvelope(msg) {
  if (msg === null || typeof msg !== 'object') return 'message is not an object';
  if (msg.v !== PROTOCOL_VERSION) return `protocol version ${msg.v}, expected ${PROTOCOL_VERSION}`;
  if (typeof msg.type !== 'string') return 'message has no type';
  return null;
}
