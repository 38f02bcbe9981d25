// Analysis mode (study.html#analyse): the design (a study link or design
// JSON), any number of dropped result files (CSV or JSON) or the results
// a `stylefilter collect` server gives its owner token, and the core's
// report: per-stimulus means, the one-tailed paired t test of every output
// against its input towards the filter's attribute, side effects on the
// other scales, exclusions by attention checks, Fig. 8 / Fig. 9 as SVG and
// the tables as CSV. Numbers come from Rust; this file only lays them out.
import { el, download, showError, clearError, describe, svgElement } from '../dom.js';

const fmt = (v, digits = 3) => (v === null || v === undefined ? '' : Number(v).toFixed(digits));
const fmtP = (p) => (p === null || p === undefined ? '' : p < 0.001 ? p.toExponential(2) : p.toFixed(4));

function designFrom(wasm, text) {
  const t = text.trim();
  if (t.startsWith('{')) return wasm.studyCheckDesign(t);
  const hash = t.includes('#') ? t.slice(t.indexOf('#') + 1) : t;
  const link = hash.split('&').find((p) => /^sfs\d+\./.test(p) || p.startsWith('study=') || p.startsWith('s='));
  if (!link) throw Object.assign(new Error('paste a study link (…#s=sfs2.…) or a design JSON'), { code: 'study.link' });
  return wasm.studyFromLink(link.replace(/^s=/, ''));
}

const looksLikeDesign = (text) => {
  try {
    const v = JSON.parse(text);
    return v && typeof v === 'object' && Array.isArray(v.stimuli) && Array.isArray(v.scales);
  } catch {
    return false;
  }
};

export function runAnalysis({ wasm, root, initialDesignLink = '' }) {
  const files = new Map(); // name -> text; adding files keeps the earlier ones
  const designBox = el('textarea', { id: 'analysis-design', rows: 3, placeholder: 'Study link (…#s=sfs2.…) or design JSON' });
  designBox.value = initialDesignLink;
  const fileInput = el('input', { id: 'analysis-files', type: 'file', multiple: true, accept: '.csv,.json,text/csv,application/json' });
  const alphaInput = el('input', { id: 'analysis-alpha', type: 'number', min: '0.0001', max: '0.5', step: '0.01', value: '0.05' });
  const checksInput = el('input', { id: 'analysis-max-failed', type: 'number', min: '0', step: '1', value: '0' });
  const fileList = el('ul', { id: 'analysis-file-list' });
  const out = el('div', { id: 'analysis-output' });
  // What Analyse still needs, said rather than a button that does nothing.
  const hint = el('p', { id: 'analysis-hint', 'aria-live': 'polite' });
  const drop = el('div', { class: 'dropzone', id: 'analysis-drop', tabindex: '0' }, 'Drop result files (CSV or JSON) or a design here, or ', fileInput);

  async function addFiles(list) {
    for (const f of list) {
      const text = await f.text();
      if (looksLikeDesign(text)) designBox.value = text;
      else files.set(f.name, text);
    }
    analyse();
  }
  // The owner's results straight from a `stylefilter collect` server.
  const collectorInput = el('input', { id: 'analysis-collector', type: 'url', value: new URL('./', location.href).href, size: 30 });
  const tokenInput = el('input', { id: 'analysis-token', type: 'password', autocomplete: 'off', placeholder: 'owner token', size: 34 });
  async function loadFromCollector() {
    try {
      const id = JSON.parse(designFrom(wasm, designBox.value)).id;
      const base = new URL(collectorInput.value.trim(), location.href).href.replace(/\/?$/, '/');
      const response = await fetch(`${base}api/studies/${encodeURIComponent(id)}/results?format=csv`, { headers: { authorization: `Bearer ${tokenInput.value.trim()}` } });
      if (!response.ok) {
        const body = await response.json().catch(() => null);
        throw Object.assign(new Error(`collector: ${body?.message ?? `HTTP ${response.status}`}`), { code: body?.error ?? 'study.collector' });
      }
      files.set(`collector: ${id}`, await response.text()); // a second load replaces the first
      clearError();
      analyse();
    } catch (e) {
      const { code, message } = describe(e);
      showError(code, message);
    }
  }

  fileInput.addEventListener('change', () => addFiles([...fileInput.files]));
  drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
  drop.addEventListener('dragleave', () => drop.classList.remove('over'));
  drop.addEventListener('drop', (e) => {
    e.preventDefault();
    drop.classList.remove('over');
    addFiles([...e.dataTransfer.files]);
  });

  function analyse() {
    fileList.replaceChildren(...[...files.keys()].map((n) => el('li', {}, n)));
    const missing = [!designBox.value.trim() && 'the study’s design (its link or JSON)', files.size === 0 && 'at least one result file (CSV or JSON)'].filter(Boolean);
    hint.textContent = missing.length ? `Analysis needs ${missing.join(' and ')}.` : '';
    if (missing.length) return;
    let report;
    try {
      const designJson = designFrom(wasm, designBox.value);
      const options = { alpha: Number(alphaInput.value), maxFailedChecks: Math.max(0, Math.floor(Number(checksInput.value))) };
      const texts = [...files].map(([file, text]) => ({ file, text }));
      report = JSON.parse(wasm.studyAnalyse(designJson, JSON.stringify(texts), JSON.stringify(options)));
      clearError();
    } catch (e) {
      const { code, message } = describe(e);
      showError(code, message);
      return; // the earlier report stays on screen
    }
    out.replaceChildren(...renderReport(report));
    document.body.dataset.analysed = String(Number(document.body.dataset.analysed ?? 0) + 1);
  }

  root.replaceChildren(
    el('h2', {}, 'Analyse results'),
    el('label', {}, 'Design ', designBox),
    drop,
    el('div', { class: 'row' },
      el('label', {}, 'Collector ', collectorInput),
      el('label', {}, 'Owner token ', tokenInput),
      el('button', { id: 'analysis-load-collector', onclick: loadFromCollector }, 'Load from collector')),
    el('div', { class: 'row' },
      el('label', {}, 'Significance level α ', alphaInput),
      el('label', {}, 'Attention-check failures allowed ', checksInput),
      el('button', { id: 'analysis-run', onclick: analyse }, 'Analyse'),
      el('button', { onclick: () => { files.clear(); out.replaceChildren(); fileList.replaceChildren(); } }, 'Clear files')),
    hint,
    fileList,
    out,
  );
  return { addFiles, analyse };
}

function table(id, head, rows) {
  return el('div', { class: 'table-wrap' }, el('table', { id },
    el('thead', {}, el('tr', {}, head.map((h) => el('th', { scope: 'col' }, h)))),
    el('tbody', {}, rows)));
}

/** A test's cells: t, df, p, dz, or the reason it is undefined (never NaN). */
function testCells(st) {
  const r = st.test.result;
  const data = { scale: st.scaleId, n: String(st.test.n), significant: String(st.significant) };
  if (r.status === 'defined') {
    Object.assign(data, { t: String(r.t), df: String(r.df), p: String(r.p) });
    if (st.test.cohensDz !== null) data.dz = String(st.test.cohensDz);
    return { data, cells: [fmt(r.t), fmt(r.df, 0), fmtP(r.p), fmt(st.test.cohensDz), st.significant ? 'yes' : 'no'] };
  }
  data.undefined = r.reason;
  const why = { tooFewObservations: 'undefined: fewer than two pairs', zeroVariance: 'undefined: zero variance', nonFiniteData: 'undefined: non-finite data', numericalFailure: 'undefined: did not converge', lengthMismatch: 'undefined: unpaired data' }[r.reason] ?? 'undefined';
  return { data, cells: [el('span', { class: 'undefined' }, why), r.df ?? '', '', '', 'no'] };
}

function renderReport(report) {
  const a = report.analysis;
  const scaleName = (id) => id;
  const parts = [];
  parts.push(el('p', { id: 'analysis-summary', class: 'summary', dataset: { significant: String(a.significantOutputs), tested: String(a.testedOutputs), included: String(a.includedParticipants) } },
    `${a.significantOutputs} of ${a.testedOutputs} filtered outputs moved significantly towards their attribute (one-tailed paired t test, p < ${a.options.alpha}); `,
    `${a.includedParticipants} of ${a.participants.length} participants included.`));
  for (const p of report.fileProblems) parts.push(el('p', { class: 'problem' }, `${p.file}: ${p.message} (${p.code})`));
  for (const w of a.warnings) parts.push(el('p', { class: 'warning' }, w));

  parts.push(el('h3', {}, 'Participants'), table('analysis-participants', ['participant', 'ratings', 'checks answered', 'checks failed', 'excluded'],
    a.participants.map((p) => el('tr', { dataset: { participant: p.participantId, excluded: String(p.excluded) } },
      el('td', {}, p.participantId), el('td', {}, p.ratings), el('td', {}, p.checksAnswered), el('td', {}, p.checksFailed), el('td', {}, p.excluded ? 'excluded' : '')))));

  const scales = a.stimuli[0]?.scales.map((s) => s.scaleId) ?? [];
  parts.push(el('h3', {}, 'Mean ratings'), table('analysis-means', ['stimulus', ...scales.map((s) => `${scaleName(s)} mean (n)`)],
    a.stimuli.map((s) => el('tr', { dataset: { stimulus: s.stimulusId } }, el('td', {}, s.label),
      s.scales.map((m) => el('td', { dataset: { scale: m.scaleId, mean: m.mean === null ? '' : String(m.mean), n: String(m.n) } },
        m.mean === null ? 'no ratings' : `${fmt(m.mean)} (${m.n})`))))));

  const testHead = ['output', 'attribute', 'scale', 'n', 'mean diff', 't', 'df', 'p', 'dz', 'significant'];
  const testRow = (o, st, role) => {
    const { data, cells } = testCells(st);
    return el('tr', { dataset: { stimulus: o.stimulusId, role, ...data } },
      el('td', {}, o.label), el('td', {}, o.attribute), el('td', {}, st.scaleId), el('td', {}, st.test.n),
      el('td', {}, fmt(st.test.meanDiff)), cells.map((c) => el('td', {}, c)));
  };
  parts.push(el('h3', {}, 'Outputs against their inputs (one-tailed, towards the attribute)'),
    table('analysis-tests', testHead, a.outputs.filter((o) => o.target).map((o) => testRow(o, o.target, 'target'))));
  parts.push(el('h3', {}, 'Side effects on the other scales (two-sided)'),
    table('analysis-side-effects', [...testHead, 'moved towards'], a.outputs.flatMap((o) => o.sideEffects.map((st) => {
      const row = testRow(o, st, 'side');
      row.append(el('td', {}, st.shiftedTowards ?? ''));
      return row;
    }))));

  const figures = el('div', { class: 'figures' });
  for (const [id, svg, caption] of [['fig8', report.fig8Svg, 'Fig. 8: gender and age'], ['fig9', report.fig9Svg, 'Fig. 9: gender and emotion']]) {
    if (!svg) continue;
    try {
      figures.append(el('figure', { id }, svgElement(svg), el('figcaption', {}, caption)));
    } catch (e) {
      const { code, message } = describe(e);
      showError(code, message);
    }
  }
  parts.push(figures);
  parts.push(el('p', { class: 'downloads' }, 'Export: ',
    el('button', { id: 'export-means', onclick: () => download('means.csv', report.meansCsv, 'text/csv') }, 'means.csv'), ' ',
    el('button', { id: 'export-tests', onclick: () => download('tests.csv', report.testsCsv, 'text/csv') }, 'tests.csv'), ' ',
    el('button', { id: 'export-participants', onclick: () => download('participants.csv', report.participantsCsv, 'text/csv') }, 'participants.csv'), ' ',
    el('button', { id: 'export-figures', onclick: () => { if (report.fig8Svg) download('fig8.svg', report.fig8Svg, 'image/svg+xml'); if (report.fig9Svg) download('fig9.svg', report.fig9Svg, 'image/svg+xml'); } }, 'figures (SVG)')));
  return parts;
}
