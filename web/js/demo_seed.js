// Restores the demo's templates and mappings (web/vendor/demo/, copied from data/demo/ by
// `npm run build`) after they were edited or deleted. The daemon seeds a fresh data dir itself
// (the stages' initial_templates and initial_mappings params in config/default.json).
import { api } from './api.js';

// Imports what is missing (everything missing with force); returns a short description.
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
