// The preview's controls: transport (play/pause, step, scrub, loop, speed,
// frame counter), layout (overlay / side by side), trails, follow, camera
// reset (the button, a double click, F in keys.js), and
// pointer/wheel input forwarded to the wasm Player (the camera maths lives
// in src/render/camera.rs). The Player keeps all state; this file only
// turns DOM events into Player calls and shows what the Player reports.
//
// Usage: const preview = attachPreview(player, canvas, controlsElement);
//        each animation frame: player.tick(now / 1000); preview.update();

import { el } from '../dom.js';

const SPEEDS = [0.1, 0.25, 0.5, 1, 1.5, 2, 4];

/** Builds the controls inside `container` and wires `canvas` to `player`. */
export function attachPreview(player, canvas, container) {
  container.replaceChildren();
  const playButton = el('button', { type: 'button', id: 'play', 'aria-label': 'play or pause' }, 'Pause');
  const back = el('button', { type: 'button', id: 'step-back', 'aria-label': 'previous frame' }, '◀');
  const fwd = el('button', { type: 'button', id: 'step-forward', 'aria-label': 'next frame' }, '▶');
  const scrub = el('input', { type: 'range', id: 'scrub', min: '0', max: '0', step: '1', value: '0', 'aria-label': 'frame' });
  const counter = el('output', { id: 'frame-counter', 'aria-live': 'off' }, '0 / 0');
  const loopBox = el('input', { type: 'checkbox', id: 'loop' });
  loopBox.checked = player.looping;
  const loopLabel = el('label', {}, ' loop');
  loopLabel.prepend(loopBox);
  const speed = el('select', { id: 'speed', 'aria-label': 'speed' });
  for (const s of SPEEDS) {
    const option = el('option', { value: String(s) }, `${s}x`);
    if (s === 1) option.selected = true;
    speed.append(option);
  }
  const layout = el('select', { id: 'layout', 'aria-label': 'layout' });
  layout.append(el('option', { value: 'overlay' }, 'overlay'), el('option', { value: 'side' }, 'side by side'));
  layout.value = player.layout;
  const trailsBox = el('input', { type: 'checkbox', id: 'trails' });
  const trailsLabel = el('label', {}, ' trails');
  trailsLabel.prepend(trailsBox);
  const followBox = el('input', { type: 'checkbox', id: 'follow' });
  followBox.checked = player.follow;
  const followLabel = el('label', { title: 'The camera moves with the figure, so a walker stays in view whatever you orbit, pan or zoom' }, ' follow');
  followLabel.prepend(followBox);
  const reset = el('button', { type: 'button', id: 'reset-camera', title: 'Frame the figure again (F, or double-click the view)' }, 'Frame');
  playButton.title = 'Play or pause (Space)';
  back.title = 'Previous frame (←; Shift+← ten)';
  fwd.title = 'Next frame (→; Shift+→ ten)';
  scrub.title = 'Frame (Home: the first)';
  layout.title = 'Input and output in one view, or side by side (input left, output right)';
  trailsBox.title = 'Draw the path of the figure on the floor';
  container.append(playButton, back, fwd, scrub, counter, loopLabel, speed, layout, trailsLabel, followLabel, reset);

  playButton.addEventListener('click', () => (player.playing ? player.pause() : player.play()));
  back.addEventListener('click', () => player.stepFrames(-1));
  fwd.addEventListener('click', () => player.stepFrames(1));
  scrub.addEventListener('input', () => player.seekFrame(Number(scrub.value)));
  loopBox.addEventListener('change', () => player.setLoop(loopBox.checked));
  speed.addEventListener('change', () => player.setSpeed(Number(speed.value)));
  layout.addEventListener('change', () => player.setLayout(layout.value));
  trailsBox.addEventListener('change', () => player.setTrails(trailsBox.checked));
  followBox.addEventListener('change', () => player.setFollow(followBox.checked));
  reset.addEventListener('click', () => player.resetCamera());
  canvas.addEventListener('dblclick', () => player.resetCamera());

  // Pointer input in device pixels relative to the canvas, as the Player's
  // viewport is. Capture keeps a drag alive when it leaves the canvas.
  const at = (e) => {
    const r = canvas.getBoundingClientRect();
    const dpr = window.devicePixelRatio || 1;
    return [(e.clientX - r.left) * dpr, (e.clientY - r.top) * dpr];
  };
  canvas.style.touchAction = 'none';
  canvas.addEventListener('pointerdown', (e) => {
    canvas.setPointerCapture?.(e.pointerId);
    player.pointerDown(e.pointerId, ...at(e), e.button, e.shiftKey);
  });
  canvas.addEventListener('pointermove', (e) => player.pointerMove(e.pointerId, ...at(e)));
  for (const type of ['pointerup', 'pointercancel', 'lostpointercapture']) {
    canvas.addEventListener(type, (e) => player.pointerUp(e.pointerId));
  }
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    // deltaMode 1 is lines (Firefox): about 16 px each.
    player.wheel(e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY);
  }, { passive: false });

  let shownFrame = -1, shownCount = -1, shownPlaying = null;
  return {
    /** Refreshes the counter, scrub bar and play button from the Player. */
    update() {
      const frame = player.frame, count = player.frameCount, playing = player.playing;
      if (count !== shownCount) {
        scrub.max = String(Math.max(0, count - 1));
        // Nothing loaded yet (a link's filter waiting for a clip, no demo):
        // the transport says so instead of offering Pause on an empty view.
        for (const b of [playButton, back, fwd, scrub]) b.disabled = count === 0;
        shownCount = count;
        shownFrame = -1;
      }
      if (frame !== shownFrame) {
        // Frame numbers are 1-based for people; data-frame is the index.
        counter.textContent = `${count ? frame + 1 : 0} / ${count}`;
        counter.dataset.frame = String(frame);
        if (document.activeElement !== scrub) scrub.value = String(frame);
        shownFrame = frame;
      }
      if (playing !== shownPlaying) {
        playButton.textContent = playing ? 'Pause' : 'Play';
        shownPlaying = playing;
      }
    },
  };
}
