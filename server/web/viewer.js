// 3D map viewer: a PLY point cloud coloured by height (or its own vertex colours) and the
// trajectory as a line, in one scene with orbit controls. Uses the vendored three.js.
import * as THREE from 'three';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export const BACKGROUND = '#14171c';
const TRAJECTORY_COLOUR = '#ff4fd8';

// Colour ramp for height, low to high (sRGB, "turbo"-like, bright enough on the dark background).
const RAMP = ['#3f51d9', '#2f9ff0', '#1ae4b6', '#a2fc3c', '#fabb39', '#f0621c', '#c4170d'].map(
  (hex) => new THREE.Color(hex),
);

/** Value at fraction q (0..1) of a sample of at most ~100k of the values. */
function percentiles(values, fractions) {
  const stride = Math.max(1, Math.floor(values.length / 100000));
  const sample = new Float32Array(Math.ceil(values.length / stride));
  for (let i = 0, j = 0; i < values.length; i += stride, j += 1) sample[j] = values[i];
  sample.sort();
  return fractions.map((q) => sample[Math.min(sample.length - 1, Math.max(0, Math.round(q * (sample.length - 1))))]);
}

function rampColour(t, target) {
  const x = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  return target.copy(RAMP[i]).lerp(RAMP[i + 1], x - i);
}

/** Per-vertex colours from z, spread over the 2nd..98th percentile of the heights. */
function heightColours(position) {
  const n = position.count;
  const z = new Float32Array(n);
  for (let i = 0; i < n; i += 1) z[i] = position.getZ(i);
  const [lo, hi] = percentiles(z, [0.02, 0.98]);
  const span = hi - lo > 1e-6 ? hi - lo : 1;
  const colours = new Float32Array(3 * n);
  const c = new THREE.Color();
  for (let i = 0; i < n; i += 1) {
    rampColour((z[i] - lo) / span, c);
    colours[3 * i] = c.r; // THREE.Color holds linear values, as the renderer wants
    colours[3 * i + 1] = c.g;
    colours[3 * i + 2] = c.b;
  }
  return new THREE.BufferAttribute(colours, 3);
}

/** The positions (x y z) of a TUM trajectory: "t x y z qx qy qz qw" per line, # comments. */
export function parseTum(text) {
  const points = [];
  for (const raw of text.split('\n')) {
    const line = raw.trim();
    if (!line || line.startsWith('#')) continue;
    const f = line.split(/\s+/).map(Number);
    if (f.length >= 4 && f.slice(1, 4).every(Number.isFinite)) points.push(f[1], f[2], f[3]);
  }
  return points;
}

export class MapViewer {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    container.append(this.renderer.domElement);
    container.dataset.background = BACKGROUND;

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(BACKGROUND);
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.1, 1000);
    this.camera.up.set(0, 0, 1); // maps are z-up (ENU or the local frame)
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.render());
    this.objects = [];

    this.resize();
    new ResizeObserver(() => this.resize()).observe(container);
  }

  resize() {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }

  clear() {
    for (const object of this.objects) {
      this.scene.remove(object);
      object.geometry.dispose();
      object.material.dispose();
    }
    this.objects = [];
  }

  /**
   * Shows a map (PLY file as ArrayBuffer) and optionally a trajectory (TUM text) in the same
   * frame. Returns {points, trajectoryPoints, colouring}.
   */
  show(plyBuffer, trajectoryText = null) {
    this.clear();
    const geometry = new PLYLoader().parse(plyBuffer);
    const position = geometry.getAttribute('position');
    const count = position ? position.count : 0;
    if (!count) throw new Error('map.ply holds no points');

    // Work around float precision far from the origin: centre everything on the cloud.
    geometry.computeBoundingBox();
    const box = geometry.boundingBox;
    const centre = box.getCenter(new THREE.Vector3());
    geometry.translate(-centre.x, -centre.y, -centre.z);

    const ownColours = geometry.hasAttribute('color');
    if (!ownColours) geometry.setAttribute('color', heightColours(geometry.getAttribute('position')));
    const cloud = new THREE.Points(
      geometry,
      new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true }),
    );
    this.add(cloud);

    let trajectoryPoints = 0;
    if (trajectoryText) {
      const xyz = parseTum(trajectoryText);
      trajectoryPoints = xyz.length / 3;
      if (trajectoryPoints >= 2) {
        const line = new THREE.BufferGeometry();
        line.setAttribute('position', new THREE.Float32BufferAttribute(xyz, 3));
        line.translate(-centre.x, -centre.y, -centre.z);
        // WebGL draws lines 1 px wide, so the poses are also drawn as dots.
        this.add(new THREE.Line(line, new THREE.LineBasicMaterial({ color: TRAJECTORY_COLOUR })));
        this.add(new THREE.Points(line.clone(), new THREE.PointsMaterial({ color: TRAJECTORY_COLOUR, size: 4, sizeAttenuation: false })));
      }
    }

    this.fit(box.getSize(new THREE.Vector3()));
    return { points: count, trajectoryPoints, colouring: ownColours ? 'vertex colours' : 'height' };
  }

  add(object) {
    this.scene.add(object);
    this.objects.push(object);
  }

  /** Looks at the (centred) cloud of the given size from the south, above, so it all shows. */
  fit(size) {
    const radius = Math.max(0.5 * size.length(), 1);
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    const distance = (0.85 * radius) / Math.sin(Math.min(fov, fov * this.camera.aspect) / 2);
    this.camera.position.set(0, -0.75, 0.66).normalize().multiplyScalar(distance);
    this.camera.near = distance / 1000;
    this.camera.far = distance * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.set(0, 0, 0);
    this.controls.maxDistance = distance * 5;
    this.controls.update();
    this.render();
  }
}
