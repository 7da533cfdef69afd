// The viewer on binary poses (`?encoding=binary`): the page's stream asks for MPOS, receives
// binary pose messages, and drives the avatar from them; each decoded pose equals the JSON
// encoding's pose of the same frame (same seq and t, values within the JSON's 6 significant
// digits). Runs against the daemon that ./run started (the demo, replayed live).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { launch_browser, poll } from './page.mjs';

const base = process.env.MARIONETTE_URL;

let context, page;
const console_errors = [];
const stream = { url: null, binary: 0, text: 0 };

before(async () => {
  ({ context, page } = await launch_browser(`${process.env.MARIONETTE_PROFILE_DIR}-binary`, { width: 960, height: 600 }));
  page.on('console', (m) => { if (m.type() === 'error') console_errors.push(m.text()); });
  page.on('pageerror', (e) => console_errors.push(`uncaught: ${e.message}`));
  page.on('websocket', (ws) => {
    if (!new URL(ws.url()).pathname.endsWith('/ws') || stream.url) return;
    stream.url = ws.url();
    ws.on('framereceived', (f) => { if (typeof f.payload === 'string') stream.text += 1; else stream.binary += 1; });
  });
  await page.goto(`${base}/?quality=low&encoding=binary`);
});

after(async () => {
  if (context) await context.close();
});

test('the page asks for binary poses and counts the frames it decodes', async () => {
  await page.waitForFunction(() => window.marionette && window.marionette.connected, null, { timeout: 15000 });
  await page.waitForFunction(() => window.marionette.frames > 20, null, { timeout: 20000 });
  assert.equal(new URL(stream.url).searchParams.get('encoding'), 'binary');
  // the frames seen by playwright reach this process as events of their own, waited for
  await poll(() => stream.binary, (n) => n > 20, { timeout: 5000 });
  assert.ok(stream.binary > 20, `binary messages: ${stream.binary}`);
  const before_frames = await page.evaluate(() => window.marionette.frames);
  await page.waitForFunction((n) => window.marionette.frames > n + 10, before_frames, { timeout: 20000 });
  const pose = await page.evaluate(() => window.marionette.lastPose);
  const skeleton = await (await fetch(`${base}/api/skeleton`)).json();
  assert.equal(pose.type, 'pose');
  assert.deepEqual(Object.keys(pose.q), skeleton.bones.map((b) => b.name));
  for (const q of Object.values(pose.q)) assert.ok(Math.abs(Math.hypot(...q) - 1) < 1e-5, `|q| = ${Math.hypot(...q)}`);
  assert.deepEqual(console_errors, []);
});

test('a decoded pose equals the JSON pose of the same frame', async () => {
  // A JSON stream of the same pipeline, opened in the page next to its binary one. The binary
  // lastPose is kept as it was every 50 ms and paired with the JSON pose of its seq once that
  // has come: the two sockets' messages reach the page in either order.
  const result = await page.evaluate(async () => {
    const json_poses = new Map();
    const ws = new WebSocket(`ws://${location.host}/ws?topics=pose`);
    ws.onmessage = (ev) => {
      const m = JSON.parse(ev.data);
      if (m.type === 'pose') json_poses.set(m.seq, m);
    };
    await new Promise((resolve, reject) => { ws.onopen = resolve; ws.onerror = reject; });
    const deadline = performance.now() + 20000;
    const waiting = new Map();  // seq -> binary pose with no JSON pose yet
    const pairs = [];
    while (pairs.length < 10 && performance.now() < deadline) {
      await new Promise((r) => setTimeout(r, 50));
      const b = window.marionette.lastPose;
      if (b && !waiting.has(b.seq) && !pairs.some((p) => p.binary.seq === b.seq)) waiting.set(b.seq, structuredClone(b));
      for (const [seq, binary] of waiting) {
        if (!json_poses.has(seq)) continue;
        pairs.push({ binary, json: json_poses.get(seq) });
        waiting.delete(seq);
      }
    }
    ws.close();
    return pairs;
  });
  assert.ok(result.length >= 10, `poses seen on both encodings: ${result.length}`);
  // The JSON has 6 significant digits (half a unit of the 6th digit off at most), MPOS f32.
  const close = (b, j) => Math.abs(b - j) <= 5e-6 * Math.abs(j) + 1e-7;
  for (const { binary, json } of result) {
    assert.equal(binary.t, json.t, `seq ${json.seq}: t`);
    assert.deepEqual(Object.keys(binary.q), Object.keys(json.q));
    for (let k = 0; k < 3; k++)
      assert.ok(close(binary.root[k], json.root[k]), `seq ${json.seq}: root[${k}] ${binary.root[k]} vs ${json.root[k]}`);
    for (const [bone, q] of Object.entries(json.q))
      for (let k = 0; k < 4; k++)
        assert.ok(close(binary.q[bone][k], q[k]), `seq ${json.seq}: ${bone}[${k}] ${binary.q[bone][k]} vs ${q[k]}`);
  }
});
