// The story line's rules on their own (node, no browser): what each gesture event is told as, when
// a recognition counts as early, and when the hand's turning is told as puppetry.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { narrator } from '../../web/js/narrator.js';

const mappings = [
  { id: 'punch', mode: 'gesture', gesture: 'digit1', clip: 'punch', joints: ['rightArm'], modulations: { speed: true, amplitude: true } },
  { id: 'kick', mode: 'gesture', gesture: 'digit4', clip: 'kick', joints: ['rightLeg'], modulations: { speed: false, amplitude: true } },
  { id: 'hand', mode: 'puppetry', joints: ['leftArm'] },
];
const make = (maps = mappings) => {
  const element = { textContent: '', dataset: {} };
  return { n: new narrator(element, { mappings: () => maps }), element };
};
const recognized = (name, t, extra = {}) => ({ event: 'recognized', name, t, start_t: t - 2, end_t: t - 0.3, distance: 1.5,
  threshold: 2.5, features: { speed: 1.6, amplitude: 0.3 }, ...extra });
const turning = (n, from, to, dps) => {
  for (let t = from; t <= to; t += 0.02) n.on_motion({ t, gyro: [0, 0, (dps * Math.PI) / 180] });
};

test('a recognition is told with its motion and the style the mapping takes from it', () => {
  const { n, element } = make();
  n.on_gesture({ event: 'start', t: 1, start_t: 1 });
  n.on_gesture(recognized('digit1', 3));
  assert.equal(n.kind, 'recognized');
  assert.equal(n.line, 'digit1 recognized: punch, 1.6x faster, amplitude 0.3x (distance 1.50 ≤ threshold 2.50)');
  assert.equal(element.textContent, n.line);
  assert.equal(element.dataset.kind, 'recognized');
  // speed not modulated by digit4's mapping: only its amplitude is told; 0.8 is slower
  n.on_gesture(recognized('digit4', 6, { features: { speed: 0.8, amplitude: 1.2 } }));
  assert.equal(n.line, 'digit4 recognized: kick, amplitude 1.2x (distance 1.50 ≤ threshold 2.50)');
  n.on_gesture(recognized('digit7', 9));
  assert.equal(n.line, 'digit7 recognized (distance 1.50 ≤ threshold 2.50); no mapping plays a motion for it');
});

test('only a partial within its threshold makes the recognition early', () => {
  const { n } = make();
  n.on_gesture({ event: 'start', t: 1, start_t: 1 });
  n.on_gesture({ event: 'partial', name: 'digit1', t: 1.5, start_t: 1, distance: 3.2, threshold: 2.5, progress: 0.3 });
  assert.equal(n.kind, '', 'a leading guess far over its threshold is not told');
  n.on_gesture({ event: 'partial', name: 'digit1', t: 1.8, start_t: 1, distance: 2.4, threshold: 2.5, progress: 0.45 });
  assert.equal(n.kind, 'early');
  assert.match(n.line, /^digit1\? 45 % of its template matched so far \(distance 2\.40 ≤ 2\.50\): its punch starts early$/);
  n.on_gesture(recognized('digit1', 3.2, { end_t: 3.0 }));
  assert.equal(n.kind, 'early');
  assert.match(n.line, /^digit1 recognized early, 1\.2 s before the stroke ended: punch, 1\.6x faster/);
  // the next gesture starts afresh: recognized at its end
  n.on_gesture({ event: 'start', t: 5, start_t: 5 });
  n.on_gesture(recognized('digit1', 7));
  assert.equal(n.kind, 'recognized');
});

test('rejections: an unknown gesture, an early motion that stops, and motion that is no gesture', () => {
  const { n } = make();
  n.on_gesture({ event: 'start', t: 1, start_t: 1 });
  n.on_gesture({ event: 'partial', name: 'digit4', t: 1.5, start_t: 1, distance: 2.0, threshold: 2.5, progress: 0.3 });
  n.on_gesture({ event: 'rejected', name: 'digit0', t: 4, start_t: 1, end_t: 3.8, distance: 3.1,
    candidates: [{ name: 'digit0', distance: 3.1, threshold: 2.0 }, { name: 'digit4', distance: 3.3, threshold: 2.5 }] });
  assert.equal(n.kind, 'rejected');
  assert.equal(n.line, 'rejected: an unknown gesture, nearest digit0 at distance 3.10 > its threshold 2.00; the early kick stops');
  n.on_gesture({ event: 'rejected', t: 5, start_t: 4.5, end_t: 4.8, candidates: [] });
  assert.equal(n.kind, 'no-gesture');
  assert.equal(n.line, 'not a gesture: 0.3 s of motion, no template of a similar length');
});

test('the hand turning with no gesture in it is puppetry, but not while a gesture may be under way', () => {
  const { n } = make();
  turning(n, 0, 2, 90);
  assert.equal(n.kind, 'puppetry', 'no segment: turning is puppetry at once');
  assert.match(n.line, /^live puppetry: the left arm follows the hand as it turns \(90°\/s\); no gesture in it$/);
  n.on_gesture(recognized('digit1', 2.1));
  turning(n, 2.1, 3.5, 90);
  assert.equal(n.kind, 'recognized', 'a verdict stays 2 s');
  n.on_gesture({ event: 'start', t: 3.6, start_t: 3.6 });
  turning(n, 3.6, 8.0, 90);
  assert.equal(n.kind, 'recognized', 'a segment younger than 6 s may be a gesture');
  turning(n, 8.0, 10.0, 90);
  assert.equal(n.kind, 'puppetry', 'longer than any gesture');
  n.on_gesture({ event: 'rejected', t: 10.2, start_t: 3.6, end_t: 10.0, candidates: [] });
  assert.equal(n.line, 'puppetry, not a gesture: 6.4 s of motion, no template of a similar length');
  // slow turning, or no puppetry mapping: nothing to tell
  const still = make();
  turning(still.n, 0, 3, 10);
  assert.equal(still.n.kind, '');
  const none = make(mappings.filter((m) => m.mode !== 'puppetry'));
  turning(none.n, 0, 3, 90);
  assert.equal(none.n.kind, '');
});

test('before the page knows the mappings, a recognition claims nothing about them', () => {
  const element = { textContent: '', dataset: {} };
  const n = new narrator(element, { mappings: () => null });
  n.on_gesture(recognized('digit1', 3));
  assert.equal(n.line, 'digit1 recognized (distance 1.50 ≤ threshold 2.50)');
  turning(n, 5, 8, 90);
  assert.equal(n.kind, 'recognized', 'no puppetry told without knowing of a puppetry mapping');
});

test('a recognition told before the mappings arrived is told again with its motion', () => {
  const element = { textContent: '', dataset: {} };
  let known = null;
  const n = new narrator(element, { mappings: () => known });
  n.on_gesture(recognized('digit1', 3));
  n.mappings_known();  // still unknown: nothing changes
  assert.equal(n.line, 'digit1 recognized (distance 1.50 ≤ threshold 2.50)');
  known = mappings;
  n.mappings_known();
  assert.equal(n.line, 'digit1 recognized: punch, 1.6x faster, amplitude 0.3x (distance 1.50 ≤ threshold 2.50)');
  assert.equal(n.history.length, 2);
  n.mappings_known();  // told once
  assert.equal(n.history.length, 2);
});
