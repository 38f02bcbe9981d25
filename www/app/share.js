// The "Share" panel of a trained filter (issue 6): the #f= link with its
// length, a Copy button and the QR code the Rust core draws as SVG. A
// filter trained under a noise floor (the unified preset) whose exact link
// is too long for a QR code also gets its compact QR-sized link, labelled
// with the bound the codec measured for that form; the exact link (bit for
// bit the sender's filter) and the filter file stay offered. With no QR
// form, the exact link says it is too long for a QR code and offers the
// file. A filter trained from public URLs (the dataset button) also offers
// its #r= recipe link. Links and labels are set as text; the SVG is shown
// as an <img> from a Blob URL, never parsed into the page.

import { download, el } from '../dom.js';

/** The recipe job of a filter whose every training clip came from a URL. */
export function recipeJob(filter) {
  const specs = filter.specs ?? [];
  if (!specs.length || !specs.every((s) => s.clip.source?.url)) return null;
  return {
    attribute: filter.attribute,
    preset: filter.params.preset,
    ...(filter.params.gpCycles ? { gpCycles: filter.params.gpCycles } : {}),
    clips: specs.map((s) => ({ url: s.clip.source.url, role: s.role, ...(s.content ? { content: s.content } : {}) })),
  };
}

/** Copies `text`; where the clipboard is refused, selects it for Ctrl+C. */
async function copy(text, field, note) {
  try {
    await navigator.clipboard.writeText(text);
    note.textContent = 'copied';
    note.dataset.copied = 'clipboard';
  } catch {
    field.focus();
    field.select();
    note.textContent = 'selected: press Ctrl+C (or ⌘C) to copy';
    note.dataset.copied = 'selected';
  }
}

const TITLES = {
  compact: 'Compact link',
  filter: 'Filter link',
  exact: 'Exact filter link (bit for bit this filter)',
  recipe: 'Recipe link (retrains from the public clips)',
};

/**
 * One link block: heading, read-only text, length, Copy, QR or a note.
 * `kind` is its class (`share-${kind}`); `title` its heading key;
 * `compactAbove` says a compact link with a QR code is offered above.
 */
function linkBlock(kind, share, { onDownload, title = kind, compactAbove = false } = {}) {
  const block = el('div', { class: `share-link-block share-${kind}` });
  block.dataset.kind = kind;
  block.dataset.bytes = String(share.bytes);
  const heading = TITLES[title];
  const head = el('p', { class: 'share-head' }, `${heading}: ${share.bytes.toLocaleString('en')} bytes`);
  block.append(head);
  if (share.maxRmsDeg !== undefined) {
    block.dataset.maxRmsDeg = String(share.maxRmsDeg);
    block.append(el('p', { class: 'share-fidelity' },
      `compact: within ${share.maxRmsDeg}° RMS joint rotation of this filter (a QR-sized form; the exact link below is bit for bit)`));
  }
  const field = el('textarea', { class: 'share-text' });
  field.readOnly = true;
  field.rows = 3;
  field.value = share.link;
  field.setAttribute('aria-label', heading);
  const copyButton = el('button', { class: 'share-copy' }, 'Copy');
  copyButton.type = 'button';
  const copied = el('span', { class: 'share-copied' });
  copyButton.addEventListener('click', () => copy(share.link, field, copied));
  block.append(field, copyButton, copied);
  if (share.qrSvg) {
    const img = el('img', { class: 'share-qr' });
    img.alt = `QR code of the ${kind} link`;
    const url = URL.createObjectURL(new Blob([share.qrSvg], { type: 'image/svg+xml' }));
    img.src = url;
    block.dataset.qrUrl = url;
    block.append(img);
  } else {
    const max = share.qrMaxBytes.toLocaleString('en');
    const text = compactAbove
      ? `Too long for a QR code (at most ${max} bytes): the compact link above has one; share this link${onDownload ? ' or the filter file' : ''} for the exact filter.`
      : `Too long for a QR code (at most ${max} bytes): share the link itself${onDownload ? ' or the filter file' : ''}.`;
    block.append(el('p', { class: 'share-too-long' }, text));
    if (onDownload) {
      const file = el('button', { class: 'share-download' }, 'Download filter file');
      file.type = 'button';
      file.addEventListener('click', onDownload);
      block.append(file);
    }
  }
  return block;
}

/** Frees the QR codes' Blob URLs of a panel being replaced. */
function release(panel) {
  for (const block of panel?.querySelectorAll('.share-link-block') ?? []) {
    if (block.dataset.qrUrl) URL.revokeObjectURL(block.dataset.qrUrl);
  }
}

/**
 * The panel for `filter` ({id, attribute, bytes, params?, specs?}), built
 * from the page's URL `pageUrl`; errors are shown in it as text.
 */
export function sharePanel(wasm, filter, pageUrl) {
  const panel = el('div', { class: 'share-panel' });
  panel.dataset.filterId = filter.id;
  const fail = (what, e) => {
    const p = el('p', { class: 'share-error' }, `${what}: ${e.message}`);
    p.dataset.code = e.code ?? '';
    panel.append(p);
  };
  // The page's strengths and parts go into the filter it shares.
  let bytes = filter.bytes;
  try {
    bytes = filter.shareBytes?.() ?? bytes;
  } catch (e) {
    fail('Shared as trained, without the strengths set here', e);
  }
  const onDownload = () => download(`${filter.attribute}.filter.json`, bytes, 'application/json');
  try {
    const share = wasm.shareFilterLink(`${filter.attribute}.filter.json`, new Uint8Array(bytes), pageUrl);
    if (share.compact) panel.append(linkBlock('compact', share.compact));
    const title = share.compact ? 'exact' : 'filter';
    panel.append(linkBlock('filter', share, { onDownload, title, compactAbove: Boolean(share.compact) }));
  } catch (e) {
    fail('This filter cannot be shared as a link', e);
    const file = el('button', { class: 'share-download' }, 'Download filter file');
    file.addEventListener('click', onDownload);
    panel.append(file);
  }
  const job = recipeJob(filter);
  if (job) {
    try {
      panel.append(linkBlock('recipe', wasm.shareRecipeLink(JSON.stringify(job), pageUrl)));
    } catch (e) {
      fail('No recipe link', e);
    }
  }
  return panel;
}

/** Adds a "Share" button to `row` that opens (or closes) the panel. */
export function offerShare(row, wasm, filter) {
  let button = row.querySelector(':scope > .share-open');
  if (!button) {
    button = el('button', { class: 'share-open' }, 'Share');
    button.type = 'button';
    row.append(button);
  }
  // A retrained job shares its new filter: drop the old panel.
  const old = row.querySelector(':scope > .share-panel');
  release(old);
  old?.remove();
  button.onclick = () => {
    const open = row.querySelector(':scope > .share-panel');
    if (open) {
      release(open);
      open.remove();
      return;
    }
    row.append(sharePanel(wasm, filter, location.href));
  };
}
