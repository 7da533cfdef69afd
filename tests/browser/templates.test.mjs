// What a template learned, as the Templates tab shows it, against the real daemon playing the
// demo (see ./run): each example of a class, which one is the template, and each other example's
// distance to it against the class's threshold, all as the REST API reports them.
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

test('a template\'s examples show the template and each distance against the threshold', async () => {
  const { templates } = await (await fetch(`${base}/api/templates`)).json();
  const t = templates.find((c) => c.templates.length === 1 && c.example_count > 2);
  assert.ok(t, 'the demo has a class with one template and several examples');
  await page.click('#tabs button[data-tab="templates"]');
  await page.click(`#tpl-table tr[data-name="${t.name}"] button:has-text("Examples")`);
  const row = page.locator(`#tpl-table tr[data-examples-of="${t.name}"]`);
  await row.waitFor({ timeout: 10000 });
  const items = await row.locator('li').evaluateAll((lis) => lis.map((li) => ({ id: li.dataset.example, text: li.textContent })));
  assert.deepEqual(items.map((i) => i.id), t.examples);
  const distances = [...t.training_distances];
  for (const item of items) {
    if (item.id === t.templates[0]) {
      assert.match(item.text, /\(template\)/);
      assert.doesNotMatch(item.text, /distance/);
      continue;
    }
    const d = distances.shift();
    const sign = d <= t.threshold ? '≤' : '>';
    assert.ok(item.text.includes(`distance ${d.toFixed(2)} ${sign} ${t.threshold.toFixed(2)}`), `${item.id}: ${item.text}`);
  }
  assert.equal(distances.length, 0, 'every distance is shown');
  assert.match(await row.locator('.hint').textContent(), new RegExp(`threshold ${t.threshold.toFixed(2)} \\(rule: ${t.threshold_rule}\\)`));
  await page.click(`#tpl-table tr[data-name="${t.name}"] button:has-text("Hide examples")`);
  await row.waitFor({ state: 'detached', timeout: 5000 });
  await page.click('#tabs button[data-tab="live"]');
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
