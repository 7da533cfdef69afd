// The avatar the page shows, against the real daemon playing the demo (see ./run): the user's own
// VRM model driven by the live poses, and clips of the motion database previewed on the avatar.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { make_test_vrm } from './test_vrm.mjs';
import { open_viewer, poll, scene_pixels, wait_streaming } from './page.mjs';

const base = process.env.MARIONETTE_URL;
const rest = async (p) => {
  const r = await fetch(base + p);
  assert.ok(r.ok, `${p}: ${r.status}`);
  return (r.headers.get('content-type') || '').includes('json') ? r.json() : r.text();
};
const angle_deg = (a, b) => {
  const norm = (q) => Math.hypot(q[0], q[1], q[2], q[3]);
  const dot = Math.abs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]) / (norm(a) * norm(b));
  return (2 * Math.acos(Math.min(1, dot)) * 180) / Math.PI;
};

let viewer, page, work;

before(async () => {
  work = fs.mkdtempSync(path.join(os.tmpdir(), 'marionette-avatar-'));
  viewer = await open_viewer(base);
  page = viewer.page;
  await wait_streaming(page);
});

after(async () => {
  if (viewer) await viewer.close();
  if (work) fs.rmSync(work, { recursive: true, force: true });
});

// Share of the view's pixels in the test model's green (nothing else in the scene is green).
async function green_share() {
  const { data: d } = await scene_pixels(page);
  let green = 0;
  for (let i = 0; i < d.length; i += 4) if (d[i + 1] > d[i] + 40 && d[i + 1] > d[i + 2] + 40) green += 1;
  return green / (d.length / 4);
}

test('a VRM model loaded from a file is driven by the live poses', async () => {
  const skeleton = await rest('/api/skeleton');
  const file = path.join(work, 'robot.vrm');
  fs.writeFileSync(file, make_test_vrm(skeleton.bones));
  assert.ok((await green_share()) < 0.001, 'no green before the model is loaded');

  await page.setInputFiles('#vrm-file', file);
  await page.waitForFunction(() => window.marionette.avatar === 'vrm:robot.vrm', null, { timeout: 15000 });
  const bones = skeleton.bones.map((b) => b.name);
  assert.equal(await page.evaluate(() => window.marionette.vrm_bones), bones.length);
  assert.match(await page.locator('#vrm-state').textContent(), new RegExp(`robot.vrm: ${bones.length} of ${bones.length} bones`));
  // the view shows the model from the next animation frame on, which a loaded machine delays
  const drawn = await poll(green_share, (g) => g > 0.005, { timeout: 5000 });
  assert.ok(drawn > 0.005, `the model is drawn (green ${drawn})`);

  // Between two animation frames every bone of the model holds the rotation the built-in avatar
  // was given from the same pose; and the demo's motion turns some bone away from rest.
  let moved = 0;
  const deadline = Date.now() + 45000;  // the demo's loop has a mapped gesture every 10 to 15 s
  while (Date.now() < deadline && moved < 5) {
    const r = await page.evaluate((names) => names.map((n) => [window.marionette.bone_rotation(n), window.marionette.bone_rotation(n, 'vrm')]), bones);
    for (const [i, [builtin, vrm]] of r.entries()) {
      assert.ok(vrm, `the model has no ${bones[i]}`);
      assert.ok(angle_deg(builtin, vrm) < 0.01, `${bones[i]}: model ${vrm} vs pose ${builtin}`);
      moved = Math.max(moved, angle_deg(vrm, [0, 0, 0, 1]));
    }
    await page.waitForTimeout(200);
  }
  assert.ok(moved >= 5, `no bone of the model turned more than ${moved.toFixed(1)} degrees`);

  await page.click('#vrm-reset');
  assert.equal(await page.evaluate(() => window.marionette.avatar), 'built-in');
  const gone = await poll(green_share, (g) => g < 0.001, { timeout: 5000 });
  assert.ok(gone < 0.001, `the model is gone (green ${gone})`);
});

test('a file that is not a VRM is refused with a message and the avatar stays', async () => {
  await page.setInputFiles('#vrm-file', { name: 'notes.vrm', mimeType: 'model/gltf-binary', buffer: Buffer.from('not a model') });
  await page.waitForSelector('#errors .error:has-text("avatar")', { timeout: 10000 });
  assert.equal(await page.evaluate(() => window.marionette.avatar), 'built-in');
  await page.click('#errors .error:has-text("avatar") button');
});

test('a clip previews on the avatar, retargeted and in time, until stopped', async () => {
  const { clips } = await rest('/api/clips');
  const name = clips.some((c) => c.name === 'kick') ? 'kick' : clips[0].name;
  const { clip } = new BVHLoader().parse(await rest(`/api/clips/${name}?format=bvh`));
  const tracks = clip.tracks.filter((t) => t.name.endsWith('.quaternion'));
  // the bone that turns most in the clip
  const spread = (t) => angle_deg(Array.from(t.values.slice(0, 4)), Array.from(t.values.slice(Math.floor(t.times.length / 2) * 4, Math.floor(t.times.length / 2) * 4 + 4)));
  const track = tracks.reduce((a, b) => (spread(b) > spread(a) ? b : a));
  const bone = track.name.slice(0, -'.quaternion'.length);
  const at = (t) => Array.from(track.createInterpolant().evaluate(t));

  await page.click('#tabs button[data-tab="clips"]');
  await page.click(`#clip-table tr[data-name="${name}"] button:has-text("Preview")`);
  await page.waitForFunction((n) => window.marionette.preview && window.marionette.preview.clip === n, name, { timeout: 10000 });
  assert.ok(await page.isVisible('#preview-state'));
  // Sampled until the clip itself has turned the bone by 5 degrees since the first sample (a
  // clip can open with a still stretch): every sample is the clip's pose at the preview's time.
  const seen = [];
  const clip_turned = () => Math.max(0, ...seen.map((s) => angle_deg(at(s.t), at(seen[0].t))));
  const until = Date.now() + 15000;
  while (Date.now() < until && (seen.length < 6 || clip_turned() < 5)) {
    const s = await page.evaluate((b) => ({ t: window.marionette.preview.t, q: window.marionette.bone_rotation(b) }), bone);
    assert.ok(angle_deg(s.q, at(s.t)) < 0.05, `${bone} at ${s.t}: page ${s.q} vs clip ${at(s.t)}`);
    seen.push(s);
    await page.waitForTimeout(150);
  }
  const turned = Math.max(...seen.map((s) => angle_deg(s.q, seen[0].q)));
  assert.ok(turned > 2, `${bone} turned only ${turned.toFixed(2)} degrees in ${seen.length} samples of the preview`);
  assert.ok(new Set(seen.map((s) => s.t)).size > seen.length / 2, 'the preview time advances');

  await page.click('#preview-stop');
  assert.equal(await page.evaluate(() => window.marionette.preview), null);
  assert.ok(!(await page.isVisible('#preview-state')));

  // the mapping form previews the clip it has selected
  await page.click('#tabs button[data-tab="mappings"]');
  const selected = await page.inputValue('#map-clip');
  await page.click('#map-clip-preview');
  await page.waitForFunction((n) => window.marionette.preview && window.marionette.preview.clip === n, selected, { timeout: 10000 });
  await page.click('#preview-stop');
  await page.click('#tabs button[data-tab="live"]');
});

test('no console errors', () => {
  assert.deepEqual(viewer.console_errors, []);
});
