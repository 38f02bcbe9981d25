// The clip list: one table row per clip with its summary, warnings, an
// editable role and content, and a Remove button. Everything from a file is set as
// text (never innerHTML).

const ROLES = [
  ['neutral', 'neutral'],
  ['styled', 'styled'],
  ['test', 'test'],
];

function cell(row, className, text = '') {
  const td = document.createElement('td');
  td.className = className;
  td.textContent = text;
  row.append(td);
  return td;
}

/** A new row for `clip` ({id, name}), in the loading state; its Remove
 *  button calls `onRemove(clipId)` (from the start: a wrong file can go
 *  before it has loaded); its content field calls `onContentChange(clipId,
 *  text)` (empty: decided by the core, src/filter/roles.rs training_contents). */
export function addClipRow(tbody, clip, onRoleChange, onRemove, onContentChange) {
  const row = document.createElement('tr');
  row.dataset.clipId = clip.id;
  row.dataset.state = 'loading';
  cell(row, 'name', clip.name);
  for (const c of ['frames', 'fps', 'duration', 'skeleton']) cell(row, c);
  const roleCell = cell(row, 'role');
  const select = document.createElement('select');
  select.className = 'role-select';
  select.setAttribute('aria-label', `role of ${clip.name}`);
  for (const [value, label] of ROLES) {
    const option = document.createElement('option');
    option.value = value;
    option.textContent = label;
    select.append(option);
  }
  const attribute = document.createElement('input');
  attribute.className = 'attribute';
  attribute.placeholder = 'attribute';
  attribute.setAttribute('aria-label', `style attribute of ${clip.name}`);
  const content = document.createElement('input');
  content.className = 'content';
  content.placeholder = 'content';
  content.size = 8;
  content.title = 'What the clip performs (walk, run…). Clips are phase-matched within a content. Empty: names such as x_walk_old_001.bvh group where they pair a neutral with a styled take; all other clips train together.';
  content.setAttribute('aria-label', `content of ${clip.name}`);
  content.addEventListener('input', () => onContentChange(clip.id, content.value.trim()));
  roleCell.append(select, attribute, content);
  const changed = () => {
    attribute.hidden = select.value !== 'styled';
    onRoleChange(clip.id, roleFromInputs(select, attribute));
  };
  select.addEventListener('change', changed);
  attribute.addEventListener('input', changed);
  select.disabled = true;
  attribute.hidden = true;
  cell(row, 'status', 'loading…');
  const remove = document.createElement('button');
  remove.className = 'clip-remove';
  remove.textContent = '×';
  remove.title = 'Remove from the list (trained filters stay)';
  remove.setAttribute('aria-label', `Remove ${clip.name}`);
  remove.addEventListener('click', () => onRemove(clip.id));
  cell(row, 'remove').append(remove);
  tbody.append(row);
  return row;
}

function roleFromInputs(select, attribute) {
  if (select.value === 'styled') return { role: 'styled', attribute: attribute.value.trim() || 'styled' };
  return { role: select.value };
}

/** Fills a row from a `clipLoaded` summary; `role` is the clip's role. */
export function showSummary(row, summary, role) {
  row.dataset.state = 'ok';
  const set = (c, text) => { row.querySelector(`.${c}`).textContent = text; };
  set('frames', String(summary.frameCount));
  // 1 / 0.0333333 s is 30.00003 fps: two decimals at most, trailing zeros dropped.
  set('fps', String(Math.round(summary.fps * 100) / 100));
  set('duration', `${summary.durationSecs.toFixed(2)} s`);
  set('skeleton', summary.skeletonText);
  const status = row.querySelector('.status');
  status.textContent = summary.warnings.length
    ? summary.warnings.map((w) => `warning: ${w.message}`).join('\n')
    : 'ok';
  status.dataset.code = summary.warnings[0]?.code ?? '';
  setRole(row, role);
  row.querySelector('.role-select').disabled = false;
}

export function setRole(row, role) {
  const select = row.querySelector('.role-select');
  const attribute = row.querySelector('.attribute');
  select.value = role.role;
  attribute.value = role.attribute ?? '';
  attribute.hidden = role.role !== 'styled';
}

/** Shows an error in the clip's own row; the row stays, the others work. */
export function showClipError(row, error) {
  const status = row.querySelector('.status');
  status.textContent = error.message;
  status.dataset.code = error.code ?? '';
  if (row.dataset.state === 'loading') {
    row.dataset.state = 'error';
    // A file that did not load has no role to offer (a disabled "neutral"
    // read as if it would train).
    row.querySelector('.role-select').hidden = true;
  } else {
    row.dataset.state = 'mismatch';
  }
}

/** Clears a per-clip note (e.g. an earlier mismatch) once it applies fine. */
export function clearClipNote(row) {
  if (row.dataset.state !== 'mismatch') return;
  row.dataset.state = 'ok';
  const status = row.querySelector('.status');
  status.textContent = 'ok';
  status.dataset.code = '';
}
