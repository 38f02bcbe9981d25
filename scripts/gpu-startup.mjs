#!/usr/bin/env node
// How long the browser alone takes to open WebGPU, without the app: a bare
// page (no wasm, no Worker, no stylesheet) asks for an adapter and a
// device as its first script, in a fresh profile (the e2e suite's chromium
// and WebGPU flags), then configures its canvas and presents one cleared
// frame. Variants of the device request show whether what is asked for
// matters: `default` (no limits, what index.html asks for), `wgpu` (the
// limits wgpu's own request names: downlevel WebGL2 defaults at the
// adapter's resolution, src/render/gpu.rs), `adapter-max` (every adapter
// limit) and `low-power` (powerPreference on the adapter request). Then
// the app itself (index.html, first load) for comparison. Rounds alternate
// the variants so a busy machine slows each alike; prints every figure
// and the medians.
//
//   node scripts/gpu-startup.mjs [--rounds N] [--variants default,wgpu,...] [--app]
import { mkdtempSync, readFileSync, writeFileSync, rmSync, symlinkSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { launch, waitForFrames } from '../tests/e2e/harness.mjs';
import { REPO_ROOT, startServer } from './serve.mjs';
import { median, takeOption } from './args.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => takeOption(args, name, fallback);
const rounds = Number(option('--rounds', '3'));
const variants = option('--variants', 'default,wgpu,adapter-max,low-power').split(',');
const withApp = args.includes('--app');

// The limits wgpu 2x asks for on WebGPU with downlevel_webgl2_defaults()
// .using_resolution(adapter.limits()): the WebGL2 floor, the texture sizes
// raised to the adapter's (read here from the adapter, as wgpu does).
const WGPU_LIMITS = {
  maxTextureDimension1D: 'adapter', maxTextureDimension2D: 'adapter', maxTextureDimension3D: 256,
  maxTextureArrayLayers: 256, maxBindGroups: 4, maxBindingsPerBindGroup: 1000,
  maxDynamicUniformBuffersPerPipelineLayout: 8, maxDynamicStorageBuffersPerPipelineLayout: 0,
  maxSampledTexturesPerShaderStage: 16, maxSamplersPerShaderStage: 16, maxStorageBuffersPerShaderStage: 0,
  maxStorageTexturesPerShaderStage: 0, maxUniformBuffersPerShaderStage: 11, maxUniformBufferBindingSize: 16384,
  maxStorageBufferBindingSize: 0, maxVertexBuffers: 8, maxBufferSize: 268435456, maxVertexAttributes: 16,
  maxVertexBufferArrayStride: 255, minUniformBufferOffsetAlignment: 256, minStorageBufferOffsetAlignment: 256,
  maxInterStageShaderVariables: 16, maxColorAttachments: 4, maxColorAttachmentBytesPerSample: 32,
  maxComputeWorkgroupStorageSize: 0, maxComputeInvocationsPerWorkgroup: 0, maxComputeWorkgroupSizeX: 0,
  maxComputeWorkgroupSizeY: 0, maxComputeWorkgroupSizeZ: 0, maxComputeWorkgroupsPerDimension: 0,
};

const page = (variant) => `<!doctype html><html><head><meta charset="utf-8"><link rel="icon" href="data:,">
<script>
const variant = ${JSON.stringify(variant)};
const WGPU_LIMITS = ${JSON.stringify(WGPU_LIMITS)};
function descriptor(adapter) {
  if (variant === 'wgpu') {
    const requiredLimits = {};
    for (const [k, v] of Object.entries(WGPU_LIMITS)) {
      if (!(k in adapter.limits)) continue;
      // WebGPU rejects a limit better than the adapter's and ignores none:
      // a 0 max or an alignment above the default is clamped as wgpu does.
      const want = v === 'adapter' ? adapter.limits[k] : v;
      requiredLimits[k] = k.startsWith('min') ? Math.max(want, adapter.limits[k]) : Math.min(want, adapter.limits[k]);
    }
    return { requiredLimits };
  }
  if (variant === 'adapter-max') {
    const requiredLimits = {};
    for (const k in adapter.limits) requiredLimits[k] = adapter.limits[k];
    return { requiredLimits };
  }
  return {};
}
performance.mark('start');
const options = variant === 'low-power' ? { powerPreference: 'low-power' } : undefined;
const adapterAsked = navigator.gpu.requestAdapter(options);
// 'compile': the app's wasm compiles meanwhile, as index.html has it.
if (variant === 'compile') WebAssembly.compileStreaming(fetch('pkg/stylefilter_bg.wasm')).then(() => performance.mark('wasm-compiled'));
adapterAsked.then(async (adapter) => {
  performance.mark('adapter');
  const device = await adapter.requestDevice(descriptor(adapter));
  performance.mark('device');
  await new Promise((r) => (document.readyState === 'loading' ? addEventListener('DOMContentLoaded', r) : r()));
  const canvas = document.querySelector('canvas');
  const context = canvas.getContext('webgpu');
  context.configure({ device, format: navigator.gpu.getPreferredCanvasFormat(), alphaMode: 'opaque' });
  const encoder = device.createCommandEncoder();
  const pass = encoder.beginRenderPass({ colorAttachments: [{ view: context.getCurrentTexture().createView(), loadOp: 'clear', storeOp: 'store', clearValue: [0.1, 0.1, 0.1, 1] }] });
  pass.end();
  device.queue.submit([encoder.finish()]);
  await device.queue.onSubmittedWorkDone();
  performance.mark('frame');
  document.body.dataset.firstFrameMs = performance.now().toFixed(1);
  document.body.dataset.framesDrawn = '1';
}).catch((e) => { document.body.dataset.error = 'gpu'; document.getElementById('banner').textContent = String(e); });
</script></head><body><div id="banner"></div><canvas id="c" width="640" height="480"></canvas></body></html>`;

// 'dom': the bare page's GPU calls with the app's stylesheet and markup
// (index.html's body; its scripts left out), to see the page's own paint.
const appHtml = readFileSync(join(REPO_ROOT, 'index.html'), 'utf8');
const appBody = appHtml.slice(appHtml.indexOf('<body>') + 6, appHtml.indexOf('</body>'))
;
function pageFor(variant) {
  const html = page(variant);
  // 'text': one heading, no stylesheet: does any text at all cost the paint?
  if (variant === 'text') return html.replace('<body>', '<body><h1>Style Filter</h1>');
  // 'nocss': the markup alone; 'noapp': without the app panel (clip list,
  // form controls); 'onlyapp': the panel alone.
  // 'only-<kind>': the page's stylesheet and one kind of the panel's
  // form controls, to find which one costs.
  const ONLY = {
    'only-select': '<select><option>unified</option><option>paper</option></select>',
    'only-range': '<input type="range" min="0" max="2" step="0.05" value="1">',
    'only-number': '<input type="number" size="6">',
    'only-textbox': '<input size="48">',
    'only-button': '<button>Train</button>',
    'only-table': '<table id="clips"><thead><tr><th>clip</th><th>frames</th></tr></thead><tbody></tbody></table>',
  };
  if (ONLY[variant]) {
    return html.replace('</script></head>', '</script><link rel="stylesheet" href="www/style.css"></head>')
      .replace(/<body>.*<\/body>/s, `<body><div id="banner"></div><canvas id="view"></canvas><div class="controls">${ONLY[variant]}</div></body>`);
  }
  if (!['dom', 'nocss', 'noapp', 'onlyapp'].includes(variant)) return html;
  const panel = /<section id="app".*?<\/section>/s;
  const markup = variant === 'noapp' ? appBody.replace(panel, '')
    : variant === 'onlyapp' ? `<div id="banner"></div><canvas></canvas>${appBody.match(panel)[0]}` : appBody;
  const styled = variant === 'nocss' ? html : html.replace('</script></head>', '</script><link rel="stylesheet" href="www/style.css"></head>');
  return styled.replace(/<body>.*<\/body>/s, `<body>${markup}</body>`);
}
const dir = mkdtempSync(join(tmpdir(), 'gpu-startup-'));
for (const linked of ['pkg', 'www']) symlinkSync(join(REPO_ROOT, linked), join(dir, linked));
for (const v of variants) writeFileSync(join(dir, `${v}.html`), pageFor(v));
const bare = await startServer({ root: dir });
const app = withApp ? await startServer() : null;

const results = new Map();
const record = (key, ms) => results.set(key, [...(results.get(key) ?? []), ms]);
for (let round = 1; round <= rounds; round++) {
  for (const v of [...variants, ...(withApp ? ['app', 'app-nodemo'] : [])]) {
    const browser = await launch('webgpu');
    const tab = await browser.context.newPage();
    // app-nodemo: the app without the demo's clips and training.
    await tab.goto(v.startsWith('app') ? `${app.url}?backend=webgpu${v === 'app-nodemo' ? '&nodemo=1' : ''}` : `${bare.url}${v}.html`);
    const state = await waitForFrames(tab, 1);
    const marks = await tab.evaluate(() => performance.getEntriesByType('mark').map((m) => `${m.name.replace('stylefilter:', '')} ${m.startTime.toFixed(0)}`).join(', '));
    const ms = Number(state.firstFrameMs);
    record(v, ms);
    console.log(`round ${round} ${v}: first frame ${ms.toFixed(0)} ms${state.error ? ` (error: ${state.banner})` : ''} (${marks})`);
    await browser.close();
  }
}
console.log(`medians of ${rounds} rounds, WebGPU first load in a fresh profile (ms from navigation to the first presented frame):`);
for (const [k, xs] of results) console.log(`  ${k}: ${median(xs).toFixed(0)} (${xs.map((x) => x.toFixed(0)).join(', ')})`);
bare.server.close();
app?.server.close();
rmSync(dir, { recursive: true, force: true });
