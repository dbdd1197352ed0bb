// cdpr explore: the page's controls call POST /api/solve and redraw the three views with the
// answer. One request at a time: changes made while one is in flight are sent once it returns
// (the latest state only). window.cdprTimings holds the time from each change to its redrawn
// views (ms), which the browser test reads.
"use strict";

// mapKey: the inputs of the d^T dp map last drawn (pose, wrench, limits): when a change leaves them
// alone (nu, method), the map is not asked for again and its arrays are reused as they are, so
// that plotly does not recompute the heatmap.
const state = { info: null, pending: false, queued: null, changedAt: null, mapKey: null, map: null };
window.cdprTimings = [];
window.cdprLast = null;         // the last answer drawn, and the request it answered
window.cdprLastRequest = null;
window.cdprBusy = () => state.pending || Boolean(state.queued);

function el(tag, attrs = {}, children = []) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  for (const c of children) e.append(c);
  return e;
}

// A slider with a number field beside it, kept in step; calls onChange on every input.
function slider(parent, id, name, min, max, step, value, onChange) {
  const range = el("input", { id, type: "range", min, max, step, value });
  const number = el("input", { id: id + "-value", type: "number", min, max, step, value });
  range.addEventListener("input", () => { number.value = range.value; onChange(); });
  number.addEventListener("change", () => { range.value = number.value; onChange(); });
  const label = el("label", { class: "slider" }, [el("span", { class: "name" }, [name]), range, number]);
  parent.append(label);
  return number;
}

function values(prefix, count) {
  const out = [];
  for (let k = 0; k < count; k++) out.push(parseFloat(document.getElementById(`${prefix}-${k}-value`).value));
  return out;
}

function request() {
  const info = state.info;
  const tmin = parseFloat(document.getElementById("t_min-value").value);
  const tmax = parseFloat(document.getElementById("t_max-value").value);
  const body = {
    pose: values("pose", info.dof), wrench: values("wrench", info.dof),
    t_min: tmin, t_max: tmax, method: document.getElementById("method").value,
    nu: parseFloat(document.getElementById("nu-value").value),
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
        if (body.map) { state.map = data.polygon.map; state.mapKey = key; } else { data.polygon.map = state.map; }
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

function colour(t, lo, hi) {
  // plasma-like ramp from dark blue (t_min) through red to yellow (t_max)
  const s = Math.max(0, Math.min(1, (t - lo) / Math.max(hi - lo, 1e-9)));
  const stops = [[13, 8, 135], [156, 23, 158], [237, 121, 83], [240, 249, 33]];
  const x = s * (stops.length - 1), i = Math.min(Math.floor(x), stops.length - 2), f = x - i;
  const c = stops[i].map((v, k) => Math.round(v + f * (stops[i + 1][k] - v)));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

async function draw(d) {
  const info = state.info;
  const status = document.getElementById("status");
  status.textContent = d.status;
  status.className = "status " + (d.status === "ok" ? "ok" : "bad");
  document.getElementById("message").textContent = d.message || "";
  const lo = Math.min(...d.t_min), hi = Math.max(...d.t_max);
  // 3-D robot: every cable in one trace (segments between nulls, coloured by tension), the exit
  // points, the platform (one trace each: few traces redraw fast)
  const cx = [], cy = [], cz = [], cc = [];
  d.exit_points.forEach((a, i) => {
    const b = d.anchors[i], t = d.tensions[i];
    cx.push(a[0], b[0], null); cy.push(a[1], b[1], null); cz.push(a[2], b[2], null); cc.push(t, t, t);
  });
  const scale = [[0, "rgb(13,8,135)"], [0.33, "rgb(156,23,158)"], [0.67, "rgb(237,121,83)"], [1, "rgb(240,249,33)"]];
  const traces = [
    { type: "scatter3d", mode: "lines", name: "cables", x: cx, y: cy, z: cz, hoverinfo: "none",
      line: { width: 6, color: cc, cmin: lo, cmax: hi, colorscale: scale,
              colorbar: { title: { text: "tension (N)" }, thickness: 14 } } },
    { type: "scatter3d", mode: "markers+text", name: "exit points", x: d.exit_points.map(p => p[0]),
      y: d.exit_points.map(p => p[1]), z: d.exit_points.map(p => p[2]),
      text: d.exit_points.map((_, i) => String(i + 1)), marker: { size: 4, color: "black", symbol: "diamond" } },
    { type: "scatter3d", mode: "lines+markers", name: "platform", x: d.platform.map(p => p[0]),
      y: d.platform.map(p => p[1]), z: d.platform.map(p => p[2]),
      line: { color: "#1f77b4", width: 4 }, marker: { size: 3, color: "#1f77b4" } },
  ];
  const f = info.frame;
  const scene = { aspectmode: "data", camera: { eye: { x: 0.35, y: -1.9, z: 0.55 } },
                  xaxis: { title: { text: "x (m)" } }, yaxis: { title: { text: "y (m)" } }, zaxis: { title: { text: "z (m)" } } };
  const jobs = [Plotly.react("robot-view", traces, { margin: { l: 0, r: 0, t: 30, b: 0 }, scene, uirevision: "keep",
                                                     title: { text: `${info.name}: cables coloured by tension`, font: { size: 13 } },
                                                     legend: { x: 0, y: 1 } })];
  // the feasible polygon (redundancy 2) with the d^T dp map and the three points
  const p = d.polygon;
  if (p && p.vertices.length) {
    const ring = [...p.vertices, p.vertices[0]];
    const poly = [];
    if (p.map) poly.push({ type: "heatmap", x: p.map.lam1, y: p.map.lam2, z: p.map.values_mm, colorscale: "Viridis",
                           colorbar: { title: { text: "dᵀdp (mm)" }, thickness: 14 }, hoverongaps: false });
    poly.push({ type: "scatter", mode: "lines", x: ring.map(v => v[0]), y: ring.map(v => v[1]), name: "polygon",
                line: { color: "black" } });
    poly.push({ type: "scatter", mode: "markers", x: [p.barycenter[0]], y: [p.barycenter[1]], name: "barycenter",
                marker: { symbol: "square", size: 11, color: "white", line: { color: "black", width: 1 } } });
    poly.push({ type: "scatter", mode: "markers", x: [p.so[0]], y: [p.so[1]], name: "SO",
                marker: { symbol: "star", size: 15, color: "red", line: { color: "black", width: 1 } } });
    poly.push({ type: "scatter", mode: "markers", x: [p.is[0]], y: [p.is[1]], name: `IS (nu = ${d.nu})`,
                marker: { size: 10, color: "orange", line: { color: "black", width: 1 } } });
    // numbers that change with every update go in the caption, not the plot's layout (a layout
    // change redraws the whole plot)
    caption("polygon-caption", `dᵀdp: SO ${p.dpd_so_mm.toFixed(3)} mm, IS (nu = ${d.nu}) ${p.dpd_is_mm.toFixed(3)} mm, ` +
            `barycenter ${p.dpd_bary_mm.toFixed(3)} mm`);
    jobs.push(Plotly.react("polygon-view", poly, {
      title: { text: "feasible polygon, dᵀdp map", font: { size: 12 } }, uirevision: "keep",
      xaxis: { title: { text: "λ1 (N)" } }, yaxis: { title: { text: "λ2 (N)" }, scaleanchor: "x" },
      margin: { t: 40 }, legend: { orientation: "h", y: -0.25 } }));
  } else {
    const why = info.redundancy !== 2 ? `redundancy ${info.redundancy}: no polygon to draw` :
      (p ? `no feasible polygon (${p.message || p.status})` : "");
    caption("polygon-caption", why);
    jobs.push(Plotly.react("polygon-view", [], { title: { text: "feasible polygon", font: { size: 12 } },
                                                 xaxis: { visible: false }, yaxis: { visible: false } }));
  }
  // tensions against their limits
  const names = d.tensions.map((_, i) => String(i + 1));
  jobs.push(Plotly.react("tension-view", [{ type: "bar", x: names, y: d.tensions, name: "tension",
                                            marker: { color: d.tensions.map(t => colour(t, lo, hi)) } }], {
    title: { text: "tensions", font: { size: 12 } }, uirevision: "keep",
    xaxis: { title: { text: "cable" } }, yaxis: { title: { text: "tension (N)" }, range: [0, hi * 1.1] },
    shapes: [{ type: "line", xref: "paper", x0: 0, x1: 1, y0: lo, y1: lo, line: { dash: "dash", width: 1 } },
             { type: "line", xref: "paper", x0: 0, x1: 1, y0: hi, y1: hi, line: { dash: "dash", width: 1 } }],
    annotations: [{ xref: "paper", x: 1, y: lo, text: `t_min ${lo} N`, showarrow: false, yanchor: "bottom", xanchor: "right" },
                  { xref: "paper", x: 1, y: hi, text: `t_max ${hi} N`, showarrow: false, yanchor: "bottom", xanchor: "right" }],
    margin: { t: 40 } }));
  caption("tension-caption", `by ${d.method}${d.method === "sotda" ? ` (nu = ${d.nu})` : ""}, ` +
          `${Math.min(...d.tensions).toFixed(1)} to ${Math.max(...d.tensions).toFixed(1)} N`);
  const body = document.querySelector("#tension-table tbody");
  body.replaceChildren(...d.tensions.map((t, i) => el("tr", {}, [
    el("td", {}, [String(i + 1)]),
    el("td", { id: `tension-${i + 1}`, "data-value": String(t) }, [t.toFixed(3)]),
    el("td", {}, [d.lengths[i].toFixed(4)])])));
  await Promise.all(jobs);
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
  const limits = document.getElementById("limit-controls");
  const top = Math.max(...info.t_max);
  slider(limits, "t_min", "t_min (N)", 0, top, 1, Math.min(...info.t_min), changed);
  slider(limits, "t_max", "t_max (N)", 0, 2 * top, 1, top, changed);
  const method = document.getElementById("method");
  for (const m of info.methods) method.append(el("option", { value: m }, [m]));
  method.addEventListener("change", changed);
  const nu = document.getElementById("nu"), nuValue = document.getElementById("nu-value");
  nu.addEventListener("input", () => { nuValue.value = nu.value; changed(); });
  nuValue.addEventListener("change", () => { nu.value = nuValue.value; changed(); });
  changed();
}

start();
