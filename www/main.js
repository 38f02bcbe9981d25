// The page shell: starts the wasm, a module Worker running the same wasm,
// and the wgpu canvas; plays a demo clip the Worker generates. Query
// parameters (used by tests/e2e): backend=auto|webgpu|webgl2, demo=<name>,
// nodraw=1 (clear only: the pixel check's negative control),
// panic=main|worker (a deliberate Rust panic, to show the banner),
// output=<demo name> (a second clip shown as the output, e.g. the preview
// tests' styled walk beside the neutral one; no demo training then),
// layout=overlay|side, dataset=<base URL of the dataset's BVH files>
// (default: the public GitHub copy, app/dataset.js; tests use the /dataset/
// route of scripts/serve.mjs), paper=run (start the
// paper grid at once), nodemo=1 (no demo training), gpCycles=N (cap GP
// cycles: quick tests), early=0 (no WebGL2 frames while WebGPU opens,
// www/app/gpu-start.js). A #f= or #r= fragment is a share link
// (www/app/share-open.js): it replaces the demo.
import init, * as wasm from '../pkg/stylefilter.js';
import { MSG } from './protocol.js';
import { WorkerPool } from './app/pool.js';
import { firstDemo, prefetchDemo, startApp } from './app/app.js';
import { attachPreview } from './app/preview.js';
import { attachPaper } from './app/paper.js';
import { DEFAULT_BASE_URL, localDatasetUrl } from './app/dataset.js';
import { offerEarlyGpu } from './app/early-gpu.js';
import { prepareStart, startPlayer } from './app/gpu-start.js';
import { attachKeys } from './app/keys.js';

performance.mark('stylefilter:main-module');
const params = new URLSearchParams(location.search);
const body = document.body;
const banner = document.getElementById('banner');
const statusLine = document.getElementById('status');
const backendLabel = document.getElementById('backend');
const canvas = document.getElementById('view');

let mainPanicked = false;

/** Paints the controls under the preview (index.html held them back). */
function showControls() {
  document.documentElement.dataset.ui = 'shown';
}

function showBanner(code, text) {
  showControls();
  banner.hidden = false;
  banner.textContent = `Error (${code}): ${text}`;
  body.dataset.error = code;
}

function setStatus(text) {
  statusLine.textContent = text;
}

// The Rust panic hook calls this (see src/web/panic.rs).
globalThis.stylefilterPanic = (text) => {
  mainPanicked = true;
  showBanner('panic', text);
};
window.addEventListener('error', (e) => {
  if (!mainPanicked) showBanner('exception', e.message);
});
window.addEventListener('unhandledrejection', (e) => {
  if (!mainPanicked) showBanner('exception', String(e.reason?.message ?? e.reason));
});

// --- Workers: a pool (www/app/pool.js); a panic shows the banner and
// restarts that Worker, and the page keeps its clips and filters. ---
const pool = new WorkerPool({
  workerUrl: new URL('./worker.js', import.meta.url),
  // The wasm index.html is compiling: the Workers run the same module.
  wasmModule: globalThis.stylefilterWasm,
  onPanic: (slot, text) => {
    showBanner('panic', `worker: ${text}`);
    body.dataset.workerRestarts = String(Number(body.dataset.workerRestarts ?? 0) + 1);
  },
  onRestart: () => { body.dataset.worker = 'ready'; },
  onError: (code, text) => showBanner(code, text),
});

// --- Canvas size in device pixels follows its CSS box. ---
let gpu = null;
function fitCanvas() {
  const dpr = window.devicePixelRatio || 1;
  const width = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const height = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== width || canvas.height !== height) {
    canvas.width = width;
    canvas.height = height;
  }
  gpu?.fit(width, height);
  return [width, height];
}

const BACKEND_LABELS = { webgpu: 'WebGPU', webgl2: 'WebGL2' };

/**
 * `auto` becomes WebGPU when the adapter index.html asks for exists, else
 * WebGL2: wgpu's own detection would ask for one more adapter, which costs
 * up to seconds under swiftshader.
 */
async function chooseBackend(requested) {
  const gpuAsked = globalThis.stylefilterRequestGpu?.();
  const adapter = await (gpuAsked?.adapter ?? null);
  const backend = requested !== 'auto' ? requested : adapter ? 'webgpu' : 'webgl2';
  // wgpu's requests get the adapter and device index.html asked for.
  if (backend === 'webgpu') offerEarlyGpu(navigator.gpu, adapter, await (gpuAsked?.device ?? null));
  return backend;
}

/**
 * The demo clip the page shows first, made here (the same call the Worker
 * answers with, so the same values): the first frame then waits on the
 * wasm and the GPU only, not on the Worker's start (measured 0.5 to 1 s
 * after the WebGL2 player was ready, scripts/first-frame.mjs). The app
 * shows the Worker's copy when it arrives (the transport keeps its place).
 */
function firstClip() {
  const demo = firstDemo(params);
  if (!demo) return null;
  try {
    return wasm.demoClip(demo.name, demo.cycles);
  } catch {
    return null; // an unknown ?demo= name: the app says so
  }
}

async function main() {
  setStatus('loading wasm…');
  // The Worker starts while the page's wasm compiles, and runs that module.
  const workerReady = pool.start(0);
  prefetchDemo(pool, params);
  // The WebGL2 context opens while the wasm compiles (www/app/gpu-start.js).
  fitCanvas();
  const requested = params.get('backend') ?? 'auto';
  const earlyStart = params.get('early') !== '0';
  const prepared = prepareStart({ canvas, requested, earlyStart });
  // index.html started compiling the wasm as the page began.
  await init({ module_or_path: await globalThis.stylefilterWasm });
  body.dataset.wasm = 'ready';
  // Marks of the way to the first frame: tests/e2e/load.test.mjs prints them.
  performance.mark('stylefilter:wasm-ready');
  const pageClip = firstClip();
  // No demo frame comes first (?nodemo=1, ?output=, ?nodraw=1): nothing to wait for.
  if (!pageClip || params.get('nodraw') === '1') showControls();

  // Nothing but the preview waits for the GPU: opening it takes seconds on
  // WebGPU under swiftshader, and the clip list, drops and training work
  // meanwhile (the app shows its input once the player exists). Wiring
  // the app only after the GPU opened lost files picked in that window.
  fitCanvas();
  // Resolved once the first frame was drawn and the next animation frame
  // came (so that frame reached the screen): WebGPU opens only then when
  // WebGL2 draws first (www/app/gpu-start.js says why).
  let drawnFirst;
  // Or after 3 s regardless: a WebGL2 player that never draws (a lost
  // context, a canvas of no size) must not keep WebGPU from opening.
  const firstDrawn = new Promise((resolve) => {
    drawnFirst = resolve;
    setTimeout(resolve, 3000);
  });
  // WebGL2 draws at once on a stacked canvas while WebGPU opens, then hands
  // over (www/app/gpu-start.js); body[data-backend] and data-frames-drawn
  // (what the tests wait on) tell of the requested backend only, and the
  // label says which one draws meanwhile.
  gpu = startPlayer({
    wasm,
    canvas,
    requested,
    chooseBackend,
    earlyStart,
    openAfter: firstDrawn,
    prepared,
  });
  const playerReady = gpu.player;
  // The tests reach the app through this handle (e.g. to make a Worker panic).
  const app = startApp({ pool, player: playerReady, params, setStatus, wasm });
  globalThis.stylefilterApp = app;
  workerReady.then((hello) => {
    performance.mark('stylefilter:worker-ready');
    body.dataset.worker = 'ready';
    setStatus(`stylefilter ${hello.version} · ${pool.size} workers`);
  }, (e) => showBanner(e?.code ?? 'worker', String(e?.message ?? e)));

  const player = await playerReady;
  performance.mark('stylefilter:player');
  // The app may have shown the Worker's clip already (it answered first).
  if (pageClip && player.frameCount === 0) {
    player.setInput(pageClip.name, pageClip.skeletonJson, pageClip.frameTimeSecs, pageClip.frames);
  }
  // Measurements reach the player through this (scripts/alpha-latency.mjs).
  globalThis.stylefilterPlayer = player;
  // WebGL2 was first on the stacked canvas: said until the handover.
  if (gpu.early && player.backend() === 'webgl2') {
    backendLabel.textContent = 'WebGL2 (WebGPU opening…)';
  }
  if (params.get('nodraw') === '1') player.setDrawSkeleton(false);
  // Frames drawn by the requested backend (null until it draws).
  let framesBefore = null;
  gpu.final.then((final) => {
    performance.mark('stylefilter:gpu-ready');
    framesBefore = final.framesBefore;
    body.dataset.backend = final.backend;
    body.dataset.playerReadyMs = performance.now().toFixed(0);
    backendLabel.textContent = BACKEND_LABELS[final.backend] ?? final.backend;
  }, (e) => {
    if (!mainPanicked) showBanner(e?.code ?? 'startup', String(e?.message ?? e));
  });

  const preview = attachPreview(player, canvas, document.getElementById('preview-controls'));
  attachKeys(player, canvas);
  if (params.get('layout')) player.setLayout(params.get('layout'));
  const paper = attachPaper({
    container: document.getElementById('paper'),
    wasm,
    player,
    // The same folder the app's dataset button fetches from.
    baseUrl: params.get('dataset') ?? DEFAULT_BASE_URL,
    showError: showBanner,
    onOpen: (cell) => {
      canvas.scrollIntoView({ block: 'nearest' });
      app.gridShown(cell);
    },
    onToApp: (taken) => {
      canvas.scrollIntoView({ block: 'nearest' });
      return app.fromGrid(taken);
    },
  });
  if (params.get('paper') === 'run') paper.start();
  // Served with its data (scripts/serve.mjs), the page reads the dataset
  // from beside itself instead of the network: the fields still holding
  // the public default take the local folder (after the first frame's
  // rush; a field the user edited is left alone).
  if (!params.get('dataset')) {
    setTimeout(() => localDatasetUrl().then((url) => {
      if (!url) return;
      for (const id of ['paper-base', 'dataset-url']) {
        const input = document.getElementById(id);
        if (input && input.value === DEFAULT_BASE_URL) input.value = url;
      }
    }), 2000);
  }

  let shownOne = false;
  // Animation frames begun since the first skeleton frame was drawn.
  let framesSinceFirst = null;
  const tick = (nowMs) => {
    if (mainPanicked) return;
    const [w, h] = fitCanvas();
    player.resize(w, h);
    const drew = player.tick(nowMs / 1000);
    preview.update();
    // The animation frame after the first drawn one: that one was shown.
    if (shownOne) drawnFirst();
    shownOne = player.framesDrawn > 0;
    // 0 while only the stacked WebGL2 canvas draws.
    body.dataset.framesDrawn = String(framesBefore === null ? 0 : player.framesDrawn - framesBefore);
    if (framesBefore !== null) {
      // The first frame of the requested backend (after any WebGL2 start).
      if (body.dataset.finalFrameMs === undefined && player.framesDrawn > framesBefore) {
        body.dataset.finalFrameMs = performance.now().toFixed(1);
        performance.mark('stylefilter:final-frame');
      }
    }
    // Milliseconds from navigation start (performance's time origin) to the
    // first presented frame that shows a skeleton (an input clip, drawn:
    // a frame of only the background and grid does not count), whichever
    // backend drew it: tests/e2e/load.test.mjs and scripts/first-frame.mjs
    // read it.
    if (body.dataset.firstFrameMs === undefined && drew && player.frameCount > 0 && params.get('nodraw') !== '1') {
      body.dataset.firstFrameMs = performance.now().toFixed(1);
      body.dataset.firstFrameBackend = player.backend();
      body.dataset.firstFrameClip = player.inputName;
      performance.mark('stylefilter:first-frame');
      framesSinceFirst = 0;
    } else if (framesSinceFirst !== null && ++framesSinceFirst === 2) {
      // When that frame was on screen: drawn is not shown, and under
      // swiftshader the first frames' compositing takes 0.1 to 0.5 s (GPU
      // process trace). Chromium begins no new frame while one still waits
      // to be swapped, so the second animation frame after the drawn one
      // begins after it was swapped (traced: 20 ms after the swap that
      // showed it ended). The figure the load tests print.
      body.dataset.firstShownMs = performance.now().toFixed(1);
      performance.mark('stylefilter:first-shown');
      showControls();
    }
    requestAnimationFrame(tick);
  };
  // The first frame at once (the GPU just opened), not a frame later.
  tick(performance.now());

  if (params.get('output')) {
    // After the input: setInput drops any output.
    await app.inputShown;
    const name = params.get('output');
    const out = await pool.request(0, MSG.demoClip, { clipId: `output:${name}`, name, cycles: 2 });
    player.setOutput(out.summary.skeletonJson, out.summary.frameTimeSecs, out.frames);
    body.dataset.output = out.summary.name;
  }
  if (params.get('panic') === 'worker') pool.post(0, MSG.debugPanic);
  if (params.get('panic') === 'main') {
    // Let a few frames show first, so the test sees a live page die visibly.
    setTimeout(() => {
      try {
        wasm.debugPanic('page');
      } catch (e) {
        if (!mainPanicked) throw e;
      }
    }, 300);
  }
}

main().catch((e) => {
  showControls();
  if (!mainPanicked) {
    setStatus('failed');
    showBanner(e?.code ?? 'startup', String(e?.message ?? e));
  }
});
