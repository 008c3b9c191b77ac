// The 3D view: quadrotors oriented by R_i, links, load, desired and actual load paths.
// Everything here is in the z-up display frame (see data.js).

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { locate } from './data.js';

const DESIRED_COLOR = 0xff5a52;
const ACTUAL_COLOR = 0x5b9cff;
const LOAD_COLOR = 0xf2f2f2;
const LINK_COLOR = 0xb8c0cc;
const SLACK_COLOR = 0xe0a43a; // a slack cable, drawn sagging
export const CABLE_POINTS = 25; // points along each link's line
const DOWN = new THREE.Vector3(0, 0, -1); // gravity, +e3 of the stored frame, in the display

// Sag s of a parabola with chord d and arc length l: the midpoint's distance from the
// chord (0 when taut, up to l/2 when both ends meet). The arc of 4 s u (1 - u) over a
// chord d is d/2 sqrt(1 + k^2) + d/(2k) asinh(k), k = 4 s / d, increasing in s: bisection.
// The same curve as python/multilift/figures.py (sag_depth) draws in the snapshot.
export function sagDepth(d, l) {
  if (!(Number.isFinite(d) && Number.isFinite(l)) || l <= 0 || d >= l) return 0;
  d = Math.max(d, 0);
  const arc = (s) => {
    if (s <= 0) return d;
    if (d <= 1e-12 * l) return 2 * s;
    const k = (4 * s) / d;
    return 0.5 * d * Math.sqrt(1 + k * k) + ((0.5 * d) / k) * Math.asinh(k);
  };
  let lo = 0, hi = 0.5 * l;
  for (let it = 0; it < 50; it++) {
    const mid = 0.5 * (lo + hi);
    if (arc(mid) < l) lo = mid; else hi = mid;
  }
  return 0.5 * (lo + hi);
}

// Sets the line `geom` (CABLE_POINTS points) to a cable of length l from a to b: one
// straight segment when slack is false or |b - a| >= l (as links were always drawn), else
// a parabola sagging down, in the plane of the chord and gravity (any plane holding the
// chord when it is vertical). Returns the sag depth drawn.
const _c = new THREE.Vector3();
const _n = new THREE.Vector3();
function drawCable(geom, a, b, l, slack) {
  const attr = geom.attributes.position;
  const d = _c.copy(b).sub(a).length();
  const s = slack ? sagDepth(d, l) : 0;
  if (!(s > 0)) {
    attr.setXYZ(0, a.x, a.y, a.z);
    attr.setXYZ(1, b.x, b.y, b.z);
    attr.needsUpdate = true;
    geom.setDrawRange(0, 2);
    return 0;
  }
  if (d > 0) _c.divideScalar(d); else _c.copy(DOWN);
  _n.copy(DOWN).addScaledVector(_c, -DOWN.dot(_c));
  if (_n.length() < 0.05) _n.crossVectors(_c, Math.abs(_c.x) < 0.9 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 1, 0));
  _n.normalize();
  const count = attr.count;
  for (let j = 0; j < count; j++) {
    const u = j / (count - 1);
    const w = 4 * s * u * (1 - u);
    attr.setXYZ(j, a.x + u * (b.x - a.x) + w * _n.x, a.y + u * (b.y - a.y) + w * _n.y,
      a.z + u * (b.z - a.z) + w * _n.z);
  }
  attr.needsUpdate = true;
  geom.setDrawRange(0, count);
  return s;
}

function labelSprite(text, color, size) {
  const canvas = document.createElement('canvas');
  canvas.width = 64;
  canvas.height = 64;
  const ctx = canvas.getContext('2d');
  ctx.font = 'bold 40px system-ui, sans-serif';
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  ctx.lineWidth = 6;
  ctx.strokeStyle = 'rgba(10, 12, 16, 0.9)';
  ctx.strokeText(text, 32, 34);
  ctx.fillStyle = color;
  ctx.fillText(text, 32, 34);
  const tex = new THREE.CanvasTexture(canvas);
  tex.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: tex, depthTest: false }));
  sprite.scale.set(size, size, 1);
  sprite.renderOrder = 10;
  return sprite;
}

// A small quadrotor in its own display-body frame: arms along +-x and +-y, rotors in
// the x-y plane, thrust axis (-b3 of the stored frame) along +z.
function quadrotorModel(color, arm, index) {
  const g = new THREE.Group();
  const dark = new THREE.MeshStandardMaterial({ color: 0x9aa3b0, roughness: 0.55, metalness: 0.2 });
  const tint = new THREE.MeshStandardMaterial({ color, emissive: color, emissiveIntensity: 0.35, roughness: 0.45 });
  const rotorMat = new THREE.MeshStandardMaterial({
    color, emissive: color, emissiveIntensity: 0.45, roughness: 0.5, transparent: true, opacity: 0.8,
    side: THREE.DoubleSide,
  });
  const w = arm * 0.09;
  const armX = new THREE.Mesh(new THREE.BoxGeometry(2 * arm, w, w), dark);
  const armY = new THREE.Mesh(new THREE.BoxGeometry(w, 2 * arm, w), dark);
  g.add(armX, armY);
  const body = new THREE.Mesh(new THREE.BoxGeometry(arm * 0.42, arm * 0.42, arm * 0.2), tint);
  g.add(body);
  const rotorR = arm * 0.45;
  const rotorGeom = new THREE.CylinderGeometry(rotorR, rotorR, w * 0.35, 28);
  rotorGeom.rotateX(Math.PI / 2); // cylinder axis y -> z: disc in the x-y plane
  const hubGeom = new THREE.CylinderGeometry(w * 0.7, w * 0.7, w * 1.6, 10);
  hubGeom.rotateX(Math.PI / 2);
  for (const [px, py] of [[1, 0], [-1, 0], [0, 1], [0, -1]]) {
    const rotor = new THREE.Mesh(rotorGeom, rotorMat);
    rotor.position.set(px * arm, py * arm, w * 1.2);
    const hub = new THREE.Mesh(hubGeom, dark);
    hub.position.set(px * arm, py * arm, w * 0.5);
    g.add(rotor, hub);
  }
  // heading mark on the front arm (b1)
  const nose = new THREE.Mesh(new THREE.SphereGeometry(w * 1.3, 12, 8), tint);
  nose.position.set(arm, 0, 0);
  g.add(nose);
  // body axis: thrust direction
  const axis = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(0, 0, 0),
    arm * 1.35, color, arm * 0.3, arm * 0.16);
  g.add(axis);
  const label = labelSprite(String(index), '#' + new THREE.Color(color).getHexString(), arm * 0.65);
  label.position.set(0, 0, arm * 1.75);
  g.add(label);
  return g;
}

const BODY_COLOR = 0xc9d3e0; // a rigid-body load: semi-transparent faces, lighter edges
const BODY_EDGE_COLOR = 0xf2f2f2;
const BODY_AXIS_COLORS = [0xe5534b, 0x3fb984, 0x5b9cff]; // b1, b2, b3, as e1, e2, e3

// The shape of a rigid-body load in its display-body frame (P = diag(1, -1, -1) applied
// to the stored body frame), centred at the origin, as a mesh geometry: box a x b x c
// along x, y, z; bar of length L along x (a thin square rod); equilateral triangle of
// side s in the x-y plane, centroid at the origin and one vertex on +x (its other two
// vertices at 120 and 240 degrees in the stored frame, mirrored in y by P).
function shapeGeometry(shape, thickness) {
  if (shape.kind === 'box') return new THREE.BoxGeometry(shape.size[0], shape.size[1], shape.size[2]);
  if (shape.kind === 'bar') {
    const w = Math.max(0.03 * shape.size, thickness);
    return new THREE.BoxGeometry(shape.size, w, w);
  }
  const r = shape.size / Math.sqrt(3); // circumradius
  const v = [0, 1, 2].map((j) => {
    const a = (2 * Math.PI * j) / 3;
    return [r * Math.cos(a), -r * Math.sin(a), 0];
  });
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.BufferAttribute(new Float32Array(v.flat()), 3));
  geom.setIndex([0, 2, 1]); // counter-clockwise seen from display +z (stored -e3, up when level)
  geom.computeVertexNormals();
  return geom;
}

// How far the body's drawing reaches from its centre: its shape's and its attachment
// points'; 0 when it has neither.
function bodyExtent(payload) {
  let r = 0;
  for (const a of payload.attachments) r = Math.max(r, Math.hypot(a[0], a[1], a[2]));
  const sh = payload.shape;
  if (sh) {
    r = Math.max(r, sh.kind === 'box' ? 0.5 * Math.hypot(...sh.size) : sh.kind === 'bar' ? 0.5 * sh.size
      : sh.size / Math.sqrt(3));
  }
  return r;
}

// The rigid-body load as a group in its display-body frame: the shape (semi-transparent,
// with its edges), the body axes b1, b2, b3 (drawn where they point in the display: b2 and
// b3 along -y and -z of that frame) and a small sphere at each attachment point in the
// colour of its vehicle.
function rigidBodyModel(payload, vehicles, meanL) {
  const g = new THREE.Group();
  const extent = bodyExtent(payload);
  if (payload.shape) {
    const geom = shapeGeometry(payload.shape, 0.02 * meanL);
    const faces = new THREE.Mesh(geom, new THREE.MeshStandardMaterial({
      color: BODY_COLOR, roughness: 0.6, metalness: 0.1, transparent: true, opacity: 0.35,
      side: THREE.DoubleSide, depthWrite: false,
    }));
    faces.name = 'load-shape';
    const edges = new THREE.LineSegments(new THREE.EdgesGeometry(geom),
      new THREE.LineBasicMaterial({ color: BODY_EDGE_COLOR }));
    edges.name = 'load-edges';
    g.add(faces, edges);
  }
  const len = Math.max(0.6 * extent, 0.25 * meanL); // visible also on a small body
  const axes = [[1, 0, 0], [0, -1, 0], [0, 0, -1]];
  axes.forEach((d, a) => {
    const arrow = new THREE.ArrowHelper(new THREE.Vector3(...d), new THREE.Vector3(), len,
      BODY_AXIS_COLORS[a], len * 0.18, len * 0.09);
    arrow.name = `load-axis-${a + 1}`;
    g.add(arrow);
  });
  const sphere = new THREE.SphereGeometry(0.035 * meanL, 14, 10);
  payload.attachments.forEach((p, j) => {
    const color = new THREE.Color(vehicles[j] ? vehicles[j].color : '#cccccc').getHex();
    const m = new THREE.Mesh(sphere, new THREE.MeshStandardMaterial({ color, emissive: color, emissiveIntensity: 0.4 }));
    m.position.set(p[0], p[1], p[2]);
    m.name = `attachment-${j + 1}`;
    g.add(m);
  });
  return g;
}

function lineFrom(points, material) {
  const geom = new THREE.BufferGeometry();
  geom.setAttribute('position', new THREE.BufferAttribute(points, 3));
  const line = new THREE.Line(geom, material);
  line.frustumCulled = false;
  return line;
}

// Rotation matrices (row-major, display frame) -> quaternions [x, y, z, w] per frame.
function quaternions(R, frames) {
  const q = new Float32Array(4 * frames);
  const m = new THREE.Matrix4();
  const quat = new THREE.Quaternion();
  for (let k = 0; k < frames; k++) {
    const r = R.subarray(9 * k, 9 * k + 9);
    m.set(r[0], r[1], r[2], 0, r[3], r[4], r[5], 0, r[6], r[7], r[8], 0, 0, 0, 0, 1);
    quat.setFromRotationMatrix(m).normalize();
    if (k > 0) { // keep the sign continuous so that slerp takes the short way
      const d = quat.x * q[4 * k - 4] + quat.y * q[4 * k - 3] + quat.z * q[4 * k - 2] + quat.w * q[4 * k - 1];
      if (d < 0) quat.set(-quat.x, -quat.y, -quat.z, -quat.w);
    }
    q.set([quat.x, quat.y, quat.z, quat.w], 4 * k);
  }
  return q;
}

function lerp3(arr, k, a, out) {
  const i = 3 * k;
  if (a === 0 || i + 3 >= arr.length) return out.set(arr[i], arr[i + 1], arr[i + 2]);
  return out.set(arr[i] + a * (arr[i + 3] - arr[i]), arr[i + 1] + a * (arr[i + 4] - arr[i + 1]),
    arr[i + 2] + a * (arr[i + 5] - arr[i + 2]));
}

function bounds(arrays, from = 0, to = Infinity) {
  const box = new THREE.Box3();
  const v = new THREE.Vector3();
  for (const arr of arrays) {
    if (!arr) continue;
    const end = Math.min(arr.length / 3, to);
    for (let k = from; k < end; k++) {
      v.set(arr[3 * k], arr[3 * k + 1], arr[3 * k + 2]);
      if (Number.isFinite(v.x) && Number.isFinite(v.y) && Number.isFinite(v.z)) box.expandByPoint(v);
    }
  }
  return box;
}

export class ReplayScene {
  constructor(container, run) {
    this.run = run;
    this.container = container;
    this.frames = run.t.length;
    this.trailSeconds = Infinity;
    this.follow = true;
    this.time = run.t[0];

    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    container.appendChild(this.renderer.domElement);
    this.renderer.domElement.setAttribute('aria-label', '3D replay of the run');

    const scene = (this.scene = new THREE.Scene());
    scene.background = new THREE.Color(0x0f131a);
    scene.add(new THREE.HemisphereLight(0xdde6ff, 0x202428, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(3, -2, 6);
    scene.add(sun);

    const lengths = run.vehicles.map((v) => v.linkLength);
    const meanL = lengths.length ? lengths.reduce((s, x) => s + x, 0) / lengths.length : 1;
    this.size = meanL;
    const arm = 0.22 * meanL;

    this.camera = new THREE.PerspectiveCamera(45, 1, 0.01 * meanL, 5000 * Math.max(1, meanL));
    this.camera.up.set(0, 0, 1);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = true;
    this.controls.dampingFactor = 0.12;

    // ground grid below everything, and the stored frame's axes at the origin
    const all = bounds([run.y, run.yd, ...run.vehicles.map((v) => v.x)]);
    const span = all.getSize(new THREE.Vector3());
    const horiz = Math.min(Math.max(span.x, span.y, 4 * meanL) * 1.4, 400);
    const step = Math.pow(10, Math.floor(Math.log10(horiz / 4))) / 2 || 0.5;
    const divisions = Math.max(4, Math.min(200, Math.round(horiz / step)));
    const grid = new THREE.GridHelper(divisions * step, divisions, 0x3a4556, 0x232b37);
    grid.rotation.x = Math.PI / 2; // x-z plane -> x-y plane
    const centre = all.getCenter(new THREE.Vector3());
    grid.position.set(Math.round(centre.x / step) * step, Math.round(centre.y / step) * step,
      all.min.z - 0.3 * meanL);
    scene.add(grid);
    this.addFrameAxes(0.5 * meanL);

    // desired path (dashed) and actual load path (solid)
    this.desired = null;
    if (run.yd) {
      const mat = new THREE.LineDashedMaterial({ color: DESIRED_COLOR, dashSize: 0.06 * meanL, gapSize: 0.045 * meanL });
      this.desired = lineFrom(run.yd, mat);
      this.desired.computeLineDistances();
      scene.add(this.desired);
      this.desiredMark = new THREE.Mesh(new THREE.SphereGeometry(0.045 * meanL, 14, 10),
        new THREE.MeshBasicMaterial({ color: DESIRED_COLOR, wireframe: true }));
      scene.add(this.desiredMark);
    }
    this.trail = lineFrom(run.y, new THREE.LineBasicMaterial({ color: ACTUAL_COLOR }));
    scene.add(this.trail);

    this.load = new THREE.Mesh(new THREE.SphereGeometry(0.055 * meanL, 24, 16),
      new THREE.MeshStandardMaterial({ color: LOAD_COLOR, roughness: 0.35, metalness: 0.2 }));
    scene.add(this.load);

    // A rigid-body load: its shape, body axes and attachment points turn with R_0 about
    // y; the links end at the attachment points. A point load is drawn as it always was.
    this.payload = run.payload;
    this.body = null;
    this.bodyQuats = null;
    this.attach = [];
    if (run.payload) {
      this.body = rigidBodyModel(run.payload, run.vehicles, meanL);
      scene.add(this.body);
      this.bodyQuats = run.payload.R ? quaternions(run.payload.R, this.frames) : null;
      this.attach = run.payload.attachments.map((a) => new THREE.Vector3(a[0], a[1], a[2]));
      this.load.scale.setScalar(0.6); // the centre, smaller: the body axes start there
      this.bodyExtent = bodyExtent(run.payload);
    }
    this.ends = run.vehicles.map(() => new THREE.Vector3());

    this.models = [];
    this.links = [];
    this.linkState = [];
    this.quats = [];
    for (const v of run.vehicles) {
      const model = quadrotorModel(new THREE.Color(v.color).getHex(), arm, v.index);
      scene.add(model);
      this.models.push(model);
      const link = lineFrom(new Float32Array(3 * CABLE_POINTS), new THREE.LineBasicMaterial({ color: LINK_COLOR }));
      scene.add(link);
      this.links.push(link);
      this.quats.push(v.R ? quaternions(v.R, this.frames) : null);
    }

    this.tmp = new THREE.Vector3();
    this.followOffset = new THREE.Vector3();
    this.qa = new THREE.Quaternion();
    this.qb = new THREE.Quaternion();
    this.resize();
    this.setTime(run.t[0]);
    this.resetView();
    this.resizeObserver = new ResizeObserver(() => { this.resize(); this.render(); });
    this.resizeObserver.observe(container);
  }

  addFrameAxes(len) {
    // e1, e2, e3 of the stored frame, drawn where they point in the display (e3 down)
    const axes = [[new THREE.Vector3(1, 0, 0), 0xe5534b, 'e1'], [new THREE.Vector3(0, -1, 0), 0x3fb984, 'e2'],
      [new THREE.Vector3(0, 0, -1), 0x5b9cff, 'e3']];
    for (const [dir, color, name] of axes) {
      const arrow = new THREE.ArrowHelper(dir, new THREE.Vector3(), len, color, len * 0.18, len * 0.09);
      this.scene.add(arrow);
      const label = labelSprite(name, '#' + new THREE.Color(color).getHexString(), len * 0.35);
      label.position.copy(dir).multiplyScalar(len * 1.2);
      this.scene.add(label);
    }
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  // Frames the formation at the current time: centred on the load when following it,
  // far enough that every vehicle fits in the narrower field of view.
  resetView() {
    const { k } = locate(this.run.t, this.time);
    const box = bounds([this.run.y, ...this.run.vehicles.map((v) => v.x)], k, k + 1);
    const target = box.getCenter(new THREE.Vector3());
    this.followOffset = target.clone().sub(this.load.position);
    let radius = 0.5 * this.size;
    for (const m of this.models) radius = Math.max(radius, m.position.distanceTo(target) + 0.35 * this.size);
    radius = Math.max(radius, this.load.position.distanceTo(target) + 0.1 * this.size + (this.bodyExtent || 0));
    const halfV = (this.camera.fov * Math.PI) / 360;
    const halfH = Math.atan(Math.tan(halfV) * this.camera.aspect);
    const dist = (radius / Math.sin(Math.min(halfV, halfH))) * 1.5;
    this.controls.target.copy(target);
    this.camera.position.copy(target).add(new THREE.Vector3(0.62, -0.72, 0.38).normalize().multiplyScalar(dist));
    this.controls.update();
    this.render();
  }

  setTrail(seconds) {
    this.trailSeconds = seconds;
    this.applyTrail();
  }

  setFollow(on) {
    this.follow = on;
    if (on) this.followLoad();
    this.render();
  }

  // Moves camera and orbit centre with the load (keeping the offset set by resetView).
  followLoad() {
    const goal = this.tmp.copy(this.load.position).add(this.followOffset);
    const delta = goal.sub(this.controls.target);
    this.camera.position.add(delta);
    this.controls.target.add(delta);
  }

  applyTrail() {
    const t = this.run.t;
    const { k } = locate(t, this.time);
    let k0 = 0;
    if (this.trailSeconds === 0) {
      this.trail.visible = false;
      if (this.desired) this.desired.visible = false;
      return;
    }
    this.trail.visible = true;
    if (Number.isFinite(this.trailSeconds)) k0 = locate(t, this.time - this.trailSeconds).k;
    this.trail.geometry.setDrawRange(k0, k - k0 + 1);
    if (this.desired) {
      this.desired.visible = true;
      if (Number.isFinite(this.trailSeconds)) this.desired.geometry.setDrawRange(k0, k - k0 + 1);
      else this.desired.geometry.setDrawRange(0, this.frames);
    }
  }

  setTime(time) {
    const run = this.run;
    this.time = Math.min(Math.max(time, run.t[0]), run.t[this.frames - 1]);
    const { k, a } = locate(run.t, this.time);
    lerp3(run.y, k, a, this.load.position);
    if (this.desiredMark) lerp3(run.yd, k, a, this.desiredMark.position);
    if (this.body) {
      this.body.position.copy(this.load.position);
      if (this.bodyQuats) {
        this.qa.fromArray(this.bodyQuats, 4 * k);
        if (a > 0 && k + 1 < this.frames) this.qa.slerp(this.qb.fromArray(this.bodyQuats, 4 * k + 4), a);
        this.body.quaternion.copy(this.qa);
      }
    }
    // where each link meets the load: p_i = y + R_0 rho_i (y for a point load)
    this.ends.forEach((end, j) => {
      end.copy(this.load.position);
      if (this.body && this.attach[j]) end.add(this.tmp.copy(this.attach[j]).applyQuaternion(this.body.quaternion));
    });
    run.vehicles.forEach((v, j) => {
      const model = this.models[j];
      lerp3(v.x, k, a, model.position);
      const q = this.quats[j];
      if (q) {
        this.qa.fromArray(q, 4 * k);
        if (a > 0 && k + 1 < this.frames) this.qa.slerp(this.qb.fromArray(q, 4 * k + 4), a);
        model.quaternion.copy(this.qa);
      }
      // a cable that is slack at the nearer frame sags; a taut one (or a rigid link) is straight
      const link = this.links[j];
      const near = a < 0.5 || k + 1 >= this.frames ? k : k + 1;
      const slack = !!(v.slack && v.slack[near] >= 0.5);
      const end = this.ends[j];
      const sag = drawCable(link.geometry, model.position, end, v.linkLength, slack);
      link.material.color.setHex(slack ? SLACK_COLOR : LINK_COLOR);
      this.linkState[j] = {
        slack, sag, distance: model.position.distanceTo(end), length: v.linkLength,
        end: [end.x, -end.y, -end.z], // stored frame (e3 down)
      };
    });
    this.applyTrail();
    if (this.follow) this.followLoad();
    this.render();
  }

  render() {
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }

  // Position on the page (CSS pixels) where a world point is drawn.
  screenPosition(world) {
    const v = world.clone().project(this.camera);
    const rect = this.renderer.domElement.getBoundingClientRect();
    return {
      x: rect.left + ((v.x + 1) / 2) * rect.width,
      y: rect.top + ((1 - v.y) / 2) * rect.height,
      visible: v.z > -1 && v.z < 1 && Math.abs(v.x) <= 1 && Math.abs(v.y) <= 1,
    };
  }

  vehicleScreenPosition(i) {
    const model = this.models[i - 1];
    if (!model) throw new Error(`no vehicle ${i} (vehicles are numbered 1..${this.models.length})`);
    return this.screenPosition(model.position);
  }

  loadScreenPosition() {
    return this.screenPosition(this.load.position);
  }

  // The rigid-body load as drawn now, in the stored frame (e3 down): its type and shape,
  // its attitude R_0 (row-major, body -> inertial), the attachment points p_i and where
  // the attachment spheres are on the page; null for a point load.
  payloadState() {
    if (!this.body) return null;
    this.body.updateMatrixWorld(true);
    const m = new THREE.Matrix4().makeRotationFromQuaternion(this.body.quaternion).elements; // column-major
    const Rd = [[m[0], m[4], m[8]], [m[1], m[5], m[9]], [m[2], m[6], m[10]]];
    const P = [1, -1, -1];
    const R = [];
    for (let r = 0; r < 3; r++) for (let c = 0; c < 3; c++) R.push(P[r] * Rd[r][c] * P[c]);
    const spheres = this.body.children.filter((c) => c.name.startsWith('attachment-'));
    return {
      type: this.payload.type,
      shape: this.payload.shape ? { [this.payload.shape.kind]: this.payload.shape.size } : null,
      R,
      attachments: this.ends.map((e) => [e.x, -e.y, -e.z]),
      screen: spheres.map((sp) => this.screenPosition(sp.getWorldPosition(new THREE.Vector3()))),
      drawn: this.body.children.map((c) => c.name).filter(Boolean),
    };
  }

  // Each link as drawn now: slack or not, the sag depth, the distance between its ends,
  // the end at the load (stored frame: the attachment point p_i, y for a point load), the
  // points drawn (2: a straight segment) and how far the middle of the line lies below the
  // middle of the chord (display z, m).
  linkShapes() {
    return this.links.map((link, j) => {
      const p = link.geometry.attributes.position;
      const points = Math.min(link.geometry.drawRange.count, p.count);
      const last = points - 1;
      const chordZ = 0.5 * (p.getZ(0) + p.getZ(last));
      const midZ = points > 2 ? p.getZ(last / 2) : chordZ;
      return { ...this.linkState[j], points, drop: chordZ - midZ, color: '#' + link.material.color.getHexString() };
    });
  }
}
