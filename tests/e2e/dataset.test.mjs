// The dataset loader (www/app/dataset.js) against the real clips served by
// scripts/serve.mjs under /dataset/ (a read-only view of
// ../shared/data/bandai-namco-1/data). Runs in Node's fetch; the bench page
// test exercises the same module inside a browser Worker.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { join } from 'node:path';
import { startServer, DATASET_DIR } from '../../scripts/serve.mjs';
import { skipWithoutShared } from './harness.mjs';
import { loadDataset, BENCH_WALKS, PAPER_CLIP_NAMES, DatasetError } from '../../www/app/dataset.js';

const skip = skipWithoutShared('the dataset loader tests', DATASET_DIR);
let server;
let url;

before(async () => {
  if (skip) return;
  ({ server, url } = await startServer());
});

after(() => server?.close());

test('loadDataset returns every paper clip byte for byte, in order, with progress', { skip }, async () => {
  const seen = [];
  const files = await loadDataset({
    baseUrl: `${url}dataset`, // no trailing slash: the loader adds it
    onProgress: (p) => seen.push(p),
  });
  assert.deepEqual(files.map((f) => f.name), [...PAPER_CLIP_NAMES]);
  assert.equal(seen.length, PAPER_CLIP_NAMES.length);
  assert.deepEqual(seen.map((p) => p.done), PAPER_CLIP_NAMES.map((_, i) => i + 1));
  assert.ok(seen.every((p) => p.total === PAPER_CLIP_NAMES.length && p.byteLength > 0));
  for (const name of [...BENCH_WALKS, PAPER_CLIP_NAMES.at(-1)]) {
    const onDisk = await readFile(join(DATASET_DIR, name));
    const got = files.find((f) => f.name === name);
    assert.ok(Buffer.from(got.bytes).equals(onDisk), `${name} differs from the file on disk`);
  }
});

test('a missing file rejects with its URL and HTTP status', { skip }, async () => {
  const names = [BENCH_WALKS[0], 'dataset-1_walk_nosuchstyle_001.bvh'];
  await assert.rejects(loadDataset({ baseUrl: `${url}dataset/`, names }), (e) => {
    assert.ok(e instanceof DatasetError);
    assert.equal(e.code, 'dataset.http');
    assert.equal(e.status, 404);
    assert.equal(e.url, `${url}dataset/dataset-1_walk_nosuchstyle_001.bvh`);
    assert.match(e.message, /dataset-1_walk_nosuchstyle_001\.bvh failed: HTTP 404/);
    return true;
  });
});

test('an unreachable host rejects as dataset.network naming the URL', async () => {
  // Port 9 on 127.0.0.1 (discard) is closed here: the connection is refused.
  await assert.rejects(loadDataset({ baseUrl: 'http://127.0.0.1:9/data/', names: [BENCH_WALKS[0]] }), (e) => {
    assert.equal(e.code, 'dataset.network');
    assert.equal(e.status, 0);
    assert.match(e.message, /http:\/\/127\.0\.0\.1:9\/data\/dataset-1_walk_normal_001\.bvh/);
    return true;
  });
});

test('names with a path are refused before anything is fetched', async () => {
  let fetched = 0;
  const fetchImpl = () => {
    fetched += 1;
    throw new Error('must not fetch');
  };
  for (const name of ['../secret.bvh', 'a/b.bvh', '..', '']) {
    await assert.rejects(loadDataset({ baseUrl: 'http://127.0.0.1:9/', names: [name], fetchImpl }), { code: 'dataset.name' });
  }
  assert.equal(fetched, 0);
});

test('an aborted signal cancels the load', { skip }, async () => {
  const controller = new AbortController();
  const pending = loadDataset({
    baseUrl: `${url}dataset/`,
    onProgress: () => controller.abort(),
    signal: controller.signal,
    concurrency: 1,
  });
  await assert.rejects(pending, { code: 'dataset.aborted' });
});
