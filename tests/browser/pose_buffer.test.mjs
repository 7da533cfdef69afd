// The viewer's jitter buffer on its own (node, no browser): interpolation between frames and a
// timeline that starts again.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { pose_buffer } from '../../web/js/pose_buffer.js';

const frame = (t, z) => ({ t, q: { hips: [0, 0, Math.sin(z / 2), Math.cos(z / 2)] }, root: [0, 1, 0] });
const angle = (q) => 2 * Math.atan2(q.z, q.w);

test('the pose between two frames is interpolated, shown delay behind', () => {
  const b = new pose_buffer({ delay: 0.1 });
  b.push(frame(1.0, 0.0), 10.0);
  b.push(frame(1.1, 0.2), 10.1);
  const p = b.sample(10.15);  // sensor time 1.05: halfway
  assert.ok(Math.abs(p.t - 1.05) < 1e-9, `t ${p.t}`);
  assert.ok(Math.abs(angle(p.q.hips) - 0.1) < 1e-9, `angle ${angle(p.q.hips)}`);
});

test('time going back starts a new timeline at once', () => {
  const b = new pose_buffer({ delay: 0.08 });
  for (let i = 0; i < 10; ++i) b.push(frame(0.5 + 0.04 * i, 0.0), 20.0 + 0.04 * i);  // idle frames
  b.push(frame(0.036, 0.3), 20.4);  // the sensor's first sample, on its own clock
  b.push(frame(0.056, 0.3), 20.42);
  const p = b.sample(20.6);
  assert.ok(p.t <= 0.056 && p.t >= 0.036, `shows the new timeline, t ${p.t}`);
  assert.ok(Math.abs(angle(p.q.hips) - 0.3) < 1e-9);
});

test('a duplicate frame is ignored', () => {
  const b = new pose_buffer({ delay: 0 });
  b.push(frame(1.0, 0.1), 5.0);
  b.push(frame(1.0, 0.9), 5.0);
  assert.ok(Math.abs(angle(b.sample(5.0).q.hips) - 0.1) < 1e-9);
});
