// The DOM helpers every page shares (the app, the paper grid, the study
// pages). Text always goes in as text (never innerHTML): clip names,
// designs, links and result files come from strangers, so nothing in them
// may become markup.

/** `el('button', {class: 'x', onclick}, 'text', child)`. */
export function el(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attrs)) {
    if (value === undefined || value === null || value === false) continue;
    if (key.startsWith('on') && typeof value === 'function') node.addEventListener(key.slice(2), value);
    else if (key === 'dataset') Object.assign(node.dataset, value);
    else if (key in node && typeof value !== 'string') node[key] = value;
    else node.setAttribute(key, value === true ? '' : String(value));
  }
  for (const child of children.flat()) {
    if (child === undefined || child === null || child === false) continue;
    node.append(child instanceof Node ? child : document.createTextNode(String(child)));
  }
  return node;
}

const banner = () => document.getElementById('banner');

/** Shows an error as text; the page keeps everything it has and goes on. */
export function showError(code, message) {
  const b = banner();
  b.hidden = false;
  b.textContent = `Error (${code}): ${message}`;
  document.body.dataset.error = code;
}

export function clearError() {
  const b = banner();
  b.hidden = true;
  b.textContent = '';
  delete document.body.dataset.error;
}

/** The error's stable code and message, whatever was thrown. */
export function describe(e) {
  return { code: e?.code ?? 'exception', message: String(e?.message ?? e) };
}

/** Offers `data` (text or bytes) as a file download. */
export function download(fileName, data, type = 'text/plain') {
  const url = URL.createObjectURL(new Blob([data], { type }));
  const a = el('a', { href: url, download: fileName });
  document.body.append(a);
  a.click();
  a.remove();
  // Long enough for the browser to start the download of a large file.
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/**
 * Parses SVG text the core built (its labels XML-escaped) into an element,
 * via DOMParser rather than innerHTML; scripts and event attributes are
 * stripped as a second line of defence.
 */
export function svgElement(svgText) {
  const doc = new DOMParser().parseFromString(svgText, 'image/svg+xml');
  const root = doc.documentElement;
  if (root.nodeName !== 'svg') throw Object.assign(new Error('figure is not SVG'), { code: 'study.plot' });
  for (const s of root.querySelectorAll('script, foreignObject')) s.remove();
  for (const node of root.querySelectorAll('*')) {
    for (const attr of [...node.attributes]) if (attr.name.startsWith('on')) node.removeAttribute(attr.name);
  }
  return document.importNode(root, true);
}
