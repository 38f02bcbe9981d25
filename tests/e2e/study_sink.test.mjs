// Unit tests of www/study/sink.js in Node (no browser): the HTTP sender
// retries with backoff until a 2xx, and the JATOS adapter calls jatos.js's
// documented API (appendResultData per answer, submitResultData with the
// whole result file, then endStudy / endStudyAndRedirect). No JATOS server
// runs here, so `jatos` is a small fake recording its calls.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { backoffMs, collectorClient, createSender, jatosReady, ANSWER_FORMAT } from '../../www/study/sink.js';

/** The IndexedDB store's outbox, in memory. */
function memoryStore(items) {
  let seq = 0;
  const outbox = items.map((rows) => ({ seq: ++seq, studyId: 's1', rows }));
  return {
    outbox: async (studyId) => outbox.filter((i) => i.studyId === studyId),
    acknowledge: async (s) => { outbox.splice(outbox.findIndex((i) => i.seq === s), 1); },
    size: () => outbox.length,
  };
}

const rows = (k) => [{ stimulusId: `st${k}`, scale: 'age', score: 0.5 }];

test('backoff doubles from 0.5 s and stops at 8 s', () => {
  assert.deepEqual([1, 2, 3, 4, 5, 6, 7].map((a) => backoffMs(a)), [500, 1000, 2000, 4000, 8000, 8000, 8000]);
});

test('the HTTP sender retries refused and failed posts with backoff until acknowledged, in order', async () => {
  const store = memoryStore([rows(1), rows(2)]);
  const posts = [];
  const waits = [];
  let failuresLeft = 3; // a refused connection, then two HTTP 503s
  const fetchImpl = async (url, init) => {
    posts.push({ url, body: JSON.parse(init.body), method: init.method, type: init.headers['content-type'] });
    if (failuresLeft === 3) { failuresLeft--; throw new TypeError('Failed to fetch'); }
    if (failuresLeft > 0) { failuresLeft--; return { ok: false, status: 503 }; }
    return { ok: true, status: 200 };
  };
  const states = [];
  const sender = createSender({ studyId: 's1', participantId: 'p1', endpointUrl: 'http://127.0.0.1:1/answers', store, fetchImpl,
    sleep: async (ms) => { waits.push(ms); }, onStatus: (s) => states.push(s.state) });
  assert.equal(sender.kind, 'http');
  await sender.flushed();
  assert.equal(store.size(), 0, 'every answer acknowledged');
  assert.deepEqual(waits, [500, 1000, 2000], 'backoff between the three failures');
  assert.equal(posts.length, 5);
  assert.ok(posts.every((p) => p.method === 'POST' && p.type === 'application/json' && p.body.format === ANSWER_FORMAT && p.body.participantId === 'p1'));
  assert.deepEqual(posts.slice(3).map((p) => p.body.rows[0].stimulusId), ['st1', 'st2'], 'the first answer is resent until acknowledged, then the next');
  assert.ok(states.includes('retrying'));
  assert.equal(states.at(-1), 'saved');
  assert.equal(sender.status().attempt, 0);
});

test('without an endpoint or JATOS nothing is sent and nothing waits', async () => {
  const store = memoryStore([rows(1)]);
  const sender = createSender({ studyId: 's1', participantId: 'p1', endpointUrl: null, store, fetchImpl: () => assert.fail('no fetch') });
  assert.equal(sender.kind, 'none');
  await sender.flushed();
  await sender.finish('{}', null);
  assert.equal(store.size(), 1, 'a local study keeps its rows in IndexedDB only');
});

/** A fake of the jatos.js calls the adapter uses; Promise style like jatos.js 3.5+. */
function fakeJatos({ failAppends = 0 } = {}) {
  const calls = [];
  let loaded = null;
  return {
    calls,
    workerId: 17,
    urlQueryParameters: { PROLIFIC_PID: 'abc' },
    onLoads: 0,
    onLoad(cb) { this.onLoads++; loaded = cb; setTimeout(() => loaded(), 0); },
    appendResultData(data) {
      calls.push(['append', data]);
      if (failAppends > 0) { failAppends--; return Promise.reject(new Error('network')); }
      return Promise.resolve();
    },
    submitResultData(data) { calls.push(['submit', data]); return Promise.resolve(); },
    endStudy(successful, message) { calls.push(['endStudy', successful, message]); },
    endStudyAndRedirect(url, successful, message) { calls.push(['endStudyAndRedirect', url, successful, message]); },
  };
}

test('inside JATOS each answer is appended as a JSON line, retried on failure, and the run ends after the full file is submitted', async () => {
  const jatos = fakeJatos({ failAppends: 1 });
  await jatosReady(jatos);
  await jatosReady(jatos); // the page and the participant view both wait on it
  assert.equal(jatos.onLoads, 1, 'jatos.onLoad registered once');
  const store = memoryStore([rows(1), rows(2)]);
  const waits = [];
  const sender = createSender({ studyId: 's1', participantId: 'jatos-17', endpointUrl: 'http://ignored.example/', store, jatos,
    fetchImpl: () => assert.fail('JATOS mode never uses the endpoint'), sleep: async (ms) => { waits.push(ms); } });
  assert.equal(sender.kind, 'jatos');
  await sender.finish('{"format":"stylefilter-study-results"}', null);
  const appends = jatos.calls.filter((c) => c[0] === 'append').map((c) => c[1]);
  assert.equal(appends.length, 3, 'one failure, then both answers');
  assert.deepEqual(JSON.parse(appends[2]), rows(2));
  assert.ok(appends.every((a) => a.endsWith('\n')), 'JSON lines');
  assert.deepEqual(waits, [500]);
  assert.deepEqual(jatos.calls.slice(-2), [['submit', '{"format":"stylefilter-study-results"}'], ['endStudy', true, 'completed']]);
  assert.equal(store.size(), 0);
});

test('inside JATOS a completion URL ends the run with endStudyAndRedirect; callback-style jatos.js works too', async () => {
  const calls = [];
  const jatos = {
    onLoad: (cb) => cb(),
    // Older jatos.js: success / error callbacks, no Promise.
    appendResultData: (data, ok) => { calls.push('append'); setTimeout(ok, 0); },
    submitResultData: (data, ok) => { calls.push('submit'); setTimeout(ok, 0); },
    endStudy: () => assert.fail('must redirect'),
    endStudyAndRedirect: (url, ok, msg) => calls.push(['redirect', url, ok, msg]),
  };
  const store = memoryStore([rows(1)]);
  const sender = createSender({ studyId: 's1', participantId: 'p', store, jatos, sleep: async () => {} });
  await sender.finish('{}', 'https://app.prolific.com/submissions/complete?cc=X');
  assert.deepEqual(calls, ['append', 'submit', ['redirect', 'https://app.prolific.com/submissions/complete?cc=X', true, 'completed']]);
});

test('to a collector: the session asks for a token once, answers carry it, a 401 asks again with the same key', async () => {
  const store = memoryStore([rows(1), rows(2)]);
  const calls = [];
  let issued = 0;
  let forgetAfterFirst = true; // the server forgets the first token (a restart from an old database)
  const fetchImpl = async (url, init) => {
    const body = JSON.parse(init.body);
    calls.push({ url, auth: init.headers.authorization ?? null, body });
    if (url.endsWith('/participants')) return { ok: true, status: 200, json: async () => ({ participantId: body.participantId, token: `t${++issued}` }) };
    if (forgetAfterFirst && init.headers.authorization === 'Bearer t1') {
      forgetAfterFirst = false;
      return { ok: false, status: 401, json: async () => ({ error: 'collect.wrong_token', message: 'the token is not a participant token of this study' }) };
    }
    return { ok: true, status: 200, json: async () => ({ stored: 1, duplicates: 0 }) };
  };
  const session = { participantId: 'p1', collectorKey: 'k'.repeat(32), collectorToken: null };
  const saved = [];
  const collector = collectorClient({ url: 'http://c.example/', studyId: 's 1', session, save: async (s) => saved.push(s.collectorToken), fetchImpl });
  const waits = [];
  const states = [];
  const sender = createSender({ studyId: 's1', participantId: 'p1', store, collector, fetchImpl, sleep: async (ms) => { waits.push(ms); },
    onStatus: (s) => states.push([s.state, s.lastError]) });
  assert.equal(sender.kind, 'collector');
  await sender.flushed();
  assert.equal(store.size(), 0);
  assert.deepEqual(calls.map((c) => [c.url, c.auth]), [
    ['http://c.example/api/studies/s%201/participants', null],
    ['http://c.example/api/studies/s%201/answers', 'Bearer t1'],
    ['http://c.example/api/studies/s%201/participants', null],
    ['http://c.example/api/studies/s%201/answers', 'Bearer t2'],
    ['http://c.example/api/studies/s%201/answers', 'Bearer t2'],
  ]);
  assert.ok(calls.filter((c) => c.url.endsWith('/participants')).every((c) => c.body.sessionKey === 'k'.repeat(32)), 'the same session key each time');
  assert.deepEqual(saved, ['t1', 't2'], 'each token is stored with the session');
  assert.deepEqual(waits, [500]);
  assert.ok(states.some(([state, error]) => state === 'retrying' && /not a participant token/.test(error)), 'the refusal is shown');
  assert.ok(calls.filter((c) => c.url.endsWith('/answers')).every((c) => c.body.format === ANSWER_FORMAT && c.body.participantId === 'p1'));
});

test('a collector refusing the session (a closed study) is an error with its status and code', async () => {
  const session = { participantId: 'p9', collectorKey: 'k'.repeat(32), collectorToken: null };
  const collector = collectorClient({ url: 'http://c.example/', studyId: 's1', session, save: async () => assert.fail('nothing to save'),
    fetchImpl: async () => ({ ok: false, status: 403, json: async () => ({ error: 'collect.closed', message: 'this study is closed to new participants' }) }) });
  await assert.rejects(collector.token(), (e) => e.status === 403 && e.code === 'collect.closed' && /closed to new participants/.test(e.message));
});
