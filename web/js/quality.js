// Adaptive rendering quality: ordered levels, each cheaper than the one before, and a controller
// fed the page's own animation-frame times that steps down until the page holds `min_fps` and back
// up when there is headroom. No DOM here: main.js applies a level to the scene, and tests feed the
// controller synthetic frame times in node.

// pixel_ratio caps the device's; antialias (MSAA) needs a new WebGL context; cheap: Lambert in place
// of standard (PBR) materials; plot_hz: redraw the plots at most this often (0: every frame).
// What each step saves was measured in headless Chromium with software rendering (web/README.md).
export const levels = [
  { name: 'high', pixel_ratio: 2, antialias: true, shadows: true, fog: true, cheap: false, plot_hz: 0 },
  { name: 'medium', pixel_ratio: 0.75, antialias: false, shadows: true, fog: true, cheap: true, plot_hz: 0 },
  { name: 'low', pixel_ratio: 0.5, antialias: false, shadows: false, fog: false, cheap: true, plot_hz: 0 },
  { name: 'lowest', pixel_ratio: 0.35, antialias: false, shadows: false, fog: false, cheap: true, plot_hz: 10 },
];

export const level_named = (name) => levels.find((l) => l.name === name) || null;

export class quality_controller {
  // start: the first level's name; pinned: never change it. on_change(level, from) is called when
  // the controller moves (not for the start level).
  constructor({ start = 'high', pinned = false, min_fps = 30, on_change = () => {} } = {}) {
    this.index_ = Math.max(0, levels.findIndex((l) => l.name === start));
    this.pinned = pinned;
    this.min_fps = min_fps;
    // headroom shows only as running at the display's rate (vsync caps rAF): 57 on a 60 Hz display
    this.up_fps = min_fps * 1.9;
    this.down_windows = 2;         // consecutive slow windows before a step down
    this.up_windows = 5;           // consecutive fast windows (about 5 s) before a step up
    this.fail_s = 10;              // a level left downwards this soon after stepping up to it failed
    this.on_change = on_change;
    this.changes = 0;
    this.history = [];             // the last moves, {t, from, to, fps}
    this.fps = 0;                  // the last complete window's rate
    this.slow_ = 0;
    this.fast_ = 0;
    this.skip_ = 1;                // windows to ignore: the first (page load) and the one after a move
    this.window_start_ = null;
    this.frames_ = 0;
    this.last_ = null;
    this.up_at_ = -Infinity;       // when we last stepped up, ms
    this.blocked_until_ = levels.map(() => -Infinity);
    this.backoff_s_ = levels.map(() => 15);
  }

  get level() { return levels[this.index_]; }

  // One animation frame at time `now` (ms, requestAnimationFrame's timestamp).
  frame(now) {
    // a hidden tab throttles rAF: a long gap starts a new window rather than counting as slow
    if (this.last_ !== null && now - this.last_ > 1000) this.window_start_ = null;
    this.last_ = now;
    if (this.window_start_ === null) { this.window_start_ = now; this.frames_ = 0; return; }
    this.frames_ += 1;
    const elapsed = now - this.window_start_;
    if (elapsed < 1000) return;
    this.fps = (this.frames_ * 1000) / elapsed;
    this.window_start_ = now;
    this.frames_ = 0;
    this.window_(this.fps, now);
  }

  // The decision at the end of one window of about 1 s at `fps`.
  window_(fps, now) {
    if (this.pinned) return;
    if (this.skip_ > 0) { this.skip_ -= 1; return; }
    this.slow_ = fps < this.min_fps ? this.slow_ + 1 : 0;
    this.fast_ = fps >= this.up_fps ? this.fast_ + 1 : 0;
    // far below the target one window is enough: no need to wait through another slow second
    if (this.index_ < levels.length - 1 && (this.slow_ >= this.down_windows || fps < this.min_fps / 2)) {
      if (now - this.up_at_ < this.fail_s * 1000) {
        // the step up did not hold: do not try this level again for a while, longer each time
        this.blocked_until_[this.index_] = now + this.backoff_s_[this.index_] * 1000;
        this.backoff_s_[this.index_] = Math.min(this.backoff_s_[this.index_] * 2, 600);
      }
      this.move_(this.index_ + 1, fps, now);
    } else if (this.index_ > 0 && this.fast_ >= this.up_windows && now >= this.blocked_until_[this.index_ - 1]) {
      this.up_at_ = now;
      this.move_(this.index_ - 1, fps, now);
    }
  }

  move_(index, fps, now) {
    const from = this.level;
    this.index_ = index;
    this.slow_ = this.fast_ = 0;
    this.skip_ = 1;  // the next window has the move's own cost (shaders, a new context) in it
    this.changes += 1;
    this.history.push({ t: Math.round(now), from: from.name, to: this.level.name, fps: Math.round(fps * 10) / 10 });
    if (this.history.length > 20) this.history.shift();
    this.on_change(this.level, from);
  }

  // For window.marionette and the header.
  state() {
    return { level: this.level.name, pinned: this.pinned, changes: this.changes, fps: this.fps, history: this.history };
  }
}
