// The "Reproduce the paper" message kinds. They ride the Worker envelope of
// ../protocol.js ({v, id, type, ...}, same version check) but are spelled
// here, beside their only two users (paper.js, paper-worker.js), so the
// core protocol list (www/protocol.js, src/app/protocol.rs) stays the app's.
// Frames travel as transferred Float32Arrays, exports as transferred bytes.
export const PAPER_MSG = Object.freeze({
  // main -> worker
  paperStart: 'paperStart', // {rows: [0..6), baseUrl}
  paperCancel: 'paperCancel',
  paperExport: 'paperExport', // {what: 'bvh'|'filter', attribute, content?}
  // worker -> main
  paperFile: 'paperFile', // {name, ok, code, error}
  paperProgress: 'paperProgress', // {progress: paper::PaperProgress}
  paperCell: 'paperCell', // {cell} (see PaperSession.takeCells)
  paperDone: 'paperDone', // {rows, fetchSecs, computeSecs}
  paperCancelled: 'paperCancelled',
  paperExported: 'paperExported', // {what, bytes: Uint8Array}
});
