// What the build writes beside the wasm (scripts/build-web.sh runs this
// after wasm-bindgen), so that no list is kept by hand:
//  - pkg/protocol.js: every Worker message kind and the protocol version,
//    read from the wasm itself (web::worker_protocol, i.e. the one table in
//    src/app/protocol.rs). The page imports it before its own wasm is
//    ready (its first requests go out while the wasm compiles).
//  - index.html's <link rel="modulepreload"> list: the static import graph
//    of www/main.js, in the order a depth-first walk meets each module.
// `--check` writes nothing and exits 1 when index.html's list differs from
// the graph; `--html-only` writes index.html alone (no wasm needed).
import { readFileSync, writeFileSync } from 'node:fs';
import { join, resolve, dirname, relative } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const check = process.argv.includes('--check');

/** Files `entry` imports statically (import/export ... from), depth first. */
function importGraph(entry) {
  const seen = [];
  const visit = (file) => {
    const text = readFileSync(file, 'utf8');
    for (const m of text.matchAll(/^\s*(?:import|export)\s[^;]*?from\s+'([^']+)'/gms)) {
      const dep = resolve(dirname(file), m[1]);
      if (!seen.includes(dep)) {
        seen.push(dep);
        if (!dep.includes(`${join(root, 'pkg')}/`)) visit(dep);
      }
    }
  };
  visit(entry);
  return seen.map((f) => relative(root, f));
}

const BEGIN = '  <!-- BEGIN modulepreload: written by scripts/web-gen.mjs -->\n';
const END = '  <!-- END modulepreload -->\n';
const indexPath = join(root, 'index.html');
const index = readFileSync(indexPath, 'utf8');
const start = index.indexOf(BEGIN);
const end = index.indexOf(END);
if (start < 0 || end < start) throw new Error('index.html has no modulepreload markers');
const links = importGraph(join(root, 'www/main.js')).map((f) => `  <link rel="modulepreload" href="${f}">\n`).join('');
const written = index.slice(0, start + BEGIN.length) + links + index.slice(end);
if (check) {
  if (written !== index) {
    console.error('web-gen: index.html\'s modulepreload list differs from www/main.js\'s import graph; run node scripts/web-gen.mjs');
    process.exit(1);
  }
  process.exit(0);
}
if (written !== index) writeFileSync(indexPath, written);
if (process.argv.includes("--html-only")) process.exit(0);

const wasm = await import(join(root, 'pkg/stylefilter.js'));
await wasm.default({ module_or_path: readFileSync(join(root, 'pkg/stylefilter_bg.wasm')) });
const { version, kinds } = wasm.workerProtocol();
writeFileSync(join(root, 'pkg/protocol.js'), `// Written by scripts/web-gen.mjs from the wasm (src/app/protocol.rs Kind).
export const PROTOCOL_VERSION = ${version};
export const MSG = Object.freeze(${JSON.stringify(kinds, null, 2)});
`);
console.log(`web-gen: pkg/protocol.js (${Object.keys(kinds).length} kinds, v${version}); index.html preloads ${links.split('\n').length - 1} modules`);
