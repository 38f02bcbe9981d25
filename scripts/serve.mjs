// A tiny static server for the app and the e2e suite: serves the repository
// root on 127.0.0.1 with the MIME types ES modules and wasm streaming need.
// Usage: node scripts/serve.mjs [port]   (or import { startServer }).
import { createServer } from 'node:http';
import { readFile } from 'node:fs/promises';
import { extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.json': 'application/json',
  '.wasm': 'application/wasm',
  '.bvh': 'text/plain; charset=utf-8',
  '.png': 'image/png',
  '.svg': 'image/svg+xml',
};

export const REPO_ROOT = resolve(fileURLToPath(new URL('..', import.meta.url)));

// The Bandai Namco dataset beside the repository (never copied into it),
// served read-only under /dataset/ so the app's dataset button and the tests
// can fetch real clips from 127.0.0.1 as they would from the public copy.
export const DATASET_DIR = resolve(REPO_ROOT, '..', 'shared', 'data', 'bandai-namco-1', 'data');
export const DATASET_PREFIX = '/dataset/';

/** Maps a URL path to a file under `root` (or the dataset), or null if outside. */
function resolvePath(root, path) {
  const [base, rest] = path.startsWith(DATASET_PREFIX)
    ? [DATASET_DIR, path.slice(DATASET_PREFIX.length)]
    : [root, path.endsWith('/') ? `${path}index.html` : path];
  const file = normalize(join(base, rest));
  return file === base || file.startsWith(base + sep) ? file : null;
}

/** Starts serving `root`; port 0 picks a free one. Resolves to {server, url}. */
export function startServer({ root = REPO_ROOT, port = 0, host = '127.0.0.1' } = {}) {
  const server = createServer(async (req, res) => {
    try {
      const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      const file = resolvePath(root, path);
      if (file === null) {
        res.writeHead(403).end('forbidden');
        return;
      }
      const data = await readFile(file);
      res.writeHead(200, {
        // The public dataset host allows any origin; so does this stand-in.
        'access-control-allow-origin': '*',
        'content-type': MIME[extname(file)] ?? 'application/octet-stream',
        'cache-control': 'no-store',
      });
      res.end(data);
    } catch {
      res.writeHead(404, { 'content-type': 'text/plain' }).end('not found');
    }
  });
  return new Promise((ok, fail) => {
    server.once('error', fail);
    server.listen(port, host, () => {
      const { port: bound } = server.address();
      ok({ server, url: `http://${host}:${bound}/` });
    });
  });
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const port = Number(process.argv[2] ?? process.env.PORT ?? 8080);
  const { url } = await startServer({ port });
  console.log(`serving ${REPO_ROOT} on ${url}`);
}
