// Roles guessed over the whole clip list, not file by file. The Worker's
// summary guesses a role from the file name alone (src/filter/roles.rs):
// `dataset-1_kick_normal_001.bvh` says neutral and `..._Rep1.bvh` says
// styled "rep1". Taken alone, a dropped kick then trains as a neutral walk
// and any oddly named file trains a filter of its own (seen in the UX pass:
// a `pymo_..._Rep1.bvh` gave a "rep1" job that could only fail). A filter
// learns from neutral and styled takes of one content, so a name's guess
// holds only while the list has both kinds of that content; otherwise the
// clip is one to filter (test). Roles the user set, or a source gave (the
// demo, the dataset button, a recipe), are never touched.

/** The name's guess: `{content, kind}` (kind 'neutral' | 'styled'), or null. */
function nameGuess(clip) {
  const summary = clip.summary;
  const kind = summary?.role?.role;
  if (!summary?.guess || (kind !== 'neutral' && kind !== 'styled')) return null;
  return { content: summary.guess.content, kind };
}

/**
 * The role each name-guessed clip should have now. `clips` is an iterable
 * of `{roleSource, summary}` (roleSource 'name' marks a role from the file
 * name); returns a Map clip -> role for those clips.
 */
export function rolesFromNames(clips) {
  const list = [...clips];
  const kinds = new Map(); // content -> Set of kinds named in the list
  for (const c of list) {
    const g = nameGuess(c);
    if (!g) continue;
    if (!kinds.has(g.content)) kinds.set(g.content, new Set());
    kinds.get(g.content).add(g.kind);
  }
  const out = new Map();
  for (const c of list) {
    if (c.roleSource !== 'name' || !c.summary) continue;
    const g = nameGuess(c);
    const paired = g && kinds.get(g.content).size === 2;
    out.set(c, paired ? c.summary.role : { role: 'test' });
  }
  return out;
}

export const sameRole = (a, b) => a?.role === b?.role && (a?.attribute ?? null) === (b?.attribute ?? null);
