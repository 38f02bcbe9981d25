// Fetches clips of the Bandai Namco Research motion dataset 1 from a folder
// URL: the public raw-file location on GitHub by default, or any folder that
// serves the same file names (the tests use scripts/serve.mjs's /dataset/).
// Plain ES module with no wasm dependency, so the page or a Worker can use it.
//
// Upstream ships the clips as loose .bvh files (plain git blobs since commit
// 3c23012, "Unzip motion data"; the first commit's data.zip is gone), so each
// file is one GET. The constants here mirror src/app/dataset.rs;
// tests/dataset_names.rs fails if PAPER_CLIP_NAMES and the Rust list differ.

export const DEFAULT_BASE_URL =
  'https://raw.githubusercontent.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset/master/dataset/Bandai-Namco-Research-Motiondataset-1/data/';
/**
 * The dataset folder served beside the page (`dataset/`, as
 * scripts/serve.mjs serves it), or null: one HEAD request, so a page served
 * with its data runs the dataset button and the paper grid offline.
 */
export async function localDatasetUrl(pageUrl = location.href) {
  const url = new URL('dataset/', pageUrl).href;
  try {
    const r = await fetch(`${url}dataset-1_walk_normal_001.bvh`, { method: 'HEAD' });
    return r.ok ? url : null;
  } catch {
    return null;
  }
}

export const SOURCE_URL = 'https://github.com/BandaiNamcoResearchInc/Bandai-Namco-Research-Motiondataset';
export const LICENCE = 'CC BY-NC 4.0';
export const LICENCE_URL = 'https://creativecommons.org/licenses/by-nc/4.0/';
export const ATTRIBUTION =
  'Motion data: Bandai Namco Research Motion Dataset 1, © Bandai Namco Research Inc., licensed CC BY-NC 4.0 ' +
  '(https://creativecommons.org/licenses/by-nc/4.0/); non-commercial use only. ' +
  'Described in Kobayashi et al., "Motion Capture Dataset for Practical Use of AI-based Motion Editing and Stylization", 2023.';

// The files the paper's experiment needs (src/app/dataset.rs paper_clip_names):
// walks (neutral and six styles, two takes each), then nine test contents in
// neutral and the six styles.
// BEGIN paper-clip-names (checked by tests/dataset_names.rs)
export const PAPER_CLIP_NAMES = Object.freeze([
  'dataset-1_walk_normal_001.bvh',
  'dataset-1_walk_normal_002.bvh',
  'dataset-1_walk_masculinity_001.bvh',
  'dataset-1_walk_masculinity_002.bvh',
  'dataset-1_walk_feminine_001.bvh',
  'dataset-1_walk_feminine_002.bvh',
  'dataset-1_walk_old_001.bvh',
  'dataset-1_walk_old_002.bvh',
  'dataset-1_walk_childish_001.bvh',
  'dataset-1_walk_childish_002.bvh',
  'dataset-1_walk_sad_001.bvh',
  'dataset-1_walk_sad_002.bvh',
  'dataset-1_walk_happy_001.bvh',
  'dataset-1_walk_happy_002.bvh',
  'dataset-1_run_normal_001.bvh',
  'dataset-1_run_masculinity_001.bvh',
  'dataset-1_run_feminine_001.bvh',
  'dataset-1_run_old_001.bvh',
  'dataset-1_run_childish_001.bvh',
  'dataset-1_run_sad_001.bvh',
  'dataset-1_run_happy_001.bvh',
  'dataset-1_dash_normal_001.bvh',
  'dataset-1_dash_masculinity_001.bvh',
  'dataset-1_dash_feminine_001.bvh',
  'dataset-1_dash_old_001.bvh',
  'dataset-1_dash_childish_001.bvh',
  'dataset-1_dash_sad_001.bvh',
  'dataset-1_dash_happy_001.bvh',
  'dataset-1_walk-back_normal_001.bvh',
  'dataset-1_walk-back_masculinity_001.bvh',
  'dataset-1_walk-back_feminine_001.bvh',
  'dataset-1_walk-back_old_001.bvh',
  'dataset-1_walk-back_childish_001.bvh',
  'dataset-1_walk-back_sad_001.bvh',
  'dataset-1_walk-back_happy_001.bvh',
  'dataset-1_walk-left_normal_001.bvh',
  'dataset-1_walk-left_masculinity_001.bvh',
  'dataset-1_walk-left_feminine_001.bvh',
  'dataset-1_walk-left_old_001.bvh',
  'dataset-1_walk-left_childish_001.bvh',
  'dataset-1_walk-left_sad_001.bvh',
  'dataset-1_walk-left_happy_001.bvh',
  'dataset-1_walk-right_normal_001.bvh',
  'dataset-1_walk-right_masculinity_001.bvh',
  'dataset-1_walk-right_feminine_001.bvh',
  'dataset-1_walk-right_old_001.bvh',
  'dataset-1_walk-right_childish_001.bvh',
  'dataset-1_walk-right_sad_001.bvh',
  'dataset-1_walk-right_happy_001.bvh',
  'dataset-1_bow_normal_001.bvh',
  'dataset-1_bow_masculinity_001.bvh',
  'dataset-1_bow_feminine_001.bvh',
  'dataset-1_bow_old_001.bvh',
  'dataset-1_bow_childish_001.bvh',
  'dataset-1_bow_sad_001.bvh',
  'dataset-1_bow_happy_001.bvh',
  'dataset-1_bye_normal_001.bvh',
  'dataset-1_bye_masculinity_001.bvh',
  'dataset-1_bye_feminine_001.bvh',
  'dataset-1_bye_old_001.bvh',
  'dataset-1_bye_childish_001.bvh',
  'dataset-1_bye_sad_001.bvh',
  'dataset-1_bye_happy_001.bvh',
  'dataset-1_byebye_normal_001.bvh',
  'dataset-1_byebye_masculinity_001.bvh',
  'dataset-1_byebye_feminine_001.bvh',
  'dataset-1_byebye_old_001.bvh',
  'dataset-1_byebye_childish_001.bvh',
  'dataset-1_byebye_sad_001.bvh',
  'dataset-1_byebye_happy_001.bvh',
  'dataset-1_guide_normal_001.bvh',
  'dataset-1_guide_masculinity_001.bvh',
  'dataset-1_guide_feminine_001.bvh',
  'dataset-1_guide_old_001.bvh',
  'dataset-1_guide_childish_001.bvh',
  'dataset-1_guide_sad_001.bvh',
  'dataset-1_guide_happy_001.bvh',
]);
// END paper-clip-names

// The largest file of the dataset (2.38 MB): the bench's parse and
// kinematics input; `stylefilter bench --data <dataset folder>` picks the same file.
export const BENCH_LARGEST = 'dataset-1_dance-short_normal_001.bvh';

// The four walks the benchmarks train one filter on (src/app/dataset.rs BENCH_WALKS).
export const BENCH_WALKS = Object.freeze([
  'dataset-1_walk_normal_001.bvh',
  'dataset-1_walk_normal_002.bvh',
  'dataset-1_walk_old_001.bvh',
  'dataset-1_walk_old_002.bvh',
]);

// The dataset's largest file is under 10 MB; a folder URL serving something
// far larger is not this dataset, and the parser would refuse it anyway.
export const MAX_FILE_BYTES = 64 * 1024 * 1024;

/** A failed load: `code` is stable (dataset.name, dataset.network,
 * dataset.http, dataset.too_large, dataset.aborted); `url` and `status`
 * (HTTP status, 0 when no response came) say what failed. */
export class DatasetError extends Error {
  constructor(code, message, { url = null, status = 0 } = {}) {
    super(message);
    this.name = 'DatasetError';
    this.code = code;
    this.url = url;
    this.status = status;
  }
}

function folderUrl(baseUrl) {
  const here = globalThis.location?.href;
  const base = here ? new URL(baseUrl, here) : new URL(baseUrl);
  if (!base.pathname.endsWith('/')) base.pathname += '/';
  return base;
}

// Names are bare file names: a slash or '..' would let a name reach outside
// the folder the user chose.
function checkName(name) {
  if (typeof name !== 'string' || name === '' || name.includes('/') || name.includes('\\') || name === '.' || name === '..') {
    throw new DatasetError('dataset.name', `not a plain file name: ${JSON.stringify(name)}`);
  }
}

async function fetchOne(url, signal, fetchImpl) {
  let response;
  try {
    response = await fetchImpl(url, { signal });
  } catch (e) {
    if (signal.aborted) throw new DatasetError('dataset.aborted', `fetching ${url} was cancelled`, { url });
    throw new DatasetError('dataset.network', `fetching ${url} failed: ${e?.message ?? e}`, { url });
  }
  if (!response.ok) {
    throw new DatasetError('dataset.http', `fetching ${url} failed: HTTP ${response.status} ${response.statusText}`.trim(), {
      url,
      status: response.status,
    });
  }
  const declared = Number(response.headers.get('content-length'));
  if (declared > MAX_FILE_BYTES) {
    throw new DatasetError('dataset.too_large', `${url} declares ${declared} bytes, over the ${MAX_FILE_BYTES}-byte cap`, {
      url,
      status: response.status,
    });
  }
  let bytes;
  try {
    bytes = await response.arrayBuffer();
  } catch (e) {
    if (signal.aborted) throw new DatasetError('dataset.aborted', `fetching ${url} was cancelled`, { url });
    throw new DatasetError('dataset.network', `reading ${url} failed: ${e?.message ?? e}`, { url, status: response.status });
  }
  if (bytes.byteLength > MAX_FILE_BYTES) {
    throw new DatasetError('dataset.too_large', `${url} sent ${bytes.byteLength} bytes, over the ${MAX_FILE_BYTES}-byte cap`, {
      url,
      status: response.status,
    });
  }
  return bytes;
}

/**
 * Fetches one file by full URL (a share recipe's clip) with the same
 * checks and DatasetError codes as loadDataset; resolves to an ArrayBuffer.
 */
export async function fetchFile(url, { signal = null, fetchImpl = globalThis.fetch.bind(globalThis) } = {}) {
  const controller = new AbortController();
  signal?.addEventListener('abort', () => controller.abort(), { once: true });
  return fetchOne(url, controller.signal, fetchImpl);
}

/**
 * Fetches `names` (default: PAPER_CLIP_NAMES) from the folder `baseUrl`
 * (default: the public GitHub copy; relative URLs resolve against the page).
 * Resolves to [{name, bytes: ArrayBuffer, url}] in the order of `names`.
 * `onProgress({done, total, name, byteLength})` runs after each file.
 * The first failure rejects with a DatasetError naming the URL and HTTP
 * status and cancels the fetches still running; `signal` cancels too.
 */
export async function loadDataset({
  baseUrl = DEFAULT_BASE_URL,
  names = PAPER_CLIP_NAMES,
  onProgress = () => {},
  signal = null,
  concurrency = 4,
  fetchImpl = globalThis.fetch.bind(globalThis),
} = {}) {
  names.forEach(checkName);
  const folder = folderUrl(baseUrl);
  const controller = new AbortController();
  const cancel = () => controller.abort();
  if (signal) {
    if (signal.aborted) throw new DatasetError('dataset.aborted', 'loading the dataset was cancelled');
    signal.addEventListener('abort', cancel, { once: true });
  }
  const results = new Array(names.length);
  let next = 0;
  let done = 0;
  const worker = async () => {
    while (next < names.length && !controller.signal.aborted) {
      const index = next++;
      const name = names[index];
      const url = new URL(encodeURIComponent(name), folder).href;
      const bytes = await fetchOne(url, controller.signal, fetchImpl);
      results[index] = { name, bytes, url };
      done += 1;
      onProgress({ done, total: names.length, name, byteLength: bytes.byteLength });
    }
  };
  try {
    const lanes = Math.max(1, Math.min(concurrency, names.length));
    await Promise.all(Array.from({ length: lanes }, worker));
  } catch (e) {
    cancel();
    throw e;
  } finally {
    signal?.removeEventListener('abort', cancel);
  }
  if (controller.signal.aborted) throw new DatasetError('dataset.aborted', 'loading the dataset was cancelled');
  return results;
}
