// The live gesture view: the event log (partial, recognized with class, distance and variation
// features, rejected) and the nearest templates' distances against their thresholds. Main thread.

const fmt = (v, digits = 2) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : v.toFixed(digits));

export class gesture_panel {
  constructor(log, candidates) {
    this.log_ = log;
    this.candidates_ = candidates;
    this.last_partial_ = null;
  }

  add(e) {
    if (e.event === 'partial') {
      // one line per segment, updated as it goes
      if (this.last_partial_ && this.last_partial_.dataset.start === String(e.start_t)) {
        this.last_partial_.textContent = this.describe_(e);
      } else {
        this.last_partial_ = this.add_line_(e);
        this.last_partial_.dataset.start = String(e.start_t);
      }
    } else if (e.event === 'recognized' || e.event === 'rejected') {
      this.add_line_(e);
      this.show_candidates_(e.candidates || []);
    } else if (e.event === 'start') {
      this.add_line_(e);
    }
    while (this.log_.children.length > 60) this.log_.lastChild.remove();
  }

  describe_(e) {
    const t = `t ${fmt(e.t, 2)} s`;
    const f = e.features || {};
    switch (e.event) {
      case 'start': return `${t}  segment started`;
      case 'partial': return `${t}  partial: ${e.name} (${Math.round((e.progress ?? 0) * 100)} %, distance ${fmt(e.distance)})`;
      case 'recognized':
        return `${t}  recognized ${e.name}: distance ${fmt(e.distance)} ≤ ${fmt(e.threshold)}; speed ${fmt(f.speed)}, ` +
          `duration ${fmt(f.duration)} s, amplitude ${fmt(f.amplitude)}, orientation [${(f.orientation || []).map((v) => fmt(v)).join(', ')}]`;
      case 'rejected': {
        const c = (e.candidates || [])[0];
        return `${t}  rejected${c ? `: nearest ${c.name} ${fmt(c.distance)} > ${fmt(c.threshold)}` : ''}`;
      }
      default: return `${t}  ${e.event}`;
    }
  }

  add_line_(e) {
    const li = document.createElement('li');
    li.className = e.event;
    li.textContent = this.describe_(e);
    this.log_.prepend(li);
    return li;
  }

  show_candidates_(candidates) {
    this.candidates_.replaceChildren();
    if (!candidates.length) {
      this.candidates_.textContent = 'no templates matched';
      return;
    }
    const scale = Math.max(...candidates.map((c) => Math.max(c.distance ?? 0, c.threshold ?? 0))) * 1.15 || 1;
    for (const c of candidates) {
      const row = document.createElement('div');
      row.className = 'cand';
      const name = document.createElement('span');
      name.textContent = c.name;
      const bar = document.createElement('div');
      bar.className = 'bar';
      const fill = document.createElement('span');
      fill.style.width = `${(100 * (c.distance ?? 0)) / scale}%`;
      if (c.distance > c.threshold) fill.className = 'over';
      const mark = document.createElement('i');
      mark.style.left = `${(100 * (c.threshold ?? 0)) / scale}%`;
      mark.title = 'threshold';
      bar.append(fill, mark);
      const value = document.createElement('span');
      value.textContent = `${fmt(c.distance)} / ${fmt(c.threshold)}`;
      row.append(name, bar, value);
      this.candidates_.append(row);
    }
  }
}
