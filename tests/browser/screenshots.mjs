// Writes the screenshots of the viewer's main views (docs/screenshots/) from the running demo:
// `tests/browser/run --screenshots docs/screenshots`. Full quality, pinned (shadows, antialiasing).
import fs from 'node:fs';
import path from 'node:path';
import { spawn } from 'node:child_process';
import net from 'node:net';
import { open_viewer } from './page.mjs';
import { make_test_vrm } from './test_vrm.mjs';

const base = process.env.MARIONETTE_URL;
const out = process.argv[2] || 'docs/screenshots';
fs.mkdirSync(out, { recursive: true });
const viewer = await open_viewer(base, { query: '?quality=high', profile_dir: process.env.MARIONETTE_PROFILE_DIR, viewport: { width: 1400, height: 820 } });
const { page } = viewer;
const save = async (name) => {
  await page.screenshot({ path: path.join(out, `${name}.png`) });
  console.log(path.join(out, `${name}.png`));
};
await page.waitForFunction(() => window.marionette && window.marionette.connected, null, { timeout: 30000 });
// The demo's story (data/demo/README.md), one shot per step, each while its motion plays: the
// line over the avatar says which step it is.
const story_shot = async (file, kind, pattern, after_s) => {
  await page.waitForFunction(([k, p]) => { const s = window.marionette.story; return s && s.kind === k && new RegExp(p).test(s.line); },
    [kind, pattern], { timeout: 90000, polling: 100 });
  const t = await page.evaluate(() => window.marionette.lastPose.t);
  await page.waitForFunction((t0) => window.marionette.lastPose.t > t0, t + after_s, { timeout: 20000, polling: 100 });
  await save(file);
};
await story_shot('live-recognized', 'recognized', '^digit1 recognized', 0.6);
await story_shot('live-early', 'early', '^digit4 recognized early', 0.4);
await story_shot('live-rejected', 'rejected', '^rejected', 0.3);
await story_shot('live-puppetry', 'puppetry', '^live puppetry', 1.5);
// The Connect tab with a sensor on TCP fed by `marionette simulate` (a distorted board, so the
// calibrations have something to find): the form and where each value comes from, a refused
// port, the live view, and the calibrations when the daemon has them. The demo's replay comes back
// at the end.
async function connect_tab_shots() {
  const port = await new Promise((resolve) => {
    const s = net.createServer().listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => resolve(p)); });
  });
  const section = async (id, file) => {
    await page.evaluate((el) => document.getElementById(el).scrollIntoView({ block: 'start' }), id);
    await page.waitForTimeout(400);
    await save(file);
  };
  const simulate = (args) => spawn(process.env.MARIONETTE_BIN || 'build/bin/marionette',
    ['simulate', '--connect', `127.0.0.1:${port}`, '--loop', ...args], { stdio: 'ignore' });
  const distortion = ['--gyro-bias', '0.012,-0.007,0.004', '--mag-offset', '12,-18,20', '--mag-matrix', '1.12,0.06,-0.04,0.06,0.93,0.05,-0.04,0.05,1'];
  await page.click('#tabs button[data-tab="connect"]');
  await page.waitForSelector('#sensor-summary[data-stage="sensor.replay"]');
  await page.selectOption('#sensor-kind', 'sensor.tcp');
  await page.fill('#sensor-param-address', `127.0.0.1:${port}`);
  await page.click('#sensor-apply');
  await page.waitForSelector('#sensor-summary[data-stage="sensor.tcp"]');
  let sim = simulate(['--script', 'punch', ...distortion]);
  try {
    await page.waitForFunction(() => window.marionette.sensor && window.marionette.sensor.stage_type === 'sensor.tcp' &&
      window.marionette.sensor.samples > 300, null, { timeout: 30000 });
    await section('connect-sensor', 'connect-a-sensor');
    await page.fill('#sensor-param-address', '127.0.0.1:99999');
    await page.click('#sensor-apply');
    await page.waitForFunction(() => document.querySelector('.field-error[data-error-for="address"]').textContent !== '');
    await section('sensor-form', 'sensor-refused');
    await page.fill('#sensor-param-address', `127.0.0.1:${port}`);
    await page.waitForTimeout(2500);  // the report after a few punches
    await section('connect-live', 'sensor-live-view');
    if ((await fetch(`${base}/api/calibration`)).status === 200) {
      sim.kill();
      sim = simulate(['--script', 'tumble', ...distortion]);
      await page.click('#cal-mag-start');
      await page.waitForFunction(() => { const p = window.marionette.calibration && window.marionette.calibration.procedure;
        return p && p.kind === 'mag' && p.coverage > 0.4; }, null, { timeout: 60000, polling: 200 });
      await section('connect-calibrate', 'calibration-mag');
      await page.waitForFunction(() => document.querySelector('.cal-card[data-kind="mag"] .cal-result').dataset.ok !== undefined ||
        !(window.marionette.calibration.procedure && ['waiting_for_rest', 'collecting'].includes(window.marionette.calibration.procedure.state)),
        null, { timeout: 90000, polling: 250 });
      sim.kill();
      sim = simulate(['--script', 'still', ...distortion]);
      await page.click('#cal-gyro-start');
      await page.waitForFunction(() => document.querySelector('.cal-card[data-kind="gyro"] .cal-result').dataset.ok !== undefined,
        null, { timeout: 60000, polling: 250 });
      await section('connect-calibrate', 'calibration-done');
      for (const kind of ['gyro', 'mag']) await fetch(`${base}/api/calibration/${kind}`, { method: 'DELETE' });
    } else {
      console.log('no calibration routes in this daemon: the calibration shots are left out');
    }
  } finally {
    sim.kill();
  }
  await page.click('#sensor-undo');
  await page.waitForSelector('#sensor-summary[data-stage="sensor.replay"]');
  await section('connect-reset', 'connect-reset');
}
const tab = async (name, file, prepare) => {
  await page.click(`#tabs button[data-tab="${name}"]`);
  if (prepare) await prepare();
  await page.waitForTimeout(400);
  await save(file);
};
await tab('templates', 'templates', async () => {
  await page.click('#tpl-table tr[data-name="digit0"] button:has-text("Examples")');
  await page.waitForSelector('#tpl-table tr[data-examples-of="digit0"]');
});
await tab('mappings', 'mappings', async () => {
  await page.click('#map-table tr[data-id="digit4-kick-wild"] button:has-text("Edit")');
});
await tab('clips', 'clips', async () => {
  await page.click('#clip-table tr[data-name="kick"] button:has-text("Preview")');
  await page.waitForFunction(() => window.marionette.preview && window.marionette.preview.t > 1.2);
});
await page.click('#preview-stop');
await connect_tab_shots();
// a VRM model (the tests' generated one) in place of the built-in avatar
const skeleton = await (await fetch(`${base}/api/skeleton`)).json();
const vrm = path.join(path.dirname(process.env.MARIONETTE_PROFILE_DIR), 'robot.vrm');
fs.writeFileSync(vrm, make_test_vrm(skeleton.bones));
await tab('live', 'vrm-avatar', async () => {
  await page.setInputFiles('#vrm-file', vrm);
  await page.waitForFunction(() => window.marionette.avatar.startsWith('vrm:'));
  await page.waitForTimeout(1500);
});
await viewer.close();
