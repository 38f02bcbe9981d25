// Designer mode (study.html#design): builds a StudyDesign (the core's JSON
// shape) from a form, checks it with the core, and shares it as a study
// link (the core's `sfs2.` fragment). One click gives the paper's design:
// every input and every input x filter output (6 x 6 = 42 stimuli).
import { el, download, showError, clearError, describe } from '../dom.js';

const DATASET_INPUTS = [
  ['walk', 'dataset-1_walk_normal_002.bvh'],
  ['run', 'dataset-1_run_normal_001.bvh'],
  ['dash', 'dataset-1_dash_normal_001.bvh'],
  ['kick', 'dataset-1_kick_normal_001.bvh'],
  ['punch', 'dataset-1_punch_normal_002.bvh'],
  ['bow', 'dataset-1_bow_normal_001.bvh'],
];
// The paper's six attribute filters: id and the dataset's style word. By
// default each is a recipe link (#r=, a few hundred characters) that trains
// the filter from the dataset's walks in the participant's browser, so the
// one-click study needs no filter files hosted anywhere.
const PAPER_FILTERS = [['masculine', 'masculinity'], ['feminine', 'feminine'], ['elderish', 'old'], ['childish', 'childish'], ['sad', 'sad'], ['happy', 'happy']];
const PAPER_PRESET = 'carry'; // the default of the app and the CLI

/** `id attribute #r=link alpha` lines for the paper's filters. */
function paperFilterLines(wasm, datasetBase) {
  const url = (name) => new URL(`${datasetBase}${name}`, location.href).href;
  return PAPER_FILTERS.map(([id, style]) => {
    const clips = [
      ...['001', '002'].map((t) => ({ url: url(`dataset-1_walk_normal_${t}.bvh`), role: 'neutral' })),
      ...['001', '002'].map((t) => ({ url: url(`dataset-1_walk_${style}_${t}.bvh`), role: 'styled' })),
    ];
    const recipe = wasm.shareRecipeLink(JSON.stringify({ attribute: id, preset: PAPER_PRESET, clips }), location.href);
    return `${id} ${id} ${recipe.link} 1.5`;
  }).join('\n');
}

/** Where a stimulus's files are fetched from (none for a #f= link or a
 *  demo or embedded clip). */
function stimulusUrls(wasm, stimulus) {
  const kind = stimulus.kind;
  if (kind.type === 'input') {
    const clip = kind.clip;
    return clip.embeddedBvh || !clip.url || clip.url.startsWith('demo:') ? [] : [clip.url];
  }
  const ref = kind.filterLink ?? '';
  if (wasm.StimulusFilters.isLink(ref)) return [];
  if (wasm.StimulusFilters.isRecipe(ref)) return wasm.StimulusFilters.recipeUrls(ref);
  return ref ? [new URL(ref, location.href).href] : [];
}

/** Fetches the head of every file the stimuli need; throws naming the
 *  first stimulus whose file cannot be fetched. */
async function checkStimulusFiles(wasm, design) {
  const seen = new Map(); // url -> Promise<status | error text>
  const probe = (url) => {
    if (!seen.has(url)) {
      // HEAD first (no body); a server that answers HEAD with an error
      // may still serve GET.
      seen.set(url, fetch(url, { method: 'HEAD' })
        .then((r) => (r.ok ? r : fetch(url)))
        .then((r) => (r.ok ? null : `HTTP ${r.status}`), (e) => String(e?.message ?? e)));
    }
    return seen.get(url);
  };
  for (const s of design.stimuli) {
    for (const url of stimulusUrls(wasm, s)) {
      const problem = await probe(url);
      if (problem) throw Object.assign(new Error(`stimulus ${s.id}: ${url} cannot be fetched (${problem}); fix its URL or embed the clip before making the link`), { code: 'study.fetch' });
    }
  }
  return seen.size;
}

const absolute = (url) => {
  if (url.startsWith('demo:')) return url; // generated in the page, not fetched
  try {
    return new URL(url, location.href).href;
  } catch {
    return url;
  }
};

/** `id url` per line. */
export function parseInputLines(text) {
  return text.split('\n').map((l) => l.trim()).filter(Boolean).map((line, i) => {
    const [id, url] = line.split(/\s+/);
    if (!id || !url) throw Object.assign(new Error(`input line ${i + 1}: expected "id url"`), { code: 'study.design' });
    return { id, label: id, clip: { name: url.split('/').pop(), url: absolute(url), embeddedBvh: null } };
  });
}

/** `id attribute filter-url-or-link [alpha]` per line. */
export function parseFilterLines(text) {
  return text.split('\n').map((l) => l.trim()).filter(Boolean).map((line, i) => {
    const [id, attribute, link, alpha] = line.split(/\s+/);
    if (!id || !attribute || !link) throw Object.assign(new Error(`filter line ${i + 1}: expected "id attribute url [alpha]"`), { code: 'study.design' });
    const a = alpha === undefined ? 1.5 : Number(alpha);
    if (!Number.isFinite(a)) throw Object.assign(new Error(`filter line ${i + 1}: alpha ${alpha} is not a number`), { code: 'study.design' });
    return { id, attribute, alpha: a, link: /(^|#)f=/.test(link) ? link : absolute(link) };
  });
}

export function runDesigner({ wasm, root, datasetBase, initialLink = null }) {
  let design = null; // the last design the core accepted or built
  const field = (id, label, input) => el('label', { class: 'field' }, label, input);
  const text = (id, value = '', rows = 3) => el('textarea', { id, rows }, value);
  const inputsBox = text('paper-inputs', DATASET_INPUTS.map(([id, f]) => `${id} ${datasetBase}${f}`).join('\n'), 6);
  const filtersBox = text('paper-filters', paperFilterLines(wasm, datasetBase), 6);
  const editor = el('div', { id: 'design-editor' });
  const linkOut = el('input', { id: 'study-link', readonly: true, type: 'text' });
  const linkInfo = el('p', { id: 'study-link-info' });
  const loadBox = text('design-load', '', 2);

  function setDesign(json) {
    design = JSON.parse(json);
    renderEditor();
    linkOut.value = '';
    linkInfo.textContent = `${design.stimuli.length} stimuli on ${design.scales.length} scales.`;
    document.body.dataset.stimuli = String(design.stimuli.length);
  }

  function attempt(action) {
    try {
      action();
      clearError();
    } catch (e) {
      const { code, message } = describe(e);
      showError(code, message);
    }
  }

  function paperDesign() {
    attempt(() => {
      const inputs = parseInputLines(inputsBox.value);
      const filters = parseFilterLines(filtersBox.value);
      setDesign(wasm.studyPaperDesign(JSON.stringify(inputs), JSON.stringify(filters)));
    });
  }

  async function makeLink() {
    try {
      readEditor();
      const checked = wasm.studyCheckDesign(JSON.stringify(design));
      design = JSON.parse(checked);
      // Every file a participant's page will fetch, fetched once now: a
      // link with a stimulus that cannot load is not made.
      linkInfo.textContent = 'Checking that every stimulus file can be fetched…';
      const files = await checkStimulusFiles(wasm, design);
      const link = wasm.studyLink(checked);
      linkOut.value = new URL(`study.html#s=${link.fragment}`, location.href).href;
      linkInfo.textContent = (link.length > link.recommendedMax
        ? `The link has ${link.length} characters (over ${link.recommendedMax}): mail and chat apps may cut it; use clip URLs instead of embedded clips.`
        : `The link has ${link.length} characters.`) + ` All ${files} stimulus files can be fetched.`;
      document.body.dataset.link = 'ready';
      clearError();
    } catch (e) {
      linkInfo.textContent = '';
      const { code, message } = describe(e);
      showError(code, message);
    }
  }

  async function embedClips() {
    try {
      readEditor();
      for (const s of design.stimuli) {
        if (s.kind.type !== 'input' || s.kind.clip.embeddedBvh || !s.kind.clip.url) continue;
        const r = await fetch(s.kind.clip.url);
        if (!r.ok) throw Object.assign(new Error(`${s.kind.clip.url}: HTTP ${r.status}`), { code: 'study.fetch' });
        s.kind.clip.embeddedBvh = await r.text();
      }
      renderEditor();
      await makeLink();
    } catch (e) {
      const { code, message } = describe(e);
      showError(code, message);
    }
  }

  // --- The editor: study texts and settings, scales, stimuli. ---
  const settingsFields = [
    ['id', 'Study id', 'input'], ['title', 'Title', 'input'], ['consentText', 'Consent text', 'textarea'],
    ['instructionsText', 'Instructions', 'textarea'], ['endText', 'End text', 'textarea'],
    ['completionCode', 'Completion code (shown after saving)', 'input'], ['completionUrl', 'Completion URL (redirect link)', 'input'],
    ['endpointUrl', 'Endpoint URL (each answer POSTed as JSON)', 'input'],
    ['collectorUrl', 'Collector URL (stylefilter collect; it fills this in itself)', 'input'],
  ];

  function renderEditor() {
    if (!design) return editor.replaceChildren(el('p', {}, 'Start from the paper design, or load a design.'));
    const settings = settingsFields.map(([key, label, tag]) => {
      const input = el(tag, { id: `design-${key}`, dataset: { key }, rows: tag === 'textarea' ? 3 : undefined });
      input.value = design[key] ?? '';
      return field(key, label, input);
    });
    const minWatch = el('input', { id: 'design-minWatchSecs', type: 'number', min: '0', step: '0.1', value: String(design.minWatchSecs) });
    const loop = el('input', { id: 'design-loopPlayback', type: 'checkbox', checked: design.loopPlayback });
    const progress = el('input', { id: 'design-showProgress', type: 'checkbox', checked: design.showProgress });
    const ordering = el('select', { id: 'design-ordering' },
      [['random', 'Random per participant (recorded seed)'], ['latinSquare', 'Balanced Latin square by participant index (?pi=N)'], ['fixed', 'Fixed (as listed)']]
        .map(([v, l]) => el('option', { value: v, selected: design.ordering.type === v }, l)));
    const scales = design.scales.map((s, i) => el('fieldset', { class: 'scale-editor', dataset: { index: String(i) } },
      el('legend', {}, `Scale ${i + 1}`),
      field('', 'Id ', el('input', { dataset: { skey: 'id' }, value: s.id })),
      field('', 'Left label ', el('input', { dataset: { skey: 'leftLabel' }, value: s.leftLabel })),
      field('', 'Right label ', el('input', { dataset: { skey: 'rightLabel' }, value: s.rightLabel })),
      field('', 'Levels (one per line) ', el('textarea', { dataset: { skey: 'levels' }, rows: s.levels.length }, s.levels.join('\n'))),
      field('', 'Scores (comma-separated) ', el('input', { dataset: { skey: 'scores' }, value: s.scores.join(', ') })),
      field('', 'Attributes towards the left ', el('input', { dataset: { skey: 'leftAttributes' }, value: s.leftAttributes.join(', ') })),
      field('', 'Attributes towards the right ', el('input', { dataset: { skey: 'rightAttributes' }, value: s.rightAttributes.join(', ') })),
      el('button', { type: 'button', onclick: () => { readEditor(); design.scales.splice(i, 1); renderEditor(); } }, 'Remove scale')));
    const addScale = el('button', { type: 'button', onclick: () => {
      readEditor();
      design.scales.push({ id: `scale${design.scales.length + 1}`, leftLabel: 'Left', rightLabel: 'Right', levels: ['Left', 'Somewhat left', 'Neither', 'Somewhat right', 'Right'], scores: [-1, -0.5, 0, 0.5, 1], leftAttributes: [], rightAttributes: [] });
      renderEditor();
    } }, 'Add scale');
    const rows = design.stimuli.map((s, i) => {
      const check = s.attentionCheck;
      const kind = s.kind.type === 'input'
        ? el('td', {}, 'input: ', el('input', { dataset: { stkey: 'url' }, value: s.kind.clip.url ?? '', size: 30 }), s.kind.clip.embeddedBvh ? ' (embedded)' : '')
        : el('td', {}, `${s.kind.inputId} + `, el('input', { dataset: { stkey: 'filterLink' }, value: s.kind.filterLink ?? '', size: 24 }),
          ' α ', el('input', { dataset: { stkey: 'alpha' }, type: 'number', step: '0.1', value: String(s.kind.alpha), size: 4 }));
      return el('tr', { dataset: { index: String(i) } },
        el('td', {}, el('input', { dataset: { stkey: 'id' }, value: s.id, size: 12 })),
        el('td', {}, el('input', { dataset: { stkey: 'label' }, value: s.label, size: 14 })), kind,
        el('td', {}, el('input', { dataset: { stkey: 'practice' }, type: 'checkbox', checked: s.practice, 'aria-label': 'practice' })),
        el('td', {}, el('input', { dataset: { stkey: 'check' }, value: check ? `${check.scaleId}:${check.expectedLevel}:${check.instruction}` : '', placeholder: 'scale:level:instruction', size: 22 })),
        el('td', {}, el('button', { type: 'button', onclick: () => { readEditor(); design.stimuli.splice(i, 1); renderEditor(); } }, '×')));
    });
    const newUrl = el('input', { id: 'add-input-url', placeholder: 'clip URL (BVH)', size: 30 });
    const addInput = el('button', { type: 'button', onclick: () => attempt(() => {
      readEditor();
      const [input] = parseInputLines(`in${design.stimuli.length + 1} ${newUrl.value}`);
      design.stimuli.push({ id: input.id, label: input.label, kind: { type: 'input', clip: input.clip }, practice: false, attentionCheck: null });
      renderEditor();
    }) }, 'Add input clip');
    const demoSelect = el('select', { id: 'add-demo' }, wasm.demoNames().map((n) => el('option', { value: n }, n)));
    const addDemo = el('button', { type: 'button', onclick: () => attempt(() => {
      readEditor();
      const name = demoSelect.value;
      design.stimuli.push({ id: `${name}-${design.stimuli.length + 1}`, label: name, kind: { type: 'input', clip: { name, url: `demo:${name}`, embeddedBvh: null } }, practice: false, attentionCheck: null });
      renderEditor();
    }) }, 'Add demo clip');
    const newFilter = el('input', { id: 'add-output-filter', placeholder: 'input-id attribute filter-url [alpha]', size: 40 });
    const addOutput = el('button', { type: 'button', onclick: () => attempt(() => {
      readEditor();
      const [inputId, ...rest] = newFilter.value.trim().split(/\s+/);
      const [f] = parseFilterLines(`${rest[0]} ${rest.join(' ')}`);
      design.stimuli.push({ id: `${inputId}+${f.id}-${design.stimuli.length + 1}`, label: `${inputId} + ${f.attribute}`,
        kind: { type: 'filtered', inputId, filterId: f.id, filterLink: f.link, attribute: f.attribute, alpha: f.alpha }, practice: false, attentionCheck: null });
      renderEditor();
    }) }, 'Add filter output');
    editor.replaceChildren(
      el('h3', {}, 'Study'), ...settings,
      el('div', { class: 'row' }, field('', 'Minimum watch time (s) ', minWatch), field('', 'Loop playback ', loop), field('', 'Progress bar ', progress)),
      field('', 'Order ', ordering),
      el('h3', {}, 'Scales'), ...scales, addScale,
      el('h3', {}, `Stimuli (${design.stimuli.length})`),
      el('div', { class: 'table-wrap' }, el('table', { id: 'design-stimuli' },
        el('thead', {}, el('tr', {}, ['id', 'label', 'shows', 'practice', 'attention check', ''].map((h) => el('th', {}, h)))),
        el('tbody', {}, rows))),
      el('div', { class: 'row' }, newUrl, addInput), el('div', { class: 'row' }, demoSelect, addDemo),
      el('div', { class: 'row' }, newFilter, addOutput));
  }

  /** Copies the form back into `design` (the core validates it later). */
  function readEditor() {
    if (!design) throw Object.assign(new Error('no design yet: start from the paper design or load one'), { code: 'study.design' });
    for (const input of editor.querySelectorAll('[data-key]')) {
      const v = input.value.trim();
      design[input.dataset.key] = ['completionCode', 'completionUrl', 'endpointUrl', 'collectorUrl'].includes(input.dataset.key) ? (v || null) : input.value;
    }
    design.minWatchSecs = Number(editor.querySelector('#design-minWatchSecs').value);
    design.loopPlayback = editor.querySelector('#design-loopPlayback').checked;
    design.showProgress = editor.querySelector('#design-showProgress').checked;
    design.ordering = { type: editor.querySelector('#design-ordering').value };
    const list = (v) => v.split(',').map((x) => x.trim()).filter(Boolean);
    for (const fs of editor.querySelectorAll('fieldset.scale-editor')) {
      const s = design.scales[Number(fs.dataset.index)];
      const get = (k) => fs.querySelector(`[data-skey="${k}"]`).value;
      Object.assign(s, { id: get('id').trim(), leftLabel: get('leftLabel'), rightLabel: get('rightLabel'),
        levels: get('levels').split('\n').map((x) => x.trim()).filter(Boolean), scores: list(get('scores')).map(Number),
        leftAttributes: list(get('leftAttributes')), rightAttributes: list(get('rightAttributes')) });
    }
    for (const tr of editor.querySelectorAll('#design-stimuli tbody tr')) {
      const s = design.stimuli[Number(tr.dataset.index)];
      const get = (k) => tr.querySelector(`[data-stkey="${k}"]`);
      s.id = get('id').value.trim();
      s.label = get('label').value;
      s.practice = get('practice').checked;
      if (s.kind.type === 'input') {
        const url = get('url').value.trim();
        if (url !== (s.kind.clip.url ?? '')) s.kind.clip = { name: url.split('/').pop(), url: url ? absolute(url) : null, embeddedBvh: null };
      } else {
        s.kind.filterLink = get('filterLink').value.trim() || null;
        s.kind.alpha = Number(get('alpha').value);
      }
      const check = get('check').value.trim();
      if (check) {
        const [scaleId, level, ...instruction] = check.split(':');
        s.attentionCheck = { scaleId, expectedLevel: Math.max(0, Math.floor(Number(level))) || 0, instruction: instruction.join(':') };
      } else {
        s.attentionCheck = null;
      }
    }
  }

  root.replaceChildren(
    el('h2', {}, 'Design a study'),
    el('section', { class: 'paper' },
      el('h3', {}, 'The paper’s design'),
      el('p', {}, 'Inputs (“id url”, one per line; a demo clip as demo:demo_walk_neutral) and filters (“id attribute filter-file-URL-or-#f=link [α]”); every input is shown alone and through every filter.'),
      el('div', { class: 'row' }, field('', 'Inputs ', inputsBox), field('', 'Filters ', filtersBox)),
      el('button', { id: 'paper-design', onclick: paperDesign }, 'Paper design (inputs + inputs × filters)')),
    el('section', {}, el('h3', {}, 'Or load a design'), loadBox,
      el('button', { id: 'design-load-button', onclick: () => attempt(() => {
        const t = loadBox.value.trim();
        const hash = t.includes('#') ? t.slice(t.indexOf('#') + 1).replace(/^s=/, '') : t;
        setDesign(t.startsWith('{') ? wasm.studyCheckDesign(t) : wasm.studyFromLink(hash));
      }) }, 'Load study link or JSON')),
    editor,
    el('section', { class: 'share' },
      el('h3', {}, 'Share'),
      el('div', { class: 'row' },
        el('button', { id: 'make-link', onclick: makeLink }, 'Make study link'),
        el('button', { id: 'embed-clips', onclick: embedClips }, 'Embed input clips in the link'),
        el('button', { id: 'download-design', onclick: () => attempt(() => { readEditor(); download(`${design.id}.design.json`, JSON.stringify(design, null, 2), 'application/json'); }) }, 'Download design JSON')),
      linkOut, linkInfo,
      el('p', {}, el('a', { id: 'open-link', href: '#', onclick: (e) => {
        e.preventDefault();
        // Said, not silent, before a link exists.
        attempt(() => {
          if (!linkOut.value) throw Object.assign(new Error('no study link yet: press Make study link first'), { code: 'study.no_link' });
          window.open(linkOut.value, '_blank', 'noopener');
        });
      } }, 'Open the participant view'))),
  );
  renderEditor();
  if (initialLink) {
    attempt(() => {
      setDesign(wasm.studyFromLink(initialLink));
      document.body.dataset.designFrom = 'link';
    });
  }
  return { paperDesign, makeLink };
}
