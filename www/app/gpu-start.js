// The preview's GPU start: WebGL2 draws first while WebGPU opens.
//
// Measured (scripts/gpu-startup.mjs, fresh profile, headless swiftshader,
// a loaded 2-core machine): a bare page gets its WebGPU device 5 to 50 ms
// after the adapter (first frame, median of 5: 534 ms), whatever limits it
// asks for, but the app's page waits 0.5 to 1.5 s for it, and so does a
// page with only the app's markup and stylesheet and none of its scripts
// (1,029 ms; without the app panel 706 ms, as the bare page): the GPU
// process is busy with the page's first paint then. So when WebGPU may be
// used, a WebGL2 player on a canvas stacked over #view draws first, and
// the requested renderer opens on #view only once that player has shown a
// frame (`openAfter`, main.js): asked for at once, Dawn's adapter and
// device (0.2 to 2 s of the GPU process here) held back the WebGL2
// player's start by 0.6 to 2.9 s (getContext and the first WebGL calls wait
// on the GPU process; 0.2 to 0.5 s with WebGPU asked for later, measured
// with scripts/first-frame.mjs), at the cost of WebGPU's own first frame
// coming later. When WebGPU opens, the WebGL2 player is handed over
// (`Player.setRenderer`: clips, transport and camera stay) and the stacked
// canvas leaves. The page says which backend draws (main.js).
//
// Usage: const prepared = prepareStart({ canvas, requested, earlyStart });
//   (before the wasm is ready), then
//   const gpu = startPlayer({ wasm, canvas, requested, chooseBackend, earlyStart, openAfter, prepared });
//   gpu.player: the Player (resolves as soon as it can draw);
//   gpu.final: resolves with {backend, framesBefore} once the requested
//   backend draws on `canvas` (at once when there is no handover;
//   framesBefore: the frames the stacked WebGL2 canvas drew);
//   gpu.fit(width, height): keeps the stacked canvas's size with #view's.

/** A canvas laid over `canvas` (its static position), pointer events passing through; `made`: one made before (index.html's). */
function stackedCanvas(canvas, made = null) {
  const early = made ?? document.createElement('canvas');
  early.id = 'view-early';
  early.setAttribute('aria-hidden', 'true');
  early.width = canvas.width;
  early.height = canvas.height;
  Object.assign(early.style, {
    position: 'absolute',
    width: `${canvas.clientWidth}px`,
    height: `${canvas.clientHeight}px`,
    pointerEvents: 'none',
  });
  canvas.before(early);
  return early;
}

/** Does this page open WebGPU behind a WebGL2 start (the stacked canvas)? */
function stacks({ requested, earlyStart }) {
  return earlyStart && requested !== 'webgl2' && Boolean(navigator.gpu);
}

/**
 * Called before the wasm is ready: the canvas WebGL2 will draw on first
 * (the stacked one when WebGPU opens behind it: the canvas index.html made
 * and opened a context on, when it did; `canvas` itself when WebGL2 alone
 * draws) has its WebGL2 context opened now, with the options wgpu asks for
 * (wgpu-hal's gles/web.rs: antialias off), so wgpu's own getContext later
 * returns this same context. Opening it waits on the GPU process (0.25 to
 * 0.9 s in headless chromium with the WebGPU flags, where ANGLE runs on
 * SwiftShader's Vulkan; 10 to 40 ms without them, measured with
 * scripts/first-frame.mjs): so that wait overlaps the wasm's download and
 * compile instead of following them. Returns what startPlayer takes.
 */
export function prepareStart({ canvas, requested, earlyStart = true }) {
  const stacked = stacks({ requested, earlyStart });
  // WebGPU alone (?early=0): #view must stay free for its context.
  const webglOnly = requested === 'webgl2' || (requested === 'auto' && !navigator.gpu);
  if (!stacked && !webglOnly) return { stacked: null };
  const target = stacked ? stackedCanvas(canvas, globalThis.stylefilterEarlyCanvas) : canvas;
  // A null context (no WebGL2 here) is left for wgpu to report.
  target.getContext('webgl2', { antialias: false });
  performance.mark('stylefilter:webgl-context');
  return { stacked: stacked ? target : null };
}

export function startPlayer({ wasm, canvas, requested, chooseBackend, earlyStart = true, openAfter = Promise.resolve(), prepared = null }) {
  // `?backend=webgl2`, or no WebGPU in this browser: one renderer, as before.
  if (!stacks({ requested, earlyStart })) {
    const player = chooseBackend(requested).then((b) => wasm.createPlayer(canvas, b));
    return { player, final: player.then((p) => ({ backend: p.backend(), framesBefore: 0 })), early: false, fit() {} };
  }
  // Both open: the requested renderer on #view (once `openAfter`
  // resolves), WebGL2 on the stacked canvas. Whichever is first makes the
  // player; when the requested one wins, the WebGL2 one is not used at all.
  let early = prepared?.stacked ?? stackedCanvas(canvas);
  const dropEarly = () => {
    early?.remove();
    early = null;
  };
  const earlyPlayer = wasm.createPlayer(early, 'webgl2').catch(() => null);
  // The requested backend opens once `openAfter` resolves (main.js: the
  // WebGL2 player showed its first frame), or at once if WebGL2 failed.
  // `null` when the choice fell to WebGL2 (no adapter or device): the
  // stacked canvas's player is then the only one, with no second context.
  const gate = Promise.race([openAfter, earlyPlayer.then((p) => (p ? openAfter : undefined))]);
  const opening = gate.then(() => chooseBackend(requested))
    .then((b) => (b === 'webgl2' ? null : wasm.openRenderer(canvas, b)));
  const first = Promise.race([
    opening.then((renderer) => ({ renderer, answered: true }), (error) => ({ error, answered: true })),
    earlyPlayer.then((p) => ({ p })),
  ]);
  const player = first.then(async ({ renderer, p, error, answered }) => {
    if (renderer) {
      // The requested backend was first: no handover, WebGL2 unused.
      earlyPlayer.then((unused) => unused?.free());
      dropEarly();
      return wasm.playerWithRenderer(renderer);
    }
    if (p) return p; // WebGL2 draws; the handover follows (final).
    if (answered) {
      // The requested backend failed, or WebGL2 was chosen, before the
      // stacked canvas's player was ready: that player draws if it can.
      const fallback = await earlyPlayer;
      if (fallback) return fallback;
      dropEarly();
      if (error) throw error;
      return wasm.createPlayer(canvas, 'webgl2');
    }
    // WebGL2 failed first: the requested backend alone.
    dropEarly();
    const opened = await opening;
    return opened ? wasm.playerWithRenderer(opened) : wasm.createPlayer(canvas, 'webgl2');
  });
  const final = player.then(async (p) => {
    if (!early) return { backend: p.backend(), framesBefore: 0 };
    // No WebGPU after all (it failed, or WebGL2 was chosen): the stacked
    // canvas's WebGL2 player stays, and is what the page reports.
    const opened = await opening.catch(() => null);
    if (!opened) return { backend: p.backend(), framesBefore: 0 };
    const framesBefore = p.framesDrawn;
    p.setRenderer(opened);
    // One frame on #view now, so the stacked canvas leaves with the
    // picture already under it (no blank frame between the two).
    p.resize(canvas.width, canvas.height);
    p.tick(performance.now() / 1000);
    dropEarly();
    return { backend: p.backend(), framesBefore };
  });
  return {
    player,
    final,
    early: true,
    fit(width, height) {
      if (!early) return;
      early.style.width = `${canvas.clientWidth}px`;
      early.style.height = `${canvas.clientHeight}px`;
      if (early.width !== width || early.height !== height) {
        early.width = width;
        early.height = height;
      }
    },
  };
}
