// "Reproduce the paper": six filters trained from the dataset walks, each
// applied to six test contents, shown as a 6 x 6 grid of SVG thumbnails
// (input and output in the preview's two colours) with the style gap
// closure where the dataset has a real styled take. The rows are shared
// among a small pool of Workers (each runs src/app/paper.rs through the wasm
// PaperSession); a cell opens in the main preview and exports as BVH, a
// row's filter as JSON. Everything shown from data is set as text.
import { MSG, message, checkEnvelope } from '../protocol.js';
import { ATTRIBUTION, SOURCE_URL } from './dataset.js';
import { poolSize } from './pool.js';

import { el, download } from '../dom.js';

/** Rows to each of `n` workers, round robin: the rows cost about the same. */
function shareRows(rows, n) {
  const shares = Array.from({ length: n }, () => []);
  rows.forEach((r, i) => shares[i % n].push(r));
  return shares.filter((s) => s.length);
}

/**
 * Builds the view in `container`. `player` is the main preview's Player,
 * `onOpen(cell)` is called after a cell was put in it, `showError(code,
 * text)` shows a banner, `baseUrl` is where the dataset's files are.
 * `onToApp({attribute, filterBytes, clipName, baseUrl})`, when given, takes
 * a cell's filter (its file, Uint8Array) and input clip into the app's
 * panel, where α, speed and export act on them (a cell's "α…" button).
 */
export function attachPaper({ container, wasm, player, baseUrl, showError, onOpen = () => {}, onToApp = null }) {
  const body = document.body;
  const axes = wasm.paperGridAxes();
  container.replaceChildren();
  const heading = el('h2', {}, 'Reproduce the paper');
  const licence = el('p', { class: 'licence' }, `${ATTRIBUTION} Source: ${SOURCE_URL}`);
  const baseInput = el('input', { id: 'paper-base', type: 'url', size: '48', 'aria-label': 'dataset base URL' });
  baseInput.value = baseUrl;
  const runButton = el('button', { type: 'button', id: 'paper-run' }, 'Train and apply the six filters');
  const cancelButton = el('button', { type: 'button', id: 'paper-cancel', disabled: '' }, 'Cancel');
  const status = el('p', { id: 'paper-status' }, 'not run yet');
  const fileErrors = el('ul', { id: 'paper-file-errors' });
  const table = el('table', { id: 'paper-grid' });
  const head = el('tr');
  head.append(el('th', {}, 'filter \\ test motion'));
  for (const c of axes.contents) {
    const th = el('th', { title: `paper: ${c.paperMotion}` }, c.content);
    th.append(el('br'), el('small', {}, `(${c.paperMotion})`));
    head.append(th);
  }
  table.append(head);
  const cells = new Map(); // `${attribute}|${content}` -> {td, data}
  const rowExports = new Map();
  axes.attributes.forEach((a) => {
    const tr = el('tr');
    const th = el('th', {}, a.attribute);
    const filterButton = el('button', { type: 'button', class: 'export-filter', disabled: '' }, 'filter');
    filterButton.dataset.attribute = a.attribute;
    th.append(el('br'), filterButton);
    rowExports.set(a.attribute, filterButton);
    tr.append(th);
    for (const c of axes.contents) {
      const td = el('td', { class: 'cell' });
      td.dataset.attribute = a.attribute;
      td.dataset.content = c.content;
      td.dataset.state = 'pending';
      tr.append(td);
      cells.set(`${a.attribute}|${c.content}`, { td, data: null });
    }
    table.append(tr);
  });
  const studyButton = el('button', { type: 'button', id: 'paper-study', disabled: '' }, 'Design a study from this grid');
  const studyLink = el('a', { id: 'paper-study-link', target: '_blank', rel: 'noopener', hidden: '' }, '');
  const controls = el('div', { class: 'controls' });
  controls.append(baseInput, runButton, cancelButton, studyButton);
  // The grid is folded until it is run: empty, its 36 cells took most of
  // the page on a first visit.
  const fold = el('details', { id: 'paper-fold' });
  fold.append(el('summary', {}, 'The 6 × 6 grid of filters and test motions (opens when run)'), table);
  container.append(heading, licence, controls, status, studyLink, fileErrors, fold);

  let workers = [];
  const workerOf = new Map(); // attribute -> worker
  const pending = new Map(); // request id -> {resolve, reject}
  let nextId = 1;
  let runId = 0;

  function setStatus(text) {
    status.textContent = text;
  }

  function stopWorkers() {
    for (const w of workers) w.terminate();
    workers = [];
    workerOf.clear();
    for (const p of pending.values()) p.reject(new Error('paper run stopped'));
    pending.clear();
  }

  function fillCell(cell) {
    const entry = cells.get(`${cell.attribute}|${cell.content}`);
    if (!entry) return;
    const { td } = entry;
    td.replaceChildren();
    if (!cell.ok) {
      td.dataset.state = 'failed';
      td.append(el('span', { class: 'cell-error' }, `${cell.code}: ${cell.message}`));
      return;
    }
    entry.data = cell;
    td.dataset.state = 'done';
    const img = el('img', { class: 'thumb', alt: `${cell.attribute} ${cell.content}: input and output`, width: '160', height: '120' });
    img.src = URL.createObjectURL(new Blob([cell.thumbnailSvg], { type: 'image/svg+xml' }));
    const closure = el('span', { class: 'closure' });
    if (typeof cell.closure === 'number') {
      const sign = cell.closure >= 0 ? '+' : '';
      closure.textContent = `closure ${sign}${cell.closure.toFixed(2)}`;
      closure.dataset.closure = String(cell.closure);
      closure.title = 'style gap closure (joint rotations): 1 closes the gap to the real styled take, 0 does nothing';
    } else {
      closure.textContent = 'no styled take';
    }
    const open = el('button', { type: 'button', class: 'open' }, 'open');
    open.addEventListener('click', () => openCell(cell));
    const bvh = el('button', { type: 'button', class: 'export-bvh' }, 'BVH');
    bvh.addEventListener('click', () => exportFrom(cell.attribute, 'bvh', cell.content));
    img.addEventListener('click', () => openCell(cell));
    td.append(img, closure, open, bvh);
    if (onToApp) {
      const toApp = el('button', { type: 'button', class: 'to-app', title: 'Move α on this cell: its filter and input clip go to the app panel' }, 'α…');
      toApp.addEventListener('click', () => cellToApp(cell, toApp));
      td.append(toApp);
    }
  }

  function openCell(cell) {
    try {
      player.setInput(cell.inputName, cell.skeletonJson, cell.frameTimeSecs, cell.inputFrames);
      player.setOutput(cell.skeletonJson, cell.outputFrameTimeSecs, cell.outputFrames);
      body.dataset.clip = cell.inputName;
      body.dataset.output = `${cell.attribute}|${cell.content}`;
      onOpen(cell);
    } catch (e) {
      showError(e?.code ?? 'paper.open', String(e?.message ?? e));
    }
  }

  async function cellToApp(cell, button) {
    const worker = workerOf.get(cell.attribute);
    if (!worker) return;
    button.disabled = true;
    try {
      const reply = await request(worker, MSG.paperExport, { what: 'filter', attribute: cell.attribute });
      await onToApp({ attribute: cell.attribute, filterBytes: reply.bytes, clipName: cell.inputName, baseUrl: baseInput.value });
    } catch (e) {
      showError(e?.code ?? 'paper.to_app', String(e?.message ?? e));
    } finally {
      button.disabled = false;
    }
  }

  function request(worker, type, fields) {
    const id = nextId++;
    return new Promise((resolve, reject) => {
      pending.set(id, { resolve, reject });
      worker.postMessage(message(type, id, fields));
    });
  }

  async function exportFrom(attribute, what, content) {
    const worker = workerOf.get(attribute);
    if (!worker) return;
    try {
      const reply = await request(worker, MSG.paperExport, { what, attribute, content });
      if (what === 'filter') download(`${attribute}.stfilter.json`, reply.bytes, 'application/json');
      else download(`${content}_${attribute}.bvh`, reply.bytes, 'text/plain');
    } catch (e) {
      showError(e?.code ?? 'paper.export', String(e?.message ?? e));
    }
  }
  for (const [attribute, button] of rowExports) {
    button.addEventListener('click', () => exportFrom(attribute, 'filter'));
  }

  // The paper's questionnaire over this grid (42 stimuli), handed to the
  // study designer as a link: each filter travels as its #f= share link,
  // each input as its dataset URL, so the study page rebuilds these very
  // outputs.
  async function designStudy() {
    studyButton.disabled = true;
    try {
      const appUrl = `${location.origin}${location.pathname}`;
      const links = [];
      for (const a of axes.attributes) {
        const worker = workerOf.get(a.attribute);
        if (!worker) throw Object.assign(new Error(`the ${a.attribute} filter is not trained yet`), { code: 'paper.study' });
        const reply = await request(worker, MSG.paperExport, { what: 'filter', attribute: a.attribute });
        const text = new TextDecoder().decode(reply.bytes);
        links.push([a.attribute, wasm.studyFilterShareLink(`${a.attribute}.stfilter.json`, text, appUrl)]);
      }
      const base = new URL(baseInput.value, location.href).href;
      const design = wasm.studyPaperGridDesign(base, JSON.stringify(links));
      const link = wasm.studyLink(design);
      studyLink.href = new URL(`study.html#design&s=${link.fragment}`, location.href).href;
      studyLink.textContent = `Open the study designer with this grid's 42 stimuli (link of ${link.length} characters)`;
      studyLink.hidden = false;
      body.dataset.paperStudy = 'ready';
    } catch (e) {
      showError(e?.code ?? 'paper.study', String(e?.message ?? e));
    } finally {
      studyButton.disabled = false;
    }
  }
  studyButton.addEventListener('click', designStudy);

  function start() {
    fold.open = true;
    stopWorkers();
    const thisRun = ++runId;
    for (const { td } of cells.values()) {
      td.replaceChildren();
      td.dataset.state = 'pending';
    }
    fileErrors.replaceChildren();
    for (const b of rowExports.values()) b.disabled = true;
    const rows = axes.attributes.map((_, i) => i);
    // The app's pool size (every core, 2 to 8), at most one Worker a row.
    // These Workers are the paper run's own: the app's pool routes training
    // jobs of its session protocol, and a grid run must not queue behind
    // (or starve) the user's own training.
    const shares = shareRows(rows, Math.min(poolSize(), rows.length));
    const startMs = performance.now();
    const progressOf = new Map();
    const timing = {};
    let done = 0, cellsDone = 0, cellsFailed = 0;
    // Each Worker fetches the files its rows need, so one missing file can
    // be reported by several: listed once.
    const fileErrorNames = new Set();
    body.dataset.paper = 'running';
    body.dataset.paperCells = '0';
    runButton.disabled = true;
    cancelButton.disabled = false;
    studyButton.disabled = true;
    studyLink.hidden = true;
    shares.forEach((share, index) => {
      const worker = new Worker(new URL('../worker.js', import.meta.url), { type: 'module' });
      workers.push(worker);
      for (const r of share) workerOf.set(axes.attributes[r].attribute, worker);
      worker.onmessage = (event) => {
        const msg = event.data;
        if (thisRun !== runId) return;
        const bad = checkEnvelope(msg);
        if (bad) return showError('protocol.envelope', bad);
        const waiter = pending.get(msg.id);
        switch (msg.type) {
          case MSG.paperFile:
            if (!msg.ok && !fileErrorNames.has(msg.name)) {
              fileErrorNames.add(msg.name);
              fileErrors.append(el('li', {}, `${msg.name}: ${msg.code ?? 'error'}: ${msg.error}`));
            }
            break;
          case MSG.paperCell:
            fillCell(msg.cell);
            cellsDone++;
            if (!msg.cell.ok) cellsFailed++;
            body.dataset.paperCells = String(cellsDone);
            break;
          case MSG.paperProgress: {
            progressOf.set(index, msg.progress);
            const parts = [...progressOf.values()].filter((p) => !p.done).map((p) => {
              const learn = p.learn ? ` ${p.learn.stage} ${Math.round(100 * p.learn.fraction_done)}%` : ' applying';
              return `${p.attribute}:${learn}`;
            });
            setStatus(`${cellsDone} / 36 cells · ${parts.join(' · ') || 'finishing'}`);
            break;
          }
          case MSG.paperDone:
            done++;
            for (const key of ['fetchSecs', 'trainSecs', 'applySecs']) {
              timing[key] = Math.max(timing[key] ?? 0, msg[key]);
            }
            if (done === shares.length) {
              const secs = (performance.now() - startMs) / 1000;
              body.dataset.paper = 'done';
              body.dataset.paperSecs = secs.toFixed(2);
              // The slowest worker's fetch, training and apply+closure times.
              body.dataset.paperTiming = JSON.stringify(timing);
              body.dataset.paperFailed = String(cellsFailed);
              // A failed cell is not a finished one: "36 / 36" after every
              // fetch failed read as success.
              const failed = cellsFailed ? ` · ${cellsFailed} failed${fileErrorNames.size ? ` (${fileErrorNames.size} dataset files could not be read: listed above the grid)` : ''}` : '';
              setStatus(`${cellsDone - cellsFailed} / 36 cells in ${secs.toFixed(1)} s on ${shares.length} worker(s)${failed}`);
              runButton.disabled = false;
              cancelButton.disabled = true;
            }
            // A row's filter exists once any of its cells was made; a study
            // of the grid needs every cell (a failed run offered both, and
            // they only answered with an error banner).
            for (const r of msg.rows) {
              const attribute = axes.attributes[r].attribute;
              rowExports.get(attribute).disabled = !axes.contents.some((c) => cells.get(`${attribute}|${c.content}`).td.dataset.state === 'done');
            }
            studyButton.disabled = axes.attributes.some((a) => !workerOf.has(a.attribute)) || done !== shares.length || cellsFailed > 0;
            break;
          case MSG.paperExported:
            pending.delete(msg.id);
            waiter?.resolve(msg);
            break;
          case MSG.paperCancelled:
            break;
          case MSG.error:
            if (waiter) {
              pending.delete(msg.id);
              waiter.reject(Object.assign(new Error(msg.message), { code: msg.code }));
            } else {
              showError(msg.code, `paper worker: ${msg.message}`);
              for (const r of share) {
                for (const c of axes.contents) {
                  const entry = cells.get(`${axes.attributes[r].attribute}|${c.content}`);
                  if (entry.td.dataset.state === 'pending') {
                    fillCell({ ok: false, attribute: axes.attributes[r].attribute, content: c.content, code: msg.code, message: msg.message });
                  }
                }
              }
            }
            break;
          default:
            break;
        }
      };
      worker.onerror = (e) => {
        e.preventDefault();
        showError('worker', e.message || 'paper worker failed to start');
      };
      worker.postMessage(message(MSG.paperStart, nextId++, { rows: share, baseUrl: baseInput.value }));
    });
    setStatus(`fetching ${wasm.paperFileNames(Uint32Array.from(rows)).length} dataset files…`);
  }

  runButton.addEventListener('click', start);
  cancelButton.addEventListener('click', () => {
    for (const w of workers) w.postMessage(message(MSG.paperCancel, nextId++));
    // The workers stop between steps; terminate as a backstop so a cancel
    // always frees the cores at once.
    setTimeout(stopWorkers, 200);
    body.dataset.paper = 'cancelled';
    setStatus('cancelled');
    runButton.disabled = false;
    cancelButton.disabled = true;
  });
  body.dataset.paper = 'idle';
  return { start };
}
