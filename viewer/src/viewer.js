// The replay of one hexcpg walk: the robot and terrain in 3D from the
// model's geometry, the seed's pens as trails, and time panels (footfall
// diagram, circuit traces, joint targets against angles) on one clock.
// Data comes inline from <script id="hexcpg-data" type="application/json">
// (written by hexcpg.app.viewer); nothing is fetched.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";
import { sweepPage } from "./sweep.js";

// the body's legs come with the page's data (hexcpg's body model), in its order; colours cycle over them
const GAIT_COLOURS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];

function floats(b64) {
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer);
}

function bytesOf(b64) {
  const bin = atob(b64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

// MuJoCo quaternions are (w, x, y, z); three's are (x, y, z, w).
function quat(a, i) {
  return new THREE.Quaternion(a[i + 1], a[i + 2], a[i + 3], a[i]);
}

// The ground's grid on a plain plane, in the plane's own frame: a dark band 1.2 cm wide (and a line, so that
// it stays whole far away) on every metre of the world over the whole plane, and a thin line every 10 cm
// around the walk (where the camera looks).  Where WebGL runs in software a textured ground costs more per
// pixel than the rest of the picture; these cost only their own pixels.  Lines come in 0.5 m pieces:
// software rasterisers drop a whole line that crosses the camera's plane, not only the part behind it.
function gridMeshes(sx, sy, centre, extent) {
  const [px0, px1, py0, py1] = [centre[0] - sx / 2, centre[0] + sx / 2, centre[1] - sy / 2, centre[1] + sy / 2];
  const band = [], w = 0.006, major = [], minor = [];
  const quad = (x0, y0, x1, y1) => {
    const [a, b, c, d] = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]].map(([x, y]) => [x - centre[0], y - centre[1], 0]);
    band.push(...a, ...b, ...c, ...a, ...c, ...d);
  };
  // near the walk (the camera's neighbourhood) 0.5 m pieces, beyond it one piece each side: few lines to set up
  const [nx0, nx1, ny0, ny1] = [extent[0] - 3, extent[1] + 3, extent[2] - 3, extent[3] + 3];
  const cuts = (a0, a1, n0, n1) => {
    const c = [a0];
    for (let a = Math.max(a0, n0); a < Math.min(a1, n1); a += 0.5) if (a > c[c.length - 1]) c.push(a);
    if (Math.min(a1, n1) > c[c.length - 1]) c.push(Math.min(a1, n1));
    if (a1 > c[c.length - 1]) c.push(a1);
    return c;
  };
  const line = (out, x0, y0, x1, y1) => { // axis-aligned: x0 == x1 or y0 == y1
    const along = x0 === x1 ? cuts(y0, y1, ny0, ny1) : cuts(x0, x1, nx0, nx1);
    for (let k = 0; k + 1 < along.length; k++) {
      const [a, b] = [along[k], along[k + 1]];
      if (x0 === x1) out.push(x0 - centre[0], a - centre[1], 0, x0 - centre[0], b - centre[1], 0);
      else out.push(a - centre[0], y0 - centre[1], 0, b - centre[0], y0 - centre[1], 0);
    }
  };
  for (let m = Math.ceil(px0); m <= px1; m++) { quad(m - w, py0, m + w, py1); line(major, m, py0, m, py1); }
  for (let m = Math.ceil(py0); m <= py1; m++) { quad(px0, m - w, px1, m + w); line(major, px0, m, px1, m); }
  const [ex0, ex1, ey0, ey1] = [Math.max(px0, Math.floor(extent[0] - 1.5)), Math.min(px1, Math.ceil(extent[1] + 1.5)),
    Math.max(py0, Math.floor(extent[2] - 1.5)), Math.min(py1, Math.ceil(extent[3] + 1.5))];
  for (let k = Math.ceil(ex0 * 10); k <= ex1 * 10; k++) if (k % 10) line(minor, k / 10, ey0, k / 10, ey1);
  for (let k = Math.ceil(ey0 * 10); k <= ey1 * 10; k++) if (k % 10) line(minor, ex0, k / 10, ex1, k / 10);
  const geometry = (pts) => {
    const geo = new THREE.BufferGeometry();
    geo.setAttribute("position", new THREE.Float32BufferAttribute(pts, 3));
    return geo;
  };
  const dark = 0x59626d;
  const group = new THREE.Group();
  for (const o of [new THREE.LineSegments(geometry(minor), new THREE.LineBasicMaterial({ color: 0xaab1b9 })),
    new THREE.LineSegments(geometry(major), new THREE.LineBasicMaterial({ color: dark })),
    new THREE.Mesh(geometry(band), new THREE.MeshBasicMaterial({ color: dark, side: THREE.DoubleSide }))]) {
    o.userData.ground = true;
    group.add(o);
  }
  return group;
}

function geomMesh(g, extent) {
  const colour = new THREE.Color(g.rgba[0], g.rgba[1], g.rgba[2]);
  // Lambert shading: per pixel a fraction of the physically based material's cost, which decides the frame
  // rate where WebGL runs in software (SwiftShader, llvmpipe)
  const mat = new THREE.MeshLambertMaterial({ color: colour });
  let geo;
  if (g.type === "plane") {
    const sx = g.size[0] > 0 ? 2 * g.size[0] : 40, sy = g.size[1] > 0 ? 2 * g.size[1] : 40;
    geo = new THREE.PlaneGeometry(sx, sy);
    // unlit and untextured: the ground is most of the picture, and where WebGL runs in software its
    // lighting or a texture would cost more than everything else drawn.  Pushed back in depth, so that
    // the grid's lines on it always win the depth test
    const ground = new THREE.MeshBasicMaterial({ color: new THREE.Color(0.86, 0.88, 0.9), polygonOffset: true,
      polygonOffsetFactor: 1, polygonOffsetUnits: 4 });
    const mesh = new THREE.Mesh(geo, ground);
    mesh.position.set(g.pos[0], g.pos[1], g.pos[2]);
    mesh.quaternion.copy(quat(g.quat, 0));
    mesh.add(gridMeshes(sx, sy, [g.pos[0], g.pos[1]], extent));
    mesh.receiveShadow = true;
    mesh.userData.ground = true;
    return mesh;
  } else if (g.type === "box") {
    geo = new THREE.BoxGeometry(2 * g.size[0], 2 * g.size[1], 2 * g.size[2]);
  } else if (g.type === "capsule") {
    geo = new THREE.CapsuleGeometry(g.size[0], 2 * g.size[1], 6, 12);
    geo.rotateX(Math.PI / 2); // three's capsule runs along y, MuJoCo's along z
  } else if (g.type === "cylinder") {
    geo = new THREE.CylinderGeometry(g.size[0], g.size[0], 2 * g.size[1], 16);
    geo.rotateX(Math.PI / 2);
  } else if (g.type === "sphere") {
    geo = new THREE.SphereGeometry(g.size[0], 16, 12);
  } else if (g.type === "ellipsoid") {
    geo = new THREE.SphereGeometry(1, 16, 12);
    geo.scale(g.size[0], g.size[1], g.size[2]);
  } else if (g.type === "hfield") {
    const h = g.hfield;
    geo = new THREE.PlaneGeometry(2 * h.size[0], 2 * h.size[1], h.ncol - 1, h.nrow - 1);
    const pos = geo.attributes.position;
    const z = floats(h.data);
    for (let r = 0; r < h.nrow; r++)
      for (let c = 0; c < h.ncol; c++) pos.setZ((h.nrow - 1 - r) * h.ncol + c, z[r * h.ncol + c] * h.size[2]);
    geo.computeVertexNormals();
  } else {
    return null;
  }
  const mesh = new THREE.Mesh(geo, mat);
  mesh.position.set(g.pos[0], g.pos[1], g.pos[2]);
  mesh.quaternion.copy(quat(g.quat, 0));
  mesh.castShadow = g.body !== 0;
  mesh.receiveShadow = true;
  return mesh;
}

class Replay {
  constructor(data, root) {
    this.d = data;
    this.t = floats(data.t);
    this.n = this.t.length;
    this.poses = floats(data.body_poses); // frame x body x (x y z qw qx qy qz)
    this.nb = data.bodies.length;
    if (!Array.isArray(data.legs) || !data.legs.length) throw new Error("the page's data names no legs");
    this.legs = data.legs.map(String);
    this.nl = this.legs.length;
    this.contact = bytesOf(data.contact); // frame x leg
    this.feet = floats(data.foot_pos); // frame x leg x 3
    this.series = Object.fromEntries(Object.entries(data.series).map(([k, v]) => [k, floats(v)]));
    this.frame = 0;
    this.playing = false;
    this.speed = 1;
    this.follow = true;
    this.frames = 0;
    this.has3d = true;
    try {
      this.build3d(root.querySelector("#view3d"));
    } catch (e) { // no WebGL (e.g. a headless browser without a GPU): the panels still work
      this.has3d = false;
      this.webglError = String(e && e.message ? e.message : e);
      const note = document.createElement("p");
      note.style.padding = "1em";
      note.textContent = `The 3D view needs WebGL, which this browser does not offer here (${this.webglError}). ` +
        "The time panels and controls still work.";
      root.querySelector("#view3d").replaceChildren(note);
    }
    this.buildPanels(root);
    this.buildControls(root);
    this.show(0);
  }

  build3d(el) {
    const w = el.clientWidth || 640, h = el.clientHeight || 480;
    // anti-aliasing costs most where WebGL runs in software (SwiftShader, llvmpipe): off there
    const probe = document.createElement("canvas").getContext("webgl2");
    const info = probe && probe.getExtension("WEBGL_debug_renderer_info");
    const gpu = info ? String(probe.getParameter(info.UNMASKED_RENDERER_WEBGL)) : "";
    this.software = /swiftshader|llvmpipe|software/i.test(gpu);
    this.renderer = new THREE.WebGLRenderer({ antialias: !this.software, preserveDrawingBuffer: true });
    this.renderer.setSize(w, h);
    // The default look has no shadow map (a soft shadow under the body instead): in software WebGL a
    // shadow-mapped frame costs about twice as much.  setShadows(true) turns real shadows on.
    this.renderer.shadowMap.enabled = false;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    el.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xeef1f5);
    THREE.Object3D.DEFAULT_UP.set(0, 0, 1);
    this.camera = new THREE.PerspectiveCamera(45, w / h, 0.01, 200);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(-0.9, -1.3, 0.8);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0, 0.08);
    this.controls.maxPolarAngle = 0.48 * Math.PI; // the camera stays above the ground
    this.controls.addEventListener("change", () => { this.dirty = true; });
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 1.8);
    sun.position.set(2, -3, 5);
    sun.castShadow = true;
    this.scene.add(sun);
    this.bodyGroups = [];
    for (let b = 0; b < this.nb; b++) {
      const grp = new THREE.Group();
      this.scene.add(grp);
      this.bodyGroups.push(grp);
    }
    const world = new THREE.Group();
    this.scene.add(world);
    this.footMeshes = {};
    this.obstacles = 0;
    const extent = [Infinity, -Infinity, Infinity, -Infinity]; // the walk's x and y range
    for (let i = 0; i < this.n; i++) {
      const o = i * this.nb * 7;
      extent[0] = Math.min(extent[0], this.poses[o]); extent[1] = Math.max(extent[1], this.poses[o]);
      extent[2] = Math.min(extent[2], this.poses[o + 1]); extent[3] = Math.max(extent[3], this.poses[o + 1]);
    }
    for (const g of this.d.geoms) {
      const mesh = geomMesh(g, extent);
      if (!mesh) continue;
      if (g.body === 0) {
        world.add(mesh);
        if (g.type !== "plane") this.obstacles++;
        else if (!this.groundPlane && Math.abs(Math.abs(g.quat[0]) - 1) < 1e-9) this.groundPlane = mesh; // level
      } else {
        this.bodyGroups[this.d.bodies.indexOf(g.body)].add(mesh);
      }
      if (g.foot !== undefined && g.foot !== null) this.footMeshes[g.foot] = mesh;
    }
    if (this.groundPlane) this.groundAsBackground(world, extent);
    this.addGroundMarks(world);
    if (!this.obstacles) this.addBodyShadow();
    // pens: the body's path and the six feet's
    const pen = (colour, values, stride, offset) => {
      const pos = new Float32Array(this.n * 3);
      for (let i = 0; i < this.n; i++)
        for (let k = 0; k < 3; k++) pos[3 * i + k] = values[i * stride + offset + k];
      const geo = new THREE.BufferGeometry();
      geo.setAttribute("position", new THREE.BufferAttribute(pos, 3));
      geo.setDrawRange(0, 1);
      const line = new THREE.Line(geo, new THREE.LineBasicMaterial({ color: colour }));
      this.scene.add(line);
      return line;
    };
    this.bodyPen = pen(0x111111, this.poses, this.nb * 7, 0);
    this.footPens = this.legs.map((_, l) => pen(GAIT_COLOURS[l % GAIT_COLOURS.length], this.feet, 3 * this.nl, 3 * l));
  }

  groundAsBackground(world, extent) {
    // Where WebGL runs in software, filling the level ground costs more than everything else drawn (it
    // covers most of the picture).  The picture is cleared to the ground's colour instead, and a sky (a
    // cylinder far around the walk) is drawn above the horizon; the plane stays to receive the shadows of
    // setShadows(true), drawing only them.
    const ground = this.groundPlane, r = 120;
    const geo = new THREE.CylinderGeometry(r, r, r, 48, 1, true);
    geo.rotateX(Math.PI / 2); // three's cylinder runs along y
    this.sky = new THREE.Mesh(geo, new THREE.MeshBasicMaterial({ color: this.scene.background, side: THREE.BackSide }));
    this.sky.position.set((extent[0] + extent[1]) / 2, (extent[2] + extent[3]) / 2, ground.position.z + r / 2);
    world.add(this.sky);
    ground.updateMatrixWorld();
    for (const grid of [...ground.children]) world.attach(grid); // the grid stays, drawn on the cleared picture
    this.scene.background = ground.material.color.clone();
    ground.material = new THREE.ShadowMaterial({ opacity: 0.3, polygonOffset: true, polygonOffsetFactor: 1,
      polygonOffsetUnits: 4 });
    ground.visible = this.renderer.shadowMap.enabled;
  }

  addBodyShadow() {
    // a soft dark patch on flat ground under the body, following it: the depth cue a shadow gives
    const n = 64, canvas = document.createElement("canvas");
    canvas.width = canvas.height = n;
    const ctx = canvas.getContext("2d");
    const grad = ctx.createRadialGradient(n / 2, n / 2, 0, n / 2, n / 2, n / 2);
    grad.addColorStop(0, "rgba(0,0,0,0.45)");
    grad.addColorStop(1, "rgba(0,0,0,0)");
    ctx.fillStyle = grad;
    ctx.fillRect(0, 0, n, n);
    const body = this.d.geoms.find((g) => g.body !== 0 && g.type === "box");
    const sx = body ? 2.6 * body.size[0] : 0.6, sy = body ? 2.6 * Math.max(body.size[1], 0.1) : 0.3;
    this.blob = new THREE.Mesh(new THREE.PlaneGeometry(sx, sy),
      new THREE.MeshBasicMaterial({ map: new THREE.CanvasTexture(canvas), transparent: true, depthWrite: false,
        polygonOffset: true, polygonOffsetFactor: -4, polygonOffsetUnits: -64 })); // in front of the ground, at any depth precision
    this.blob.position.z = 0.004;
    this.scene.add(this.blob);
  }

  addGroundMarks(world) {
    // the distance along the initial heading every metre, beside the path (the ground's grid has 10 cm
    // lines and every metre darker): a walk seen with "follow" on shows that it moves, and how far
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity;
    for (let i = 0; i < this.n; i++) {
      const o = i * this.nb * 7;
      x0 = Math.min(x0, this.poses[o]); x1 = Math.max(x1, this.poses[o]);
      y0 = Math.min(y0, this.poses[o + 1]);
    }
    this.grid = this.d.geoms.filter((g) => g.type === "plane" && g.body === 0).length;
    this.distanceMarks = [];
    for (let m = Math.floor(x0); m <= Math.ceil(x1) + 1; m++) {
      const canvas = document.createElement("canvas");
      canvas.width = 128; canvas.height = 48;
      const ctx = canvas.getContext("2d");
      ctx.font = "bold 34px sans-serif";
      ctx.fillStyle = "#2b3440";
      ctx.textAlign = "center";
      ctx.fillText(`${m} m`, 64, 36);
      const sprite = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(canvas),
        depthWrite: false }));
      sprite.scale.set(0.24, 0.09, 1);
      sprite.position.set(m, y0 - 0.35, 0.05);
      world.add(sprite);
      this.distanceMarks.push(m);
    }
  }

  buildPanels(root) {
    this.panels = [...root.querySelectorAll("canvas.panel")];
    for (const c of this.panels) {
      // Each panel is drawn on its canvas (kept, hidden: it holds the panel's data attributes) and shown
      // as a picture of it: where the browser composites in software, a still picture costs a fraction
      // of a canvas in every frame of the 3D view.  The time cursor is an element over the picture:
      // moving it redraws no pixels of the panel.
      const holder = document.createElement("div");
      holder.className = "panel-holder";
      holder.style.cssText = `position:relative;width:${c.width + 2}px`;
      c.replaceWith(holder);
      const picture = document.createElement("img");
      picture.className = "panel-picture";
      picture.dataset.kind = c.dataset.kind;
      picture.alt = c.dataset.title || "footfall diagram";
      picture.width = c.width;
      picture.height = c.height;
      c.style.display = "none";
      const cursor = document.createElement("div");
      cursor.style.cssText = "position:absolute;top:1px;width:2px;background:#d62728;pointer-events:none;" +
        `height:${c.height}px;left:0`;
      holder.append(picture, c, cursor);
      picture.addEventListener("click", (e) => {
        const r = picture.getBoundingClientRect();
        this.seek(this.timeAt(c, e.clientX - r.left - 1)); // inside its 1 px border
      });
      c._cursor = cursor;
      c._picture = picture;
    }
    this.span = [this.t[0], this.t[this.n - 1]];
  }

  timeAt(canvas, x) {
    const left = 40, right = canvas.width - 8;
    const f = Math.min(1, Math.max(0, (x - left) / (right - left)));
    return this.span[0] + f * (this.span[1] - this.span[0]);
  }

  xOf(canvas, t) {
    const left = 40, right = canvas.width - 8;
    return left + ((t - this.span[0]) / (this.span[1] - this.span[0])) * (right - left);
  }

  drawPanels() {
    for (const c of this.panels) {
      if (!c._drawn) {
        this.drawStatic(c);
        c._picture.src = c.toDataURL("image/png");
        c._drawn = true;
      }
      const x = this.xOf(c, this.t[this.frame]);
      c._cursor.style.transform = `translateX(${(x - 1).toFixed(1)}px)`;
      c.dataset.cursor = x.toFixed(2);
    }
  }

  timeTicks(ctx, c, bottom) {
    // ticks every 1, 2 or 5 x 10^k s, about one per 60 px, labelled in seconds
    const span = this.span[1] - this.span[0];
    const want = span / Math.max(1, (c.width - 48) / 60);
    const mag = Math.pow(10, Math.floor(Math.log10(want)));
    const step = [1, 2, 5, 10].map((m) => m * mag).find((v) => v >= want) || 10 * mag;
    ctx.strokeStyle = "#888";
    ctx.fillStyle = "#444";
    ctx.lineWidth = 1;
    ctx.textAlign = "center";
    const digits = step < 1 ? Math.ceil(-Math.log10(step)) : 0;
    const labels = [];
    for (let t = Math.ceil(this.span[0] / step) * step; t <= this.span[1] + 1e-9; t += step) {
      const x = Math.round(this.xOf(c, t)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(x, bottom);
      ctx.lineTo(x, bottom + 4);
      ctx.stroke();
      if (x < c.width - 36) { // the unit's place is kept
        ctx.fillText(t.toFixed(digits), x, bottom + 14);
        labels.push(t.toFixed(digits));
      }
    }
    c.dataset.ticks = labels.join(",");
    ctx.textAlign = "right";
    ctx.fillText("t [s]", c.width - 2, bottom + 14);
    ctx.textAlign = "left";
  }

  key(ctx, entries, x, y) {
    ctx.canvas.dataset.key = entries.map(([name]) => name).join(",");
    // the colour key: a sample of each line (dashed where the line is) and its name
    ctx.font = "11px sans-serif";
    for (const [name, colour, dashed] of entries) {
      ctx.strokeStyle = colour;
      ctx.lineWidth = 2;
      ctx.setLineDash(dashed ? [4, 3] : []);
      ctx.beginPath();
      ctx.moveTo(x, y - 4);
      ctx.lineTo(x + 16, y - 4);
      ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = "#333";
      ctx.fillText(name, x + 20, y);
      x += 26 + ctx.measureText(name).width;
    }
  }

  drawStatic(c) {
    // layout: a title and colour key on top, the plot, the time axis below
    const ctx = c.getContext("2d");
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, c.width, c.height);
    ctx.font = "11px sans-serif";
    ctx.fillStyle = "#333";
    const top = 16, bottom = c.height - 18;
    const kind = c.dataset.kind;
    if (kind === "footfall") {
      const rowH = (bottom - top) / this.nl;
      this.legs.forEach((leg, l) => {
        ctx.fillStyle = "#333";
        ctx.fillText(leg, 8, top + rowH * l + rowH / 2 + 4);
        ctx.fillStyle = "#000";
        let i = 0;
        while (i < this.n - 1) { // one bar per run of raised samples
          if (this.contact[i * this.nl + l]) { i++; continue; }
          let j = i;
          while (j < this.n - 1 && !this.contact[j * this.nl + l]) j++;
          const x0 = this.xOf(c, this.t[i]), x1 = this.xOf(c, this.t[j]);
          ctx.fillRect(x0, top + rowH * l + 1, Math.max(1, x1 - x0), rowH - 2);
          i = j;
        }
      });
      ctx.fillStyle = "#333";
      ctx.fillText("footfall diagram:", 40, 11);
      ctx.fillStyle = "#000";
      ctx.fillRect(140, 3, 16, 9);
      ctx.fillStyle = "#333";
      ctx.fillText("foot raised (swing)", 160, 11);
      ctx.strokeStyle = "#999";
      ctx.strokeRect(275.5, 3.5, 16, 9);
      ctx.fillText("foot down (stance)", 296, 11);
    } else {
      const names = c.dataset.series.split(",");
      const vals = names.map((k) => this.series[k]).filter(Boolean);
      let lo = Infinity, hi = -Infinity;
      for (const v of vals) for (const y of v) { if (y < lo) lo = y; if (y > hi) hi = y; }
      if (!(hi > lo)) { lo -= 1; hi += 1; }
      const yOf = (y) => top + 2 + (1 - (y - lo) / (hi - lo)) * (bottom - top - 4);
      const entries = [];
      names.forEach((k, j) => {
        const v = this.series[k];
        if (!v) return;
        const colour = GAIT_COLOURS[j % GAIT_COLOURS.length], dashed = k.includes("target");
        entries.push([k, colour, dashed]);
        ctx.strokeStyle = colour;
        ctx.setLineDash(dashed ? [4, 3] : []);
        ctx.lineWidth = 1;
        ctx.beginPath();
        for (let i = 0; i < this.n; i++) {
          const x = this.xOf(c, this.t[i]), y = yOf(v[i]);
          if (i) ctx.lineTo(x, y); else ctx.moveTo(x, y);
        }
        ctx.stroke();
      });
      ctx.setLineDash([]);
      ctx.fillStyle = "#333";
      const title = `${c.dataset.title} [${c.dataset.unit}]`;
      ctx.fillText(title, 40, 11);
      this.key(ctx, entries, 48 + ctx.measureText(title).width, 11);
      ctx.fillStyle = "#333";
      ctx.fillText(hi.toPrecision(3), 2, top + 9);
      ctx.fillText(lo.toPrecision(3), 2, bottom - 2);
    }
    ctx.strokeStyle = "#bbb";
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(40, bottom + 0.5);
    ctx.lineTo(c.width - 8, bottom + 0.5);
    ctx.stroke();
    this.timeTicks(ctx, c, bottom);
  }

  buildControls(root) {
    const $ = (s) => root.querySelector(s);
    this.ui = { play: $("#play"), scrub: $("#scrub"), speed: $("#speed"), time: $("#time"), follow: $("#follow") };
    this.ui.scrub.max = String(this.n - 1);
    this.ui.play.onclick = () => (this.playing ? this.pause() : this.play());
    this.ui.scrub.oninput = () => this.show(Number(this.ui.scrub.value));
    this.ui.speed.onchange = () => (this.speed = Number(this.ui.speed.value));
    this.ui.follow.onchange = () => (this.follow = this.ui.follow.checked);
    const legSel = $("#leg");
    if (legSel) legSel.onchange = () => {
      for (const c of this.panels) {
        if (c.dataset.joint) {
          c.dataset.series = `${c.dataset.joint}_${legSel.value},${c.dataset.joint}_target_${legSel.value}`;
          c.dataset.title = `${legSel.value} ${c.dataset.joint}`;
          c._drawn = false;
        }
      }
      this.drawPanels();
    };
    $("#back").onclick = () => this.step(-1);
    $("#fwd").onclick = () => this.step(1);
    // space and the arrows act on the replay whatever has focus (the scrubber would also move itself,
    // a menu would swallow them): once per press, the control's own handling prevented
    document.addEventListener("keydown", (e) => {
      if (!["Space", "ArrowRight", "ArrowLeft"].includes(e.code)) return;
      e.preventDefault();
      if (e.code === "Space") { if (!e.repeat) (this.playing ? this.pause() : this.play()); }
      else this.step(e.code === "ArrowRight" ? 1 : -1);
    }, true);
  }

  play() {
    this.playing = true;
    this.ui.play.textContent = "pause";
    this.clock = performance.now();
    this.clockT = this.t[this.frame] >= this.span[1] ? this.span[0] : this.t[this.frame];
  }

  pause() {
    this.playing = false;
    this.ui.play.textContent = "play";
    this.show(this.frame); // the cursors and clock to the frame the 3D view shows
  }

  step(k) {
    this.pause();
    this.show(Math.min(this.n - 1, Math.max(0, this.frame + k)));
  }

  seek(t) {
    let lo = 0, hi = this.n - 1;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (this.t[mid] < t) lo = mid + 1; else hi = mid; }
    if (lo > 0 && Math.abs(this.t[lo - 1] - t) < Math.abs(this.t[lo] - t)) lo--;
    this.show(lo);
    if (this.playing) { this.clock = performance.now(); this.clockT = this.t[lo]; }
  }

  show(i) {
    this.frame = i;
    this.dirty = true;
    if (this.has3d) this.pose3d(i);
    // While playing, the page around the 3D view (panel cursors, scrubber, clock) follows at 10 Hz:
    // where the browser composites in software, a frame that changes only the 3D view costs a
    // fraction of one that changes the whole page.  Paused, seeking or stepping: at once.
    const now = performance.now();
    if (this.playing && now - (this.domAt || 0) < 100) return;
    this.domAt = now;
    this.ui.scrub.value = String(i);
    this.ui.time.textContent = this.t[i].toFixed(2) + " s";
    this.drawPanels();
  }

  pose3d(i) {
    for (let b = 0; b < this.nb; b++) {
      const o = (i * this.nb + b) * 7;
      this.bodyGroups[b].position.set(this.poses[o], this.poses[o + 1], this.poses[o + 2]);
      this.bodyGroups[b].quaternion.copy(quat(this.poses, o + 3));
    }
    for (let l = 0; l < this.nl; l++) {
      const m = this.footMeshes[l];
      if (m) m.material.emissive.setHex(this.contact[i * this.nl + l] ? 0xcc2200 : 0x000000);
    }
    if (this.blob) {
      const o = i * this.nb * 7;
      this.blob.position.x = this.poses[o];
      this.blob.position.y = this.poses[o + 1];
      const q = quat(this.poses, o + 3);
      this.blob.rotation.z = new THREE.Euler().setFromQuaternion(q, "ZYX").z;
      this.blob.visible = !this.renderer.shadowMap.enabled;
    }
    this.bodyPen.geometry.setDrawRange(0, i + 1);
    for (const p of this.footPens) p.geometry.setDrawRange(0, i + 1);
    if (this.follow) {
      const o = i * this.nb * 7;
      const target = new THREE.Vector3(this.poses[o], this.poses[o + 1], 0.08);
      this.camera.position.add(target.clone().sub(this.controls.target));
      this.controls.target.copy(target);
    }
  }

  tick(now) {
    if (this.playing) {
      const t = this.clockT + ((now - this.clock) / 1000) * this.speed;
      if (t >= this.span[1]) { this.seek(this.span[1]); this.pause(); } else this.seek(t);
      this.clock = now;
      this.clockT = t;
    }
    if (this.has3d) {
      this.controls.update();
      if (this.playing || this.dirty) { // nothing changed while paused: no redraw
        this.renderer.render(this.scene, this.camera);
        this.dirty = false;
        this.frames++;
      }
    }
  }
}

function summaryTable(el, rows) {
  // values come from the run's files: text, never HTML
  const table = document.createElement("table");
  for (const [k, v] of rows) {
    const tr = document.createElement("tr"), th = document.createElement("th"), td = document.createElement("td");
    th.textContent = String(k);
    td.textContent = String(v);
    tr.append(th, td);
    table.append(tr);
  }
  el.replaceChildren(table);
}

function start() {
  const data = JSON.parse(document.getElementById("hexcpg-data").textContent);
  if (data.kind === "sweep") {
    window.hexcpgViewer = sweepPage(data, document.body);
    return;
  }
  const replay = new Replay(data, document.body);
  summaryTable(document.getElementById("summary"), data.summary);
  const loop = (now) => { replay.tick(now); requestAnimationFrame(loop); };
  requestAnimationFrame(loop);
  // the inspection hook the tests (and a curious user) read
  window.hexcpgViewer = {
    ready: true,
    loadMs: performance.now(),
    frameCount: replay.n,
    legs: replay.legs,
    obstacles: replay.obstacles,
    time: () => replay.t[replay.frame],
    seek: (t) => {
      replay.seek(t);
      if (replay.has3d) replay.renderer.render(replay.scene, replay.camera);
      return replay.t[replay.frame];
    },
    has3d: replay.has3d,
    bodyPose: () => { const o = replay.frame * replay.nb * 7; return Array.from(replay.poses.slice(o, o + 7)); },
    footfallCursor: () => Number(document.querySelector("canvas[data-kind=footfall]").dataset.cursor),
    penPoints: () => (replay.has3d ? replay.bodyPen.geometry.drawRange.count : 0),
    play: () => replay.play(),
    pause: () => replay.pause(),
    setSpeed: (s) => { replay.speed = s; },
    renderedFrames: () => replay.frames,
    frame: () => replay.frame,
    playing: () => replay.playing,
    cameraAboveGround: () => (replay.has3d ? replay.camera.position.z > 0 : true),
    orbit: (dPolar) => { // turn the camera down (or up) by dPolar radians, as a drag would
      if (!replay.has3d) return;
      replay.controls.rotateUp?.(-dPolar);
      replay.controls.update();
    },
    softwareRendering: !!replay.software,
    ground: () => ({ gridPlanes: replay.grid || 0, distanceMarks: replay.distanceMarks || [] }),
    groundContrast: () => { // the darkest and lightest luminance in the lower third of the 3D view, the ground alone
      if (!replay.has3d) return null;
      const hidden = [];
      replay.scene.traverse((o) => {
        if ((o.isMesh || o.isLine || o.isSprite) && !o.userData.ground && o.visible) { o.visible = false; hidden.push(o); }
      });
      replay.renderer.render(replay.scene, replay.camera);
      for (const o of hidden) o.visible = true;
      const gl = replay.renderer.getContext(), w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const px = new Uint8Array(w * Math.floor(h / 3) * 4);
      gl.readPixels(0, 0, w, Math.floor(h / 3), gl.RGBA, gl.UNSIGNED_BYTE, px);
      let lo = 255, hi = 0;
      for (let i = 0; i < px.length; i += 4) {
        const l = 0.3 * px[i] + 0.59 * px[i + 1] + 0.11 * px[i + 2];
        if (l < lo) lo = l;
        if (l > hi) hi = l;
      }
      return [lo, hi];
    },
    setShadows: (on) => {
      if (!replay.has3d) return;
      replay.renderer.shadowMap.enabled = on;
      if (replay.groundPlane) replay.groundPlane.visible = on; // drawn where it receives the shadows
      replay.scene.traverse((o) => { if (o.material) o.material.needsUpdate = true; });
      replay.dirty = true;
    },
  };
}

if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
else start();
