// The training jobs' list: one row per job with its progress bar, text,
// Cancel (while it runs) and Retrain (after); the jobs themselves are the
// page's model (src/app/page_model.rs). Like clips.js for the clip rows.

/** A new job row in `list`; Cancel cancels the row's current run on
 *  `pool`, Retrain calls `onRetrain`. */
export function addJobRow(list, jobId, attribute, { pool, onRetrain }) {
  const li = document.createElement('li');
  li.dataset.jobId = jobId;
  const label = document.createElement('span');
  label.className = 'job-label';
  label.textContent = attribute;
  const bar = document.createElement('progress');
  bar.max = 1;
  bar.value = 0;
  const text = document.createElement('span');
  text.className = 'job-text';
  const cancel = document.createElement('button');
  cancel.className = 'job-cancel';
  cancel.textContent = 'Cancel';
  cancel.addEventListener('click', () => {
    pool.cancel(li.dataset.runId).then((ms) => {
      if (ms !== null) li.dataset.cancelAckMs = ms.toFixed(1);
    }, () => {});
  });
  const retrain = document.createElement('button');
  retrain.className = 'job-retrain';
  retrain.textContent = 'Retrain';
  retrain.addEventListener('click', onRetrain);
  li.append(label, bar, text, cancel, retrain);
  list.append(li);
  return li;
}

/** A `progress` report in the job's row. */
export function showProgress(row, p) {
  row.querySelector('progress').value = p.fractionDone;
  const parts = [p.stage, `iteration ${p.iteration}`];
  if (p.objective !== null && p.objective !== undefined) parts.push(`objective ${p.objective.toPrecision(6)}`);
  if (p.estimatedRemainingSecs !== null && p.estimatedRemainingSecs !== undefined) parts.push(`about ${p.estimatedRemainingSecs.toFixed(1)} s left`);
  row.querySelector('.job-text').textContent = parts.join(' · ');
  row.dataset.fraction = String(p.fractionDone);
  row.dataset.progressCount = String(Number(row.dataset.progressCount ?? 0) + 1);
}
