// What the measurement scripts share: command-line options (`--name value`
// pairs are taken out of `args`, so what remains are the positional
// arguments, e.g. app copies to compare, with a fallback when absent) and
// the median they report.
export function takeOption(args, name, fallback) {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  const value = args[i + 1];
  args.splice(i, 2);
  return value;
}

/** The median of `xs` (the upper one of an even count); NaN when empty. */
export function median(xs) {
  if (!xs.length) return NaN;
  return [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
}
