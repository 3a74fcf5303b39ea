// view.js: the page of `veggie view`. Two canvases under one camera: the splat (gaussian-splats-3d)
// and the Veggie World (three.js, the GLB's EXT_mesh_gpu_instancing nodes as InstancedMesh); the
// dataset's cameras as frustums; the run's state, metrics.csv and checkpoints polled while training.
//
// URL parameters (for links and the tests): mode=splat|world|split, camera=N (start in view N),
// back=F (step back F times the distance to the subject), w=W&h=H (fixed canvas size in CSS
// pixels), bg=rrggbb, frustums=0, bare=1 (canvas only), still=1 (draw only when asked).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import * as GS from 'gaussian-splats-3d';

const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);
// What the page shows, for people (the status line) and for the tests (window.vwStatus).
const status = (window.vwStatus = {
  splatVersion: 0, worldVersion: 0, splatLoaded: false, splatFrames: 0,
  worldInstances: 0, worldMeshes: 0, cameras: 0, view: -1, mode: '', errors: [],
});
const note = (msg) => { status.errors.push(String(msg)); console.error(msg); };

const bg = new THREE.Color(params.has('bg') ? '#' + params.get('bg') : '#303134');
if (params.get('bare') === '1') document.body.classList.add('bare');
const fixed = params.has('w') && params.has('h') ? [+params.get('w'), +params.get('h')] : null;
if (fixed) {
  const stage = $('stage');
  stage.style.flex = 'none';
  stage.style.width = (params.get('mode') === 'split' ? 2 * fixed[0] : fixed[0]) + 'px';
  stage.style.height = fixed[1] + 'px';
}

function makeRenderer(canvas) {
  const r = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  r.setPixelRatio(fixed ? 1 : window.devicePixelRatio);
  r.setClearColor(bg, 1);
  return r;
}
const splatRenderer = makeRenderer($('canvasSplat'));
const worldRenderer = makeRenderer($('canvasWorld'));
const camera = new THREE.PerspectiveCamera(50, 1, 0.01, 1000);
const controls = new OrbitControls(camera, $('stage'));
controls.enableDamping = false;
let exactView = false; // looking through a dataset camera: keep its exact pose until the user moves
controls.addEventListener('start', () => { exactView = false; });

const splatScene = new THREE.Scene();
const worldScene = new THREE.Scene();
worldScene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
worldScene.add(sun);
const frustumsSplat = new THREE.Group(), frustumsWorld = new THREE.Group();
splatScene.add(frustumsSplat);
worldScene.add(frustumsWorld);

let up = new THREE.Vector3(0, 0, 1);
let views = [];          // the dataset's cameras: {name, split, w, h, fy, center, rot (three.js camera basis)}
let center = new THREE.Vector3(), extent = 1;
let mode = params.get('mode') || 'split';

// ---------------------------------------------------------------- layout and modes
function setMode(m) {
  mode = status.mode = m;
  $('paneSplat').hidden = m === 'world';
  $('paneWorld').hidden = m === 'splat';
  for (const b of document.querySelectorAll('[data-mode]')) b.classList.toggle('on', b.dataset.mode === m);
  resize();
  touch();
}
for (const b of document.querySelectorAll('[data-mode]')) b.onclick = () => setMode(b.dataset.mode);
window.addEventListener('keydown', (e) => {
  const m = { 1: 'splat', 2: 'world', 3: 'split' }[e.key];
  if (m) setMode(m);
});
$('frustums').checked = params.get('frustums') !== '0';
$('frustums').onchange = () => { frustumsSplat.visible = frustumsWorld.visible = $('frustums').checked; };
$('frustums').onchange();

function resize() {
  for (const [pane, r] of [[$('paneSplat'), splatRenderer], [$('paneWorld'), worldRenderer]]) {
    if (pane.hidden) continue;
    const w = fixed ? fixed[0] : pane.clientWidth, h = fixed ? fixed[1] : pane.clientHeight;
    r.setSize(w, h, !fixed);
    if (fixed) { r.domElement.style.width = w + 'px'; r.domElement.style.height = h + 'px'; }
    camera.aspect = w / Math.max(1, h);
  }
  camera.updateProjectionMatrix();
  fitFov();
}
window.addEventListener('resize', resize);

// ---------------------------------------------------------------- cameras
// OpenCV world-to-camera R (rows: the camera's x right, y down, z forward in world coordinates) and
// t; three.js cameras look down -z with +y up.
function viewOf(v) {
  const R = v.R, t = v.t;
  const row = (i) => new THREE.Vector3(R[3 * i], R[3 * i + 1], R[3 * i + 2]);
  const x = row(0), y = row(1), z = row(2);
  const c = new THREE.Vector3(
    -(R[0] * t[0] + R[3] * t[1] + R[6] * t[2]),
    -(R[1] * t[0] + R[4] * t[1] + R[7] * t[2]),
    -(R[2] * t[0] + R[5] * t[1] + R[8] * t[2]));
  const basis = new THREE.Matrix4().makeBasis(x, y.clone().negate(), z.clone().negate());
  const [fx, fy, cx, cy] = v.fx_fy_cx_cy;
  return { name: v.name, split: v.split, w: v.width, h: v.height, fx, fy, cx, cy, center: c,
           forward: z, quat: new THREE.Quaternion().setFromRotationMatrix(basis) };
}

// The point nearest every camera's optical axis (least squares): what the dataset looks at.
function lookAtPoint(vs) {
  const A = new THREE.Matrix3().set(0, 0, 0, 0, 0, 0, 0, 0, 0), b = new THREE.Vector3();
  const a = A.elements;
  for (const v of vs) {
    const d = v.forward;
    const m = [1 - d.x * d.x, -d.x * d.y, -d.x * d.z, -d.y * d.x, 1 - d.y * d.y, -d.y * d.z, -d.z * d.x, -d.z * d.y, 1 - d.z * d.z];
    for (let i = 0; i < 9; i++) a[i] += m[i];
    b.add(v.center.clone().applyMatrix3(new THREE.Matrix3().fromArray(m)));
  }
  if (Math.abs(A.determinant()) < 1e-9) return vs[0].center.clone().addScaledVector(vs[0].forward, 1);
  return b.applyMatrix3(A.clone().invert());
}

function frustumGroup(vs, depth) {
  const g = new THREE.Group();
  vs.forEach((v, i) => {
    const corners = [[0, 0], [v.w, 0], [v.w, v.h], [0, v.h]].map(([px, py]) => {
      const p = new THREE.Vector3((px - v.cx) / v.fx * depth, -(py - v.cy) / v.fy * depth, -depth);
      return p.applyQuaternion(v.quat).add(v.center);
    });
    const o = v.center, line = [];
    for (let k = 0; k < 4; k++) line.push(o, corners[k], corners[k], corners[(k + 1) % 4]);
    const colour = v.split === 'test' ? 0xffa657 : 0x8ab4f8;
    const lines = new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(line),
                                         new THREE.LineBasicMaterial({ color: colour }));
    lines.userData.view = i;
    g.add(lines);
    const pos = [o, ...corners].flatMap((p) => [p.x, p.y, p.z]);
    const geo = new THREE.BufferGeometry();
    geo.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
    geo.setIndex([0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1, 1, 2, 3, 1, 3, 4]);
    const pick = new THREE.Mesh(geo, new THREE.MeshBasicMaterial({ color: colour, transparent: true, opacity: 0.06,
                                                                   side: THREE.DoubleSide, depthWrite: false }));
    pick.userData.view = i;
    g.add(pick);
  });
  return g;
}

// The vertical field of view that shows the whole photo of the camera looked through in the pane's
// shape (wider than the photo's when the pane is narrower than the photo).
let current = null;
function fitFov() {
  if (!current) return;
  const tanY = Math.max(current.h / (2 * current.fy), current.w / (2 * current.fx) / camera.aspect);
  camera.fov = THREE.MathUtils.radToDeg(2 * Math.atan(tanY));
  camera.updateProjectionMatrix();
}

function jumpTo(i) {
  const v = views[i];
  if (!v) return;
  camera.position.copy(v.center);
  camera.quaternion.copy(v.quat);
  current = v;
  fitFov();
  for (const g of [frustumsSplat, frustumsWorld])
    g.traverse((o) => { if (o.userData.view !== undefined) o.visible = o.userData.view !== i; });
  const d = Math.max(1e-3, center.clone().sub(v.center).dot(v.forward));
  controls.target.copy(v.center).addScaledVector(v.forward, d);
  exactView = true;
  touch();
  status.view = i;
  $('photo').hidden = false;
  $('photoName').textContent = `${v.name} (${v.split}, ${v.w}x${v.h})`;
  $('photoImg').src = `/api/photo/${i}`;
}

function frameBox(box) {
  if (box.isEmpty()) return;
  const size = box.getSize(new THREE.Vector3()).length();
  center = box.getCenter(new THREE.Vector3());
  extent = size;
  const side = new THREE.Vector3(1, 0, 0);
  if (Math.abs(side.dot(up)) > 0.9) side.set(0, 1, 0);
  side.addScaledVector(up, -side.dot(up)).normalize();
  camera.position.copy(center).addScaledVector(side, 1.6 * size).addScaledVector(up, 0.5 * size);
  controls.target.copy(center);
  controls.update();
}

async function loadCameras() {
  const cams = await (await fetch('/api/cameras.json')).json();
  up = new THREE.Vector3().fromArray(cams.up).normalize();
  camera.up.copy(up);
  controls.object.up.copy(up);
  controls.update();
  views = cams.views.map(viewOf);
  status.cameras = views.length;
  if (!views.length) return;
  center = lookAtPoint(views);
  const dists = views.map((v) => v.center.distanceTo(center)).sort((a, b) => a - b);
  extent = dists[dists.length >> 1];
  camera.near = extent * 0.01;
  camera.far = extent * 100;
  const depth = 0.08 * extent; // vwScreenOf aims at this depth
  frustumsSplat.add(frustumGroup(views, depth));
  frustumsWorld.add(frustumGroup(views, depth));
  sun.position.copy(up).multiplyScalar(extent).add(new THREE.Vector3(extent * 0.3, extent * 0.2, 0));
  jumpTo(params.has('camera') ? +params.get('camera') : 0);
  if (params.has('back')) { // step back from the view along its axis, to see the cameras around it
    camera.position.sub(controls.target).multiplyScalar(+params.get('back')).add(controls.target);
  }
}

// Click (not drag) on a frustum: look through that camera.
let downAt = null;
$('stage').addEventListener('pointerdown', (e) => { downAt = [e.clientX, e.clientY]; });
$('stage').addEventListener('pointerup', (e) => {
  if (!downAt || Math.hypot(e.clientX - downAt[0], e.clientY - downAt[1]) > 4 || !$('frustums').checked) return;
  // by position: OrbitControls captures the pointer, so the event's target is the stage
  const canvas = [$('canvasSplat'), $('canvasWorld')].find((c) => {
    const r = c.getBoundingClientRect();
    return !c.parentElement.hidden && e.clientX >= r.left && e.clientX < r.right && e.clientY >= r.top &&
           e.clientY < r.bottom;
  });
  if (!canvas) return;
  const r = canvas.getBoundingClientRect();
  const view = pickAt(new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1,
                                        -((e.clientY - r.top) / r.height) * 2 + 1));
  if (view >= 0) jumpTo(view);
});
// The camera whose frustum is nearest along the ray through ndc, or -1.
function pickAt(ndc) {
  const ray = new THREE.Raycaster();
  ray.setFromCamera(ndc, camera);
  const hit = ray.intersectObjects(frustumsWorld.children, true)
    .find((h) => h.object.visible && h.object.userData.view !== undefined);
  return hit ? hit.object.userData.view : -1;
}

// ---------------------------------------------------------------- splat
let splat = null;
async function loadSplat(version) {
  const next = new GS.DropInViewer({
    sharedMemoryForWorkers: false, gpuAcceleratedSort: false, sphericalHarmonicsDegree: 2,
    sceneRevealMode: GS.SceneRevealMode.Instant, logLevel: GS.LogLevel.None,
  });
  await next.addSplatScene(`/api/splat.ply?v=${version}`,
                           { format: GS.SceneFormat.Ply, showLoadingUI: false, progressiveLoad: false,
                             splatAlphaRemovalThreshold: 1 });
  if (splat) { splatScene.remove(splat); splat.dispose(); }
  splat = next;
  splatScene.add(splat);
  status.splatVersion = version;
  status.splatLoaded = true;
  status.splatFrames = 0;
  touch();
}

// ---------------------------------------------------------------- world
let world = null;
async function loadWorld(version) {
  const gltf = await new GLTFLoader().loadAsync(`/api/world.glb?v=${version}`);
  let instances = 0, meshes = 0, tinted = 0;
  gltf.scene.traverse((o) => {
    if (o.isInstancedMesh) { instances += o.count; meshes++; if (o.instanceColor) tinted++; }
  });
  if (world) {
    worldScene.remove(world);
    world.traverse((o) => { if (o.geometry) o.geometry.dispose(); if (o.material) o.material.dispose(); });
  }
  world = gltf.scene;
  worldScene.add(world);
  status.worldVersion = version;
  status.worldInstances = instances;
  status.worldMeshes = meshes;
  // The colour mode (veggie view --color): the GLB's _COLOR_0, which GLTFLoader makes instanceColor.
  status.worldColor = (gltf.parser.json.asset.extras || {}).veggie_color || 'own';
  status.worldTintedMeshes = tinted;
  touch();
  if (!views.length) frameBox(new THREE.Box3().setFromObject(world));
}

// ---------------------------------------------------------------- training: metrics.csv
const palette = ['#e6194b', '#3cb44b', '#ffe119', '#4363d8', '#f58231', '#911eb4', '#46f0f0', '#f032e6', '#bcf60c',
                 '#fabebe', '#008080', '#e6beff', '#9a6324', '#fffac8', '#800000', '#aaffc3', '#808000', '#ffd8b1'];
function parseCsv(text) {
  const lines = text.trim().split('\n');
  const head = lines[0].split(',');
  const rows = lines.slice(1).map((l) => l.split(',').map(Number));
  return { head, rows };
}

function plot(canvas, series, title, logY) {
  const ctx = canvas.getContext('2d'), W = canvas.width, H = canvas.height, L = 38, B = 16, T = 14;
  ctx.clearRect(0, 0, W, H);
  ctx.fillStyle = '#bdc1c6';
  ctx.font = '10px sans-serif';
  ctx.fillText(title, L, 10);
  const all = series.flatMap((s) => s.pts).filter((p) => isFinite(p[1]) && (!logY || p[1] > 0));
  if (all.length < 2) return;
  const f = (y) => (logY ? Math.log10(y) : y);
  const x0 = Math.min(...all.map((p) => p[0])), x1 = Math.max(...all.map((p) => p[0]));
  let y0 = Math.min(...all.map((p) => f(p[1]))), y1 = Math.max(...all.map((p) => f(p[1])));
  if (y1 - y0 < 1e-12) y1 = y0 + 1;
  const X = (x) => L + ((x - x0) / Math.max(1, x1 - x0)) * (W - L - 4);
  const Y = (y) => T + (1 - (f(y) - y0) / (y1 - y0)) * (H - T - B);
  ctx.fillText(logY ? (10 ** y1).toPrecision(2) : y1.toPrecision(3), 2, T + 6);
  ctx.fillText(logY ? (10 ** y0).toPrecision(2) : y0.toPrecision(3), 2, H - B);
  ctx.fillText(String(x1), W - 30, H - 3);
  ctx.fillText('step', L, H - 3);
  for (const s of series) {
    ctx.strokeStyle = s.colour;
    ctx.beginPath();
    s.pts.forEach((p, i) => (i ? ctx.lineTo(X(p[0]), Y(p[1])) : ctx.moveTo(X(p[0]), Y(p[1]))));
    ctx.stroke();
  }
}

let metricsSeen = '';
async function pollMetrics() {
  const r = await fetch('/run/metrics.csv', { cache: 'no-store' });
  if (!r.ok) return;
  const text = await r.text();
  if (text === metricsSeen) return;
  metricsSeen = text;
  const { head, rows } = parseCsv(text);
  if (!rows.length) return;
  const col = (name) => head.indexOf(name);
  const series = (c, colour) => ({ colour, pts: rows.map((r) => [r[0], r[c]]) });
  $('training').hidden = false;
  const last = rows[rows.length - 1];
  $('trainStep').textContent = `step ${last[0]}, ${last[col('gaussians')]} Gaussians, PSNR ${last[col('psnr')].toFixed(2)} dB`;
  plot($('lossPlot'), [series(col('loss'), '#8ab4f8')], 'loss (log)', true);
  const counts = head.map((h, i) => [h, i]).filter(([h]) => h.startsWith('count_'));
  const used = counts.filter(([, i]) => rows.some((r) => r[i] > 0));
  plot($('countPlot'), used.map(([, i], k) => series(i, palette[k % palette.length])), 'Gaussians per vegetable', false);
  $('countLegend').innerHTML = used
    .map(([h, i], k) => `<div><i style="background:${palette[k % palette.length]}"></i>${h.slice(6)} ${last[i]}</div>`)
    .join('');
}

// ---------------------------------------------------------------- state polling
let busy = false, hasMetrics = false, metricsBusy = false;
// metrics.csv on its own clock, so that loading a splat or a world does not hold the curves back
async function pollMetricsOnce() {
  if (!hasMetrics || metricsBusy) return;
  metricsBusy = true;
  await pollMetrics().catch(note);
  metricsBusy = false;
}
async function poll() {
  if (busy) return;
  busy = true;
  try {
    const s = await (await fetch('/api/state.json', { cache: 'no-store' })).json();
    const line = [];
    if (s.splat_kind === 'checkpoint') line.push(`checkpoint of step ${s.step}`);
    if (s.gaussians > 0) line.push(`${s.gaussians} Gaussians`);
    if (s.world_version > 0)
      line.push(`${s.instances} instances of ${s.veggies} vegetables (${s.world_options || 'default world options'})`);
    if (s.splat_version === 0) line.push('waiting for the first checkpoint');
    if (s.error) line.push(s.error);
    $('status').textContent = line.join(' · ');
    $('status').classList.toggle('error', !!s.error);
    if (s.has_cameras && !views.length) await loadCameras().catch(note); // a run that started after the page
    if (s.splat_version > status.splatVersion) await loadSplat(s.splat_version).catch(note);
    if (s.world_version > status.worldVersion) await loadWorld(s.world_version).catch(note);
    hasMetrics = s.has_metrics;
  } catch (e) {
    $('status').textContent = 'the server is gone (veggie view stopped?)';
    $('status').classList.add('error');
  } finally {
    busy = false;
  }
}

// Frames are drawn on demand: a couple after anything changed, and the splat's until its depth
// sort (a worker) has caught up with the camera; an idle page draws nothing. still=1 draws only
// when asked (window.vwDraw(), for the tests: a software WebGL takes seconds over the world).
const still = params.get('still') === '1';
let pendingSplat = 0, pendingWorld = 0;
const touch = () => { pendingSplat = Math.max(pendingSplat, 2); pendingWorld = Math.max(pendingWorld, 2); };
controls.addEventListener('change', touch);
window.addEventListener('resize', touch);
const splatBusy = () => splat && (!splat.viewer.splatRenderReady || splat.viewer.sortRunning);
function drawSplat() {
  splatRenderer.render(splatScene, camera);
  if (splat && splat.viewer.splatRenderReady) status.splatFrames++;
}
function frame() {
  requestAnimationFrame(frame);
  if (!exactView) controls.update();
  if (still) return;
  if (!$('paneSplat').hidden && (pendingSplat > 0 || splatBusy())) {
    drawSplat();
    pendingSplat--;
  }
  if (!$('paneWorld').hidden && pendingWorld > 0) {
    worldRenderer.render(worldScene, camera);
    pendingWorld--;
  }
}
// Draws each shown pane once (the splat after its sort has settled); resolves with data URLs.
window.vwDraw = async () => {
  const out = {};
  if (!$('paneSplat').hidden && splat) {
    for (let i = 0; i < 400 && (splatBusy() || status.splatFrames < 3); i++) {
      drawSplat();
      await new Promise((r) => setTimeout(r, 50));
    }
    drawSplat();
    out.splat = splatRenderer.domElement.toDataURL('image/png');
  }
  if (!$('paneWorld').hidden && world) {
    worldRenderer.render(worldScene, camera);
    out.world = worldRenderer.domElement.toDataURL('image/png');
  }
  return out;
};

// Where the picking surface of camera i's frustum (its far rectangle's centre) is on the world
// canvas, in page pixels, and the camera a click there picks (another's frustum may lie in front);
// null when behind the camera or off the canvas (for the tests' clicks).
window.vwScreenOf = (i) => {
  const v = views[i];
  if (!v) return null;
  const p = new THREE.Vector3(0, 0, -0.08 * extent).applyQuaternion(v.quat).add(v.center).project(camera);
  const r = worldRenderer.domElement.getBoundingClientRect();
  if (p.z > 1 || Math.abs(p.x) > 0.9 || Math.abs(p.y) > 0.9) return null;
  return { x: r.left + (p.x + 1) / 2 * r.width, y: r.top + (1 - p.y) / 2 * r.height,
           picks: pickAt(new THREE.Vector2(p.x, p.y)) };
};
window.vwDebug = { splatRenderer, worldRenderer, splatScene, worldScene, camera };
setMode(mode);
loadCameras().catch(note).finally(() => {
  poll();
  setInterval(poll, 1500);
  setInterval(pollMetricsOnce, 1500);
  requestAnimationFrame(frame);
});
