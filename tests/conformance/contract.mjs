// Contract test of api/openapi.yaml against the real daemons that ./run starts. Every operation of
// the document is called: each GET with and without its documented query examples; the writes in
// sequences that use the document's request examples and undo themselves (create, conflict,
// update, delete); and, for each documented 4xx, a request that must provoke it. Every answer
// must have the expected status, one that the operation documents, a documented media type and a
// body valid against the documented schema (Ajv; OpenAPI 3.0's `nullable` is an Ajv keyword; an
// NDJSON body is checked line by line). The stream's messages are checked against their schemas
// too. At the end, each response the document lists must have had a request aimed at it.
// Environment (set by ./run): CONFORMANCE_URL, the daemon on config/default.json;
// CONFORMANCE_ALL_URL, the one serving every route, which needs the token CONFORMANCE_TOKEN.
import fs from 'node:fs';
import http from 'node:http';
import { isDeepStrictEqual } from 'node:util';
import Ajv from 'ajv';
import YAML from 'yaml';

const doc = YAML.parse(fs.readFileSync('api/openapi.yaml', 'utf8'));
const ajv = new Ajv({ allErrors: true, strict: false }); // strict mode refuses OpenAPI's `example`
ajv.addFormat('binary', true);
ajv.addSchema(doc, 'openapi'); // so that every "#/components/..." resolves within the document
const pointer = (...keys) => keys.map((k) => encodeURIComponent(String(k).replaceAll('~', '~0').replaceAll('/', '~1'))).join('/');
const schema = (at) => ajv.getSchema(`openapi#/${at}`);

const daemons = {
  default: { base: process.env.CONFORMANCE_URL },
  all: { base: process.env.CONFORMANCE_ALL_URL, token: process.env.CONFORMANCE_TOKEN },
};
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const upgrade = { Connection: 'Upgrade', Upgrade: 'websocket', 'Sec-WebSocket-Version': '13', 'Sec-WebSocket-Key': 'dGhlIHNhbXBsZSBub25jZQ==' };
const tooDeep = '['.repeat(70) + ']'.repeat(70); // JSON nested past the 64 levels allowed

// The document's operations, by "METHOD /path".
const operations = [];
for (const [path, item] of Object.entries(doc.paths))
  for (const method of ['get', 'put', 'post', 'delete'])
    if (item[method])
      operations.push({ key: `${method.toUpperCase()} ${path}`, method: method.toUpperCase(), path, op: item[method],
        params: [...(item.parameters || []), ...(item[method].parameters || [])] });
const byKey = Object.fromEntries(operations.map((o) => [o.key, o]));
const bodyExample = (key, name) => {
  const media = byKey[key].op.requestBody.content['application/json'];
  return name ? media.examples[name].value : media.example;
};

// Sends one request; `upgrade` answers (101) end at the handshake.
function send(daemon, method, target, { headers = {}, body, token = true } = {}) {
  const h = { ...headers };
  if (daemon.token && token) h.Authorization = `Bearer ${daemon.token}`;
  if (body !== undefined && typeof body !== 'string') {
    body = JSON.stringify(body);
    h['Content-Type'] ??= 'application/json';
  }
  return new Promise((resolve, reject) => {
    const req = http.request(new URL(target, daemon.base), { method, headers: h, timeout: 15000 }, (res) => {
      const chunks = [];
      res.on('data', (c) => chunks.push(c));
      res.on('end', () => resolve({ status: res.statusCode, headers: res.headers, body: Buffer.concat(chunks) }));
    });
    req.on('upgrade', (res, socket) => { socket.destroy(); resolve({ status: res.statusCode, headers: res.headers, body: Buffer.alloc(0) }); });
    req.on('timeout', () => req.destroy(new Error('no answer within 15 s')));
    req.on('error', reject);
    req.end(body);
  });
}

// What is wrong with an answer, by the document: [] when nothing.
function problems(o, res) {
  let response = o.op.responses[res.status];
  if (!response) return [`status ${res.status} is not documented (it lists ${Object.keys(o.op.responses)})`];
  let at = pointer('paths', o.path, o.method.toLowerCase(), 'responses', res.status);
  if (response.$ref) { // a shared response, #/components/responses/NAME
    at = response.$ref.slice(2);
    response = at.split('/').reduce((node, key) => node[key], doc);
  }
  const type = (res.headers['content-type'] || '').split(';')[0].trim().toLowerCase();
  if (!response.content) return res.body.length ? [`a ${type} body where the document has none`] : [];
  if (!response.content[type]) return [`media type "${type}" is not documented for ${res.status} (${Object.keys(response.content)})`];
  const validate = schema(`${at}/content/${pointer(type)}/schema`);
  const text = res.body.toString('utf8');
  let values = [text];
  try {
    if (type === 'application/json') values = [JSON.parse(text)];
    if (type === 'application/x-ndjson') values = text.split('\n').filter(Boolean).map((line) => JSON.parse(line)); // the schema is a line's
  } catch (e) {
    return [`the body does not parse: ${e.message}`];
  }
  for (const [i, value] of values.entries())
    if (!validate(value)) {
      const errors = ajv.errorsText(validate.errors.slice(0, 4), { dataVar: values.length > 1 ? `line ${i + 1}` : 'body' });
      return [`${errors} (schema #/${at}/content/${pointer(type)}/schema)`];
    }
  return [];
}

let passed = 0;
const failures = [];
const aimed = new Set(); // "KEY STATUS" of every documented response some request expects
const fail = (label, why) => { failures.push(`${label}: ${why}`); console.log(`FAIL ${label}: ${why}`); };

// Builds the request of an operation (path parameters default to the document's examples), sends
// it to the daemon that serves the operation, and returns what came back.
let servedByDefault = new Set();
async function request(key, { params = {}, query, daemon, ...options } = {}) {
  const o = byKey[key];
  const path = o.path.replace(/{(\w+)}/g, (_, name) =>
    encodeURIComponent(params[name] ?? o.params.find((p) => p.in === 'path' && p.name === name).example));
  const target = path + (query ? `?${new URLSearchParams(query)}` : '');
  daemon ??= servedByDefault.has(key) ? daemons.default : daemons.all;
  const label = `${o.method} ${target}${daemon === daemons.all ? ' (all-routes daemon)' : ''}`;
  try {
    return { key, label, res: await send(daemon, o.method, target, options) };
  } catch (e) {
    return { key, label, error: e.message };
  }
}
function verify({ key, label, res, error }, expect) {
  aimed.add(`${key} ${expect}`);
  if (error) return fail(label, error);
  const found = problems(byKey[key], res);
  if (res.status !== expect) found.unshift(`answered ${res.status}, expected ${expect}`);
  if (found.length) return fail(label, `${found.join('; ')}; body ${JSON.stringify(res.body.toString('utf8').slice(0, 300))}`);
  passed++;
  const text = res.body.toString('utf8');
  return (res.headers['content-type'] || '').startsWith('application/json') && text ? JSON.parse(text) : text;
}
const call = async (key, { expect, ...options }) => verify(await request(key, options), expect);

// The stream: the skeleton first, then each kind of message asked for, each valid by its schema.
async function checkStream(query, kinds) {
  const label = `/ws?${new URLSearchParams(query)} messages`;
  const ws = new WebSocket(`${daemons.default.base.replace('http', 'ws')}/ws?${new URLSearchParams(query)}`);
  ws.binaryType = 'arraybuffer';
  const missing = new Set(kinds);
  let skeleton = null;
  const why = await new Promise((resolve) => {
    const timer = setTimeout(() => resolve(`no ${[...missing]} message within 10 s`), 10000);
    const done = (reason) => { clearTimeout(timer); resolve(reason); };
    ws.onerror = () => done('the connection failed');
    ws.onmessage = ({ data }) => {
      if (typeof data !== 'string') { // MPOS: 36 + 16 n bytes for the skeleton's n bones
        const view = new DataView(data);
        const bones = skeleton?.bones.length;
        if (String.fromCharCode(...new Uint8Array(data, 0, 4)) !== 'MPOS' || view.getUint16(6, true) !== bones || data.byteLength !== 36 + 16 * bones)
          return done(`a binary pose of ${data.byteLength} bytes that is not MPOS for ${bones} bones`);
        missing.delete('binary');
      } else {
        const message = JSON.parse(data);
        const name = skeleton ? 'StreamMessage' : 'SkeletonMessage';
        const validate = schema(pointer('components', 'schemas', name));
        if (!validate(message)) return done(`${message.type}: ${ajv.errorsText(validate.errors.slice(0, 4), { dataVar: name })}`);
        skeleton ??= message;
        missing.delete(message.type);
      }
      if (missing.size === 0) done(null);
    };
  });
  ws.close();
  if (why) fail(label, why); else passed++;
  return skeleton;
}

const json = async (daemon, path) => JSON.parse((await send(daemon, 'GET', path)).body);
const names = async () => { // what the writes below must leave as it was
  const [t, m, c] = await Promise.all(['/api/templates', '/api/mappings', '/api/clips'].map((p) => json(daemons.default, p)));
  return JSON.stringify([t.templates.map((x) => x.name), m.mappings.map((x) => x.id), c.clips.map((x) => x.name)]);
};

// ---- the checks
servedByDefault = new Set((await json(daemons.default, '/api/routes')).routes.map((r) => `${r.method} ${r.pattern}`));
servedByDefault.add('GET /ws'); // the stream is no REST route
const before = await names();

// 1. The refusals every operation shares, from the shared responses it documents; each is
// answered before the handler runs, so none changes anything.
for (const o of operations) {
  const shared = (status) => o.op.responses[status]?.$ref?.split('/').pop();
  const ws = o.key === 'GET /ws' ? upgrade : {};
  if (shared(403) === 'Forbidden') {
    await call(o.key, { headers: { ...ws, Host: 'evil.example' }, expect: 403 });
    if (o.method !== 'GET' || ws.Upgrade) await call(o.key, { headers: { ...ws, Origin: 'http://evil.example' }, expect: 403 });
  }
  if (shared(401) === 'Unauthorized') await call(o.key, { daemon: daemons.all, token: false, headers: ws, expect: 401 });
  if (shared(415) === 'UnsupportedMediaType') await call(o.key, { body: 'x', headers: { 'Content-Type': 'text/plain' }, expect: 415 });
  if (shared(400) === 'BadJson') await call(o.key, { body: tooDeep, headers: { 'Content-Type': 'application/json' }, expect: 400 });
}

// 2. The daemon's own answers.
await call('GET /api/pipeline', { query: { name: 'nope' }, expect: 404 });
await call('GET /api/skeleton', { query: { pipeline: 'nope' }, expect: 404 });
await call('GET /ws', { headers: upgrade, query: { topics: 'pose,gesture,motion,imu' }, expect: 101 });
await call('GET /ws', { headers: upgrade, query: { encoding: 'x' }, expect: 400 });
await call('GET /ws', { headers: upgrade, query: { pipeline: 'nope' }, expect: 404 });
const { topics, ...streamSkeleton } = await checkStream({ topics: 'pose,gesture,motion,imu' }, ['pose', 'gesture', 'motion', 'imu']) ?? {};
// GET /api/skeleton is that message, without the connection's topics and with the synthesizer's groups.
const { groups, ...restSkeleton } = await json(daemons.default, '/api/skeleton');
if (isDeepStrictEqual(restSkeleton, streamSkeleton)) passed++;
else fail('GET /api/skeleton', `is not the stream's skeleton message: ${JSON.stringify(restSkeleton).slice(0, 200)}`);
await checkStream({ encoding: 'binary' }, ['binary']);

// 3. Templates: a class from the document's example, its conflicts, an example, an update, the
// example captures (recordings), an import; all removed again.
const wave = bodyExample('POST /api/templates', 'class');
await call('POST /api/templates', { body: wave, expect: 201 });
await call('POST /api/templates', { body: wave, expect: 409 });
await call('POST /api/templates', { body: { name: 'empty' }, expect: 422 });
await call('GET /api/templates/{name}', { params: { name: wave.name }, expect: 200 });
const example = bodyExample('POST /api/templates/{name}/examples');
await call('POST /api/templates/{name}/examples', { params: { name: wave.name }, body: example, expect: 201 });
await call('POST /api/templates/{name}/examples', { params: { name: wave.name }, body: example, expect: 409 });
await call('POST /api/templates/{name}/examples', { params: { name: wave.name }, body: { features: 'x' }, expect: 422 });
await call('POST /api/templates/{name}/examples', { params: { name: 'nope' }, body: example, expect: 404 });
await call('PUT /api/templates/{name}', { params: { name: wave.name }, body: bodyExample('PUT /api/templates/{name}'), expect: 200 });
await call('PUT /api/templates/{name}', { params: { name: wave.name }, body: { threshold: 'x' }, expect: 422 });
await call('PUT /api/templates/{name}', { params: { name: 'nope' }, body: { threshold: 1 }, expect: 404 });
await call('POST /api/recordings', { body: { template: wave.name }, expect: 202 });
await call('POST /api/recordings', { body: { template: wave.name }, expect: 409 });
await call('POST /api/recordings/stop', { expect: 200 });
await call('POST /api/recordings/stop', { expect: 409 });
await call('POST /api/recordings', { body: {}, expect: 422 });
const manual = bodyExample('POST /api/recordings');
// Stopped at once, a manual capture has fewer than the 3 samples it needs (one comes every 20 ms);
// a busy machine may let 3 in, so up to 3 tries (what they capture goes with the class).
let tooShort;
for (let i = 0; i < 3 && tooShort?.res?.status !== 422; i++) {
  await call('POST /api/recordings', { body: manual, expect: 202 });
  tooShort = await request('POST /api/recordings/stop');
}
verify(tooShort, 422);
await call('POST /api/recordings', { body: manual, expect: 202 });
await sleep(300);
await call('POST /api/recordings/stop', { expect: 201 });
await call('DELETE /api/templates/{name}', { params: { name: wave.name }, expect: 200 });
await call('DELETE /api/templates/{name}', { params: { name: wave.name }, expect: 404 });
const imported = bodyExample('POST /api/templates', 'import');
await call('POST /api/templates', { body: imported, expect: 201 });
await call('DELETE /api/templates/{name}', { params: { name: imported.classes[0].name }, expect: 200 });

// 4. Mappings, from the document's examples.
const mapping = bodyExample('POST /api/mappings');
await call('POST /api/mappings', { body: mapping, expect: 201 });
await call('POST /api/mappings', { body: mapping, expect: 409 });
await call('POST /api/mappings', { body: { ...mapping, id: 'other', bogus: 1 }, expect: 400 });
await call('POST /api/mappings', { body: { ...mapping, id: 'other', alpha: 7 }, expect: 422 });
await call('GET /api/mappings/{id}', { params: { id: mapping.id }, expect: 200 });
await call('PUT /api/mappings/{id}', { params: { id: mapping.id }, body: bodyExample('PUT /api/mappings/{id}'), expect: 200 });
await call('PUT /api/mappings/{id}', { params: { id: mapping.id }, body: { ...mapping, id: 'other' }, expect: 422 });
await call('PUT /api/mappings/{id}', { params: { id: mapping.id }, body: { gesture: 'wave', clip: 'walk' }, expect: 400 });
await call('PUT /api/mappings/{id}', { params: { id: 'nope' }, body: mapping, expect: 404 });
await call('DELETE /api/mappings/{id}', { params: { id: mapping.id }, expect: 204 });
await call('DELETE /api/mappings/{id}', { params: { id: mapping.id }, expect: 404 });

// 4b. The pose reset: the demo's hand is moving, so there is an orientation to take.
await call('POST /api/pose/reset', { body: bodyExample('POST /api/pose/reset'), expect: 200 });
await call('POST /api/pose/reset', { body: { mode: 'full' }, expect: 200 });
await call('POST /api/pose/reset', { body: { mode: 'sideways' }, expect: 422 });

// 4c. Runtime pipeline edits: the demo's replay becomes sensor.tcp (on a free port) and back.
const tcpSensor = { stage: 'sensor.tcp', params: { listen: '127.0.0.1:0', format: 'csv' } };
await call('PUT /api/pipeline/stages/{id}', { params: { id: 'sensor' }, body: tcpSensor, expect: 200 });
await call('GET /api/pipeline/overlay', { expect: 200 });
await call('PUT /api/pipeline/stages/{id}', { params: { id: 'sensor' }, body: { ...tcpSensor, params: { format: 'cvs' } }, expect: 422 });
await call('PUT /api/pipeline/stages/{id}', { params: { id: 'sensor' }, body: { stage: 'fusion.complementary', params: {} }, expect: 409 });
await call('PUT /api/pipeline/stages/{id}', { params: { id: 'nope' }, body: tcpSensor, expect: 404 });
await call('DELETE /api/pipeline/stages/{id}/overlay', { params: { id: 'sensor' }, expect: 200 });
await call('DELETE /api/pipeline/stages/{id}/overlay', { params: { id: 'sensor' }, expect: 404 });
await call('PUT /api/pipeline/stages/{id}', { params: { id: 'sensor' }, body: tcpSensor, expect: 200 });
await call('DELETE /api/pipeline/overlay', { expect: 200 });
await call('DELETE /api/pipeline/overlay', { query: { pipeline: 'nope' }, expect: 404 });
await call('GET /api/sensor', { query: { pipeline: 'nope' }, expect: 404 });

// 4d. Calibration (fusion.complementary): started, refused while it runs, cancelled; a reset is
// kept in the overlay, which is then undone.
await call('POST /api/calibration/{kind}', { params: { kind: 'gyro' }, body: bodyExample('POST /api/calibration/{kind}'), expect: 202 });
await call('POST /api/calibration/{kind}', { params: { kind: 'mag' }, body: {}, expect: 409 });
await call('GET /api/calibration', { expect: 200 }); // with a procedure
await call('POST /api/calibration/stop', { expect: 200 });
await call('POST /api/calibration/stop', { expect: 409 });
await call('POST /api/calibration/{kind}', { params: { kind: 'compass' }, body: {}, expect: 404 });
await call('POST /api/calibration/{kind}', { params: { kind: 'gyro' }, body: { seconds: -1 }, expect: 422 });
await call('DELETE /api/calibration/{kind}', { params: { kind: 'mag' }, expect: 200 });
await call('DELETE /api/calibration/{kind}', { params: { kind: 'compass' }, expect: 404 });
await call('DELETE /api/pipeline/overlay', { expect: 200 });

// 5. Clips: a bundled clip's own BVH export uploaded under the document's example name.
const bvh = await call('GET /api/clips/{name}', { params: { name: 'walk' }, query: { format: 'bvh' }, expect: 200 });
const text = { 'Content-Type': 'text/plain' };
await call('POST /api/clips', { query: { name: 'my-walk' }, headers: text, body: bvh, expect: 201 });
await call('POST /api/clips', { query: { name: 'my-walk' }, headers: text, body: bvh, expect: 409 });
await call('POST /api/clips', { query: { name: 'my-walk', replace: 'true' }, headers: text, body: bvh, expect: 200 });
await call('POST /api/clips', { headers: text, body: bvh, expect: 400 });
await call('POST /api/clips', { query: { name: 'not-bvh' }, headers: text, body: 'HIERARCHY x', expect: 422 });
await call('DELETE /api/clips/{name}', { params: { name: 'kick' }, expect: 409 }); // bundled
await call('DELETE /api/clips/{name}', { params: { name: 'my-walk' }, expect: 204 });
await call('DELETE /api/clips/{name}', { params: { name: 'my-walk' }, expect: 404 });
await call('GET /api/clips/{name}', { params: { name: 'nope' }, expect: 404 });
await call('GET /api/templates/{name}', { params: { name: 'nope' }, expect: 404 });
await call('GET /api/mappings/{id}', { params: { id: 'nope' }, expect: 404 });

// 6. Pose recordings (sink.recorder): the document's two examples, and one without poses.
await call('POST /api/recordings/poses', { body: bodyExample('POST /api/recordings/poses', 'poses'), expect: 201 });
await call('POST /api/recordings/poses', { body: bodyExample('POST /api/recordings/poses', 'poses'), expect: 409 });
await call('GET /api/recordings/poses', { expect: 200 }); // one in progress
await sleep(200);
await call('POST /api/recordings/poses/stop', { expect: 200 });
await call('POST /api/recordings/poses/stop', { expect: 409 });
await call('POST /api/recordings/poses', { body: { name: 'bad name' }, expect: 422 });
const everything = bodyExample('POST /api/recordings/poses', 'everything');
await call('POST /api/recordings/poses', { body: everything, expect: 201 });
await sleep(1000);
await call('POST /api/recordings/poses/stop', { expect: 200 });
await call('GET /api/recordings/poses/{file}', { params: { file: `${everything.name}.ndjson` }, expect: 200 }); // every kind of line
await call('POST /api/recordings/poses', { body: { name: 'gestures-only', topics: ['gesture'] }, expect: 201 });
await call('POST /api/recordings/poses/stop', { expect: 200 });
await call('GET /api/recordings/poses/{file}', { params: { file: 'gestures-only.bvh' }, expect: 422 });
await call('GET /api/recordings/poses/{file}', { params: { file: 'take-1.bvh' }, expect: 200 });
await call('GET /api/recordings/poses/{file}', { params: { file: 'nope.ndjson' }, expect: 404 });

// 7. The pose replay (sensor.pose_replay).
await call('POST /api/replays/poses/start', { body: bodyExample('POST /api/replays/poses/start'), expect: 202 });
await call('POST /api/replays/poses/start', { body: { rate: 0 }, expect: 422 });
await call('POST /api/replays/poses/start', { expect: 202 });
await call('POST /api/replays/poses/stop', { expect: 200 });

// 8. Every GET, with the document's example parameters and without its optional ones.
for (const o of operations.filter((o) => o.method === 'GET')) {
  const expect = o.key === 'GET /ws' ? 426 : Number(Object.keys(o.op.responses).find((s) => s.startsWith('2')));
  await call(o.key, { expect });
  const examples = o.params.filter((p) => p.in === 'query' && p.example !== undefined).map((p) => [p.name, p.example]);
  if (examples.length) await call(o.key, { query: Object.fromEntries(examples), expect });
}

// 9. The writes undid themselves, and every documented response had its request.
if ((await names()) !== before) fail('templates, mappings and clips', `changed: ${before} became ${await names()}`);
const unreachable = { // and why
  'POST /api/templates 500': 'a write that fails (a full disk)',
  'POST /api/pose/reset 409': 'a reset before the first motion sample (the demo streams from the start)',
  'PUT /api/pipeline/stages/{id} 500': 'an overlay write that fails (a full disk)',
  'PUT /api/pipeline/stages/{id} 503': 'more edits waiting than the editor takes',
  'DELETE /api/pipeline/stages/{id}/overlay 409': 'the config file\'s stage that cannot start again',
  'DELETE /api/pipeline/stages/{id}/overlay 500': 'an overlay write that fails',
  'DELETE /api/pipeline/stages/{id}/overlay 503': 'more edits waiting than the editor takes',
  'DELETE /api/pipeline/overlay 409': 'the config file\'s stage that cannot start again',
  'DELETE /api/pipeline/overlay 500': 'an overlay write that fails',
  'DELETE /api/pipeline/overlay 503': 'more edits waiting than the editor takes',
  'GET /api/sensor 503': 'a pipeline that is not running',
  'DELETE /api/calibration/{kind} 500': 'an overlay write that fails',
};
const documented = operations.flatMap((o) => Object.keys(o.op.responses).map((s) => `${o.key} ${s}`));
for (const k of documented.filter((k) => !aimed.has(k) && !unreachable[k])) fail(k, 'no request checks this documented response');
const exercised = documented.filter((k) => aimed.has(k)).length;
console.log(`contract: ${operations.length} operations, ${exercised} of ${documented.length} documented responses ` +
  `checked (${Object.keys(unreachable).join(', ')} cannot be provoked), ${passed + failures.length} checks`);
console.log(`contract: ${passed} passed, ${failures.length} failed`);
process.exitCode = failures.length ? 1 : 0;
