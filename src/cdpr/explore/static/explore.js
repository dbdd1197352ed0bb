// cdpr explore: the page's controls call POST /api/solve and redraw the three views with the
// answer. One request at a time: changes made while one is in flight are sent once it returns
// (the latest state only). window.cdprTimings holds the time from each change to its redrawn
// views (ms), which the browser test reads.
//
// The robot in 3-D is a plotly scene (rotate, zoom); the polygon with its d^T dp map and the
// tension bars are drawn here as SVG: a few elements, redrawn in a millisecond or two, and the
// map clipped exactly to the polygon.
"use strict";

// mapKey: the inputs of the d^T dp map last drawn (pose, wrench, limits): when a change leaves them
// alone (nu, method), the map is not asked for again and its image is reused as it is.
const state = { info: null, pending: false, queued: null, changedAt: null, mapKey: null, map: null, mapImage: null,
                polygonFrame: null };
window.cdprTimings = [];
window.cdprLast = null;         // the last answer drawn, and the request it answered
window.cdprLastRequest = null;
window.cdprBusy = () => state.pending || Boolean(state.queued);

const SVG = "http://www.w3.org/2000/svg";
const VIRIDIS = ["#440154", "#472d7b", "#3b528b", "#2c728e", "#21918c", "#28ae80", "#5ec962", "#addc30", "#fde725"];
const PLASMA = [[13, 8, 135], [156, 23, 158], [237, 121, 83], [240, 249, 33]];

function el(tag, attrs = {}, children = []) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  for (const c of children) e.append(c);
  return e;
}

// --- numbers as text ---------------------------------------------------------------------------

// Significant digits (at least `least`), as many as it takes for values that differ to print
// differently (up to `most`): 0.0054321 and 0.0054330 are not both "0.005".
function distinctTexts(values, least = 4, most = 10) {
  const differ = (a, b) => Math.abs(a - b) > 1e-12 * Math.max(Math.abs(a), Math.abs(b));
  for (let digits = least; digits <= most; digits++) {
    const texts = values.map(v => Number(v).toPrecision(digits));
    let clash = false;
    for (let i = 0; i < values.length; i++)
      for (let j = i + 1; j < values.length; j++) if (differ(values[i], values[j]) && texts[i] === texts[j]) clash = true;
    if (!clash) return texts;
  }
  return values.map(v => Number(v).toPrecision(most));
}

function short(v) {
  return String(Number(Number(v).toPrecision(6)));
}

// Round tick values over [lo, hi], about `count` of them, steps of 1, 2 or 5 times a power of ten.
function niceTicks(lo, hi, count) {
  const span = hi - lo || Math.abs(hi) || 1;
  const raw = span / Math.max(count, 1), power = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map(f => f * power).find(s => s >= raw);
  const decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  const ticks = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step)
    ticks.push({ value: v, text: (Math.abs(v) < 1e-12 * step ? 0 : v).toFixed(decimals) });
  return ticks;
}

// --- controls ----------------------------------------------------------------------------------

// A slider with a number field beside it, kept in step; calls onChange on every input. A value
// typed outside the slider's range is used as typed, and the note under it says that the slider
// stopped at its end.
function slider(parent, id, name, min, max, step, value, onChange) {
  const range = el("input", { id, type: "range", min, max, step, value });
  const number = el("input", { id: id + "-value", type: "number", step: "any", value });
  const note = el("span", { id: id + "-note", class: "note" });
  const check = () => {
    const v = parseFloat(number.value), outside = v < min || v > max;
    number.classList.toggle("outside", outside);
    note.textContent = outside ? `${short(v)} is outside the slider's range (${short(min)} to ${short(max)}): ` +
      "the slider stops at its end; the value typed is used" : "";
  };
  range.addEventListener("input", () => { number.value = range.value; check(); onChange(); });
  number.addEventListener("change", () => { range.value = number.value; check(); onChange(); });
  parent.append(el("label", { class: "slider" }, [el("span", { class: "name" }, [name]), range, number]), note);
  return number;
}

function values(prefix, count) {
  const out = [];
  for (let k = 0; k < count; k++) out.push(parseFloat(document.getElementById(`${prefix}-${k}-value`).value));
  return out;
}

// The per-cable limits: a row for every cable (t_min, t_max), and a first row that sets every cable.
function limitTable(info, onChange) {
  const body = document.querySelector("#limit-table tbody");
  const field = (id, value, own) => {
    const input = el("input", { id, type: "number", step: "any", value: String(value) });
    if (own !== undefined) {
      input.title = `the robot's own: ${short(own)} N`;
      input.addEventListener("change", () => { mark(input, own); onChange(); });
    }
    return input;
  };
  const mark = (input, own) => input.classList.toggle("changed", parseFloat(input.value) !== own);
  const all = [field("t_min-all", short(Math.min(...info.t_min))), field("t_max-all", short(Math.max(...info.t_max)))];
  body.append(el("tr", { class: "all" }, [el("td", {}, ["every"]), el("td", {}, [all[0]]), el("td", {}, [all[1]])]));
  info.t_min.forEach((lo, k) => {
    const hi = info.t_max[k];
    body.append(el("tr", {}, [el("td", {}, [String(k + 1)]), el("td", {}, [field(`t_min-${k}-value`, lo, lo)]),
                              el("td", {}, [field(`t_max-${k}-value`, hi, hi)])]));
  });
  ["t_min", "t_max"].forEach((name, j) => all[j].addEventListener("change", () => {
    info[name].forEach((own, k) => {
      const input = document.getElementById(`${name}-${k}-value`);
      input.value = all[j].value;
      mark(input, own);
    });
    onChange();
  }));
  document.getElementById("limits-reset").addEventListener("click", () => {
    info.t_min.forEach((lo, k) => { document.getElementById(`t_min-${k}-value`).value = lo; });
    info.t_max.forEach((hi, k) => { document.getElementById(`t_max-${k}-value`).value = hi; });
    body.querySelectorAll("input").forEach(input => input.classList.remove("changed"));
    onChange();
  });
}

function request() {
  const info = state.info;
  const body = {
    pose: values("pose", info.dof), wrench: values("wrench", info.dof),
    t_min: values("t_min", info.n_cables), t_max: values("t_max", info.n_cables),
    method: document.getElementById("method").value, nu: parseFloat(document.getElementById("nu-value").value),
  };
  const key = JSON.stringify([body.pose, body.wrench, body.t_min, body.t_max]);
  body.map = key !== state.mapKey || state.map === null;
  return [body, key];
}

function changed() {
  state.changedAt = performance.now();
  if (state.pending) { state.queued = true; return; }
  send(state.changedAt);
}

async function send(startedAt) {
  const [body, key] = request();
  state.pending = true;
  try {
    const response = await fetch("/api/solve", { method: "POST", headers: { "Content-Type": "application/json" },
                                                  body: JSON.stringify(body) });
    const data = await response.json();
    if (!response.ok) {
      showError(data.error || `HTTP ${response.status}`);
    } else {
      if (data.polygon && data.polygon.vertices.length) {
        if (body.map) { state.map = data.polygon.map; state.mapKey = key; state.mapImage = null; }
        else { data.polygon.map = state.map; }
      }
      await draw(data);
      const ms = performance.now() - startedAt;
      window.cdprTimings.push(ms);
      window.cdprLast = data;
      window.cdprLastRequest = body;
      document.getElementById("timing").textContent =
        `updated in ${ms.toFixed(1)} ms (server ${data.compute_ms.toFixed(1)} ms)`;
    }
  } catch (err) {
    showError(String(err));
  } finally {
    state.pending = false;
    if (state.queued) { state.queued = false; send(state.changedAt); }
  }
}

function showError(text) {
  document.getElementById("message").textContent = text;
  const status = document.getElementById("status");
  status.textContent = "error";
  status.className = "status bad";
}

function caption(id, text) {
  document.getElementById(id).textContent = text;
}

// --- colours -----------------------------------------------------------------------------------

function ramp(stops, s) {
  const x = Math.max(0, Math.min(1, s)) * (stops.length - 1), i = Math.min(Math.floor(x), stops.length - 2), f = x - i;
  return stops[i].map((v, k) => Math.round(v + f * (stops[i + 1][k] - v)));
}

const VIRIDIS_RGB = VIRIDIS.map(h => [1, 3, 5].map(i => parseInt(h.slice(i, i + 2), 16)));

function colour(t, lo, hi) {  // plasma-like, from dark blue (t_min) through red to yellow (t_max)
  const c = ramp(PLASMA, (t - lo) / Math.max(hi - lo, 1e-9));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

// --- the 3-D robot (plotly) --------------------------------------------------------------------

// Polylines as one trace's coordinates: each line's points, then a null that breaks the line.
function joined(lines) {
  const x = [], y = [], z = [];
  for (const line of lines) {
    for (const q of line) { x.push(q[0]); y.push(q[1]); z.push(q[2]); }
    x.push(null); y.push(null); z.push(null);
  }
  return { x, y, z };
}

function drawRobot(d, lo, hi) {
  const info = state.info;
  // every cable in one trace (its path between nulls, coloured by tension), the exit points, the
  // platform: few traces redraw fast. The cables' legend entry is a trace of its own in the
  // cables' colour (a trace coloured by numbers has no single colour for its legend line). A
  // cable's path is its exit and anchor points, or, over a pulley, the arc it wraps to its
  // tangent point between them.
  const cables = joined(d.cable_paths);
  const cc = d.cable_paths.flatMap((line, i) => [...line.map(() => d.tensions[i]), d.tensions[i]]);
  const scale = PLASMA.map((c, k) => [k / (PLASMA.length - 1), `rgb(${c.join(",")})`]);
  const mean = d.tensions.reduce((s, t) => s + t, 0) / d.tensions.length;
  const traces = [
    { type: "scatter3d", mode: "lines", name: "cables", ...cables, hoverinfo: "none", showlegend: false,
      line: { width: 6, color: cc, cmin: lo, cmax: hi, colorscale: scale,
              colorbar: { title: { text: "tension (N)" }, thickness: 14 } } },
    { type: "scatter3d", mode: "lines", name: "cables", x: [null], y: [null], z: [null], hoverinfo: "none",
      line: { width: 6, color: colour(mean, lo, hi) } },
    { type: "scatter3d", mode: "markers+text", name: "exit points", x: d.exit_points.map(p => p[0]),
      y: d.exit_points.map(p => p[1]), z: d.exit_points.map(p => p[2]),
      text: d.exit_points.map((_, i) => String(i + 1)), marker: { size: 4, color: "#000000", symbol: "diamond" } },
    { type: "scatter3d", mode: "lines+markers", name: "platform", x: d.platform.map(p => p[0]),
      y: d.platform.map(p => p[1]), z: d.platform.map(p => p[2]),
      line: { color: "#1f77b4", width: 4 }, marker: { size: 3, color: "#1f77b4" } },
  ];
  if (d.pulleys) {  // each pulley's circle at its true size (a line's width does not grow when zooming out)
    traces.push({ type: "scatter3d", mode: "lines", name: "pulleys", ...joined(d.pulleys.map(q => q.circle)),
                  hoverinfo: "none", line: { color: "#000000", width: 3 } },
                { type: "scatter3d", mode: "lines", name: "swivel axes", ...joined(d.pulleys.map(q => q.axis)),
                  hoverinfo: "none", line: { color: "#777777", width: 2, dash: "dash" } });
  }
  const scene = { aspectmode: "data", camera: { eye: { x: 0.35, y: -1.9, z: 0.55 } },
                  xaxis: { title: { text: "x (m)" } }, yaxis: { title: { text: "y (m)" } }, zaxis: { title: { text: "z (m)" } } };
  return Plotly.react("robot-view", traces, { margin: { l: 0, r: 0, t: 30, b: 0 }, scene, uirevision: "keep",
                                              title: { text: `${info.name}: cables coloured by tension`, font: { size: 13 } },
                                              legend: { x: 0, y: 1 } });
}

// --- SVG views ---------------------------------------------------------------------------------

function svgSize(svg) {
  const box = svg.getBoundingClientRect();
  return [Math.max(box.width, 200), Math.max(box.height, 200)];
}

function node(tag, attrs = {}, text = null) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  if (text !== null) e.textContent = text;
  return e;
}

function axisTicks(g, ticks, place, horizontal, [a, b]) {
  for (const t of ticks) {
    const p = place(t.value);
    if (horizontal) {
      g.append(node("line", { x1: p, x2: p, y1: a, y2: b, class: "grid" }));
      g.append(node("text", { x: p, y: b + 14, "text-anchor": "middle", class: "tick" }, t.text));
    } else {
      g.append(node("line", { x1: a, x2: b, y1: p, y2: p, class: "grid" }));
      g.append(node("text", { x: a - 5, y: p + 4, "text-anchor": "end", class: "tick" }, t.text));
    }
  }
}

function star(x, y, r) {
  const points = [];
  for (let k = 0; k < 10; k++) {
    const a = -Math.PI / 2 + k * Math.PI / 5, q = k % 2 ? r * 0.45 : r;
    points.push(`${(x + q * Math.cos(a)).toFixed(1)},${(y + q * Math.sin(a)).toFixed(1)}`);
  }
  return points.join(" ");
}

// The API's directional displacements are in metres; the page shows them in mm.
const MM = 1e3;

// The d^T dp map as an image (a pixel a node, lam2 upwards), coloured between the values inside
// the polygon; made once per map and reused while only nu or the method change. Its colour bar's
// range, vmin and vmax, in mm.
function mapImage(map) {
  const nx = map.lam1.length, ny = map.lam2.length;
  const inside = map.directional_displacement.flat().filter(v => v !== null);
  const vmin = Math.min(...inside), vmax = Math.max(...inside);
  const canvas = document.createElement("canvas");
  canvas.width = nx; canvas.height = ny;
  const ctx = canvas.getContext("2d"), image = ctx.createImageData(nx, ny);
  for (let j = 0; j < ny; j++) for (let i = 0; i < nx; i++) {
    const v = map.directional_displacement_filled[j][i], o = 4 * ((ny - 1 - j) * nx + i);
    if (v === null) continue;  // transparent
    const c = ramp(VIRIDIS_RGB, (v - vmin) / Math.max(vmax - vmin, 1e-300));
    image.data.set([c[0], c[1], c[2], 255], o);
  }
  ctx.putImageData(image, 0, 0);
  return { url: canvas.toDataURL(), vmin: vmin * MM, vmax: vmax * MM };
}

function drawPolygon(d) {
  const svg = document.getElementById("polygon-view"), info = state.info, p = d.polygon;
  const [W, H] = svgSize(svg);
  svg.replaceChildren();
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  svg.append(node("text", { x: W / 2, y: 16, "text-anchor": "middle", class: "title" }, "feasible polygon, dᵀdp map"));
  state.polygonFrame = null;
  if (!p || !p.vertices.length) {
    const why = info.redundancy !== 2 ? `redundancy ${info.redundancy}: no polygon to draw` :
      (p ? `no feasible polygon (${p.message || p.status})` : "");
    svg.append(node("text", { x: W / 2, y: H / 2, "text-anchor": "middle", class: "empty" },
                    info.redundancy !== 2 ? `redundancy ${info.redundancy}: no polygon` : "no feasible polygon"));
    caption("polygon-caption", why);
    return;
  }
  const m = { l: 58, r: 108, t: 26, b: 62 }, pw = W - m.l - m.r, ph = H - m.t - m.b;
  const xs = p.vertices.map(v => v[0]), ys = p.vertices.map(v => v[1]);
  const span = Math.max(Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys), 1e-9);
  const pad = 0.1 * span;
  let x0 = Math.min(...xs) - pad, x1 = Math.max(...xs) + pad, y0 = Math.min(...ys) - pad, y1 = Math.max(...ys) + pad;
  const s = Math.min(pw / (x1 - x0), ph / (y1 - y0));  // one scale for both axes
  const cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  x0 = cx - pw / (2 * s); x1 = cx + pw / (2 * s); y0 = cy - ph / (2 * s); y1 = cy + ph / (2 * s);
  const X = v => m.l + (v - x0) * s, Y = v => m.t + (y1 - v) * s;
  state.polygonFrame = { X0: x0, Y1: y1, s, m };
  const ring = p.vertices.map(v => `${X(v[0]).toFixed(1)},${Y(v[1]).toFixed(1)}`).join(" ");
  const defs = node("defs");
  const clip = node("clipPath", { id: "polygon-clip" });
  clip.append(node("polygon", { points: ring }));
  const gradient = node("linearGradient", { id: "viridis", x1: 0, y1: 1, x2: 0, y2: 0 });
  VIRIDIS.forEach((c, k) => gradient.append(node("stop", { offset: k / (VIRIDIS.length - 1), "stop-color": c })));
  defs.append(clip, gradient);
  svg.append(defs);
  const axes = node("g");
  axisTicks(axes, niceTicks(x0, x1, 6), X, true, [m.t, m.t + ph]);
  axisTicks(axes, niceTicks(y0, y1, 6), Y, false, [m.l, m.l + pw]);
  axes.append(node("rect", { x: m.l, y: m.t, width: pw, height: ph, class: "frame" }));
  axes.append(node("text", { x: m.l + pw / 2, y: m.t + ph + 32, "text-anchor": "middle", class: "label" }, "λ1 (N)"));
  axes.append(node("text", { x: 14, y: m.t + ph / 2, "text-anchor": "middle", class: "label",
                             transform: `rotate(-90 14 ${m.t + ph / 2})` }, "λ2 (N)"));
  svg.append(axes);
  const map = p.map;
  if (map) {  // the map, clipped to the polygon: its nodes' cells reach half a step past the outer nodes
    if (!state.mapImage) state.mapImage = mapImage(map);
    const nx = map.lam1.length, ny = map.lam2.length;
    const dx = (map.lam1[nx - 1] - map.lam1[0]) / Math.max(nx - 1, 1), dy = (map.lam2[ny - 1] - map.lam2[0]) / Math.max(ny - 1, 1);
    svg.append(node("image", { href: state.mapImage.url, x: X(map.lam1[0] - dx / 2), y: Y(map.lam2[ny - 1] + dy / 2),
                               width: nx * dx * s, height: ny * dy * s, preserveAspectRatio: "none",
                               "clip-path": "url(#polygon-clip)" }));
    const bx = m.l + pw + 18, bw = 14;  // the colour bar
    svg.append(node("rect", { x: bx, y: m.t, width: bw, height: ph, fill: "url(#viridis)", class: "bar" }));
    const { vmin, vmax } = state.mapImage, texts = distinctTexts([vmin, vmax], 4);
    svg.append(node("text", { x: bx + bw + 4, y: m.t + 10, class: "tick" }, texts[1]));
    svg.append(node("text", { x: bx + bw + 4, y: m.t + ph, class: "tick" }, texts[0]));
    svg.append(node("text", { x: bx + bw / 2, y: m.t + ph + 16, "text-anchor": "middle", class: "tick" }, "mm"));
  }
  svg.append(node("polygon", { points: ring, class: "outline" }));
  const centre = [xs.reduce((a, b) => a + b) / xs.length, ys.reduce((a, b) => a + b) / ys.length];
  p.vertices.forEach((v, k) => {  // the vertices and their numbers, outside the polygon
    const ox = X(v[0]) - X(centre[0]), oy = Y(v[1]) - Y(centre[1]), n = Math.hypot(ox, oy) || 1;
    svg.append(node("circle", { cx: X(v[0]), cy: Y(v[1]), r: 3, class: "vertex" }));
    svg.append(node("text", { x: X(v[0]) + 12 * ox / n, y: Y(v[1]) + 12 * oy / n + 4, "text-anchor": "middle",
                              class: "tick" }, String(k + 1)));
  });
  const points = node("g", { id: "polygon-points" });
  points.append(node("rect", { x: X(p.barycenter[0]) - 5, y: Y(p.barycenter[1]) - 5, width: 10, height: 10, class: "bary" }));
  points.append(node("polygon", { points: star(X(p.so[0]), Y(p.so[1]), 9), class: "so" }));
  points.append(node("circle", { cx: X(p.is[0]), cy: Y(p.is[1]), r: 5, class: "is" }));
  svg.append(points);
  const legend = node("g", { transform: `translate(${m.l}, ${H - 12})` });
  legend.append(node("rect", { x: 0, y: -9, width: 10, height: 10, class: "bary" }));
  legend.append(node("text", { x: 15, y: 0, class: "tick" }, "barycenter"));
  legend.append(node("polygon", { points: star(100, -4, 7), class: "so" }));
  legend.append(node("text", { x: 112, y: 0, class: "tick" }, "SO"));
  legend.append(node("circle", { cx: 150, cy: -4, r: 5, class: "is" }));
  legend.append(node("text", { x: 160, y: 0, class: "tick" }, `IS (nu = ${d.nu})`));
  svg.append(legend);
  const [so, is, bary] = distinctTexts([p.directional_displacement_so, p.directional_displacement_is,
                                        p.directional_displacement_bary].map(v => v * MM));
  const gain = 100 * (p.directional_displacement_bary - p.directional_displacement_so) /
    Math.abs(p.directional_displacement_bary);
  caption("polygon-caption", `dᵀdp: SO ${so} mm, IS (nu = ${d.nu}) ${is} mm, barycenter ${bary} mm ` +
          `(SO ${Number(gain).toPrecision(3)} % below the barycenter)`);
}

// The map's value under the pointer (the nearest node inside the polygon).
function readout(event) {
  const f = state.polygonFrame, map = state.map, out = document.getElementById("polygon-readout");
  if (!f || !map) { out.textContent = ""; return; }
  const svg = document.getElementById("polygon-view"), box = svg.getBoundingClientRect();
  const l1 = f.X0 + (event.clientX - box.left - f.m.l) / f.s, l2 = f.Y1 - (event.clientY - box.top - f.m.t) / f.s;
  const nx = map.lam1.length, ny = map.lam2.length;
  const i = Math.round((l1 - map.lam1[0]) / (map.lam1[nx - 1] - map.lam1[0]) * (nx - 1));
  const j = Math.round((l2 - map.lam2[0]) / (map.lam2[ny - 1] - map.lam2[0]) * (ny - 1));
  const v = i >= 0 && i < nx && j >= 0 && j < ny ? map.directional_displacement[j][i] : null;
  out.textContent = v === null ? "" : `λ = (${short(l1)}, ${short(l2)}) N: dᵀdp ${Number(v * MM).toPrecision(6)} mm`;
}

// The tensions as bars from 0, against each cable's limits: the page's (dashed) and, where they
// differ, the robot's own (grey); the axis holds every bar, negative or above t_max included.
function drawTensions(d, lo, hi) {
  const svg = document.getElementById("tension-view");
  const [W, H] = svgSize(svg);
  svg.replaceChildren();
  svg.setAttribute("viewBox", `0 0 ${W} ${H}`);
  const m = { l: 58, r: 14, t: 26, b: 62 }, pw = W - m.l - m.r, ph = H - m.t - m.b;
  const t = d.tensions, n = t.length;
  const own = d.t_min.some((v, i) => v !== d.robot_t_min[i]) || d.t_max.some((v, i) => v !== d.robot_t_max[i]);
  const all = [0, ...t, ...d.t_min, ...d.t_max, ...(own ? [...d.robot_t_min, ...d.robot_t_max] : [])];
  let y0 = Math.min(...all), y1 = Math.max(...all);
  const pad = 0.06 * (y1 - y0 || 1);
  y0 -= y0 < 0 ? pad : 0; y1 += pad;
  const Y = v => m.t + (y1 - v) / (y1 - y0) * ph, band = pw / n, X = i => m.l + (i + 0.5) * band;
  svg.append(node("text", { x: W / 2, y: 16, "text-anchor": "middle", class: "title" }, "tensions"));
  const axes = node("g");
  axisTicks(axes, niceTicks(y0, y1, 6), Y, false, [m.l, m.l + pw]);
  axes.append(node("rect", { x: m.l, y: m.t, width: pw, height: ph, class: "frame" }));
  axes.append(node("line", { x1: m.l, x2: m.l + pw, y1: Y(0), y2: Y(0), class: "zero" }));
  axes.append(node("text", { x: 14, y: m.t + ph / 2, "text-anchor": "middle", class: "label",
                             transform: `rotate(-90 14 ${m.t + ph / 2})` }, "tension (N)"));
  axes.append(node("text", { x: m.l + pw / 2, y: m.t + ph + 32, "text-anchor": "middle", class: "label" }, "cable"));
  svg.append(axes);
  const bars = node("g", { id: "tension-bars" });
  t.forEach((v, i) => {
    const beyond = v < d.t_min[i] - 1e-9 || v > d.t_max[i] + 1e-9 ||
      (own && (v < d.robot_t_min[i] - 1e-9 || v > d.robot_t_max[i] + 1e-9));
    bars.append(node("rect", { x: X(i) - 0.3 * band, width: 0.6 * band, y: Math.min(Y(v), Y(0)),
                               height: Math.abs(Y(v) - Y(0)), fill: colour(v, lo, hi),
                               class: beyond ? "beyond" : "", "data-value": String(v) }));
    bars.append(node("text", { x: X(i), y: m.t + ph + 14, "text-anchor": "middle", class: "tick" }, String(i + 1)));
    const limit = (value, cls) => bars.append(node("line", { x1: X(i) - 0.42 * band, x2: X(i) + 0.42 * band,
                                                            y1: Y(value), y2: Y(value), class: cls }));
    if (d.robot_t_min[i] !== d.t_min[i]) limit(d.robot_t_min[i], "own");  // where the page changed them
    if (d.robot_t_max[i] !== d.t_max[i]) limit(d.robot_t_max[i], "own");
    limit(d.t_min[i], "limit"); limit(d.t_max[i], "limit");
  });
  svg.append(bars);
  const legend = node("g", { transform: `translate(${m.l}, ${H - 12})` });
  legend.append(node("line", { x1: 0, x2: 22, y1: -4, y2: -4, class: "limit" }));
  legend.append(node("text", { x: 27, y: 0, class: "tick" }, "t_min, t_max (the page's)"));
  if (own) {
    legend.append(node("line", { x1: 190, x2: 212, y1: -4, y2: -4, class: "own" }));
    legend.append(node("text", { x: 217, y: 0, class: "tick" }, "the robot's own"));
  }
  legend.append(node("rect", { x: own ? 330 : 190, y: -9, width: 10, height: 10, fill: "none", class: "beyond" }));
  legend.append(node("text", { x: own ? 345 : 205, y: 0, class: "tick" }, "beyond a limit"));
  svg.append(legend);
}

async function draw(d) {
  const status = document.getElementById("status");
  status.textContent = d.status === "beyond_robot_limits" ? "beyond the robot's limits" : d.status;
  status.className = "status " + (d.status === "ok" ? "ok" : "bad");
  document.getElementById("message").textContent = d.message || "";
  const notes = [];
  if (d.outside_frame) notes.push(d.outside_frame);
  document.getElementById("notes").replaceChildren(...notes.map(text => el("li", {}, [text])));
  const lo = Math.min(...d.t_min), hi = Math.max(...d.t_max);
  const job = drawRobot(d, lo, hi);
  drawPolygon(d);
  drawTensions(d, lo, hi);
  const [tmin, tmax] = distinctTexts([Math.min(...d.tensions), Math.max(...d.tensions)], 4);
  caption("tension-caption", `by ${d.method}${d.method === "sotda" ? ` (nu = ${d.nu})` : ""}, ${tmin} to ${tmax} N`);
  const body = document.querySelector("#tension-table tbody");
  body.replaceChildren(...d.tensions.map((t, i) => el("tr", {}, [
    el("td", {}, [String(i + 1)]),
    el("td", { id: `tension-${i + 1}`, "data-value": String(t) }, [t.toFixed(3)]),
    el("td", {}, [d.lengths[i].toFixed(4)])])));
  await job;
}

async function start() {
  const info = await (await fetch("/api/robot")).json();
  state.info = info;
  document.getElementById("robot-name").textContent =
    `${info.name} (${info.n_cables} cables, ${info.motion_pattern}, redundancy ${info.redundancy})`;
  const pose = document.getElementById("pose-controls");
  info.coordinates.forEach((name, k) => {
    const [lo, hi] = info.coordinate_ranges[k];
    const unit = "xyz".includes(name) ? "m" : "rad";
    slider(pose, `pose-${k}`, `${name} (${unit})`, lo, hi, (hi - lo) / 500, info.home_pose[k], changed);
  });
  const wrench = document.getElementById("wrench-controls");
  info.wrench_names.forEach((name, k) => {
    const span = name.startsWith("f") ? 100 : 10;
    slider(wrench, `wrench-${k}`, `${name} (${name.startsWith("f") ? "N" : "N m"})`, -span, span, span / 200, 0, changed);
  });
  limitTable(info, changed);
  const method = document.getElementById("method");
  for (const m of info.methods) method.append(el("option", { value: m }, [m]));
  method.addEventListener("change", changed);
  slider(document.getElementById("method-controls"), "nu", "nu", 0, 1, 0.01, 0, changed);
  document.getElementById("polygon-view").addEventListener("mousemove", readout);
  window.addEventListener("resize", () => { if (window.cdprLast) draw(window.cdprLast); });
  changed();
}

start();
