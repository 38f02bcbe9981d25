// Taking clips out of the list: each row's Remove button, and Clear list
// with a confirm step. A removed clip leaves the page (its row, the role
// lists Train reads, the apply list, the preview and any prepared output:
// the app's `clipGone`) and every Worker that holds it (pool.removeClip,
// which also keeps it from ever being sent again). Trained filters stay:
// a filter holds what it learnt, not the clips. A job training on a
// removed clip keeps running: the Worker's learner took its own copies
// when it started (Workspace::start_training).

const $ = (id) => document.getElementById(id);

/**
 * Wires removal. `clips`: the app's Map (id -> clip, in list order);
 * `clipGone(clip, next)`: the app forgets `clip`, showing `next` (a loaded
 * clip, or null) if `clip` was on show; `note(text, code)`: the status line.
 * Returns {removeClip(clipId), clearList(), listChanged()}: listChanged
 * shows or hides Clear list as clips come and go.
 */
export function attachRemoval({ pool, clips, clipGone, note }) {
  const body = document.body;
  const bar = $('clip-list-controls');
  const clear = document.createElement('button');
  clear.id = 'clear-clips';
  clear.textContent = 'Clear list';
  // The confirm step, in place of the button: a list of 40 clips is not
  // lost to one slip of the mouse.
  const confirm = document.createElement('span');
  confirm.id = 'clear-confirm';
  confirm.setAttribute('role', 'group');
  confirm.setAttribute('aria-label', 'confirm clearing the clip list');
  confirm.hidden = true;
  const question = document.createElement('span');
  const yes = document.createElement('button');
  yes.id = 'clear-confirm-yes';
  yes.textContent = 'Remove all';
  const no = document.createElement('button');
  no.id = 'clear-confirm-no';
  no.textContent = 'Keep them';
  confirm.append(question, ' ', yes, ' ', no);
  bar.append(clear, confirm);

  function listChanged() {
    bar.hidden = clips.size === 0;
    if (clips.size === 0) closeConfirm(false);
  }

  function openConfirm() {
    const n = clips.size;
    question.textContent = `Remove all ${n} clip${n === 1 ? '' : 's'} from the list? Trained filters stay.`;
    clear.hidden = true;
    confirm.hidden = false;
    // The safe answer has the focus: Enter or Space keeps the list.
    no.focus();
  }

  function closeConfirm(refocus) {
    confirm.hidden = true;
    clear.hidden = false;
    if (refocus) clear.focus();
  }

  /** Where the keyboard goes once `row` is gone: the next row's Remove,
   *  else the previous row's, else the file picker's label area. */
  function focusAfter(row) {
    const target = row.nextElementSibling ?? row.previousElementSibling;
    if (target) target.querySelector('.clip-remove').focus();
    else $('drop').focus();
  }

  /** The loaded clip to show in place of `clip`: the next in the list, else the one before. */
  function nextShown(clip) {
    const list = [...clips.values()];
    const at = list.indexOf(clip);
    const after = list.slice(at + 1).find((c) => c.summary && !c.removed);
    return after ?? list.slice(0, at).reverse().find((c) => c.summary && !c.removed) ?? null;
  }

  /** Takes `clip` out of the page and the Workers; resolves once every
   *  Worker that had it answered. */
  function forget(clip, next) {
    const replies = pool.removeClip(clip);
    clips.delete(clip.id);
    clip.row.remove();
    clipGone(clip, next);
    body.dataset.clipsRemoved = String(Number(body.dataset.clipsRemoved ?? 0) + 1);
    return replies.catch((e) => note(`${clip.name}: ${e.message}`, e.code ?? 'app.remove'));
  }

  function removeClip(clipId) {
    const clip = clips.get(clipId);
    if (!clip) return Promise.resolve();
    const row = clip.row;
    const moveFocus = row.contains(document.activeElement) || document.activeElement === document.body;
    if (moveFocus) focusAfter(row);
    const done = forget(clip, nextShown(clip));
    note(`Removed ${clip.name} from the list.`);
    listChanged();
    return done;
  }

  /** Takes `list` out quietly (the demo making way for the user's files):
   *  no focus move, no note; nothing is shown in their place. */
  function retire(list) {
    const done = Promise.all(list.map((c) => forget(c, null)));
    listChanged();
    return done;
  }

  function clearList() {
    const all = [...clips.values()];
    const done = Promise.all(all.map((c) => forget(c, null)));
    note(`Removed ${all.length} clip${all.length === 1 ? '' : 's'} from the list; trained filters stay.`);
    listChanged();
    $('drop').focus();
    return done;
  }

  clear.addEventListener('click', openConfirm);
  no.addEventListener('click', () => closeConfirm(true));
  yes.addEventListener('click', () => {
    closeConfirm(false);
    clearList();
  });
  confirm.addEventListener('keydown', (e) => {
    if (e.key === 'Escape') closeConfirm(true);
  });
  listChanged();
  return { removeClip, clearList, listChanged, retire };
}
