// The viewer's adaptive quality controller on its own (node, no browser), fed synthetic
// animation-frame times: when it steps down, when it steps back up, the back-off after a step up
// that did not hold, and a pinned level.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { quality_controller, levels } from '../../web/js/quality.js';

// Feeds `seconds` of frames at `fps` from time `t` (ms); returns the time after them.
function run(c, fps, seconds, t) {
  const end = t + seconds * 1000;
  for (; t < end; t += 1000 / fps) c.frame(t);
  return t;
}

const names = () => levels.map((l) => l.name);

test('the levels are ordered from high to lowest', () => {
  assert.deepEqual(names(), ['high', 'medium', 'low', 'lowest']);
});

test('far below the target it steps down after one window, just below after two', () => {
  const c = new quality_controller({ start: 'high' });
  let t = run(c, 10, 1.05, 0);  // the first window is the page loading: ignored
  assert.equal(c.level.name, 'high');
  t = run(c, 10, 1.05, t);
  assert.equal(c.level.name, 'medium');
  t = run(c, 25, 1.05, t);  // the window after a move is ignored
  t = run(c, 25, 1.05, t);
  assert.equal(c.level.name, 'medium', 'one slow window is not enough');
  t = run(c, 25, 1.05, t);
  assert.equal(c.level.name, 'low');
  assert.equal(c.changes, 2);
  assert.deepEqual(c.history.map((h) => h.to), ['medium', 'low']);
});

test('it never goes below lowest, nor above high', () => {
  const slow = new quality_controller({ start: 'high' });
  run(slow, 5, 30, 0);
  assert.equal(slow.level.name, 'lowest');
  assert.equal(slow.changes, 3);
  const fast = new quality_controller({ start: 'high' });
  run(fast, 60, 30, 0);
  assert.equal(fast.level.name, 'high');
  assert.equal(fast.changes, 0);
});

test('with headroom it steps back up, one level after several seconds', () => {
  const c = new quality_controller({ start: 'lowest' });
  let t = run(c, 60, 5.5, 0);  // 1 ignored window + 4 fast ones
  assert.equal(c.level.name, 'lowest');
  t = run(c, 60, 1.2, t);
  assert.equal(c.level.name, 'low');
  t = run(c, 60, 30, t);
  assert.equal(c.level.name, 'high');
  assert.deepEqual(c.history.map((h) => h.to), ['low', 'medium', 'high']);
});

test('a rate between the target and the headroom keeps the level', () => {
  const c = new quality_controller({ start: 'medium' });
  run(c, 45, 60, 0);
  assert.equal(c.level.name, 'medium');
  assert.equal(c.changes, 0);
});

test('a step up that does not hold is not tried again for a growing time', () => {
  const c = new quality_controller({ start: 'low' });
  // at `low` the page runs at 60 fps, at `medium` at 20
  const fps = () => (c.level.name === 'medium' ? 20 : 60);
  const ups = [];
  let at_medium = 0;
  for (let t = 0; t < 200000; t += 1000 / fps()) {
    const before = c.level.name;
    c.frame(t);
    if (before === 'low' && c.level.name === 'medium') ups.push(t / 1000);
    if (c.level.name === 'medium') at_medium += 1000 / fps();
  }
  assert.ok(ups.length >= 3, `tries ${ups}`);
  assert.ok(at_medium < 0.1 * 200000, `${at_medium / 1000} s of 200 at the level that cannot hold`);
  const gaps = ups.slice(1).map((u, i) => u - ups[i]);
  for (let i = 1; i < gaps.length; ++i) assert.ok(gaps[i] > gaps[i - 1] * 1.5, `gaps between the tries grow: ${gaps}`);
  assert.ok(gaps[0] >= 15, `first gap ${gaps[0]} s`);
});

test('a pinned level never changes', () => {
  for (const fps of [5, 25, 60]) {
    const c = new quality_controller({ start: 'high', pinned: true });
    run(c, fps, 60, 0);
    assert.equal(c.level.name, 'high');
    assert.equal(c.changes, 0);
    assert.deepEqual(c.state().pinned, true);
  }
});

test('a long pause (a hidden tab) is not a slow window', () => {
  const c = new quality_controller({ start: 'high' });
  let t = run(c, 60, 3, 0);
  for (let i = 0; i < 10; ++i) c.frame((t += 1500));  // throttled rAF while hidden
  run(c, 60, 3, t);
  assert.equal(c.level.name, 'high');
  assert.equal(c.changes, 0);
});
