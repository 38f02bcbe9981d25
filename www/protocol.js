// The one place JS spells Worker message kinds. Every message is
// {v, id, type, ...}; `id` pairs a reply with its request (null when
// unsolicited, e.g. a panic report).

export const PROTOCOL_VERSION = 1;

export const MSG = Object.freeze({
  // main -> worker
  hello: 'hello',
  demoClip: 'demoClip',
  debugPanic: 'debugPanic',
  // worker -> main
  ready: 'ready',
  demoClipDone: 'demoClipDone',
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
