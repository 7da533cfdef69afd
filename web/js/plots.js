// Live plots of the hand's motion (topic `motion`): gravity-free acceleration magnitude in g and
// angular-rate magnitude in deg/s over the last `window_s` seconds of sensor time, with the
// segmentation thresholds (paper eq 13 and 14), the current or last segment as a band and
// gesture events as marks; and of the sensor's raw channels (topic `imu`), x, y and z of each of
// gyro, accelerometer and magnetometer. Drawn on canvas from the animation loop. Main thread only.

const colours = { recognized: '#3ccf7a', rejected: '#ff5b4a', partial: '#e2b534', start: '#8aa0c0', end: '#8aa0c0' };
const axis_colours = ['#ff6b6b', '#5fd38d', '#5fa8ff'];  // x, y, z

// Sizes the canvas to its box (device pixels) and clears it; returns the context in CSS pixels.
function begin_canvas(canvas) {
  const ratio = window.devicePixelRatio || 1;
  const w = Math.max(1, Math.round(canvas.clientWidth * ratio)), h = Math.max(1, Math.round(canvas.clientHeight * ratio));
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  const cw = canvas.clientWidth, ch = canvas.clientHeight;
  ctx.fillStyle = '#10151e';
  ctx.fillRect(0, 0, cw, ch);
  ctx.font = '11px system-ui, sans-serif';
  return { ctx, cw, ch };
}

// One polyline of samples[k][key] (or of samples[k][key][axis]) against sensor time.
function trace(ctx, samples, t0, x, y, value) {
  ctx.beginPath();
  let first = true;
  for (const s of samples) {
    if (s.t < t0) continue;
    const v = value(s);
    if (!Number.isFinite(v)) { first = true; continue; }
    if (first) { ctx.moveTo(x(s.t), y(v)); first = false; } else ctx.lineTo(x(s.t), y(v));
  }
  ctx.stroke();
}

export class motion_plots {
  constructor(accel_canvas, gyro_canvas, { window_s = 8 } = {}) {
    this.window_s = window_s;
    this.channels_ = [
      { canvas: accel_canvas, label: '|linear accel| g', key: 'a', max: 1.5, threshold: 0.2, colour: '#5fa8ff' },
      { canvas: gyro_canvas, label: '|angular rate| °/s', key: 'w', max: 400, threshold: 20, colour: '#ff9f43' },
    ];
    this.samples_ = [];
    this.events_ = [];
    this.segment_ = null;  // {start, end|null}
    this.dirty_ = true;
  }

  set_thresholds(accel_g, gyro_dps) {
    if (Number.isFinite(accel_g)) this.channels_[0].threshold = accel_g;
    if (Number.isFinite(gyro_dps)) this.channels_[1].threshold = gyro_dps;
    this.dirty_ = true;
  }

  add_motion(m) {
    const la = m.linear_accel || [0, 0, 0];
    const g = m.gyro || [0, 0, 0];
    const last = this.samples_[this.samples_.length - 1];
    if (last && m.t < last.t - 1) this.reset();
    this.samples_.push({ t: m.t, a: Math.hypot(la[0], la[1], la[2]) / 9.80665, w: Math.hypot(g[0], g[1], g[2]) * 180 / Math.PI });
    const keep_from = m.t - this.window_s - 1;
    while (this.samples_.length && this.samples_[0].t < keep_from) this.samples_.shift();
    while (this.events_.length && this.events_[0].t < keep_from) this.events_.shift();
    this.dirty_ = true;
  }

  add_gesture(e) {
    if (e.event === 'start') this.segment_ = { start: e.start_t ?? e.t, end: null };
    else if (e.event === 'end' && this.segment_) this.segment_.end = e.end_t ?? e.t;
    if (e.event === 'recognized' || e.event === 'rejected' || (e.event === 'partial' && !this.events_.some((x) => x.kind === 'partial' && x.start === e.start_t)))
      this.events_.push({ t: e.t, kind: e.event, name: e.name, start: e.start_t });
    this.dirty_ = true;
  }

  reset() {
    this.samples_ = [];
    this.events_ = [];
    this.segment_ = null;
    this.dirty_ = true;
  }

  draw() {
    if (!this.dirty_) return;
    this.dirty_ = false;
    const now = this.samples_.length ? this.samples_[this.samples_.length - 1].t : 0;
    for (const ch of this.channels_) this.draw_channel_(ch, now);
  }

  draw_channel_(ch, now) {
    const { ctx, cw, ch: chh } = begin_canvas(ch.canvas);
    const t0 = now - this.window_s;
    const x = (t) => ((t - t0) / this.window_s) * cw;
    const peak = this.samples_.reduce((m, s) => Math.max(m, s[ch.key]), 0);
    const top = Math.max(ch.max, peak * 1.1, ch.threshold * 2);
    const y = (v) => chh - 4 - (v / top) * (chh - 18);
    if (this.segment_) {
      const end = this.segment_.end ?? now;
      ctx.fillStyle = 'rgba(180,190,210,0.18)';
      ctx.fillRect(x(this.segment_.start), 0, x(end) - x(this.segment_.start), chh);
    }
    ctx.strokeStyle = '#e6e6e6';
    ctx.setLineDash([5, 4]);
    ctx.beginPath();
    ctx.moveTo(0, y(ch.threshold));
    ctx.lineTo(cw, y(ch.threshold));
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.strokeStyle = ch.colour;
    ctx.lineWidth = 1.5;
    trace(ctx, this.samples_, t0, x, y, (s) => s[ch.key]);
    for (const e of this.events_) {
      if (e.t < t0) continue;
      ctx.strokeStyle = ctx.fillStyle = colours[e.kind] || '#fff';
      ctx.beginPath();
      ctx.moveTo(x(e.t), 12);
      ctx.lineTo(x(e.t), chh);
      ctx.stroke();
      if (ch.key === 'a') ctx.fillText(`${e.kind === 'partial' ? '…' : ''}${e.name ?? e.kind}`, x(e.t) + 3, 24);
    }
    ctx.fillStyle = '#c8d0dc';
    ctx.fillText(`${ch.label}   threshold ${ch.threshold}`, 6, 12);
  }
}

// The raw samples of the sensor (topic `imu`) as the sensor stage emits them: one plot per sensor
// (gyro rad/s, accel m/s², mag µT), its x, y and z over the last `window_s` seconds of sensor
// time, scaled to what the window holds (at least `span` either side of zero). A sample without a
// magnetometer (null or NaN) leaves a gap.
export class imu_plots {
  constructor(gyro_canvas, accel_canvas, mag_canvas, { window_s = 8 } = {}) {
    this.window_s = window_s;
    this.channels_ = [
      { canvas: gyro_canvas, label: 'gyro rad/s', key: 'gyro', span: 1 },
      { canvas: accel_canvas, label: 'accel m/s²', key: 'accel', span: 10 },
      { canvas: mag_canvas, label: 'mag µT', key: 'mag', span: 50 },
    ];
    this.samples_ = [];
    this.dirty_ = true;
  }

  add_imu(m) {
    const last = this.samples_[this.samples_.length - 1];
    if (last && m.t < last.t - 1) this.reset();
    const vec = (v) => (Array.isArray(v) && v.length === 3 ? v.map((c) => (c === null ? NaN : c)) : [NaN, NaN, NaN]);
    this.samples_.push({ t: m.t, gyro: vec(m.gyro), accel: vec(m.accel), mag: vec(m.mag) });
    const keep_from = m.t - this.window_s - 1;
    while (this.samples_.length && this.samples_[0].t < keep_from) this.samples_.shift();
    this.dirty_ = true;
  }

  reset() {
    this.samples_ = [];
    this.dirty_ = true;
  }

  get count() { return this.samples_.length; }

  draw() {
    if (!this.dirty_) return;
    this.dirty_ = false;
    const now = this.samples_.length ? this.samples_[this.samples_.length - 1].t : 0;
    for (const ch of this.channels_) this.draw_channel_(ch, now);
  }

  draw_channel_(ch, now) {
    const { ctx, cw, ch: h } = begin_canvas(ch.canvas);
    const t0 = now - this.window_s;
    const x = (t) => ((t - t0) / this.window_s) * cw;
    let peak = 0;
    for (const s of this.samples_)
      for (const v of s[ch.key]) if (Number.isFinite(v)) peak = Math.max(peak, Math.abs(v));
    const top = Math.max(ch.span, peak * 1.1);
    const mid = 8 + (h - 12) / 2;
    const y = (v) => mid - (v / top) * ((h - 12) / 2);
    ctx.strokeStyle = '#3a4456';
    ctx.beginPath();
    ctx.moveTo(0, mid);
    ctx.lineTo(cw, mid);
    ctx.stroke();
    ctx.lineWidth = 1.2;
    for (let axis = 0; axis < 3; axis++) {
      ctx.strokeStyle = axis_colours[axis];
      trace(ctx, this.samples_, t0, x, y, (s) => s[ch.key][axis]);
    }
    const last = this.samples_[this.samples_.length - 1];
    const values = last ? last[ch.key] : null;
    ctx.fillStyle = '#c8d0dc';
    ctx.fillText(`${ch.label}   ±${top.toPrecision(2)}`, 6, 12);
    if (values && !values.some(Number.isFinite)) {
      ctx.fillText('none in the samples', cw / 2 - 50, mid - 4);
      return;
    }
    ['x', 'y', 'z'].forEach((name, axis) => {
      ctx.fillStyle = axis_colours[axis];
      const v = values ? values[axis] : NaN;
      ctx.fillText(`${name} ${Number.isFinite(v) ? v.toFixed(2) : '–'}`, cw - 190 + axis * 62, 12);
    });
  }
}
