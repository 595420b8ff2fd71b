// swarmfield replay: a self-contained Canvas 2D viewer for one SceneView.
//
// Data flow: the scene JSON (#scene-data) and the drone colours (#scene-colors) are read once;
// paths are thinned once to at most MAX_PATH_VERTICES vertices for drawing (the stored samples
// stay exact and drive the drone positions); the minimum separation is precomputed on a time
// grid with a running minimum. Drawing is painter's algorithm: obstacles and drone balls are
// sorted far to near, and path segments are bucketed into the gaps between obstacles by depth.
// A frame is drawn only when something changed (time, camera, toggles, size).
(function () {
  'use strict';

  var MAX_PATH_VERTICES = 1000;
  var INTERACTIVE_VERTEX_BUDGET = 12000; // all paths together, while dragging or zooming
  var TRAIL_VERTICES = 80;
  var SEP_BUDGET = 2e7; // pair-distance evaluations allowed for the separation precompute
  var BACKGROUND = [15, 20, 28];
  var OBSTACLE_RGB = [139, 150, 168];
  var CYLINDER_SIDES = 32;
  var DEG = Math.PI / 180;

  function readJson(id) {
    var el = document.getElementById(id);
    return el ? JSON.parse(el.textContent) : null;
  }

  var scene = readJson('scene-data') || {};
  var palette = readJson('scene-colors') || [];
  var dt = scene.sample_dt_s > 0 ? scene.sample_dt_s : 1;
  var safety = Math.abs(scene.safety_radius) || 0;
  var goalTol = scene.goal_tolerance > 0 ? scene.goal_tolerance : 0.1;
  var obstacles = scene.obstacles || [];

  // ---------------------------------------------------------------- small vector helpers
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function norm(a) { var n = Math.sqrt(dot(a, a)); return n > 0 ? [a[0] / n, a[1] / n, a[2] / n] : a; }
  function cross(a, b) {
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  }
  function clamp(v, lo, hi) { return v < lo ? lo : v > hi ? hi : v; }
  function hexToRgb(hex) {
    var m = /^#?([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(hex || '');
    return m ? [parseInt(m[1], 16), parseInt(m[2], 16), parseInt(m[3], 16)] : [200, 200, 200];
  }
  function shade(rgb, k) {
    // k < 1 darkens towards black, k > 1 mixes towards white (k = 2 is white).
    return rgb.map(function (v) {
      return Math.round(clamp(k <= 1 ? v * k : v + (255 - v) * (k - 1), 0, 255));
    });
  }
  function css(rgb, alpha) {
    return alpha === undefined ? 'rgb(' + rgb.join(',') + ')' : 'rgba(' + rgb.join(',') + ',' + alpha + ')';
  }

  // ---------------------------------------------------------------- model preparation
  function thin(points, max) {
    var n = points.length;
    if (n <= max) return points.slice();
    var out = [];
    for (var k = 0; k < max; k++) out.push(points[Math.floor(k * (n - 1) / (max - 1))]);
    return out;
  }

  // Samples are kept flat (x, y, z, x, y, z, ...) in one Float64Array per drone: a million
  // small arrays would make every garbage collection walk them.
  function flatten(points) {
    var out = new Float64Array(3 * points.length);
    for (var k = 0; k < points.length; k++) {
      out[3 * k] = points[k][0]; out[3 * k + 1] = points[k][1]; out[3 * k + 2] = points[k][2];
    }
    return out;
  }

  var drones = (scene.drones || []).map(function (d, i) {
    var rgb = hexToRgb(palette[i]);
    var samples = d.samples || [];
    return {
      id: String(d.id),
      rgb: rgb,
      start: d.start,
      goal: d.goal,
      samples: flatten(samples),
      count: samples.length,
      flown: thin(samples, MAX_PATH_VERTICES),
      shortened: thin(d.shortened || [], MAX_PATH_VERTICES),
      guide: thin(d.guide || [], MAX_PATH_VERTICES),
      escapes: thin(d.escapes || [], 300),
      reached: !!d.reached,
    };
  });

  scene.drones = null; // the nested arrays are no longer needed
  // Coarser copies of the paths for redraws while the camera moves.
  var coarseMax = Math.max(50, Math.min(MAX_PATH_VERTICES, Math.floor(INTERACTIVE_VERTEX_BUDGET / Math.max(1, 2 * drones.length))));
  drones.forEach(function (d) {
    d.flownCoarse = thin(d.flown, coarseMax);
    d.shortenedCoarse = thin(d.shortened, coarseMax);
    d.guideCoarse = thin(d.guide, coarseMax);
  });
  var hasGuides = drones.some(function (d) { return d.guide.length > 1; });
  var interacting = false, settleTimer = null;
  var maxSamples = drones.reduce(function (m, d) { return Math.max(m, d.count); }, 0);
  var duration = maxSamples > 1 ? (maxSamples - 1) * dt : 0;

  function sampleAt(d, k) {
    var s = d.samples;
    return [s[3 * k], s[3 * k + 1], s[3 * k + 2]];
  }

  function positionAt(d, t) {
    var n = d.count, s = d.samples;
    if (n === 0) return d.start;
    var u = Math.max(0, t / dt);
    var k = Math.floor(u);
    if (k >= n - 1) return sampleAt(d, n - 1);
    var f = u - k, a = 3 * k, b = 3 * k + 3;
    return [s[a] + (s[b] - s[a]) * f, s[a + 1] + (s[b + 1] - s[a + 1]) * f, s[a + 2] + (s[b + 2] - s[a + 2]) * f];
  }

  function obstacleAabb(o) {
    if (o.shape === 'sphere') {
      var r = Math.abs(o.radius);
      return [sub(o.center, [r, r, r]), [o.center[0] + r, o.center[1] + r, o.center[2] + r]];
    }
    if (o.shape === 'box') {
      var h = o.size.map(function (v) { return Math.abs(v) / 2; });
      return [sub(o.center, h), [o.center[0] + h[0], o.center[1] + h[1], o.center[2] + h[2]]];
    }
    var rc = Math.abs(o.radius), top = o.base[2] + o.height;
    return [[o.base[0] - rc, o.base[1] - rc, Math.min(o.base[2], top)],
            [o.base[0] + rc, o.base[1] + rc, Math.max(o.base[2], top)]];
  }
  function centroid(o) {
    var b = obstacleAabb(o);
    return [(b[0][0] + b[1][0]) / 2, (b[0][1] + b[1][1]) / 2, (b[0][2] + b[1][2]) / 2];
  }

  var bounds = (function () {
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    function add(p, r) {
      for (var i = 0; i < 3; i++) {
        if (!isFinite(p[i])) return;
      }
      for (var j = 0; j < 3; j++) {
        lo[j] = Math.min(lo[j], p[j] - r);
        hi[j] = Math.max(hi[j], p[j] + r);
      }
    }
    obstacles.forEach(function (o) { var b = obstacleAabb(o); add(b[0], 0); add(b[1], 0); });
    drones.forEach(function (d) {
      add(d.start, safety); add(d.goal, safety);
      for (var k = 0; k < d.count; k++) add(sampleAt(d, k), safety);
      d.shortened.forEach(function (p) { add(p, safety); });
      d.guide.forEach(function (p) { add(p, safety); });
    });
    if (!(lo[0] <= hi[0])) { lo = [-1, -1, -1]; hi = [1, 1, 1]; }
    var largest = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    for (var i = 0; i < 3; i++) {
      if (hi[i] - lo[i] < 1e-9) {
        var pad = largest > 1e-9 ? 0.1 * largest : 1;
        lo[i] -= pad; hi[i] += pad;
      }
    }
    return { lo: lo, hi: hi };
  })();
  var center = [0, 1, 2].map(function (i) { return (bounds.lo[i] + bounds.hi[i]) / 2; });
  var radius = Math.max(1e-6, Math.sqrt(dot(sub(bounds.hi, bounds.lo), sub(bounds.hi, bounds.lo))) / 2);

  // Minimum separation between drone centres on a time grid, with a running minimum.
  var separation = (function () {
    var n = drones.length;
    if (n < 2 || maxSamples === 0) return null;
    var pairs = n * (n - 1) / 2;
    var steps = Math.max(1, Math.min(maxSamples, Math.floor(SEP_BUDGET / pairs), 5000));
    var times = new Float64Array(steps), running = new Float64Array(steps);
    var pos = new Float64Array(3 * n), best = Infinity;
    for (var j = 0; j < steps; j++) {
      var t = steps === maxSamples ? j * dt : (steps > 1 ? j * duration / (steps - 1) : 0);
      times[j] = t;
      for (var a = 0; a < n; a++) {
        var p = positionAt(drones[a], t);
        pos[3 * a] = p[0]; pos[3 * a + 1] = p[1]; pos[3 * a + 2] = p[2];
      }
      var m = Infinity;
      for (var i = 0; i < n; i++) {
        var x = pos[3 * i], y = pos[3 * i + 1], z = pos[3 * i + 2];
        for (var k = i + 1; k < n; k++) {
          var dx = pos[3 * k] - x, dy = pos[3 * k + 1] - y, dz = pos[3 * k + 2] - z;
          var d2 = dx * dx + dy * dy + dz * dz;
          if (d2 < m) m = d2;
        }
      }
      best = Math.min(best, Math.sqrt(m));
      running[j] = best;
    }
    return { times: times, running: running };
  })();

  function minSeparationUpTo(t) {
    if (!separation) return null;
    var times = separation.times, lo = 0, hi = times.length - 1;
    if (t < times[0]) return separation.running[0];
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (times[mid] <= t + 1e-12) lo = mid; else hi = mid - 1;
    }
    return separation.running[lo];
  }

  // ---------------------------------------------------------------- camera
  var DEFAULT_VIEW = { yaw: -58, pitch: 28, dist: 3.2 * radius, target: center.slice() };
  var view = copyView(DEFAULT_VIEW);
  function copyView(v) { return { yaw: v.yaw, pitch: v.pitch, dist: v.dist, target: v.target.slice() }; }

  var cam = null; // derived basis, rebuilt when the view or the canvas size changes
  var canvas = document.getElementById('view');
  var ctx = canvas.getContext('2d');
  var staticCanvas = document.createElement('canvas');
  var cssW = 1, cssH = 1, dpr = 1;

  function basis(v) {
    var phi = v.yaw * DEG, theta = clamp(v.pitch, -89, 89) * DEG;
    var dir = [Math.cos(theta) * Math.cos(phi), Math.cos(theta) * Math.sin(phi), Math.sin(theta)];
    var eye = [0, 1, 2].map(function (i) { return v.target[i] + v.dist * dir[i]; });
    var fwd = [-dir[0], -dir[1], -dir[2]];
    var right = norm([fwd[1], -fwd[0], 0]);
    return { eye: eye, fwd: fwd, right: right, up: cross(right, fwd) };
  }

  // Focal length (px) at which the scene box fills about 90% of the canvas in the default view.
  // It depends only on the canvas size, so orbiting and zooming never change it.
  function fitFocal() {
    var b = basis(DEFAULT_VIEW), mx = 1e-9, my = 1e-9;
    for (var k = 0; k < 8; k++) {
      var p = [k & 1 ? bounds.hi[0] : bounds.lo[0], k & 2 ? bounds.hi[1] : bounds.lo[1],
               k & 4 ? bounds.hi[2] : bounds.lo[2]];
      var d = sub(p, b.eye), z = dot(d, b.fwd);
      if (z <= 0) continue;
      mx = Math.max(mx, Math.abs(dot(d, b.right) / z));
      my = Math.max(my, Math.abs(dot(d, b.up) / z));
    }
    return Math.min(0.45 * cssW / mx, 0.45 * cssH / my);
  }

  function buildCamera() {
    var b = basis(view);
    var light = norm([0, 1, 2].map(function (i) { return -0.45 * b.right[i] + 0.6 * b.up[i] - 0.65 * b.fwd[i]; }));
    cam = { eye: b.eye, right: b.right, up: b.up, fwd: b.fwd, focal: focal, near: 1e-4 * radius, light: light,
            cx: cssW / 2, cy: cssH / 2 };
    geometryCache = null;
  }
  var focal = 1;

  // [x, y, depth] in CSS pixels, or null behind the camera.
  function project(p) {
    var dx = p[0] - cam.eye[0], dy = p[1] - cam.eye[1], dz = p[2] - cam.eye[2];
    var z = dx * cam.fwd[0] + dy * cam.fwd[1] + dz * cam.fwd[2];
    if (z <= cam.near) return null;
    var x = dx * cam.right[0] + dy * cam.right[1] + dz * cam.right[2];
    var y = dx * cam.up[0] + dy * cam.up[1] + dz * cam.up[2];
    return [cam.cx + cam.focal * x / z, cam.cy - cam.focal * y / z, z];
  }
  function radiusPx(r, depth) { return cam.focal * r / Math.max(depth, cam.near); }

  // ---------------------------------------------------------------- state and controls
  var state = { t: 0, playing: false, speed: 1, flown: true, shortened: true, guides: true, obstacles: true };
  var el = function (id) { return document.getElementById(id); };
  var ui = {
    play: el('play'), slider: el('slider'), speed: el('speed'), time: el('time-readout'),
    goal: el('goal-readout'), sep: el('sep-readout'), flown: el('toggle-flown'),
    shortened: el('toggle-shortened'), guides: el('toggle-guides'), obstacles: el('toggle-obstacles'),
    reset: el('reset-view'),
    legend: el('legend'), duration: el('duration'), meta: el('meta'), stage: el('stage'),
  };

  function fmt(v, digits) { return (Math.round(v * Math.pow(10, digits)) / Math.pow(10, digits)).toFixed(digits); }

  function updateReadouts() {
    ui.time.textContent = 't = ' + fmt(state.t, 2) + ' s';
    var atGoal = 0;
    drones.forEach(function (d, i) {
      var p = positionAt(d, state.t), g = sub(p, d.goal);
      var here = Math.sqrt(dot(g, g)) <= goalTol;
      if (here) atGoal++;
      var li = legendItems[i];
      if (li && li.classList.contains('here') !== here) li.classList.toggle('here', here);
    });
    ui.goal.textContent = 'at goal: ' + atGoal + '/' + drones.length;
    var sep = minSeparationUpTo(state.t);
    if (sep === null) {
      ui.sep.textContent = 'min sep: n/a';
      ui.sep.classList.remove('warn');
    } else {
      ui.sep.textContent = 'min sep: ' + fmt(sep, 2) + ' m';
      var warn = sep < 2 * safety;
      ui.sep.classList.toggle('warn', warn);
      ui.sep.title = 'closest approach of drone centres so far; turns red below 2 \u00d7 safety radius = ' +
        fmt(2 * safety, 2) + ' m';
    }
    ui.slider.value = String(state.t);
  }

  function setTime(t) {
    var v = Number(t);
    state.t = clamp(isFinite(v) ? v : 0, 0, duration);
    updateReadouts();
  }

  function setPlaying(on) {
    state.playing = on && duration > 0;
    ui.play.innerHTML = state.playing ? '&#10074;&#10074; Pause' : '&#9654; Play';
    ui.play.setAttribute('aria-label', state.playing ? 'Pause' : 'Play');
    if (state.playing) {
      if (state.t >= duration) setTime(0);
      lastFrame = null;
      schedule();
    }
  }

  var legendItems = drones.map(function (d) {
    var li = document.createElement('li');
    var sw = document.createElement('span');
    sw.className = 'swatch';
    sw.style.background = css(d.rgb);
    var id = document.createElement('span');
    id.className = 'id';
    id.textContent = d.id;
    var st = document.createElement('span');
    st.className = 'status ' + (d.reached ? 'ok' : 'fail');
    st.textContent = d.reached ? 'reached' : 'not reached';
    li.appendChild(sw); li.appendChild(id); li.appendChild(st);
    ui.legend.appendChild(li);
    return li;
  });

  // ---------------------------------------------------------------- drawing
  var geometryCache = null; // projected paths bucketed by obstacle depth; rebuilt on camera change
  var dirty = true, scheduled = false, lastFrame = null;

  function niceStep(span, target) {
    var raw = span / target, mag = Math.pow(10, Math.floor(Math.log10(raw))), r = raw / mag;
    return (r <= 1 ? 1 : r <= 2 ? 2 : r <= 5 ? 5 : 10) * mag;
  }
  var gridStep = niceStep(Math.max(bounds.hi[0] - bounds.lo[0], bounds.hi[1] - bounds.lo[1]), 10);

  function sortedObstacles() {
    if (!state.obstacles) return [];
    return obstacles.map(function (o) {
      var q = project(centroid(o));
      return { o: o, depth: q ? q[2] : Infinity, box: screenBox(o) };
    }).filter(function (e) { return e.depth !== Infinity; })
      .sort(function (a, b) { return b.depth - a.depth; });
  }

  // Screen bounding box [x0, y0, x1, y1] of an obstacle (everything if a corner is behind).
  function screenBox(o) {
    var b = obstacleAabb(o), box = [Infinity, Infinity, -Infinity, -Infinity];
    for (var k = 0; k < 8; k++) {
      var q = project([k & 1 ? b[1][0] : b[0][0], k & 2 ? b[1][1] : b[0][1], k & 4 ? b[1][2] : b[0][2]]);
      if (!q) return [-Infinity, -Infinity, Infinity, Infinity];
      box[0] = Math.min(box[0], q[0]); box[1] = Math.min(box[1], q[1]);
      box[2] = Math.max(box[2], q[0]); box[3] = Math.max(box[3], q[1]);
    }
    return box;
  }

  // Index of the first obstacle nearer than `depth` (obstacles sorted far to near).
  function layerOf(sorted, depth) {
    var lo = 0, hi = sorted.length;
    while (lo < hi) {
      var mid = (lo + hi) >> 1;
      if (sorted[mid].depth > depth) lo = mid + 1; else hi = mid;
    }
    return lo;
  }

  function buildGeometry() {
    var sorted = sortedObstacles();
    var layers = [];
    for (var k = 0; k <= sorted.length; k++) layers.push([]);
    function addPath(points, style) {
      var run = null, runLayer = -1, prev = null;
      for (var i = 0; i < points.length; i++) {
        var q = project(points[i]);
        if (q && prev) {
          var layer = layerOf(sorted, (q[2] + prev[2]) / 2);
          if (!run || layer !== runLayer) {
            run = { style: style, pts: [prev[0], prev[1]] };
            layers[layer].push(run);
            runLayer = layer;
          }
          run.pts.push(q[0], q[1]);
        } else {
          run = null;
        }
        prev = q;
      }
    }
    function addMarker(p, kind, rgb) {
      var q = project(p);
      if (q) layers[layerOf(sorted, q[2])].push({ marker: kind, rgb: rgb, x: q[0], y: q[1] });
    }
    drones.forEach(function (d) {
      if (state.flown) addPath(interacting ? d.flownCoarse : d.flown, { rgb: d.rgb, width: 1.5, alpha: 0.6 });
    });
    drones.forEach(function (d) {
      var path = interacting ? d.guideCoarse : d.guide;
      if (state.guides && path.length > 1) addPath(path, { rgb: shade(d.rgb, 0.7), width: 1.6, alpha: 0.9, dash: [7, 5] });
    });
    drones.forEach(function (d) {
      var path = interacting ? d.shortenedCoarse : d.shortened;
      if (state.shortened && path.length > 1) addPath(path, { rgb: d.rgb, width: 2.6, alpha: 0.95 });
    });
    drones.forEach(function (d) {
      addMarker(d.start, 'start', d.rgb);
      addMarker(d.goal, 'goal', d.rgb);
      if (state.flown) d.escapes.forEach(function (e) { addMarker(e, 'escape', [255, 92, 92]); });
    });
    geometryCache = { sorted: sorted, layers: layers };
  }

  function drawRun(item) {
    if (item.marker) { drawMarker(item); return; }
    var p = item.pts;
    ctx.strokeStyle = css(item.style.rgb, item.style.alpha);
    ctx.lineWidth = item.style.width;
    // Round joins only where they show (bold lines); they cost raster time on long thin paths.
    ctx.lineJoin = item.style.width > 2 ? 'round' : 'bevel';
    ctx.lineCap = item.style.width > 2 ? 'round' : 'butt';
    ctx.setLineDash(item.style.dash || []);
    ctx.beginPath();
    ctx.moveTo(p[0], p[1]);
    for (var i = 2; i < p.length; i += 2) ctx.lineTo(p[i], p[i + 1]);
    ctx.stroke();
    ctx.setLineDash([]);
  }

  function drawMarker(m) {
    ctx.lineWidth = 2;
    if (m.marker === 'start') {
      ctx.fillStyle = css(BACKGROUND);
      ctx.strokeStyle = css(m.rgb);
      ctx.beginPath(); ctx.arc(m.x, m.y, 4.5, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    } else if (m.marker === 'goal') {
      ctx.strokeStyle = css(m.rgb);
      ctx.lineWidth = 2.5;
      ctx.beginPath();
      ctx.moveTo(m.x - 5, m.y - 5); ctx.lineTo(m.x + 5, m.y + 5);
      ctx.moveTo(m.x - 5, m.y + 5); ctx.lineTo(m.x + 5, m.y - 5);
      ctx.stroke();
    } else {
      ctx.fillStyle = css(m.rgb);
      ctx.strokeStyle = 'rgba(0,0,0,0.6)';
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.moveTo(m.x, m.y - 6); ctx.lineTo(m.x + 5.2, m.y + 3); ctx.lineTo(m.x - 5.2, m.y + 3);
      ctx.closePath(); ctx.fill(); ctx.stroke();
    }
  }

  function shadedBall(x, y, r, rgb) {
    var g = ctx.createRadialGradient(x - 0.38 * r, y - 0.38 * r, 0.05 * r, x, y, r);
    g.addColorStop(0, css(shade(rgb, 1.75)));
    g.addColorStop(0.45, css(rgb));
    g.addColorStop(1, css(shade(rgb, 0.42)));
    ctx.fillStyle = g;
    ctx.beginPath();
    ctx.arc(x, y, r, 0, 2 * Math.PI);
    ctx.fill();
  }

  function fillFace(points3, normal, rgb, seamless) {
    var pts = [];
    for (var i = 0; i < points3.length; i++) {
      var q = project(points3[i]);
      if (!q) return;
      pts.push(q);
    }
    var k = 0.62 + 0.5 * Math.max(0, dot(normal, cam.light));
    var fill = css(shade(rgb, k));
    ctx.fillStyle = fill;
    // Seamless faces (cylinder sides) are outlined in their own colour to hide the seams.
    ctx.strokeStyle = seamless ? fill : css(shade(rgb, 0.5));
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(pts[0][0], pts[0][1]);
    for (var j = 1; j < pts.length; j++) ctx.lineTo(pts[j][0], pts[j][1]);
    ctx.closePath();
    ctx.fill();
    ctx.stroke();
  }

  function facesCamera(normal, p) { return dot(normal, sub(cam.eye, p)) > 0; }

  function drawObstacle(o) {
    if (o.shape === 'sphere') {
      var q = project(o.center);
      if (q) shadedBall(q[0], q[1], Math.max(1, radiusPx(Math.abs(o.radius), q[2])), OBSTACLE_RGB);
      return;
    }
    if (o.shape === 'box') {
      var b = obstacleAabb(o), lo = b[0], hi = b[1];
      var c = function (k) { return [k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]]; };
      [[[-1, 0, 0], [0, 2, 6, 4]], [[1, 0, 0], [1, 3, 7, 5]], [[0, -1, 0], [0, 1, 5, 4]],
       [[0, 1, 0], [2, 3, 7, 6]], [[0, 0, -1], [0, 1, 3, 2]], [[0, 0, 1], [4, 5, 7, 6]]].forEach(function (f) {
        var pts = f[1].map(c);
        var mid = [0, 1, 2].map(function (i) { return (pts[0][i] + pts[2][i]) / 2; });
        if (facesCamera(f[0], mid)) fillFace(pts, f[0], OBSTACLE_RGB);
      });
      return;
    }
    var r = Math.abs(o.radius), z0 = Math.min(o.base[2], o.base[2] + o.height);
    var z1 = Math.max(o.base[2], o.base[2] + o.height);
    var rim = function (i, z) {
      var a = i * 2 * Math.PI / CYLINDER_SIDES;
      return [o.base[0] + r * Math.cos(a), o.base[1] + r * Math.sin(a), z];
    };
    for (var i = 0; i < CYLINDER_SIDES; i++) {
      var mid = (i + 0.5) * 2 * Math.PI / CYLINDER_SIDES;
      var n = [Math.cos(mid), Math.sin(mid), 0];
      var fc = [o.base[0] + r * n[0], o.base[1] + r * n[1], (z0 + z1) / 2];
      if (facesCamera(n, fc)) fillFace([rim(i, z0), rim(i + 1, z0), rim(i + 1, z1), rim(i, z1)], n, OBSTACLE_RGB, true);
    }
    var capZ = cam.eye[2] > z1 ? z1 : cam.eye[2] < z0 ? z0 : null;
    if (capZ !== null) {
      var ring = [];
      for (var k = 0; k < CYLINDER_SIDES; k++) ring.push(rim(k, capZ));
      fillFace(ring, [0, 0, capZ === z1 ? 1 : -1], OBSTACLE_RGB);
    }
  }

  function drawGrid() {
    var z = bounds.lo[2], lo = bounds.lo, hi = bounds.hi;
    function seg(a, b) {
      var p = project(a), q = project(b);
      if (!p || !q) return;
      ctx.moveTo(p[0], p[1]);
      ctx.lineTo(q[0], q[1]);
    }
    var corners = [[lo[0], lo[1], z], [hi[0], lo[1], z], [hi[0], hi[1], z], [lo[0], hi[1], z]];
    var pc = corners.map(project);
    if (pc.every(Boolean)) {
      ctx.fillStyle = 'rgba(255,255,255,0.025)';
      ctx.beginPath();
      ctx.moveTo(pc[0][0], pc[0][1]);
      for (var i = 1; i < 4; i++) ctx.lineTo(pc[i][0], pc[i][1]);
      ctx.closePath();
      ctx.fill();
    }
    ctx.strokeStyle = 'rgba(255,255,255,0.07)';
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (var x = Math.ceil(lo[0] / gridStep) * gridStep; x <= hi[0] + 1e-9; x += gridStep) seg([x, lo[1], z], [x, hi[1], z]);
    for (var y = Math.ceil(lo[1] / gridStep) * gridStep; y <= hi[1] + 1e-9; y += gridStep) seg([lo[0], y, z], [hi[0], y, z]);
    ctx.stroke();
    ctx.strokeStyle = 'rgba(255,255,255,0.2)';
    ctx.beginPath();
    for (var e = 0; e < 4; e++) seg(corners[e], corners[(e + 1) % 4]);
    ctx.stroke();
    drawGridLabels(z);
  }

  // Metre labels along the two floor edges nearest to the camera, pushed away from the floor.
  function drawGridLabels(z) {
    var lo = bounds.lo, hi = bounds.hi;
    var fc = project([center[0], center[1], z]);
    if (!fc) return;
    var yEdge = cam.eye[1] > center[1] ? hi[1] : lo[1];
    var xEdge = cam.eye[0] > center[0] ? hi[0] : lo[0];
    ctx.font = '11px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillStyle = 'rgba(200,210,225,0.55)';
    function label(p, text) {
      var q = project(p);
      if (!q) return;
      var dx = q[0] - fc[0], dy = q[1] - fc[1], n = Math.sqrt(dx * dx + dy * dy) || 1;
      ctx.fillText(text, q[0] + 14 * dx / n, q[1] + 14 * dy / n);
    }
    var step = gridStep * (Math.ceil((hi[0] - lo[0]) / gridStep) > 10 ? 2 : 1);
    for (var x = Math.ceil(lo[0] / step) * step; x <= hi[0] + 1e-9; x += step) label([x, yEdge, z], fmtGrid(x));
    step = gridStep * (Math.ceil((hi[1] - lo[1]) / gridStep) > 10 ? 2 : 1);
    for (var y = Math.ceil(lo[1] / step) * step; y <= hi[1] + 1e-9; y += step) label([xEdge, y, z], fmtGrid(y));
    label([(lo[0] + hi[0]) / 2, yEdge - (yEdge === lo[1] ? 1 : -1) * 0.12 * (hi[1] - lo[1]), z], 'x [m]');
    label([xEdge + (xEdge === lo[0] ? -1 : 1) * 0.08 * (hi[0] - lo[0]), (lo[1] + hi[1]) / 2, z], 'y [m]');
  }
  function fmtGrid(v) { return String(+v.toPrecision(6)); }

  function drawTriad() {
    var o = [46, cssH - 46], len = 26;
    var axes = [[[1, 0, 0], '#ef6f6c', 'x'], [[0, 1, 0], '#6fcf7c', 'y'], [[0, 0, 1], '#6aa8ff', 'z']];
    ctx.font = '12px system-ui, sans-serif';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    axes.forEach(function (a) {
      var sx = dot(a[0], cam.right), sy = -dot(a[0], cam.up);
      ctx.strokeStyle = a[1];
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.moveTo(o[0], o[1]);
      ctx.lineTo(o[0] + sx * len, o[1] + sy * len);
      ctx.stroke();
      ctx.fillStyle = a[1];
      ctx.fillText(a[2], o[0] + sx * (len + 9), o[1] + sy * (len + 9));
    });
  }

  function drawTrail(d) {
    var t0 = Math.max(0, state.t - Math.max(2, duration * 0.06));
    var k0 = Math.floor(t0 / dt), k1 = Math.min(d.count - 1, Math.floor(state.t / dt));
    if (k1 <= k0) return;
    var stride = Math.max(1, Math.ceil((k1 - k0) / TRAIL_VERTICES));
    ctx.strokeStyle = css(shade(d.rgb, 1.25), 0.9);
    ctx.lineWidth = 2.5;
    ctx.beginPath();
    var started = false;
    for (var k = k0; k <= k1 + stride; k += stride) {
      var q = project(k >= k1 ? positionAt(d, state.t) : sampleAt(d, k));
      if (!q) { started = false; continue; }
      if (started) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]);
      started = true;
      if (k >= k1) break;
    }
    ctx.stroke();
  }

  // The static picture (grid, paths, markers, obstacles in depth order) depends only on the
  // camera, the toggles and the canvas size, so it is rendered once into an offscreen canvas;
  // a frame is that image plus the drones. Rasterising 100 x 1000-vertex paths takes far longer
  // than a frame, so this is what keeps playback smooth.
  function renderStatic() {
    if (staticCanvas.width !== canvas.width || staticCanvas.height !== canvas.height) {
      staticCanvas.width = canvas.width;
      staticCanvas.height = canvas.height;
    }
    var main = ctx;
    ctx = staticCanvas.getContext('2d');
    resetContext();
    ctx.fillStyle = css(BACKGROUND);
    ctx.fillRect(0, 0, cssW, cssH);
    drawGrid();
    var sorted = geometryCache.sorted, layers = geometryCache.layers;
    for (var k = 0; k <= sorted.length; k++) {
      layers[k].forEach(drawRun);
      if (k < sorted.length) drawObstacle(sorted[k].o);
    }
    drawTriad();
    ctx = main;
    geometryCache.staticReady = true;
  }

  // Every frame starts from the same context state, so equal inputs give equal pixels.
  function resetContext() {
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.globalAlpha = 1;
    ctx.lineJoin = 'round';
    ctx.lineCap = 'round';
  }

  function overlaps(box, x, y, r) {
    return x + r >= box[0] && x - r <= box[2] && y + r >= box[1] && y - r <= box[3];
  }

  function draw() {
    dirty = false;
    if (!cam) buildCamera();
    if (!geometryCache) buildGeometry();
    if (!geometryCache.staticReady) renderStatic();
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(staticCanvas, 0, 0);
    resetContext();

    // Drones far to near; an obstacle nearer than a drone and overlapping it on screen is drawn
    // again over it, so drones disappear behind obstacles as they should.
    var sorted = geometryCache.sorted;
    drones.map(function (d) {
      var q = project(positionAt(d, state.t));
      return q ? { d: d, q: q, r: Math.max(3.5, radiusPx(safety, q[2])) } : null;
    }).filter(Boolean).sort(function (a, b) { return b.q[2] - a.q[2]; }).forEach(function (b) {
      drawTrail(b.d);
      shadedBall(b.q[0], b.q[1], b.r, b.d.rgb);
      ctx.strokeStyle = 'rgba(255,255,255,0.55)';
      ctx.lineWidth = 1;
      ctx.beginPath();
      ctx.arc(b.q[0], b.q[1], b.r + 0.5, 0, 2 * Math.PI);
      ctx.stroke();
      for (var k = 0; k < sorted.length && sorted[k].depth > b.q[2]; k++) { /* farther: already under */ }
      for (; k < sorted.length; k++) {
        if (overlaps(sorted[k].box, b.q[0], b.q[1], b.r + 3)) drawObstacle(sorted[k].o);
      }
    });
  }

  function frame(now) {
    scheduled = false;
    if (state.playing) {
      if (lastFrame !== null) {
        var step = Math.min(0.25, (now - lastFrame) / 1000) * state.speed;
        setTime(state.t + step);
        if (state.t >= duration) setPlaying(false);
      }
      lastFrame = now;
      dirty = true;
    }
    if (dirty) draw();
    if (state.playing) schedule();
  }

  function schedule() {
    if (!scheduled) {
      scheduled = true;
      requestAnimationFrame(frame);
    }
  }
  function invalidate(geometry) {
    if (geometry) geometryCache = null;
    dirty = true;
    schedule();
  }

  function resize() {
    var rect = ui.stage.getBoundingClientRect();
    dpr = window.devicePixelRatio || 1;
    cssW = Math.max(1, Math.floor(rect.width));
    cssH = Math.max(1, Math.floor(rect.height));
    focal = fitFocal();
    canvas.width = Math.round(cssW * dpr);
    canvas.height = Math.round(cssH * dpr);
    buildCamera();
    draw();
  }

  // ---------------------------------------------------------------- input
  var drag = null;
  canvas.addEventListener('pointerdown', function (e) {
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey || e.button === 1 };
    canvas.setPointerCapture(e.pointerId);
    canvas.classList.add('dragging');
    interacting = true;
  });
  canvas.addEventListener('pointermove', function (e) {
    if (!drag) return;
    var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX; drag.y = e.clientY;
    if (drag.pan) {
      var s = view.dist / cam.focal;
      for (var i = 0; i < 3; i++) view.target[i] += (-dx * cam.right[i] + dy * cam.up[i]) * s;
    } else {
      view.yaw -= dx * 0.35;
      view.pitch = clamp(view.pitch + dy * 0.35, -89, 89);
    }
    buildCamera();
    invalidate(true);
  });
  function endDrag(e) {
    if (!drag) return;
    drag = null;
    canvas.classList.remove('dragging');
    interacting = false;
    invalidate(true); // full detail again
    if (canvas.hasPointerCapture(e.pointerId)) canvas.releasePointerCapture(e.pointerId);
  }
  canvas.addEventListener('pointerup', endDrag);
  canvas.addEventListener('pointercancel', endDrag);
  canvas.addEventListener('contextmenu', function (e) { e.preventDefault(); });
  canvas.addEventListener('wheel', function (e) {
    e.preventDefault();
    view.dist = clamp(view.dist * Math.exp(e.deltaY * 0.0012), 0.05 * radius, 30 * radius);
    interacting = true;
    clearTimeout(settleTimer);
    settleTimer = setTimeout(function () {
      interacting = false;
      invalidate(true);
    }, 200);
    buildCamera();
    invalidate(true);
  }, { passive: false });

  ui.play.addEventListener('click', function () { setPlaying(!state.playing); });
  ui.slider.addEventListener('input', function () {
    setTime(parseFloat(ui.slider.value));
    draw();
  });
  ui.speed.addEventListener('change', function () {
    var v = parseFloat(ui.speed.value);
    state.speed = v > 0 ? v : 1;
  });
  [['flown', ui.flown], ['shortened', ui.shortened], ['guides', ui.guides], ['obstacles', ui.obstacles]].forEach(function (pair) {
    pair[1].addEventListener('change', function () {
      state[pair[0]] = pair[1].checked;
      invalidate(true);
    });
  });
  ui.reset.addEventListener('click', function () {
    view = copyView(DEFAULT_VIEW);
    buildCamera();
    invalidate(true);
  });
  document.addEventListener('keydown', function (e) {
    var tag = e.target && e.target.tagName;
    if (e.code === 'Space' && tag !== 'INPUT' && tag !== 'SELECT' && tag !== 'BUTTON') {
      e.preventDefault();
      setPlaying(!state.playing);
    }
  });
  if (typeof ResizeObserver === 'function') {
    new ResizeObserver(function () { resize(); }).observe(ui.stage);
  } else {
    window.addEventListener('resize', resize);
  }

  // ---------------------------------------------------------------- start
  ui.slider.max = String(duration);
  ui.duration.textContent = '/ ' + fmt(duration, 2) + ' s';
  ui.play.disabled = duration <= 0;
  function plural(n, word) { return n + ' ' + word + (n === 1 ? '' : 's'); }
  ui.meta.textContent = plural(drones.length, 'drone') + ' \u00b7 ' + plural(obstacles.length, 'obstacle') + ' \u00b7 safety radius ' +
    fmt(safety, 2) + ' m \u00b7 grid ' + (+gridStep.toPrecision(3)) + ' m \u00b7 goal tolerance ' + goalTol + ' m';
  // Guide routes start as the scene says (shown unless it hides them); without any, the toggle
  // has nothing to show.
  ui.guides.checked = hasGuides && scene.show_guides !== false;
  ui.guides.disabled = !hasGuides;
  ui.guides.title = hasGuides ? 'the route the global guide planned for each drone (guided method)' : 'no guide routes in this plan';
  state.flown = ui.flown.checked;
  state.shortened = ui.shortened.checked;
  state.guides = ui.guides.checked;
  state.obstacles = ui.obstacles.checked;
  state.speed = parseFloat(ui.speed.value) || 1;
  setTime(0);
  resize();

  window.swarmfieldReplay = {
    ready: true,
    duration: duration,
    background: BACKGROUND.slice(),
    time: function () { return state.t; },
    hasGuides: hasGuides,
    setTime: function (t) { setTime(t); draw(); },
    playing: function () { return state.playing; },
    // Canvas pixel coordinates (device pixels) of a world point, or null behind the camera.
    project: function (p) {
      var q = project(p);
      return q ? [q[0] * dpr, q[1] * dpr] : null;
    },
  };
})();
