// The viewer's entry: the 3D scene (orbit camera, floor grid, shadows), the stream connection,
// the live panels and the authoring panels. State for scripts and tests is in window.marionette.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { api, api_token, guarded, show_error } from './api.js';
import { stream_connection } from './connection.js';
import { pose_buffer } from './pose_buffer.js';
import { avatar } from './avatar.js';
import { load_vrm } from './vrm_avatar.js';
import { clip_preview } from './clip_preview.js';
import { motion_plots } from './plots.js';
import { level_named, quality_controller } from './quality.js';
import { gesture_panel } from './gesture_panel.js';
import { narrator } from './narrator.js';
import { authoring } from './authoring.js';
import { seed_demo } from './demo_seed.js';
import { sensor_panel } from './sensor_panel.js';
import { calibration_panel } from './calibration_panel.js';

const $ = (id) => document.getElementById(id);

const state = {
  connected: false,
  frames: 0,         // pose frames received
  rendered: 0,       // animation frames drawn
  gestures: 0,       // gesture events received
  lastPose: null,
  lastGesture: null,
  story: null,       // the line over the avatar: {kind, line, history} (narrator.js)
  skeleton: null,
  reconnects: 0,
  render_ms: 0,      // smoothed time of one scene render (CPU side), ms
  plot_ms: 0,        // smoothed time of drawing the plots, ms
  frame_ms: 0,       // the page's own work in the last animation frame (pose, render, plots), ms
  avatar: 'built-in', // or 'vrm:<file name>' once the user loaded their own
  vrm_bones: 0,      // how many of the skeleton's bones the loaded VRM has
  preview: null,     // {clip, t, duration} while a clip plays in place of the live poses
  sensor: null,      // the latest sensor report (Connect tab, while shown)
  imu: 0,            // raw samples received (topic imu, while the Connect tab is shown)
  calibration: null, // the latest GET /api/calibration (Connect tab, while shown)
  quality: null,     // the adaptive quality: {level, pinned, changes, fps, history} (quality.js)
  camera: () => camera.position.toArray(),
  // Local rotation [x, y, z, w] of a bone of the built-in avatar ('built-in') or of the loaded
  // VRM's own (raw) bone ('vrm'), for tests and scripts.
  bone_rotation: (name, which = 'built-in') => {
    const node = which === 'vrm' ? custom && custom.vrm.humanoid.getRawBoneNode(name) : body.bones.get(name);
    return node ? node.quaternion.toArray() : null;
  },
};
window.marionette = state;

// --- scene -----------------------------------------------------------------------------------
// The rendering quality adapts to the machine (quality.js); ?quality=high|medium|low|lowest pins
// a level (the browser tests pin low: software rendering, no GPU).
const pinned_quality = level_named(new URLSearchParams(location.search).get('quality'));
const quality = new quality_controller({
  start: pinned_quality ? pinned_quality.name : localStorage.getItem('marionette.quality') || 'high',
  pinned: !!pinned_quality,
  on_change: (level) => apply_quality(level),
});
let canvas = $('scene');
let msaa = quality.level.antialias;  // what the context was made with (it may lack MSAA anyway)
let renderer = make_renderer(msaa);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xdfe5ee);
const fog = new THREE.Fog(0xdfe5ee, 8, 20);
const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 50);
camera.position.set(2.2, 1.6, 3.2);
const controls = new OrbitControls(camera, canvas);
controls.target.set(0, 0.9, 0);
controls.enableDamping = true;
controls.update();
scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 1.4));
const sun = new THREE.DirectionalLight(0xffffff, 2.2);
sun.position.set(2.5, 5, 3);
sun.castShadow = true;
sun.shadow.mapSize.set(1024, 1024);
Object.assign(sun.shadow.camera, { left: -2, right: 2, top: 2, bottom: -2, near: 0.5, far: 12 });
scene.add(sun);
const floor_materials = { cheap: new THREE.MeshLambertMaterial({ color: 0xc9d1dc }), standard: new THREE.MeshStandardMaterial({ color: 0xc9d1dc, roughness: 0.95 }) };
const floor = new THREE.Mesh(new THREE.PlaneGeometry(20, 20), floor_materials.standard);
floor.rotation.x = -Math.PI / 2;
floor.receiveShadow = true;
scene.add(floor);
const grid = new THREE.GridHelper(10, 20, 0x7a8698, 0xa9b3c2);
grid.position.y = 0.001;
scene.add(grid);
const body = new avatar(scene, { cheap: quality.level.cheap });
let custom = null;  // the user's VRM avatar, when loaded
const poses = new pose_buffer();

function resize() {
  const w = canvas.clientWidth, h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * renderer.getPixelRatio()) || canvas.height !== Math.round(h * renderer.getPixelRatio())) {
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
  }
}

// MSAA is chosen when a WebGL context is made: a level that changes it gets a fresh canvas.
function make_renderer(antialias) {
  const r = new THREE.WebGLRenderer({ canvas, antialias });
  r.shadowMap.type = THREE.PCFShadowMap;
  return r;
}

function apply_quality(level) {
  if (level.antialias !== msaa) {
    const fresh = canvas.cloneNode(false);
    canvas.replaceWith(fresh);
    renderer.forceContextLoss();
    renderer.dispose();
    canvas = fresh;
    msaa = level.antialias;
    renderer = make_renderer(msaa);
    sun.shadow.map = null;  // a render target of the old context
    controls.connect(canvas);
  }
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, level.pixel_ratio));
  renderer.shadowMap.enabled = level.shadows;
  scene.fog = level.fog ? fog : null;
  floor.material = level.cheap ? floor_materials.cheap : floor_materials.standard;
  body.set_cheap(level.cheap);
  // shadows and fog are compiled into the shaders: every material in the scene needs new ones
  scene.traverse((o) => { for (const m of [].concat(o.material || [])) m.needsUpdate = true; });
  plot_every_ms = level.plot_hz ? 1000 / level.plot_hz : 0;
  if (!quality.pinned) localStorage.setItem('marionette.quality', level.name);
  $('stat-quality').textContent = `${level.name} (${quality.pinned ? 'pinned' : 'auto'})`;
  state.quality = quality.state();
}
let plot_every_ms = 0, plotted_at = -Infinity;

// --- live panels -----------------------------------------------------------------------------
const plots = new motion_plots($('plot-accel'), $('plot-gyro'));
const gestures = new gesture_panel($('gesture-log'), $('candidates'));
const previewer = new clip_preview();
const author = new authoring({ preview: (name) => preview_clip(name) });
const story = new narrator($('story'), { mappings: () => (author.mappings_loaded ? author.mappings : null) });
// The Connect tab: its panels want the topics imu and sensor only while it is shown.
const own_topics = ['pose', 'gesture', 'motion'];
const sensor = new sensor_panel({
  set_topics: (extra) => connection.set_topics([...own_topics, ...extra]),
  on_changed: () => refresh_pipeline(),
});
const calibration = new calibration_panel();

// Plays a clip on the avatar until stopped; the live poses keep arriving underneath.
async function preview_clip(name) {
  if (!name) { show_error('preview', 'choose a clip first'); return; }
  const ok = await guarded('preview', async () => { await previewer.play(name); return true; });
  if (!ok) return;
  $('preview-clip').textContent = name;
  $('preview-state').hidden = false;
}
$('preview-stop').addEventListener('click', () => {
  previewer.stop();
  state.preview = null;
  $('preview-state').hidden = true;
});
let highlight_until = 0;

function on_gesture(e) {
  state.gestures += 1;
  state.lastGesture = e;
  plots.add_gesture(e);
  gestures.add(e);
  story.on_gesture(e);
  state.story = { kind: story.kind, line: story.line, history: story.history };
  if (e.event === 'recognized') {
    const mapped = author.mappings.filter((m) => m.gesture === e.name).flatMap((m) => author.bones_of(m.joints));
    body.highlight(mapped);
    highlight_until = performance.now() + 3000;
  }
}

function on_message(m) {
  switch (m.type) {
    case 'skeleton':
      state.skeleton = m;
      body.build(m.bones || []);
      if (custom) custom.set_skeleton(m.bones);
      poses.clear();
      plots.reset();
      break;
    case 'pose':
      state.frames += 1;
      state.lastPose = m;
      poses.push(m, performance.now() / 1000);
      break;
    case 'motion':
      plots.add_motion(m);
      story.on_motion(m);
      state.story = { kind: story.kind, line: story.line, history: story.history };
      break;
    case 'gesture':
      on_gesture(m);
      break;
    case 'imu':
      state.imu += 1;
      sensor.on_imu(m);
      break;
    case 'sensor':
      sensor.on_report(m);
      break;
    case 'error':
      // an older daemon without the topic `sensor`: the Connect tab polls for its reports instead
      if (m.error === 'invalid topics' && /sensor/.test(String(m.detail))) { sensor.topic_refused(); break; }
      show_error('stream', `${m.error}${m.detail ? ': ' + m.detail : ''}`);
      break;
    default:
      break;
  }
}

let first_connect = true;
function on_state(s, retry_s) {
  state.connected = s === 'connected';
  const badge = $('conn-state');
  badge.className = `state state-${s}`;
  badge.textContent = s === 'disconnected' ? `disconnected, retrying in ${retry_s} s` : s;
  if (s === 'disconnected') explain_refusal(badge, retry_s);
  if (s === 'connected') {
    state.reconnects = connection.reconnects;
    if (!first_connect) refresh_all();  // a restarted daemon may have other data
    first_connect = false;
  }
}

// A stream refused for want of the daemon's token looks like any other failed connection to the
// page (browsers hide the handshake's status): the health endpoint says whether one is needed.
async function explain_refusal(badge, retry_s) {
  let health;
  try {
    health = await api('GET', '/api/health');
  } catch {
    return;  // the daemon is down: the badge says so already
  }
  if (!health.auth || !health.auth.token_required || state.connected) return;
  badge.textContent = api_token()
    ? `refused: the saved API token is not the daemon's (Connect tab); retrying in ${retry_s} s`
    : `refused: the daemon needs its API token (Connect tab); retrying in ${retry_s} s`;
}

const connection = new stream_connection({ topics: own_topics, on_message, on_state });

// --- tabs and toggles ------------------------------------------------------------------------
for (const tab of document.querySelectorAll('#tabs button')) {
  tab.addEventListener('click', () => {
    for (const t of document.querySelectorAll('#tabs button')) {
      t.classList.toggle('active', t === tab);
      t.setAttribute('aria-selected', String(t === tab));
    }
    for (const s of document.querySelectorAll('.tab')) s.classList.toggle('active', s.id === `tab-${tab.dataset.tab}`);
    sensor.set_visible(tab.dataset.tab === 'connect');
    calibration.set_visible(tab.dataset.tab === 'connect');
  });
}
$('plots-on').addEventListener('change', () => {
  for (const c of document.querySelectorAll('.plot')) c.style.display = $('plots-on').checked ? '' : 'none';
});
// --- the user's own VRM avatar ----------------------------------------------------------------
async function use_vrm(file) {
  const loaded = await guarded('avatar', async () => load_vrm(await file.arrayBuffer(), file.name));
  if (!loaded) return;
  if (custom) custom.dispose(scene);
  custom = loaded;
  if (state.skeleton) custom.set_skeleton(state.skeleton.bones);
  scene.add(custom.vrm.scene);
  body.set_visible(false);
  const names = ((state.skeleton && state.skeleton.bones) || []).map((b) => b.name);
  state.vrm_bones = custom.bones_found(names).length;
  state.avatar = `vrm:${file.name}`;
  $('vrm-state').textContent = `${file.name}: ${state.vrm_bones} of ${names.length} bones driven`;
}
$('vrm-file').addEventListener('change', () => { const f = $('vrm-file').files[0]; if (f) use_vrm(f); });
$('vrm-reset').addEventListener('click', () => {
  if (custom) custom.dispose(scene);
  custom = null;
  body.set_visible(true);
  Object.assign(state, { avatar: 'built-in', vrm_bones: 0 });
  $('vrm-file').value = '';
  $('vrm-state').textContent = 'built-in avatar';
});

$('demo-seed').addEventListener('click', async () => {
  const done = await guarded('demo', () => seed_demo({ force: true }));
  if (done !== undefined) await Promise.all([author.refresh_templates(), author.refresh_mappings()]);
});

$('api-token').value = localStorage.getItem('marionette.api_token') || '';
$('api-token-save').addEventListener('click', () => {
  const token = $('api-token').value.trim();
  if (token) localStorage.setItem('marionette.api_token', token); else localStorage.removeItem('marionette.api_token');
  connection.reconnect_now();  // the stream takes the token too
});

// Re-centring puppetry (POST /api/pose/reset): the daemon blends the avatar to the new reference.
for (const mode of ['heading', 'full'])
  $(`reset-${mode}`).addEventListener('click', () => guarded(`${mode} reset`, async () => {
    const r = await api('POST', '/api/pose/reset', { mode });
    $('reset-state').textContent = `${r.mode} reset: the avatar moves there over ${r.blend_s} s`;
  }));

async function refresh_pipeline() {
  await guarded('pipeline', async () => {
    const p = await api('GET', '/api/pipeline');
    const stages = p.stages || [];
    $('pipeline-info').textContent = stages.map((s) => s.id).join(' → ');
    const rec = stages.find((s) => s.params && s.params.segmentation);
    if (rec) plots.set_thresholds(rec.params.segmentation.accel_threshold_g, rec.params.segmentation.gyro_threshold_dps);
  });
}

async function refresh_all() {
  await refresh_pipeline();
  await author.init_done;
  await Promise.all([author.refresh_templates(), author.refresh_mappings(), author.refresh_clips(), sensor.refresh()]);
}

// --- animation loop --------------------------------------------------------------------------
let fps_frames = 0, fps_since = performance.now(), last_now = 0;
function animate(now) {
  requestAnimationFrame(animate);
  const begin = performance.now();
  quality.frame(now);  // before rendering: a level with a new canvas is drawn in this same frame
  resize();
  const pose = previewer.active ? previewer.sample(now / 1000) : poses.sample(now / 1000);
  state.preview = previewer.active ? { clip: previewer.clip, t: previewer.t, duration: previewer.duration } : null;
  if (pose) body.apply(pose);
  if (custom) {
    if (pose) custom.apply(pose);
    custom.update(Math.min((now - (last_now || now)) / 1000, 0.1));
  }
  last_now = now;
  if (highlight_until && now > highlight_until) { body.highlight([]); highlight_until = 0; }
  controls.update();
  const t0 = performance.now();
  renderer.render(scene, camera);
  const t1 = performance.now();
  if ($('plots-on').checked && now - plotted_at >= plot_every_ms) { plots.draw(); plotted_at = now; }
  sensor.draw();
  calibration.draw(now);
  state.render_ms = 0.9 * state.render_ms + 0.1 * (t1 - t0);
  state.plot_ms = 0.9 * state.plot_ms + 0.1 * (performance.now() - t1);
  state.rendered += 1;
  state.frame_ms = performance.now() - begin;
  fps_frames += 1;
  if (now - fps_since >= 1000) {
    $('stat-fps').textContent = Math.round((fps_frames * 1000) / (now - fps_since));
    $('stat-frames').textContent = state.frames;
    const p = state.lastPose;
    $('stat-latency').textContent = p ? `${(poses.delay * 1000).toFixed(0)} ms` : '–';
    state.quality = quality.state();
    fps_frames = 0;
    fps_since = now;
  }
}

async function start() {
  apply_quality(quality.level);
  connection.open();
  requestAnimationFrame(animate);
  // The authoring controls get their handlers at once (init attaches them before its first
  // request): waiting for the pipeline first left a window in which Save submitted the mapping
  // form natively and reloaded the page.
  author.init_done = author.init();
  author.init_done.then(() => {
    story.mappings_known();
    state.story = { kind: story.kind, line: story.line, history: story.history };
  });
  calibration.init();
  await Promise.all([refresh_pipeline(), author.init_done, sensor.init()]);
}
start();
