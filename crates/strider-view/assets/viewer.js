// Strider's run viewer. World frame as in the simulations: x forward, y left, z up (m).
// The run (scene + decimated samples + events) is the JSON in #strider-run; see
// crates/strider-view/src/html.rs for its layout.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const RUN = JSON.parse(document.getElementById('strider-run').textContent);
const SC = RUN.scene;
const M = RUN.motion;

function bytes(b64) {
  const s = atob(b64);
  const u = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
  return u.buffer;
}
// Little-endian, as every platform a browser runs on.
const T = new Float64Array(bytes(M.t));
const F = new Float32Array(bytes(M.frames));
const N = T.length;
const S = M.stride;
const LAY = M.layout;
const NB = SC.bodies.length;
const NF = SC.feet.length;
const T0 = T[0];
const T_END = T[N - 1];
const H = SC.view_height;
const rgb = (c) => new THREE.Color().setRGB(c[0] / 255, c[1] / 255, c[2] / 255, THREE.SRGBColorSpace);

// ---------------------------------------------------------------- sampling at time t
/** Index i and weight a with T[i] <= t <= T[i+1] (clamped at both ends). */
function locate(t) {
  if (t <= T[0]) return [0, 0];
  if (t >= T[N - 1]) return [N - 1, 0];
  let lo = 0, hi = N - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (T[mid] <= t) lo = mid; else hi = mid;
  }
  return [lo, (t - T[lo]) / (T[hi] - T[lo])];
}
const lerpAt = (i, a, off) => {
  const p = F[i * S + off];
  return a === 0 ? p : p + a * (F[(i + 1) * S + off] - p);
};
const vecAt = (i, a, off, out) => out.set(lerpAt(i, a, off), lerpAt(i, a, off + 1), lerpAt(i, a, off + 2));
const qa = new THREE.Quaternion(), qb = new THREE.Quaternion();
function quatAt(i, a, off, out) {
  const b = i * S + off;
  qa.set(F[b], F[b + 1], F[b + 2], F[b + 3]);
  if (a === 0) return out.copy(qa).normalize();
  const c = (i + 1) * S + off;
  qb.set(F[c], F[c + 1], F[c + 2], F[c + 3]);
  return out.slerpQuaternions(qa, qb, a).normalize();
}
/** Last index k with list[k].t <= t, or -1. */
function markAt(list, t) {
  let lo = -1, hi = list.length;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (list[mid].t <= t + 1e-9) lo = mid; else hi = mid;
  }
  return lo;
}

// ---------------------------------------------------------------- renderer, scene, lights
const container = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setSize(window.innerWidth, window.innerHeight);
container.appendChild(renderer.domElement);
const world = new THREE.Scene();
world.background = new THREE.Color(0xeef1f5);
const hemi = new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 1.7);
hemi.position.set(0, 0, 1);
world.add(hemi);
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(2, -3, 5);
world.add(sun);
world.add(sun.target);

// ---------------------------------------------------------------- the walker's bodies
const bodies = SC.bodies.map((b) => {
  const group = new THREE.Group();
  let geo;
  if (b.shape.box) geo = new THREE.BoxGeometry(b.shape.box[0], b.shape.box[1], b.shape.box[2]);
  else if (b.shape.ellipsoid) {
    geo = new THREE.SphereGeometry(1, 40, 20);
    geo.scale(b.shape.ellipsoid[0], b.shape.ellipsoid[1], b.shape.ellipsoid[2]);
  } else geo = new THREE.SphereGeometry(b.shape.sphere, 28, 14);
  const color = rgb(b.color);
  const mesh = new THREE.Mesh(geo, new THREE.MeshLambertMaterial({ color }));
  mesh.position.set(b.centre[0], b.centre[1], b.centre[2]);
  group.add(mesh);
  if (b.shape.box) {
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geo),
      new THREE.LineBasicMaterial({ color: color.clone().multiplyScalar(0.55) }));
    edges.position.copy(mesh.position);
    group.add(edges);
  }
  group.name = b.name;
  world.add(group);
  return group;
});

// ---------------------------------------------------------------- floor and grid
let xMin = Infinity, xMax = -Infinity, yMin = Infinity, yMax = -Infinity;
for (let i = 0; i < N; i++) {
  const x = F[i * S], y = F[i * S + 1];
  xMin = Math.min(xMin, x); xMax = Math.max(xMax, x);
  yMin = Math.min(yMin, y); yMax = Math.max(yMax, y);
}
const margin = 2.5 * H;
xMin = Math.floor(xMin - margin); xMax = Math.ceil(xMax + margin);
yMin = Math.floor(yMin - margin); yMax = Math.ceil(yMax + margin);
const floorMat = new THREE.MeshLambertMaterial({ color: 0xd9dbde });
const gridMat = new THREE.LineBasicMaterial({ color: 0xa9adb3 });
const GRID = 0.5;
function floorPart(x0, x1, z) {
  if (x1 <= x0) return;
  const plane = new THREE.Mesh(new THREE.PlaneGeometry(x1 - x0, yMax - yMin), floorMat);
  plane.position.set((x0 + x1) / 2, (yMin + yMax) / 2, z);
  world.add(plane);
  const pts = [];
  for (let x = Math.ceil(x0 / GRID) * GRID; x <= x1 + 1e-9; x += GRID) pts.push(x, yMin, z + 1e-3, x, yMax, z + 1e-3);
  for (let y = Math.ceil(yMin / GRID) * GRID; y <= yMax + 1e-9; y += GRID) pts.push(x0, y, z + 1e-3, x1, y, z + 1e-3);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
  world.add(new THREE.LineSegments(g, gridMat));
}
// The contact model's floor (strider-contact's FloorShape): {kind: 'flat', z} or
// {kind: 'step', x, before, after}.
function floorHeight(x) {
  const s = SC.floor;
  if (s.kind === 'flat') return s.z;
  return x < s.x ? s.before : s.after;
}
if (SC.floor.kind === 'flat') floorPart(xMin, xMax, SC.floor.z);
else {
  const s = SC.floor;
  floorPart(xMin, s.x, s.before);
  floorPart(s.x, xMax, s.after);
  const lo = Math.min(s.before, s.after), hi = Math.max(s.before, s.after);
  if (hi - lo > 1e-6) {
    const riser = new THREE.Mesh(new THREE.PlaneGeometry(yMax - yMin, hi - lo),
      new THREE.MeshLambertMaterial({ color: 0xb9bcc1, side: THREE.DoubleSide }));
    riser.rotation.set(Math.PI / 2, Math.PI / 2, 0);
    riser.position.set(s.x, (yMin + yMax) / 2, (lo + hi) / 2);
    world.add(riser);
  }
}

// ---------------------------------------------------------------- overlays
const prints = new THREE.Group();
world.add(prints);
const printMeshes = M.touchdowns.map((td) => {
  const geo = new THREE.CircleGeometry(1, 40);
  if (SC.footprint.ellipse) geo.scale(SC.footprint.ellipse[0], SC.footprint.ellipse[1], 1);
  else geo.scale(SC.footprint.disc, SC.footprint.disc, 1);
  const m = new THREE.Mesh(geo, new THREE.MeshBasicMaterial({
    color: rgb(SC.feet[td.foot].color), transparent: true, opacity: 0.45, depthWrite: false,
  }));
  m.position.set(td.point[0], td.point[1], td.point[2] + 2e-3);
  m.rotation.z = td.yaw;
  m.visible = false;
  prints.add(m);
  return m;
});

const forceColor = new THREE.Color(RUN.overlay.force);
// A force arrow: a shaft (unit length along +y, scaled) and a cone head, drawn over the
// bodies (a force acts at the sole, often inside the foot or along a leg).
const forceMat = new THREE.MeshBasicMaterial({ color: forceColor, depthTest: false });
const shaftGeo = new THREE.CylinderGeometry(1, 1, 1, 12).translate(0, 0.5, 0);
const headGeo = new THREE.ConeGeometry(1, 1, 16).translate(0, 0.5, 0);
const R_SHAFT = 0.009 * H / 1.7, R_HEAD = 0.026 * H / 1.7, L_HEAD = 0.07 * H / 1.7;
const UP = new THREE.Vector3(0, 1, 0);
const arrows = SC.feet.map(() => {
  const g = new THREE.Group();
  const shaft = new THREE.Mesh(shaftGeo, forceMat);
  const head = new THREE.Mesh(headGeo, forceMat);
  shaft.renderOrder = head.renderOrder = 10;
  g.add(shaft, head);
  g.userData = { shaft, head };
  world.add(g);
  return g;
});
function setArrow(g, from, dir, len) {
  const head = Math.min(L_HEAD, 0.45 * len);
  g.position.copy(from);
  g.quaternion.setFromUnitVectors(UP, dir);
  g.userData.shaft.scale.set(R_SHAFT, len - head, R_SHAFT);
  g.userData.head.scale.set(R_HEAD, head, R_HEAD);
  g.userData.head.position.set(0, len - head, 0);
}

const comColor = new THREE.Color(RUN.overlay.com);
const com = new THREE.Mesh(new THREE.SphereGeometry(0.022 * H / 1.7, 20, 10), new THREE.MeshBasicMaterial({ color: comColor }));
const comShadow = new THREE.Mesh(new THREE.RingGeometry(0.018 * H / 1.7, 0.032 * H / 1.7, 32),
  new THREE.MeshBasicMaterial({ color: comColor, side: THREE.DoubleSide }));
const comLineGeo = new THREE.BufferGeometry();
comLineGeo.setAttribute('position', new THREE.Float32BufferAttribute([0, 0, 0, 0, 0, 0], 3));
const comLine = new THREE.Line(comLineGeo, new THREE.LineBasicMaterial({ color: comColor }));
const comGroup = new THREE.Group();
comGroup.add(com, comShadow, comLine);
world.add(comGroup);

const pathPts = new Float32Array(3 * N);
for (let i = 0; i < N; i++) {
  pathPts[3 * i] = F[i * S]; pathPts[3 * i + 1] = F[i * S + 1]; pathPts[3 * i + 2] = F[i * S + 2];
}
const pathGeo = new THREE.BufferGeometry();
pathGeo.setAttribute('position', new THREE.BufferAttribute(pathPts, 3));
const path = new THREE.Line(pathGeo, new THREE.LineBasicMaterial({ color: new THREE.Color(RUN.overlay.path) }));
path.frustumCulled = false;
world.add(path);

// ---------------------------------------------------------------- cameras and views
// side, front, top: orthographic, H metres tall at zoom 1, still until the walker nears the
// frame's edge (a dead zone), then panning with it; follow: perspective, chasing the CoM.
const ortho = new THREE.OrthographicCamera(-1, 1, 1, -1, 0.01, 500);
const persp = new THREE.PerspectiveCamera(35, 1, 0.02, 1000);
ortho.up.set(0, 0, 1);
persp.up.set(0, 0, 1);
const orbitO = new OrbitControls(ortho, renderer.domElement);
const orbitP = new OrbitControls(persp, renderer.domElement);
for (const c of [orbitO, orbitP]) { c.enableDamping = false; c.screenSpacePanning = true; }
const ELEV = 10 * Math.PI / 180;
const FAR = 40;
const OFFSETS = {
  side: new THREE.Vector3(0, -FAR * Math.cos(ELEV), FAR * Math.sin(ELEV)),
  front: new THREE.Vector3(FAR * Math.cos(ELEV), 0, FAR * Math.sin(ELEV)),
  top: new THREE.Vector3(0, -1e-3, FAR),
  follow: new THREE.Vector3(2.3, -3.3, 1.1).multiplyScalar(H / 1.7),
};
let view = 'side';
let trackX = new Float32Array(N), trackY = new Float32Array(N);
const COM = LAY.com;
function deadZone(out, off, halfWidth) {
  const d = Math.max(0, halfWidth - 0.45 * H);
  let c = F[off];
  for (let i = 0; i < N; i++) {
    const v = F[i * S + off];
    if (v - c > d) c = v - d; else if (c - v > d) c = v + d;
    out[i] = c;
  }
}
function resize() {
  const w = window.innerWidth, h = window.innerHeight, aspect = w / h;
  renderer.setSize(w, h);
  ortho.left = -H / 2 * aspect; ortho.right = H / 2 * aspect; ortho.top = H / 2; ortho.bottom = -H / 2;
  ortho.updateProjectionMatrix();
  persp.aspect = aspect;
  persp.updateProjectionMatrix();
  deadZone(trackX, COM, H / 2 * aspect);
  deadZone(trackY, COM + 1, view === 'top' ? H / 2 : H / 2 * aspect);
}
const tmp = new THREE.Vector3();
function target(t, out) {
  const [i, a] = locate(t);
  vecAt(i, a, COM, tmp);
  const tx = a === 0 ? trackX[i] : trackX[i] + a * (trackX[i + 1] - trackX[i]);
  const ty = a === 0 ? trackY[i] : trackY[i] + a * (trackY[i + 1] - trackY[i]);
  const zc = floorHeight(tmp.x) + 0.3 * H;
  if (view === 'side') return out.set(tx, tmp.y, zc);
  if (view === 'front') return out.set(tmp.x, ty, zc);
  if (view === 'top') return out.set(tx, ty, floorHeight(tmp.x));
  return out.set(tmp.x, tmp.y, floorHeight(tmp.x) + 0.45 * H);
}
const lastTarget = new THREE.Vector3();
const camera = () => (view === 'follow' ? persp : ortho);
const orbit = () => (view === 'follow' ? orbitP : orbitO);
function setView(v, t) {
  view = OFFSETS[v] ? v : 'side';
  resize();
  orbitO.enabled = view !== 'follow';
  orbitP.enabled = view === 'follow';
  target(t, lastTarget);
  const cam = camera();
  cam.position.copy(lastTarget).add(OFFSETS[view]);
  if (cam.isOrthographicCamera) { cam.zoom = 1; cam.updateProjectionMatrix(); }
  orbit().target.copy(lastTarget);
  orbit().update();
  for (const b of document.querySelectorAll('.views button')) b.classList.toggle('on', b.dataset.view === view);
}
const delta = new THREE.Vector3();
function track(t) {
  target(t, delta);
  delta.sub(lastTarget);
  lastTarget.add(delta);
  camera().position.add(delta);
  orbit().target.add(delta);
  orbit().update();
}

// ---------------------------------------------------------------- panel
const $ = (id) => document.getElementById(id);
$('p-title').textContent = RUN.title;
for (const [k, v] of M.info) {
  const tr = document.createElement('tr');
  const th = document.createElement('th'); th.textContent = k;
  const td = document.createElement('td'); td.textContent = v;
  tr.append(th, td);
  $('p-info').append(tr);
}
const totalSteps = M.steps.length;
const hasAligner = M.steps.some((s) => s.aligner);
$('r-aligner').hidden = !hasAligner;
function panel(t, i, a) {
  $('p-time').textContent = `${t.toFixed(3)} s of ${T_END.toFixed(2)} s`;
  const k = markAt(M.steps, t);
  const st = k >= 0 ? M.steps[k] : null;
  $('p-step').textContent = st ? `${st.number} of ${totalSteps}${st.note ? ' · ' + st.note : ''}` : '–';
  const s = markAt(M.states, t);
  $('p-state').textContent = s >= 0 ? M.states[s].label : '–';
  if (hasAligner) $('p-aligner').textContent = st && st.aligner ? `kp ${+st.aligner[0].toFixed(3)} N m/rad, kd ${+st.aligner[1].toFixed(3)} N m s/rad` : '–';
  const v = lerpAt(i, a, LAY.speed);
  const done = k >= 1 ? M.steps[k - 1] : null;
  const prev = done && done.speed != null ? `; last step ${done.speed.toFixed(3)} m/s` : '';
  $('p-speed').textContent = `${v.toFixed(3)} m/s forward (CoM)${prev}`;
  // The fall is shown from its time on (or from the record's end, if that came first).
  const fell = M.fall && t >= Math.min(M.fall.t, T_END) - 1e-9;
  $('r-fall').hidden = !fell;
  $('p-fall').textContent = fell ? `at ${M.fall.t.toFixed(3)} s: ${M.fall.reason}` : '';
}

// ---------------------------------------------------------------- one picture at time t
const pos = new THREE.Vector3(), quat = new THREE.Quaternion(), pt = new THREE.Vector3(), fv = new THREE.Vector3();
const show = { prints: true, forces: true, com: true, path: true };
const OVERLAYS = [['o-prints', 'prints'], ['o-forces', 'forces'], ['o-com', 'com'], ['o-path', 'path']];
function draw(t) {
  const [i, a] = locate(t);
  for (let b = 0; b < NB; b++) {
    vecAt(i, a, 7 * b, pos);
    quatAt(i, a, 7 * b + 3, quat);
    bodies[b].position.copy(pos);
    bodies[b].quaternion.copy(quat);
  }
  for (let f = 0; f < NF; f++) {
    const off = LAY.contacts + 6 * f;
    vecAt(i, a, off, pt);
    vecAt(i, a, off + 3, fv);
    const n = fv.length();
    const on = show.forces && n > 0.01 * SC.weight;
    arrows[f].visible = on;
    if (on) setArrow(arrows[f], pt, fv.divideScalar(n), n * SC.force_scale);
  }
  vecAt(i, a, COM, pos);
  const zf = floorHeight(pos.x);
  com.position.copy(pos);
  comShadow.position.set(pos.x, pos.y, zf + 3e-3);
  const lp = comLineGeo.attributes.position;
  lp.setXYZ(0, pos.x, pos.y, pos.z); lp.setXYZ(1, pos.x, pos.y, zf + 3e-3); lp.needsUpdate = true;
  comGroup.visible = show.com;
  const shown = markAt(M.touchdowns, t);
  printMeshes.forEach((m, k) => { m.visible = show.prints && k <= shown; });
  path.visible = show.path;
  pathGeo.setDrawRange(0, i + 1);
  panel(t, i, a);
  track(t);
  renderer.render(world, camera());
}

// ---------------------------------------------------------------- time, playback, fragment
let tNow = T0, playing = false, speed = 1, last = null;
const slider = $('s-time');
slider.min = T0; slider.max = T_END;
const clampT = (t) => Math.min(T_END, Math.max(T0, t));
function setPlaying(p) {
  playing = p && tNow < T_END;
  $('b-play').textContent = playing ? 'pause' : 'play';
  last = null;
  if (!playing) writeFragment();
}
function seek(t) { tNow = clampT(t); slider.value = tNow; }
let extra = '';
function writeFragment() {
  const frag = `#t=${+tNow.toFixed(4)}&view=${view}${speed !== 1 ? '&speed=' + speed : ''}${extra}`;
  if (location.hash !== frag) history.replaceState(null, '', frag);
}
function readFragment() {
  const p = new URLSearchParams(location.hash.slice(1));
  const v = p.get('view');
  const sp = parseFloat(p.get('speed'));
  if (sp >= 0.1 && sp <= 4) { speed = sp; $('s-speed').value = String(sp); }
  // ui=0 hides the panel and the controls, overlays=0 the overlays: clean pictures.
  const ui = p.get('ui') !== '0';
  for (const id of ['panel', 'bar', 'help']) $(id).hidden = !ui;
  if (p.get('overlays') === '0') {
    for (const [id, key] of OVERLAYS) { show[key] = false; $(id).checked = false; }
  }
  extra = (ui ? '' : '&ui=0') + (p.get('overlays') === '0' ? '&overlays=0' : '');
  const t = parseFloat(p.get('t'));
  const hasT = Number.isFinite(t);
  if (hasT) seek(t);
  setView(v || view, tNow);
  return hasT;
}
function touchdownStep(dir) {
  const times = M.touchdowns.map((td) => td.t);
  const k = dir > 0 ? times.findIndex((x) => x > tNow + 1e-6) : times.map((x) => x < tNow - 1e-6).lastIndexOf(true);
  seek(k >= 0 ? times[k] : (dir > 0 ? T_END : T0));
  setPlaying(false);
}
$('b-play').onclick = () => { if (tNow >= T_END) seek(T0); setPlaying(!playing); };
$('b-prev').onclick = () => touchdownStep(-1);
$('b-next').onclick = () => touchdownStep(1);
slider.oninput = () => { tNow = parseFloat(slider.value); setPlaying(false); };
$('s-speed').onchange = (e) => { speed = parseFloat(e.target.value); writeFragment(); };
for (const b of document.querySelectorAll('.views button')) b.onclick = () => { setView(b.dataset.view, tNow); writeFragment(); };
for (const [id, key] of OVERLAYS)
  $(id).onchange = (e) => { show[key] = e.target.checked; };
window.addEventListener('keydown', (e) => {
  if (e.target.tagName === 'INPUT' && e.target.type !== 'checkbox' && e.target.type !== 'range') return;
  if (e.key === ' ') { e.preventDefault(); $('b-play').click(); }
  else if (e.key === 'ArrowLeft') touchdownStep(-1);
  else if (e.key === 'ArrowRight') touchdownStep(1);
  else if ('1234'.includes(e.key) && e.key.length === 1) { setView(['side', 'front', 'top', 'follow'][+e.key - 1], tNow); writeFragment(); }
});
window.addEventListener('hashchange', () => { readFragment(); setPlaying(false); });
window.addEventListener('resize', () => setView(view, tNow));

function frame(now) {
  if (playing) {
    if (last !== null) tNow = clampT(tNow + (now - last) / 1000 * speed);
    last = now;
    slider.value = tNow;
    if (tNow >= T_END) setPlaying(false);
  }
  draw(tNow);
  requestAnimationFrame(frame);
}

// Opened with a time in the fragment: hold that picture (reproducible); without: play.
const fromFragment = readFragment();
draw(tNow);
document.documentElement.dataset.readyMs = performance.now().toFixed(1);
document.documentElement.dataset.status = 'ready';
setPlaying(!fromFragment);
requestAnimationFrame(frame);
