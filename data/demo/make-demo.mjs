// Rebuilds the demo data in this folder from the android-digits gesture set and one BROAD trial
// (see README.md).
//
//   node data/demo/make-demo.mjs csv
//        writes digits-train.csv, story.csv (what config/default.json plays) and digits-replay.csv
//        (the interleaved replay the recognizer's chain tests feed), and windows.json.
//   node --experimental-websocket data/demo/make-demo.mjs templates [MARIONETTE]
//        runs the daemon (default build/bin/marionette) replaying digits-train.csv through fusion
//        and recognizer, and records templates.json from its fused motion stream, the way the
//        live recognizer sees it.
//   node --experimental-websocket data/demo/make-demo.mjs evaluate [MARIONETTE]
//        runs the demo's chain on one pass of story.csv and prints what each part became.
// DEMO_DIGITS=digit0,digit1,digit4 (the default) picks the classes; DEMO_STORY the story's parts.
import { spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.join(here, '../..');
const source = process.env.ANDROID_DIGITS ||
  path.join(root, '../shared/data/gestures/android-digits/android_digits.csv');
const broad_source = process.env.BROAD ||
  path.join(root, '../shared/data/broad/02_undisturbed_slow_rotation_B.csv');

export const classes = (process.env.DEMO_DIGITS || 'digit0,digit1,digit4').split(',');
const train_reps = [1, 2, 3, 4, 5];
const replay_reps = [11, 12, 13];
const gap_s = 0.02;  // between recordings, about one sample period

// The demo's story, in the order it plays (README.md, "The story"): a digit 1 (from 0.35 s, after
// the hand settled from what came before the recording; fused from a standing start, that motion
// was a 0.3 s segment that is no gesture, the first verdict a newcomer would see) recognized and
// punched, a digit 4 recognized early and kicked, a digit 8 (no template) rejected, and a board
// turned by hand for 15 s (BROAD trial 2) that the left arm follows. A full pose reset (button
// bit 2) in the rest before each device's motion makes the hand as it is there the puppet's rest.
export const story = (process.env.DEMO_STORY || 'digit1/16@0.35,digit4/10,digit8/12,broad:02@36-50').split(',');
const story_resets = new Map([[story[0], 0.2], [story[story.length - 1], 2.5]]);  // part: s into it
const broad_every = 5;  // 285.7 Hz / 5 = 57 Hz, about the phone's rate
const sample_header = 't,ax_ms2,ay_ms2,az_ms2,gx_rads,gy_rads,gz_rads,mx_ut,my_ut,mz_ut';

function read_recordings() {
  const lines = fs.readFileSync(source, 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const col = (name) => header.indexOf(name);
  const recs = new Map();
  for (const line of lines.slice(1)) {
    const f = line.split(',');
    const key = `${f[col('gesture')]}/${f[col('repetition')]}`;
    if (!recs.has(key)) recs.set(key, []);
    recs.get(key).push({
      t: Number(f[col('t')]),
      cells: ['ax_ms2', 'ay_ms2', 'az_ms2', 'gx_rads', 'gy_rads', 'gz_rads', 'mx_ut', 'my_ut', 'mz_ut'].map((c) => Number(f[col(c)]).toPrecision(6)),
    });
  }
  return recs;
}

// The BROAD trial's rows, every broad_every'th, in the sample columns' order.
function read_broad() {
  const lines = fs.readFileSync(broad_source, 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const col = (name) => header.indexOf(name);
  return lines.slice(1).filter((_, i) => i % broad_every === 0).map((line) => {
    const f = line.split(',');
    return { t: Number(f[col('t')]), cells: ['acc_x', 'acc_y', 'acc_z', 'gyr_x', 'gyr_y', 'gyr_z', 'mag_x', 'mag_y', 'mag_z'].map((c) => Number(f[col(c)]).toPrecision(6)) };
  });
}

// The rows of one part, times from 0: "digitN/R" a whole recording, "digitN/R@A" its rows from A s
// on, "digitN/R@A-B" from A to B s, "broad:02@A-B" the BROAD trial's.
function part_rows(entry, recs) {
  const [key, range] = entry.split('@');
  const [from, to = Infinity] = range ? range.split('-').map(Number) : [0];
  const all = key.startsWith('broad:') ? read_broad() : recs.get(key);
  const rows = (all || []).filter((r) => r.t >= from && r.t < to);
  if (!rows.length) throw new Error('no recording ' + entry);
  return { from, rows: rows.map((r) => ({ ...r, t: r.t - from })) };
}

// Writes parts one after the other with continuous time; returns the windows [start, end] of each.
// `split`: each part gets its own header line, so the replay starts a new stream there and fusion
// starts afresh (docs/protocol.md): each recording is fused as when it was recorded, instead of
// gliding from one recording's last orientation to the next one's first as if the hand had moved.
// `buttons(entry, t)`: a buttons column, its value for a row t s into its part. `lead_in`: a part
// that starts later than its recording is a lead-in of rest (the train file's), not that recording.
function write_stream(file, order, recs, { note, split = 'none', buttons = null, lead_in = true }) {
  const device = (entry) => (entry.startsWith('broad:') ? 'board' : 'phone');
  const header = sample_header + (buttons ? ',buttons' : '');
  const out = [`# ${note}; order: ${order.join(' ')}`];
  const windows = [];
  let offset = 0;
  for (const [i, entry] of order.entries()) {
    if (i === 0 || split === 'each' || (split === 'device' && device(entry) !== device(order[i - 1]))) out.push(header);
    const { from, rows } = part_rows(entry, recs);
    const t0 = offset;
    let last = 0;
    for (const r of rows) {
      last = r.t;
      const cells = [(offset + last).toFixed(3), ...r.cells];
      if (buttons) cells.push(String(buttons(entry, r.t)));
      out.push(cells.join(','));
    }
    offset += last + gap_s;
    const recording = entry.startsWith('broad:') ? 'puppetry' : from && lead_in ? 'lead-in' : entry.split('@')[0];
    windows.push({ recording, start: t0, end: offset - gap_s });
  }
  fs.writeFileSync(file, out.join('\n') + '\n');
  return windows;
}

function make_csv() {
  const recs = read_recordings();
  const interleave = (reps) => reps.flatMap((r) => classes.map((c) => `${c}/${r}`));
  const digits = 'android-digits excerpt (MIT), see README.md';
  const train = write_stream(path.join(here, 'digits-train.csv'), [`${classes[0]}/${train_reps[0]}@3`, ...interleave(train_reps)], recs,
    { note: digits });
  const replay = write_stream(path.join(here, 'digits-replay.csv'), interleave(replay_reps), recs, { note: digits });
  // A full reset is button bit 2, held for one sample.
  const pressed = new Set();
  const press = (entry, t) => {
    if (!story_resets.has(entry) || t < story_resets.get(entry) || pressed.has(entry)) return 0;
    pressed.add(entry);
    return 4;
  };
  const story_windows = write_stream(path.join(here, 'story.csv'), story, recs,
    { note: 'android-digits (MIT) and BROAD trial 2 (CC BY 4.0) excerpts, see README.md', split: 'device', buttons: press, lead_in: false });
  fs.writeFileSync(path.join(here, 'windows.json'), JSON.stringify({ train, replay, story: story_windows }, null, 1) + '\n');
  console.log(`train ${train.length} recordings, replay ${replay.length} recordings, story ${story_windows.length} parts`);
}

// Runs the daemon on a config of `stages` (a fresh data dir, a free port) and resolves with
// {url, stop} once it serves.
async function run_daemon(binary, stages) {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'marionette-demo-'));
  const config = path.join(dir, 'config.json');
  fs.writeFileSync(config, JSON.stringify({ server: { bind: '127.0.0.1', port: 0 }, pipeline: stages }));
  const child = spawn(binary, ['serve', '--config', config, '--data-dir', path.join(dir, 'data'),
    '--plugin-dir', path.join(path.dirname(binary), '../plugins')], { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  const url = await new Promise((resolve, reject) => {
    const look = (chunk) => {
      log += chunk;
      const m = log.match(/serving (http:\/\/[0-9.]+:[0-9]+)\//);
      if (m) resolve(m[1]);
    };
    child.stdout.on('data', look);
    child.stderr.on('data', look);
    child.on('exit', (code) => reject(new Error(`daemon exited with ${code}:\n${log}`)));
  });
  const exited = new Promise((resolve) => child.once('exit', resolve));
  return { url, stop: async () => { child.kill('SIGTERM'); await exited; fs.rmSync(dir, { recursive: true, force: true }); } };
}

const replay_stage = (file) => ({ id: 'sensor', stage: 'sensor.replay', params: { file: path.join(here, file), loop: false, rate: Number(process.env.DEMO_RATE) || 'realtime' } });
const fusion_stage = { id: 'fusion', stage: 'fusion.complementary', params: {} };

// Collects messages of `topics` from /ws until done(message) says so.
function collect(url, topics, done) {
  return new Promise((resolve, reject) => {
    const got = [];
    const ws = new WebSocket(url.replace(/^http/, 'ws') + '/ws?topics=' + topics);
    ws.onmessage = (ev) => {
      const m = JSON.parse(ev.data);
      got.push(m);
      if (done(m)) { ws.close(); resolve(got); }
    };
    ws.onerror = reject;
  });
}

// The train file starts with 2 s of rest, so the stream is caught from its start although the
// replay begins with the daemon.
async function make_templates(binary) {
  const { train } = JSON.parse(fs.readFileSync(path.join(here, 'windows.json'), 'utf8'));
  const end_t = train[train.length - 1].end;
  const daemon = await run_daemon(binary, [replay_stage('digits-train.csv'), fusion_stage,
    { id: 'recognizer', stage: 'recognizer.dtw', params: {} }]);
  try {
    const samples = (await collect(daemon.url, 'motion', (m) => m.type === 'motion' && m.t >= end_t - 0.05))
      .filter((m) => m.type === 'motion')
      .map((m) => ({ t: m.t, linear_accel: m.linear_accel, gyro: m.gyro, euler: m.euler, accel: m.accel }));
    if (samples[0].t > train[0].end) throw new Error(`the stream was caught late (from ${samples[0].t} s)`);
    console.log(`${samples.length} motion samples`);
    for (const name of classes) {
      const examples = train.filter((w) => w.recording.startsWith(name + '/')).map((w) => ({
        samples: samples.filter((s) => s.t >= w.start && s.t <= w.end),
      }));
      const r = await fetch(daemon.url + '/api/templates', {
        method: 'POST', headers: { 'content-type': 'application/json' },
        body: JSON.stringify({ name, examples }),
      });
      console.log(name, r.status, await r.text());
    }
    const exp = await (await fetch(daemon.url + '/api/templates?export=1')).json();
    fs.writeFileSync(path.join(here, 'templates.json'), JSON.stringify(exp) + '\n');
  } finally {
    await daemon.stop();
  }
}

// One pass of story.csv through the demo's own chain: each part and what it became.
async function evaluate(binary) {
  const { story: parts } = JSON.parse(fs.readFileSync(path.join(here, 'windows.json'), 'utf8'));
  const end_t = parts[parts.length - 1].end;
  // The demo's own stages (config/default.json), its paths made absolute, played once.
  const config_dir = path.join(root, 'config');
  const stages = JSON.parse(fs.readFileSync(path.join(config_dir, 'default.json'), 'utf8')).pipeline.map((st) => {
    const params = { ...st.params };
    for (const key of ['file', 'initial_templates', 'clips_dir', 'initial_mappings'])
      if (params[key]) params[key] = path.resolve(config_dir, params[key]);
    if (st.stage === 'sensor.replay') Object.assign(params, replay_stage('story.csv').params);
    return { ...st, params };
  });
  const daemon = await run_daemon(binary, stages);
  try {
    const got = await collect(daemon.url, 'gesture,pose', (m) => m.type === 'pose' && m.t >= end_t);
    const part_of = (t) => (parts.find((x) => t >= x.start && t <= x.end) || { recording: '?' }).recording;
    let partials = [];
    for (const m of got.filter((x) => x.type === 'gesture')) {
      if (m.event === 'partial') partials.push(m);
      if (m.event !== 'recognized' && m.event !== 'rejected') continue;
      const early = partials.find((p) => p.name === m.name && m.name && p.distance <= p.threshold);
      const c = (m.candidates || [])[0];
      const f = m.features || {};
      console.log(`${part_of((m.start_t + m.end_t) / 2).padEnd(10)} ${m.event.padEnd(10)} ${(m.name ?? '').padEnd(7)}` +
        ` [${m.start_t.toFixed(2)}, ${m.end_t.toFixed(2)}]` +
        (c ? `  nearest ${c.name} ${c.distance.toFixed(2)} / ${c.threshold.toFixed(2)}` : '  no template near') +
        (m.event === 'recognized' ? `  speed ${f.speed.toFixed(2)} amplitude ${f.amplitude.toFixed(2)}` : '') +
        (early ? `  early: ${(m.end_t - early.t).toFixed(2)} s before its end` : ''));
      partials = [];
    }
    // The puppet: how far the puppetry mapping's bone turns during the board's part.
    const puppet = JSON.parse(fs.readFileSync(path.join(here, 'mappings.json'), 'utf8')).mappings.find((m) => m.mode === 'puppetry');
    const part = parts.find((x) => x.recording === 'puppetry');
    if (puppet && part) {
      const bone = 'leftUpperArm';
      const poses = got.filter((m) => m.type === 'pose' && m.t >= part.start && m.t <= part.end && m.q && m.q[bone]);
      const angle = (a, b) => 2 * Math.acos(Math.min(1, Math.abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]))) * 180 / Math.PI;
      const rest = poses.find((m) => m.t >= part.start + story_resets.get(story[story.length - 1]) + 0.5);  // reset blended in
      const widest = Math.max(...poses.map((m) => angle(m.q[bone], rest.q[bone])));
      console.log(`puppetry   ${puppet.id} turns ${bone} up to ${widest.toFixed(0)} degrees from its rest after the reset`);
    }
  } finally {
    await daemon.stop();
  }
}

const binary = process.argv[3] || path.join(root, 'build/bin/marionette');
if (process.argv[2] === 'csv') make_csv();
else if (process.argv[2] === 'evaluate') await evaluate(binary);
else if (process.argv[2] === 'templates') await make_templates(binary);
else console.error('usage: make-demo.mjs csv | templates [MARIONETTE] | evaluate [MARIONETTE]');
