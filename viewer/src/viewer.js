// Posture motion viewer: plays a "posture-view" document (embedded in the page as
// <script type="application/json" id="posture-data">) in 3-D with three.js. Everything it needs is
// in the page; nothing is fetched. World frame as in the project: Z up, X forward, metres.
//
// URL hash options (for snapshots and tests): #frame=N (start at frame N, paused), &ui=0 (hide the
// controls, keep the caption), &w=W&h=H (fixed canvas size).
// window.posture exposes the state to tests: scene, frameCount, frame, setFrame(i), meshCounts(),
// segmentWorldPosition(i), rendered (frames rendered), ready.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

import { buildShapeGeometry } from './shapes.js';
import { clearanceColor, indexColor } from './colors.js';
import { buildUi } from './ui.js';

function parseHash() {
  const out = {};
  for (const part of window.location.hash.replace(/^#/, '').split('&')) {
    if (!part) continue;
    const [k, v] = part.split('=');
    out[decodeURIComponent(k)] = v === undefined ? '' : decodeURIComponent(v);
  }
  return out;
}

function poseMatrix(p) {
  // p = [x, y, z, qx, qy, qz, qw]
  const m = new THREE.Matrix4();
  m.compose(new THREE.Vector3(p[0], p[1], p[2]), new THREE.Quaternion(p[3], p[4], p[5], p[6]), new THREE.Vector3(1, 1, 1));
  return m;
}

function main() {
  const element = document.getElementById('posture-data');
  if (!element) throw new Error('posture viewer: no #posture-data element in the page');
  const data = JSON.parse(element.textContent);
  if (data.format !== 'posture-view') throw new Error('posture viewer: data is not a posture-view document');
  const hash = parseHash();
  const showUi = hash.ui !== '0';

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xf2f4f7);
  document.body.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(40, 1, 0.02, 200);
  camera.up.set(0, 0, 1);

  scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, 2, 6);
  scene.add(sun);

  // Floor: a grid plus a faint plane at the floor height.
  const floorZ = typeof data.floor === 'number' ? data.floor : null;
  const bounds = new THREE.Box3();
  for (const b of data.bounds ? [data.bounds.min, data.bounds.max] : []) bounds.expandByPoint(new THREE.Vector3(...b));
  const size = bounds.isEmpty() ? 4 : Math.max(4, 2 * bounds.getSize(new THREE.Vector3()).length());
  const center = bounds.isEmpty() ? new THREE.Vector3(0, 0, 0.9) : bounds.getCenter(new THREE.Vector3());
  if (floorZ !== null) {
    const grid = new THREE.GridHelper(size, Math.round(size / 0.25), 0x9aa4b0, 0xd0d6dd);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(center.x, center.y, floorZ + 0.0005);
    grid.name = 'floor-grid';
    scene.add(grid);
    const plane = new THREE.Mesh(new THREE.PlaneGeometry(size, size),
      new THREE.MeshLambertMaterial({ color: 0xe4e8ec, side: THREE.DoubleSide }));
    plane.position.set(center.x, center.y, floorZ);
    plane.name = 'floor';
    scene.add(plane);
  }

  const meshes = (data.meshes || []).map((m) => m);
  const obstacleGroup = new THREE.Group();
  obstacleGroup.name = 'obstacles';
  scene.add(obstacleGroup);
  for (const o of data.obstacles || []) {
    const mesh = new THREE.Mesh(buildShapeGeometry(o.shape, meshes),
      new THREE.MeshLambertMaterial({ color: 0xb08d6a, transparent: true, opacity: 0.85 }));
    mesh.applyMatrix4(poseMatrix(o.pose));
    mesh.name = 'obstacle:' + o.name;
    obstacleGroup.add(mesh);
  }

  // The figure: one group per segment, posed per frame; its shapes at their local poses.
  const figureGroup = new THREE.Group();
  figureGroup.name = 'figure';
  scene.add(figureGroup);
  const baseColor = new THREE.Color(0x6f9fd8);
  const selfColor = 0x8e24aa;  // self-pair witness lines (red when the segments interpenetrate)
  const segments = data.segments.map((s, i) => {
    const group = new THREE.Group();
    group.name = 'segment:' + s.name;
    group.matrixAutoUpdate = false;
    const material = new THREE.MeshLambertMaterial({ color: baseColor.clone() });
    for (const shape of s.shapes) {
      const mesh = new THREE.Mesh(buildShapeGeometry(shape, meshes), material);
      mesh.applyMatrix4(poseMatrix(shape.pose));
      mesh.name = 'shape:' + s.name;
      group.add(mesh);
    }
    figureGroup.add(group);
    return { group, material, index: i };
  });

  // Sensors (the figure's sites), drawn on their segments.
  const sensorMaterial = new THREE.MeshBasicMaterial({ color: 0x1b5e20 });
  const sensorGeometry = new THREE.SphereGeometry(0.012, 10, 8);
  const sensorMeshes = [];
  for (const site of data.sensors || []) {
    const m = new THREE.Mesh(sensorGeometry, sensorMaterial);
    m.position.set(...site.p);
    m.name = 'sensor:' + site.name;
    m.visible = false;
    segments[site.segment].group.add(m);
    sensorMeshes.push(m);
  }

  // Witness lines of the closest pairs (updated per frame).
  const witnessGroup = new THREE.Group();
  witnessGroup.name = 'witness';
  witnessGroup.visible = false;
  scene.add(witnessGroup);
  const maxWitness = Math.max(0, ...data.frames.map((f) => (f.witness || []).length));
  const witnessLines = [];
  for (let k = 0; k < maxWitness; ++k) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(new Float32Array(6), 3));
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: 0x333333 }));
    const ends = [0, 1].map(() => {
      const e = new THREE.Mesh(new THREE.SphereGeometry(0.01, 8, 6), new THREE.MeshBasicMaterial({ color: 0x333333 }));
      witnessGroup.add(e);
      return e;
    });
    witnessGroup.add(line);
    witnessLines.push({ line, ends });
  }

  // Witness lines of the closest self pairs (segments that may not touch), updated per frame.
  const selfGroup = new THREE.Group();
  selfGroup.name = 'self';
  selfGroup.visible = false;
  scene.add(selfGroup);
  const maxSelf = Math.max(0, ...data.frames.map((f) => (f.self_witness || []).length));
  const selfLines = [];
  for (let k = 0; k < maxSelf; ++k) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(new Float32Array(6), 3));
    const line = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: selfColor, depthTest: false }));
    line.name = 'self-pair';
    line.renderOrder = 2;
    const ends = [0, 1].map(() => {
      const e = new THREE.Mesh(new THREE.SphereGeometry(0.008, 8, 6),
        new THREE.MeshBasicMaterial({ color: selfColor, depthTest: false }));
      e.renderOrder = 2;
      selfGroup.add(e);
      return e;
    });
    selfGroup.add(line);
    selfLines.push({ line, ends });
  }

  // C-space cells of a reach: points coloured by promising-index.
  let cellPoints = null;
  const collidingColor = new THREE.Color(0xd32f2f);
  if (data.cells && data.cells.points && data.cells.points.length) {
    const pts = data.cells.points;
    const lo = Math.min(...pts.map((p) => p[3]));
    const hi = Math.max(...pts.map((p) => p[3]));
    const pos = new Float32Array(pts.length * 3);
    const col = new Float32Array(pts.length * 3);
    pts.forEach((p, i) => {
      pos.set([p[0], p[1], p[2]], 3 * i);
      const c = p[4] === 0 ? collidingColor : indexColor(hi > lo ? (p[3] - lo) / (hi - lo) : 1);
      col.set([c.r, c.g, c.b], 3 * i);
    });
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
    geometry.setAttribute('color', new THREE.Float32BufferAttribute(col, 3));
    cellPoints = new THREE.Points(geometry, new THREE.PointsMaterial({ size: 0.025, vertexColors: true }));
    cellPoints.name = 'cells';
    scene.add(cellPoints);
  }

  const state = { frame: 0, playing: false, speed: 1, clearanceColors: false, time: 0 };
  const frameCount = data.frames.length;
  const segmentMatrix = new THREE.Matrix4();

  function applyFrame(i) {
    state.frame = Math.max(0, Math.min(frameCount - 1, i | 0));
    const f = data.frames[state.frame];
    const poses = f.segments;
    for (let j = 0; j < segments.length; ++j) {
      const s = segments[j];
      const o = 7 * j;
      segmentMatrix.compose(new THREE.Vector3(poses[o], poses[o + 1], poses[o + 2]),
        new THREE.Quaternion(poses[o + 3], poses[o + 4], poses[o + 5], poses[o + 6]), new THREE.Vector3(1, 1, 1));
      s.group.matrix.copy(segmentMatrix);
      s.group.matrixWorldNeedsUpdate = true;
      if (state.clearanceColors) {
        // The nearer of the obstacles and the figure's other segments; null: nothing within reach.
        const ds = [f.segment_clearance, f.segment_self_clearance].map((a) => (a ? a[j] : null)).filter((d) => d !== null);
        s.material.color.copy(clearanceColor(ds.length ? Math.min(...ds) : Infinity));
      } else {
        s.material.color.copy(baseColor);
      }
    }
    const w = f.witness || [];
    witnessLines.forEach((wl, k) => {
      const visible = k < w.length;
      wl.line.visible = visible;
      wl.ends.forEach((e) => { e.visible = visible; });
      if (!visible) return;
      const [ax, ay, az, bx, by, bz, d] = w[k];
      const attr = wl.line.geometry.getAttribute('position');
      attr.setXYZ(0, ax, ay, az);
      attr.setXYZ(1, bx, by, bz);
      attr.needsUpdate = true;
      wl.line.geometry.computeBoundingSphere();
      const color = d < 0 ? 0xd32f2f : 0x333333;
      wl.line.material.color.setHex(color);
      wl.ends[0].position.set(ax, ay, az);
      wl.ends[1].position.set(bx, by, bz);
      wl.ends.forEach((e) => e.material.color.setHex(color));
    });
    const sw = f.self_witness || [];
    selfLines.forEach((wl, k) => {
      const visible = k < sw.length;
      wl.line.visible = visible;
      wl.ends.forEach((e) => { e.visible = visible; });
      if (!visible) return;
      const [ax, ay, az, bx, by, bz, d] = sw[k];
      const attr = wl.line.geometry.getAttribute('position');
      attr.setXYZ(0, ax, ay, az);
      attr.setXYZ(1, bx, by, bz);
      attr.needsUpdate = true;
      wl.line.geometry.computeBoundingSphere();
      const color = d < 0 ? 0xd32f2f : selfColor;
      wl.line.material.color.setHex(color);
      wl.ends[0].position.set(ax, ay, az);
      wl.ends[1].position.set(bx, by, bz);
      wl.ends.forEach((e) => e.material.color.setHex(color));
    });
    ui.update(state.frame, f);
  }

  const ui = buildUi(data, {
    showControls: showUi,
    onFrame: (i) => { state.playing = false; ui.setPlaying(false); applyFrame(i); render(); },
    onPlay: (playing) => {
      state.playing = playing;
      if (playing && state.frame >= frameCount - 1) applyFrame(0);
      state.time = data.frames[state.frame].t;
      last = performance.now();
    },
    onSpeed: (s) => { state.speed = s; },
    onToggle: (name, on) => {
      if (name === 'sensors') sensorMeshes.forEach((m) => { m.visible = on; });
      if (name === 'witness') witnessGroup.visible = on;
      if (name === 'self') selfGroup.visible = on;
      if (name === 'clearance') state.clearanceColors = on;
      if (name === 'cells' && cellPoints) cellPoints.visible = on;
      applyFrame(state.frame);
      render();
    },
  });

  const controls = new OrbitControls(camera, renderer.domElement);
  const radius = bounds.isEmpty() ? 2 : Math.max(1.2, bounds.getSize(new THREE.Vector3()).length() * 0.5);
  const dist = radius / Math.sin((camera.fov * Math.PI) / 360) * 0.9;
  camera.position.set(center.x + dist * 0.55, center.y - dist * 0.75, center.z + dist * 0.35);
  controls.target.copy(center);
  controls.update();
  controls.addEventListener('change', () => render());

  let rendered = 0;
  function render() {
    renderer.render(scene, camera);
    rendered += 1;
  }

  function resize() {
    const w = hash.w ? Number(hash.w) : window.innerWidth;
    const h = hash.h ? Number(hash.h) : window.innerHeight;
    renderer.setSize(w, h);
    camera.aspect = w / Math.max(1, h);
    camera.updateProjectionMatrix();
    render();
  }
  window.addEventListener('resize', resize);

  let last = performance.now();
  function tick(now) {
    if (state.playing && frameCount > 1) {
      const dt = Math.min(0.25, (now - last) / 1000);
      state.time += dt * state.speed;
      let i = state.frame;
      while (i + 1 < frameCount && data.frames[i + 1].t <= state.time) ++i;
      if (i !== state.frame) applyFrame(i);
      if (state.frame >= frameCount - 1) { state.playing = false; ui.setPlaying(false); }
      render();
    }
    last = now;
    requestAnimationFrame(tick);
  }

  const start = hash.frame !== undefined ? Number(hash.frame) : 0;
  applyFrame(Number.isFinite(start) ? start : 0);
  resize();
  requestAnimationFrame(tick);
  if (hash.frame === undefined && hash.play !== '0' && frameCount > 1 && showUi) {
    state.playing = true;
    state.time = 0;
    ui.setPlaying(true);
  }

  window.posture = {
    scene,
    camera,
    frameCount,
    get frame() { return state.frame; },
    get rendered() { return rendered; },
    get playing() { return state.playing; },
    setFrame(i) { state.playing = false; ui.setPlaying(false); applyFrame(i); render(); return state.frame; },
    setToggle(name, on) { return ui.setToggle(name, on); },
    meshCounts() {
      const count = (g) => { let n = 0; g.traverse((o) => { if (o.isMesh && o.visible) n += 1; }); return n; };
      return { figure: count(figureGroup), obstacles: count(obstacleGroup), segments: segments.length };
    },
    segmentWorldPosition(j) {
      const v = new THREE.Vector3();
      segments[j].group.updateMatrixWorld(true);
      return v.setFromMatrixPosition(segments[j].group.matrixWorld).toArray();
    },
    segmentColor(j) { return segments[j].material.color.toArray(); },
    // The self-pair witness lines as drawn: [{visible, color: [r, g, b], from: [x, y, z], to: [x, y, z]}].
    selfPairLines() {
      return selfLines.map(({ line }) => {
        const a = line.geometry.getAttribute('position');
        return { visible: line.visible && selfGroup.visible, color: line.material.color.toArray(),
          from: [a.getX(0), a.getY(0), a.getZ(0)], to: [a.getX(1), a.getY(1), a.getZ(1)] };
      });
    },
    ready: true,
  };
  document.title = (data.title || 'posture') + ' — ready';
}

try {
  main();
} catch (e) {
  console.error(String(e && e.stack ? e.stack : e));
  const pre = document.createElement('pre');
  pre.textContent = String(e);
  document.body.appendChild(pre);
}
