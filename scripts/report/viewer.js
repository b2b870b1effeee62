// SPDX-License-Identifier: GPL-3.0-or-later
// The report's 3-D views (three.js), bundled by esbuild into one IIFE script (out/report/viewer.js)
// so that index.html works from file:// (Chromium blocks ES-module imports and fetch() there).
//
// Every <div class="view" data-glb="ID"> shows the glTF binary that glb/ID.js stored as base64 in
// window.DIHEDRA_GLB[ID] (written by make_report.mjs from the angles2mesh --colour-by quality
// output). One shared WebGL renderer draws every view in turn and copies the picture into the
// view's own 2-D canvas, so a report with many meshes does not run out of WebGL contexts.
// Controls per view: orbit (drag), zoom (wheel), pan (right drag); a clipping plane along x, y or
// z with a slider: a boundary surface is clipped (its inside shows grey), an exploded view of the
// tets (angles2mesh --glb-cells) keeps the whole tets on one side.
// Each view sets data-loaded="true" when its mesh is on screen, or "error" (and logs a console
// error naming the view) when the data is missing or does not parse: test_report.mjs waits for it.
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

let renderer = null;
function shared_renderer() {
  if (!renderer) {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    renderer.localClippingEnabled = true;
    renderer.setPixelRatio(1);
  }
  return renderer;
}

function decode_base64(text) {
  const bin = atob(text);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return bytes.buffer;
}

function fail(el, message) {
  el.dataset.loaded = 'error';
  const note = document.createElement('p');
  note.className = 'view-error';
  note.textContent = message;
  el.appendChild(note);
  console.error(message);
}

// An exploded view of tets (angles2mesh --glb-cells) is a non-indexed list of triangles, 4 per
// tet, each tet's 12 vertices on 4 distinct points; a boundary surface is not (checked on a few tets).
function is_cells(geometry) {
  const pos = geometry.getAttribute('position');
  if (geometry.index || !pos || pos.count === 0 || pos.count % 12 !== 0) return false;
  const n = pos.count / 12;
  for (const t of new Set([0, Math.floor(n / 3), Math.floor(n / 2), n - 1])) {
    const distinct = new Set();
    for (let k = 0; k < 12; ++k) distinct.add([0, 1, 2].map((c) => pos.getComponent(12 * t + k, c)).join(','));
    if (distinct.size !== 4) return false;
  }
  return true;
}

function make_view(el) {
  const id = el.dataset.glb;
  const data = (window.DIHEDRA_GLB || {})[id];
  if (typeof data !== 'string' || data.length === 0) {
    fail(el, `view ${id}: no mesh data (glb/${id}.js did not load)`);
    return;
  }
  const width = Number(el.dataset.width || 420), height = Number(el.dataset.height || 320);
  const canvas = document.createElement('canvas');
  canvas.width = width;
  canvas.height = height;
  canvas.className = 'view-canvas';
  el.appendChild(canvas);
  const ctx = canvas.getContext('2d');

  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f4);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x707070, 1.3));
  const sun = new THREE.DirectionalLight(0xffffff, 1.1);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(35, width / height, 1e-3, 1e3);
  camera.add(sun);
  sun.position.set(1, 2, 3);
  scene.add(camera);
  const controls = new OrbitControls(camera, canvas);
  const plane = new THREE.Plane(new THREE.Vector3(-1, 0, 0), 1e9);
  let box = null;

  const draw = () => {
    const r = shared_renderer();
    r.setSize(width, height, false);
    r.render(scene, camera);
    ctx.drawImage(r.domElement, 0, 0, width, height);
  };
  controls.addEventListener('change', draw);

  // Clipping: axis select + slider in [0, 1] of the bounding box.
  const bar = document.createElement('div');
  bar.className = 'view-controls';
  bar.innerHTML = 'cut <select><option value="-1">off</option><option value="0">x</option>' +
    '<option value="1">y</option><option value="2">z</option></select> ' +
    '<input type="range" min="0" max="1" step="0.01" value="0.5">';
  el.appendChild(bar);
  const axis = bar.querySelector('select'), slider = bar.querySelector('input');
  let cells = null;  // exploded views (angles2mesh --glb-cells): {geometry, centres}, cut tet by tet
  const update_plane = () => {
    const a = Number(axis.value);
    if (a < 0 || !box) {
      plane.constant = 1e9;
    } else {
      const n = new THREE.Vector3();
      n.setComponent(a, -1);
      const t = Number(slider.value);
      plane.normal.copy(n);
      plane.constant = box.min.getComponent(a) + t * (box.max.getComponent(a) - box.min.getComponent(a));
    }
    if (cells) {  // whole tets on the kept side, so the cut shows complete tets
      const keep = [];
      const c = new THREE.Vector3();
      for (let t = 0; t < cells.centres.length / 3; ++t) {
        c.fromArray(cells.centres, 3 * t);
        if (plane.distanceToPoint(c) >= 0) for (let k = 0; k < 12; ++k) keep.push(12 * t + k);
      }
      cells.geometry.setIndex(keep);
    }
    draw();
  };
  axis.addEventListener('change', update_plane);
  slider.addEventListener('input', update_plane);
  if (el.dataset.cut) axis.value = el.dataset.cut;

  new GLTFLoader().parse(decode_base64(data), '', (gltf) => {
    const found = [];
    gltf.scene.traverse((o) => { if (o.isMesh) found.push(o); });
    const meshes = found.length;
    if (found.length === 1 && is_cells(found[0].geometry)) {
      const pos = found[0].geometry.getAttribute('position');
      const centres = new Float32Array(pos.count / 4);  // 12 vertices per tet, 4 distinct: mean of the 12
      for (let v = 0; v < pos.count; ++v)
        for (let k = 0; k < 3; ++k) centres[3 * Math.floor(v / 12) + k] += pos.getComponent(v, k) / 12;
      cells = { geometry: found[0].geometry, centres };
      el.dataset.cells = String(pos.count / 12);
    }
    for (const o of found) {
      const colours = !!o.geometry.getAttribute('color');
      o.material = new THREE.MeshStandardMaterial({
        vertexColors: colours, color: colours ? 0xffffff : 0x9ab4d0, roughness: 0.8, metalness: 0.0,
        flatShading: true, side: THREE.FrontSide, clippingPlanes: cells ? [] : [plane],
      });
      // The inside of the shell, seen through the cut.
      const inside = new THREE.Mesh(o.geometry, new THREE.MeshBasicMaterial({
        color: 0x7a7a7a, side: THREE.BackSide, clippingPlanes: cells ? [] : [plane],
      }));
      o.add(inside);
    }
    if (meshes === 0) {
      fail(el, `view ${id}: the glTF holds no mesh`);
      return;
    }
    scene.add(gltf.scene);
    box = new THREE.Box3().setFromObject(gltf.scene);
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3()).length();
    if (!(size > 0) || !Number.isFinite(size)) {
      fail(el, `view ${id}: empty or non-finite bounding box`);
      return;
    }
    camera.near = size / 100;
    camera.far = size * 100;
    // The bounding sphere (radius size / 2) fits the vertical field of view.
    const distance = (size / 2) / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)) * 1.02;
    camera.position.copy(centre).add(new THREE.Vector3(0.9, 0.6, 1.3).normalize().multiplyScalar(distance));
    camera.updateProjectionMatrix();
    controls.target.copy(centre);
    controls.update();
    update_plane();
    el.dataset.loaded = 'true';
  }, (err) => fail(el, `view ${id}: ${err && err.message ? err.message : err}`));
}

function start() {
  const views = document.querySelectorAll('.view[data-glb]');
  for (const el of views) {
    try {
      make_view(el);
    } catch (err) {
      fail(el, `view ${el.dataset.glb}: ${err && err.message ? err.message : err}`);
    }
  }
  document.body.dataset.views = String(views.length);
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
