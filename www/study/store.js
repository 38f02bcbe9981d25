// The participant's answers in IndexedDB, written the moment they are
// given, so a reload, crash or closed tab loses nothing. Writes use
// durability "strict" (flushed to disk before the transaction completes),
// and the page moves to the next trial only after that completion.
//
// Stores:
//  - sessions  (key studyId): who this browser is in the study (participant
//    id, index, seed, URL parameters) and whether it finished.
//  - responses (key studyId|participant|stimulus|scale): one row each; a
//    deterministic key makes a repeated write of the same answer harmless.
//  - outbox    (auto key): answers not yet acknowledged by the endpoint;
//    written in the same transaction as the responses, so an answer is
//    never stored without being queued for sending.
//  - drafts    (key studyId): the ratings clicked on the current trial
//    before Next, so a reload mid-trial shows them again; removed in the
//    transaction that stores the trial's rows.

const DB_NAME = 'stylefilter-study';
const DB_VERSION = 2; // 2 added drafts

function request(req) {
  return new Promise((ok, fail) => {
    req.onsuccess = () => ok(req.result);
    req.onerror = () => fail(storeError(req.error));
  });
}

function storeError(e) {
  return Object.assign(new Error(`browser storage: ${e?.message ?? e}`), { code: 'study.storage' });
}

function done(tx) {
  return new Promise((ok, fail) => {
    tx.oncomplete = () => ok();
    tx.onabort = () => fail(storeError(tx.error ?? 'transaction aborted'));
    tx.onerror = () => fail(storeError(tx.error));
  });
}

export async function openStore(indexedDB = globalThis.indexedDB) {
  if (!indexedDB) throw storeError('IndexedDB is not available in this browser');
  const open = indexedDB.open(DB_NAME, DB_VERSION);
  open.onupgradeneeded = (e) => {
    const db = open.result;
    if (e.oldVersion < 1) {
      db.createObjectStore('sessions', { keyPath: 'studyId' });
      db.createObjectStore('responses', { keyPath: 'key' }).createIndex('byStudy', 'studyId');
      db.createObjectStore('outbox', { keyPath: 'seq', autoIncrement: true }).createIndex('byStudy', 'studyId');
    }
    if (e.oldVersion < 2) db.createObjectStore('drafts', { keyPath: 'studyId' });
  };
  const db = await request(open);
  return new Store(db);
}

const rowKey = (r) => [r.studyId, r.participantId, r.stimulusId, r.scale].join('|');

class Store {
  constructor(db) {
    this.db = db;
  }

  tx(stores, mode = 'readonly') {
    return this.db.transaction(stores, mode, { durability: 'strict' });
  }

  async session(studyId) {
    return (await request(this.tx(['sessions']).objectStore('sessions').get(studyId))) ?? null;
  }

  async putSession(session) {
    const tx = this.tx(['sessions'], 'readwrite');
    tx.objectStore('sessions').put(session);
    await done(tx);
  }

  /** Stores one trial's rows and, with `queue`, queues them for sending. */
  async saveAnswer(studyId, rows, queue) {
    const tx = this.tx(['responses', 'outbox', 'drafts'], 'readwrite');
    const responses = tx.objectStore('responses');
    for (const row of rows) responses.put({ key: rowKey(row), studyId, row });
    if (queue) tx.objectStore('outbox').add({ studyId, rows });
    tx.objectStore('drafts').delete(studyId);
    await done(tx);
  }

  /** The ratings clicked so far on trial `stimulusId`: [[scaleId, level]]. */
  async putDraft(studyId, stimulusId, ratings) {
    const tx = this.tx(['drafts'], 'readwrite');
    tx.objectStore('drafts').put({ studyId, stimulusId, ratings });
    await done(tx);
  }

  /** The stored draft ratings of `stimulusId`, or [] (a draft of another trial is stale). */
  async draft(studyId, stimulusId) {
    const d = await request(this.tx(['drafts']).objectStore('drafts').get(studyId));
    return d && d.stimulusId === stimulusId && Array.isArray(d.ratings) ? d.ratings : [];
  }

  /** Every stored row of the study, in trial order. */
  async rows(studyId) {
    const index = this.tx(['responses']).objectStore('responses').index('byStudy');
    const all = await request(index.getAll(studyId));
    return all.map((r) => r.row).sort((a, b) => a.trialIndex - b.trialIndex);
  }

  async outbox(studyId) {
    const index = this.tx(['outbox']).objectStore('outbox').index('byStudy');
    return request(index.getAll(studyId));
  }

  async acknowledge(seq) {
    const tx = this.tx(['outbox'], 'readwrite');
    tx.objectStore('outbox').delete(seq);
    await done(tx);
  }
}
