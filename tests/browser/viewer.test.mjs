// The viewer against the real daemon playing the demo (see ./run): loading, the stream, the
// rendered scene, gesture events, authoring over REST, reconnection after a restart, frame rate.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { start_daemon, stop_daemon } from './daemon.mjs';
import { open_viewer, poll, scene_pixels, scene_screenshot } from './page.mjs';

const base = process.env.MARIONETTE_URL;
const port = Number(base.split(':').pop());
const rest = async (p, init) => {
  const r = await fetch(base + p, init);
  assert.ok(r.ok, `${p}: ${r.status}`);
  return r.json();
};

let viewer, context, page;

before(async () => {
  // the demo seeds its templates and mappings; the software renderer wants the cheap scene
  viewer = await open_viewer(base, { profile_dir: process.env.MARIONETTE_PROFILE_DIR });
  ({ context, page } = viewer);
});

after(async () => {
  if (viewer) await viewer.close();
});

// Fraction of the scene's pixels that differ from the background colour, and the number of
// distinct colours, read from a screenshot of the canvas decoded by the page itself.
async function scene_summary() {
  const { data: d } = await scene_pixels(page);
  const bg = [d[0], d[1], d[2]];  // top-left corner: the sky
  let differ = 0;
  const colours = new Set();
  for (let i = 0; i < d.length; i += 4 * 7) {
    if (Math.abs(d[i] - bg[0]) + Math.abs(d[i + 1] - bg[1]) + Math.abs(d[i + 2] - bg[2]) > 30) differ += 1;
    colours.add((d[i] >> 3) * 1024 + (d[i + 1] >> 3) * 32 + (d[i + 2] >> 3));
  }
  return { differ: differ / (d.length / (4 * 7)), colours: colours.size };
}

test('the page loads with no console errors', async () => {
  await page.waitForFunction(() => window.marionette && window.marionette.connected, null, { timeout: 15000 });
  await page.waitForFunction(() => window.marionette.rendered > 5, null, { timeout: 15000 });
  assert.equal(await page.title(), 'Marionette');
  assert.deepEqual(viewer.console_errors, []);
});

test('controls are buttons and labelled inputs, reachable by keyboard', async () => {
  const problems = await page.evaluate(() => {
    const out = [];
    const name_of = (el) => {
      if (el.getAttribute('aria-label')) return el.getAttribute('aria-label');
      if (el.getAttribute('aria-labelledby')) return document.getElementById(el.getAttribute('aria-labelledby'))?.textContent;
      if (el.labels && el.labels.length) return el.labels[0].textContent;
      return el.getAttribute('title') || '';
    };
    for (const el of document.querySelectorAll('input, select, textarea')) {
      if (el.type === 'hidden') continue;
      if (!name_of(el).trim()) out.push(`unlabelled ${el.tagName.toLowerCase()}#${el.id}`);
    }
    for (const el of document.querySelectorAll('button')) {
      if (!(el.textContent.trim() || name_of(el).trim())) out.push(`button without a name: #${el.id}`);
      if (el.tabIndex < 0) out.push(`button out of the tab order: #${el.id}`);
    }
    // Anything made clickable by script must be a real control, not a bare div or span.
    for (const el of document.querySelectorAll('div[onclick], span[onclick], [role="button"]:not(button)'))
      out.push(`bare clickable ${el.tagName.toLowerCase()}#${el.id}`);
    return out;
  });
  assert.deepEqual(problems, []);
  // Tab reaches a control, and Enter on a focused tab button switches the panel. The check is on
  // the panels themselves: a control inside one can be empty, and an empty element has no size.
  const shown = () => page.evaluate(() => ({
    panels: Array.from(document.querySelectorAll('.tab')).filter((s) => s.checkVisibility()).map((s) => s.id),
    selected: Array.from(document.querySelectorAll('#tabs button[aria-selected="true"]')).map((b) => b.dataset.tab),
  }));
  await page.focus('#tabs button[data-tab="templates"]');
  await page.keyboard.press('Enter');
  assert.deepEqual(await shown(), { panels: ['tab-templates'], selected: ['templates'] }, 'templates panel shown from the keyboard');
  await page.focus('#tabs button[data-tab="live"]');
  await page.keyboard.press('Enter');
  assert.deepEqual(await shown(), { panels: ['tab-live'], selected: ['live'] }, 'back to the live panel');
});

test('it connects, frames increase and the scene is drawn', async () => {
  assert.equal(await page.locator('#conn-state').textContent(), 'connected');
  // the stream brings about 50 poses a second; a loaded machine may hand them to the page late
  const f0 = await page.evaluate(() => window.marionette.frames);
  const m = await poll(() => page.evaluate(() => ({ frames: window.marionette.frames, pose: window.marionette.lastPose,
    bones: window.marionette.skeleton.bones.length })), (v) => v.frames > f0 + 20, { timeout: 10000 });
  assert.ok(m.frames > f0 + 20, `frames ${f0} -> ${m.frames}`);
  assert.equal(m.pose.type, 'pose');
  assert.ok(Object.keys(m.pose.q).length >= 15, 'pose carries the bones');
  assert.equal(m.bones, 19);
  const a = await scene_summary();
  // floor, grid and avatar cover a good part of the view in many shades
  assert.ok(a.differ > 0.2, `scene differs from the background in ${a.differ}`);
  assert.ok(a.colours > 20, `only ${a.colours} colours`);
  // the avatar moves: a later screenshot differs (tried for up to 5 s, since the replayed
  // recording has still stretches)
  const first = await scene_screenshot(page);
  let moved = false;
  for (const until = Date.now() + 5000; !moved && Date.now() < until;) {
    await page.waitForTimeout(300);
    moved = !first.equals(await scene_screenshot(page));
  }
  assert.ok(moved, 'the avatar moves between two screenshots');
});

test('a gesture from the replayed recording appears in the page', async () => {
  // The story (data/demo/story.csv) recognizes digit1 at about 2.5 s and digit4 at 9.5 s of its 29 s.
  // The nearest templates shown are the latest verdict's, and the loop also has a rejected segment
  // with none (the board's 10 s of motion), so the page is read, in one go, at a moment when its
  // latest verdict is a recognition.
  const shown = await poll(() => page.evaluate(() => {
    const verdict = document.querySelector('#gesture-log li.recognized, #gesture-log li.rejected');
    return { recognized: !!verdict && verdict.classList.contains('recognized'), line: verdict && verdict.textContent,
      candidates: Array.from(document.querySelectorAll('#candidates .cand > span:first-child'), (c) => c.textContent),
      event: window.marionette.lastGesture && window.marionette.lastGesture.event };
  }), (v) => v.recognized, { timeout: 60000, interval: 50 });
  assert.ok(shown.recognized, `no recognition shown: ${shown.line}`);
  assert.match(shown.line, /recognized digit[014]: distance [0-9.]+ ≤ [0-9.]+; speed/);
  const name = shown.line.match(/recognized (digit[014])/)[1];
  assert.ok(['start', 'partial', 'end', 'recognized', 'rejected'].includes(shown.event));
  assert.ok(shown.candidates.length >= 1, 'nearest templates shown');
  assert.ok(shown.candidates.includes(name), `the recognized ${name} is among the nearest templates ${shown.candidates}`);
});

test('a template recorded and a mapping created through the page show up over REST', async () => {
  const templates = await rest('/api/templates');
  assert.deepEqual(templates.templates.map((t) => t.name).sort(), ['digit0', 'digit1', 'digit4'], 'demo seeded');
  await page.click('#tabs button[data-tab="templates"]');
  await page.fill('#tpl-name', 'browser-test');
  await page.selectOption('#tpl-mode', 'next');
  await page.click('#tpl-record');
  await page.waitForSelector('#tpl-table tr[data-name="browser-test"]', { timeout: 30000 });
  const recorded = (await rest('/api/templates')).templates.find((t) => t.name === 'browser-test');
  assert.ok(recorded && recorded.example_count === 1, JSON.stringify(recorded));

  // rename (the page asks for the new name)
  page.once('dialog', (d) => d.accept('browser-renamed'));
  await page.click('#tpl-table tr[data-name="browser-test"] button:has-text("Rename")');
  await page.waitForSelector('#tpl-table tr[data-name="browser-renamed"]', { timeout: 10000 });
  const names = (await rest('/api/templates')).templates.map((t) => t.name);
  assert.ok(names.includes('browser-renamed') && !names.includes('browser-test'), names.join(','));

  // an API error reaches the user: recording into a bad name
  await page.fill('#tpl-name', 'bad name!');
  await page.click('#tpl-record');
  const error = page.locator('#errors .error', { hasText: 'record:' });
  await error.waitFor({ timeout: 5000 });
  assert.match(await error.last().textContent(), /record: 4\d\d /);

  await page.click('#tabs button[data-tab="mappings"]');
  await page.click('#map-new');
  await page.fill('#map-id', 'browser-punch');
  await page.fill('#map-gesture', 'browser-renamed');
  await page.selectOption('#map-clip', 'punch');
  await page.fill('#map-joints', '');
  await page.click('#body-diagram rect[data-group="rightArm"]');
  await page.click('#body-diagram circle[data-group="torsoHead"]');
  await page.selectOption('#map-operation', 'add');
  await page.locator('#map-alpha').fill('0.7');
  await page.uncheck('#mod-amplitude');
  await page.click('#map-save');
  await page.waitForSelector('#map-table tr[data-id="browser-punch"]', { timeout: 10000 });
  const m = await rest('/api/mappings/browser-punch');
  assert.equal(m.gesture, 'browser-renamed');
  assert.equal(m.clip, 'punch');
  assert.deepEqual(m.joints, ['rightArm', 'torsoHead']);
  assert.equal(m.operation, 'add');
  assert.equal(m.alpha, 0.7);
  assert.equal(m.modulations.amplitude, false);

  // editing a mapping goes through PUT
  await page.click('#map-table tr[data-id="browser-punch"] button:has-text("Edit")');
  await page.locator('#map-alpha').fill('0.25');
  await page.click('#map-save');
  await page.waitForFunction(() => document.querySelector('#map-table tr[data-id="browser-punch"] td:nth-child(6)').textContent === '0.25', null, { timeout: 10000 });
  assert.equal((await rest('/api/mappings/browser-punch')).alpha, 0.25);
});

test('a clip uploaded through the page shows up over REST and can be deleted', async () => {
  await page.click('#tabs button[data-tab="clips"]');
  await page.fill('#clip-name', 'browser-walk');
  await page.setInputFiles('#clip-file', 'data/clips/walk.bvh');
  await page.click('#clip-upload');
  await page.waitForSelector('#clip-table tr[data-name="browser-walk"]', { timeout: 15000 });
  const clip = (await rest('/api/clips')).clips.find((c) => c.name === 'browser-walk');
  assert.equal(clip.origin, 'uploaded');
  assert.equal(clip.frames, 343);
  await page.click('#clip-table tr[data-name="browser-walk"] button:has-text("Delete")');
  await page.waitForSelector('#clip-table tr[data-name="browser-walk"]', { state: 'detached', timeout: 10000 });
  assert.ok(!(await rest('/api/clips')).clips.some((c) => c.name === 'browser-walk'));
  await page.click('#tabs button[data-tab="live"]');
});

test('the reset buttons re-centre the avatar through the daemon', async () => {
  const resets = async () => {
    const synth = (await rest('/api/pipeline')).stages.find((st) => st.stage === 'synthesizer.ica');
    return synth.details.resets || {};
  };
  const before = await resets();
  await page.click('#tabs button[data-tab="connect"]');
  for (const mode of ['heading', 'full']) {
    await page.click(`#reset-${mode}`);
    await page.waitForFunction((m) => document.getElementById('reset-state').textContent.startsWith(`${m} reset`),
      mode, { timeout: 10000 });
  }
  assert.match(await page.textContent('#reset-state'), /^full reset: the avatar moves there over 0\.3 s$/);
  const after = await resets();
  assert.equal(after.heading, (before.heading || 0) + 1);
  assert.equal(after.full, (before.full || 0) + 1);
  await page.click('#tabs button[data-tab="live"]');
});

test('rendering holds its frame rate with the plots on', async () => {
  assert.equal(await page.isChecked('#plots-on'), true);
  const r = await page.evaluate(() => new Promise((resolve) => {
    const stamps = [], work = [];
    const step = (t) => {
      stamps.push(t);
      work.push(window.marionette.frame_ms);
      if (t - stamps[0] < 3000) requestAnimationFrame(step);
      else {
        const gaps = stamps.slice(1).map((s, i) => s - stamps[i]).sort((a, b) => a - b);
        const sorted = work.slice(1).sort((a, b) => a - b);
        resolve({ fps: (1000 * (stamps.length - 1)) / (stamps[stamps.length - 1] - stamps[0]),
          median_gap: gaps[Math.floor(gaps.length / 2)], median_work: sorted[Math.floor(sorted.length / 2)],
          p90_work: sorted[Math.floor(sorted.length * 0.9)] });
      }
    };
    requestAnimationFrame(step);
  }));
  console.log(`frame rate ${r.fps.toFixed(1)} fps (median frame ${r.median_gap.toFixed(1)} ms); ` +
    `page work per frame median ${r.median_work.toFixed(2)} ms, p90 ${r.p90_work.toFixed(2)} ms (budget 16.7 ms at 60 fps)`);
  // the page's own work (pose interpolation, scene, plots) fits a 60 fps frame; the compositor's
  // software rasterisation comes on top and depends on the machine, so its rate is only printed
  // unless MARIONETTE_MIN_FPS asks for one
  assert.ok(r.median_work < 1000 / 60, `median work ${r.median_work} ms`);
  const min_fps = Number(process.env.MARIONETTE_MIN_FPS || 0);
  assert.ok(r.fps >= min_fps, `${r.fps} fps < ${min_fps}`);
});

test('the page recovers after the daemon restarts', async () => {
  await stop_daemon();
  // Read in one go: while the daemon is down the badge says "disconnected, retrying in N s" and,
  // for the moment of each retry, "connecting".
  const down = await poll(() => page.evaluate(() => ({ connected: window.marionette.connected, badge: document.getElementById('conn-state').textContent })),
    (v) => !v.connected && /disconnected/.test(v.badge), { timeout: 10000 });
  assert.equal(down.connected, false);
  assert.match(down.badge, /disconnected/);
  await start_daemon(port);
  await page.waitForFunction(() => window.marionette.connected, null, { timeout: 20000 });
  const f0 = await page.evaluate(() => window.marionette.frames);
  await page.waitForFunction((f) => window.marionette.frames > f + 20, f0, { timeout: 10000 });
  // the data dir persisted what the page made
  const names = (await rest('/api/templates')).templates.map((t) => t.name);
  assert.ok(names.includes('browser-renamed'), names.join(','));
  await page.click('#tabs button[data-tab="templates"]');
  await page.waitForSelector('#tpl-table tr[data-name="browser-renamed"]', { timeout: 5000 });
  assert.deepEqual(viewer.console_errors.filter((e) => !/WebSocket|ERR_CONNECTION_REFUSED|Failed to load resource/.test(e)), []);
});

test('with an api_token, the page asks for it, then streams and writes with the saved token', async () => {
  const dir = path.join(path.dirname(process.env.MARIONETTE_DATA_DIR), 'token');
  fs.mkdirSync(path.join(dir, 'data'), { recursive: true });
  const source = process.env.MARIONETTE_CONFIG || 'config/default.json';
  const config = JSON.parse(fs.readFileSync(source, 'utf8'));
  // The copy lives elsewhere: its stages' relative paths must still name the files beside the original.
  for (const stage of config.pipeline)
    for (const [key, value] of Object.entries(stage.params || {}))
      if (typeof value === 'string' && value.startsWith('../')) stage.params[key] = path.resolve(path.dirname(source), value);
  config.server.api_token = 'browser-secret-1';
  fs.writeFileSync(path.join(dir, 'config.json'), JSON.stringify(config));
  const options = { config: path.join(dir, 'config.json'), data_dir: path.join(dir, 'data'),
    log: path.join(dir, 'daemon.log'), pid_file: path.join(dir, 'daemon.pid') };
  const url = await start_daemon(0, options);
  const other = await context.newPage();
  try {
    await other.goto(`${url}/?quality=low`);
    // the stream needs the token too: the badge says where to give it
    const badge = other.locator('#conn-state');
    await other.waitForFunction(() => /needs its API token/.test(document.getElementById('conn-state').textContent),
      null, { timeout: 15000 });
    assert.match(await badge.textContent(), /refused: the daemon needs its API token \(Connect tab\)/);
    assert.equal(await other.evaluate(() => window.marionette.connected), false);
    await other.click('#tabs button[data-tab="mappings"]');
    const save = async () => {
      await other.fill('#map-id', 'token-kick');
      await other.fill('#map-gesture', 'digit0');
      await other.click('#map-save');
    };
    // without the token the daemon refuses, and the page says so
    await save();
    const error = other.locator('#errors .error', { hasText: 'save mapping' });
    await error.waitFor({ timeout: 5000 });
    assert.match(await error.last().textContent(), /save mapping: 401 /);
    await other.click('#tabs button[data-tab="connect"]');
    await other.fill('#api-token', 'browser-secret-1');
    await other.click('#api-token-save');
    // saving the token connects the stream at once (?token= on /ws)
    await other.waitForFunction(() => window.marionette.connected && window.marionette.frames > 5, null, { timeout: 15000 });
    await other.click('#tabs button[data-tab="mappings"]');
    await save();
    await other.waitForSelector('#map-table tr[data-id="token-kick"]', { timeout: 10000 });
    const r = await fetch(`${url}/api/mappings/token-kick`);
    assert.equal(r.status, 200);
  } finally {
    await other.evaluate(() => localStorage.removeItem('marionette.api_token')).catch(() => {});
    await other.close();
    await stop_daemon(options.pid_file);
  }
});
