// Opens the viewer in Debian's headless chromium (playwright-core) for a test file: a fresh
// profile, no background networking, the cheap scene for software rendering. Console errors and
// uncaught exceptions of the page are collected for the file's own "no console errors" check.
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

export async function open_viewer(base, { query = '?quality=low', profile_dir } = {}) {
  const own_profile = !profile_dir;
  const dir = profile_dir || fs.mkdtempSync(path.join(os.tmpdir(), 'marionette-profile-'));
  const context = await chromium.launchPersistentContext(dir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1280, height: 760 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--no-first-run'],
  });
  const page = context.pages()[0] || (await context.newPage());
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

// Resolves once the page is connected, has the skeleton and has received a few poses.
export function wait_streaming(page, timeout = 20000) {
  return page.waitForFunction(() => window.marionette.connected && window.marionette.skeleton && window.marionette.frames > 5,
    null, { timeout });
}
