// The caoa viewer page's program (`caoa view`, docs/viewer.md). esbuild bundles it with three.js
// into one script (build_viewer.mjs) that the caoa binary embeds into every page it writes, so a
// page needs no network and works from file://. The page's data is the JSON of
// <script id="caoa-data" type="application/json"> (src/caoa/pipeline/viewer_page.h describes
// it); geometry comes as base64 little-endian typed arrays.
import * as THREE from 'three';
import {OrbitControls} from 'three/addons/controls/OrbitControls.js';

// ---- data ----------------------------------------------------------------------------------

function decodeBase64(text) {
  const binary = atob(text);
  const bytes = new Uint8Array(binary.length);
  for (let i = 0; i < binary.length; ++i) bytes[i] = binary.charCodeAt(i);
  return bytes;
}
const floats = (text) => new Float32Array(decodeBase64(text).buffer);
const uints = (text) => new Uint32Array(decodeBase64(text).buffer);

// 8-bit sRGB vertex colours as the linear floats three.js shades with (its output is sRGB).
const kSrgbToLinear = new Float32Array(256).map((_, i) => {
  const c = i / 255;
  return c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4);
});
function linearColors(bytes) {
  const out = new Float32Array(bytes.length);
  for (let i = 0; i < bytes.length; ++i) out[i] = kSrgbToLinear[bytes[i]];
  return out;
}
const srgb = (rgb) => new THREE.Color().setRGB(rgb[0] / 255, rgb[1] / 255, rgb[2] / 255,
                                               THREE.SRGBColorSpace);

function meshGeometry(mesh) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(floats(mesh.vertices), 3));
  if (mesh.faces) geometry.setIndex(new THREE.BufferAttribute(uints(mesh.faces), 1));
  if (mesh.colors) {
    geometry.setAttribute('color',
                          new THREE.BufferAttribute(linearColors(decodeBase64(mesh.colors)), 3));
  }
  geometry.computeVertexNormals();
  geometry.computeBoundingBox();
  geometry.computeBoundingSphere();
  return geometry;
}

// The 12 edges of a box given by its 8 corners (x fastest, then y, then z).
function boxLines(corners, color) {
  const edges = [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7],
                 [0, 4], [1, 5], [2, 6], [3, 7]];
  const positions = new Float32Array(edges.length * 6);
  edges.forEach(([a, b], i) => {
    for (let k = 0; k < 3; ++k) {
      positions[i * 6 + k] = corners[a * 3 + k];
      positions[i * 6 + 3 + k] = corners[b * 3 + k];
    }
  });
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({color, transparent: true}));
}

// ---- page ----------------------------------------------------------------------------------

const data = JSON.parse(document.getElementById('caoa-data').textContent);
const kPass = new THREE.Color(0x1a9641), kFail = new THREE.Color(0xd7191c);

const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setClearColor(0xffffff);
document.getElementById('view').appendChild(renderer.domElement);

const scene = new THREE.Scene();
scene.add(new THREE.HemisphereLight(0xffffff, 0x808080, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(0.4, -0.6, 1.0);
scene.add(sun);

// One group per layer; the check boxes of #layers switch them.
const layers = {};
for (const name of ['scan', 'cad', 'completion', 'context', 'truth']) {
  layers[name] = new THREE.Group();
  layers[name].name = 'layer:' + name;
  scene.add(layers[name]);
}

if (data.scan) {
  const geometry = meshGeometry(data.scan);
  const material = data.scan.colors ?
      new THREE.MeshBasicMaterial({vertexColors: true, side: THREE.DoubleSide}) :
      new THREE.MeshLambertMaterial({color: 0xb0b0b0, side: THREE.DoubleSide});
  const scan = data.scan.faces ? new THREE.Mesh(geometry, material) :
      new THREE.Points(geometry, new THREE.PointsMaterial({size: 0.01, vertexColors: !!data.scan.colors}));
  scan.name = 'scan';
  layers.scan.add(scan);
}

// Each model's geometry once (CAD frame); objects and annotated models place it by their matrix.
const geometries = new Map(), wireframes = new Map();
function modelGeometry(key) {
  if (!geometries.has(key)) geometries.set(key, meshGeometry(data.models[key]));
  return geometries.get(key);
}
function modelWireframe(key) {
  if (!wireframes.has(key)) wireframes.set(key, new THREE.WireframeGeometry(modelGeometry(key)));
  return wireframes.get(key);
}
function place(node, matrix) {
  node.matrixAutoUpdate = false;
  node.matrix.fromArray(matrix);
  node.matrixWorldNeedsUpdate = true;
}

const objectMeshes = [];  // Pickable: one per object with a readable model.
data.objects.forEach((object) => {
  const color = srgb(object.color);
  if (object.has_mesh) {
    const mesh = new THREE.Mesh(modelGeometry(object.model),
                                new THREE.MeshLambertMaterial({color, side: THREE.DoubleSide}));
    place(mesh, object.matrix);
    mesh.name = 'object:' + object.row;
    mesh.userData = {kind: 'object', row: object.row};
    layers.cad.add(mesh);
    objectMeshes.push(mesh);
  }
  if (object.completion) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position',
                          new THREE.BufferAttribute(floats(object.completion.points), 3));
    const points = new THREE.Points(geometry, new THREE.PointsMaterial({color, size: 0.02}));
    points.name = 'completion:' + object.row;
    layers.completion.add(points);
  }
  if (object.context_box) {
    const box = boxLines(object.context_box.corners, color);
    box.name = 'context:' + object.row;
    layers.context.add(box);
  }
});

if (data.ground_truth) {
  for (const model of data.ground_truth.models) {
    const color = model.aligned ? kPass : kFail;
    let wire;
    if (model.has_mesh) {
      wire = new THREE.LineSegments(modelWireframe(model.model),
                                    new THREE.LineBasicMaterial({color, transparent: true,
                                                                 opacity: 0.55}));
      place(wire, model.matrix);
    } else {
      wire = boxLines(model.box_corners, color);
    }
    wire.name = 'truth:' + model.model_index;
    wire.userData = {kind: 'truth', model_index: model.model_index};
    layers.truth.add(wire);
  }
}

// ---- camera --------------------------------------------------------------------------------

const camera = new THREE.PerspectiveCamera(45, 1, 0.01, 1000);
camera.up.set(0, 0, 1);  // ScanNet scans are z-up.
const controls = new OrbitControls(camera, renderer.domElement);
scene.updateMatrixWorld(true);
const bounds = new THREE.Box3().setFromObject(layers.scan.children.length ? layers.scan : layers.cad);
if (bounds.isEmpty()) bounds.set(new THREE.Vector3(-1, -1, -1), new THREE.Vector3(1, 1, 1));
function frame() {
  const center = bounds.getCenter(new THREE.Vector3());
  const radius = Math.max(bounds.getSize(new THREE.Vector3()).length() / 2, 0.5);
  const azimuth = THREE.MathUtils.degToRad(-60), elevation = THREE.MathUtils.degToRad(65);
  const distance = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 0.9;
  camera.position.set(center.x + distance * Math.cos(elevation) * Math.cos(azimuth),
                      center.y + distance * Math.cos(elevation) * Math.sin(azimuth),
                      center.z + distance * Math.sin(elevation));
  camera.near = distance / 100;
  camera.far = distance * 10;
  controls.target.copy(center);
  controls.update();
}

function resize() {
  const view = document.getElementById('view');
  renderer.setSize(view.clientWidth, view.clientHeight);
  camera.aspect = view.clientWidth / Math.max(1, view.clientHeight);
  camera.updateProjectionMatrix();
  render();
}
function render() { renderer.render(scene, camera); }
controls.addEventListener('change', render);
window.addEventListener('resize', resize);

// ---- panels --------------------------------------------------------------------------------

const fmt = (value, digits = 3) =>
    typeof value === 'number' ? Number(value.toFixed(digits)).toString() : String(value);
function row(table, name, value, field, state) {
  const tr = table.insertRow();
  tr.insertCell().textContent = name;
  const cell = tr.insertCell();
  cell.textContent = value;
  if (field) cell.dataset.field = field;
  if (state) cell.className = state;
}

// The annotated model an object is shown against is drawn black while the object is selected.
function markTruth(modelIndex) {
  for (const wire of layers.truth.children) {
    const model = data.ground_truth.models[wire.userData.model_index];
    const marked = wire.userData.model_index === modelIndex;
    wire.material.color.copy(marked ? new THREE.Color(0x000000) : model.aligned ? kPass : kFail);
    wire.material.opacity = marked ? 1.0 : 0.55;
  }
}

let selected = null;
function select(rowIndex) {
  if (selected !== null) {
    const previous = objectMeshes.find((m) => m.userData.row === selected);
    if (previous) previous.material.emissive.setHex(0x000000);
  }
  if (data.ground_truth) {
    const truth = rowIndex === null ? null : data.objects[rowIndex].truth;
    markTruth(truth ? truth.model_index : -1);
  }
  selected = rowIndex;
  const panel = document.getElementById('object-panel');
  panel.replaceChildren();
  if (rowIndex === null) {
    panel.hidden = true;
    render();
    return;
  }
  const object = data.objects[rowIndex];
  const mesh = objectMeshes.find((m) => m.userData.row === rowIndex);
  if (mesh) mesh.material.emissive.setHex(0x333333);
  panel.hidden = false;
  panel.dataset.row = rowIndex;
  const title = document.createElement('h2');
  title.textContent = `#${object.row} ${object.category}`;
  const swatch = document.createElement('span');
  swatch.className = 'swatch';
  swatch.style.background = `rgb(${object.color.join(',')})`;
  title.prepend(swatch);
  panel.appendChild(title);
  const table = document.createElement('table');
  panel.appendChild(table);
  row(table, 'category', object.category, 'category');
  row(table, 'label', object.label, 'label');
  row(table, 'model', `${object.catid_cad}_${object.id_cad}`, 'model');
  row(table, 'model id', object.id_cad, 'id_cad');
  row(table, 'symmetry', object.sym, 'sym');
  row(table, 'instance', object.instance_id, 'instance_id');
  if (object.fallback) row(table, 'fallback', 'yes (an unclaimed model slot)', 'fallback');
  for (const [name, value] of Object.entries(object.scores)) row(table, name, fmt(value), name);
  if (!object.has_mesh) row(table, 'mesh', 'not in the library', 'mesh');
  if (data.ground_truth) {
    const truth = object.truth;
    const head = document.createElement('h3');
    head.textContent = 'against the ground truth';
    panel.appendChild(head);
    const gt = document.createElement('table');
    panel.appendChild(gt);
    if (!truth) {
      row(gt, 'ground truth', 'no annotated model of this class', 'truth', 'fail');
    } else {
      const t = data.thresholds;
      row(gt, 'annotated model', `#${truth.model_index} ${truth.model} (black wireframe)`,
          'truth_model');
      row(gt, 'counted', truth.counted ? 'yes: aligned (the benchmark matched it)' :
                                         'no: errors against the nearest annotated model of its class',
          'counted', truth.counted ? 'pass' : 'fail');
      const e = truth.errors;
      row(gt, `translation (<= ${fmt(t.translation_m * 100, 1)} cm)`,
          `${fmt(e.translation_m * 100, 1)} cm`, 'translation', truth.pass.translation ? 'pass' : 'fail');
      row(gt, `rotation (<= ${fmt(t.rotation_deg, 1)} deg)`, `${fmt(e.rotation_deg, 1)} deg`,
          'rotation', truth.pass.rotation ? 'pass' : 'fail');
      row(gt, `scale (<= ${fmt(t.scale_percent, 1)} %)`, `${fmt(e.scale_percent, 1)} %`, 'scale',
          truth.pass.scale ? 'pass' : 'fail');
    }
  }
  document.querySelectorAll('#object-list li').forEach((li) => {
    li.classList.toggle('selected', Number(li.dataset.row) === rowIndex);
  });
  render();
}

function buildLayerToggles() {
  const names = {scan: 'scan mesh', cad: 'aligned CAD models', completion: 'completions (CAPCM)',
                 context: 'context boxes', truth: 'ground truth (wireframes)'};
  const box = document.getElementById('layers');
  for (const [name, label] of Object.entries(names)) {
    if (!layers[name].children.length) continue;
    const line = document.createElement('label');
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.id = 'layer-' + name;
    input.checked = name !== 'context';
    layers[name].visible = input.checked;
    input.addEventListener('change', () => {
      layers[name].visible = input.checked;
      render();
    });
    line.append(input, ' ' + label);
    box.appendChild(line);
  }
}

function buildObjectList() {
  const list = document.getElementById('object-list');
  data.objects.forEach((object) => {
    const li = document.createElement('li');
    li.dataset.row = object.row;
    const swatch = document.createElement('span');
    swatch.className = 'swatch';
    swatch.style.background = `rgb(${object.color.join(',')})`;
    li.append(swatch, `#${object.row} ${object.category}`);
    if (object.truth) {
      const mark = document.createElement('span');
      mark.className = object.truth.counted ? 'pass' : 'fail';
      mark.textContent = object.truth.counted ? ' pass' : ' fail';
      li.append(mark);
    }
    li.addEventListener('click', () => select(object.row));
    list.appendChild(li);
  });
}

function buildSummary() {
  const parts = [`${data.scan_id}: ${data.objects.length} aligned objects (${data.method}, ` +
                 `masks: ${data.masks})`];
  if (data.ground_truth) {
    parts.push(`${data.ground_truth.aligned} of ${data.ground_truth.models.length} annotated ` +
               'objects aligned (Scan2CAD benchmark)');
  }
  if (data.scan) {
    parts.push(`scan: ${data.scan.num_faces} of ${data.scan.original_faces} faces`);
  }
  document.getElementById('summary').textContent = parts.join(' · ');
}

// Click (not drag) on a model selects it; on nothing clears the panel.
const raycaster = new THREE.Raycaster();
function pick(clientX, clientY) {
  const rect = renderer.domElement.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1,
                                -((clientY - rect.top) / rect.height) * 2 + 1);
  raycaster.setFromCamera(ndc, camera);
  if (!layers.cad.visible) return null;
  const hits = raycaster.intersectObjects(objectMeshes, false);
  return hits.length ? hits[0].object.userData.row : null;
}
let down = null;
renderer.domElement.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
renderer.domElement.addEventListener('pointerup', (e) => {
  if (!down || Math.hypot(e.clientX - down[0], e.clientY - down[1]) > 4) return;
  select(pick(e.clientX, e.clientY));
});

buildLayerToggles();
buildObjectList();
buildSummary();
frame();
resize();

// For the browser test (tests/browser/viewer_test.mjs) and the console: the scene graph, and a
// pixel (page coordinates) where a click picks object `rowIndex`, or null when none is visible.
window.caoaViewer = {
  data,
  scene,
  objectCount: () => layers.cad.children.filter((o) => o.userData.kind === 'object').length,
  truthCount: () => layers.truth.children.length,
  layerNames: () => Object.keys(layers).filter((name) => layers[name].children.length),
  pixelOf(rowIndex) {
    const mesh = objectMeshes.find((m) => m.userData.row === rowIndex);
    if (!mesh) return null;
    const rect = renderer.domElement.getBoundingClientRect();
    const position = mesh.geometry.attributes.position;
    const index = mesh.geometry.index;
    const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
    const triangles = index ? index.count / 3 : position.count / 3;
    const step = Math.max(1, Math.floor(triangles / 400));
    for (let t = 0; t < triangles; t += step) {
      const vertex = (k) => (index ? index.getX(t * 3 + k) : t * 3 + k);
      a.fromBufferAttribute(position, vertex(0));
      b.fromBufferAttribute(position, vertex(1));
      c.fromBufferAttribute(position, vertex(2));
      const p = a.add(b).add(c).divideScalar(3).applyMatrix4(mesh.matrixWorld).project(camera);
      if (Math.abs(p.x) > 0.98 || Math.abs(p.y) > 0.98 || p.z > 1) continue;
      const x = rect.left + (p.x + 1) / 2 * rect.width, y = rect.top + (1 - p.y) / 2 * rect.height;
      if (pick(x, y) === rowIndex) return {x, y};
    }
    return null;
  },
  select,
  ready: true,
};
document.body.dataset.ready = 'true';
