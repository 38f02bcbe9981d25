// "Design a study": hands this session's clips and filters to the study
// designer (study.html#design&s=<link>) as the paper's design, every test
// clip alone and through every trained filter at the current α. Filters
// travel as #f= share links, clips as their URL (dataset files), their demo
// name, or embedded BVH text (dropped files), so the study page rebuilds the
// very motions the user saw. The core builds and checks the design.

/** Dropped files above this size are left out of a study link (named in the note). */
const MAX_EMBEDDED_BYTES = 256 * 1024;

const stimulusId = (name, taken) => {
  const base = name.replace(/\.bvh$/i, '').replace(/[^A-Za-z0-9_-]+/g, '-') || 'clip';
  let id = base;
  for (let k = 2; taken.has(id); k++) id = `${base}-${k}`;
  taken.add(id);
  return id;
};

function clipRef(clip) {
  const { source } = clip;
  if (source.kind === 'demo') return { name: clip.name, url: `demo:${source.name}`, embeddedBvh: null };
  if (source.url) return { name: clip.name, url: source.url, embeddedBvh: null };
  if (source.bytes && source.bytes.byteLength <= MAX_EMBEDDED_BYTES) {
    return { name: clip.name, url: null, embeddedBvh: new TextDecoder().decode(source.bytes) };
  }
  return null;
}

/**
 * `{href, length, inputs, outputs, skipped}` for the designer link, or
 * throws an error with a code when the session has nothing to study.
 * `clips` and `filters` are the app's Maps; `appUrl` is this page's URL
 * (the share links' origin).
 */
export function sessionStudyLink(wasm, { clips, filters, alpha, appUrl }) {
  const loaded = [...clips.values()].filter((c) => c.summary);
  const tests = loaded.filter((c) => c.role?.role === 'test');
  const chosen = tests.length ? tests : loaded.filter((c) => c.role?.role === 'neutral');
  const taken = new Set();
  const inputs = [];
  const skipped = [];
  for (const c of chosen) {
    const clip = clipRef(c);
    if (clip) inputs.push({ id: stimulusId(c.name, taken), label: c.name, clip });
    else skipped.push(c.name);
  }
  if (!inputs.length || !filters.size) {
    throw Object.assign(new Error('A study needs trained filters and test clips (or neutral clips) to show.'), { code: 'app.study_empty' });
  }
  const specs = [...filters.values()].map((f) => ({
    id: stimulusId(f.attribute, taken),
    attribute: f.attribute,
    alpha,
    link: wasm.studyFilterShareLink(`${f.attribute}.filter.json`, new TextDecoder().decode(f.bytes), appUrl),
  }));
  const design = JSON.parse(wasm.studyPaperDesign(JSON.stringify(inputs), JSON.stringify(specs)));
  design.id = 'session-study';
  design.title = 'How do these motions look?';
  const link = wasm.studyLink(JSON.stringify(design)); // checks the design too
  return {
    href: new URL(`study.html#design&s=${link.fragment}`, appUrl).href,
    length: link.length,
    inputs: inputs.length,
    outputs: inputs.length * specs.length,
    skipped,
  };
}
