// Where answers go besides this browser's IndexedDB: nowhere (a lab run:
// the researcher downloads the files), a configured HTTP endpoint (each
// answer POSTed as JSON, retried with exponential backoff until a 2xx
// acknowledges it), a `stylefilter collect` server (the same message to its
// answers API with the participant's bearer token; it stores each answer
// once under study, participant, trial and scale, so a retry never
// duplicates), or, inside JATOS, the jatos.js API. Every queued
// answer lives in the IndexedDB outbox until acknowledged, so a reload
// resumes sending where it stopped. The page shows `status` and withholds
// the completion code until `flushed()` resolves.
//
// jatos.js (https://www.jatos.org/jatos.js-Reference.html): jatos.onLoad(cb)
// before anything else; jatos.appendResultData(text) and
// jatos.submitResultData(text) return Promises (and also take success /
// error callbacks); jatos.endStudy(successful, message) and
// jatos.endStudyAndRedirect(url, successful, message) end the run;
// jatos.workerId and jatos.urlQueryParameters identify the participant.

export const ANSWER_FORMAT = 'stylefilter-study-answer';

/** Backoff before retry `attempt` (1-based): 0.5 s doubling, at most 8 s. */
export function backoffMs(attempt, baseMs = 500, maxMs = 8000) {
  return Math.min(maxMs, baseMs * 2 ** Math.max(0, attempt - 1));
}

/** Calls a jatos.js function that may return a Promise or use callbacks. */
function jatosCall(fn, ...args) {
  return new Promise((ok, fail) => {
    let settled = false;
    const once = (f) => (v) => { if (!settled) { settled = true; f(v); } };
    const result = fn(...args, once(ok), once((e) => fail(jatosError(e))));
    if (result && typeof result.then === 'function') result.then(once(ok), once((e) => fail(jatosError(e))));
  });
}

function jatosError(e) {
  return Object.assign(new Error(`JATOS: ${e?.message ?? e ?? 'request failed'}`), { code: 'study.jatos' });
}

const jatosLoads = new WeakMap();

/**
 * Waits for jatos.js to initialise (its IDs and parameters exist after).
 * jatos.onLoad is called once per jatos object; later callers share it.
 */
export function jatosReady(jatos) {
  if (!jatosLoads.has(jatos)) jatosLoads.set(jatos, new Promise((ok) => jatos.onLoad(ok)));
  return jatosLoads.get(jatos);
}

/** A refusal from the collector as an Error carrying its status and code. */
async function collectorError(response, what) {
  const body = await response.json().catch(() => null);
  const message = body?.message ?? `HTTP ${response.status}`;
  return Object.assign(new Error(`collector ${what}: ${message}`), { code: body?.error ?? 'study.collector', status: response.status });
}

/**
 * A participant's side of a `stylefilter collect` server at `url` (ending
 * in /). `session` is the stored session record: its collectorKey (a
 * secret made once) asks for the token, which is kept in
 * session.collectorToken via `save(session)`. Asking again with the same key
 * (after a lost reply, or a token the server no longer knows) gets a fresh
 * token; another browser with the same participant id is refused.
 */
export function collectorClient({ url, studyId, session, save, fetchImpl = globalThis.fetch?.bind(globalThis) }) {
  const api = `${url}api/studies/${encodeURIComponent(studyId)}/`;
  return {
    api,
    async token() {
      if (session.collectorToken) return session.collectorToken;
      const response = await fetchImpl(`${api}participants`, {
        method: 'POST',
        headers: { 'content-type': 'application/json' },
        body: JSON.stringify({ participantId: session.participantId, sessionKey: session.collectorKey }),
      });
      if (!response.ok) throw await collectorError(response, 'refused the session');
      session.collectorToken = (await response.json()).token;
      await save(session);
      return session.collectorToken;
    },
    forget() {
      session.collectorToken = null;
    },
  };
}

/**
 * The sender for a design. `store` is the IndexedDB store (or anything with
 * outbox(studyId) and acknowledge(seq)); `fetchImpl`, `sleep`, `jatos` and
 * `collector` (a collectorClient) are injected so the adapter is testable
 * without a browser or a server.
 */
export function createSender({ studyId, participantId, endpointUrl, store, jatos = null, collector = null, fetchImpl = globalThis.fetch?.bind(globalThis), sleep = (ms) => new Promise((r) => setTimeout(r, ms)), onStatus = () => {} }) {
  const kind = jatos ? 'jatos' : collector ? 'collector' : endpointUrl ? 'http' : 'none';
  const status = { kind, state: kind === 'none' ? 'local' : 'idle', pending: 0, attempt: 0, nextRetryMs: 0, lastError: '' };
  const report = (changes) => {
    Object.assign(status, changes);
    onStatus({ ...status });
  };

  async function deliver(item) {
    if (kind === 'jatos') {
      // One JSON line per answer: JATOS keeps appended data even if the
      // tab dies before the end; `finish` replaces it with the full file.
      await jatosCall(jatos.appendResultData.bind(jatos), `${JSON.stringify(item.rows)}\n`);
      return;
    }
    const body = JSON.stringify({ format: ANSWER_FORMAT, version: 1, studyId, participantId, rows: item.rows });
    if (kind === 'collector') {
      const token = await collector.token();
      const response = await fetchImpl(`${collector.api}answers`, {
        method: 'POST', headers: { 'content-type': 'application/json', authorization: `Bearer ${token}` }, body,
      });
      if (response.status === 401) collector.forget(); // the next try asks for a fresh token
      if (!response.ok) throw await collectorError(response, 'did not store the answer');
      return;
    }
    const response = await fetchImpl(endpointUrl, {
      method: 'POST',
      headers: { 'content-type': 'application/json' },
      body,
    });
    if (!response.ok) throw Object.assign(new Error(`endpoint answered HTTP ${response.status}`), { code: 'study.endpoint' });
  }

  let running = null;
  let wake = null;

  async function run() {
    for (;;) {
      const items = await store.outbox(studyId);
      if (items.length === 0) {
        report({ state: 'saved', pending: 0, attempt: 0, nextRetryMs: 0 });
        return;
      }
      report({ state: 'sending', pending: items.length });
      try {
        await deliver(items[0]);
        await store.acknowledge(items[0].seq);
        report({ attempt: 0, lastError: '' });
      } catch (e) {
        const attempt = status.attempt + 1;
        const wait = backoffMs(attempt);
        report({ state: 'retrying', attempt, nextRetryMs: wait, lastError: String(e?.message ?? e) });
        await Promise.race([sleep(wait), new Promise((r) => { wake = r; })]);
        wake = null;
      }
    }
  }

  return {
    kind,
    status: () => ({ ...status }),
    /** Starts (or nudges) sending whatever the outbox holds. */
    kick() {
      if (kind === 'none') return Promise.resolve();
      if (wake) wake();
      if (!running) running = run().finally(() => { running = null; });
      return running;
    },
    /** Resolves once every queued answer is acknowledged. */
    async flushed() {
      if (kind === 'none') return;
      for (;;) {
        await this.kick();
        if ((await store.outbox(studyId)).length === 0) return;
      }
    },
    /**
     * After the last answer: inside JATOS the complete result file replaces
     * the appended lines and the run ends (redirecting if the design says
     * so). Elsewhere nothing more is sent.
     */
    async finish(resultFileJson, completionUrl) {
      if (kind !== 'jatos') return;
      await this.flushed();
      await jatosCall(jatos.submitResultData.bind(jatos), resultFileJson);
      if (completionUrl) jatos.endStudyAndRedirect(completionUrl, true, 'completed');
      else jatos.endStudy(true, 'completed');
    },
  };
}
