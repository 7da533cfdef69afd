// Writes the screenshots of the viewer's main views (docs/screenshots/) from the running demo:
// `tests/browser/run --screenshots docs/screenshots`. Full quality (shadows, antialiasing).
import fs from 'node:fs';
import path from 'node:path';
import { open_viewer } from './page.mjs';
import { make_test_vrm } from './test_vrm.mjs';

const base = process.env.MARIONETTE_URL;
const out = process.argv[2] || 'docs/screenshots';
fs.mkdirSync(out, { recursive: true });
const viewer = await open_viewer(base, { query: '', profile_dir: process.env.MARIONETTE_PROFILE_DIR, viewport: { width: 1400, height: 820 } });
const { page } = viewer;
const save = async (name) => {
  await page.screenshot({ path: path.join(out, `${name}.png`) });
  console.log(path.join(out, `${name}.png`));
};
await page.waitForFunction(() => window.marionette && window.marionette.connected, null, { timeout: 30000 });
// a recognized kick or punch, captured while the clip plays
await page.waitForFunction(() => {
  const g = window.marionette.lastGesture;
  return g && g.event === 'recognized' && window.marionette.lastPose && window.marionette.lastPose.t > g.t + 0.8;
}, null, { timeout: 90000, polling: 100 });
await save('live-recognized');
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
await tab('connect', 'connect-a-sensor');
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
