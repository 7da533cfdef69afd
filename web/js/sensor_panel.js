// The Connect tab's sensor sections. Connect: the running sensor stage with where each of its
// params comes from (GET /api/pipeline's `sources`), a form built from the stage types' params
// schemas (GET /api/plugins) that swaps it at runtime (PUT /api/pipeline/stages/{id}), with the
// serial devices present (GET /api/serial-ports) and the way back to the config file (DELETE
// /api/pipeline/stages/{id}/overlay). Live view: the daemon's report on the raw stream (the /ws
// topic `sensor`, once a second, or GET /api/sensor): rate, drops by reason, norms, the checks
// with what to do; and the raw channels plotted from the topic `imu`. A route an older daemon
// lacks (404) hides its part with a note. Main thread only.
import { api } from './api.js';
import { imu_plots } from './plots.js';

const $ = (id) => document.getElementById(id);
const enc = encodeURIComponent;

// The kinds the form offers, in order; a type the daemon does not have is left out.
const kinds = [
  { stage: 'sensor.tcp', label: 'TCP (a board on Wi-Fi or a program)' },
  { stage: 'sensor.udp', label: 'UDP (one datagram per sample)' },
  { stage: 'sensor.serial', label: 'Serial (a board on USB)' },
  { stage: 'sensor.replay', label: 'Replay a recording (the demo)' },
];
// The params shown first, per type; the others go under "More settings". `address` is TCP's
// `listen` or `connect`, chosen by the mode next to it.
const primary = {
  'sensor.tcp': ['address', 'format'],
  'sensor.udp': ['listen', 'format'],
  'sensor.serial': ['device', 'baud', 'format'],
  'sensor.replay': ['file', 'loop', 'rate'],
};
const labels = {
  listen: 'Listen on', connect: 'Connect to', device: 'Device', baud: 'Baud', format: 'Wire format', file: 'File',
  loop: 'Loop', rate: 'Rate', timeout_s: 'Timeout (s)', replace_silent_s: 'Replace a silent sensor after (s)',
  reconnect_min_s: 'First reconnect delay (s)', reconnect_max_s: 'Longest reconnect delay (s)', reopen_s: 'Reopen every (s)',
  gyro_range_dps: 'Gyro range (°/s)', accel_range_g: 'Accel range (g)', mag_range_ut: 'Mag range (µT)',
  max_line: 'Longest line (bytes)', record: 'Record to (csv in the data dir)',
};
// What a new form of each kind holds before the user types (the examples' ports).
const suggested = { 'sensor.tcp': { listen: '0.0.0.0:9000' }, 'sensor.udp': { listen: '0.0.0.0:9001' } };
const source_words = { file: 'config file', overlay: 'edited at runtime', default: 'default' };
const check_names = {
  samples: 'Samples arrive', rate: 'Steady rate', accel_units: 'Accelerometer in m/s²', gyro_units: 'Gyroscope in rad/s',
  axes: 'Gyro axes match the accelerometer\'s', mag: 'Magnetometer', temperature: 'Temperature',
};
const gravity = 9.80665;

const num = (v, digits = 2) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : v.toFixed(digits));

function element(tag, props = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === 'dataset') Object.assign(el.dataset, v);
    else if (k === 'className') el.className = v;
    else el.setAttribute(k, v);
  }
  el.append(...children.filter((c) => c !== null && c !== undefined));
  return el;
}

// Whether `value` fits the JSON Schema `spec` (the parts the stage schemas use): a reason in the
// daemon's words, or null.
export function schema_reason(spec, value) {
  if (!spec) return null;
  if (spec.oneOf) {
    const reasons = spec.oneOf.map((s) => schema_reason(s, value));
    return reasons.includes(null) ? null : reasons.join(', or ');
  }
  if (spec.enum && !spec.enum.includes(value)) return `must be one of ${spec.enum.map((e) => JSON.stringify(e)).join(', ')}`;
  switch (spec.type) {
    case 'integer':
      if (!Number.isInteger(value)) return 'must be an integer';
      break;
    case 'number':
      if (typeof value !== 'number' || !Number.isFinite(value)) return 'must be a number';
      break;
    case 'string':
      if (typeof value !== 'string') return 'must be a string';
      if (spec.minLength && value.length < spec.minLength) return 'must not be empty';
      break;
    case 'boolean':
      if (typeof value !== 'boolean') return 'must be true or false';
      break;
    default:
      break;
  }
  if (typeof value === 'number') {
    if (spec.minimum !== undefined && value < spec.minimum) return `must be >= ${spec.minimum}`;
    if (spec.maximum !== undefined && value > spec.maximum) return `must be <= ${spec.maximum}`;
    if (spec.exclusiveMinimum !== undefined && value <= spec.exclusiveMinimum) return `must be > ${spec.exclusiveMinimum}`;
  }
  return null;
}

// A params tree flattened to dotted names: [[name, value, source]].
function flatten(params, sources, prefix = '') {
  const out = [];
  for (const [key, value] of Object.entries(params || {})) {
    const src = sources && typeof sources === 'object' ? sources[key] : undefined;
    if (value && typeof value === 'object' && !Array.isArray(value) && Object.keys(value).length)
      out.push(...flatten(value, src, `${prefix}${key}.`));
    else out.push([`${prefix}${key}`, value, typeof src === 'string' ? src : null]);
  }
  return out;
}

export class sensor_panel {
  // set_topics(extra): the stream's topics beyond the page's own; on_changed(): the pipeline
  // changed (the header shows it).
  constructor({ set_topics, on_changed } = {}) {
    this.set_topics_ = set_topics || (() => {});
    this.on_changed_ = on_changed || (() => {});
    this.types_ = new Map();     // stage type id -> {params_schema, description}
    this.pipeline_ = null;       // the pipeline's name
    this.stage_ = null;          // the sensor stage of GET /api/pipeline
    this.ports_ = null;          // the serial devices, or null when the daemon does not list them
    this.visible_ = false;
    this.report_route_ = true;   // GET /api/sensor answers (false after a 404)
    this.last_report_ms_ = 0;
    this.watchdog_ = null;
    this.plots = new imu_plots($('plot-imu-gyro'), $('plot-imu-accel'), $('plot-imu-mag'));
    this.report = null;          // the latest sensor report
  }

  async init() {
    $('sensor-form').addEventListener('submit', (ev) => { ev.preventDefault(); this.submit_(); });
    $('sensor-kind').addEventListener('change', async () => {
      const type = $('sensor-kind').value;
      this.build_form_(type);
      if (type === 'sensor.serial') await this.refresh_ports_();  // plugged in since the page loaded
    });
    $('sensor-undo').addEventListener('click', () => this.undo_());
    $('sensor-params-defaults').addEventListener('click', () => {
      $('sensor-params').classList.toggle('show-defaults');
      if (this.stage_) this.show_current_(this.stage_);
    });
    try {
      const plugins = await api('GET', '/api/plugins');
      for (const t of plugins.stages || [])
        if (t.kind === 'sensor' && t.status === 'ok') this.types_.set(t.id, t);
    } catch (e) {
      this.form_note_(`The stage types could not be read (GET /api/plugins: ${e.message}); the form is off.`);
    }
    const select = $('sensor-kind');
    select.replaceChildren(...kinds.filter((k) => this.types_.has(k.stage)).map((k) => new Option(k.label, k.stage)));
    await this.refresh();
    const current = this.stage_ && this.types_.has(this.stage_.stage) && kinds.some((k) => k.stage === this.stage_.stage);
    select.value = current ? this.stage_.stage : (select.options[0] ? select.options[0].value : '');
    this.build_form_(select.value);
  }

  // --- the current sensor --------------------------------------------------------------------

  async refresh() {
    let p;
    try {
      p = await api('GET', '/api/pipeline');
    } catch (e) {
      $('sensor-summary').textContent = `The pipeline could not be read: ${e.message}`;
      return;
    }
    this.pipeline_ = p.name;
    const stages = p.stages || [];
    const stage = stages.find((s) => s.id === 'sensor') || stages.find((s) => s.kind === 'sensor');
    if (!stage) {
      this.stage_ = null;
      $('sensor-summary').textContent = 'This pipeline has no sensor stage.';
      $('sensor-params').hidden = true;
      this.form_note_('There is no sensor stage to switch: add one to the config file.');
      return;
    }
    this.show_current_(stage);
    if (!stage.sources) this.form_note_('This daemon cannot switch its sensor at runtime (it is older than PUT /api/pipeline/stages/{id}): use a config file, below.');
  }

  show_current_(stage) {
    this.stage_ = stage;
    const src = stage.sources || null;
    const summary = $('sensor-summary');
    summary.replaceChildren();
    summary.dataset.stage = stage.stage;
    summary.dataset.source = src ? src.source : '';
    const status = element('span', { className: `status status-${stage.status}` }, stage.status);
    summary.append('Now: ', element('b', {}, stage.stage), ' ', status, ' ');
    if (src && src.source === 'overlay') {
      const when = src.changed ? ` on ${src.changed.replace('T', ' ').replace('Z', ' UTC')}` : '';
      const file = src.file ? `${src.file.stage}` : 'another stage';
      summary.append(`edited at runtime${when}; the config file has ${file}.`);
    } else {
      summary.append('from the config file.');
    }
    if (stage.reason) summary.append(element('span', { className: 'reason' }, ` ${stage.reason}`));
    else if (stage.health && stage.health.state === 'degraded') summary.append(element('span', { className: 'reason' }, ` ${stage.health.reason}`));
    const body = $('sensor-params').querySelector('tbody');
    body.replaceChildren();
    const rows = flatten(stage.params, src && src.params);
    // the values someone chose first; those at their defaults behind a toggle
    rows.sort((a, b) => (a[2] === 'default') - (b[2] === 'default'));
    for (const [name, value, from] of rows) {
      const shown = typeof value === 'string' ? value || '""' : JSON.stringify(value);
      const tag = element('span', { className: `src src-${from || 'unknown'}` }, from ? source_words[from] || from : '–');
      body.append(element('tr', { className: from === 'default' ? 'is-default' : '', dataset: { param: name, source: from || '' } },
        element('td', {}, name), element('td', {}, shown), element('td', {}, tag)));
    }
    const defaults = rows.filter((r) => r[2] === 'default').length;
    const toggle = $('sensor-params-defaults');
    toggle.hidden = !defaults;
    toggle.textContent = $('sensor-params').classList.contains('show-defaults') ? `Hide the ${defaults} at their defaults` : `Show the ${defaults} at their defaults`;
    $('sensor-params').hidden = !body.children.length;
    $('sensor-undo').disabled = !(src && src.source === 'overlay');
  }

  // --- the form ------------------------------------------------------------------------------

  form_note_(text) {
    $('sensor-form-note').textContent = text;
    $('sensor-form-note').hidden = false;
    $('sensor-form').hidden = true;
  }

  schema_(type) {
    const t = this.types_.get(type);
    return (t && (t.params_schema || t.schema)) || { properties: {} };
  }

  // The value a field of a new form holds: the running stage's when it is of this type, else a
  // suggestion, else empty (the schema's default applies).
  initial_(type, name) {
    if (this.stage_ && this.stage_.stage === type && this.stage_.params && name in this.stage_.params) return this.stage_.params[name];
    if (type === 'sensor.replay' && name === 'file') return this.replay_file_();
    if (type === 'sensor.serial' && name === 'device' && this.ports_ && this.ports_.length)
      return this.ports_[0].by_id || this.ports_[0].path;
    return (suggested[type] || {})[name];
  }

  // The recording the config file replays (the demo's), when it has one.
  replay_file_() {
    const src = this.stage_ && this.stage_.sources;
    if (src && src.file && src.file.stage === 'sensor.replay' && src.file.params) return src.file.params.file;
    return undefined;
  }

  build_form_(type) {
    this.type_ = type;
    const props = this.schema_(type).properties || {};
    const first = primary[type] || [];
    const fields = $('sensor-fields'), more = $('sensor-more-fields');
    fields.replaceChildren();
    more.replaceChildren();
    for (const name of first) {
      if (name === 'address') fields.append(this.address_field_(props));
      else if (props[name]) fields.append(this.field_(type, name, props[name]));
    }
    for (const [name, spec] of Object.entries(props))
      if (!first.includes(name) && !(first.includes('address') && (name === 'listen' || name === 'connect')))
        more.append(this.field_(type, name, spec));
    $('sensor-more').hidden = !more.children.length;
    this.clear_errors_({ fields_only: true });
  }

  // TCP's address: the daemon listens for the sensor, or connects to the sensor's server.
  address_field_(props) {
    const running = this.stage_ && this.stage_.stage === 'sensor.tcp' ? this.stage_.params || {} : {};
    const mode_now = running.connect && !running.listen ? 'connect' : 'listen';
    const mode = element('select', { id: 'sensor-tcp-mode' },
      new Option('the sensor connects here: listen on', 'listen'), new Option('connect to the sensor at', 'connect'));
    mode.value = mode_now;
    const input = element('input', { id: 'sensor-param-address', placeholder: 'host:port', autocomplete: 'off',
      'aria-describedby': 'sensor-error-address sensor-help-address', dataset: { param: mode_now, field: 'address' } });
    input.value = running[mode_now] || (mode_now === 'listen' ? suggested['sensor.tcp'].listen : '');
    const help = element('span', { className: 'hint', id: 'sensor-help-address' });
    const describe = () => {
      input.dataset.param = mode.value;
      help.textContent = (props[mode.value] && props[mode.value].description) || '';
    };
    mode.addEventListener('change', describe);
    describe();
    return element('div', { className: 'field', dataset: { field: 'address' } },
      element('label', {}, 'Mode ', mode), element('label', {}, 'Address ', input),
      element('span', { className: 'field-error', id: 'sensor-error-address', dataset: { errorFor: 'address' } }), help);
  }

  field_(type, name, spec) {
    const id = `sensor-param-${name}`;
    const described = `sensor-error-${name} sensor-help-${name}`;
    const initial = this.initial_(type, name);
    let input;
    if (spec.type === 'boolean') {
      input = element('input', { type: 'checkbox', id });
      input.checked = initial !== undefined ? !!initial : !!spec.default;
    } else if (spec.enum) {
      input = element('select', { id }, ...spec.enum.map((v) => new Option(String(v), String(v))));
      input.value = String(initial ?? spec.default ?? spec.enum[0]);
    } else if (spec.type === 'number' || spec.type === 'integer') {
      input = element('input', { type: 'number', id, step: spec.type === 'integer' ? '1' : 'any' });
      if (spec.minimum !== undefined) input.min = String(spec.minimum);
      if (spec.maximum !== undefined) input.max = String(spec.maximum);
      if (spec.default !== undefined) input.placeholder = String(spec.default);
      if (initial !== undefined && initial !== spec.default) input.value = String(initial);
    } else {
      input = element('input', { id, autocomplete: 'off' });
      if (spec.default !== undefined && spec.default !== '') input.placeholder = String(spec.default);
      if (initial !== undefined && initial !== spec.default) input.value = String(initial);
      if (name === 'device') { input.setAttribute('list', 'sensor-ports'); input.placeholder = '/dev/ttyACM0'; }
    }
    input.dataset.param = name;
    input.dataset.field = name;
    input.setAttribute('aria-describedby', described);
    const children = [element('label', {}, `${labels[name] || name} `, input),
      element('span', { className: 'field-error', id: `sensor-error-${name}`, dataset: { errorFor: name } })];
    const help = [spec.description || ''];
    if (name === 'device') help.push(this.ports_hint_());
    children.push(element('span', { className: 'hint', id: `sensor-help-${name}` }, help.filter(Boolean).join('. ')));
    return element('div', { className: 'field', dataset: { field: name } }, ...children);
  }

  ports_hint_() {
    if (this.ports_ === null) return 'this daemon does not list serial devices: type the path';
    if (!this.ports_.length) return 'no serial device found: plug the board in, or type the path';
    return `found: ${this.ports_.map((p) => p.by_id ? `${p.name} (${p.by_id})` : p.path).join(', ')}`;
  }

  async refresh_ports_() {
    try {
      const r = await api('GET', '/api/serial-ports');
      this.ports_ = r.ports || [];
    } catch {
      this.ports_ = null;  // 404 on an older daemon: the device is typed
    }
    // the device field, when shown, says what was found and takes the first when still empty
    const device = document.querySelector('#sensor-form [data-param="device"]');
    if (device) {
      $('sensor-help-device').textContent = [this.schema_('sensor.serial').properties?.device?.description, this.ports_hint_()].filter(Boolean).join('. ');
      if (!device.value && this.ports_ && this.ports_.length) device.value = this.ports_[0].by_id || this.ports_[0].path;
    }
    const list = $('sensor-ports');
    list.replaceChildren(...(this.ports_ || []).flatMap((p) => {
      const options = [new Option(p.name, p.path)];
      if (p.by_id) options.unshift(new Option(`${p.name} (stable name)`, p.by_id));
      return options;
    }));
  }

  // The params of the form, each checked against the type's schema: {params, errors}.
  collect_() {
    const props = this.schema_(this.type_).properties || {};
    const required = this.schema_(this.type_).required || [];
    const params = {}, errors = {};
    for (const input of document.querySelectorAll('#sensor-form [data-param]')) {
      const name = input.dataset.param, spec = props[name] || {};
      let value;
      if (input.type === 'checkbox') value = input.checked;
      else if (input.tagName === 'SELECT') value = input.value;
      else {
        const text = input.value.trim();
        if (text === '') {
          if (required.includes(name) || input.dataset.field === 'address') errors[input.dataset.field] = 'required';
          continue;
        }
        const wants_number = spec.type === 'number' || spec.type === 'integer' || (spec.oneOf && spec.oneOf.some((s) => s.type === 'number'));
        value = wants_number && text !== '' && Number.isFinite(Number(text)) ? Number(text) : text;
      }
      // what "More settings" leaves at the default is not sent (the daemon fills it in)
      if (input.closest('#sensor-more') && spec.default !== undefined && value === spec.default) continue;
      const reason = schema_reason(spec, value);
      if (reason) errors[input.dataset.field] = reason;
      params[name] = value;
    }
    return { params, errors };
  }

  clear_errors_({ fields_only = false } = {}) {
    for (const e of document.querySelectorAll('#sensor-form .field-error')) e.textContent = '';
    for (const e of document.querySelectorAll('#sensor-form .field.invalid')) e.classList.remove('invalid');
    if (fields_only) return;
    $('sensor-form-state').textContent = '';
    $('sensor-form-state').className = '';
  }

  // Shows `reason` next to the input of `param` ("params.listen" or "listen"); false when the
  // form has no such input.
  field_error_(param, reason) {
    const name = String(param).replace(/^params\./, '').split(/[.[]/)[0];
    const field = name === 'listen' || name === 'connect' ? document.querySelector(`#sensor-form [data-param="${name}"]`)?.dataset.field || name : name;
    const box = document.querySelector(`#sensor-form .field-error[data-error-for="${CSS.escape(field)}"]`);
    if (!box) return false;
    box.textContent = reason;
    box.closest('.field').classList.add('invalid');
    if (box.closest('#sensor-more')) $('sensor-more').open = true;
    return true;
  }

  form_state_(text, kind = '') {
    $('sensor-form-state').textContent = text;
    $('sensor-form-state').className = kind;
  }

  async submit_() {
    this.clear_errors_();
    if (!this.stage_ || !this.type_) return;
    const { params, errors } = this.collect_();
    if (Object.keys(errors).length) {
      for (const [field, reason] of Object.entries(errors)) this.field_error_(field, reason);
      this.form_state_('Nothing was changed: see the fields marked.', 'bad');
      return;
    }
    const stage = this.type_;
    $('sensor-apply').disabled = true;
    this.form_state_(`switching to ${stage}…`);
    try {
      const r = await api('PUT', `/api/pipeline/stages/${enc(this.stage_.id)}`, { stage, params });
      if (r && r.stage) this.show_current_(r.stage);
      this.form_state_(`Now reading ${stage}. The live view below shows what arrives.`, 'good');
      this.reset_live_();
      this.on_changed_();
    } catch (e) {
      this.show_refusal_(e);
    } finally {
      $('sensor-apply').disabled = false;
      await this.refresh();
    }
  }

  show_refusal_(e) {
    let d = e.detail;
    // A value the stage itself refuses (not its schema) comes as "params.listen: reason".
    const named = typeof d === 'string' && d.match(/^(params(?:\.[A-Za-z0-9_]+)+): (.+)$/s);
    if (named) d = { field: named[1], reason: named[2] };
    if (e.status === 422 && d && typeof d === 'object' && d.field) {
      if (!this.field_error_(d.field, d.reason)) this.form_state_(`Nothing was changed: ${d.field}: ${d.reason}`, 'bad');
      else this.form_state_('Nothing was changed: see the field marked.', 'bad');
    } else if (e.status === 409 || e.status === 422) {
      this.form_state_(`Nothing was changed: ${e.error}${d ? `: ${typeof d === 'string' ? d : JSON.stringify(d)}` : ''}`, 'bad');
    } else if (e.status === 401) {
      this.form_state_('The daemon wants its API token: save it below (API token), then try again.', 'bad');
    } else {
      this.form_state_(`Not switched: ${e.message}`, 'bad');
    }
  }

  async undo_() {
    this.clear_errors_();
    if (!this.stage_) return;
    try {
      const r = await api('DELETE', `/api/pipeline/stages/${enc(this.stage_.id)}/overlay`);
      if (r && r.stage) this.show_current_(r.stage);
      this.form_state_(`Back to the config file: ${r && r.stage ? r.stage.stage : 'its sensor'}.`, 'good');
      this.reset_live_();
      this.on_changed_();
    } catch (e) {
      if (e.status === 404) this.form_state_('Nothing to undo: the sensor is the config file\'s.');
      else this.show_refusal_(e);
    }
    await this.refresh();
    if (this.stage_ && kinds.some((k) => k.stage === this.stage_.stage) && this.types_.has(this.stage_.stage)) {
      $('sensor-kind').value = this.stage_.stage;
      this.build_form_(this.stage_.stage);
    }
  }

  // --- the live view -------------------------------------------------------------------------

  // The page shows the tab (or stops showing it): the stream brings the raw samples and the
  // reports only meanwhile.
  set_visible(visible) {
    if (visible === this.visible_) return;
    this.visible_ = visible;
    clearInterval(this.watchdog_);
    this.watchdog_ = null;
    if (!visible) {
      this.set_topics_([]);
      return;
    }
    this.report_route_ = true;
    this.set_topics_(['imu']);
    this.refresh();
    // the serial devices present now (asked only here: a board may have been plugged in since)
    this.refresh_ports_();
    this.poll_report_().then(() => { if (this.visible_ && this.report_route_) this.set_topics_(['imu', 'sensor']); });
    // The stream sends a report each second; when none came for a while, ask for one.
    this.watchdog_ = setInterval(() => {
      if (this.report_route_ && performance.now() - this.last_report_ms_ > 2500) this.poll_report_();
    }, 1000);
  }

  get visible() { return this.visible_; }

  // The daemon does not know the topic `sensor` (an older one): the reports come by polling.
  topic_refused() {
    if (this.visible_) this.set_topics_(['imu']);
  }

  async poll_report_() {
    const query = this.pipeline_ ? `?pipeline=${enc(this.pipeline_)}` : '';
    try {
      this.on_report(await api('GET', `/api/sensor${query}`));
    } catch (e) {
      if (e.status === 404) {
        this.report_route_ = false;
        const why = e.error === 'no such sensor stage' ? 'This pipeline has no sensor stage to watch.'
          : 'This daemon does not report on the sensor stream (GET /api/sensor: 404; it is older). The raw channels below still show what arrives.';
        $('sensor-live-note').textContent = why;
        $('sensor-live-note').hidden = false;
        $('sensor-live').hidden = true;
      }
    }
  }

  reset_live_() {
    this.plots.reset();
    this.last_report_ms_ = 0;
    $('sensor-live-stage').textContent = 'waiting for the first report…';
    if (this.visible_) setTimeout(() => this.poll_report_(), 300);
  }

  on_imu(m) {
    this.plots.add_imu(m);
  }

  draw() {
    if (this.visible_) this.plots.draw();
  }

  on_report(r) {
    if (!r || typeof r !== 'object') return;
    if (this.stage_ && r.stage && r.stage !== this.stage_.id) return;  // another sensor stage of the pipeline
    this.report = r;
    window.marionette.sensor = r;
    this.last_report_ms_ = performance.now();
    $('sensor-live-note').hidden = true;
    $('sensor-live').hidden = false;
    $('sensor-live-stage').textContent = `${r.stage} (${r.stage_type}), ${r.status}`;
    const rate = r.rate || {};
    const iv = rate.interval_ms || {};
    const rate_box = $('sensor-rate');
    rate_box.replaceChildren(element('b', {}, Number.isFinite(rate.hz) ? `${num(rate.hz, 1)} Hz` : '–'),
      element('span', { className: 'hint' }, ` arriving ${num(rate.host_hz, 1)} Hz · interval p50 ${num(iv.p50, 1)} ms, p99 ${num(iv.p99, 1)}, max ${num(iv.max, 1)} · jitter ${num(rate.jitter, 2)} · ${rate.gaps ?? 0} gaps`));
    rate_box.dataset.hz = Number.isFinite(rate.hz) ? String(rate.hz) : '';
    const stale = Number.isFinite(rate.stale_s) ? ` · last ${num(rate.stale_s, 1)} s ago` : '';
    $('sensor-samples').textContent = `${r.samples ?? 0} over ${num(r.seconds, 1)} s${stale}`;
    const drops = Object.entries(r.dropped || {}).filter(([, n]) => n > 0);
    const drop_box = $('sensor-drops');
    drop_box.replaceChildren(...(drops.length ? drops.flatMap(([reason, n], k) =>
      [k ? ' · ' : null, element('span', { className: 'drop', dataset: { reason } }, `${reason} ${n}`)].filter(Boolean)) : ['none']));
    drop_box.classList.toggle('warn', drops.length > 0);
    this.show_norms_(r.norms || {}, r);
    const rest = $('sensor-rest');
    rest.textContent = r.at_rest ? `at rest for ${num(r.rest_s, 1)} s` : 'moving';
    const list = $('sensor-checks');
    list.replaceChildren(...(r.checks || []).map((c) => {
      const li = element('li', { className: `check check-${c.status}`, dataset: { check: c.id, status: c.status } },
        element('span', { className: 'check-status' }, c.status),
        element('span', { className: 'check-text' }, element('b', {}, check_names[c.id] || c.id), `: ${c.message || ''}`));
      if (c.fix) li.append(element('span', { className: 'fix' }, `What to do: ${c.fix}`));
      return li;
    }));
  }

  show_norms_(n, r) {
    const a = n.accel_ms2 || {}, g = n.gyro_rads || {}, m = n.mag_ut;
    const accel = $('sensor-norm-accel');
    const at_rest_a = Number.isFinite(a.at_rest) ? a.at_rest : null;
    accel.textContent = `${num(a.now)} m/s² (mean ${num(a.mean)}, at rest ${num(at_rest_a)}); at rest it should read ${gravity.toFixed(2)}`;
    accel.className = at_rest_a === null ? '' : Math.abs(at_rest_a - gravity) <= 0.05 * gravity ? 'good' : 'warn';
    const gyro = $('sensor-norm-gyro');
    gyro.textContent = `${num(g.now, 3)} rad/s (mean ${num(g.mean, 3)}, at rest ${num(g.at_rest, 3)}: the offset a gyro calibration removes)`;
    gyro.className = r.at_rest && Number.isFinite(g.at_rest) ? (g.at_rest <= 0.05 ? 'good' : 'warn') : '';
    const mag = $('sensor-norm-mag');
    if (!m) {
      mag.textContent = 'none in the samples (heading will drift)';
      mag.className = 'warn';
      return;
    }
    mag.textContent = `${num(m.now, 1)} µT (mean ${num(m.mean, 1)}, ${num(m.min, 1)}–${num(m.max, 1)}); the earth's field is 25–65 µT`;
    // as the check: the earth's field, and steady as the sensor turns (else distorted or uncalibrated)
    const steady = Number.isFinite(m.min) && Number.isFinite(m.max) && (m.max - m.min) <= 0.3 * m.mean;
    mag.className = Number.isFinite(m.mean) ? (m.mean >= 25 && m.mean <= 65 && steady ? 'good' : 'warn') : '';
  }
}
