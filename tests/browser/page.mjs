// Opens the viewer in Debian's headless chromium (playwright-core) for a test file: a fresh
// profile, no background networking, the cheap scene for software rendering. Console errors and
// uncaught exceptions of the page are collected for the file's own "no console errors" check.
// MARIONETTE_CPU_SLOWDOWN=N runs every page's main thread N times slower (Chromium's CPU
// throttling), to try the tests as a slow, loaded CI machine runs them.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

// The browser with its profile in `dir`; resolves with the context and its first page. `extra_args`
// are more Chromium switches (a host resolver rule, say).
export async function launch_browser(dir, viewport, extra_args = []) {
  const context = await chromium.launchPersistentContext(dir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport,
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--no-first-run', ...extra_args],
  });
  const slowdown = Number(process.env.MARIONETTE_CPU_SLOWDOWN || 1);
  const throttle = async (p) => {
    if (slowdown > 1) await (await context.newCDPSession(p)).send('Emulation.setCPUThrottlingRate', { rate: slowdown });
  };
  context.on('page', (p) => { throttle(p).catch(() => {}); });
  const page = context.pages()[0] || (await context.newPage());
  await throttle(page);
  return { context, page };
}

export async function open_viewer(base, { query = '?quality=low', profile_dir, viewport = { width: 1280, height: 760 } } = {}) {
  const own_profile = !profile_dir;
  const dir = profile_dir || fs.mkdtempSync(path.join(os.tmpdir(), 'marionette-profile-'));
  const { context, page } = await launch_browser(dir, viewport);
  const console_errors = [];
  page.on('console', (m) => { if (m.type() === 'error') console_errors.push(m.text()); });
  page.on('pageerror', (e) => console_errors.push(`uncaught: ${e.message}`));
  await page.goto(`${base}/${query}`);
  const close = async () => {
    await context.close();
    if (own_profile) fs.rmSync(dir, { recursive: true, force: true });
  };
  return { context, page, console_errors, close };
}

// Calls probe() until done(value) holds or `timeout` ms have passed, and resolves with the last
// value either way: the caller asserts on it, so what arrives late is waited for, and a timeout
// fails with the test's own message.
export async function poll(probe, done, { timeout = 10000, interval = 100 } = {}) {
  const deadline = Date.now() + timeout;
  for (;;) {
    const value = await probe();
    if (done(value) || Date.now() >= deadline) return value;
    await new Promise((r) => setTimeout(r, interval));
  }
}

// Resolves once the page is connected, has the skeleton and has received a few poses.
export function wait_streaming(page, timeout = 20000) {
  return page.waitForFunction(() => window.marionette.connected && window.marionette.skeleton && window.marionette.frames > 5,
    null, { timeout });
}

// A PNG screenshot of the 3D view's canvas alone: what lies over it (the last gesture's name, the
// preview state, error messages) is hidden for the shot, so what differs between two is the scene.
export function scene_screenshot(page) {
  return page.locator('#scene').screenshot({ style: '#view .overlay, #errors { visibility: hidden !important; }' });
}

// The 3D view's pixels (scene_screenshot), decoded by the page itself.
// Returns {width, height, data} with data the RGBA bytes, row by row.
export async function scene_pixels(page) {
  const png = await scene_screenshot(page);
  const { width, height, url } = await page.evaluate(async (b64) => {
    const img = await createImageBitmap(await (await fetch(`data:image/png;base64,${b64}`)).blob());
    const c = new OffscreenCanvas(img.width, img.height);
    const ctx = c.getContext('2d');
    ctx.drawImage(img, 0, 0);
    const rgba = ctx.getImageData(0, 0, img.width, img.height).data;
    const url = await new Promise((resolve) => {
      const reader = new FileReader();
      reader.onload = () => resolve(reader.result);
      reader.readAsDataURL(new Blob([rgba]));
    });
    return { width: img.width, height: img.height, url };
  }, png.toString('base64'));
  return { width, height, data: Buffer.from(url.slice(url.indexOf(',') + 1), 'base64') };
}
