// The Connect tab against the real daemon playing the demo (see ./run): the live view of the
// replay, switching the sensor at runtime through the form to sensor.tcp fed by a real TCP socket
// from this process, a refused value shown next to its field, back to the config file, a gyro
// calibration run from the panel on still samples, and the sections' notes when the daemon lacks
// their routes. Every test leaves the daemon as the demo config has it.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import net from 'node:net';
import { open_viewer, poll, wait_streaming } from './page.mjs';

const base = process.env.MARIONETTE_URL;
const check_ids = ['samples', 'rate', 'accel_units', 'gyro_units', 'axes', 'mag', 'temperature'];
// What Chromium logs for an answer the test asks for on purpose (a refusal, a missing route).
const expected_console = /Failed to load resource: the server responded with a status of (404|409|422)/;
let viewer, page;

const rest = async (path, init) => {
  const r = await fetch(base + path, init);
  const text = await r.text();
  return { status: r.status, body: text ? JSON.parse(text) : null };
};
const json_body = (method, body) => ({ method, headers: { 'content-type': 'application/json' }, body: JSON.stringify(body) });
const sensor_stage = async () => (await rest('/api/pipeline')).body.stages.find((s) => s.id === 'sensor');

// A port nobody listens on now.
const free_port = () => new Promise((resolve, reject) => {
  const s = net.createServer();
  s.on('error', reject);
  s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => resolve(port)); });
});

// A sensor on the daemon's sensor.tcp port: csv lines `t,gx,gy,gz,ax,ay,az,mx,my,mz,buttons` (SI
// units) at `hz` of sensor time, paced by the wall clock. The board lies still and level with a
// gyro offset of `bias` rad/s and a little noise (a fixed sequence, the same every run).
class still_sensor {
  constructor(port, { hz = 100, bias = [0.01, -0.006, 0.004] } = {}) {
    Object.assign(this, { port, hz, bias, sent: 0, socket: null, timer: null, seed: 12345 });
  }

  noise(scale) {
    this.seed = (this.seed * 1103515245 + 12345) % 2147483648;
    return (this.seed / 2147483648 - 0.5) * 2 * scale;
  }

  line(i) {
    const g = this.bias.map((b) => b + this.noise(0.0008));
    const a = [0.02 + this.noise(0.004), -0.01 + this.noise(0.004), 9.807 + this.noise(0.004)];
    const m = [0.3 + this.noise(0.05), 20 + this.noise(0.05), -42 + this.noise(0.05)];
    return [(i / this.hz).toFixed(4), ...g.map((v) => v.toFixed(5)), ...a.map((v) => v.toFixed(4)), ...m.map((v) => v.toFixed(3)), 0].join(',');
  }

  // Connects (the stage listens once its PUT was answered; a refused connection is tried again).
  async start(timeout = 10000) {
    const deadline = Date.now() + timeout;
    for (;;) {
      try {
        this.socket = await new Promise((resolve, reject) => {
          const s = net.connect(this.port, '127.0.0.1', () => resolve(s));
          s.once('error', reject);
        });
        break;
      } catch (e) {
        if (Date.now() > deadline) throw e;
        await new Promise((r) => setTimeout(r, 100));
      }
    }
    this.socket.on('error', () => {});
    const t0 = Date.now();
    this.timer = setInterval(() => {
      const due = Math.floor(((Date.now() - t0) / 1000) * this.hz);
      let text = '';
      while (this.sent < due) text += `${this.line(this.sent++)}\n`;
      if (text) this.socket.write(text);
    }, 20);
  }

  stop() {
    clearInterval(this.timer);
    if (this.socket) this.socket.destroy();
    this.socket = null;
  }
}

// The page's live view, read in one go.
const live_view = () => page.evaluate(() => ({
  stage: document.getElementById('sensor-live-stage').textContent,
  hz: Number(document.getElementById('sensor-rate').dataset.hz || NaN),
  rate: document.getElementById('sensor-rate').textContent,
  drops: document.getElementById('sensor-drops').textContent,
  accel: document.getElementById('sensor-norm-accel').textContent,
  mag: document.getElementById('sensor-norm-mag').textContent,
  checks: Array.from(document.querySelectorAll('#sensor-checks li'), (li) => ({ id: li.dataset.check, status: li.dataset.status,
    cls: li.className, text: li.textContent, fix: li.querySelector('.fix')?.textContent ?? null })),
  report: window.marionette.sensor,
  imu: window.marionette.imu,
}));

const open_connect_tab = async () => {
  await page.click('#tabs button[data-tab="connect"]');
  await page.waitForFunction(() => document.getElementById('sensor-summary').dataset.stage, null, { timeout: 10000 });
};

// Back to the demo whatever a test left: no overlay on the sensor, nor on the fusion stage (where
// a calibration is kept).
async function restore() {
  for (const id of ['sensor', 'fusion']) await fetch(`${base}/api/pipeline/stages/${id}/overlay`, { method: 'DELETE' });
}

before(async () => {
  viewer = await open_viewer(base);
  page = viewer.page;
  await wait_streaming(page);
});

after(async () => {
  await restore();
  if (viewer) await viewer.close();
});

test('the live view of the demo replay shows its rate and the checks', async () => {
  await open_connect_tab();
  const lines = fs.readFileSync('data/demo/digits-replay.csv', 'utf8').split('\n').filter((l) => /^[0-9.-]+,/.test(l));
  const times = lines.map((l) => Number(l.split(',')[0]));
  const file_hz = (times.length - 1) / (times[times.length - 1] - times[0]);
  // the report comes once a second; the rate is measured over the last 4 s of sensor time
  const v = await poll(live_view, (x) => /sensor\.replay/.test(x.stage) && Math.abs(x.hz - file_hz) < 0.1 * file_hz && x.checks.length === check_ids.length,
    { timeout: 20000, interval: 200 });
  assert.match(v.stage, /^sensor \(sensor\.replay\), ok$/);
  assert.ok(Math.abs(v.hz - file_hz) < 0.1 * file_hz, `rate ${v.hz} Hz shown, the file has ${file_hz.toFixed(1)} Hz`);
  assert.match(v.rate, new RegExp(`^${v.report.rate.hz.toFixed(1)} Hz arriving`));
  assert.deepEqual(v.checks.map((c) => c.id), check_ids);
  for (const [k, c] of v.checks.entries()) {
    const reported = v.report.checks[k];
    assert.equal(c.status, reported.status, c.id);
    assert.ok(c.cls.includes(`check-${reported.status}`), `${c.id} coloured as ${reported.status}: ${c.cls}`);
    assert.ok(c.text.includes(reported.message), `${c.id}: ${c.text}`);
    assert.equal(c.fix, reported.fix ? `What to do: ${reported.fix}` : null, c.id);
  }
  assert.equal(v.checks[0].status, 'ok', 'samples arrive');
  // the drops by reason as reported (none on a clean file), the norms in their units
  const dropped = Object.entries(v.report.dropped).filter(([, n]) => n > 0);
  assert.equal(v.drops, dropped.length ? dropped.map(([r, n]) => `${r} ${n}`).join(' · ') : 'none');
  assert.match(v.accel, /^[0-9.]+ m\/s² \(mean [0-9.]+, at rest [0-9.–]+\); at rest it should read 9\.81$/);
  assert.match(v.mag, /µT .*the earth's field is 25–65 µT$/);
  // the raw channels are plotted from the imu topic while the tab is shown
  const imu = await poll(() => page.evaluate(() => window.marionette.imu), (n) => n > v.imu + 20, { timeout: 10000 });
  assert.ok(imu > v.imu + 20, `imu samples ${v.imu} -> ${imu}`);
  await page.click('#tabs button[data-tab="live"]');
  // and stop once it is not
  const n0 = await page.evaluate(() => window.marionette.imu);
  await page.waitForTimeout(1000);
  const n1 = await page.evaluate(() => window.marionette.imu);
  await page.waitForTimeout(1000);
  assert.ok((await page.evaluate(() => window.marionette.imu)) - n1 <= 2, `imu samples still arrive after the tab closed (${n0}, ${n1})`);
});

test('the form switches the demo to sensor.tcp, shows what arrives, refuses a bad port, and goes back to the config file', async () => {
  await open_connect_tab();
  assert.equal(await page.getAttribute('#sensor-summary', 'data-source'), 'file');
  const port = await free_port();
  const address = `127.0.0.1:${port}`;
  await page.selectOption('#sensor-kind', 'sensor.tcp');
  await page.selectOption('#sensor-tcp-mode', 'listen');
  await page.fill('#sensor-param-address', address);
  await page.selectOption('#sensor-param-format', 'csv');
  await page.click('#sensor-apply');
  await page.waitForFunction(() => /^Now reading sensor\.tcp/.test(document.getElementById('sensor-form-state').textContent), null, { timeout: 15000 });
  let stage = await sensor_stage();
  assert.equal(stage.stage, 'sensor.tcp');
  assert.equal(stage.params.listen, address);
  assert.equal(stage.params.format, 'csv');
  assert.equal(stage.sources.source, 'overlay');
  assert.equal(stage.sources.params.listen, 'overlay');
  assert.equal(stage.sources.file.stage, 'sensor.replay');
  // the page shows the new stage and where each value comes from
  await page.waitForSelector('#sensor-summary[data-stage="sensor.tcp"][data-source="overlay"]', { timeout: 10000 });
  assert.match(await page.textContent('#sensor-summary'), /^Now: sensor\.tcp ok edited at runtime on .* UTC; the config file has sensor\.replay\.$/);
  assert.equal(await page.textContent('#sensor-params tr[data-param="listen"] td:nth-child(2)'), address);
  assert.equal(await page.textContent('#sensor-params tr[data-param="listen"] td:nth-child(3)'), 'edited at runtime');
  assert.equal(await page.textContent('#sensor-params tr[data-param="timeout_s"] td:nth-child(3)'), 'default');

  const sensor = new still_sensor(port, { hz: 100 });
  await sensor.start();
  try {
    const v = await poll(live_view, (x) => /sensor\.tcp/.test(x.stage) && Math.abs(x.hz - 100) < 5 &&
      x.checks.length === check_ids.length && x.checks[0].status === 'ok' && x.checks[1].status === 'ok', { timeout: 20000, interval: 200 });
    assert.match(v.stage, /^sensor \(sensor\.tcp\), ok$/);
    assert.ok(Math.abs(v.hz - 100) < 5, `rate ${v.hz} Hz shown for a 100 Hz stream (${v.rate})`);
    assert.deepEqual(v.checks.map((c) => c.id), check_ids);
    assert.deepEqual(v.checks.slice(0, 2).map((c) => c.status), ['ok', 'ok'], JSON.stringify(v.checks.slice(0, 2)));
    assert.equal(v.drops, 'none');
    // |a| of a still board, and its field within the earth's
    const a = v.report.norms.accel_ms2.now;
    assert.ok(Math.abs(a - 9.807) < 0.05, `|a| ${a}`);
    assert.ok(v.accel.startsWith(`${a.toFixed(2)} m/s²`), v.accel);
    assert.ok(v.mag.startsWith(`${v.report.norms.mag_ut.now.toFixed(1)} µT`), v.mag);

    // a port out of range: the daemon's 422 next to the address, and nothing changed
    const overlay_before = (await rest('/api/pipeline/overlay')).body;
    const stage_before = await sensor_stage();
    await page.fill('#sensor-param-address', '127.0.0.1:99999');
    await page.click('#sensor-apply');
    const error = page.locator('.field-error[data-error-for="address"]');
    await page.waitForFunction(() => document.querySelector('.field-error[data-error-for="address"]').textContent !== '', null, { timeout: 10000 });
    const refused = await rest('/api/pipeline/stages/sensor', json_body('PUT', { stage: 'sensor.tcp', params: { listen: '127.0.0.1:99999', format: 'csv' } }));
    assert.equal(refused.status, 422);
    // {field, reason}, or the stage's own "params.listen: reason"
    const d = refused.body.detail;
    const [field, reason] = typeof d === 'string' ? d.match(/^([^:]+): (.*)$/s).slice(1) : [d.field, d.reason];
    assert.equal(field, 'params.listen');
    assert.match(reason, /99999/);
    assert.equal(await error.textContent(), reason);
    assert.equal(await page.getAttribute('.field[data-field="address"]', 'class'), 'field invalid');
    assert.equal(await page.textContent('#sensor-form-state'), 'Nothing was changed: see the field marked.');
    assert.deepEqual((await rest('/api/pipeline/overlay')).body, overlay_before);
    const stage_after = await sensor_stage();
    assert.deepEqual([stage_after.stage, stage_after.params, stage_after.sources], [stage_before.stage, stage_before.params, stage_before.sources]);
    // the stream was not interrupted
    const n = v.report.samples;
    const later = await poll(() => page.evaluate(() => window.marionette.sensor), (r) => r.stage_type === 'sensor.tcp' && r.samples > n + 100, { timeout: 10000 });
    assert.ok(later.samples > n + 100, `samples ${n} -> ${later.samples}`);
  } finally {
    sensor.stop();
  }

  await page.click('#sensor-undo');
  await page.waitForSelector('#sensor-summary[data-stage="sensor.replay"][data-source="file"]', { timeout: 15000 });
  assert.match(await page.textContent('#sensor-form-state'), /^Back to the config file: sensor\.replay\.$/);
  stage = await sensor_stage();
  assert.equal(stage.stage, 'sensor.replay');
  assert.equal(stage.sources.source, 'file');
  assert.deepEqual((await rest('/api/pipeline/overlay')).body.pipelines.default || {}, {});
  assert.equal(await page.isDisabled('#sensor-undo'), true, 'nothing left to undo');
  // the live view follows
  const v = await poll(live_view, (x) => /sensor\.replay/.test(x.stage), { timeout: 15000, interval: 200 });
  assert.match(v.stage, /sensor\.replay/);
  await page.click('#tabs button[data-tab="live"]');
});

test('a gyro calibration started in the panel on still samples finishes and is applied', async () => {
  const routes = await rest('/api/calibration');
  assert.equal(routes.status, 200, `GET /api/calibration answers ${routes.status}: this daemon lacks the calibration routes`);
  const port = await free_port();
  const put = await rest('/api/pipeline/stages/sensor', json_body('PUT', { stage: 'sensor.tcp', params: { listen: `127.0.0.1:${port}`, format: 'csv' } }));
  assert.equal(put.status, 200, JSON.stringify(put.body));
  const bias = [0.01, -0.006, 0.004];
  const sensor = new still_sensor(port, { hz: 100, bias });
  await sensor.start();
  try {
    await open_connect_tab();
    const card = page.locator('.cal-card[data-kind="gyro"]');
    await page.waitForSelector('#cal-body:not([hidden])', { timeout: 10000 });
    await page.fill('#cal-gyro-seconds', '3');
    await page.click('#cal-gyro-start');
    // the procedure runs (waiting for rest, then collecting), then its result is shown
    const seen = new Set();
    const done = await poll(async () => {
      const s = await page.evaluate(() => ({
        state: document.querySelector('.cal-card[data-kind="gyro"]').dataset.state,
        progress: document.querySelector('.cal-card[data-kind="gyro"] .cal-run progress')?.value ?? null,
        applied: document.querySelector('.cal-card[data-kind="gyro"] .cal-result').dataset.applied ?? null,
      }));
      if (s.state) seen.add(s.state);
      return s;
    }, (s) => s.applied === 'true', { timeout: 40000, interval: 100 });
    assert.equal(done.applied, 'true', `the result was not shown as applied: ${JSON.stringify(done)}, states seen ${[...seen]}`);
    assert.ok(seen.has('collecting') || seen.has('waiting_for_rest'), `progress shown while it ran: ${[...seen]}`);
    assert.match(await card.locator('.cal-result').textContent(), /^Applied\. Quality: .*seconds 3/);
    const cal = (await rest('/api/calibration')).body;
    assert.equal(cal.last.gyro.ok, true);
    assert.equal(cal.last.gyro.applied, true);
    for (let k = 0; k < 3; k++)
      assert.ok(Math.abs(cal.calibration.gyro_offset[k] - bias[k]) < 1e-3, `gyro_offset ${cal.calibration.gyro_offset} against ${bias}`);
    await page.waitForFunction(() => document.querySelector('.cal-card[data-kind="gyro"] .cal-now').dataset.neutral === 'false', null, { timeout: 5000 });
    // the offset now in use, as GET /api/calibration has it (3 significant digits)
    const shown = cal.calibration.gyro_offset.map((v) => String(Number(v.toPrecision(3)))).join(', ');
    assert.ok((await card.locator('.cal-now').textContent()).startsWith(`Now: gyro_offset [${shown}]`), await card.locator('.cal-now').textContent());
    // the panel's reset takes the offset away again
    await page.click('#cal-gyro-reset');
    await page.waitForFunction(() => document.querySelector('.cal-card[data-kind="gyro"] .cal-now').dataset.neutral === 'true', null, { timeout: 5000 });
    assert.deepEqual((await rest('/api/calibration')).body.calibration.gyro_offset, [0, 0, 0]);
    assert.equal(await card.locator('.cal-now').textContent(), 'Now: none (raw readings are used as they are).');
  } finally {
    sensor.stop();
    await restore();
    await page.click('#tabs button[data-tab="live"]');
  }
});

test('a daemon without the sensor report, serial port and calibration routes: the tab says so and works', async () => {
  const other = await viewer.context.newPage();
  const errors = [];
  other.on('pageerror', (e) => errors.push(e.message));
  other.on('console', (m) => { if (m.type() === 'error' && !expected_console.test(m.text())) errors.push(m.text()); });
  for (const route of ['**/api/sensor*', '**/api/serial-ports', '**/api/calibration*'])
    await other.route(route, (r) => r.fulfill({ status: 404, contentType: 'application/json', body: '{"error": "no such route", "detail": null}' }));
  try {
    await other.goto(`${base}/?quality=low`);
    await other.waitForFunction(() => window.marionette.connected, null, { timeout: 15000 });
    await other.click('#tabs button[data-tab="connect"]');
    await other.waitForSelector('#cal-note:not([hidden])', { timeout: 10000 });
    assert.match(await other.textContent('#cal-note'), /no calibration routes: it is older, or its pipeline has no fusion stage/);
    assert.equal(await other.isVisible('#cal-body'), false);
    await other.waitForSelector('#sensor-live-note:not([hidden])', { timeout: 10000 });
    assert.match(await other.textContent('#sensor-live-note'), /does not report on the sensor stream/);
    assert.equal(await other.isVisible('#sensor-live'), false);
    // the rest of the tab still works: the current sensor, the form, the serial device typed
    await other.waitForSelector('#sensor-summary[data-stage="sensor.replay"]', { timeout: 10000 });
    assert.equal(await other.isVisible('#sensor-form'), true);
    await other.selectOption('#sensor-kind', 'sensor.serial');
    await other.waitForFunction(() => /does not list serial devices/.test(document.getElementById('sensor-help-device').textContent), null, { timeout: 5000 });
    assert.equal(await other.inputValue('#sensor-param-device'), '');
    await other.click('#reset-heading');
    await other.waitForFunction(() => document.getElementById('reset-state').textContent.startsWith('heading reset'), null, { timeout: 10000 });
    assert.deepEqual(errors, []);
  } finally {
    await other.close();
  }
});

test('no console errors', () => {
  assert.deepEqual(viewer.console_errors.filter((e) => !expected_console.test(e)), []);
});
