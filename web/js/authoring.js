// Authoring panels over REST: templates (list, record, their examples against the threshold,
// rename, delete), mappings (create, edit, delete, with joint groups picked on a body diagram)
// and the clip library (list, preview, upload, delete). Every API error is shown to the user.
// Main thread only.
import { api, guarded, show_error } from './api.js';

const $ = (id) => document.getElementById(id);
const enc = encodeURIComponent;

function button(label, action) {
  const b = document.createElement('button');
  b.type = 'button';
  b.textContent = label;
  b.addEventListener('click', action);
  return b;
}

function cells(tr, values) {
  for (const v of values) {
    const td = document.createElement('td');
    if (v instanceof Node) td.append(v); else td.textContent = v ?? '–';
    tr.append(td);
  }
}

export class authoring {
  // preview(clip name): plays a clip on the avatar
  constructor({ preview } = {}) {
    this.preview_ = preview || (() => {});
    this.templates = [];
    this.mappings = [];
    this.mappings_loaded = false;  // until the first GET /api/mappings answered
    this.clips = [];
    this.groups = {};
    this.editing_ = null;  // id of the mapping in the form, or null for a new one
    this.open_ = new Set();  // templates whose examples are shown
  }

  async init() {
    $('tpl-refresh').addEventListener('click', () => this.refresh_templates());
    $('tpl-record').addEventListener('click', () => this.record_());
    $('tpl-stop').addEventListener('click', () => this.stop_recording_());
    $('map-form').addEventListener('submit', (ev) => { ev.preventDefault(); this.save_mapping_(); });
    $('map-new').addEventListener('click', () => this.fill_form_(null));
    $('map-alpha').addEventListener('input', () => { $('map-alpha-value').textContent = $('map-alpha').value; });
    $('map-joints').addEventListener('input', () => this.paint_diagram_());
    for (const part of document.querySelectorAll('#body-diagram [data-group]'))
      part.addEventListener('click', () => this.toggle_group_(part.dataset.group));
    $('clip-upload').addEventListener('click', () => this.upload_clip_());
    $('map-clip-preview').addEventListener('click', () => this.preview_($('map-clip').value));
    await guarded('skeleton', async () => {
      const s = await api('GET', '/api/skeleton');
      const select = $('mod-orientation');
      for (const b of s.bones || []) select.append(new Option(b.name, b.name));
    });
    await Promise.all([this.refresh_templates(), this.refresh_mappings(), this.refresh_clips()]);
    this.paint_diagram_();
  }

  // Bones of a joints list (groups expanded).
  bones_of(joints) {
    return (joints || []).flatMap((j) => this.groups[j] || [j]);
  }

  // --- templates -----------------------------------------------------------------------------

  async refresh_templates() {
    await guarded('templates', async () => {
      const data = await api('GET', '/api/templates');
      this.templates = data.templates || [];
      const body = $('tpl-table').querySelector('tbody');
      body.replaceChildren();
      for (const t of this.templates) {
        const tr = document.createElement('tr');
        tr.dataset.name = t.name;
        const actions = document.createElement('span');
        const toggle = button(this.open_.has(t.name) ? 'Hide examples' : 'Examples', () => this.toggle_examples_(t.name));
        toggle.setAttribute('aria-expanded', String(this.open_.has(t.name)));
        actions.append(toggle, ' ', button('Rename', () => this.rename_template_(t.name)), ' ',
                       button('Delete', () => this.delete_template_(t.name)));
        const adapted = (t.adapted_examples || []).length;
        const count = adapted ? `${t.example_count} (${adapted} adapted)` : String(t.example_count);
        cells(tr, [t.name, count, Number.isFinite(t.threshold) ? t.threshold.toFixed(2) : '–', actions]);
        body.append(tr);
        if (this.open_.has(t.name)) body.append(this.examples_row_(t));
      }
      const list = $('map-gesture-list');
      list.replaceChildren(...this.templates.map((t) => new Option(t.name, t.name)));
    });
  }

  toggle_examples_(name) {
    if (this.open_.has(name)) this.open_.delete(name); else this.open_.add(name);
    return this.refresh_templates();
  }

  // A row under a template listing its examples: which are templates, and each of the user's own
  // examples' distance to its nearest other template against the class's threshold (what the
  // recognizer learned).
  examples_row_(t) {
    const tr = document.createElement('tr');
    tr.className = 'examples';
    tr.dataset.examplesOf = t.name;
    const td = document.createElement('td');
    td.colSpan = 4;
    const list = document.createElement('ol');
    list.className = 'example-list';
    list.setAttribute('aria-label', `examples of ${t.name}`);
    // the threshold's evidence: each of the user's own examples against its nearest other template
    const by_example = t.example_distances || {};
    const scale = Math.max(t.threshold || 0, ...Object.values(by_example)) * 1.1 || 1;
    for (const id of t.examples || []) {
      const li = document.createElement('li');
      li.dataset.example = id;
      const is_template = (t.templates || []).includes(id);
      const d = by_example[id] ?? null;
      // adapted: kept by template adaptation from a recognition, not recorded by the user
      const marks = [is_template && 'template', (t.adapted_examples || []).includes(id) && 'adapted'].filter(Boolean);
      const label = document.createElement('span');
      label.textContent = marks.length ? `${id} (${marks.join(', ')})` : id;
      li.append(label);
      if (d != null) {
        const bar = document.createElement('span');
        bar.className = `bar ${d <= t.threshold ? 'within' : 'beyond'}`;
        bar.style.width = `${Math.round((d / scale) * 100)}%`;
        const track = document.createElement('span');
        track.className = 'track';
        const mark = document.createElement('span');
        mark.className = 'threshold';
        mark.style.left = `${Math.round(((t.threshold || 0) / scale) * 100)}%`;
        track.append(bar, mark);
        const value = document.createElement('span');
        value.textContent = `distance ${d.toFixed(2)} ${d <= t.threshold ? '≤' : '>'} ${Number(t.threshold).toFixed(2)}`;
        li.append(track, value);
      }
      list.append(li);
    }
    const rule = document.createElement('p');
    rule.className = 'hint';
    rule.textContent = `threshold ${Number.isFinite(t.threshold) ? t.threshold.toFixed(2) : '–'} (rule: ${t.threshold_rule}); bars: each own example's distance to its nearest other template`;
    td.append(list, rule);
    tr.append(td);
    return tr;
  }

  async record_() {
    const name = $('tpl-name').value.trim();
    const mode = $('tpl-mode').value;
    await guarded('record', async () => {
      await api('POST', '/api/recordings', { template: name, mode });
      $('tpl-recording-state').textContent = mode === 'next' ? `recording the next gesture into “${name}”…` : `recording into “${name}” until stopped…`;
      if (mode === 'next') this.watch_recording_(name);
    });
  }

  // Polls until the class gains an example (the next finished gesture was taken).
  watch_recording_(name) {
    const before = (this.templates.find((t) => t.name === name) || { example_count: 0 }).example_count;
    const started = Date.now();
    const poll = async () => {
      await this.refresh_templates();
      const now = (this.templates.find((t) => t.name === name) || { example_count: 0 }).example_count;
      if (now > before) {
        $('tpl-recording-state').textContent = `“${name}” has ${now} example(s)`;
        if (!this.open_.has(name)) await this.toggle_examples_(name);  // show what was learned
        return;
      }
      if (Date.now() - started < 60000) setTimeout(poll, 700);
    };
    setTimeout(poll, 700);
  }

  async stop_recording_() {
    await guarded('stop recording', async () => {
      const r = await api('POST', '/api/recordings/stop');
      $('tpl-recording-state').textContent = r && r.stopped ? `stopped (${r.stopped})` : 'stopped';
      await this.refresh_templates();
    });
  }

  async rename_template_(name) {
    const to = prompt(`New name for “${name}”`, name);
    if (!to || to === name) return;
    await guarded('rename', async () => {
      // no rename resource: import the class under the new name, then delete the old one
      const all = await api('GET', '/api/templates?export=1');
      const cls = (all.classes || []).find((c) => c.name === name);
      if (!cls) throw new Error(`unknown template ${name}`);
      await api('POST', '/api/templates', { classes: [{ ...cls, name: to }], replace: false });
      await api('DELETE', `/api/templates/${enc(name)}`);
    });
    await this.refresh_templates();
  }

  async delete_template_(name) {
    await guarded('delete template', () => api('DELETE', `/api/templates/${enc(name)}`));
    await this.refresh_templates();
  }

  // --- mappings ------------------------------------------------------------------------------

  async refresh_mappings() {
    await guarded('mappings', async () => {
      const data = await api('GET', '/api/mappings');
      this.mappings = data.mappings || [];
      this.mappings_loaded = true;
      this.groups = data.groups || {};  // the joint groups a mapping may name
      const body = $('map-table').querySelector('tbody');
      body.replaceChildren();
      for (const m of this.mappings) {
        const tr = document.createElement('tr');
        tr.dataset.id = m.id;
        const actions = document.createElement('span');
        actions.append(button('Edit', () => this.fill_form_(m)), ' ', button('Delete', () => this.delete_mapping_(m.id)));
        cells(tr, [m.id, m.gesture, m.clip, (m.joints || []).join(', '), m.operation, String(m.alpha), actions]);
        body.append(tr);
      }
    });
  }

  fill_form_(m) {
    this.editing_ = m ? m.id : null;
    $('map-form-title').textContent = m ? `Edit mapping ${m.id}` : 'New mapping';
    $('map-id').value = m ? m.id : '';
    $('map-id').disabled = !!m;
    $('map-mode').value = m ? m.mode || 'gesture' : 'gesture';
    $('map-gesture').value = m ? m.gesture || '' : '';
    if (m && m.clip) $('map-clip').value = m.clip;
    $('map-joints').value = m ? (m.joints || []).join(', ') : 'rightLeg';
    $('map-operation').value = m ? m.operation || 'blend' : 'blend';
    $('map-alpha').value = m ? m.alpha ?? 0.5 : 0.5;
    $('map-alpha-value').textContent = $('map-alpha').value;
    $('map-components').value = m ? m.components ?? 1 : 1;
    const mod = (m && m.modulations) || {};
    $('mod-speed').checked = mod.speed ?? true;
    $('mod-amplitude').checked = mod.amplitude ?? true;
    $('mod-duration').checked = mod.duration ?? false;
    $('mod-orientation').value = mod.orientation || '';
    $('mod-orientation-gain').value = mod.orientation_gain ?? 1;
    this.paint_diagram_();
  }

  form_mapping_() {
    const joints = $('map-joints').value.split(',').map((s) => s.trim()).filter(Boolean);
    const m = {
      mode: $('map-mode').value,
      joints,
      operation: $('map-operation').value,
      alpha: Number($('map-alpha').value),
      components: Number($('map-components').value),
      modulations: {
        speed: $('mod-speed').checked,
        amplitude: $('mod-amplitude').checked,
        duration: $('mod-duration').checked,
        orientation: $('mod-orientation').value || null,
        orientation_gain: Number($('mod-orientation-gain').value),
      },
    };
    const gesture = $('map-gesture').value.trim();
    if (gesture) m.gesture = gesture;
    if ($('map-clip').value) m.clip = $('map-clip').value;
    const id = $('map-id').value.trim();
    if (id) m.id = id;
    return m;
  }

  async save_mapping_() {
    const m = this.form_mapping_();
    const saved = await guarded('save mapping', () =>
      this.editing_ ? api('PUT', `/api/mappings/${enc(this.editing_)}`, { ...m, id: this.editing_ }) : api('POST', '/api/mappings', m));
    if (saved) this.fill_form_(null);
    await this.refresh_mappings();
  }

  async delete_mapping_(id) {
    await guarded('delete mapping', () => api('DELETE', `/api/mappings/${enc(id)}`));
    await this.refresh_mappings();
  }

  toggle_group_(group) {
    const joints = $('map-joints').value.split(',').map((s) => s.trim()).filter(Boolean);
    const i = joints.indexOf(group);
    if (i >= 0) joints.splice(i, 1); else joints.push(group);
    $('map-joints').value = joints.join(', ');
    this.paint_diagram_();
  }

  paint_diagram_() {
    const joints = new Set($('map-joints').value.split(',').map((s) => s.trim()));
    for (const part of document.querySelectorAll('#body-diagram [data-group]'))
      part.classList.toggle('on', joints.has(part.dataset.group));
  }

  // --- clips ---------------------------------------------------------------------------------

  async refresh_clips() {
    await guarded('clips', async () => {
      const data = await api('GET', '/api/clips');
      this.clips = data.clips || [];
      const body = $('clip-table').querySelector('tbody');
      body.replaceChildren();
      for (const c of this.clips) {
        const tr = document.createElement('tr');
        tr.dataset.name = c.name;
        const actions = document.createElement('span');
        actions.append(button('Preview', () => this.preview_(c.name)));
        if (c.origin === 'uploaded') actions.append(' ', button('Delete', () => this.delete_clip_(c.name)));
        cells(tr, [c.name, c.origin, c.profile, String(c.frames), `${c.duration.toFixed(1)} s`, actions]);
        body.append(tr);
      }
      const select = $('map-clip');
      const keep = select.value;
      select.replaceChildren(new Option('(none)', ''), ...this.clips.map((c) => new Option(c.name, c.name)));
      select.value = keep && this.clips.some((c) => c.name === keep) ? keep : (this.clips[0] || { name: '' }).name;
    });
  }

  async upload_clip_() {
    const file = $('clip-file').files[0];
    const name = $('clip-name').value.trim() || (file ? file.name.replace(/\.bvh$/i, '') : '');
    if (!file) { show_error('upload', 'choose a BVH file first'); return; }
    await guarded('upload clip', async () => api('POST', `/api/clips?name=${enc(name)}`, await file.text()));
    await this.refresh_clips();
  }

  async delete_clip_(name) {
    await guarded('delete clip', () => api('DELETE', `/api/clips/${enc(name)}`));
    await this.refresh_clips();
  }
}
