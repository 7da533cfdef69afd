// Rebuilds the demo data in this folder from the android-digits gesture set (see README.md).
//
//   node data/demo/make-demo.mjs csv        writes digits-replay.csv and digits-train.csv
//   node --experimental-websocket data/demo/make-demo.mjs templates http://127.0.0.1:PORT
//        (a daemon replaying digits-train.csv through fusion and recognizer, see README.md) records templates.json from the
//        fused motion stream of digits-train.csv, the way the live recognizer sees it.
//   node --experimental-websocket data/demo/make-demo.mjs evaluate http://127.0.0.1:PORT
//        (daemon replaying digits-replay.csv with templates.json imported) prints what one pass
//        of the replay is recognized as.
// DEMO_DIGITS=digit0,digit1,digit4 (the default) picks the classes.
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const source = process.env.ANDROID_DIGITS ||
  path.join(here, '../../../shared/data/gestures/android-digits/android_digits.csv');

export const classes = (process.env.DEMO_DIGITS || 'digit0,digit1,digit4').split(',');
const train_reps = [1, 2, 3, 4, 5];
const replay_reps = [11, 12, 13];
const gap_s = 0.02;  // between recordings, about one sample period

function read_recordings() {
  const lines = fs.readFileSync(source, 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const col = (name) => header.indexOf(name);
  const recs = new Map();
  for (const line of lines.slice(1)) {
    const f = line.split(',');
    const key = `${f[col('gesture')]}/${f[col('repetition')]}`;
    if (!recs.has(key)) recs.set(key, []);
    recs.get(key).push(f);
  }
  return { recs, col };
}

// Concatenates recordings with continuous time; returns the windows [start, end] of each.
function write_stream(file, order, recs, col) {
  const out = ['# android-digits excerpt (MIT), see README.md; order: ' + order.join(' '),
               't,ax_ms2,ay_ms2,az_ms2,gx_rads,gy_rads,gz_rads,mx_ut,my_ut,mz_ut'];
  const windows = [];
  let offset = 0;
  for (const entry of order) {
    // "key@from": only the rows from that time on (a lead-in of rest)
    const [key, from] = entry.split('@');
    const rows = (recs.get(key) || []).filter((f) => !from || Number(f[col('t')]) >= Number(from));
    if (!rows.length) throw new Error('no recording ' + key);
    const skip = from ? Number(from) : 0;
    const t0 = offset;
    let last = 0;
    for (const f of rows) {
      last = Number(f[col('t')]) - skip;
      const cells = [(offset + last).toFixed(3)];
      for (const c of ['ax_ms2', 'ay_ms2', 'az_ms2', 'gx_rads', 'gy_rads', 'gz_rads', 'mx_ut', 'my_ut', 'mz_ut'])
        cells.push(Number(f[col(c)]).toPrecision(6));
      out.push(cells.join(','));
    }
    offset += last + gap_s;
    windows.push({ recording: from ? 'lead-in' : key, start: t0, end: offset - gap_s });
  }
  fs.writeFileSync(file, out.join('\n') + '\n');
  return windows;
}

function make_csv() {
  const { recs, col } = read_recordings();
  const interleave = (reps) => reps.flatMap((r) => classes.map((c) => `${c}/${r}`));
  const train = write_stream(path.join(here, 'digits-train.csv'), [`${classes[0]}/${train_reps[0]}@3`, ...interleave(train_reps)], recs, col);
  const replay = write_stream(path.join(here, 'digits-replay.csv'), interleave(replay_reps), recs, col);
  fs.writeFileSync(path.join(here, 'windows.json'), JSON.stringify({ train, replay }, null, 1) + '\n');
  console.log(`train ${train.length} recordings, replay ${replay.length} recordings`);
}

async function make_templates(base) {
  const { train } = JSON.parse(fs.readFileSync(path.join(here, 'windows.json'), 'utf8'));
  const end_t = train[train.length - 1].end;
  const samples = [];
  await new Promise((resolve, reject) => {
    const ws = new WebSocket(base.replace(/^http/, 'ws') + '/ws?topics=motion');
    ws.onmessage = (ev) => {
      const m = JSON.parse(ev.data);
      if (m.type !== 'motion') return;
      samples.push({ t: m.t, linear_accel: m.linear_accel, gyro: m.gyro, euler: m.euler, accel: m.accel });
      if (m.t >= end_t - 0.05) { ws.close(); resolve(); }
    };
    ws.onerror = reject;
  });
  console.log(`${samples.length} motion samples`);
  for (const name of classes) {
    const examples = train.filter((w) => w.recording.startsWith(name + '/')).map((w) => ({
      samples: samples.filter((s) => s.t >= w.start && s.t <= w.end),
    }));
    const r = await fetch(base + '/api/templates', {
      method: 'POST', headers: { 'content-type': 'application/json' },
      body: JSON.stringify({ name, examples }),
    });
    console.log(name, r.status, await r.text());
  }
  const exp = await (await fetch(base + '/api/templates?export=1')).json();
  fs.writeFileSync(path.join(here, 'templates.json'), JSON.stringify(exp) + '\n');
}

// Watches one pass of digits-replay.csv (daemon replaying it with the templates loaded) and
// prints each recognized or rejected gesture against the recording it fell in.
async function evaluate(base) {
  const { replay } = JSON.parse(fs.readFileSync(path.join(here, 'windows.json'), 'utf8'));
  const end_t = replay[replay.length - 1].end;
  const rows = [];
  await new Promise((resolve, reject) => {
    const ws = new WebSocket(base.replace(/^http/, 'ws') + '/ws?topics=gesture,pose');
    ws.onmessage = (ev) => {
      const m = JSON.parse(ev.data);
      if (m.type === 'pose' && m.t >= end_t) { ws.close(); resolve(); }
      if (m.type !== 'gesture' || (m.event !== 'recognized' && m.event !== 'rejected')) return;
      const mid = (m.start_t + m.end_t) / 2;
      const w = replay.find((x) => mid >= x.start && mid <= x.end);
      rows.push({ recording: w ? w.recording : '?', event: m.event, name: m.name, start_t: m.start_t, end_t: m.end_t });
    };
    ws.onerror = reject;
  });
  for (const r of rows) console.log(`${r.recording.padEnd(10)} ${r.event.padEnd(10)} ${r.name ?? ''}  [${r.start_t.toFixed(2)}, ${r.end_t.toFixed(2)}]`);
  const right = rows.filter((r) => r.event === 'recognized' && r.recording.startsWith(r.name + '/')).length;
  console.log(`${right} of ${replay.length} recordings recognized as their digit; ${rows.length} events`);
}

if (process.argv[2] === 'csv') make_csv();
else if (process.argv[2] === 'evaluate') await evaluate(process.argv[3]);
else if (process.argv[2] === 'templates') await make_templates(process.argv[3]);
else console.error('usage: make-demo.mjs csv | templates URL | evaluate URL');
