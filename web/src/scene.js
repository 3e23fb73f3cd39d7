// The three.js part of the replay: robot, ghost robot, end-effector paths,
// camera framing and the kinematic queries of window.hitrackView.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import URDFLoader from 'urdf-loader';
import { sampleIndex, sampleRows } from './data.js';

// Colours the browser test relies on as well (tests/web/replay.test.mjs).
export const COLORS = {
  robotDefault: '#8a9bb0', // visuals the URDF leaves without a material
  tipMarker: '#ff7f0e',
  ghost: '#2e9d5b',
  trace: '#c62828',
  desired: '#1e6fd9',
  background: '#f4f6f9',
};

export class ReplayScene {
  constructor(container, data, { onWarning } = {}) {
    this.data = data;
    this.onWarning = onWarning || (() => {});
    this.q = new Array(data.joint_names.length).fill(0);
    this.qDesired = data.q_desired ? new Array(data.joint_names.length).fill(0) : null;

    // three.js r163+ renders with WebGL2 only; say so plainly where it is missing.
    const canvas = document.createElement('canvas');
    const context = canvas.getContext('webgl2', { antialias: true });
    if (!context) throw new Error('this browser offers no WebGL2: the 3D view cannot be shown');
    this.renderer = new THREE.WebGLRenderer({ canvas, context, antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(new THREE.Color(COLORS.background), 1);
    container.appendChild(canvas);
    this.canvas = canvas;

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
    this.camera.up.set(0, 0, 1); // URDF is z-up
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8d8d8d, 1.6));
    // A light that moves with the camera keeps the side the user looks at lit.
    const headlight = new THREE.DirectionalLight(0xffffff, 1.8);
    headlight.position.set(0.5, 1, 1);
    this.camera.add(headlight);
    this.scene.add(this.camera);

    this.robot = this.loadRobot();
    this.scene.add(this.robot);
    this.tipLink = this.robot.links[data.tip] || this.robot.frames?.[data.tip];
    if (!this.tipLink) throw new Error(`the URDF has no link named "${data.tip}" (the replay's tip)`);
    this.joints = data.joint_names.map((name) => {
      const joint = this.robot.joints[name];
      if (!joint) throw new Error(`the URDF has no joint named "${name}"`);
      return joint;
    });

    if (this.qDesired) {
      this.ghost = this.loadRobot();
      this.ghostJoints = data.joint_names.map((name) => this.ghost.joints[name]);
      const ghostMaterial = new THREE.MeshLambertMaterial({
        color: new THREE.Color(COLORS.ghost), transparent: true, opacity: 0.28, depthWrite: false,
        // Pushed back in depth: where the ghost coincides with the robot (good
        // tracking) the robot wins cleanly instead of z-fighting with it.
        polygonOffset: true, polygonOffsetFactor: 2, polygonOffsetUnits: 8,
      });
      this.ghost.traverse((o) => { if (o.isMesh) { o.material = ghostMaterial; o.renderOrder = 1; } });
      this.scene.add(this.ghost);
    }

    this.addPaths();
    this.extent = this.frame();
    this.addGroundAndTip();

    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.target.copy(this.target);
    this.controls.update();
    this.controls.addEventListener('change', () => this.render());

    this.onFirstFrame = null;
    this.rendered = false;
  }

  loadRobot() {
    const loader = new URDFLoader();
    loader.parseCollision = false;
    loader.loadMeshCb = (path, manager, material, done) => {
      this.onWarning(`mesh geometry is not shown in the replay: ${path}`);
      done(null);
    };
    const robot = loader.parse(this.data.urdf);
    const fallback = new THREE.MeshPhongMaterial({ color: new THREE.Color(COLORS.robotDefault), shininess: 40 });
    robot.traverse((o) => {
      // urdf-loader gives a visual without <material> a fresh white material.
      if (o.isMesh && o.material.name === '' && o.material.color.getHex() === 0xffffff) o.material = fallback;
    });
    for (const joint of Object.values(robot.joints)) {
      // The replay shows what the run logged, even past a limit: never clamp.
      joint.ignoreLimits = true;
      if (joint.axis) joint.axis.normalize();
    }
    return robot;
  }

  addPaths() {
    const { data } = this;
    const toPositions = (rows) => new Float32Array(rows.flat());
    if (data.ee_desired) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(toPositions(data.ee_desired), 3));
      const line = new THREE.Line(geometry, new THREE.LineDashedMaterial({
        color: new THREE.Color(COLORS.desired), dashSize: 0.01, gapSize: 0.006,
      }));
      line.computeLineDistances();
      this.robot.add(line); // the paths are in the base frame
      this.desiredLine = line;
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(toPositions(data.ee), 3));
    this.trace = new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: new THREE.Color(COLORS.trace) }));
    this.trace.frustumCulled = false; // its bounds change with the draw range
    this.robot.add(this.trace);
  }

  // Box of everything the replay will show: the robot at a spread of samples
  // and both paths. Framing on it fits the planar arm and the iiwa alike.
  sceneBox() {
    const { data } = this;
    const box = new THREE.Box3();
    const n = data.t.length;
    const poses = 12;
    for (let i = 0; i < poses; i++) {
      const k = Math.round((i * (n - 1)) / (poses - 1));
      this.setPose(this.joints, data.q[k]);
      this.robot.updateMatrixWorld(true);
      box.expandByObject(this.robot, true);
    }
    const point = new THREE.Vector3();
    for (const rows of [data.ee, data.ee_desired]) {
      if (rows) for (const p of rows) box.expandByPoint(point.fromArray(p));
    }
    return box;
  }

  frame() {
    const box = this.sceneBox();
    const size = box.getSize(new THREE.Vector3());
    const center = box.getCenter(new THREE.Vector3());
    const radius = Math.max(0.5 * size.length(), 0.05);
    // A robot that moves in the x-y plane is best seen from above (tilted a
    // little for depth); a spatial one from the front right, slightly above.
    const planar = size.z < 0.2 * Math.max(size.x, size.y);
    this.planar = planar;
    const direction = planar ? new THREE.Vector3(0.15, -0.55, 1) : new THREE.Vector3(1.3, -1.0, 0.55);
    direction.normalize();
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    // The bounding sphere of a box overestimates a spatial arm: 0.85 of it
    // fills the view; a flat box seen at a tilt needs the whole sphere.
    const distance = ((planar ? 1.05 : 0.85) * radius) / Math.sin(fov / 2);
    this.target = center;
    this.camera.position.copy(center).addScaledVector(direction, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 10;
    this.camera.updateProjectionMatrix();
    this.camera.lookAt(center);
    this.homeDistance = distance;
    return { box, radius };
  }

  addGroundAndTip() {
    const { box, radius } = this.extent;
    // A grid in the base's x-y plane (z = 0) sized to the motion.
    const step = 10 ** Math.floor(Math.log10(radius));
    const half = Math.ceil((1.3 * radius) / step) * step;
    const grid = new THREE.GridHelper(2 * half, Math.round((2 * half) / step), 0xb8c0cc, 0xdde2e8);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(Math.round(((box.min.x + box.max.x) / 2) / step) * step,
      Math.round(((box.min.y + box.max.y) / 2) / step) * step, Math.min(0, box.min.z) - 1e-3);
    this.scene.add(grid);
    const axes = new THREE.AxesHelper(0.15 * radius);
    this.robot.add(axes);

    // The tip marker: an unlit sphere drawn over everything, so that the
    // checked end-effector point stays visible whatever the arm hides.
    const marker = new THREE.Mesh(
      new THREE.SphereGeometry(0.035 * radius, 20, 14),
      // transparent (at full opacity) so that it is drawn in the transparent
      // pass after the ghost robot, which would otherwise tint it.
      new THREE.MeshBasicMaterial({
        color: new THREE.Color(COLORS.tipMarker), depthTest: false, depthWrite: false, transparent: true,
      }),
    );
    marker.renderOrder = 10;
    this.tipLink.add(marker);
  }

  setPose(joints, q) {
    for (let i = 0; i < joints.length; i++) joints[i].setJointValue(q[i]);
  }

  // Poses robot, ghost and trace at `time` (already clamped to the log).
  setTime(time) {
    const { data } = this;
    this.setPose(this.joints, sampleRows(data.t, data.q, time, this.q));
    if (this.ghost) this.setPose(this.ghostJoints, sampleRows(data.t, data.q_desired, time, this.qDesired));
    this.trace.geometry.setDrawRange(0, sampleIndex(data.t, time) + 1);
  }

  resize(width, height) {
    if (width <= 0 || height <= 0) return;
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    if (!this.rendered) {
      this.rendered = true;
      if (this.onFirstFrame) this.onFirstFrame();
    }
  }

  resetCamera() {
    this.frame();
    this.controls.target.copy(this.target);
    this.controls.update();
  }

  // Pose of the tip link in the URDF root (base) frame, from three.js's own
  // world matrices: inverse(root.matrixWorld) * tip.matrixWorld.
  endEffectorPose() {
    this.robot.updateMatrixWorld(true);
    const relative = new THREE.Matrix4().copy(this.robot.matrixWorld).invert().multiply(this.tipLink.matrixWorld);
    const e = relative.elements; // column-major
    return {
      position: [e[12], e[13], e[14]],
      rotation: [[e[0], e[4], e[8]], [e[1], e[5], e[9]], [e[2], e[6], e[10]]],
    };
  }

  // The tip in CSS pixels, page coordinates (the canvas' offset included).
  projectedEndEffector() {
    this.robot.updateMatrixWorld(true);
    const p = new THREE.Vector3().setFromMatrixPosition(this.tipLink.matrixWorld).project(this.camera);
    const rect = this.canvas.getBoundingClientRect();
    return {
      x: rect.left + window.scrollX + ((p.x + 1) / 2) * rect.width,
      y: rect.top + window.scrollY + ((1 - p.y) / 2) * rect.height,
    };
  }
}
