// One line over the avatar that says what just happened and why: a gesture recognized and the
// motion it plays (with the speed and amplitude the mapping takes from it), one recognized early,
// an unknown gesture rejected, motion that is no gesture, and live puppetry. Built from the gesture
// events, the mappings and the hand's motion. Main thread.

const fixed = (v, digits = 2) => (Number.isFinite(v) ? v.toFixed(digits) : '–');

// "1.6x faster" / "1.3x slower" / "" (about the template's pace).
function pace(speed) {
  if (!Number.isFinite(speed) || Math.abs(speed - 1) < 0.05) return 'at its template\'s pace';
  return speed > 1 ? `${speed.toFixed(1)}x faster` : `${(1 / speed).toFixed(1)}x slower`;
}

// "leftArm" -> "left arm"
const words = (name) => name.replace(/([a-z])([A-Z])/g, '$1 $2').toLowerCase();

export class narrator {
  // `element` shows the line; `mappings()` gives the synthesizer's mappings as the page has them,
  // or null while it does not know them yet.
  constructor(element, { mappings }) {
    this.element_ = element;
    this.mappings_ = mappings;
    this.segment_ = null;      // the gesture in progress: {start_t, early: {name, t, progress}}
    this.turn_dps_ = 0;        // the hand's angular rate, smoothed over about 0.5 s
    this.last_motion_t_ = null;
    this.said_at_ = -Infinity; // sensor time of the last gesture verdict told
    this.kind = '';            // what the line tells: recognized, early, rejected, no-gesture, puppetry
    this.line = '';
    this.history = [];         // the latest lines told, oldest first: [{kind, line, t}]
    this.untold_ = null;       // a recognition told before the mappings were known
  }

  gesture_mapping_(name) {
    return (this.mappings_() || []).find((m) => (m.mode || 'gesture') === 'gesture' && m.gesture === name);
  }

  puppet_mapping_() {
    return (this.mappings_() || []).find((m) => m.mode === 'puppetry');
  }

  say_(kind, line, t) {
    this.kind = kind;
    this.line = line;
    this.element_.textContent = line;
    this.element_.dataset.kind = kind;
    this.history.push({ kind, line, t });
    if (this.history.length > 40) this.history.shift();
  }

  on_gesture(e) {
    if (e.event === 'start') {
      this.segment_ = { start_t: e.start_t, early: null };
    } else if (e.event === 'partial') {
      this.on_partial_(e);
    } else if (e.event === 'recognized') {
      this.on_recognized_(e);
    } else if (e.event === 'rejected') {
      this.on_rejected_(e);
    }
  }

  // A prefix already within its class's threshold: the mapped motion starts before the stroke ends.
  on_partial_(e) {
    const seg = this.segment_;
    if (!seg || seg.early || !(e.distance <= e.threshold)) return;
    const m = this.gesture_mapping_(e.name);
    if (!m) return;
    seg.early = { name: e.name, t: e.t, progress: e.progress };
    this.say_('early', `${e.name}? ${Math.round((e.progress ?? 0) * 100)} % of its template matched so far ` +
      `(distance ${fixed(e.distance)} ≤ ${fixed(e.threshold)}): its ${m.clip} starts early`, e.t);
  }

  on_recognized_(e) {
    const early = this.segment_ && this.segment_.early && this.segment_.early.name === e.name ? this.segment_.early : null;
    this.segment_ = null;
    this.said_at_ = e.t;
    // Told before the page knew the mappings: told again, with its motion, once it does.
    this.untold_ = this.mappings_() === null ? { e, early } : null;
    this.tell_recognized_(e, early);
  }

  // The page has the mappings now (main.js calls this after loading them).
  mappings_known() {
    if (!this.untold_ || this.mappings_() === null || this.kind !== 'recognized') return;
    const { e, early } = this.untold_;
    this.untold_ = null;
    this.tell_recognized_(e, early);
  }

  tell_recognized_(e, early) {
    const f = e.features || {};
    const why = `distance ${fixed(e.distance)} ≤ threshold ${fixed(e.threshold)}`;
    const m = this.gesture_mapping_(e.name);
    if (!m) {
      const known = this.mappings_() !== null;
      this.say_('recognized', `${e.name} recognized (${why})${known ? '; no mapping plays a motion for it' : ''}`, e.t);
      return;
    }
    const mods = m.modulations || {};
    const style = [mods.speed !== false ? pace(f.speed) : null,
      mods.amplitude !== false && Number.isFinite(f.amplitude) ? `amplitude ${f.amplitude.toFixed(1)}x` : null].filter(Boolean);
    const motion = [m.clip, ...style].join(', ');
    if (early) {
      this.say_('early', `${e.name} recognized early, ${Math.max(0, e.end_t - early.t).toFixed(1)} s before the stroke ended: ` +
        `${motion} (${why})`, e.t);
    } else {
      this.say_('recognized', `${e.name} recognized: ${motion} (${why})`, e.t);
    }
  }

  on_rejected_(e) {
    const c = (e.candidates || [])[0];
    const early = this.segment_ && this.segment_.early;
    this.segment_ = null;
    this.said_at_ = e.t;
    const duration = Math.max(0, e.end_t - e.start_t);
    if (!c) {
      // the length guard found no template within a factor of this segment's length
      const puppet = this.kind === 'puppetry' ? 'puppetry, not a gesture' : 'not a gesture';
      this.say_('no-gesture', `${puppet}: ${duration.toFixed(1)} s of motion, no template of a similar length`, e.t);
      return;
    }
    this.say_('rejected', `rejected: an unknown gesture, nearest ${c.name} at distance ${fixed(c.distance)} > its threshold ` +
      `${fixed(c.threshold)}${early ? `; the early ${this.gesture_mapping_(early.name)?.clip ?? 'motion'} stops` : ''}`, e.t);
  }

  // Live puppetry: a puppetry mapping drives a bone from the hand all the time; the line says so
  // while the hand turns with no gesture verdict in the last 2 s of sensor time and no gesture
  // likely in progress.
  on_motion(m) {
    const g = m.gyro || [0, 0, 0];
    const dps = (Math.hypot(g[0], g[1], g[2]) * 180) / Math.PI;
    const dt = this.last_motion_t_ === null ? 0 : Math.min(Math.max(m.t - this.last_motion_t_, 0), 0.5);
    this.last_motion_t_ = m.t;
    const k = 1 - Math.exp(-dt / 0.5);
    this.turn_dps_ += k * (dps - this.turn_dps_);
    if (m.t < this.said_at_) this.said_at_ = -Infinity;  // a new timeline (a replay's next pass)
    const puppet = this.puppet_mapping_();
    if (!puppet || this.turn_dps_ < 30 || m.t - this.said_at_ < 2) return;
    // A gesture takes a few seconds: motion in its first 6 s may still be one.
    if (this.segment_ && (this.segment_.early || m.t - this.segment_.start_t < 6)) return;
    const joints = (puppet.joints || []).map(words).join(', ');
    const line = `live puppetry: the ${joints} follows the hand as it turns (${Math.round(this.turn_dps_ / 10) * 10}°/s); no gesture in it`;
    if (this.kind !== 'puppetry') this.say_('puppetry', line, m.t);
    else if (line !== this.line) { this.line = line; this.element_.textContent = line; }
  }
}
