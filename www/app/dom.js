// The element helper the app's panels share (share links, their opening,
// joint mapping): text is always set as text, never parsed as HTML.

/** A new `tag` element with `className` (if any) and `text` (if any). */
export function el(tag, className, text = '') {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text) node.textContent = text;
  return node;
}
