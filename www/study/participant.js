// Participant mode (study.html#s=<study link>): consent, instructions, the
// trials in this participant's order (the skeleton loops in the canvas,
// the ratings unlock after the minimum watch time), then the end page. The
// session logic is the core's (StudySession); this file owns the screen,
// the clock and storage. Every answer is in IndexedDB (and queued for the
// endpoint) before the next trial shows; the completion code appears only
// once everything is saved and, with an endpoint or JATOS, acknowledged.
import { el, download, showError, describe } from '../dom.js';
import { openStore } from './store.js';
import { collectorClient, createSender, jatosReady } from './sink.js';
import { StimulusLoader } from './stimuli.js';

const body = document.body;

function randomU32() {
  return crypto.getRandomValues(new Uint32Array(1))[0];
}

/** The id rows carry: the platform's id when there is one. */
function participantIdFrom(params, jatos) {
  const platform = params.PROLIFIC_PID || params.workerId || params.participant || (jatos?.workerId != null ? `jatos-${jatos.workerId}` : '');
  return platform || `anon-${randomU32().toString(36)}${randomU32().toString(36)}`;
}

/** 128 random bits as hex: the secret that asks the collector for this session's token. */
function randomKey() {
  return [...crypto.getRandomValues(new Uint8Array(16))].map((b) => b.toString(16).padStart(2, '0')).join('');
}

function whole(text) {
  return /^\d{1,10}$/.test(text ?? '') ? Number(text) >>> 0 : null;
}

export async function runParticipant({ wasm, design, designJson, root, createPlayer, jatos = null }) {
  if (jatos) await jatosReady(jatos);
  const query = new URLSearchParams(location.search);
  const params = JSON.parse(wasm.studyUrlParams(location.search));
  if (jatos?.urlQueryParameters) Object.assign(params, jatos.urlQueryParameters);
  const store = await openStore();

  let record = await store.session(design.id);
  if (!record) {
    // Stored before the consent page shows, so a reload keeps the seed.
    record = {
      studyId: design.id,
      participantId: participantIdFrom(params, jatos),
      participantIndex: whole(query.get('pi')) ?? randomU32() % 1_000_000,
      seed: whole(query.get('seed')) ?? randomU32(),
      urlParams: params,
      completed: false,
    };
    await store.putSession(record);
  }
  // A collector (stylefilter collect) gives each session a token; the key
  // that asks for it is stored first, so a reload asks with the same one.
  const collectorUrl = design.collectorUrl && !jatos ? new URL(design.collectorUrl, location.href).href.replace(/\/?$/, '/') : null;
  if (collectorUrl && !record.collectorKey) {
    record.collectorKey = randomKey();
    await store.putSession(record);
  }
  const collector = collectorUrl
    ? collectorClient({ url: collectorUrl, studyId: design.id, session: record, save: (r) => store.putSession(r) })
    : null;
  const makeSession = async () => new wasm.StudySession(designJson, record.participantId, record.participantIndex,
    record.seed, JSON.stringify(record.urlParams), JSON.stringify(await store.rows(design.id)));
  let session = await makeSession();

  const statusLine = el('p', { class: 'send-status', role: 'status', 'aria-live': 'polite' });
  const sender = createSender({
    studyId: design.id,
    participantId: record.participantId,
    endpointUrl: design.endpointUrl,
    store,
    jatos,
    collector,
    onStatus: (s) => {
      body.dataset.sendState = s.state;
      statusLine.textContent = sendText(s);
    },
  });
  sender.kick(); // answers queued before a reload are sent on

  const loader = new StimulusLoader(design, { onPanic: (m) => showError('panic', `stimulus worker: ${m}`) });
  const canvas = el('canvas', { id: 'view', 'aria-label': 'motion to rate' });
  const stage = el('div', { class: 'stage' }, canvas);
  const screen = el('div', { class: 'screen' });
  root.replaceChildren(el('h2', {}, design.title), screen);

  // One Player for the whole study; its canvas moves into each trial.
  let player = null;
  let clipStartMs = null;
  let clipDurationSecs = Infinity;
  async function ensurePlayer() {
    if (player) return player;
    screen.replaceChildren(stage);
    fitCanvas(canvas);
    player = await createPlayer(canvas);
    body.dataset.backend = player.backend();
    const tick = (nowMs) => {
      // Between trials the canvas is off screen: leave the surface alone.
      if (clipStartMs !== null && canvas.isConnected) {
        const [w, h] = fitCanvas(canvas);
        player.resize(w, h);
        let t = (nowMs - clipStartMs) / 1000;
        if (!design.loopPlayback) t = Math.min(t, clipDurationSecs);
        player.draw(Math.max(0, t));
        body.dataset.framesDrawn = String(player.framesDrawn);
      }
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
    return player;
  }

  // Absent parts (null: no attention note) leave no trace; replaceChildren
  // would write them as the text "null".
  const show = (...children) => screen.replaceChildren(...children.filter((c) => c !== null && c !== undefined && c !== false));

  async function render() {
    const phase = JSON.parse(session.phase()).phase;
    body.dataset.phase = phase;
    if (phase === 'consent') {
      if (record.completed) return renderComplete();
      show(el('h3', {}, 'Consent'), el('p', { class: 'prose' }, design.consentText),
        el('button', { id: 'consent', onclick: () => step(() => session.acceptConsent()) }, 'I agree'));
    } else if (phase === 'instructions') {
      show(el('h3', {}, 'Instructions'), el('p', { class: 'prose' }, design.instructionsText),
        el('button', { id: 'start', onclick: () => step(() => session.startTrials()) }, 'Start'));
    } else if (phase === 'trial') {
      await renderTrial(JSON.parse(session.trial()));
    } else {
      await renderComplete();
    }
  }

  async function step(action) {
    try {
      action();
    } catch (e) {
      const { code, message } = describe(e);
      showError(code, message);
    }
    await render();
  }

  async function renderTrial(view) {
    const stimulus = view.stimulus;
    body.dataset.trial = String(view.position);
    body.dataset.stimulus = stimulus.id;
    clipStartMs = null;
    await ensurePlayer();
    const ratings = new Map();
    // Ratings clicked before a reload come back (Next still waits for the watch time).
    const draft = await store.draft(design.id, stimulus.id);
    const next = el('button', { id: 'next', disabled: true }, 'Next');
    const wait = el('p', { class: 'watch-hint', role: 'status' }, 'Loading the motion…');
    const scales = design.scales.map((scale) => {
      const buttons = scale.levels.map((label, level) => el('button', {
        class: 'level', type: 'button', 'aria-pressed': 'false', disabled: true,
        dataset: { scale: scale.id, level: String(level) },
        onclick: (e) => {
          ratings.set(scale.id, level);
          for (const b of e.currentTarget.parentElement.children) b.setAttribute('aria-pressed', String(b === e.currentTarget));
          update();
          store.putDraft(design.id, stimulus.id, [...ratings]).then(() => { body.dataset.draftSaved = String(ratings.size); },
            (err) => { const { code, message } = describe(err); showError(code, message); });
        },
      }, label));
      for (const [scaleId, level] of draft) {
        if (scaleId === scale.id && buttons[level]) {
          ratings.set(scale.id, level);
          buttons[level].setAttribute('aria-pressed', 'true');
        }
      }
      return el('fieldset', { class: 'scale', dataset: { scale: scale.id } },
        el('legend', {}, `${scale.leftLabel} – ${scale.rightLabel}`), el('div', { class: 'levels' }, buttons));
    });
    const progress = design.showProgress
      ? el('div', { class: 'progress', role: 'progressbar', 'aria-valuemin': '0', 'aria-valuemax': String(view.total), 'aria-valuenow': String(view.position) },
        el('div', { class: 'bar', style: `width: ${(100 * view.progress).toFixed(2)}%` }))
      : null;
    show(progress,
      el('p', { class: 'trial-label' }, `Motion ${view.position + 1} of ${view.total}`, stimulus.practice ? ' (practice)' : ''),
      view.attentionInstruction ? el('p', { class: 'attention', role: 'note' }, view.attentionInstruction) : null,
      stage, wait, el('div', { class: 'ratings' }, scales), next, statusLine);

    let clip;
    try {
      clip = await loader.clip(stimulus.id);
    } catch (e) {
      const { code, message } = describe(e);
      wait.textContent = 'This motion could not be loaded. Your answers so far are saved. ';
      wait.append(el('button', { id: 'retry', onclick: () => render() }, 'Try again'));
      showError(code, message);
      return;
    }
    player.loadClip(clip.skeletonJson, clip.frameTimeSecs, clip.frames);
    clipDurationSecs = clip.frameTimeSecs * Math.max(0, clip.frameCount - 1);
    // Onset: the first animation frame showing this clip.
    const onsetMs = await new Promise((r) => requestAnimationFrame((t) => { clipStartMs = t; r(performance.now()); }));
    // The next two trials are prepared in the Worker while this one plays.
    prefetch(view.position + 1);
    prefetch(view.position + 2);
    let unlocked = false;
    const timer = setInterval(() => update(), 100);
    function update() {
      const watched = (performance.now() - onsetMs) / 1000;
      if (!unlocked && watched >= view.minWatchSecs) {
        unlocked = true;
        for (const b of screen.querySelectorAll('button.level')) b.disabled = false;
      }
      wait.textContent = unlocked ? 'Rate the motion on each scale.' : `Please watch for ${Math.ceil(view.minWatchSecs - watched)} s more.`;
      next.disabled = !(unlocked && ratings.size === design.scales.length);
    }
    update();
    next.onclick = async () => {
      next.disabled = true;
      clearInterval(timer);
      const now = performance.now();
      const answer = [...ratings].map(([scaleId, levelIndex]) => ({ scaleId, levelIndex }));
      try {
        const rows = JSON.parse(session.answer(JSON.stringify(answer), (now - onsetMs) / 1000, now - onsetMs));
        await store.saveAnswer(design.id, rows, sender.kind !== 'none');
        sender.kick();
      } catch (e) {
        const { code, message } = describe(e);
        showError(code, message);
        session = await makeSession(); // back to what storage holds: this trial again
      }
      await render();
    };
  }

  function prefetch(position) {
    const order = session.order();
    const index = order[position];
    if (index !== undefined) loader.clip(design.stimuli[index].id).catch(() => {});
  }

  async function renderComplete() {
    body.dataset.phase = 'complete';
    clipStartMs = null;
    const saving = el('p', { id: 'saving', role: 'status' }, 'Saving your answers…');
    show(el('h3', {}, 'Thank you'), saving, statusLine);
    const rows = await store.rows(design.id);
    await sender.flushed();
    if (!record.completed) {
      record.completed = true;
      await store.putSession(record);
    }
    body.dataset.saved = 'yes';
    const csv = () => download(`${design.id}-${record.participantId}.csv`, wasm.studyResultsCsv(JSON.stringify(rows)), 'text/csv');
    const json = () => download(`${design.id}-${record.participantId}.json`, wasm.studyResultsJson(JSON.stringify(rows)), 'application/json');
    const done = [el('p', { class: 'prose' }, design.endText)];
    if (design.completionCode) {
      done.push(el('p', {}, 'Your completion code: ', el('strong', { id: 'completion-code' }, design.completionCode)));
    }
    if (design.completionUrl && sender.kind !== 'jatos') {
      done.push(el('p', {}, el('a', { id: 'completion-link', href: design.completionUrl, rel: 'noopener' }, 'Return to the study platform')));
    }
    done.push(el('p', { class: 'downloads' }, 'A copy of your answers: ',
      el('button', { id: 'download-csv', onclick: csv }, 'CSV'), ' ', el('button', { id: 'download-json', onclick: json }, 'JSON')));
    saving.replaceWith(...done);
    body.dataset.completion = 'shown';
    await sender.finish(wasm.studyResultsJson(JSON.stringify(rows)), design.completionUrl);
  }

  if (collector && !record.collectorToken && !record.completed) {
    // The session starts on the server now; offline, the sender asks again
    // before its first answer. A refusal (a closed study, this participant
    // id taken in another browser) ends the visit here, before consent.
    try {
      await collector.token();
    } catch (e) {
      if (e.status === 403 || e.status === 409 || e.status === 404) {
        body.dataset.phase = 'refused';
        body.dataset.refused = e.code;
        root.replaceChildren(el('h2', {}, design.title), el('p', { id: 'refused', class: 'prose' }, `This study cannot be started: ${e.message}.`));
        return;
      }
    }
  }
  await render();
}

function sendText(s) {
  switch (s.state) {
    case 'local': return 'Answers are saved in this browser.';
    case 'idle': return '';
    case 'sending': return `Sending ${s.pending} answer${s.pending === 1 ? '' : 's'}…`;
    case 'retrying': return `The server did not confirm (${s.lastError}); retrying in ${Math.round(s.nextRetryMs / 100) / 10} s. Your answers are safe in this browser.`;
    case 'saved': return 'All answers are saved on the server.';
    default: return s.state;
  }
}

export function fitCanvas(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const width = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const height = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== width || canvas.height !== height) {
    canvas.width = width;
    canvas.height = height;
  }
  return [width, height];
}
