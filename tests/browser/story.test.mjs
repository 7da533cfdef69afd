// The demo's story as a newcomer reads it: the page on the default config (its own daemon, so the
// other files' edits cannot change the story), and the one line over the avatar telling, in order,
// a gesture recognized and the motion it plays, one recognized early, an unknown one rejected, and
// live puppetry (data/demo/README.md, "The story").
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { start_daemon, stop_daemon } from './daemon.mjs';
import { open_viewer, poll, wait_streaming } from './page.mjs';

let dir, url, pid_file;

before(async () => {
  dir = fs.mkdtempSync(path.join(os.tmpdir(), 'marionette-story-'));
  fs.mkdirSync(path.join(dir, 'data'));
  const source = 'config/default.json';
  const config = JSON.parse(fs.readFileSync(source, 'utf8'));
  for (const stage of config.pipeline)
    for (const [key, value] of Object.entries(stage.params || {}))
      if (typeof value === 'string' && value.startsWith('../')) stage.params[key] = path.resolve(path.dirname(source), value);
  fs.writeFileSync(path.join(dir, 'config.json'), JSON.stringify(config));
  pid_file = path.join(dir, 'daemon.pid');
  url = await start_daemon(0, { config: path.join(dir, 'config.json'), data_dir: path.join(dir, 'data'),
    log: path.join(dir, 'daemon.log'), pid_file });
});

after(async () => {
  if (pid_file && fs.existsSync(pid_file)) await stop_daemon(pid_file);
  if (dir) fs.rmSync(dir, { recursive: true, force: true });
});

// The four steps, each a kind of line and what it must say.
const steps = [
  { kind: 'recognized', pattern: /^digit1 recognized: punch, [0-9.]+x faster, amplitude [0-9.]+x \(distance [0-9.]+ ≤ threshold [0-9.]+\)$/ },
  { kind: 'early', pattern: /^digit4 recognized early, [0-9.]+ s before the stroke ended: kick, .* \(distance [0-9.]+ ≤ threshold [0-9.]+\)$/ },
  { kind: 'rejected', pattern: /^rejected: an unknown gesture, nearest digit[014] at distance [0-9.]+ > its threshold [0-9.]+$/ },
  { kind: 'puppetry', pattern: /^live puppetry: the left arm follows the hand as it turns/ },
];

// Where the story has been told in order in `history` (the narrator's lines, oldest first): the
// index of each step's line, or null. Lines of other kinds may come between (no-gesture, the early
// partial before its recognition).
function told_in_order(history) {
  for (let from = 0; from < history.length; ++from) {
    if (history[from].kind !== 'recognized' || !steps[0].pattern.test(history[from].line)) continue;
    const at = [from];
    for (const step of steps.slice(1)) {
      const i = history.findIndex((h, k) => k > at[at.length - 1] && h.kind === step.kind && step.pattern.test(h.line));
      if (i < 0) break;
      at.push(i);
    }
    if (at.length === steps.length) return at;
  }
  return null;
}

test('one pass of the demo tells its story in order, one line at a time', async () => {
  const viewer = await open_viewer(url);
  const { page } = viewer;
  try {
    await wait_streaming(page);
    // A pass is 29 s and the page joins anywhere in one: two passes at most, with room for a slow machine.
    const history = await poll(() => page.evaluate(() => (window.marionette.story || {}).history || []),
      (h) => told_in_order(h) !== null, { timeout: 100000, interval: 500 });
    assert.ok(told_in_order(history), `the story was not told in order:\n${history.map((h) => `${h.kind}: ${h.line}`).join('\n')}`);
    // The line on screen is the narrator's latest, and says what it is.
    const shown = await page.evaluate(() => ({ text: document.getElementById('story').textContent,
      kind: document.getElementById('story').dataset.kind, story: window.marionette.story }));
    assert.equal(shown.text, shown.story.line);
    assert.equal(shown.kind, shown.story.kind);
    assert.deepEqual(viewer.console_errors, []);
  } finally {
    await viewer.close();
  }
});
