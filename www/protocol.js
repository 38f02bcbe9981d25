// The Worker envelope. Every message is {v, id, type, ...}; `id` pairs a
// reply with its request (progress carries the id of the request that
// started the work; null when unsolicited, e.g. a panic report). Bulk data
// travels beside the header as transferred buffers. The kinds (`MSG`) and
// the version come from the build (pkg/protocol.js, read from the wasm:
// src/app/protocol.rs is the one list).
import { MSG, PROTOCOL_VERSION } from '../pkg/protocol.js';

export { MSG, PROTOCOL_VERSION };

/** Builds a message; `fields` must not override v, id or type. */
export function message(type, id, fields = {}) {
  if (typeof type !== 'string') throw new Error(`not a message kind: ${type}`);
  return { ...fields, v: PROTOCOL_VERSION, id, type };
}

/** Checks the envelope; returns an error string or null. */
export function checkEnvelope(msg) {
  if (msg === null || typeof msg !== 'object') return 'message is not an object';
  if (msg.v !== PROTOCOL_VERSION) return `protocol version ${msg.v}, expected ${PROTOCOL_VERSION}`;
  if (typeof msg.type !== 'string') return 'message has no type';
  return null;
}
