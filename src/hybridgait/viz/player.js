// The walk player of a hybridgait report: draws the world-frame poses exported by
// hybridgait.viz.pose (the same geometry as the GIF and the strip) on a canvas.
// Under it, charts in step with the player: the output errors and the stance foot's force.
// Test hooks: window.player.play(), pause(), seek(t), time(), playing(), sampleAt(t),
// stepAt(t); #step-number shows the current step (1-based swing phase); #error-1, #error-2,
// ... the output errors and #force-normal, #force-ratio the stance force at the current time;
// #ending-readout says how a walk that did not complete ended, on its last sample.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("walk-data").textContent);
  if (!D) { return; }
  var C = D.colors;
  var N = D.t.length;
  var T0 = D.t[0], T1 = D.t[N - 1];
  var VIEW_WIDTH = 3.4, IMPACT_FLASH = 0.25;
  var slope = D.slopeDeg * Math.PI / 180, cs = Math.cos(slope), sn = Math.sin(slope);

  var canvas = document.getElementById("walk-canvas");
  var ctx = canvas.getContext("2d");
  var button = document.getElementById("play-button");
  var scrub = document.getElementById("scrub");
  var speedSel = document.getElementById("speed");
  var stepEl = document.getElementById("step-number");
  var timeEl = document.getElementById("time-readout");
  var endingEl = document.getElementById("ending-readout");
  var SERIES = ["#1f5fa8", "#2ca02c", "#9467bd", "#8c564b", "#17becf", "#bcbd22"];
  var FRICTION_COLOR = "#d62728";
  var rows = document.querySelectorAll("#step-table tbody tr");
  document.getElementById("step-total").textContent = String(D.steps);
  scrub.min = String(T0); scrub.max = String(T1); scrub.step = "0.001";

  var state = { t: T0, playing: false, speed: 1, last: null, raf: null, currentRow: -1 };

  function pt(name, i) { var a = D[name]; return [a[2 * i], a[2 * i + 1]]; }

  // the last sample with t <= time (at an impact, the post-impact sample)
  function sampleAt(time) {
    var lo = 0, hi = N - 1;
    if (time < D.t[0]) { return 0; }
    while (lo < hi) {
      var mid = (lo + hi + 1) >> 1;
      if (D.t[mid] <= time) { lo = mid; } else { hi = mid - 1; }
    }
    return lo;
  }
  function impactsBefore(time) {
    var k = 0;
    while (k < D.impactTimes.length && D.impactTimes[k] <= time) { k++; }
    return k;
  }
  function stepAt(time) { return D.step[sampleAt(time)] + 1; }


  function drawGround(view) {
    // the ground's outline under the walk (D.ground, world points), as a band 4 m deep along the
    // base plane's normal, hatched in world coordinates
    var cx = view.cx, cy = view.cy;
    var top = [];
    for (var k = 0; k + 1 < D.ground.length; k += 2) { top.push([D.ground[k], D.ground[k + 1]]); }
    var a = top[0], z = top[top.length - 1];
    var poly = top.concat([[z[0] + 4 * sn, z[1] - 4 * cs], [a[0] + 4 * sn, a[1] - 4 * cs]]);
    ctx.save();
    ctx.beginPath();
    poly.forEach(function (p, j) { var q = view.px(p); if (j) { ctx.lineTo(q[0], q[1]); } else { ctx.moveTo(q[0], q[1]); } });
    ctx.closePath();
    ctx.fillStyle = C.groundFace;
    ctx.fill();
    ctx.clip();
    ctx.strokeStyle = C.groundEdge;
    ctx.lineWidth = 1;
    ctx.beginPath();
    var gap = 0.06, half = VIEW_WIDTH;
    var c0 = Math.floor((cx - cy - 2 * half) / gap) * gap;
    for (var c = c0; c < cx - cy + 2 * half; c += gap) {   // lines x - y = c (world), "////"
      var a = view.px([c + cy - 2 * half, cy - 2 * half]), b = view.px([c + cy + 2 * half, cy + 2 * half]);
      ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]);
    }
    ctx.stroke();
    ctx.restore();
    ctx.strokeStyle = C.surface; ctx.lineWidth = 2.5;
    ctx.beginPath();
    top.forEach(function (p, j) { var q = view.px(p); if (j) { ctx.lineTo(q[0], q[1]); } else { ctx.moveTo(q[0], q[1]); } });
    ctx.stroke();
  }

  function line(view, a, b, color, width) {
    var p = view.px(a), q = view.px(b);
    ctx.strokeStyle = color; ctx.lineWidth = width; ctx.lineCap = "round";
    ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke();
  }
  function dot(view, a, radius, color, edge) {
    var p = view.px(a);
    ctx.beginPath(); ctx.arc(p[0], p[1], radius, 0, 2 * Math.PI);
    ctx.fillStyle = color; ctx.fill();
    if (edge) { ctx.strokeStyle = edge; ctx.lineWidth = 1.5; ctx.stroke(); }
  }
  function triangle(view, a, size, color) {
    var p = view.px(a);
    ctx.beginPath(); ctx.moveTo(p[0], p[1] - size); ctx.lineTo(p[0] + size * 0.9, p[1] + size * 0.55);
    ctx.lineTo(p[0] - size * 0.9, p[1] + size * 0.55); ctx.closePath();
    ctx.fillStyle = color; ctx.fill(); ctx.strokeStyle = "#000"; ctx.lineWidth = 0.8; ctx.stroke();
  }
  function label(text, x, y, color, font, align) {
    ctx.font = font || "bold 13px sans-serif"; ctx.fillStyle = color; ctx.textAlign = align || "left";
    ctx.fillText(text, x, y);
  }
  function box(x, y, w, h) {
    ctx.fillStyle = "rgba(255,255,255,0.9)"; ctx.strokeStyle = "#bbb"; ctx.lineWidth = 1;
    ctx.fillRect(x, y, w, h); ctx.strokeRect(x, y, w, h);
  }

  function render() {
    var i = sampleAt(state.t);
    var W = canvas.width, H = canvas.height, scale = W / VIEW_WIDTH;
    var hip = pt("hip", i);
    var view = {
      cx: hip[0], cy: hip[1],
      px: function (p) { return [W / 2 + (p[0] - hip[0]) * scale, 0.38 * H - (p[1] - hip[1]) * scale]; }
    };
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, W, H);
    drawGround(view);
    var ti = D.t[i];
    // hip trace over the last 2 s
    var lo = sampleAt(ti - 2.0);
    ctx.save(); ctx.setLineDash([5, 4]); ctx.strokeStyle = C.hipTrace; ctx.lineWidth = 1.2; ctx.beginPath();
    for (var j = lo; j <= i; j++) { var q = view.px(pt("hip", j)); if (j === lo) { ctx.moveTo(q[0], q[1]); } else { ctx.lineTo(q[0], q[1]); } }
    ctx.stroke(); ctx.restore();
    // footprints of the steps taken so far
    var impacts = impactsBefore(ti);
    for (var f = 0; f <= impacts && 2 * f < D.footprints.length; f++) {
      triangle(view, [D.footprints[2 * f], D.footprints[2 * f + 1]], 7, C.legs[f % 2]);
    }
    var leg = D.stanceLeg[i], L = D.linkGroups.length, K = D.massSizes.length;
    for (var k = 0; k < L; k++) {
      var o = 4 * (L * i + k), group = D.linkGroups[k];
      var color = group === "body" ? C.torso : C.legs[group === "stance" ? leg : 1 - leg];
      line(view, [D.links[o], D.links[o + 1]], [D.links[o + 2], D.links[o + 3]], color, 6);
    }
    for (var m = 0; m < K; m++) {
      var mp = [D.masses[2 * (K * i + m)], D.masses[2 * (K * i + m) + 1]];
      var named = D.massLabels[m] !== undefined;
      dot(view, mp, D.massSizes[m], named ? C.bodyMass : C.legMass, named ? "#fff" : null);
      if (named) { var lp = view.px(mp); label(D.massLabels[m], lp[0] + 14, lp[1] - 12, C.bodyMass); }
    }
    // how a walk that did not complete ended, on its last sample; else the impact marker
    if (D.ending && i === N - 1) {
      label(D.ending, W / 2, H - 24, C.impact, "bold 16px sans-serif", "center");
    } else if (impacts > 0 && ti - D.impactTimes[impacts - 1] <= IMPACT_FLASH) {
      var age = (ti - D.impactTimes[impacts - 1]) / IMPACT_FLASH;
      var ip = view.px([D.footprints[2 * impacts], D.footprints[2 * impacts + 1]]);
      ctx.globalAlpha = 1 - 0.7 * age;
      ctx.beginPath(); ctx.arc(ip[0], ip[1], 16 + 10 * age, 0, 2 * Math.PI);
      ctx.strokeStyle = C.impact; ctx.lineWidth = 3; ctx.stroke();
      label("impact " + impacts, W / 2, H - 24, C.impact, "bold 16px sans-serif", "center");
      ctx.globalAlpha = 1;
    }
    // clock, slope, gravity, key
    box(8, 8, 150, 48);
    label("t = " + ti.toFixed(2) + " s", 16, 28, "#111", "15px monospace");
    label("step " + (D.step[i] + 1) + " / " + D.steps, 16, 48, "#111", "15px monospace");
    box(W - 200, 8, 192, 28);
    label("slope " + (D.slopeDeg >= 0 ? "+" : "") + D.slopeDeg.toFixed(1) + "\u00b0 (" + (D.slopeDeg >= 0 ? "uphill" : "downhill") + ")",
          W - 16, 27, "#111", "13px sans-serif", "right");
    ctx.strokeStyle = "#555"; ctx.fillStyle = "#555"; ctx.lineWidth = 1.6;
    ctx.beginPath(); ctx.moveTo(W - 24, 60); ctx.lineTo(W - 24, 108); ctx.stroke();
    ctx.beginPath(); ctx.moveTo(W - 30, 100); ctx.lineTo(W - 18, 100); ctx.lineTo(W - 24, 112); ctx.closePath(); ctx.fill();
    label("g", W - 34, 88, "#555", "italic 14px serif", "right");
    box(8, H - 30, 330, 22);
    label("\u25cf link masses    \u25b2 footprints", 16, H - 14, "#333", "12px sans-serif");

    // readouts in step with the picture
    timeEl.textContent = ti.toFixed(3);
    stepEl.textContent = String(D.step[i] + 1);
    endingEl.textContent = D.ending && i === N - 1 ? D.ending : "";
    if (document.activeElement !== scrub) { scrub.value = String(state.t); }
    var row = D.step[i];
    if (row !== state.currentRow) {
      if (state.currentRow >= 0 && rows[state.currentRow]) { rows[state.currentRow].classList.remove("current"); }
      if (rows[row]) { rows[row].classList.add("current"); }
      state.currentRow = row;
    }
    charts.forEach(function (chart) { chart.render(i, ti); });
  }

  // A chart of series against time in step with the player: panels stacked on one time axis,
  // drawn once off screen and then copied with a cursor at the current time, and a readout
  // per series ("name = value unit") that render updates; a click on the chart seeks there.
  // panels: [{ yLabel, digits, refs: [{ value, color, dash, label }], series: [{ name, id,
  // values, color, digits, unit }] }]; a null value is a gap in the line and a dash in the readout.
  var CHART = { left: 52, right: 10, top: 10, bottom: 24, gap: 14 };
  function finite(v) { return typeof v === "number" && isFinite(v); }

  function valueRange(panel) {
    var lo = Infinity, hi = -Infinity;
    function take(v) { if (finite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); } }
    panel.series.forEach(function (s) { s.values.forEach(take); });
    var dataLo = lo, dataHi = hi;
    panel.refs.forEach(function (r) { take(r.value); });
    if (!(hi > lo)) { lo -= 1; hi += 1; }
    var pad = 0.08 * (hi - lo);
    var ticks = panel.refs.map(function (r) { return r.value; }).concat([dataLo, dataHi]);
    return { lo: lo - pad, hi: hi + pad, ticks: ticks };
  }

  function makeReadouts(container, series) {
    return series.map(function (s, k) {
      var span = document.createElement("span");
      span.className = "series-readout";
      span.style.color = s.color;
      span.appendChild(document.createTextNode((k ? ", " : "") + s.name + " = "));
      var value = document.createElement("span");
      value.id = s.id;
      value.textContent = "0";
      span.appendChild(value);
      if (s.unit) { span.appendChild(document.createTextNode(" " + s.unit)); }
      container.appendChild(span);
      return value;
    });
  }

  function drawPanel(g, P, xOf) {
    var w = g.canvas.width, bottom = P.top + P.height, panel = P.panel;
    g.strokeStyle = "#ddd"; g.lineWidth = 1;
    D.impactTimes.forEach(function (t) {
      g.beginPath(); g.moveTo(xOf(t), P.top); g.lineTo(xOf(t), bottom); g.stroke();
    });
    panel.refs.forEach(function (r) {   // on a pixel row, crisp
      var y = Math.round(P.y(r.value)) + 0.5;
      g.save(); g.setLineDash(r.dash || []); g.strokeStyle = r.color; g.lineWidth = 1;
      g.beginPath(); g.moveTo(CHART.left, y); g.lineTo(w - CHART.right, y); g.stroke();
      g.restore();
    });
    panel.series.forEach(function (s) {
      g.strokeStyle = s.color; g.lineWidth = 1.4; g.beginPath();
      var pen = false;
      for (var j = 0; j < N; j++) {
        if (!finite(s.values[j])) { pen = false; continue; }
        var x = xOf(D.t[j]), y = P.y(s.values[j]);
        if (pen) { g.lineTo(x, y); } else { g.moveTo(x, y); }
        pen = true;
      }
      g.stroke();
    });
    g.fillStyle = "#333"; g.font = "11px sans-serif"; g.textAlign = "right";
    var drawn = [];
    P.range.ticks.forEach(function (v) {   // the reference lines and the data's extremes, none overlapping
      var y = P.y(v);
      if (!finite(v) || drawn.some(function (d) { return Math.abs(d - y) < 12; })) { return; }
      g.fillText(v.toFixed(panel.digits), CHART.left - 4, y + 4);
      drawn.push(y);
    });
    g.save(); g.translate(12, P.top + P.height / 2); g.rotate(-Math.PI / 2); g.textAlign = "center";
    g.fillText(panel.yLabel, 0, 0); g.restore();
    g.textAlign = "left";
    var keys = panel.series.concat(panel.refs.filter(function (r) { return r.label; }));
    keys.forEach(function (key, k) {   // on a white ground, over the lines
      var text = key.name || key.label, x = CHART.left + 8 + 110 * k;
      g.fillStyle = "rgba(255,255,255,0.85)"; g.fillRect(x - 2, P.top + 2, g.measureText(text).width + 4, 13);
      g.fillStyle = key.color; g.fillText(text, x, P.top + 12);
    });
  }

  function timeChart(canvasEl, readoutsEl, panels) {
    var off = document.createElement("canvas");
    off.width = canvasEl.width; off.height = canvasEl.height;
    var w = off.width, h = off.height;
    var height = (h - CHART.top - CHART.bottom - CHART.gap * (panels.length - 1)) / panels.length;
    function xOf(t) { return CHART.left + (t - T0) / (T1 - T0 || 1) * (w - CHART.left - CHART.right); }
    var g = off.getContext("2d");
    g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
    panels.forEach(function (panel, k) {
      var top = CHART.top + k * (height + CHART.gap), range = valueRange(panel);
      drawPanel(g, { panel: panel, top: top, height: height, range: range,
                     y: function (v) { return top + (range.hi - v) / (range.hi - range.lo) * height; } }, xOf);
    });
    g.fillStyle = "#333"; g.font = "11px sans-serif"; g.textAlign = "center";
    for (var s = Math.ceil(T0); s <= T1; s++) { g.fillText(s + " s", xOf(s), h - 8); }

    var series = [].concat.apply([], panels.map(function (panel) { return panel.series; }));
    var values = makeReadouts(readoutsEl, series);
    var cctx = canvasEl.getContext("2d");
    canvasEl.addEventListener("click", function (ev) {
      var r = canvasEl.getBoundingClientRect();
      var x = (ev.clientX - r.left) * canvasEl.width / r.width;
      seek(T0 + (x - CHART.left) / (w - CHART.left - CHART.right) * (T1 - T0));
    });
    return {
      render: function (i, t) {
        cctx.drawImage(off, 0, 0);
        var x = xOf(t);
        cctx.strokeStyle = "#d62728"; cctx.lineWidth = 1.5;
        cctx.beginPath(); cctx.moveTo(x, CHART.top); cctx.lineTo(x, h - CHART.bottom); cctx.stroke();
        series.forEach(function (s, k) {
          var v = s.values[i];
          values[k].textContent = finite(v) ? v.toFixed(s.digits) : "\u2014";
        });
      }
    };
  }

  var ZERO = { value: 0, color: "#888" };
  function frictionRefs(mu) {
    if (mu === null || mu === undefined) { return [ZERO]; }
    var edge = { color: FRICTION_COLOR, dash: [6, 4] };
    return [ZERO, Object.assign({ value: mu, label: "\u00b1\u03bc = \u00b1" + mu }, edge),
            Object.assign({ value: -mu }, edge)];
  }
  var errorCanvas = document.getElementById("error-canvas");
  if (!D.errors.length) { errorCanvas.parentNode.hidden = true; }   // a walker without outputs
  var charts = [
    timeChart(errorCanvas, document.getElementById("error-readouts"), [{
      yLabel: "error (deg)", digits: 1, refs: [ZERO],
      series: D.errorLabels.map(function (name, k) {
        return { name: name, id: "error-" + (k + 1), values: D.errors[k], color: SERIES[k % SERIES.length], digits: 3 };
      })
    }]),
    timeChart(document.getElementById("force-canvas"), document.getElementById("force-readouts"), [
      { yLabel: "F_n (N)", digits: 0, refs: [ZERO],
        series: [{ name: "F_n", id: "force-normal", values: D.normalForce, color: SERIES[0], digits: 1, unit: "N" }] },
      { yLabel: "F_t / F_n", digits: 2, refs: frictionRefs(D.friction),
        series: [{ name: "F_t/F_n", id: "force-ratio", values: D.frictionRatio, color: SERIES[1], digits: 3 }] }
    ])
  ];

  function tick(now) {
    if (!state.playing) { return; }
    if (state.last !== null) {
      state.t = Math.min(T1, state.t + (now - state.last) / 1000 * state.speed);
    }
    state.last = now;
    render();
    if (state.t >= T1) { pause(); return; }
    state.raf = requestAnimationFrame(tick);
  }
  function play() {
    if (state.playing) { return; }
    if (state.t >= T1) { state.t = T0; }
    state.playing = true; state.last = null; button.textContent = "Pause";
    state.raf = requestAnimationFrame(tick);
  }
  function pause() {
    state.playing = false; button.textContent = "Play";
    if (state.raf !== null) { cancelAnimationFrame(state.raf); state.raf = null; }
  }
  function seek(t) {
    state.t = Math.max(T0, Math.min(T1, Number(t)));
    state.last = null;
    render();
  }

  button.addEventListener("click", function () { if (state.playing) { pause(); } else { play(); } });
  scrub.addEventListener("input", function () { seek(Number(scrub.value)); });
  speedSel.addEventListener("change", function () { state.speed = Number(speedSel.value); });
  document.addEventListener("keydown", function (ev) {
    if (ev.target && (ev.target.tagName === "INPUT" || ev.target.tagName === "SELECT")) { return; }
    if (ev.key === " ") { ev.preventDefault(); if (state.playing) { pause(); } else { play(); } }
    else if (ev.key === "ArrowRight") { seek(D.t[Math.min(N - 1, sampleAt(state.t) + 1)]); }
    else if (ev.key === "ArrowLeft") { seek(D.t[Math.max(0, sampleAt(state.t) - 1)]); }
  });
  Array.prototype.forEach.call(rows, function (r, k) {
    r.addEventListener("click", function () { seek(k === 0 ? T0 : D.impactTimes[k - 1]); });
  });

  window.player = {
    play: play, pause: pause, seek: seek,
    time: function () { return state.t; },
    playing: function () { return state.playing; },
    setSpeed: function (s) { state.speed = Number(s); speedSel.value = String(s); },
    sampleAt: sampleAt, stepAt: stepAt,
    duration: T1 - T0, impactTimes: D.impactTimes.slice()
  };
  render();
})();
