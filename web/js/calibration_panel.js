// The Connect tab's Calibrate section: the fusion stage's three guided procedures (gyro offset at
// rest, magnetometer hard and soft iron by turning, accelerometer offset and scale from six
// poses) over GET/POST/DELETE /api/calibration: start, progress, the magnetometer's coverage as a
// sphere of direction bins (three.js, its own small scene), the six poses as ticks, the result
// with its quality and whether it was applied, and a reset per kind. Polls at 4 Hz while a
// procedure runs, every 2 s otherwise, and only while the tab is shown. A daemon without the
// routes (404: older, or no fusion stage) gets a note instead. Main thread only.
import * as THREE from 'three';
import { api } from './api.js';

const $ = (id) => document.getElementById(id);
const kinds = ['gyro', 'mag', 'accel'];
const names = { gyro: 'gyroscope', mag: 'magnetometer', accel: 'accelerometer' };
const poses = ['+x', '-x', '+y', '-y', '+z', '-z'];
const running_states = ['waiting_for_rest', 'collecting'];
const state_words = { waiting_for_rest: 'waiting for rest', collecting: 'collecting', done: 'done', failed: 'failed' };
// The calibration fields each procedure sets (params.calibration of the fusion stage).
const fields = {
  gyro: ['gyro_offset', 'gyro_temperature_coeff', 'gyro_temperature_ref_c'],
  mag: ['mag_offset', 'mag_matrix'],
  accel: ['accel_offset', 'accel_matrix'],
};

const fmt = (v) => {
  if (typeof v === 'number') return Number.isInteger(v) ? String(v) : Number(v.toPrecision(3)).toString();
  if (Array.isArray(v)) return `[${v.map(fmt).join(', ')}]`;
  if (v && typeof v === 'object') return JSON.stringify(v);
  return String(v);
};

// Whether a part holds no correction: zero offsets and identity matrices.
function is_neutral(name, v) {
  if (v === undefined || v === null) return true;
  const flat = Array.isArray(v) ? v.flat() : [v];
  if (name.endsWith('_matrix')) return flat.every((x, i) => Math.abs(x - (i % 4 === 0 ? 1 : 0)) < 1e-12);
  if (name.endsWith('_ref_c')) return true;  // a reference, no correction by itself
  return flat.every((x) => x === 0);
}

// The magnetometer's direction bins on a unit sphere (sensor axes, z up), a dot each, filled as
// they get samples; drawn on its own canvas, turning slowly while a procedure collects.
class coverage_sphere {
  constructor(canvas) {
    this.canvas_ = canvas;
    this.renderer_ = null;
    this.dots_ = null;
    this.count_ = 0;
    this.dirty_ = false;
    this.spin_ = false;
    this.last_ = 0;
  }

  init_() {
    this.renderer_ = new THREE.WebGLRenderer({ canvas: this.canvas_, antialias: true, alpha: true });
    this.renderer_.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer_.setSize(this.canvas_.clientWidth || 170, this.canvas_.clientHeight || 170, false);
    this.scene_ = new THREE.Scene();
    this.camera_ = new THREE.PerspectiveCamera(32, 1, 0.1, 20);
    this.camera_.up.set(0, 0, 1);
    this.camera_.position.set(3.2, 2.2, 2.0);
    this.camera_.lookAt(0, 0, 0);
    this.group_ = new THREE.Group();
    this.scene_.add(this.group_);
    // an opaque ball just inside the dots hides the far side's; a few meridians and parallels
    this.group_.add(new THREE.Mesh(new THREE.SphereGeometry(0.97, 32, 16), new THREE.MeshBasicMaterial({ color: 0xeef1f5 })));
    const grid = new THREE.LineSegments(new THREE.WireframeGeometry(new THREE.SphereGeometry(0.975, 12, 6)),
      new THREE.LineBasicMaterial({ color: 0xc9d1dc }));
    grid.rotation.x = Math.PI / 2;  // the poles on z
    this.group_.add(grid);
    const axis = (to, colour) => {
      const g = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(0, 0, 0), new THREE.Vector3(...to)]);
      this.group_.add(new THREE.Line(g, new THREE.LineBasicMaterial({ color: colour })));
    };
    axis([1.35, 0, 0], 0xd9534f);
    axis([0, 1.35, 0], 0x2e9e5b);
    axis([0, 0, 1.35], 0x4a7bd0);
  }

  // directions: unit vectors [[x, y, z]]; counts: samples per bin.
  set_bins(directions, counts) {
    if (!Array.isArray(directions) || !directions.length) return;
    if (!this.renderer_) this.init_();
    if (!this.dots_ || this.count_ !== directions.length) {
      if (this.dots_) { this.group_.remove(this.dots_); this.dots_.geometry.dispose(); }
      this.dots_ = new THREE.InstancedMesh(new THREE.SphereGeometry(0.09, 10, 8), new THREE.MeshBasicMaterial({ color: 0xffffff }), directions.length);
      const m = new THREE.Matrix4();
      directions.forEach((d, i) => this.dots_.setMatrixAt(i, m.makeTranslation(d[0], d[1], d[2])));
      this.group_.add(this.dots_);
      this.count_ = directions.length;
    }
    const empty = new THREE.Color(0xc3cad6), few = new THREE.Color(0x9fd9b5), full = new THREE.Color(0x1f7a45);
    const most = Math.max(1, ...(counts || []));
    const c = new THREE.Color();
    for (let i = 0; i < this.count_; i++) {
      const n = (counts && counts[i]) || 0;
      if (n > 0) c.copy(few).lerp(full, Math.min(1, n / Math.max(3, most)));
      else c.copy(empty);
      this.dots_.setColorAt(i, c);
    }
    this.dots_.instanceColor.needsUpdate = true;
    this.dirty_ = true;
  }

  set_spinning(on) { this.spin_ = on; }

  // From the page's animation loop: renders when something changed, or about 15 times a second
  // while it turns.
  draw(now) {
    if (!this.renderer_ || !(this.dirty_ || (this.spin_ && now - this.last_ > 66))) return;
    if (this.spin_ && this.last_) this.group_.rotation.z += Math.min(now - this.last_, 200) * 0.0004;
    this.last_ = now;
    this.dirty_ = false;
    this.renderer_.render(this.scene_, this.camera_);
  }
}

export class calibration_panel {
  constructor() {
    this.visible_ = false;
    this.available_ = true;  // the routes answer (false after a 404)
    this.timer_ = null;
    this.data = null;        // the latest GET /api/calibration
    this.results_ = {};      // kind -> the latest result this page got from stop
    this.was_running_ = null; // the kind that ran at the last look
    this.sphere_ = new coverage_sphere($('cal-sphere'));
  }

  init() {
    for (const kind of kinds) {
      $(`cal-${kind}-start`).addEventListener('click', () => this.start_(kind));
      $(`cal-${kind}-reset`).addEventListener('click', () => this.reset_(kind));
    }
    $('cal-stop').addEventListener('click', () => this.stop_());
  }

  card_(kind) { return document.querySelector(`.cal-card[data-kind="${kind}"]`); }

  set_visible(visible) {
    if (visible === this.visible_) return;
    this.visible_ = visible;
    clearTimeout(this.timer_);
    if (visible) {
      this.available_ = true;
      this.poll_();
    }
  }

  get running() {
    const p = this.data && this.data.procedure;
    return !!(p && running_states.includes(p.state));
  }

  async poll_() {
    clearTimeout(this.timer_);
    await this.refresh();
    if (this.visible_ && this.available_) this.timer_ = setTimeout(() => this.poll_(), this.running ? 250 : 2000);
  }

  async refresh() {
    try {
      this.show_(await api('GET', '/api/calibration'));
    } catch (e) {
      if (e.status === 404) {
        this.available_ = false;
        this.note_('This daemon has no calibration routes: it is older, or its pipeline has no fusion stage.');
      } else {
        $('cal-state').textContent = `Calibration state not read: ${e.message}`;
      }
    }
  }

  note_(text) {
    $('cal-note').textContent = text;
    $('cal-note').hidden = false;
    $('cal-body').hidden = true;
  }

  show_(data) {
    this.data = data || {};
    $('cal-note').hidden = true;
    $('cal-body').hidden = false;
    const p = this.data.procedure || null;
    const last = this.data.last || {};
    for (const kind of kinds) {
      const card = this.card_(kind);
      const mine = p && p.kind === kind ? p : null;
      card.dataset.state = mine ? mine.state : '';
      this.show_run_(card, mine);
      if (kind === 'mag') this.show_coverage_(card, mine);
      if (kind === 'accel') this.show_poses_(card, mine);
      const collecting = mine && running_states.includes(mine.state);
      this.show_result_(card, kind, collecting ? null : last[kind] || this.results_[kind] || null);
      this.show_now_(card, kind, this.data.calibration || {});
      card.querySelector('[data-action="start"]').disabled = this.running;
    }
    const stop = $('cal-stop');
    if (!this.running) $('cal-controls').prepend(stop);
    stop.disabled = !this.running;
    stop.textContent = this.running && p.kind === 'mag' ? 'Finish now (fit what it has)' : 'Stop';
    if (this.running) {
      $('cal-state').textContent = `${names[p.kind]} calibration ${state_words[p.state] || p.state}`;
      this.was_running_ = p.kind;
    } else if (this.was_running_) {
      // finished by itself (or elsewhere): say how
      const kind = this.was_running_, r = last[kind];
      this.was_running_ = null;
      $('cal-state').textContent = !r ? `${names[kind]} calibration ended`
        : r.ok && r.applied ? `${names[kind]} calibration finished and applied` : `${names[kind]} calibration finished, not applied`;
    }
    window.marionette.calibration = this.data;
  }

  show_run_(card, p) {
    const box = card.querySelector('.cal-run');
    box.hidden = !p;
    if (!p) return;
    const stop = $('cal-stop');
    // The magnetometer's bar is the sphere's coverage; its progress is the coverage over what a
    // fit needs (1: Finish now would fit).
    const mag = Number.isFinite(p.coverage);
    const bar = document.createElement('progress');
    bar.max = 1;
    bar.value = mag ? p.coverage : Number.isFinite(p.progress) ? p.progress : 0;
    bar.setAttribute('aria-label', `${names[p.kind]} calibration progress`);
    const line = document.createElement('span');
    line.className = 'cal-message';
    let numbers = Number.isFinite(p.progress) ? ` ${Math.round(p.progress * 100)} %` : '';
    if (mag) numbers = `, coverage ${Math.round(p.coverage * 100)} %` + (p.progress >= 1 ? ' (enough to fit)' : Number.isFinite(p.progress) ? ` (${Math.round(p.progress * 100)} % of what a fit needs)` : '');
    line.textContent = `${state_words[p.state] || p.state}${numbers}${p.message ? `: ${p.message}` : ''}`;
    box.replaceChildren(bar, ' ', line);
    // the stop button goes with the procedure that runs
    if (running_states.includes(p.state)) box.append(stop);
  }

  show_coverage_(card, p) {
    const box = card.querySelector('.cal-sphere-box');
    if (p && Array.isArray(p.bin_directions) && p.bin_directions.length) {
      box.hidden = false;
      this.sphere_.set_bins(p.bin_directions, p.bins);
    }
    this.sphere_.set_spinning(!!(p && running_states.includes(p.state)));
  }

  show_poses_(card, p) {
    const list = card.querySelector('.cal-poses');
    if (!p || !p.poses) { if (!p) list.hidden = true; return; }
    list.hidden = false;
    list.replaceChildren(...poses.map((pose) => {
      const li = document.createElement('li');
      const done = !!p.poses[pose];
      li.dataset.pose = pose;
      li.className = done ? 'done' : '';
      li.textContent = `${done ? '✓' : '○'} ${pose} up`;
      return li;
    }));
  }

  show_result_(card, kind, r) {
    const box = card.querySelector('.cal-result');
    box.replaceChildren();
    delete box.dataset.ok;
    delete box.dataset.applied;
    if (!r) return;
    box.dataset.ok = String(!!r.ok);
    box.dataset.applied = String(!!r.applied);
    const head = document.createElement('b');
    if (r.ok && r.applied) { head.textContent = 'Applied.'; box.className = 'cal-result good'; }
    else if (r.ok) { head.textContent = `Measured, not applied${r.reason ? `: ${r.reason}` : ''}.`; box.className = 'cal-result warn'; }
    else { head.textContent = `Refused: ${r.reason || 'no reason given'}.`; box.className = 'cal-result bad'; }
    const quality = Object.entries(r.quality || {}).filter(([, v]) => v !== null && typeof v !== 'object').map(([k, v]) => `${k} ${fmt(v)}`);
    box.append(head, quality.length ? ` Quality: ${quality.join(', ')}.` : '');
  }

  show_now_(card, kind, calibration) {
    const parts = fields[kind].filter((f) => f in calibration).map((f) => `${f} ${fmt(calibration[f])}`);
    const neutral = fields[kind].every((f) => is_neutral(f, calibration[f]));
    const box = card.querySelector('.cal-now');
    box.dataset.neutral = String(neutral);
    box.textContent = neutral ? 'Now: none (raw readings are used as they are).' : `Now: ${parts.join('; ')}`;
  }

  async start_(kind) {
    const body = {};
    if (kind === 'gyro') {
      const s = Number($('cal-gyro-seconds').value);
      if (Number.isFinite(s) && s > 0) body.seconds = s;
    }
    delete this.results_[kind];
    try {
      const r = await api('POST', `/api/calibration/${kind}`, body);
      $('cal-state').textContent = `${names[kind]} calibration started`;
      if (r && r.procedure) this.show_({ ...(this.data || {}), procedure: r.procedure });
    } catch (e) {
      // 409: another one runs (its kind is the detail)
      $('cal-state').textContent = e.status === 409 ? `Not started: the ${names[e.detail] || e.detail || 'other'} calibration is running; stop it first`
        : `Not started: ${e.message}`;
    }
    this.poll_();
  }

  async stop_() {
    try {
      const r = await api('POST', '/api/calibration/stop', {});
      this.was_running_ = null;  // the answer says how it ended
      if (r && r.result) {
        this.results_[r.result.kind] = r.result;
        $('cal-state').textContent = `${names[r.result.kind] || r.result.kind} calibration finished`;
      } else if (r && r.cancelled) {
        $('cal-state').textContent = `${names[r.cancelled] || r.cancelled} calibration cancelled`;
      }
    } catch (e) {
      $('cal-state').textContent = e.status === 409 ? 'Nothing to stop: no calibration is running' : `Not stopped: ${e.message}`;
    }
    this.poll_();
  }

  async reset_(kind) {
    try {
      const r = await api('DELETE', `/api/calibration/${kind}`);
      delete this.results_[kind];
      $('cal-state').textContent = `${names[kind]} calibration reset: raw readings are used as they are`;
      if (r && r.calibration) this.show_({ ...(this.data || {}), calibration: r.calibration });
    } catch (e) {
      $('cal-state').textContent = `Not reset: ${e.message}`;
    }
    this.poll_();
  }

  draw(now) {
    if (this.visible_) this.sphere_.draw(now);
  }
}
