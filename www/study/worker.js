// The study page's Worker: fetches a stimulus's BVH (and filter) files,
// parses and filters them in the same wasm as the page, and transfers the
// frames back (through www/worker-host.js). Heavy work stays off the main
// thread so the clip playing in the canvas never stutters while the next
// trial is prepared.
import { serve } from '../worker-host.js';
import { MSG } from '../protocol.js';

let filters = null; // wasm StimulusFilters: each filter factored once
const adding = new Map(); // filter reference -> Promise of its addition
const texts = new Map(); // URL -> Promise<string>: each file fetched once

function fetchText(url) {
  if (!texts.has(url)) {
    const p = fetch(url).then(async (r) => {
      if (!r.ok) throw Object.assign(new Error(`${url}: HTTP ${r.status}`), { code: 'study.fetch' });
      return r.text();
    });
    p.catch(() => texts.delete(url)); // a failed fetch may be retried
    texts.set(url, p);
  }
  return texts.get(url);
}

async function clipText(wasm, clip, base) {
  if (clip.embeddedBvh) return clip.embeddedBvh;
  if (clip.url?.startsWith('demo:')) return wasm.studyDemoBvh(clip.url);
  if (!clip.url) throw Object.assign(new Error(`clip ${clip.name} has neither a URL nor embedded BVH`), { code: 'study.stimulus' });
  return fetchText(new URL(clip.url, base).href);
}

async function stimulusClip(wasm, { stimulus, input, base }) {
  const kind = stimulus.kind;
  const clipRef = kind.type === 'input' ? kind.clip : input;
  const bvh = await clipText(wasm, clipRef, base);
  if (kind.type === 'input') return wasm.stimulusInputClip(clipRef.name, bvh);
  if (!kind.filterLink) throw Object.assign(new Error(`stimulus ${stimulus.id}: no filter file or link`), { code: 'study.stimulus' });
  filters ??= new wasm.StimulusFilters();
  const ref = kind.filterLink;
  // Once per filter, even for trials prepared at the same time.
  if (!adding.has(ref)) {
    const added = (async () => {
      // A #f= share link carries the filter itself; a #r= recipe link is
      // trained here from its clips (the paper design's filters: short
      // links, no filter files to host); else a filter file URL.
      if (wasm.StimulusFilters.isLink(ref)) filters.addLink(ref);
      else if (wasm.StimulusFilters.isRecipe(ref)) filters.addRecipe(ref, await Promise.all(wasm.StimulusFilters.recipeUrls(ref).map(fetchText)));
      else filters.add(ref, await fetchText(new URL(ref, base).href));
    })();
    added.catch(() => adding.delete(ref)); // a failure may be retried
    adding.set(ref, added);
  }
  await adding.get(ref);
  return filters.apply(kind.filterLink, clipRef.name, bvh, kind.alpha);
}

serve(async (msg, { wasm, post }) => {
  if (msg.type !== MSG.studyStimulus) throw Object.assign(new Error(`unknown message type ${msg.type}`), { code: 'protocol.unknown_type' });
  const { name, skeletonJson, frameTimeSecs, frameCount, frames } = await stimulusClip(wasm, msg);
  post(MSG.studyStimulusDone, msg.id, { name, skeletonJson, frameTimeSecs, frameCount, frames });
});
