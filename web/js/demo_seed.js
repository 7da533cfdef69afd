// Seeds the demo: when the pipeline replays a file from data/demo/ and the recognizer has no
// templates and the synthesizer no mappings, imports the bundled ones (web/vendor/demo/, copied
// from data/demo/ by `npm run build`). The stages have no parameter to load them at start.
import { api } from './api.js';

export async function is_demo_pipeline() {
  const pipeline = await api('GET', '/api/pipeline');
  return (pipeline.stages || []).some((s) => String((s.params || {}).file || '').includes('data/demo/'));
}

// Imports what is missing; returns a short description of what it did.
export async function seed_demo({ force = false } = {}) {
  const [templates, mappings] = await Promise.all([api('GET', '/api/templates'), api('GET', '/api/mappings')]);
  const done = [];
  if (force || !(templates.templates || []).length) {
    const bundle = await api('GET', 'vendor/demo/templates.json');
    const have = new Set((templates.templates || []).map((t) => t.name));
    const classes = (bundle.classes || []).filter((c) => !have.has(c.name));
    if (classes.length) {
      await api('POST', '/api/templates', { classes, replace: false });
      done.push(`${classes.length} templates`);
    }
  }
  if (force || !(mappings.mappings || []).length) {
    const bundle = await api('GET', 'vendor/demo/mappings.json');
    const have = new Set((mappings.mappings || []).map((m) => m.id));
    let n = 0;
    for (const m of bundle.mappings || []) {
      if (have.has(m.id)) continue;
      await api('POST', '/api/mappings', m);
      n += 1;
    }
    if (n) done.push(`${n} mappings`);
  }
  return done.join(' and ');
}
