#!/usr/bin/env node
// The recognizer's development table (docs/recognizer.md, "Generality"): each candidate's params
// run by `marionette gesture-eval` over several kinds of data, so a default is kept only where it
// loses on none of them. The kinds, all made from the shared files:
//   digits   android-digits as shared: 5 s windows with rest around the stroke (fusion)
//   raw      the same without fusion: the file's accelerometer and gyroscope
//   window   the same windows with the accelerometer alone (no fusion possible)
//   drift    the same, templates from repetitions 1-5, tests on 21-30 only (fusion)
//   strokes  the digits cut at their strokes by the thresholds (no rest, no padding), raw
//            accelerometer + gyroscope: recordings that are whole gestures
//   accel    the same with the accelerometer alone (a button-delimited accelerometer set)
//   racket   racketsports: other players' whole gestures, unnamed channels (split protocol)
// Usage: bench/recognizer/generality.mjs [--bin build/bin/marionette] [--only digits,drift]
//        [--markdown] NAME[@BIN]='{"params"}' ...   (no candidate: the defaults alone)
// A candidate with @BIN runs that build of marionette (an earlier one, to compare); the sets are
// always made with --bin.
// Each set prints closed-set accuracy, then with the null class: accuracy / unknown rejected.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, writeFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const shared = process.env.MARIONETTE_SHARED_DIR ?? join(root, '..', 'shared');
const gestures = join(shared, 'data', 'gestures');
const args = process.argv.slice(2);
let bin = join(root, 'build', 'bin', 'marionette');
let only = null;
let markdown = false;
const candidates = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--bin') bin = args[++i];
  else if (args[i] === '--only') only = args[++i].split(',');
  else if (args[i] === '--markdown') markdown = true;
  else {
    const eq = args[i].indexOf('=');
    if (eq < 1) throw new Error(`candidate "${args[i]}": expected NAME='{json}'`);
    const [name, other] = args[i].slice(0, eq).split('@');
    candidates.push([name, JSON.parse(args[i].slice(eq + 1)), other]);
  }
}
if (candidates.length === 0) candidates.push(['defaults', {}]);

const work = mkdtempSync(join(tmpdir(), 'marionette-generality-'));
process.on('exit', () => rmSync(work, { recursive: true, force: true }));

function evaluate(options, params, program = bin) {
  const out = execFileSync(program, ['gesture-eval', ...options, '--json', '--params', JSON.stringify(params)], {
    encoding: 'utf8',
    maxBuffer: 1 << 26,
  });
  return JSON.parse(out);
}

// Keeps the rows of a labelled CSV whose line passes `keep(cells, header)`, and the columns named.
function filterCsv(from, to, keep, columns = null) {
  const lines = readFileSync(from, 'utf8').trimEnd().split('\n');
  const header = lines[0].split(',');
  const picked = columns ? header.map((h, i) => (columns(h) ? i : -1)).filter((i) => i >= 0) : header.map((_, i) => i);
  const out = [picked.map((i) => header[i]).join(',')];
  for (const line of lines.slice(1)) {
    const cells = line.split(',');
    if (keep(cells, header)) out.push(picked.map((i) => cells[i]).join(','));
  }
  writeFileSync(to, out.join('\n') + '\n');
}

const digits = join(gestures, 'android-digits', 'android_digits.csv');
const within = ['--protocol', 'within', '--group', 'user', '--train', '5', '--templates', '1'];
// Only the sets asked for are made (the cut strokes need a whole fused evaluation).
const wanted = (...names) => !only || names.some((n) => only.includes(n));
const drift = join(work, 'drift.csv');
if (wanted('drift'))
  filterCsv(digits, drift, (cells, header) => {
    const rep = Number(cells[header.indexOf('repetition')]);
    return rep <= 5 || rep >= 21;
  });
const strokes = join(work, 'strokes.csv');
if (wanted('strokes', 'accel'))
  evaluate(['--csv', digits, ...within, '--fusion', '--closed-set', '--cut', strokes], {
    segmentation: { padding: 0 },
  });
const window = join(work, 'window.csv');
if (wanted('window')) filterCsv(digits, window, () => true, (h) => !/^[gm][xyz]_/.test(h));
const accel = join(work, 'accel.csv');
if (wanted('accel')) filterCsv(strokes, accel, () => true, (h) => !/^[gm][xyz]_/.test(h));

const sets = [
  ['digits', ['--csv', digits, ...within, '--fusion']],
  ['raw', ['--csv', digits, ...within]],
  ['window', ['--csv', window, ...within]],
  ['drift', ['--csv', drift, ...within, '--fusion']],
  ['strokes', ['--csv', strokes, ...within]],
  ['accel', ['--csv', accel, ...within]],
  ['racket', ['--csv', join(gestures, 'racketsports', 'racketsports.csv'), '--protocol', 'split', '--templates', 'all']],
].filter(([name]) => !only || only.includes(name));

const pct = (x) => (100 * x).toFixed(1);
const rows = [];
for (const [name, params, program] of candidates) {
  const cells = [];
  for (const [, options] of sets) {
    const closed = evaluate([...options, '--closed-set'], params, program ?? bin);
    const open = evaluate([...options, '--open-set'], params, program ?? bin);
    cells.push(`${pct(closed.accuracy)} | ${pct(open.accuracy)} / ${pct(open.unknown_rejected)}`);
  }
  rows.push([name, JSON.stringify(params), ...cells]);
  if (!markdown) console.log([name, ...cells].join('  ||  '));
}
if (markdown) {
  console.log(`| candidate | params | ${sets.map(([n]) => `${n} closed | ${n} null: kept / unknown rejected`).join(' | ')} |`);
  console.log(`|---|---|${sets.map(() => '---|---|').join('')}`);
  for (const r of rows) console.log(`| ${r[0]} | \`${r[1]}\` | ${r.slice(2).join(' | ')} |`);
}
