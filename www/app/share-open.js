// Opening a share link (issue 6): `#f=` lists the filter (label,
// provenance, expected skeleton) and filters every clip dropped after it;
// a clip with another skeleton is mapped by joint name and the user sees
// the unmapped joints and chooses "Go on" or "Stop". `#r=` downloads the
// recipe's clips and retrains in a Worker. A broken link shows its message
// as text; the caller then carries on as if there were no link.
import { el } from '../dom.js';
import { fetchFile } from './dataset.js';
import { askMapping, clearMapping, jointNames } from './map-joints.js';

const $ = (id) => document.getElementById(id);

/** The link in the page's URL, or null (`#f=…` / `#r=…` only). */
export function linkInLocation(hash = location.hash) {
  return /^#[fr]=/.test(hash) ? hash : null;
}

function status(text, code = '', detail = '') {
  const line = $('share-status');
  line.textContent = text;
  line.dataset.code = code;
  const box = $('share-detail');
  box.hidden = !detail;
  box.open = false;
  $('share-detail-text').textContent = detail;
}

/** What a user is told of a link the decoder refused: the link is damaged
 *  (a character changed or lost in copying; the decoder's reason, whatever
 *  part it tripped on, is one click away), or it is from a newer release. */
function linkRefused(e) {
  if (e.code === 'codec.version') return 'This link was made by a newer version of Style Filter: open it there, or ask for a filter file.';
  return 'This link is damaged or incomplete: copy it again.';
}

export function attachShareOpen({ wasm, app }) {
  const body = document.body;
  let shared = null; // {filter, expectedJoints} of the opened #f= link
  let nextShared = 1;
  const decided = new Set(); // clip ids already mapped, stopped or fitted
  let prompts = Promise.resolve(); // the mapping prompts, in turn

  function listFilter(opened, filterId) {
    const box = $('shared-filter');
    box.replaceChildren();
    box.dataset.filterId = filterId;
    box.append(el('h2', { class: 'shared-title' }, `Shared filter: ${opened.attribute}`));
    const provenance = el('p', { class: 'shared-provenance' }, `preset ${opened.preset}; trained on ${opened.clips.length} clips:`);
    const list = el('ul', { class: 'shared-clips' });
    for (const c of opened.clips) list.append(el('li', {}, `${c.name} (${c.role})`));
    const root = opened.expectedJoints[0];
    const skeleton = el('p', { class: 'shared-skeleton' },
      `expects a skeleton with motion root ${root} and ${opened.expectedJoints.length - 1} joints: ${opened.expectedJoints.slice(1).join(', ')}`);
    const hint = el('p', { class: 'shared-hint' }, 'Drop or choose a BVH clip to filter it.');
    box.append(provenance, list, skeleton, hint);
    box.hidden = false;
  }

  function openFilter(opened) {
    const id = `shared-${nextShared++}`;
    const filter = app.addFilterEntry(id, opened.attribute, opened.fileBytes.buffer, `${opened.attribute} (shared link)`);
    shared = { filter, expectedJoints: opened.expectedJoints };
    listFilter(opened, id);
    app.offerShareOn($('shared-filter'), filter);
    body.dataset.sharedFilter = opened.attribute;
    status(`Opened a shared filter: ${opened.attribute}`);
  }

  async function openRecipe(recipe) {
    body.dataset.recipe = 'downloading';
    const total = recipe.clips.length;
    const bar = $('share-progress');
    bar.hidden = false;
    bar.max = total;
    bar.value = 0;
    status(`Recipe for ${recipe.attribute} (${recipe.preset}): downloading ${total} clips from ${recipe.baseUrl}`);
    let done = 0;
    const files = await Promise.all(recipe.clips.map(async (c) => {
      const bytes = await fetchFile(c.url);
      done += 1;
      bar.value = done;
      status(`Recipe for ${recipe.attribute}: downloaded ${done} / ${total} clips`);
      // The sender's clip names: the file names it trained on.
      const name = c.path.split('/').pop();
      const role = c.role === 'styled' ? { role: 'styled', attribute: recipe.attribute } : { role: 'neutral' };
      return { name, bytes, url: c.url, role, content: c.content };
    }));
    const clips = await app.addFiles(files);
    const failed = clips.findIndex((c) => !c);
    if (failed >= 0) throw Object.assign(new Error(`clip ${files[failed].name} of the recipe did not load`), { code: 'share.recipe_clip' });
    body.dataset.recipe = 'training';
    status(`Recipe for ${recipe.attribute}: retraining in a Worker (${recipe.preset})`);
    const specs = clips.map((clip, i) => ({ clip, role: recipe.clips[i].role, attribute: recipe.attribute, content: recipe.clips[i].content }));
    const params = { preset: recipe.preset, ...(recipe.gpCycles ? { gpCycles: recipe.gpCycles } : {}) };
    const filter = await app.trainJob(recipe.attribute, specs, params);
    if (!filter) throw Object.assign(new Error('retraining from the recipe failed (see the job row)'), { code: 'share.recipe_training' });
    body.dataset.recipe = 'done';
    status(`Retrained ${recipe.attribute} from the recipe`);
    return filter;
  }

  /** Opens `link`; resolves true when it held a filter or recipe. */
  async function open(link) {
    let opened;
    try {
      opened = wasm.shareOpenLink(link);
    } catch (e) {
      // Most such links were cut short or altered when copied (a chat
      // wrapping it, a partial selection): whichever check the damage
      // trips, a user is told that, with the decoder's reason as detail.
      status(linkRefused(e), e.code ?? 'share.link', String(e.message));
      body.dataset.shareError = e.code ?? 'share.link';
      return false;
    }
    if (opened.kind === 'filter') {
      openFilter(opened);
      return true;
    }
    openRecipe(opened).catch((e) => {
      body.dataset.recipe = 'failed';
      status(e.message, e.code ?? 'share.recipe');
    });
    return true;
  }

  const clearPrompt = () => clearMapping($('share-mapping'));

  /** After a clip loads with a shared filter open: map, ask, then apply. */
  async function clipLoaded(clip) {
    if (!shared || decided.has(clip.id) || !app.filters.has(shared.filter.id)) return;
    decided.add(clip.id);
    const mapping = wasm.shareMapJoints(shared.expectedJoints, jointNames(clip));
    if (mapping.identity) {
      await app.applyTo(shared.filter.id, clip.id);
      return;
    }
    // One prompt at a time: clips dropped together are asked in turn.
    const turn = prompts.then(() => decide(clip, mapping));
    prompts = turn.catch(() => {});
    return turn;
  }

  async function decide(clip, mapping) {
    // Taken out of the list while an earlier prompt waited: not asked.
    if (clip.removed) return;
    body.dataset.mappingPrompt = clip.name;
    const choice = await askMapping($('share-mapping'), clip, mapping, 'the shared filter');
    clearPrompt();
    body.dataset.mappingChoice = choice;
    // Removed while asked: Go on would bring it back as a fitted copy.
    if (clip.removed) {
      status(`${clip.name} was removed from the list: not filtered`, 'share.mapping_removed');
      return;
    }
    if (choice === 'stop') {
      status(`Stopped: ${clip.name} was not filtered`, 'share.mapping_stopped');
      return;
    }
    let fitted;
    try {
      if (!clip.source.bytes) throw Object.assign(new Error(`${clip.name} has no file to map`), { code: 'share.fit' });
      fitted = wasm.shareFitClip(clip.name, new Uint8Array(clip.source.bytes), shared.expectedJoints);
    } catch (e) {
      status(e.message, e.code ?? 'share.fit');
      return;
    }
    // The fitted clip loads like a dropped file; its names are the
    // filter's now, so clipLoaded applies it without asking again.
    const bytes = new TextEncoder().encode(fitted.bvh).buffer;
    const [loaded] = await app.addFiles([{ name: fitted.name, bytes, role: { role: 'test' } }]);
    if (loaded) status(`${clip.name} goes through the joint mapping as ${fitted.name}`);
  }

  return { open, clipLoaded };
}
