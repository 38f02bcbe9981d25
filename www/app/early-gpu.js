// wgpu opens WebGPU with its own navigator.gpu.requestAdapter() and then
// adapter.requestDevice(). index.html asked for both as the page began,
// when the GPU process was idle: asked for again once the wasm is ready,
// while the page paints and the Worker starts, they took 0.5 to 1.5 s of the
// way to the first frame (scripts/first-frame.mjs). `offerEarlyGpu` makes
// the next request of each answer with what index.html already holds: the
// same adapter, and the device it gave, whose limits are WebGPU's defaults,
// which cover the downlevel-WebGL2 limits wgpu asks for (checked here, else
// wgpu's own request goes to the browser). Each answer is given once; any
// later request (a second player) goes to the browser as before.

/** The limits wgpu's request names, all met by `device`? (max* at least, min* at most) */
export function limitsMet(device, requiredLimits = {}) {
  for (const [name, wanted] of Object.entries(requiredLimits)) {
    const has = device.limits[name];
    if (has === undefined) return false;
    if (name.startsWith('min') ? has > wanted : has < wanted) return false;
  }
  return true;
}

/** Plain copy of a GPUDeviceDescriptor's requiredLimits (a record, maybe a Map-like object). */
function limitsOf(descriptor) {
  const out = {};
  for (const name in descriptor?.requiredLimits ?? {}) out[name] = descriptor.requiredLimits[name];
  return out;
}

/**
 * Installs the one-shot answers on `gpu` (navigator.gpu) for `adapter` and
 * `device` (either may be null: nothing is installed then).
 */
export function offerEarlyGpu(gpu, adapter, device) {
  if (!gpu || !adapter || !device) return;
  gpu.requestAdapter = function requestAdapterOnce() {
    delete gpu.requestAdapter;
    return Promise.resolve(adapter);
  };
  adapter.requestDevice = function requestDeviceOnce(descriptor) {
    delete adapter.requestDevice;
    const features = [...(descriptor?.requiredFeatures ?? [])];
    if (features.every((f) => device.features.has(f)) && limitsMet(device, limitsOf(descriptor))) {
      return Promise.resolve(device);
    }
    // Not what wgpu needs: a real request (the adapter allows one device).
    device.destroy();
    return GPUAdapter.prototype.requestDevice.call(adapter, descriptor);
  };
}
