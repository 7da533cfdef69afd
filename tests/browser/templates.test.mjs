// What a template learned, as the Templates tab shows it, against the real daemon playing the
// demo (see ./run): each example of a class, which are its templates, and each of the user's own
// examples' distance to its nearest other template against the class's threshold, all as the REST
// API reports them.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { open_viewer, wait_streaming } from './page.mjs';

const base = process.env.MARIONETTE_URL;
let viewer, page;

before(async () => {
  viewer = await open_viewer(base);
  page = viewer.page;
  await wait_streaming(page);
});

after(async () => {
  if (viewer) await viewer.close();
});

test('a template\'s examples show the templates and each own example\'s distance against the threshold', async () => {
  // A class of its own, so that template adaptation during the demo's replay cannot change it
  // under the test: the user's examples of a demo class, and one of them again as adapted.
  const { classes } = await (await fetch(`${base}/api/templates?export=1`)).json();
  const own = classes[0].examples.map((e, k) => ({ ...e, id: `own${k}`, adapted: undefined }));
  const body = { name: 'distances-check', examples: [...own, { ...own[0], id: 'seen', adapted: true }] };
  const made = await fetch(`${base}/api/templates`, { method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body) });
  assert.equal(made.status, 201, await made.text());
  try {
    const t = await (await fetch(`${base}/api/templates/distances-check`)).json();
    assert.ok(t.templates.includes('seen') && t.templates.length === 2, JSON.stringify(t.templates));
    assert.deepEqual(Object.keys(t.example_distances).sort(), own.map((e) => e.id).sort());
    await page.click('#tabs button[data-tab="templates"]');
    await page.click('#tpl-refresh');
    await page.click('#tpl-table tr[data-name="distances-check"] button:has-text("Examples")');
    const row = page.locator('#tpl-table tr[data-examples-of="distances-check"]');
    await row.waitFor({ timeout: 10000 });
    const items = await row.locator('li').evaluateAll((lis) => lis.map((li) => ({ id: li.dataset.example, text: li.textContent })));
    assert.deepEqual(items.map((i) => i.id), [...own.map((e) => e.id), 'seen']);
    for (const item of items) {
      if (t.templates.includes(item.id)) assert.match(item.text, /\(template/, item.text);
      const d = t.example_distances[item.id];
      if (d === undefined) {
        assert.doesNotMatch(item.text, /distance/, item.text);
        continue;
      }
      const sign = d <= t.threshold ? '≤' : '>';
      assert.ok(item.text.includes(`distance ${d.toFixed(2)} ${sign} ${t.threshold.toFixed(2)}`), `${item.id}: ${item.text}`);
    }
    assert.match(items.find((i) => i.id === 'seen').text, /adapted/);
    assert.match(await row.locator('.hint').textContent(), new RegExp(`threshold ${t.threshold.toFixed(2)} \\(rule: ${t.threshold_rule}\\)`));
    await page.click('#tpl-table tr[data-name="distances-check"] button:has-text("Hide examples")');
    await row.waitFor({ state: 'detached', timeout: 5000 });
  } finally {
    await fetch(`${base}/api/templates/distances-check`, { method: 'DELETE' });
    await page.click('#tabs button[data-tab="live"]');
  }
});

test('examples that template adaptation kept are marked as adapted', async () => {
  // A class of two examples, the second as adaptation stores one (a copy of a demo example).
  const { classes } = await (await fetch(`${base}/api/templates?export=1`)).json();
  const [own, seen] = classes[0].examples;
  const body = { name: 'adapted-check', examples: [{ ...own, id: 'own' }, { ...seen, id: 'seen', adapted: true }] };
  const made = await fetch(`${base}/api/templates`, { method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body) });
  assert.equal(made.status, 201, await made.text());
  try {
    await page.click('#tabs button[data-tab="templates"]');
    await page.click('#tpl-refresh');
    const row = page.locator('#tpl-table tr[data-name="adapted-check"]');
    await row.waitFor({ timeout: 10000 });
    assert.equal((await row.locator('td').nth(1).textContent()).trim(), '2 (1 adapted)');
    await row.locator('button:has-text("Examples")').click();
    const list = page.locator('#tpl-table tr[data-examples-of="adapted-check"] li');
    await list.first().waitFor({ timeout: 10000 });
    const labels = Object.fromEntries(
      await list.evaluateAll((lis) => lis.map((li) => [li.dataset.example, li.querySelector('span').textContent])));
    assert.match(labels.seen, /adapted/, JSON.stringify(labels));
    assert.doesNotMatch(labels.own, /adapted/, JSON.stringify(labels));
  } finally {
    await fetch(`${base}/api/templates/adapted-check`, { method: 'DELETE' });
  }
});

test('no console errors', () => {
  assert.deepEqual(viewer.console_errors, []);
});
