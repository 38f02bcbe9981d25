// A clip with another skeleton than a filter's, mapped onto the filter's
// joints by name and alias (src/codec/joint_map.rs): the prompt both doors
// use (a shared link's filter, share-open.js, and the app's own filters
// here), and for the app's filters the "Map joints…" offer in the row of a
// clip whose Apply failed with filter.skeleton_mismatch. "Go on" loads the
// clip fitted to the filter (mapped joints renamed, unmapped ones added as
// still leaves) as a test clip `NAME.mapped.bvh` and applies the filter to
// it; the original clip and its row stay as they were.

import { el } from '../dom.js';

/** The clip's joint names from its summary's skeleton JSON. */
export function jointNames(clip) {
  return JSON.parse(clip.summary.skeletonJson).joints.map((j) => j.name);
}

/**
 * Shows in `box` how `mapping` ({pairs: [[filterJoint, clipJoint]],
 * unmapped}) fits `clip` to `against` (e.g. "the shared filter"), with Go
 * on and Stop; resolves 'go' | 'stop', or 'cancel' when the box is taken
 * by another prompt or the clip leaves the list (`cancelMapping`).
 * Everything from a file is text.
 */
export function askMapping(box, clip, mapping, against) {
  box.cancelMapping?.();
  box.replaceChildren();
  box.dataset.clipId = clip.id;
  const mappedBy = mapping.pairs.filter(([f, c]) => f !== c);
  box.append(el('p', { class: 'mapping-head' }, `${clip.name} has another skeleton than ${against} expects.`));
  box.append(el('p', { class: 'mapping-pairs' }, mappedBy.length
    ? `Mapped by name: ${mappedBy.map(([f, c]) => `${f} ← ${c}`).join(', ')}`
    : 'No joint needed another name.'));
  const unmapped = el('p', { class: 'mapping-unmapped' }, mapping.unmapped.length
    ? `Unmapped (held still at their rest pose): ${mapping.unmapped.join(', ')}`
    : 'Every joint the filter needs was found.');
  unmapped.dataset.count = String(mapping.unmapped.length);
  const go = el('button', { class: 'mapping-go' }, 'Go on');
  const stop = el('button', { class: 'mapping-stop' }, 'Stop');
  box.append(unmapped, go, stop);
  box.hidden = false;
  go.focus();
  return new Promise((resolve) => {
    go.addEventListener('click', () => resolve('go'), { once: true });
    stop.addEventListener('click', () => resolve('stop'), { once: true });
    box.cancelMapping = () => resolve('cancel');
  });
}

export function clearMapping(box) {
  box.replaceChildren();
  box.hidden = true;
  delete box.dataset.clipId;
  delete box.cancelMapping;
}

/** Closes `box`'s prompt if it asks about clip `clipId` (it left the list):
 *  its asker gets 'cancel', so queued prompts go on. */
export function cancelMapping(box, clipId) {
  if (box.dataset.clipId !== clipId) return;
  const cancel = box.cancelMapping;
  clearMapping(box);
  cancel?.();
}

/**
 * The app's side. `box` is the prompt's element, `status(text, code)`
 * says what happened, `addFiles` / `applyTo` are the app's.
 * `offer(clip, filter)` puts "Map joints…" in the clip's row (after a
 * skeleton mismatch there): a file's clip is fitted from its bytes, a demo
 * clip from its BVH text (wasm.demoBvh, the frames the list holds).
 */
export function attachMapJoints({ wasm, box, status, addFiles, applyTo }) {
  /** The clip as a BVH file's bytes (a Uint8Array), or null when it has none. */
  function clipBytes(clip) {
    if (clip.source?.bytes) return new Uint8Array(clip.source.bytes);
    if (clip.source?.kind === 'demo') return new TextEncoder().encode(wasm.demoBvh(clip.source.name, clip.source.cycles));
    return null;
  }

  // Fitted copies by source clip and filter joints (a copy fits only the
  // joints it was fitted to), each the promise of its loaded clip.
  const copies = new Map();

  async function map(clip, filter) {
    let expected;
    let mapping;
    try {
      expected = wasm.filterExpectedJoints(`${filter.attribute}.filter.json`, new Uint8Array(filter.bytes));
      mapping = wasm.shareMapJoints(expected, jointNames(clip));
    } catch (e) {
      status(e.message, e.code ?? 'app.map');
      return null;
    }
    document.body.dataset.mappingPrompt = clip.name;
    const choice = await askMapping(box, clip, mapping, `the ${filter.attribute} filter`);
    // Another prompt took the box (it says what happens next).
    if (choice === 'cancel' && !clip.removed) return null;
    if (choice !== 'cancel') clearMapping(box);
    document.body.dataset.mappingChoice = choice;
    if (clip.removed) {
      status(`${clip.name} was removed from the list: not mapped`, 'app.mapping_removed');
      return null;
    }
    if (choice !== 'go') {
      status(`${clip.name} was not mapped`, 'app.mapping_stopped');
      return null;
    }
    // Mapped before onto the same joints: that copy again (while it loads
    // too, so a second Go on adds no second row), unless it was removed.
    const key = `${clip.id}\n${expected.join('\n')}`;
    let copy = await copies.get(key);
    if (!copy || copy.removed) {
      let fitted;
      try {
        fitted = wasm.shareFitClip(clip.name, clipBytes(clip), expected);
      } catch (e) {
        status(e.message, e.code ?? 'app.map');
        return null;
      }
      const bytes = new TextEncoder().encode(fitted.bvh).buffer;
      const loading = addFiles([{ name: fitted.name, bytes, role: { role: 'test' } }]).then(([c]) => c);
      copies.set(key, loading);
      copy = await loading;
    }
    if (!copy) return null; // its row says why it did not load
    status(`${clip.name} goes through the joint mapping as ${copy.name}`);
    return applyTo(filter.id, copy.id);
  }

  function offer(clip, filter) {
    if (!filter || !(clip.source?.bytes || clip.source?.kind === 'demo')) return;
    const cell = clip.row.querySelector('.status');
    const button = el('button', { class: 'clip-map' }, 'Map joints…');
    button.title = `Fit ${clip.name} to the ${filter.attribute} filter's joints by name`;
    button.addEventListener('click', () => {
      map(clip, filter).catch((e) => status(e.message, e.code ?? 'app.map'));
    });
    cell.append(' ', button);
  }

  return { offer, map };
}
