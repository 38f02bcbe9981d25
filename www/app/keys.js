// Keyboard transport for the preview: Space plays or pauses, the left and
// right arrows step one frame (with Shift, ten), Home goes to the first
// frame, F frames the figure again. Keys act when the focus is on the page itself or on the canvas
// (which takes the focus when clicked, with a visible ring): in a text
// field, a select, a slider or on a button the keys keep their own meaning
// (Space presses a focused button; arrows move a focused slider).
//
// Usage: attachKeys(player, canvas) once the Player exists.

const OWN_KEYS = new Set(['INPUT', 'SELECT', 'TEXTAREA', 'BUTTON', 'A', 'OUTPUT']);

/** True when `target` is where the transport keys belong. */
function forTransport(target, canvas) {
  if (target === canvas || target === document.body || target === document.documentElement) return true;
  return !(OWN_KEYS.has(target?.tagName) || target?.isContentEditable);
}

export function attachKeys(player, canvas) {
  canvas.tabIndex = 0;
  // A click or drag on the canvas gives it the focus, so the keys then act
  // on the preview (pointer events alone do not focus a canvas).
  canvas.addEventListener('pointerdown', () => canvas.focus({ preventScroll: true }));
  document.addEventListener('keydown', (e) => {
    if (e.defaultPrevented || e.ctrlKey || e.metaKey || e.altKey || !forTransport(e.target, canvas)) return;
    if (e.key === ' ' || e.code === 'Space') {
      if (player.playing) player.pause();
      else player.play();
    } else if (e.key === 'ArrowLeft' || e.key === 'ArrowRight') {
      player.pause();
      player.stepFrames((e.key === 'ArrowLeft' ? -1 : 1) * (e.shiftKey ? 10 : 1));
    } else if (e.key === 'Home') {
      player.seekFrame(0);
    } else if (e.key === 'f' || e.key === 'F') {
      player.resetCamera();
    } else {
      return;
    }
    // Space and the arrows would scroll the page otherwise.
    e.preventDefault();
  });
}
