// The csc3d path viewer: posts the editor's body to /v1/plan (or /v1/route when it has
// `waypoints`, /v1/trip when it has `targets`) and draws the answer with three.js. In a wind each
// path is drawn over the ground (solid) and through the air (faint), with an arrow for the wind.
// Plain ES module, no build step: edit and reload.
// The service's frame is kept as it is: x east, y north, z up, metres.
import * as THREE from 'three';
import { OrbitControls } from '/viewer/OrbitControls.js';

// The paper's example (Singh & Hota, Figure 4).
const EXAMPLE = {
  start: { position: [0, 0, 0], direction: [0, 1, 0] },
  goal: { position: [300, 400, 500], direction: [0.8270, -0.3678, 0.4252] },
  vehicle: { airspeed: 15.0, max_load_factor: 1.2002, gravity: 9.81 },
};
const CANDIDATE_COLOURS = { CSC1: '#d62728', CSC2: '#1f77b4', CSC3: '#2ca02c', CSC4: '#9467bd' };
const LEG_COLOURS = ['#d62728', '#1f77b4', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2'];

const $ = (id) => document.getElementById(id);
const vec = (a) => new THREE.Vector3(a[0], a[1], a[2]);

// ---- the scene -------------------------------------------------------------------------------

const container = $('scene');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
container.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color('#ffffff');
scene.add(new THREE.AmbientLight(0xffffff, 0.9));
const sun = new THREE.DirectionalLight(0xffffff, 1.8);
sun.position.set(1, -1, 2);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(45, 1, 0.1, 1e8);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
const render = () => renderer.render(scene, camera);
controls.addEventListener('change', render);

function resize() {
  const { clientWidth: w, clientHeight: h } = container;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  render();
}
window.addEventListener('resize', resize);

let drawing = null; // the group of the last good answer, replaced only by the next good one

// ---- geometry of a candidate (the response's arcs, rebuilt on this side) --------------------

// Points of a turn from its start through `angle` (all of the circle when `angle` is 2 pi):
// p(phi) = c + w cos(phi) + (axis x w) sin(phi), w = start - c.
function turnPoints(turn, angle = turn.angle) {
  const c = vec(turn.center);
  const w = vec(turn.start).sub(c);
  const u = new THREE.Vector3().crossVectors(vec(turn.axis), w);
  const n = Math.max(8, Math.ceil(angle / (Math.PI / 90)));
  const points = [];
  for (let i = 0; i <= n; i++) {
    const phi = (angle * i) / n;
    points.push(c.clone().addScaledVector(w, Math.cos(phi)).addScaledVector(u, Math.sin(phi)));
  }
  return points;
}

// The arc, straight, arc of a found candidate as one polyline (the straight joins the arcs).
const pathPoints = (c) => [...turnPoints(c.initial_turn), ...turnPoints(c.final_turn)];

// The same candidate over the ground in a wind `w` at airspeed `v`: each point of the air path
// moved by w s / v, s the air distance flown to it (exact along the arcs, whose points are
// spaced by angle, and along the straight).
function groundPoints(c, w, v) {
  const first = turnPoints(c.initial_turn);
  const last = turnPoints(c.final_turn);
  const { initial_turn: a, straight, final_turn: b } = c;
  const along = [
    ...first.map((_, i) => (a.length * i) / (first.length - 1)),
    ...last.map((_, i) => a.length + straight.length + (b.length * i) / (last.length - 1)),
  ];
  return [...first, ...last].map((p, i) => p.clone().addScaledVector(w, along[i] / v));
}

// The request's wind as a vector, or null in still air (or without an airspeed to fly it at).
function windOf(body) {
  const w = body.wind;
  const v = body.vehicle && body.vehicle.airspeed;
  if (!Array.isArray(w) || w.length !== 3 || !(v > 0) || w.every((x) => x === 0)) return null;
  return { w: vec(w), v };
}

// A polyline as a three.js curve parametrised by arc length, so that a tube follows it exactly.
class Polyline extends THREE.Curve {
  constructor(points) {
    super();
    this.points = points;
    this.at = [0];
    for (let i = 1; i < points.length; i++) this.at.push(this.at[i - 1] + points[i].distanceTo(points[i - 1]));
  }
  getPoint(t, target = new THREE.Vector3()) {
    const s = t * this.at[this.at.length - 1];
    let i = 1;
    while (i < this.at.length - 1 && this.at[i] < s) i++;
    const span = this.at[i] - this.at[i - 1];
    return target.lerpVectors(this.points[i - 1], this.points[i], span > 0 ? (s - this.at[i - 1]) / span : 0);
  }
}

function tube(points, colour, radius) {
  const geometry = new THREE.TubeGeometry(new Polyline(points), Math.min(4 * points.length, 2000), radius, 10);
  return new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: colour, roughness: 0.5 }));
}

function circle(turn, colour) {
  const geometry = new THREE.BufferGeometry().setFromPoints(turnPoints(turn, 2 * Math.PI));
  const material = new THREE.LineBasicMaterial({ color: colour, transparent: true, opacity: 0.3 });
  return new THREE.Line(geometry, material);
}

// A text label that always faces the camera, `height` metres tall.
function label(text, position, height, colour = '#1d2430') {
  const canvas = document.createElement('canvas');
  const ctx = canvas.getContext('2d');
  const font = '600 48px system-ui, sans-serif';
  ctx.font = font;
  canvas.width = Math.ceil(ctx.measureText(text).width) + 16;
  canvas.height = 64;
  ctx.font = font;
  ctx.fillStyle = colour;
  ctx.textBaseline = 'middle';
  ctx.fillText(text, 8, 32);
  const texture = new THREE.CanvasTexture(canvas);
  texture.colorSpace = THREE.SRGBColorSpace;
  const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: texture, depthTest: false }));
  sprite.scale.set((height * canvas.width) / canvas.height, height, 1);
  sprite.position.copy(position);
  return sprite;
}

function arrow(position, direction, size, colour, text) {
  const group = new THREE.Group();
  const length = 0.12 * size;
  group.add(new THREE.ArrowHelper(vec(direction).normalize(), vec(position), length, colour, 0.35 * length, 0.2 * length));
  group.add(label(text, vec(position).addScaledVector(vec(direction).normalize(), 1.25 * length), 0.025 * size, colour));
  return group;
}

// A step of 1, 2 or 5 x 10^k metres giving about `count` divisions of `extent`.
function niceStep(extent, count) {
  const raw = extent / count;
  const power = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((m) => m * power).find((s) => s >= raw);
}

// The ground grid at or below z = min(0, lowest point), the axes from the origin, metres on the ticks.
function frame(box) {
  const group = new THREE.Group();
  const size = box.getSize(new THREE.Vector3());
  const extent = Math.max(size.x, size.y, size.z, 1);
  const step = niceStep(extent, 8);
  const lo = (v) => Math.floor(v / step) * step;
  const hi = (v) => Math.ceil(v / step) * step;
  const [x0, x1, y0, y1] = [lo(Math.min(box.min.x, 0)), hi(Math.max(box.max.x, 0)), lo(Math.min(box.min.y, 0)), hi(Math.max(box.max.y, 0))];
  const span = Math.max(x1 - x0, y1 - y0);
  const ground = lo(Math.min(0, box.min.z));
  const grid = new THREE.GridHelper(span, Math.round(span / step), 0xb8bec8, 0xdde1e7);
  grid.rotation.x = Math.PI / 2; // GridHelper lies in x-z; the service's ground is x-y
  grid.position.set(x0 + span / 2, y0 + span / 2, ground);
  group.add(grid);
  const axisLength = 1.1 * Math.max(x1, y1, hi(box.max.z), step);
  const axes = new THREE.AxesHelper(axisLength);
  axes.position.z = ground;
  group.add(axes);
  const h = 0.022 * extent;
  for (let x = x0; x <= x0 + span; x += 2 * step) group.add(label(`x ${x} m`, new THREE.Vector3(x, y0 - 0.6 * step, ground), h));
  for (let y = y0; y <= y0 + span; y += 2 * step) group.add(label(`y ${y} m`, new THREE.Vector3(x0 - 0.8 * step, y, ground), h));
  for (let z = hi(ground); z <= hi(box.max.z); z += 2 * step) group.add(label(`z ${z} m`, new THREE.Vector3(0, 0, z), h));
  group.add(label('x east', new THREE.Vector3(axisLength, 0, ground), 1.2 * h, '#c0392b'));
  group.add(label('y north', new THREE.Vector3(0, axisLength, ground), 1.2 * h, '#27ae60'));
  $('scale').textContent = `Grid squares: ${step} m. Ground plane at z = ${ground} m.`;
  return group;
}

// ---- the legend ------------------------------------------------------------------------------

function legendEntry(attribute, key, colour, text, reason, object) {
  const li = document.createElement('li');
  li.setAttribute(attribute, key);
  const swatch = document.createElement('span');
  swatch.className = 'swatch';
  swatch.style.background = colour;
  const body = document.createElement('span');
  body.textContent = text;
  li.append(swatch, body);
  if (reason) {
    const why = document.createElement('span');
    why.className = 'reason';
    why.textContent = reason;
    body.append(document.createElement('br'), why);
  }
  if (object) {
    li.title = 'Click to show or hide this path';
    li.addEventListener('click', () => {
      object.visible = !object.visible;
      li.classList.toggle('hidden', !object.visible);
      render();
    });
  } else {
    li.classList.add('missing');
  }
  return li;
}

const metres = (m) => `${m.toFixed(2)} m`;
// Length, and the duration when the airspeed is known.
const lengthAndTime = (c) => (c.duration === undefined ? metres(c.length) : `${metres(c.length)}, ${c.duration.toFixed(2)} s`);

// ---- drawing an answer -----------------------------------------------------------------------

// The paths of a plan (every found candidate) or a route (every leg), with what the legend shows.
function plannedPaths(body, answer) {
  const points = body.waypoints || body.targets;
  if (points) {
    const legs = answer.legs.map((leg, i) => ({
      attribute: 'data-leg', key: String(i), colour: LEG_COLOURS[i % LEG_COLOURS.length],
      text: `Leg ${leg.from} → ${leg.to} (${leg.optimal}): ${lengthAndTime(leg.candidate)}`, candidate: leg.candidate, emphasised: true,
    }));
    const poses = points.map((w, i) => ({ position: w.position, direction: answer.directions[i], text: `${i}` }));
    const time = answer.duration === undefined ? '' : `, ${answer.duration.toFixed(2)} s`;
    const what = body.targets ? `Trip in order ${answer.order.join(' → ')}` : 'Route';
    return { paths: legs, poses, summary: `${what}: ${metres(answer.length)}${time} over ${answer.legs.length} legs.` };
  }
  const paths = answer.candidates.map((c) => ({
    attribute: 'data-candidate', key: c.id, colour: CANDIDATE_COLOURS[c.id],
    text: c.found ? `${c.id} (${c.initial_arc}, ${c.final_arc}): ${lengthAndTime(c)}` : `${c.id}: no solution`,
    reason: c.found ? (c.id === answer.optimal ? 'optimal' : '') : c.reason,
    candidate: c.found ? c : null, emphasised: c.id === answer.optimal,
  }));
  const poses = [
    { position: body.start.position, direction: body.start.direction, text: 'start' },
    { position: body.goal.position, direction: body.goal.direction, text: 'goal' },
  ];
  const summary = answer.optimal ? `Optimal: ${answer.optimal}.` : `No candidate: ${answer.reason ?? ''}`;
  return { paths, poses, summary };
}

function draw(body, answer) {
  const { paths, poses, summary } = plannedPaths(body, answer);
  const wind = windOf(body);
  // In a wind the solid tube is the ground track, and the air path is drawn faint beside it.
  const track = (c) => (wind ? groundPoints(c, wind.w, wind.v) : pathPoints(c));
  const box = new THREE.Box3();
  for (const p of paths) if (p.candidate) [...pathPoints(p.candidate), ...track(p.candidate)].forEach((q) => box.expandByPoint(q));
  poses.forEach((p) => box.expandByPoint(vec(p.position)));
  const size = box.getSize(new THREE.Vector3()).length() || 1;

  const group = new THREE.Group();
  group.add(frame(box));
  const legend = $('legend');
  legend.replaceChildren();
  for (const p of paths) {
    let object = null;
    if (p.candidate) {
      object = new THREE.Group();
      object.add(tube(track(p.candidate), p.colour, (p.emphasised ? 0.0045 : 0.0022) * size));
      if (wind) {
        const air = new THREE.BufferGeometry().setFromPoints(pathPoints(p.candidate));
        object.add(new THREE.Line(air, new THREE.LineBasicMaterial({ color: p.colour, transparent: true, opacity: 0.35 })));
      } else {
        object.add(circle(p.candidate.initial_turn, p.colour), circle(p.candidate.final_turn, p.colour));
      }
      group.add(object);
    }
    const li = legendEntry(p.attribute, p.key, p.colour, p.text, p.reason, object);
    if (p.attribute === 'data-candidate' && p.emphasised) li.classList.add('optimal');
    legend.append(li);
  }
  for (const p of poses) group.add(arrow(p.position, p.direction, size, '#1d2430', p.text));
  if (wind) {
    const corner = new THREE.Vector3(box.min.x, box.max.y, box.max.z);
    const speed = wind.w.length();
    group.add(arrow([corner.x, corner.y, corner.z], [wind.w.x, wind.w.y, wind.w.z], size, '#0b7285', `wind ${speed.toFixed(1)} m/s`));
  }
  $('summary').textContent = wind ? `${summary} Solid: over the ground; faint: through the air.` : summary;

  if (drawing) scene.remove(drawing);
  drawing = group;
  scene.add(group);
  const centre = box.getCenter(new THREE.Vector3());
  controls.target.copy(centre);
  camera.position.copy(centre).add(new THREE.Vector3(-0.55, -1.0, 0.55).multiplyScalar(size));
  camera.near = size / 1000;
  camera.far = size * 100;
  camera.updateProjectionMatrix();
  controls.update();
  render();
}

// ---- errors ----------------------------------------------------------------------------------

function showError(title, detail, errors = []) {
  const box = $('error');
  box.replaceChildren();
  const head = document.createElement('strong');
  head.textContent = title;
  box.append(head);
  if (detail) box.append(document.createTextNode(`\n${detail}`));
  if (errors.length) {
    const list = document.createElement('ul');
    for (const e of errors) {
      const item = document.createElement('li');
      const pointer = document.createElement('code');
      pointer.textContent = e.pointer || '(body)';
      item.append(pointer, document.createTextNode(`: ${e.detail}`));
      list.append(item);
    }
    box.append(list);
  }
  box.classList.add('shown');
}

const clearError = () => $('error').classList.remove('shown');

// ---- the request -----------------------------------------------------------------------------

async function plan() {
  const text = $('request').value;
  let body;
  try {
    body = JSON.parse(text);
  } catch (e) {
    showError('The request is not valid JSON', e.message);
    return;
  }
  const url = body && body.targets ? '/v1/trip' : body && body.waypoints ? '/v1/route' : '/v1/plan';
  $('plan').disabled = true;
  document.body.dataset.state = 'busy';
  try {
    const response = await fetch(url, { method: 'POST', headers: { 'content-type': 'application/json' }, body: text });
    const type = response.headers.get('content-type') || '';
    const answer = type.includes('json') ? await response.json() : { title: await response.text() };
    if (!response.ok) {
      showError(`${response.status} ${answer.title || response.statusText}`, answer.detail, answer.errors);
      return;
    }
    clearError();
    draw(body, answer);
  } catch (e) {
    showError('The service could not be reached', e.message);
  } finally {
    $('plan').disabled = false;
    document.body.dataset.state = 'idle';
  }
}

// Indented JSON with each array of numbers on one line, as people write poses.
const pretty = (value) =>
  JSON.stringify(value, null, 2).replace(/\[\s+([^[\]{}]*?)\s+\]/g, (_, inner) => `[${inner.split(/,\s*/).join(', ')}]`);

$('request').value = pretty(EXAMPLE);
$('plan').addEventListener('click', plan);
resize();
plan();
