// The study page (study.html): one wasm instance, three modes chosen by the
// fragment. #design: the designer; #analyse (optionally &s=<study link>):
// the analysis view; #s=<study link> (or #study=…): the participant view.
// Inside JATOS (window.jatos from the server's jatos.js) the participant
// view runs with the design from the fragment or the study's JSON input
// {"studyLink": "…"}; jatos.js is loaded from beside the page under JATOS's
// /publix/ paths or with ?jatos=1. Query parameters: backend=auto|webgpu|webgl2; pi=N
// (participant index, for Latin-square order); seed=N (for pilots); any
// recruitment-platform parameters (PROLIFIC_PID, workerId, …) are recorded.
import init, * as wasm from '../../pkg/stylefilter.js';
import { el, showError, describe } from '../dom.js';
import { runDesigner } from './designer.js';
import { runParticipant } from './participant.js';
import { runAnalysis } from './analysis.js';
import { jatosReady } from './sink.js';

const body = document.body;
const root = document.getElementById('study-root');
const params = new URLSearchParams(location.search);

let panicked = false;
globalThis.stylefilterPanic = (text) => {
  panicked = true;
  showError('panic', text);
};
window.addEventListener('error', (e) => { if (!panicked) showError('exception', e.message); });
window.addEventListener('unhandledrejection', (e) => { if (!panicked) showError(e.reason?.code ?? 'exception', String(e.reason?.message ?? e.reason)); });

function hashParts() {
  const hash = location.hash.slice(1);
  const parts = hash.split('&').filter(Boolean);
  const link = parts.find((p) => p.startsWith('s=') || p.startsWith('study=') || /^sfs\d+\./.test(p));
  return { mode: parts[0] ?? '', link: link?.replace(/^(s|study)=/, '') ?? null };
}

/**
 * JATOS serves jatos.js beside a component's page under /publix/…; load it
 * there (or with ?jatos=1) unless the page already did.
 */
async function loadJatos() {
  if (globalThis.jatos) return globalThis.jatos;
  if (!(location.pathname.includes('/publix/') || params.get('jatos') === '1')) return null;
  await new Promise((ok, fail) => {
    const script = el('script', { src: 'jatos.js' });
    script.onload = ok;
    script.onerror = () => fail(Object.assign(new Error('jatos.js could not be loaded'), { code: 'study.jatos' }));
    document.head.append(script);
  });
  return globalThis.jatos ?? null;
}

async function main() {
  await init();
  body.dataset.wasm = 'ready';
  const { mode, link } = hashParts();
  const jatos = mode === 'design' || mode.startsWith('analy') ? null : await loadJatos();
  if (mode === 'design') {
    body.dataset.mode = 'design';
    // #design&s=<link>: the app or the paper grid hands over a design to edit.
    runDesigner({ wasm, root, datasetBase: new URL('dataset/', location.href).href, initialLink: link });
    return;
  }
  if (mode === 'analyse' || mode === 'analyze') {
    body.dataset.mode = 'analyse';
    runAnalysis({ wasm, root, initialDesignLink: link ?? '' });
    return;
  }
  let studyLink = link;
  if (!studyLink && jatos) {
    await jatosReady(jatos);
    studyLink = jatos.studyJsonInput?.studyLink ?? null;
  }
  if (!studyLink) {
    body.dataset.mode = 'home';
    root.replaceChildren(el('h2', {}, 'Perception studies'),
      el('p', {}, 'Design a questionnaire about filtered motions, run it online, and analyse the answers.'),
      el('ul', {}, el('li', {}, el('a', { href: '#design' }, 'Design a study')), el('li', {}, el('a', { href: '#analyse' }, 'Analyse results'))));
    return;
  }
  body.dataset.mode = 'participant';
  const designJson = wasm.studyFromLink(studyLink);
  await runParticipant({
    wasm,
    design: JSON.parse(designJson),
    designJson,
    root,
    jatos,
    createPlayer: (canvas) => wasm.createPlayer(canvas, params.get('backend') ?? 'auto'),
  });
}

window.addEventListener('hashchange', () => location.reload());

main().catch((e) => {
  if (panicked) return;
  const { code, message } = describe(e);
  showError(code, message);
});
