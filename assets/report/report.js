(function () {
  'use strict';
  var body = document.body;
  function fail(e) {
    var msg = (e && e.message) ? e.message : String(e);
    body.dataset.replay = 'error';
    body.dataset.replayError = msg;
    var p = document.getElementById('replay-error');
    if (p) { p.textContent = 'Replay error: ' + msg; }
  }
  window.addEventListener('error', function (ev) { fail(ev.error || ev.message); });

  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function add(a, b) { return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]; }
  function mul(a, s) { return [a[0] * s, a[1] * s, a[2] * s]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function norm(a) { var n = Math.sqrt(dot(a, a)) || 1; return [a[0] / n, a[1] / n, a[2] / n]; }
  // Rotation matrix (rows) of the unit quaternion w, x, y, z.
  function quatMat(w, x, y, z) {
    return [
      [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]
    ];
  }
  function rot(R, v) { return [dot(R[0], v), dot(R[1], v), dot(R[2], v)]; }

  // Meshes in the shape frame: vertices, and faces (vertex indices, outward normal, edged).
  function boxMesh(s) {
    var hx = s[0] / 2, hy = s[1] / 2, hz = s[2] / 2, v = [];
    for (var i = 0; i < 8; i++) { v.push([(i & 1) ? hx : -hx, (i & 2) ? hy : -hy, (i & 4) ? hz : -hz]); }
    var f = [
      { i: [0, 2, 6, 4], n: [-1, 0, 0] }, { i: [1, 5, 7, 3], n: [1, 0, 0] },
      { i: [0, 4, 5, 1], n: [0, -1, 0] }, { i: [2, 3, 7, 6], n: [0, 1, 0] },
      { i: [0, 1, 3, 2], n: [0, 0, -1] }, { i: [4, 6, 7, 5], n: [0, 0, 1] }
    ];
    f.forEach(function (x) { x.edge = true; });
    return { v: v, f: f };
  }
  function cylMesh(r, l, seg) {
    var v = [], f = [], top = [], bot = [];
    for (var k = 0; k < seg; k++) {
      var a = 2 * Math.PI * k / seg;
      v.push([r * Math.cos(a), r * Math.sin(a), -l / 2]);
      v.push([r * Math.cos(a), r * Math.sin(a), l / 2]);
    }
    for (k = 0; k < seg; k++) {
      var k2 = (k + 1) % seg, am = 2 * Math.PI * (k + 0.5) / seg;
      f.push({ i: [2 * k, 2 * k2, 2 * k2 + 1, 2 * k + 1], n: [Math.cos(am), Math.sin(am), 0], edge: false });
      bot.push(2 * (seg - 1 - k));
      top.push(2 * k + 1);
    }
    f.push({ i: top, n: [0, 0, 1], edge: true });
    f.push({ i: bot, n: [0, 0, -1], edge: true });
    return { v: v, f: f };
  }
  function sphMesh(r, nlat, nlon) {
    var v = [], f = [];
    for (var i = 0; i <= nlat; i++) {
      var th = Math.PI * i / nlat;
      for (var j = 0; j < nlon; j++) {
        var ph = 2 * Math.PI * j / nlon;
        v.push([r * Math.sin(th) * Math.cos(ph), r * Math.sin(th) * Math.sin(ph), r * Math.cos(th)]);
      }
    }
    for (i = 0; i < nlat; i++) {
      for (j = 0; j < nlon; j++) {
        var j2 = (j + 1) % nlon, thm = Math.PI * (i + 0.5) / nlat, phm = 2 * Math.PI * (j + 0.5) / nlon;
        f.push({
          i: [i * nlon + j, (i + 1) * nlon + j, (i + 1) * nlon + j2, i * nlon + j2],
          n: [Math.sin(thm) * Math.cos(phm), Math.sin(thm) * Math.sin(phm), Math.cos(thm)], edge: false
        });
      }
    }
    return { v: v, f: f };
  }
  // A triangle mesh (a collision mesh's convex hull): flat vertices and index triples, each
  // face's normal from its winding (outward).
  function triMesh(fv, fi) {
    var v = [], f = [];
    for (var a = 0; a + 2 < fv.length; a += 3) { v.push([fv[a], fv[a + 1], fv[a + 2]]); }
    for (var b = 0; b + 2 < fi.length; b += 3) {
      var p = v[fi[b]], q = v[fi[b + 1]], r = v[fi[b + 2]];
      var u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]], w = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
      var n = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
      var len = Math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) || 1;
      f.push({ i: [fi[b], fi[b + 1], fi[b + 2]], n: [n[0] / len, n[1] / len, n[2] / len], edge: false });
    }
    return { v: v, f: f };
  }
  function meshOf(s) {
    if (s.kind === 'tri') { return triMesh(s.v, s.f); }
    if (s.kind === 'box') { return boxMesh(s.size); }
    if (s.kind === 'cyl') { return cylMesh(s.r, s.l, 18); }
    if (s.kind === 'sph') { return sphMesh(s.r, 8, 14); }
    throw new Error('unknown shape kind ' + s.kind);
  }

  function main() {
    var D = JSON.parse(document.getElementById('replay-data').textContent);
    var canvas = document.getElementById('replay');
    var ctx = canvas.getContext('2d');
    if (!ctx) { throw new Error('no 2D canvas context'); }
    var slider = document.getElementById('replay-slider');
    var playBtn = document.getElementById('replay-play');
    var timeLabel = document.getElementById('replay-time');
    var speedSel = document.getElementById('replay-speed');
    var dpr = window.devicePixelRatio || 1;
    var W = canvas.width, H = canvas.height;
    canvas.style.width = W + 'px';
    canvas.style.height = H + 'px';
    canvas.width = Math.round(W * dpr);
    canvas.height = Math.round(H * dpr);
    var nFrames = D.t.length;
    var shapes = D.shapes.map(function (s) { return { mesh: meshOf(s), color: s.color || D.robots[s.robot].color, robot: s.robot, pad: s.pad }; });
    var pads = D.pads || [], padPoints = D.padPoints || [];
    // A friction pad's colour from its margin's share of mu f_n: red at the cone's edge (0),
    // through yellow, to green from 0.5 up; grey without contact (-1).
    function marginColor(share) {
      if (share < -0.5) { return [150, 150, 150]; }
      var t = Math.max(0, Math.min(1, share / 0.5)), a, b, u;
      if (t < 0.5) { a = [214, 39, 40]; b = [235, 190, 30]; u = 2 * t; } else { a = [235, 190, 30]; b = [44, 160, 44]; u = 2 * t - 1; }
      return [a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]), a[2] + u * (b[2] - a[2])];
    }
    var objMesh = meshOf(D.object), objColor = [222, 170, 60];

    function placed(mesh, pose) {
      var R = quatMat(pose[3], pose[4], pose[5], pose[6]), p = [pose[0], pose[1], pose[2]];
      return { R: R, v: mesh.v.map(function (x) { return add(rot(R, x), p); }) };
    }
    function eachShape(k, fn) {
      var P = D.poses[k];
      shapes.forEach(function (s, j) {
        var color = s.color;
        if (s.pad !== undefined && pads[k]) { color = marginColor(pads[k][4 * s.pad + 3]); }
        fn(s.mesh, P.slice(7 * j, 7 * j + 7), color, s.robot);
      });
      fn(objMesh, D.objectPoses[k], objColor, -1);
    }
    // Faces drawn in the last frame, per robot (for headless checks: a robot is on screen).
    var facesDrawn = D.robots.map(function () { return 0; });
    // Friction pads' centres of pressure drawn in the last frame.
    var padDots = 0, contactDots = 0;

    // The initial view: the scene's bounding sphere at frame 0, seen from the front right.
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    if (nFrames > 0) {
      eachShape(0, function (mesh, pose) {
        placed(mesh, pose).v.forEach(function (x) {
          for (var c = 0; c < 3; c++) { lo[c] = Math.min(lo[c], x[c]); hi[c] = Math.max(hi[c], x[c]); }
        });
      });
    }
    if (!(lo[0] <= hi[0])) { lo = [-1, -1, 0]; hi = [1, 1, 1]; }
    var centre = mul(add(lo, hi), 0.5), radius = Math.max(0.2, 0.5 * Math.sqrt(dot(sub(hi, lo), sub(hi, lo))));
    var fov = 40 * Math.PI / 180;
    var home = { target: centre, yaw: -1.15, pitch: 0.42, dist: 0.8 * radius / Math.sin(fov / 2) };
    var view = { target: home.target, yaw: home.yaw, pitch: home.pitch, dist: home.dist };

    function camera() {
      var cp = Math.cos(view.pitch), sp = Math.sin(view.pitch);
      var eye = add(view.target, [view.dist * cp * Math.cos(view.yaw), view.dist * cp * Math.sin(view.yaw), view.dist * sp]);
      var f = norm(sub(view.target, eye)), r = norm(cross(f, [0, 0, 1])), u = cross(r, f);
      return { eye: eye, f: f, r: r, u: u, focal: 0.5 * H / Math.tan(fov / 2), light: norm(add(add(mul(f, -1), mul(u, 0.8)), mul(r, -0.5))) };
    }
    function project(cam, x) {
      var d = sub(x, cam.eye), z = dot(d, cam.f);
      if (z < 0.02) { return null; }
      return [W / 2 + cam.focal * dot(d, cam.r) / z, H / 2 - cam.focal * dot(d, cam.u) / z, z];
    }
    function rgb(c, s) {
      return 'rgb(' + Math.round(Math.min(255, c[0] * s)) + ',' + Math.round(Math.min(255, c[1] * s)) + ',' + Math.round(Math.min(255, c[2] * s)) + ')';
    }
    function segment(cam, a, b, style, width) {
      var pa = project(cam, a), pb = project(cam, b);
      if (!pa || !pb) { return; }
      ctx.strokeStyle = style; ctx.lineWidth = width;
      ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); ctx.stroke();
    }
    function arrow(cam, a, b, style) {
      var pa = project(cam, a), pb = project(cam, b);
      if (!pa || !pb) { return; }
      var dx = pb[0] - pa[0], dy = pb[1] - pa[1], len = Math.sqrt(dx * dx + dy * dy);
      ctx.strokeStyle = style; ctx.fillStyle = style; ctx.lineWidth = 3;
      ctx.beginPath(); ctx.moveTo(pa[0], pa[1]); ctx.lineTo(pb[0], pb[1]); ctx.stroke();
      ctx.beginPath(); ctx.arc(pa[0], pa[1], 3.5, 0, 2 * Math.PI); ctx.fill();
      if (len > 4) {
        var ux = dx / len, uy = dy / len, h = Math.min(12, 0.5 * len);
        ctx.beginPath(); ctx.moveTo(pb[0], pb[1]);
        ctx.lineTo(pb[0] - h * ux + 0.5 * h * uy, pb[1] - h * uy - 0.5 * h * ux);
        ctx.lineTo(pb[0] - h * ux - 0.5 * h * uy, pb[1] - h * uy + 0.5 * h * ux);
        ctx.closePath(); ctx.fill();
      }
    }

    function draw(k) {
      ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
      ctx.fillStyle = '#f4f6f8';
      ctx.fillRect(0, 0, W, H);
      var cam = camera();
      if (D.ground !== null) {
        var g = D.ground, step = 0.1, n = Math.ceil((radius + 0.5) / step);
        for (var i = -n; i <= n; i++) {
          for (var j = -n; j < n; j++) {
            var x = centre[0] + i * step, y0 = centre[1] + j * step, y = centre[1] + i * step, x0 = centre[0] + j * step;
            var style = (i === 0) ? 'rgba(110,110,110,0.55)' : 'rgba(150,150,150,0.35)';
            segment(cam, [x, y0, g], [x, y0 + step, g], style, 1);
            segment(cam, [x0, y, g], [x0 + step, y, g], style, 1);
          }
        }
      }
      var origin = [0, 0, D.ground !== null ? D.ground : 0];
      segment(cam, origin, add(origin, [0.15, 0, 0]), 'rgb(220,40,40)', 2);
      segment(cam, origin, add(origin, [0, 0.15, 0]), 'rgb(40,170,40)', 2);
      segment(cam, origin, add(origin, [0, 0, 0.15]), 'rgb(40,80,220)', 2);
      var polys = [];
      if (nFrames > 0) {
        facesDrawn = D.robots.map(function () { return 0; });
        eachShape(k, function (mesh, pose, color, robot) {
          var m = placed(mesh, pose);
          mesh.f.forEach(function (face) {
            var n = rot(m.R, face.n), c = [0, 0, 0];
            face.i.forEach(function (vi) { c = add(c, m.v[vi]); });
            c = mul(c, 1 / face.i.length);
            if (dot(n, sub(cam.eye, c)) <= 0) { return; }
            var pts = [];
            for (var q = 0; q < face.i.length; q++) {
              var p = project(cam, m.v[face.i[q]]);
              if (!p) { return; }
              pts.push(p);
            }
            if (robot >= 0) { facesDrawn[robot]++; }
            var shade = 0.45 + 0.6 * Math.max(0, dot(n, cam.light));
            polys.push({ pts: pts, depth: dot(sub(c, cam.eye), cam.f), fill: rgb(color, shade), edge: face.edge });
          });
        });
      }
      polys.sort(function (a, b) { return b.depth - a.depth; });
      polys.forEach(function (p) {
        ctx.beginPath();
        ctx.moveTo(p.pts[0][0], p.pts[0][1]);
        for (var q = 1; q < p.pts.length; q++) { ctx.lineTo(p.pts[q][0], p.pts[q][1]); }
        ctx.closePath();
        ctx.fillStyle = p.fill;
        ctx.fill();
        ctx.strokeStyle = p.edge ? 'rgba(0,0,0,0.35)' : p.fill;
        ctx.lineWidth = p.edge ? 0.8 : 0.6;
        ctx.stroke();
      });
      if (nFrames > 0) {
        var G = D.grips[k];
        D.gripRobots.forEach(function (ri, i) {
          var p = [G[6 * i], G[6 * i + 1], G[6 * i + 2]], f = [G[6 * i + 3], G[6 * i + 4], G[6 * i + 5]];
          arrow(cam, p, add(p, mul(f, D.forceScale)), rgb(D.robots[ri].color, 0.6));
        });
        // Each pad's measured contact points (small, in its margin colour), then its centre of
        // pressure (ringed in black).
        var Q = padPoints[k] || [];
        contactDots = 0;
        for (var u = 0; u + 3 < Q.length; u += 4) {
          var pq = project(cam, [Q[u], Q[u + 1], Q[u + 2]]);
          if (!pq) { continue; }
          contactDots++;
          ctx.fillStyle = rgb(marginColor(Q[u + 3]), 0.85);
          ctx.beginPath(); ctx.arc(pq[0], pq[1], 3, 0, 2 * Math.PI); ctx.fill();
        }
        var S = pads[k] || [];
        padDots = 0;
        for (var q = 0; q + 3 < S.length; q += 4) {
          var c = project(cam, [S[q], S[q + 1], S[q + 2]]);
          if (!c) { continue; }
          padDots++;
          ctx.fillStyle = rgb(marginColor(S[q + 3]), 1); ctx.strokeStyle = '#111'; ctx.lineWidth = 1.5;
          ctx.beginPath(); ctx.arc(c[0], c[1], 5, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
        }
      }
      ctx.fillStyle = '#222';
      ctx.font = '13px sans-serif';
      ctx.fillText(nFrames > 0 ? ('t = ' + D.t[k].toFixed(3) + ' s') : 'no frame recorded', 10, 20);
    }

    var frame = 0, playing = false, simT = 0, lastWall = null;
    function setFrame(k) {
      frame = Math.max(0, Math.min(nFrames - 1, k));
      slider.value = String(frame);
      timeLabel.textContent = nFrames > 0 ? ('t = ' + D.t[frame].toFixed(3) + ' s') : '';
      draw(frame);
    }
    function pause() { playing = false; playBtn.textContent = '\u25B6 Play'; }
    function tick(now) {
      if (!playing) { return; }
      if (lastWall !== null) { simT += (now - lastWall) / 1000 * Number(speedSel.value); }
      lastWall = now;
      var k = frame;
      while (k + 1 < nFrames && D.t[k + 1] <= simT) { k++; }
      if (k !== frame) { setFrame(k); }
      if (k >= nFrames - 1) { pause(); return; }
      requestAnimationFrame(tick);
    }
    playBtn.addEventListener('click', function () {
      if (playing) { pause(); return; }
      if (nFrames < 2) { return; }
      if (frame >= nFrames - 1) { setFrame(0); }
      simT = D.t[frame]; lastWall = null; playing = true;
      playBtn.textContent = '\u275A\u275A Pause';
      requestAnimationFrame(tick);
    });
    slider.max = String(Math.max(0, nFrames - 1));
    slider.addEventListener('input', function () { pause(); setFrame(Number(slider.value)); });

    var drag = null;
    canvas.addEventListener('pointerdown', function (e) {
      drag = { x: e.clientX, y: e.clientY };
      canvas.setPointerCapture(e.pointerId);
      canvas.style.cursor = 'grabbing';
    });
    canvas.addEventListener('pointermove', function (e) {
      if (!drag) { return; }
      view.yaw -= 0.008 * (e.clientX - drag.x);
      view.pitch = Math.max(-1.45, Math.min(1.45, view.pitch + 0.008 * (e.clientY - drag.y)));
      drag = { x: e.clientX, y: e.clientY };
      draw(frame);
    });
    function endDrag() { drag = null; canvas.style.cursor = 'grab'; }
    canvas.addEventListener('pointerup', endDrag);
    canvas.addEventListener('pointercancel', endDrag);
    canvas.addEventListener('wheel', function (e) {
      e.preventDefault();
      view.dist = Math.max(0.05 * home.dist, Math.min(20 * home.dist, view.dist * Math.exp(0.0015 * e.deltaY)));
      draw(frame);
    }, { passive: false });
    canvas.addEventListener('dblclick', function () {
      view = { target: home.target, yaw: home.yaw, pitch: home.pitch, dist: home.dist };
      draw(frame);
    });

    // A view and time from the URL's fragment, e.g. `#t=1.2&yaw=-1.57&pitch=0.3&zoom=1.5`.
    var start = 0;
    (window.location.hash || '').replace(/^#/, '').split('&').forEach(function (kv) {
      var p = kv.split('='), x = Number(p[1]);
      if (p.length !== 2 || !isFinite(x)) { return; }
      if (p[0] === 'yaw') { view.yaw = x; }
      if (p[0] === 'pitch') { view.pitch = Math.max(-1.45, Math.min(1.45, x)); }
      if (p[0] === 'zoom' && x > 0) { view.dist = home.dist / x; }
      if (p[0] === 't') { while (start + 1 < nFrames && D.t[start + 1] <= x) { start++; } }
    });
    setFrame(start);
    // For headless checks: how many canvas pixels are coloured (arms, object, arrows).
    try {
      var img = ctx.getImageData(0, 0, canvas.width, canvas.height).data, coloured = 0;
      for (var i = 0; i < img.length; i += 4) {
        var mx = Math.max(img[i], img[i + 1], img[i + 2]), mn = Math.min(img[i], img[i + 1], img[i + 2]);
        if (mx - mn > 40) { coloured++; }
      }
      body.dataset.replayColoured = String(coloured);
      body.dataset.replayPixels = String(canvas.width * canvas.height);
      body.dataset.replayRobotFaces = facesDrawn.join(',');
      body.dataset.replayPadDots = String(padDots);
      body.dataset.replayContactDots = String(contactDots);
      body.dataset.replayPadShares = (pads[frame] || []).filter(function (x, i) { return i % 4 === 3; }).join(',');
    } catch (e) { /* a tainted canvas cannot be read: the drawing still stands */ }
    body.dataset.replay = 'drawn';
  }

  try { main(); } catch (e) { fail(e); }
})();
