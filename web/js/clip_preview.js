// Plays a clip of the motion database on the avatar, looped, in place of the live poses: the
// daemon serves each clip already retargeted onto the avatar's skeleton as BVH
// (GET /api/clips/{name}?format=bvh), so its rotations are the avatar's local rotations as they
// are, and three.js's BVHLoader reads it. Main thread only.
import * as THREE from 'three';
import { BVHLoader } from 'three/addons/loaders/BVHLoader.js';
import { api } from './api.js';

export class clip_preview {
  constructor() {
    this.clip = null;       // name of the clip playing, or null
    this.t = 0;             // clip time of the last frame given out, s
    this.duration = 0;
    this.tracks_ = [];      // [{bone, kind: 'quaternion' | 'position', interpolant}]
    this.started_ = 0;
    this.frame_ = { q: {}, root: null };
  }

  get active() { return this.clip !== null; }

  async play(name) {
    const text = await api('GET', `/api/clips/${encodeURIComponent(name)}?format=bvh`);
    if (typeof text !== 'string' || !text.startsWith('HIERARCHY')) throw new Error(`clip ${name}: the daemon sent no BVH`);
    const { clip } = new BVHLoader().parse(text);
    this.tracks_ = clip.tracks.map((track) => {
      const dot = track.name.lastIndexOf('.');
      return { bone: track.name.slice(0, dot), kind: track.name.slice(dot + 1), interpolant: track.createInterpolant() };
    });
    this.frame_ = { q: {}, root: null };
    for (const t of this.tracks_) {
      if (t.kind === 'quaternion') this.frame_.q[t.bone] = new THREE.Quaternion();
      else if (t.kind === 'position' && t.bone === 'hips') this.frame_.root = new THREE.Vector3();
    }
    this.duration = clip.duration;
    this.clip = name;
    this.started_ = performance.now() / 1000;
  }

  stop() {
    this.clip = null;
    this.tracks_ = [];
  }

  // The clip's pose at wall time now (s), looping.
  sample(now) {
    this.t = this.duration > 0 ? (now - this.started_) % this.duration : 0;
    for (const t of this.tracks_) {
      const v = t.interpolant.evaluate(this.t);
      if (t.kind === 'quaternion') this.frame_.q[t.bone].fromArray(v).normalize();
      else if (t.kind === 'position' && t.bone === 'hips') this.frame_.root.fromArray(v);
    }
    return this.frame_;
  }
}
