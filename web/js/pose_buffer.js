// Jitter buffer for pose frames: frames are kept by their sensor time `t` and the avatar is shown
// `delay` seconds behind the newest frame's arrival, interpolating between the two frames around
// that time (slerp for rotations, lerp for the root). The sensor clock is mapped to the page clock
// by the smallest (t - arrival) seen recently, so late packets do not pull the clock back.
// Main thread only.
import * as THREE from 'three';

export class pose_buffer {
  constructor({ delay = 0.08, capacity = 120 } = {}) {
    this.delay = delay;
    this.capacity_ = capacity;
    this.frames_ = [];
    this.offset_ = null;  // sensor t minus page time, s
  }

  clear() {
    this.frames_ = [];
    this.offset_ = null;
  }

  push(frame, now_s) {
    const last = this.frames_[this.frames_.length - 1];
    // Frames come in order over one WebSocket, so time going back means a new timeline: the
    // sensor (or a replay) started again, or idle frames ran ahead of the first sample.
    if (last && frame.t < last.t) this.clear();
    else if (last && frame.t === last.t) return;  // a duplicate
    const q = {};
    for (const [name, v] of Object.entries(frame.q || {})) q[name] = new THREE.Quaternion(v[0], v[1], v[2], v[3]);
    const root = frame.root ? new THREE.Vector3(frame.root[0], frame.root[1], frame.root[2]) : null;
    this.frames_.push({ t: frame.t, q, root });
    if (this.frames_.length > this.capacity_) this.frames_.shift();
    const offset = frame.t - now_s;
    // follow a faster source clock at once, a slower one slowly (drift, pauses)
    this.offset_ = this.offset_ === null || offset < this.offset_ ? offset : this.offset_ + 0.002 * (offset - this.offset_);
  }

  // The pose to show at page time now_s, or null when there is none yet.
  sample(now_s) {
    const frames = this.frames_;
    if (!frames.length) return null;
    const t = now_s + this.offset_ - this.delay;
    if (t <= frames[0].t) return frames[0];
    const last = frames[frames.length - 1];
    if (t >= last.t) return last;
    let i = frames.length - 1;
    while (i > 0 && frames[i - 1].t > t) --i;
    const a = frames[i - 1], b = frames[i];
    const u = (t - a.t) / (b.t - a.t);
    const q = {};
    for (const name of Object.keys(b.q)) q[name] = a.q[name] ? a.q[name].clone().slerp(b.q[name], u) : b.q[name];
    const root = a.root && b.root ? a.root.clone().lerp(b.root, u) : b.root;
    return { t, q, root };
  }
}
