// The page shell: starts the wasm, a module Worker running the same wasm,
// and the wgpu canvas; plays a demo clip the Worker generates. Query
// parameters (used by tests/e2e): backend=auto|webgpu|webgl2, demo=<name>,
// nodraw=1 (clear only: the pixel check's negative control),
// panic=main|worker (a deliberate Rust panic, to show the banner).
import init, * as wasm from '../pkg/stylefilter.js';
import { MSG, message, checkEnvelope } from './protocol.js';

const params = new URLSearchParams(location.search);
const body = document.body;
const banner = document.getElementById('banner');
const statusLine = document.getElementById('status');
const backendLabel = document.getElementById('backend');
const canvas = document.getElementById('view');

let mainPanicked = false;

function showBanner(code, text) {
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

// --- Worker: requests are promises keyed by id; a panic restarts it. ---
let worker = null;
let nextId = 1;
const pending = new Map();

function startWorker() {
  worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  worker.onmessage = (event) => {
    const msg = event.data;
    const bad = checkEnvelope(msg);
    if (bad) return showBanner('protocol.envelope', bad);
    const waiter = pending.get(msg.id);
    pending.delete(msg.id);
    if (msg.type === MSG.error) {
      if (msg.code === 'panic') {
        showBanner('panic', `worker: ${msg.message}`);
        body.dataset.workerRestarts = String(Number(body.dataset.workerRestarts ?? 0) + 1);
        restartWorker();
      } else if (waiter) {
        waiter.reject(Object.assign(new Error(msg.message), { code: msg.code }));
      } else {
        showBanner(msg.code, msg.message);
      }
      return;
    }
    if (waiter) waiter.resolve(msg);
  };
  worker.onerror = (e) => {
    e.preventDefault();
    showBanner('worker', e.message || 'worker failed to start');
  };
}

function restartWorker() {
  worker.terminate();
  for (const waiter of pending.values()) waiter.reject(new Error('worker restarted'));
  pending.clear();
  startWorker();
  request(MSG.hello).then(() => { body.dataset.worker = 'ready'; }, () => {});
}

function request(type, fields = {}, transfer = []) {
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve, reject });
    worker.postMessage(message(type, id, fields), transfer);
  });
}

// --- Canvas size in device pixels follows its CSS box. ---
function fitCanvas() {
  const dpr = window.devicePixelRatio || 1;
  const width = Math.max(1, Math.round(canvas.clientWidth * dpr));
  const height = Math.max(1, Math.round(canvas.clientHeight * dpr));
  if (canvas.width !== width || canvas.height !== height) {
    canvas.width = width;
    canvas.height = height;
  }
  return [width, height];
}

async function main() {
  setStatus('loading wasm…');
  await init();
  body.dataset.wasm = 'ready';

  startWorker();
  const hello = await request(MSG.hello);
  body.dataset.worker = 'ready';

  fitCanvas();
  const player = await wasm.createPlayer(canvas, params.get('backend') ?? 'auto');
  const backend = player.backend();
  body.dataset.backend = backend;
  backendLabel.textContent = backend === 'webgpu' ? 'WebGPU' : backend === 'webgl2' ? 'WebGL2' : backend;
  if (params.get('nodraw') === '1') player.setDrawSkeleton(false);

  const demo = params.get('demo') ?? hello.demos[0];
  const clip = await request(MSG.demoClip, { name: demo, cycles: 2 });
  const frames = player.loadClip(clip.skeletonJson, clip.frameTimeSecs, clip.frames);
  body.dataset.clip = clip.name;
  setStatus(`${clip.name}: ${frames} frames at ${Math.round(1 / clip.frameTimeSecs)} fps · stylefilter ${hello.version}`);

  const tick = (nowMs) => {
    if (mainPanicked) return;
    const [w, h] = fitCanvas();
    player.resize(w, h);
    player.draw(nowMs / 1000);
    body.dataset.framesDrawn = String(player.framesDrawn);
    // Milliseconds from navigation start (performance's time origin) to the
    // first presented frame: tests/e2e/load.test.mjs reads and prints it.
    if (body.dataset.firstFrameMs === undefined && player.framesDrawn > 0) {
      body.dataset.firstFrameMs = performance.now().toFixed(1);
    }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);

  if (params.get('panic') === 'worker') worker.postMessage(message(MSG.debugPanic, nextId++));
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
  if (!mainPanicked) {
    setStatus('failed');
    showBanner(e?.code ?? 'startup', String(e?.message ?? e));
  }
});
