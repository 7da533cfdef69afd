// A hostile web page in real Chromium against the real daemon (see ./run): a page of
// http://evil.example (a server of this test, the name mapped to 127.0.0.1 by a resolver rule)
// tries what docs/api.md's "Security" section says it cannot: read the stream, write templates
// without a preflight, and reach the daemon under its own rebound name. Each attempt must fail
// and the daemon's templates stay as they were; the viewer's own page keeps working meanwhile.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { launch_browser, poll } from './page.mjs';

const base = process.env.MARIONETTE_URL;
const daemon_port = Number(base.split(':').pop());

let evil_server, evil_port, context, page, profile;

// The user's own templates: each class with the examples it was given (the demo keeps adapting its
// classes to what it recognizes as it plays, so those come and go by themselves).
const own_templates = async () => {
  const list = (await (await fetch(`${base}/api/templates`)).json()).templates;
  return list.map((c) => ({ name: c.name, threshold_rule: c.threshold_rule,
    examples: c.examples.filter((id) => !c.adapted_examples.includes(id)) }));
};

before(async () => {
  evil_server = http.createServer((req, res) => {
    res.writeHead(200, { 'content-type': 'text/html' });
    res.end('<!doctype html><title>evil</title><p>nothing to see</p>');
  });
  await new Promise((r) => evil_server.listen(0, '127.0.0.1', r));
  evil_port = evil_server.address().port;
  profile = fs.mkdtempSync(path.join(os.tmpdir(), 'marionette-evil-'));
  ({ context, page } = await launch_browser(profile, { width: 800, height: 600 },
    ['--host-resolver-rules=MAP evil.example 127.0.0.1']));
  await page.goto(`http://evil.example:${evil_port}/`);
  assert.equal(await page.title(), 'evil');
});

after(async () => {
  if (context) await context.close();
  if (evil_server) evil_server.close();
  if (profile) fs.rmSync(profile, { recursive: true, force: true });
});

test('a foreign page cannot open the stream', async () => {
  const outcome = await page.evaluate((port) => new Promise((resolve) => {
    const ws = new WebSocket(`ws://127.0.0.1:${port}/ws?topics=pose,gesture`);
    let messages = 0;
    ws.onmessage = () => { messages += 1; };
    ws.onopen = () => setTimeout(() => resolve({ opened: true, messages }), 500);
    ws.onclose = () => resolve({ opened: false, messages });
  }), daemon_port);
  assert.deepEqual(outcome, { opened: false, messages: 0 });
  // the viewer's own origin still streams (the other browser tests show it in full)
  const own = await fetch(`${base}/api/health`);
  assert.equal(own.status, 200);
});

test('writes a page can send without a preflight change nothing', async () => {
  const before_templates = await own_templates();
  assert.ok(before_templates.length >= 3, 'the demo seeded its templates');
  // The trusted "next" recording below ends by itself when one of the demo's gestures ends inside
  // the attempt's few hundred milliseconds, and adds its template: a page cannot do that (its
  // writes would stop or replace, not add), so such an attempt proves nothing and is run again.
  for (let attempt = 1; ; attempt++) {
    const outcome = await foreign_writes();
    const after = await own_templates();
    if (attempt < 4 && after.some((t) => t.name === 'browser-evil') && !before_templates.some((t) => t.name === 'browser-evil')) {
      const removed = await fetch(`${base}/api/templates/browser-evil`, { method: 'DELETE' });
      assert.equal(removed.status, 200);
      continue;
    }
    assert.deepEqual(outcome, { sent: ['opaque', 'opaque', 'opaque'], refused: true });
    assert.deepEqual(after, before_templates);
    const stopped = await fetch(`${base}/api/recordings/stop`, { method: 'POST' });
    assert.equal(stopped.status, 200, 'the recording went on until now');
    assert.deepEqual(await stopped.json(), { stopped: 'browser-evil', example: null });
    break;
  }
});

// A trusted recording started, then a foreign page's writes that need no preflight.
async function foreign_writes() {
  // A recording in progress: a bodiless write from the page would end it, but for the Origin check.
  const started = await fetch(`${base}/api/recordings`, { method: 'POST', headers: { 'content-type': 'application/json' },
    body: '{"template":"browser-evil","mode":"next"}' });
  assert.equal(started.status, 202);
  return page.evaluate(async (port) => {
    const target = `http://127.0.0.1:${port}`;
    const sent = [];
    // text/plain and form bodies need no preflight, so the browser sends them; the answers stay opaque
    for (const [route, type, body] of [
      ['/api/templates', 'text/plain', '{"classes":[],"replace":true}'],
      ['/api/recordings', 'application/x-www-form-urlencoded', 'template=digit0&mode=manual'],
      ['/api/recordings/stop', 'text/plain', ''],  // no body: only the Origin check stops it
    ]) {
      const r = await fetch(target + route, { method: 'POST', mode: 'no-cors', headers: { 'content-type': type }, body });
      sent.push(r.type);
    }
    // a JSON write needs a preflight, which the daemon does not grant
    let refused = false;
    try {
      await fetch(`${target}/api/templates`, { method: 'POST', headers: { 'content-type': 'application/json' },
        body: '{"classes":[],"replace":true}' });
    } catch {
      refused = true;
    }
    // and a form posted in a hidden frame
    // (a frame of its own per attempt: a form sent to an earlier frame's name would load that one)
    const frame = document.createElement('iframe');
    frame.name = `sink-${Date.now()}-${Math.random()}`;
    document.body.append(frame);
    const form = document.createElement('form');
    form.method = 'POST';
    form.action = `${target}/api/templates`;
    form.target = frame.name;
    form.enctype = 'text/plain';  // the body reads {"classes":[],"replace":true,"x":"="}
    const field = document.createElement('input');
    field.name = '{"classes":[],"replace":true,"x":"';
    field.value = '"}';
    form.append(field);
    document.body.append(form);
    form.submit();
    await new Promise((r) => frame.addEventListener('load', r, { once: true }));
    form.remove();
    frame.remove();
    return { sent, refused };
  }, daemon_port);
}

test('the daemon does not answer under a rebound name', async () => {
  // The page's name now points at 127.0.0.1: same-origin with the daemon, were it not for Host.
  const response = await page.goto(`http://evil.example:${daemon_port}/api/templates?export=1`);
  assert.equal(response.status(), 403);
  const body = JSON.parse(await response.text());
  assert.equal(body.error, 'host not allowed');
  const via_fetch = await page.evaluate(async () => {
    const r = await fetch('/api/templates?export=1');
    return { status: r.status, text: await r.text() };
  });
  assert.equal(via_fetch.status, 403);
  assert.doesNotMatch(via_fetch.text, /digit0/);
  const ws = await page.evaluate(() => new Promise((resolve) => {
    const s = new WebSocket(`ws://${location.host}/ws`);
    s.onopen = () => resolve('open');
    s.onclose = () => resolve('closed');
  }));
  assert.equal(ws, 'closed');
  const counted = await poll(async () => (await (await fetch(`${base}/metrics`)).text()),
    (t) => /marionette_http_request_faults_total\{reason="foreign_host"\} [3-9]/.test(t));
  assert.match(counted, /marionette_http_request_faults_total\{reason="foreign_origin"\} [1-9]/);
});
