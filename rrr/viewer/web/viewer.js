// rrr view's page: the point cloud, camera frustums and trajectory of an rrr reconstruct output
// folder, played frame by frame, followed live while the folder grows (polls /api/frames).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const $ = (id) => document.getElementById(id);
window.addEventListener('error', (e) => { $('errors').textContent += String(e.message) + '\n'; });

const container = $('scene');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
container.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x15171c);
// rrr's world is the first camera's OpenCV frame (y down, z forward): turned to three.js's y up.
const world = new THREE.Group();
world.rotation.x = Math.PI;
scene.add(world);
const camera = new THREE.PerspectiveCamera(60, 1, 0.001, 1000);
const controls = new OrbitControls(camera, renderer.domElement);
// Rendered on demand (a change of view, data or sliders), not in a loop: an idle page costs nothing.
let renderPending = false;
function requestRender() {
  if (renderPending) return;
  renderPending = true;
  requestAnimationFrame(() => { renderPending = false; renderer.render(scene, camera); });
}

// Points: per-frame geometry; a shader hides frames after the time slider and points below the
// confidence rank the slider keeps.
const pointMaterial = new THREE.ShaderMaterial({
  uniforms: { threshold: { value: 0.5 }, size: { value: 2.0 } },
  vertexShader: `
    attribute vec3 color;
    attribute float rank;
    varying vec3 vColor;
    varying float vRank;
    uniform float size;
    void main() {
      vColor = color;
      vRank = rank;
      gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
      gl_PointSize = size;
    }`,
  fragmentShader: `
    varying vec3 vColor;
    varying float vRank;
    uniform float threshold;
    void main() {
      if (vRank < threshold) discard;
      gl_FragColor = vec4(vColor, 1.0);
    }`,
});

const state = { frames: [], events: [], stats: [], pointObjects: [], frustums: [], time: 0, follow: true,
                pointsPerFrame: 4000, loading: new Set(), keyframes: new Set(), rejected: [], byOutput: new Map() };
const trajectoryLine = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0xf08c14 }));
const truthLine = new THREE.Line(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x999999 }));
const centres = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ color: 0xffffff, size: 5, sizeAttenuation: false }));
const rejectedMarks = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ color: 0xdc1e1e, size: 9, sizeAttenuation: false }));
world.add(trajectoryLine, truthLine, centres, rejectedMarks);

function poseMatrix(f) {
  const m = new THREE.Matrix4();
  m.set(...f.pose);  // row-major, as Matrix4.set takes it
  return m;
}

function frustum(f, depth, colour) {
  const [fx, fy, cx, cy] = f.intrinsics;
  const corners = [[0, 0], [f.width, 0], [f.width, f.height], [0, f.height]].map(([u, v]) =>
    new THREE.Vector3((u - cx) / fx * depth, (v - cy) / fy * depth, depth));
  const apex = new THREE.Vector3();
  const p = [];
  for (let k = 0; k < 4; k++) p.push(apex, corners[k], corners[k], corners[(k + 1) % 4]);
  const geometry = new THREE.BufferGeometry().setFromPoints(p);
  const lines = new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color: colour }));
  lines.applyMatrix4(poseMatrix(f));
  return lines;
}

function sceneExtent() {
  const box = new THREE.Box3();
  for (const f of state.frames) box.expandByPoint(new THREE.Vector3(f.pose[3], f.pose[7], f.pose[11]));
  const size = box.getSize(new THREE.Vector3());
  return Math.max(size.x, size.y, size.z, 1e-3);
}

async function loadPoints(index) {
  if (state.loading.has(index) || state.pointObjects[index]) return;
  state.loading.add(index);
  try {
    const response = await fetch(`/api/points/${index}?max=${state.pointsPerFrame}`);
    if (!response.ok) return;
    const data = new Float32Array(await response.arrayBuffer());
    const n = data.length / 7;
    const position = new Float32Array(n * 3), color = new Float32Array(n * 3), rank = new Float32Array(n);
    for (let i = 0; i < n; i++) {
      position.set(data.subarray(i * 7, i * 7 + 3), i * 3);
      color.set(data.subarray(i * 7 + 3, i * 7 + 6), i * 3);
      rank[i] = data[i * 7 + 6];
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(position, 3));
    geometry.setAttribute('color', new THREE.BufferAttribute(color, 3));
    geometry.setAttribute('rank', new THREE.BufferAttribute(rank, 1));
    const points = new THREE.Points(geometry, pointMaterial);
    points.visible = index <= state.time;
    state.pointObjects[index] = points;
    world.add(points);
    requestRender();
  } finally {
    state.loading.delete(index);
  }
}

function indexEvents() {
  state.keyframes.clear();
  state.byOutput.clear();
  state.rejected = [];
  const outputOfFrame = new Map();
  let lastOutput = -1;
  for (const e of state.events) {
    if (e.type === 'frame') {
      outputOfFrame.set(e.frame, e.output);
      state.byOutput.set(e.output, { ...e, events: [] });
      lastOutput = e.output;
    } else if (e.type === 'admission' && outputOfFrame.has(e.frame)) {
      state.keyframes.add(outputOfFrame.get(e.frame));
    } else if (e.type === 'rejection') {
      state.rejected.push({ ...e, after: lastOutput });
    }
    if (outputOfFrame.has(e.frame) && state.byOutput.has(outputOfFrame.get(e.frame)) && e.type !== 'frame') {
      state.byOutput.get(outputOfFrame.get(e.frame)).events.push(e);
    }
  }
}

function rebuildCameras() {
  for (const f of state.frustums) world.remove(f);
  state.frustums = [];
  const depth = 0.05 * sceneExtent();
  for (const f of state.frames) {
    const colour = state.keyframes.has(f.index) ? 0x2aaa2a : 0x1e5ac8;
    const lines = frustum(f, depth, colour);
    lines.visible = f.index <= state.time;
    state.frustums.push(lines);
    world.add(lines);
  }
  const path = state.frames.map((f) => new THREE.Vector3(f.pose[3], f.pose[7], f.pose[11]));
  trajectoryLine.geometry.dispose();
  trajectoryLine.geometry = new THREE.BufferGeometry().setFromPoints(path);
  centres.geometry.dispose();
  centres.geometry = new THREE.BufferGeometry().setFromPoints(path);
  const marks = state.rejected.filter((r) => r.after >= 0 && r.after < path.length).map((r) => path[r.after]);
  rejectedMarks.geometry.dispose();
  rejectedMarks.geometry = new THREE.BufferGeometry().setFromPoints(marks);
  applyTime();
}

function applyTime() {
  state.pointObjects.forEach((p, i) => { if (p) p.visible = i <= state.time; });
  state.frustums.forEach((l, i) => { l.visible = i <= state.time; });
  const count = Math.min(state.time + 1, state.frames.length);
  trajectoryLine.geometry.setDrawRange(0, count);
  $('time-label').textContent = String(state.time);
  showFrame(state.time);
  requestRender();
}

function nearestStats(index) {
  let best = null;
  for (const s of state.stats) if (s.frames >= index + 1 && (!best || s.frames < best.frames)) best = s;
  return best;
}

let shown = -1;
function showFrame(index) {
  if (index === shown || index < 0 || index >= state.frames.length) return;
  shown = index;
  const f = state.frames[index];
  $('frame-title').textContent = `frame ${f.stem}` + (state.keyframes.has(index) ? ' (keyframe)' : '');
  $('color').src = `/files/color/${f.stem}.png`;
  $('depth').src = `/files/depth_vis/${f.stem}.png`;
  $('conf').src = `/files/conf_vis/${f.stem}.png`;
  const info = { keyframes_json: state.byOutput.get(index) || '(keyframes.json not written yet)' };
  const stats = nearestStats(index);
  if (stats) info.run_stats = stats;
  info.intrinsics = f.intrinsics;
  $('frame-info').textContent = JSON.stringify(info, null, 1);
}

async function loadGroundTruth() {
  const gt = await (await fetch('/api/ground_truth')).json();
  truthLine.geometry.dispose();
  truthLine.geometry = new THREE.BufferGeometry().setFromPoints(gt.map((p) => new THREE.Vector3(...p)));
  requestRender();
}

let framed = false;
async function poll() {
  try {
    const data = await (await fetch('/api/frames')).json();
    const grew = data.count !== state.frames.length;
    const eventsChanged = data.events.length !== state.events.length;
    state.events = data.events;
    state.stats = data.stats;
    if (grew || eventsChanged) {
      const wasAtEnd = state.time >= state.frames.length - 1;
      state.frames = data.frames;
      indexEvents();
      const slider = $('time');
      slider.max = String(Math.max(0, state.frames.length - 1));
      if (state.follow && wasAtEnd) {
        state.time = Math.max(0, state.frames.length - 1);
        slider.value = String(state.time);
      }
      $('frame-count').textContent = `${state.frames.length} frames`;
      $('frame-count').dataset.count = String(state.frames.length);
      // How many the page saw first: more now means it followed a folder being written.
      if (!('firstCount' in $('frame-count').dataset)) $('frame-count').dataset.firstCount = String(state.frames.length);
      if (!framed && state.frames.length > 0) {
        framed = true;
        const extent = sceneExtent();
        const first = state.frames[0];
        // Start behind and above the first camera, looking along its view (+z in rrr's world).
        const target = new THREE.Vector3(0, 0, 2 * extent).applyMatrix4(world.matrixWorld);
        camera.position.copy(new THREE.Vector3(first.pose[3], first.pose[7] - 0.8 * extent, first.pose[11] - 1.5 * extent).applyMatrix4(world.matrixWorld));
        controls.target.copy(target);
        camera.near = extent * 1e-3;
        camera.far = extent * 1e3;
        camera.updateProjectionMatrix();
        controls.update();
      }
      rebuildCameras();
      for (const f of state.frames) loadPoints(f.index);
      loadGroundTruth();
    }
    $('status').textContent = data.finished ? '(finished)' : '(running: following the folder)';
  } catch (e) {
    $('status').textContent = '(the server does not answer)';
  }
  setTimeout(poll, 1000);
}

// Hovering a camera centre shows that frame; otherwise the time slider's frame is shown.
const raycaster = new THREE.Raycaster();
renderer.domElement.addEventListener('pointermove', (event) => {
  const r = renderer.domElement.getBoundingClientRect();
  const mouse = new THREE.Vector2(((event.clientX - r.left) / r.width) * 2 - 1, -((event.clientY - r.top) / r.height) * 2 + 1);
  raycaster.params.Points.threshold = 0.02 * sceneExtent();
  raycaster.setFromCamera(mouse, camera);
  const hit = raycaster.intersectObject(centres)[0];
  if (hit && hit.index <= state.time) showFrame(hit.index);
});

$('time').addEventListener('input', (e) => { state.time = Number(e.target.value); state.follow = false; applyTime(); });
$('confidence').addEventListener('input', (e) => {
  pointMaterial.uniforms.threshold.value = Number(e.target.value) / 100;
  $('confidence-label').textContent = `${e.target.value} %`;
  requestRender();
});
let playing = null;
$('play').addEventListener('click', () => {
  if (playing) { clearInterval(playing); playing = null; $('play').textContent = 'play'; return; }
  $('play').textContent = 'pause';
  if (state.time >= state.frames.length - 1) state.time = 0;
  playing = setInterval(() => {
    if (state.time >= state.frames.length - 1) { clearInterval(playing); playing = null; $('play').textContent = 'play'; state.follow = true; return; }
    state.time += 1;
    $('time').value = String(state.time);
    applyTime();
  }, 100);
});

function resize() {
  const w = container.clientWidth, h = container.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  requestRender();
}
window.addEventListener('resize', resize);
resize();
world.updateMatrixWorld();
controls.addEventListener('change', requestRender);

fetch('/api/options').then((r) => r.json()).then(async (o) => {
  const first = await (await fetch('/api/frames')).json();
  state.pointsPerFrame = Math.max(500, Math.min(20000, Math.floor(o.point_budget / Math.max(first.count, 1))));
  poll();
});
