// The viewer's adaptive quality in headless Chromium with software rendering (no GPU), against
// the real daemon playing the demo (see ./run): on the default URL the page finds a level that
// holds 30 fps and says which in the header; a level pinned with ?quality= is kept.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open_viewer, wait_streaming } from './page.mjs';

const base = process.env.MARIONETTE_URL;

// The page's animation-frame rate over `ms`, measured in the page.
function frame_rate(page, ms) {
  return page.evaluate((ms) => new Promise((resolve) => {
    const stamps = [];
    const step = (t) => {
      stamps.push(t);
      if (t - stamps[0] < ms) requestAnimationFrame(step);
      else resolve((1000 * (stamps.length - 1)) / (stamps[stamps.length - 1] - stamps[0]));
    };
    requestAnimationFrame(step);
  }), ms);
}

// The controller's state and how long ago (ms) it last changed the level.
const quality_now = (page) => page.evaluate(() => {
  const q = window.marionette.quality;
  const last = q.history.length ? q.history[q.history.length - 1].t : 0;
  return { ...q, since_change: performance.now() - last, header: document.getElementById('stat-quality').textContent };
});

test('on the default URL the page settles at a level that holds 30 fps, shown in the header', async () => {
  const viewer = await open_viewer(base, { query: '' });
  const { page } = viewer;
  try {
    await wait_streaming(page);
    // The controller starts high and steps down; a loaded machine may take it further down (or
    // back up) on the way, so measure only once the level has held for 3 s, and try again while
    // there is time: what must hold is that it gets there.
    const deadline = Date.now() + 40000;  // generous: a loaded machine settles later
    const tries = [];
    let q;
    for (;;) {
      q = await quality_now(page);
      if (q.since_change < 3000) {
        await page.waitForTimeout(500);
      } else {
        const fps = await frame_rate(page, 2000);
        const after = await quality_now(page);
        tries.push({ level: q.level, fps: Math.round(fps * 10) / 10, moved: after.changes !== q.changes });
        if (fps >= 30 && after.changes === q.changes) break;
      }
      if (Date.now() > deadline) break;
    }
    const last = tries[tries.length - 1];
    const held = last && last.fps >= 30 && !last.moved;
    console.log(`settled at ${q.level} (${q.changes} changes: ${q.history.map((h) => `${h.from}→${h.to} at ${h.fps} fps`).join(', ')}); ` +
      `measured ${tries.map((x) => `${x.level} ${x.fps} fps`).join(', ')}`);
    assert.equal(q.pinned, false);
    assert.equal(q.header, `${q.level} (auto)`);
    assert.ok(held, `no level held 30 fps: ${JSON.stringify(tries)}, history ${JSON.stringify(q.history)}`);

    // A step from `high` made a new canvas (MSAA is fixed per WebGL context): the camera still
    // follows a drag on it.
    const camera_before = await page.evaluate(() => window.marionette.camera());
    const box = await page.locator('#scene').boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2, { steps: 6 });
    await page.mouse.up();
    await page.waitForTimeout(300);
    const camera_after = await page.evaluate(() => window.marionette.camera());
    const moved = Math.hypot(...camera_after.map((v, i) => v - camera_before[i]));
    assert.ok(moved > 0.1, `the camera moved ${moved} after a drag`);
    assert.equal(await page.locator('canvas#scene').count(), 1);
    assert.deepEqual(viewer.console_errors, []);
  } finally {
    await viewer.close();
  }
});

test('a level pinned with ?quality=high is kept, however slow, and the header says pinned', async () => {
  const viewer = await open_viewer(base, { query: '?quality=high' });
  const { page } = viewer;
  try {
    await wait_streaming(page);
    // long enough for the adaptive controller to have stepped down twice at this machine's rate
    const seen = new Set();
    for (let i = 0; i < 8; ++i) {
      const q = await quality_now(page);
      seen.add(`${q.level}/${q.changes}/${q.header}`);
      await page.waitForTimeout(1000);
    }
    const fps = await frame_rate(page, 1000);
    console.log(`pinned high: ${fps.toFixed(1)} fps`);
    assert.deepEqual([...seen], ['high/0/high (pinned)']);
    assert.equal((await quality_now(page)).pinned, true);
    assert.deepEqual(viewer.console_errors, []);
  } finally {
    await viewer.close();
  }
});
