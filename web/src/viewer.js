// The 3D viewer of binfuse's HTML report (docs/report.md). `binfuse report` writes each scene's
// meshes and detected poses as JSON into <script type="application/json" class="binfuse-viewer-data">
// elements, with base64 little-endian Float32 / Uint32 arrays; this script, bundled with three.js by
// build.mjs and inlined into the report, draws them: one canvas per scene, one panel per mesh
// (e.g. TSDF | PSDF | truth) side by side with one shared camera, coloured by a per-vertex scalar
// (sigma, inlier probability, distance to the truth) or plain shaded, and the detected poses as the
// model's points at each pose (green: correct, red: wrong).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const status = { viewers: 0, rendered: 0, errors: [], nonBlankFraction: [] };
window.binfuseReport = status;
window.addEventListener('error', (e) => status.errors.push(String(e.message)));

function decode(b64, Type) {
  if (!b64) return new Type(0);
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
  return new Type(bytes.buffer);
}

// Turbo colour map (Mikhailov 2019), polynomial approximation, t in [0, 1].
function turbo(t) {
  t = Math.min(1, Math.max(0, t));
  const r = 0.13572138 + t * (4.6153926 + t * (-42.66032258 + t * (132.13108234 + t * (-152.94239396 + t * 59.28637943))));
  const g = 0.09140261 + t * (2.19418839 + t * (4.84296658 + t * (-14.18503333 + t * (4.27729857 + t * 2.82956604))));
  const b = 0.1066733 + t * (12.64194608 + t * (-60.58204836 + t * (110.36276771 + t * (-89.90310912 + t * 27.34824973))));
  return [Math.min(1, Math.max(0, r)), Math.min(1, Math.max(0, g)), Math.min(1, Math.max(0, b))];
}

function legendGradient() {
  const stops = [];
  for (let i = 0; i <= 10; ++i) {
    const [r, g, b] = turbo(i / 10);
    stops.push(`rgb(${Math.round(r * 255)},${Math.round(g * 255)},${Math.round(b * 255)}) ${i * 10}%`);
  }
  return `linear-gradient(to right, ${stops.join(', ')})`;
}

class SceneViewer {
  constructor(root, data) {
    this.root = root;
    this.data = data;
    this.canvas = root.querySelector('canvas');
    this.renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setScissorTest(true);
    this.panels = data.panels.map((p) => this.makePanel(p));
    this.camera = new THREE.PerspectiveCamera(35, 1, 1, 1e5);
    this.camera.up.set(0, 0, 1);
    this.fitCamera();
    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.target.copy(this.center);
    this.controls.addEventListener('change', () => this.render());
    this.setupUi();
    new ResizeObserver(() => this.render()).observe(this.canvas);
    this.render();
  }

  makePanel(p) {
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xf4f4f4);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x555555, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.2);
    sun.position.set(0.3, -0.4, 1);
    scene.add(sun);
    const panel = { title: p.title, method: p.method, scene, scalars: {}, mesh: null, poses: null };
    if (p.mesh) {
      const positions = decode(p.mesh.positions, Float32Array);
      const indices = decode(p.mesh.indices, Uint32Array);
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
      if (indices.length > 0) geometry.setIndex(new THREE.BufferAttribute(indices, 1));
      geometry.computeVertexNormals();
      geometry.computeBoundingBox();
      const colours = new Float32Array(positions.length).fill(0.75);
      geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
      for (const [name, b64] of Object.entries(p.mesh.scalars || {})) panel.scalars[name] = decode(b64, Float32Array);
      const material = indices.length > 0
        ? new THREE.MeshLambertMaterial({ vertexColors: true, side: THREE.DoubleSide })
        : new THREE.PointsMaterial({ vertexColors: true, size: 1.5 });
      panel.mesh = indices.length > 0 ? new THREE.Mesh(geometry, material) : new THREE.Points(geometry, material);
      scene.add(panel.mesh);
    }
    if (p.poses && p.poses.model_points) {
      const model = decode(p.poses.model_points, Float32Array);
      const group = new THREE.Group();
      for (const h of p.poses.hypotheses) {
        const g = new THREE.BufferGeometry();
        g.setAttribute('position', new THREE.BufferAttribute(model, 3));
        const colour = h.correct === true ? 0x1a9e3a : h.correct === false ? 0xd62728 : 0x1f77b4;
        const pts = new THREE.Points(g, new THREE.PointsMaterial({ color: colour, size: 1.6, sizeAttenuation: false }));
        const m = new THREE.Matrix4();
        m.set(...h.T);
        pts.applyMatrix4(m);
        group.add(pts);
      }
      panel.poses = group;
      scene.add(group);
    }
    return panel;
  }

  fitCamera() {
    // The truth's box when there is one (the bin), else all meshes.
    const box = new THREE.Box3();
    for (const p of this.panels) if (p.mesh && p.method === 'truth') box.union(p.mesh.geometry.boundingBox);
    if (box.isEmpty()) for (const p of this.panels) if (p.mesh) box.union(p.mesh.geometry.boundingBox);
    if (box.isEmpty()) box.set(new THREE.Vector3(-100, -100, -100), new THREE.Vector3(100, 100, 100));
    this.center = box.getCenter(new THREE.Vector3());
    const radius = Math.max(1, box.getSize(new THREE.Vector3()).length() / 2);
    // Fit the sphere around the box in the narrower of the panel's two fields of view.
    const aspect = Math.max(0.1, (this.canvas.clientWidth / Math.max(1, this.panels.length)) / Math.max(1, this.canvas.clientHeight));
    const halfV = (this.camera.fov / 2) * Math.PI / 180;
    const halfH = Math.atan(Math.tan(halfV) * aspect);
    const dist = radius / Math.sin(Math.min(halfV, halfH)) * 1.02;
    this.camera.position.copy(this.center).add(new THREE.Vector3(0, -0.55, 0.85).normalize().multiplyScalar(dist));
    this.camera.near = dist / 100;
    this.camera.far = dist * 10;
    this.camera.lookAt(this.center);
  }

  setupUi() {
    this.select = this.root.querySelector('select.colour-by');
    this.legend = this.root.querySelector('.legend');
    this.poseBox = this.root.querySelector('input.show-poses');
    const names = new Set();
    for (const p of this.panels) for (const n of Object.keys(p.scalars)) names.add(n);
    for (const n of names) {
      const o = document.createElement('option');
      o.value = n;
      o.textContent = (this.data.scalar_labels && this.data.scalar_labels[n]) || n;
      this.select.appendChild(o);
    }
    const preferred = this.data.default_colour_by;
    if (preferred && names.has(preferred)) this.select.value = preferred;
    this.select.addEventListener('change', () => this.applyColours());
    if (this.poseBox) this.poseBox.addEventListener('change', () => this.render());
    this.applyColours();
  }

  applyColours() {
    const name = this.select.value;
    const range = (this.data.scalar_ranges && this.data.scalar_ranges[name]) || [0, 1];
    for (const p of this.panels) {
      if (!p.mesh) continue;
      const colours = p.mesh.geometry.getAttribute('color');
      const s = p.scalars[name];
      for (let i = 0; i < colours.count; ++i) {
        let c = [0.75, 0.75, 0.75];
        if (s && Number.isFinite(s[i])) c = turbo((s[i] - range[0]) / (range[1] - range[0] || 1));
        colours.setXYZ(i, c[0], c[1], c[2]);
      }
      colours.needsUpdate = true;
    }
    if (this.legend) {
      if (name === 'none') {
        this.legend.style.display = 'none';
      } else {
        this.legend.style.display = '';
        this.legend.querySelector('.bar').style.background = legendGradient();
        this.legend.querySelector('.lo').textContent = String(range[0]);
        this.legend.querySelector('.hi').textContent = String(range[1]);
      }
    }
    this.render();
  }

  render() {
    const width = this.canvas.clientWidth;
    const height = this.canvas.clientHeight;
    if (width === 0 || height === 0) return;
    if (this.canvas.width !== Math.floor(width * this.renderer.getPixelRatio())) this.renderer.setSize(width, height, false);
    const n = this.panels.length;
    const w = Math.floor(width / n);
    this.camera.aspect = w / height;
    this.camera.updateProjectionMatrix();
    const showPoses = !this.poseBox || this.poseBox.checked;
    this.panels.forEach((p, i) => {
      if (p.poses) p.poses.visible = showPoses;
      this.renderer.setViewport(i * w, 0, w, height);
      this.renderer.setScissor(i * w, 0, w, height);
      this.renderer.render(p.scene, this.camera);
    });
    status.rendered += 1;
  }

  // Fraction of canvas pixels that differ from the background: the browser test's "not blank".
  nonBlankFraction() {
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth;
    const h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    let differ = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - 0xf4) + Math.abs(px[i + 1] - 0xf4) + Math.abs(px[i + 2] - 0xf4) > 24) ++differ;
    }
    return differ / (w * h);
  }
}

function start() {
  const viewers = [];
  for (const root of document.querySelectorAll('.binfuse-viewer')) {
    try {
      const data = JSON.parse(root.querySelector('script.binfuse-viewer-data').textContent);
      viewers.push(new SceneViewer(root, data));
      status.viewers += 1;
    } catch (e) {
      status.errors.push(`viewer ${root.id}: ${e.message}`);
      const msg = document.createElement('p');
      msg.className = 'viewer-error';
      msg.textContent = `The 3D viewer could not start: ${e.message}`;
      root.appendChild(msg);
    }
  }
  status.measure = () => viewers.map((v) => { v.render(); return v.nonBlankFraction(); });
  status.ready = true;
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
