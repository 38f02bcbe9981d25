// The preview's GPU start: WebGL2 may draw first while WebGPU opens.
//
// Measured (scripts/gpu-startup.mjs, fresh profile, headless swiftshader,
// a loaded 2-core machine): a bare page gets its WebGPU device 5 to 50 ms
// after the adapter (first frame, median of 5: 534 ms), whatever limits it
// asks for, but the app's page waits 0.5 to 1.5 s for it, and so does a
// page with only the app's markup and stylesheet and none of its scripts
// (1,029 ms; without the app panel 706 ms, as the bare page): the GPU
// process is busy with the page's first paint then. A WebGL2 context is
// often ready sooner. So when WebGPU may be used and index.html's device
// request has not been answered yet, both open at once: the requested
// renderer on #view, and a WebGL2 player on a canvas stacked over it.
// Whichever is first draws; when WebGL2 was first, it hands its player
// over when WebGPU opens (`Player.setRenderer`: clips, transport and
// camera stay) and the stacked canvas leaves. The cost: getContext waits
// on the GPU process on the main thread, so WebGPU's own first frame came
// about 0.3 s later than without the WebGL2 start (scripts/first-frame.mjs
// with `.` and `.?early=0`). The page says which backend draws (main.js).
//
// Usage: const gpu = startPlayer({ wasm, canvas, requested, chooseBackend });
//   gpu.player: the Player (resolves as soon as it can draw);
//   gpu.final: resolves with {backend, framesBefore} once the requested
//   backend draws on `canvas` (at once when there is no handover;
//   framesBefore: the frames the stacked WebGL2 canvas drew);
//   gpu.fit(width, height): keeps the stacked canvas's size with #view's.

/** A canvas laid over `canvas` (its static position), pointer events passing through. */
function stackedCanvas(canvas) {
  const early = document.createElement('canvas');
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

export function startPlayer({ wasm, canvas, requested, chooseBackend, earlyStart = true }) {
  // `?backend=webgl2`, or no WebGPU in this browser: one renderer, as before.
  if (!earlyStart || requested === 'webgl2' || !navigator.gpu) {
    const player = chooseBackend(requested).then((b) => wasm.createPlayer(canvas, b));
    return { player, final: player.then((p) => ({ backend: p.backend(), framesBefore: 0 })), early: false, fit() {} };
  }
  // Both open at once: the requested renderer on #view, WebGL2 on the
  // stacked canvas. Whichever is first makes the player; when the
  // requested one wins, the WebGL2 one is not used at all.
  let early = stackedCanvas(canvas);
  const dropEarly = () => {
    early?.remove();
    early = null;
  };
  // `null` when the choice fell to WebGL2 (no adapter or device): the
  // stacked canvas's player is then the only one, with no second context.
  const opening = chooseBackend(requested).then((b) => (b === 'webgl2' ? null : wasm.openRenderer(canvas, b)));
  const earlyPlayer = wasm.createPlayer(early, 'webgl2').catch(() => null);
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
