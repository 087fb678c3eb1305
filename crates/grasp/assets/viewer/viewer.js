// dexplan view: a small WebGL renderer (points, flat-shaded triangle meshes, line segments) with an
// orbit/pan/zoom camera, and the grasp list. The data (schema dexplan.view/1) is embedded in the page.
(function () {
  "use strict";
  var data = JSON.parse(document.getElementById("dexplan-data").textContent);
  var root = document.documentElement;
  var BACKGROUND = [0.957, 0.961, 0.969];

  // ---- 4x4 matrices (column-major, as WebGL expects) ----
  function perspective(fovy, aspect, near, far) {
    var f = 1 / Math.tan(fovy / 2), nf = 1 / (near - far);
    return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0]);
  }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function normalize(a) { var n = Math.hypot(a[0], a[1], a[2]) || 1; return [a[0] / n, a[1] / n, a[2] / n]; }
  function lookAt(eye, target, up) {
    var z = normalize(sub(eye, target)), x = normalize(cross(up, z)), y = cross(z, x);
    return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0,
      -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
  }
  // A row-major 3x4 pose [r00 r01 r02 t0 r10 ... t2] as a column-major 4x4.
  function poseMatrix(p) {
    return new Float32Array([p[0], p[4], p[8], 0, p[1], p[5], p[9], 0, p[2], p[6], p[10], 0, p[3], p[7], p[11], 1]);
  }
  var IDENTITY = new Float32Array([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);

  // ---- WebGL ----
  var canvas = document.getElementById("canvas");
  var gl = canvas.getContext("webgl", { antialias: true, preserveDrawingBuffer: true });
  if (!gl) {
    document.getElementById("help").textContent = "WebGL is not available in this browser: the 3-D view cannot be drawn.";
  }
  var VERTEX = [
    "attribute vec3 a_position;", "attribute vec3 a_normal;", "attribute vec3 a_color;",
    "uniform mat4 u_projection;", "uniform mat4 u_view;", "uniform mat4 u_model;", "uniform float u_size;",
    "varying vec3 v_normal;", "varying vec3 v_color;",
    "void main() {",
    "  gl_Position = u_projection * u_view * u_model * vec4(a_position, 1.0);",
    "  gl_PointSize = u_size;",
    "  v_normal = (u_view * u_model * vec4(a_normal, 0.0)).xyz;",
    "  v_color = a_color;",
    "}"].join("\n");
  var FRAGMENT = [
    "precision mediump float;",
    "uniform vec4 u_color;", "uniform int u_mode;", "uniform int u_per_vertex;",
    "varying vec3 v_normal;", "varying vec3 v_color;",
    "void main() {",
    "  vec3 base = u_per_vertex == 1 ? v_color : u_color.rgb;",
    "  if (u_mode == 1) {", // round points
    "    vec2 d = gl_PointCoord - vec2(0.5);",
    "    if (dot(d, d) > 0.25) discard;",
    "    gl_FragColor = vec4(base, u_color.a);",
    "  } else if (u_mode == 2) {", // lit triangles (headlight)
    "    float l = abs(normalize(v_normal).z);",
    "    gl_FragColor = vec4(base * (0.35 + 0.65 * l), u_color.a);",
    "  } else {",
    "    gl_FragColor = vec4(base, u_color.a);",
    "  }",
    "}"].join("\n");
  function compile(type, source) {
    var s = gl.createShader(type);
    gl.shaderSource(s, source);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error("shader: " + gl.getShaderInfoLog(s));
    return s;
  }
  var program, loc = {};
  if (gl) {
    program = gl.createProgram();
    gl.attachShader(program, compile(gl.VERTEX_SHADER, VERTEX));
    gl.attachShader(program, compile(gl.FRAGMENT_SHADER, FRAGMENT));
    gl.linkProgram(program);
    if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error("program: " + gl.getProgramInfoLog(program));
    gl.useProgram(program);
    ["a_position", "a_normal", "a_color"].forEach(function (n) { loc[n] = gl.getAttribLocation(program, n); });
    ["u_projection", "u_view", "u_model", "u_size", "u_color", "u_mode", "u_per_vertex"].forEach(function (n) {
      loc[n] = gl.getUniformLocation(program, n);
    });
  }
  function buffer(values) {
    var b = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, b);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array(values), gl.STATIC_DRAW);
    return b;
  }
  // A drawable: positions (flat xyz), optional normals and colours.
  function drawable(primitive, positions, normals, colors) {
    if (!gl || positions.length === 0) return null;
    return {
      primitive: primitive, count: positions.length / 3, position: buffer(positions),
      normal: normals ? buffer(normals) : null, color: colors ? buffer(colors) : null
    };
  }
  function attribute(name, b) {
    var l = loc[name];
    if (l < 0) return;
    if (b) {
      gl.bindBuffer(gl.ARRAY_BUFFER, b);
      gl.enableVertexAttribArray(l);
      gl.vertexAttribPointer(l, 3, gl.FLOAT, false, 0, 0);
    } else {
      gl.disableVertexAttribArray(l);
      gl.vertexAttrib3f(l, 0, 0, 1);
    }
  }
  function draw(d, model, color, mode, size) {
    if (!d) return;
    attribute("a_position", d.position);
    attribute("a_normal", d.normal);
    attribute("a_color", d.color);
    gl.uniformMatrix4fv(loc.u_model, false, model || IDENTITY);
    gl.uniform4fv(loc.u_color, color);
    gl.uniform1i(loc.u_mode, mode);
    gl.uniform1i(loc.u_per_vertex, d.color ? 1 : 0);
    gl.uniform1f(loc.u_size, size || 1);
    gl.drawArrays(d.primitive, 0, d.count);
  }

  // ---- scene content ----
  function bounds(values) {
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (var i = 0; i < values.length; i += 3) {
      for (var k = 0; k < 3; k++) {
        lo[k] = Math.min(lo[k], values[i + k]);
        hi[k] = Math.max(hi[k], values[i + k]);
      }
    }
    return { lo: lo, hi: hi, empty: values.length === 0 };
  }
  var box = bounds(data.cloud);
  if (box.empty) box = { lo: [-0.05, -0.05, -0.05], hi: [0.05, 0.05, 0.05] };
  var centre = [0, 1, 2].map(function (k) { return (box.lo[k] + box.hi[k]) / 2; });
  var radius = Math.max(0.5 * Math.hypot(box.hi[0] - box.lo[0], box.hi[1] - box.lo[1], box.hi[2] - box.lo[2]), 0.01);

  // Object points shaded by height (dark low, light high) for depth cues.
  var cloudColors = [];
  for (var i = 0; i < data.cloud.length; i += 3) {
    var t = (data.cloud[i + 2] - box.lo[2]) / Math.max(box.hi[2] - box.lo[2], 1e-9);
    cloudColors.push(0.18 + 0.2 * t, 0.38 + 0.22 * t, 0.66 + 0.2 * t);
  }
  var cloudDrawable = drawable(gl && gl.POINTS, data.cloud, null, cloudColors);
  var sceneDrawable = drawable(gl && gl.POINTS, data.scene, null, null);

  // Hand links: unindexed triangles with flat normals (one mesh per link, in the link frame).
  var linkDrawables = data.links.map(function (link) {
    var v = link.vertices, t = link.triangles, pos = [], nrm = [];
    for (var j = 0; j < t.length; j += 3) {
      var a = [v[3 * t[j]], v[3 * t[j] + 1], v[3 * t[j] + 2]];
      var b = [v[3 * t[j + 1]], v[3 * t[j + 1] + 1], v[3 * t[j + 1] + 2]];
      var c = [v[3 * t[j + 2]], v[3 * t[j + 2] + 1], v[3 * t[j + 2] + 2]];
      var n = normalize(cross(sub(b, a), sub(c, a)));
      pos.push.apply(pos, a.concat(b, c));
      nrm.push.apply(nrm, n.concat(n, n));
    }
    return drawable(gl && gl.TRIANGLES, pos, nrm, null);
  });
  var padDrawables = data.contact_surface.map(function (p) { return drawable(gl && gl.POINTS, p, null, null); });
  var LINK_COLOR = { palm: [0.36, 0.38, 0.42, 0.9], other: [0.36, 0.38, 0.42, 0.9] };
  function linkColor(region) { return LINK_COLOR[region] || [0.63, 0.65, 0.68, 0.9]; }

  // Per grasp: contacts and the approach arrow (a segment with two barbs).
  function arrowSegments(a) {
    var tail = a.slice(0, 3), tip = a.slice(3, 6), d = sub(tip, tail), len = Math.hypot(d[0], d[1], d[2]) || 1;
    var u = normalize(d), side = normalize(cross(u, Math.abs(u[2]) < 0.9 ? [0, 0, 1] : [1, 0, 0]));
    var out = tail.concat(tip);
    [-1, 1].forEach(function (s) {
      var barb = [0, 1, 2].map(function (k) { return tip[k] - 0.25 * len * u[k] + s * 0.1 * len * side[k]; });
      out.push.apply(out, tip.concat(barb));
    });
    return out;
  }
  var grasps = data.grasps.map(function (g) {
    return {
      g: g,
      models: g.poses.map(poseMatrix),
      contacts: drawable(gl && gl.POINTS, g.contacts, null, null),
      arrow: drawable(gl && gl.LINES, arrowSegments(g.approach), null, null)
    };
  });
  var allArrows = { valid: [], invalid: [] };
  data.grasps.forEach(function (g) {
    var into = g.valid ? allArrows.valid : allArrows.invalid;
    into.push.apply(into, g.approach);
  });
  var validArrows = drawable(gl && gl.LINES, allArrows.valid, null, null);
  var invalidArrows = drawable(gl && gl.LINES, allArrows.invalid, null, null);

  // ---- camera ----
  // Frame the object and the part of the hand near it (3 cm around it, as the PNG render does).
  var FOV = 0.8, framed = 1.3 * (radius + 0.03) / Math.tan(FOV / 2);
  var camera = { target: centre.slice(), distance: framed, yaw: -0.9, pitch: 0.45 };
  function frame() { camera.target = centre.slice(); camera.distance = framed; }
  function eye() {
    var c = Math.cos(camera.pitch);
    return [camera.target[0] + camera.distance * c * Math.cos(camera.yaw),
      camera.target[1] + camera.distance * c * Math.sin(camera.yaw),
      camera.target[2] + camera.distance * Math.sin(camera.pitch)];
  }

  var selected = 0;
  var showAll = false;
  function render() {
    if (!gl) return;
    var dpr = window.devicePixelRatio || 1;
    var w = Math.max(1, Math.floor(canvas.clientWidth * dpr)), h = Math.max(1, Math.floor(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    gl.viewport(0, 0, w, h);
    gl.clearColor(BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.disable(gl.BLEND);
    gl.depthMask(true);
    gl.uniformMatrix4fv(loc.u_projection, false,
      perspective(FOV, w / h, camera.distance / 200, camera.distance * 40 + 10 * radius));
    gl.uniformMatrix4fv(loc.u_view, false, lookAt(eye(), camera.target, [0, 0, 1]));
    var px = Math.max(1.5, Math.min(4, 3 * dpr));
    draw(sceneDrawable, null, [0.71, 0.71, 0.71, 1], 1, px * 0.8);
    draw(cloudDrawable, null, [0.27, 0.51, 0.78, 1], 1, px);
    if (showAll) {
      draw(invalidArrows, null, [0.75, 0.75, 0.78, 1], 0);
      draw(validArrows, null, [0.3, 0.65, 0.4, 1], 0);
    }
    var s = grasps[selected];
    if (s) {
      data.links.forEach(function (link, k) {
        draw(padDrawables[k], s.models[k], [0.94, 0.59, 0.16, 1], 1, px * 0.9);
      });
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      data.links.forEach(function (link, k) { draw(linkDrawables[k], s.models[k], linkColor(link.region), 2); });
      gl.disable(gl.BLEND);
      gl.disable(gl.DEPTH_TEST);
      draw(s.arrow, null, [0.08, 0.08, 0.08, 1], 0);
      draw(s.contacts, null, [0.82, 0.08, 0.08, 1], 1, px * 1.8);
    }
  }
  var pending = false;
  function redraw() {
    if (pending) return;
    pending = true;
    window.requestAnimationFrame(function () { pending = false; render(); });
  }

  // ---- interaction ----
  var drag = null;
  canvas.addEventListener("contextmenu", function (e) { e.preventDefault(); });
  canvas.addEventListener("mousedown", function (e) {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 || e.button === 1 };
    canvas.style.cursor = "grabbing";
  });
  window.addEventListener("mouseup", function () { drag = null; canvas.style.cursor = "grab"; });
  window.addEventListener("mousemove", function (e) {
    if (!drag) return;
    var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      var z = normalize(sub(eye(), camera.target)), x = normalize(cross([0, 0, 1], z)), y = cross(z, x);
      var k = camera.distance / Math.max(canvas.clientHeight, 1);
      for (var i = 0; i < 3; i++) camera.target[i] += k * (-dx * x[i] + dy * y[i]);
    } else {
      camera.yaw -= dx * 0.008;
      camera.pitch = Math.max(-1.55, Math.min(1.55, camera.pitch + dy * 0.008));
    }
    redraw();
  });
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    camera.distance *= Math.exp(e.deltaY * 0.0015);
    redraw();
  }, { passive: false });
  window.addEventListener("resize", redraw);

  // ---- grasp list and details ----
  function mm(x) { return (x * 1e3).toFixed(2) + " mm"; }
  function fmt(x) { return typeof x === "number" ? (Math.abs(x) >= 1e-3 && Math.abs(x) < 1e4 ? x.toFixed(4) : x.toExponential(3)) : String(x); }
  function el(tag, cls, text) {
    var e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  }
  var list = document.getElementById("grasps");
  var items = data.grasps.map(function (g, i) {
    var li = el("li", "grasp" + (g.valid ? "" : " invalid"));
    li.appendChild(el("span", null, "#" + (i + 1)));
    li.appendChild(el("span", g.valid ? "ok" : "bad", g.valid ? "\u2713" : "\u2717"));
    li.appendChild(el("span", null, "w " + (g.width * 1e3).toFixed(1) + " mm \u00b7 err " + (g.fitting_error * 1e3).toFixed(2) + " mm"));
    var right = el("span");
    if (g.lift) right.appendChild(el("span", "tag " + g.lift.outcome, g.lift.outcome));
    else if (g.quality) right.appendChild(el("span", "tag", "\u03b5 " + g.quality.epsilon.toExponential(1)));
    else if (!g.valid) right.appendChild(el("span", "tag", g.rejected && g.rejected.indexOf("penetrates") === 0 ? "collision" : "no contact"));
    li.appendChild(right);
    li.title = g.valid ? "valid grasp" : "rejected: " + g.rejected;
    li.addEventListener("click", function () { select(i); });
    list.appendChild(li);
    return li;
  });
  function details(g, i) {
    var box = document.getElementById("details");
    box.textContent = "";
    box.appendChild(el("h2", null, "grasp " + (i + 1) + " of " + data.grasps.length + (g.valid ? " (valid)" : " (rejected)")));
    var rows = [];
    if (!g.valid) rows.push(["rejected", g.rejected]);
    rows.push(["jaw width", mm(g.width)], ["fitting error", mm(g.fitting_error)],
      ["q", g.q.map(function (x) { return x.toFixed(4); }).join(", ")], ["ISF iterations", String(g.iterations)]);
    if (g.sample !== null && g.sample !== undefined) rows.push(["sample", String(g.sample)]);
    rows.push(["contact points", String(g.contacts.length / 3)]);
    if (g.quality) {
      var q = g.quality;
      rows.push(["epsilon (L1)", fmt(q.epsilon)], ["force closure", q.force_closure ? "yes" : "no"],
        ["Q_gsp", fmt(q.q_gsp)], ["wrench volume", fmt(q.volume)], ["isotropy", fmt(q.isotropy)]);
    }
    if (g.lift) {
      rows.push(["lift test", g.lift.outcome], ["slip", mm(g.lift.slip_distance)], ["object rise", mm(g.lift.object_rise)],
        ["peak contact force", g.lift.peak_contact_force.toFixed(1) + " N"]);
    }
    var table = el("table");
    rows.forEach(function (r) {
      var tr = el("tr");
      tr.appendChild(el("td", null, r[0]));
      tr.appendChild(el("td", null, r[1]));
      table.appendChild(tr);
    });
    box.appendChild(table);
  }
  function select(i) {
    if (i < 0 || i >= items.length) return;
    if (items[selected]) items[selected].classList.remove("selected");
    selected = i;
    items[i].classList.add("selected");
    items[i].scrollIntoView({ block: "nearest" });
    details(data.grasps[i], i);
    root.setAttribute("data-selected", String(i));
    redraw();
  }
  function step(direction) {
    for (var i = selected + direction; i >= 0 && i < items.length; i += direction) {
      if (!items[i].classList.contains("hidden")) { select(i); return; }
    }
  }
  document.getElementById("prev").addEventListener("click", function () { step(-1); });
  document.getElementById("next").addEventListener("click", function () { step(1); });
  document.getElementById("valid-only").addEventListener("change", function (e) {
    var only = e.target.checked;
    items.forEach(function (li, i) { li.classList.toggle("hidden", only && !data.grasps[i].valid); });
    if (only && !data.grasps[selected].valid) step(1);
  });
  document.getElementById("all-approaches").addEventListener("change", function (e) { showAll = e.target.checked; redraw(); });
  window.addEventListener("keydown", function (e) {
    if (e.key === "j" || e.key === "ArrowDown") { step(1); e.preventDefault(); }
    else if (e.key === "k" || e.key === "ArrowUp") { step(-1); e.preventDefault(); }
    else if (e.key === "f") { frame(); redraw(); }
  });

  // ---- header ----
  var valid = data.grasps.filter(function (g) { return g.valid; }).length;
  document.getElementById("title").textContent = data.title;
  document.title = "dexplan view: " + data.title;
  var lifted = data.grasps.filter(function (g) { return g.lift; });
  var held = lifted.filter(function (g) { return g.lift.outcome === "held"; }).length;
  document.getElementById("subtitle").textContent = data.hand + " \u00b7 " + data.grasps.length + " grasps, " + valid +
    " valid" + (lifted.length ? " \u00b7 lift tests: " + held + "/" + lifted.length + " held" : "") +
    " \u00b7 " + data.cloud_points + " cloud points";
  var notes = document.getElementById("notes");
  notes.textContent = data.notes.length ? data.notes.join("; ") : "";
  if (data.grasps.length === 0) document.getElementById("details").textContent = "The file holds no grasps.";

  // ---- first frame and self-check (read back: how many pixels differ from the background) ----
  if (data.grasps.length) select(0);
  render();
  if (gl) {
    var w = canvas.width, h = canvas.height, pixels = new Uint8Array(w * h * 4), drawn = 0;
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    var bg = BACKGROUND.map(function (c) { return Math.round(c * 255); });
    for (var p = 0; p < pixels.length; p += 4) {
      if (Math.abs(pixels[p] - bg[0]) + Math.abs(pixels[p + 1] - bg[1]) + Math.abs(pixels[p + 2] - bg[2]) > 12) drawn++;
    }
    root.setAttribute("data-drawn-pixels", String(drawn));
    root.setAttribute("data-canvas-pixels", String(w * h));
  }
  root.setAttribute("data-grasps", String(items.length));
  root.setAttribute("data-status", gl ? "ready" : "no-webgl");
})();
