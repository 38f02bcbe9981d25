// Command-line options for the measurement scripts: `--name value` pairs are
// taken out of `args` (so what remains are the positional arguments, e.g.
// app copies to compare), with a fallback when absent.
export function takeOption(args, name, fallback) {
  const i = args.indexOf(name);
  if (i < 0) return fallback;
  const value = args[i + 1];
  args.splice(i, 2);
  return value;
}
