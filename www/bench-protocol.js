// Message kinds between the bench page (www/bench.js) and its Worker
// (www/bench-worker.js), spelled once; envelopes come from protocol.js.
export const BENCH_MSG = Object.freeze({
  // page -> worker
  run: 'bench.run', // {baseUrl, largest, walks, minSecs, cold: separately timed calls, 0 = warm mode}
  // worker -> page
  stage: 'bench.stage', // {stage, detail}
  result: 'bench.result', // {result: {name, iterations, secs_per_iter, throughput_mb_per_s, error, slowest_secs}}
  done: 'bench.done', // {setupSecs, names}
  error: 'error', // {code, message}
});

// The largest file of the dataset (2.38 MB): the parse and kinematics input.
// `stylefilter bench --data <dataset folder>` picks the same file.
export const BENCH_LARGEST = 'dataset-1_dance-short_normal_001.bvh';
