// The 3-D view of a run (rda_app/components/view3d.py): trajectory, pipe and the vehicle's attitude.
//
// NED (x north, y east, z down, Fossen 2021) is drawn in three.js's frame (X right, Y up, Z towards the viewer) by
// the proper rotation P: X = east, Y = -down, Z = -north, so depth is drawn downwards and the handedness is kept.
// The vehicle's pose at sample k is the matrix P R(phi, theta, psi) (R = Rz(psi) Ry(theta) Rx(phi), body to NED)
// at the position P eta_1.  Rendered with three.js's SVGRenderer: no WebGL needed (any browser, offline).
import {
  BoxGeometry, BufferGeometry, Color, ConeGeometry, Float32BufferAttribute, GridHelper, Group, Line, LineBasicMaterial,
  Matrix4, Mesh, MeshBasicMaterial, PerspectiveCamera, Scene, Vector3,
} from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { SVGRenderer } from "three/addons/renderers/SVGRenderer.js";

const SPEEDS = [1, 5, 20, 100];

// NED -> three.js, relative to an origin (keeps float32 positions precise)
function toThree(n, e, d, o) {
  return [e - o[1], -(d - o[2]), -(n - o[0])];
}

// Fossen's zyx rotation, body -> NED, row-major
function rotation(phi, theta, psi) {
  const cf = Math.cos(phi), sf = Math.sin(phi), ct = Math.cos(theta), st = Math.sin(theta);
  const cp = Math.cos(psi), sp = Math.sin(psi);
  return [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,
          sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,
          -st, ct * sf, ct * cf];
}

function polyline(n, e, d, o, color, width) {
  const pos = new Float32Array(3 * n.length);
  for (let k = 0; k < n.length; k++) {
    const p = toThree(n[k], e[k], d[k], o);
    pos[3 * k] = p[0]; pos[3 * k + 1] = p[1]; pos[3 * k + 2] = p[2];
  }
  const geo = new BufferGeometry();
  geo.setAttribute("position", new Float32BufferAttribute(pos, 3));
  return new Line(geo, new LineBasicMaterial({ color: color, linewidth: width }));
}

// a box L x W x H in body axes (x forward, y starboard, z down) with a cone on the bow and a fin on top
function vehicleShape(size, scale) {
  const [L, W, H] = size.map((v) => v * scale);
  const group = new Group();
  const hull = new Mesh(new BoxGeometry(L, W, H), new MeshBasicMaterial({ color: 0xf2b33d }));
  group.add(hull);
  const bow = new Mesh(new ConeGeometry(0.35 * Math.min(W, H), 0.45 * L, 12),
                       new MeshBasicMaterial({ color: 0xc0392b }));
  bow.rotation.z = -Math.PI / 2;          // the cone's axis (+Y) along body +x
  bow.position.x = 0.5 * L + 0.225 * L;
  group.add(bow);
  const fin = new Mesh(new BoxGeometry(0.3 * L, 0.08 * W, 0.5 * H), new MeshBasicMaterial({ color: 0x1b4f72 }));
  fin.position.set(-0.2 * L, 0, -0.5 * H - 0.25 * H);     // on top: body -z is up
  group.add(fin);
  group.matrixAutoUpdate = false;
  return group;
}

function extent(d) {
  let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const [n, e, z] of [[d.north, d.east, d.depth], [d.pipe.north, d.pipe.east, d.pipe.depth]]) {
    for (let k = 0; k < n.length; k++) {
      const v = [n[k], e[k], z[k]];
      for (let i = 0; i < 3; i++) { lo[i] = Math.min(lo[i], v[i]); hi[i] = Math.max(hi[i], v[i]); }
    }
  }
  return [lo, hi];
}

function searchsorted(t, x) {
  let lo = 0, hi = t.length - 1;
  while (lo < hi) { const mid = (lo + hi) >> 1; if (t[mid] < x) lo = mid + 1; else hi = mid; }
  return lo;
}

export function render({ model, el }) {
  const box = document.createElement("div");
  box.className = "rda-view3d";
  const stage = document.createElement("div");
  stage.className = "rda-view3d-stage";
  const bar = document.createElement("div");
  bar.className = "rda-view3d-bar";
  const play = document.createElement("button");
  play.type = "button"; play.className = "rda-view3d-play"; play.textContent = "Play";
  const slider = document.createElement("input");
  slider.type = "range"; slider.min = "0"; slider.step = "1"; slider.value = "0";
  slider.className = "rda-view3d-time"; slider.setAttribute("aria-label", "time");
  const speed = document.createElement("select");
  speed.className = "rda-view3d-speed"; speed.setAttribute("aria-label", "replay speed");
  for (const s of SPEEDS) speed.add(new Option(`${s}x`, String(s), s === 20, s === 20));
  const clock = document.createElement("span");
  clock.className = "rda-view3d-clock";
  bar.append(play, slider, speed, clock);
  const note = document.createElement("div");
  note.className = "rda-view3d-note";
  box.append(stage, bar, note);
  el.append(box);

  const renderer = new SVGRenderer();
  renderer.setClearColor(new Color(0xf4f8fb), 1);
  stage.append(renderer.domElement);
  const camera = new PerspectiveCamera(45, 1.6, 0.1, 1e5);
  const controls = new OrbitControls(camera, renderer.domElement);
  let scene = null, vehicle = null, data = null, origin = [0, 0, 0], k = 0, playing = false, last = null;
  const view = { track: null, pipe: null, vehicle: null, origin: origin, index: () => k, ready: false };
  box.rdaView = view;

  const draw = () => { if (scene) renderer.render(scene, camera); };
  controls.addEventListener("change", draw);

  let width = 0;
  const size = () => {
    const w = Math.max(200, stage.clientWidth || box.clientWidth || 600);
    if (w === width && scene) { draw(); return; }
    width = w;
    const h = Math.max(200, model.height_px || 420);
    renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    draw();
  };

  const pose = (i) => {
    k = Math.max(0, Math.min(data.t.length - 1, i));
    const R = rotation(data.phi[k], data.theta[k], data.psi[k]);
    const p = toThree(data.north[k], data.east[k], data.depth[k], origin);
    // rows of P R: (R row 1, -R row 2, -R row 0)
    vehicle.matrix.set(R[3], R[4], R[5], p[0],
                       -R[6], -R[7], -R[8], p[1],
                       -R[0], -R[1], -R[2], p[2],
                       0, 0, 0, 1);
    vehicle.matrixWorldNeedsUpdate = true;
    slider.value = String(k);
    clock.textContent = `t = ${data.t[k].toFixed(1)} s of ${data.t[data.t.length - 1].toFixed(1)} s`;
    box.dataset.index = String(k);
    draw();
  };

  const build = () => {
    const t0 = performance.now();
    data = model.data;
    playing = false; play.textContent = "Play";
    if (!data || !data.t || data.t.length === 0) {
      scene = null; view.ready = false;
      renderer.domElement.replaceChildren();
      note.textContent = model.empty_text || "No run yet.";
      box.dataset.points = "0";
      box.dataset.serial = String(model.serial || 0);
      slider.disabled = play.disabled = true;
      return;
    }
    const [lo, hi] = extent(data);
    origin = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
    view.origin = origin;
    const span = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1.0);
    const scale = Math.max(1, Math.round(0.04 * span / data.body[0]));
    scene = new Scene();
    view.pipe = polyline(data.pipe.north, data.pipe.east, data.pipe.depth, origin, 0x2e7d32, 4);
    view.track = polyline(data.north, data.east, data.depth, origin, 0x1565c0, 2);
    scene.add(view.pipe, view.track);
    vehicle = vehicleShape(data.body, scale);
    view.vehicle = vehicle;
    scene.add(vehicle);
    // north arrow and the surface reference at the box's corner
    const c = [lo[0], lo[1], Math.min(lo[2], 0)];
    const L = 0.15 * span;
    const axis = (dn, de, dd, color) => polyline([c[0], c[0] + dn], [c[1], c[1] + de], [c[2], c[2] + dd], origin,
                                                 color, 2);
    scene.add(axis(L, 0, 0, 0xc62828), axis(0, L, 0, 0x6a1b9a), axis(0, 0, L, 0x424242));
    // the sea surface (z = 0, or the top of the drawing if the run went above it) as a light grid
    const grid = new GridHelper(1.2 * span, 12, 0xb0bec5, 0xd5dde2);
    grid.position.set(0, -(Math.min(lo[2], 0) - origin[2]), 0);
    scene.add(grid);
    const eye = toThree(origin[0] - 0.95 * span, origin[1] - 0.7 * span, origin[2] - 0.6 * span, origin);
    camera.position.set(eye[0], eye[1], eye[2]);
    camera.near = span / 1000; camera.far = span * 20;
    controls.target = new Vector3(0, 0, 0);
    controls.update();
    slider.max = String(data.t.length - 1);
    slider.disabled = play.disabled = false;
    note.textContent = `${data.note || ""} Axes from the corner: north (red), east (purple), down (grey); ` +
                       `the grid is the sea surface, depth is drawn downwards. Drag to rotate, wheel to zoom. Vehicle drawn ${scale}x its size` +
                       `${scale > 1 ? " (to be seen at this scale)" : ""}; bow cone red, fin on top.`;
    box.dataset.points = String(data.t.length);
    box.dataset.samples = String(data.samples || data.t.length);
    box.dataset.scale = String(scale);
    size();
    pose(0);
    view.ready = true;
    box.dataset.buildMs = (performance.now() - t0).toFixed(1);
    box.dataset.serial = String(data.serial || 0);
  };

  slider.addEventListener("input", () => { playing = false; play.textContent = "Play"; pose(Number(slider.value)); });
  const step = (now) => {
    if (!playing || !data) return;
    const dt = last === null ? 0 : (now - last) / 1000;
    last = now;
    const tnow = data.t[k] + dt * Number(speed.value);
    const i = searchsorted(data.t, tnow);
    pose(i);
    if (i >= data.t.length - 1) { playing = false; play.textContent = "Play"; return; }
    requestAnimationFrame(step);
  };
  play.addEventListener("click", () => {
    if (!data) return;
    playing = !playing;
    play.textContent = playing ? "Pause" : "Play";
    if (playing) {
      if (k >= data.t.length - 1) pose(0);
      last = null;
      requestAnimationFrame(step);
    }
  });
  model.on("data", build);
  const observer = new ResizeObserver(() => size());
  observer.observe(stage);
  model.on("remove", () => { playing = false; observer.disconnect(); controls.dispose(); });
  build();
}
