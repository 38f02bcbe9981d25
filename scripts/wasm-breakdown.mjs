#!/usr/bin/env node
// Where the wasm's bytes go: code size per function, grouped by crate (or a
// deeper module path), from the name section that rustc/wasm-ld leave in the
// cargo output (scripts/build-web.sh strips it only after wasm-bindgen).
// Each group also gets the gzip -9 size of its bodies compressed alone: not
// additive (gzip shares context across groups), but the relative weights are
// what a size cut aims at.
//
//   node scripts/wasm-breakdown.mjs [file.wasm] [--depth N] [--top N] [--grep TEXT]
//
// Default file: $CARGO_TARGET_DIR (or target)/web/wasm32-unknown-unknown/release/stylefilter.wasm
// (where scripts/build-web.sh builds it).
// --depth 2 groups `naga::front::wgsl::…` as `naga::front`; --grep lists the
// biggest functions whose name contains TEXT; --top sets how many rows print.
import { readFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { takeOption } from './args.mjs';

const args = process.argv.slice(2);
const option = (name, fallback) => takeOption(args, name, fallback);
const depth = Number(option('--depth', '1'));
const top = Number(option('--top', '40'));
const grep = option('--grep', null);
const file = args[0] ??
  `${process.env.CARGO_TARGET_DIR ?? 'target'}/web/wasm32-unknown-unknown/release/stylefilter.wasm`;
const bytes = readFileSync(file);

let pos = 0;
function leb() {
  let result = 0;
  let shift = 0;
  for (;;) {
    const b = bytes[pos++];
    result += (b & 0x7f) * 2 ** shift;
    shift += 7;
    if (b < 0x80) return result;
  }
}
function name() {
  const len = leb();
  const text = bytes.toString('utf8', pos, pos + len);
  pos += len;
  return text;
}

if (bytes.readUInt32LE(0) !== 0x6d736100) throw new Error(`${file}: not a wasm module`);
pos = 8;
let importedFunctions = 0;
const bodies = []; // [start, end) of each defined function's body
const names = new Map(); // function index -> name
const sectionSizes = new Map();
while (pos < bytes.length) {
  const id = bytes[pos++];
  const size = leb();
  const start = pos;
  const end = pos + size;
  let label = `section ${id}`;
  if (id === 0) {
    const custom = name();
    label = `custom ${custom}`;
    if (custom === 'name') {
      while (pos < end) {
        const sub = bytes[pos++];
        const subSize = leb();
        const subEnd = pos + subSize;
        if (sub === 1) {
          const count = leb();
          for (let i = 0; i < count; i++) {
            const index = leb();
            names.set(index, name());
          }
        }
        pos = subEnd;
      }
    }
  } else if (id === 2) {
    const count = leb();
    for (let i = 0; i < count; i++) {
      name();
      name();
      const kind = bytes[pos++];
      if (kind === 0) {
        leb();
        importedFunctions++;
      } else if (kind === 1) {
        pos++;
        const flags = leb();
        leb();
        if (flags & 1) leb();
      } else if (kind === 2) {
        const flags = leb();
        leb();
        if (flags & 1) leb();
      } else if (kind === 3) {
        pos += 2;
      } else {
        throw new Error(`import kind ${kind} not handled`);
      }
    }
  } else if (id === 10) {
    const count = leb();
    for (let i = 0; i < count; i++) {
      const bodySize = leb();
      bodies.push([pos, pos + bodySize]);
      pos += bodySize;
    }
  }
  sectionSizes.set(label, (sectionSizes.get(label) ?? 0) + size);
  pos = end;
}
if (names.size === 0) console.log(`note: ${file} has no function names (built with --remove-name-section?)`);

const RUNTIME_CRATES = new Set(['core', 'alloc', 'std', 'compiler_builtins', 'dlmalloc']);

/** `<len><ident>` at `i` of a v0-mangled symbol (after an optional
 * `s<base62>_` disambiguator), as [ident, end index], or null. */
function identAt(symbol, i) {
  const m = /^(?:s[0-9A-Za-z]*_)?(\d+)_?/.exec(symbol.slice(i));
  if (!m) return null;
  const start = i + m[0].length;
  return [symbol.slice(start, start + Number(m[1])), start + Number(m[1])];
}

/**
 * The crate (or module path `depth` segments deep) a symbol belongs to.
 * rustc's v0 mangling (`_R…`) names each crate root `C<dis><len><name>`:
 * the first crate that is not the runtime's wins, so
 * `<naga::Foo as core::fmt::Debug>::fmt` and `core::ptr::drop_in_place::<naga::Foo>`
 * both count as naga's. The segments after a crate root are its module path.
 */
function group(symbol) {
  if (symbol.startsWith('_ZN')) return legacyGroup(symbol);
  if (!symbol.startsWith('_R')) return symbol.split('::')[0] || '(unnamed)';
  const paths = [];
  for (const m of symbol.matchAll(/C(?=(?:s[0-9A-Za-z]*_)?\d)/g)) {
    const crate = identAt(symbol, m.index + 1);
    if (!crate || !/^[A-Za-z_][A-Za-z0-9_]*$/.test(crate[0])) continue;
    const path = [crate[0]];
    let end = crate[1];
    while (path.length < depth) {
      const next = identAt(symbol, end);
      if (!next || next[0].length === 0) break;
      path.push(next[0]);
      end = next[1];
    }
    paths.push(path.join('::'));
  }
  if (paths.length === 0) return '(unnamed)';
  return paths.find((p) => !RUNTIME_CRATES.has(p.split('::')[0])) ?? paths[0];
}

/** Legacy mangling (`_ZN<len><ident>…17h<hash>E`, what some crates still
 * get): demangled to text, then the first path root not the runtime's. */
function legacyGroup(symbol) {
  const parts = [];
  let i = 3;
  for (;;) {
    const m = /^(\d+)/.exec(symbol.slice(i));
    if (!m) break;
    const start = i + m[1].length;
    parts.push(symbol.slice(start, start + Number(m[1])));
    i = start + Number(m[1]);
  }
  if (parts.length > 1 && /^h[0-9a-f]{16}$/.test(parts[parts.length - 1])) parts.pop();
  const escapes = { LT: '<', GT: '>', RF: '&', BP: '*', SP: '@', C: ',', u20: ' ', u27: "'", u5b: '[', u5d: ']', u7b: '{', u7d: '}', u7e: '~' };
  const text = parts.join('::').replace(/\$([A-Za-z0-9]+)\$/g, (all, e) => escapes[e] ?? all).replace(/\.\./g, '::');
  const roots = [...text.matchAll(/(?:^|[^A-Za-z0-9_:])([a-z_][a-z0-9_]*)((?:::[A-Za-z_][A-Za-z0-9_]*)*)/g)]
    .filter((m) => m[2].length > 0)
    .map((m) => [m[1], ...m[2].split('::').filter((x) => x.length > 0)]);
  const chosen = roots.find((r) => !RUNTIME_CRATES.has(r[0])) ?? roots[0];
  return chosen ? chosen.slice(0, Math.max(1, depth)).join('::') : '(unnamed)';
}

const groups = new Map();
const functions = [];
bodies.forEach(([start, end], i) => {
  const symbol = names.get(importedFunctions + i) ?? `(function ${importedFunctions + i})`;
  const key = group(symbol);
  const entry = groups.get(key) ?? { bytes: 0, count: 0, chunks: [] };
  entry.bytes += end - start;
  entry.count++;
  entry.chunks.push(bytes.subarray(start, end));
  groups.set(key, entry);
  functions.push({ symbol, size: end - start });
});

const codeBytes = functions.reduce((sum, f) => sum + f.size, 0);
console.log(`${file}: ${bytes.length} bytes raw, ${gzipSync(bytes, { level: 9 }).length} bytes gzip -9; ` +
  `${functions.length} functions, ${codeBytes} bytes of code`);
console.log('sections:', [...sectionSizes].map(([k, v]) => `${k} ${v}`).join(', '));
if (grep) {
  const hits = functions.filter((f) => f.symbol.includes(grep)).sort((a, b) => b.size - a.size);
  const total = hits.reduce((sum, f) => sum + f.size, 0);
  console.log(`${hits.length} functions matching "${grep}", ${total} bytes:`);
  for (const f of hits.slice(0, top)) console.log(`${String(f.size).padStart(8)}  ${f.symbol}`);
} else {
  const rows = [...groups].map(([key, g]) => ({ key, ...g, gzip: gzipSync(Buffer.concat(g.chunks), { level: 9 }).length }))
    .sort((a, b) => b.bytes - a.bytes);
  console.log(`${'code B'.padStart(9)} ${'share'.padStart(6)} ${'gzip B'.padStart(8)} ${'fns'.padStart(6)}  group`);
  for (const r of rows.slice(0, top)) {
    console.log(`${String(r.bytes).padStart(9)} ${(100 * r.bytes / codeBytes).toFixed(1).padStart(5)}% ` +
      `${String(r.gzip).padStart(8)} ${String(r.count).padStart(6)}  ${r.key}`);
  }
}
