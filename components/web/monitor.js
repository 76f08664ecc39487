// iterum monitor --web: draws the "status" and "curve" server-sent events of /events
// (components/web_monitor.cpp) into the node table, the progress bar and two uPlot charts.
// The charts' elements carry what they show in data-* attributes (data-trials, data-trial,
// data-points), which the browser test reads (tests/integration/web_monitor_in_browser.sh).
"use strict";

const $ = (id) => document.getElementById(id);
const charts = { trials: null, error: null };
let unit = "";

function fmt(x, digits = 4) {
  return x === null || x === undefined ? "-" : Number(x).toPrecision(digits);
}

function cell(row, text, cls) {
  const td = document.createElement("td");
  td.textContent = text;
  if (cls) td.className = cls;
  row.appendChild(td);
}

function drawNodes(nodes) {
  const body = $("nodes").tBodies[0];
  body.replaceChildren();
  if (!nodes.length) {
    const tr = body.insertRow();
    cell(tr, "no node seen on this domain yet");
    tr.cells[0].colSpan = 11;
    return;
  }
  for (const n of nodes) {
    const tr = body.insertRow();
    tr.dataset.role = n.role;
    tr.dataset.state = n.state;
    cell(tr, n.role);
    cell(tr, n.host);
    cell(tr, n.pid, "num");
    cell(tr, n.state);
    cell(tr, `${n.trial}/${n.trials}`, "num");
    cell(tr, n.samples_per_trial ? `${n.step}/${n.samples_per_trial}` : "-", "num");
    cell(tr, n.e_max === null ? "-" : `${fmt(n.e_max)} / ${fmt(n.e_rms)} ${n.unit}`, "num");
    cell(tr, n.role === "plant" ? n.held : "-", "num");
    cell(tr, n.dropped, "num");
    cell(tr, `${Math.round(n.seen_s)} s`, "num");
    cell(tr, n.message, "message");
  }
}

function drawProgress(p) {
  if (!p) {
    $("progress-text").textContent = "no run in progress";
    return;
  }
  const done = Math.min(1, (p.trial - 1 + p.fraction) / Math.max(1, p.trials));
  $("progress").value = done;
  $("progress-text").textContent =
    `trial ${p.trial}/${p.trials}, ${Math.round(100 * p.fraction)} % of it (${p.role}); run ${Math.round(100 * done)} % done`;
}

function chartWidth(el) {
  return Math.max(320, el.clientWidth || 600);
}

// A new chart, in place of what el held.
function makeChart(el, opts, data) {
  el.replaceChildren();
  return new uPlot({ width: chartWidth(el), height: 300, ...opts }, data, el);
}

let trials = null;  // the newest "trials" event

function drawTrials() {
  const el = $("trials-chart");
  if (!trials || !trials.trial.length) return;
  // A log scale cannot show 0: such a trial's point is left out.
  const positive = (v) => (v === null || v <= 0 ? null : v);
  const data = [trials.trial, trials.e_max.map(positive), trials.e_rms.map(positive)];
  if (!charts.trials || charts.trials.unit !== unit) {
    charts.trials = makeChart(el, {
      scales: { x: { time: false }, y: { distr: 3 } },
      series: [
        { label: "trial" },
        { label: `e_MAX (${unit})`, stroke: "#c0392b", width: 2, points: { show: true } },
        { label: `e_RMS (${unit})`, stroke: "#2471a3", width: 2, points: { show: true } },
      ],
      axes: [{ label: "trial" }, { label: `error (${unit})`, size: 70 }],
    }, data);
    charts.trials.unit = unit;
  } else {
    charts.trials.setData(data);
  }
  $("trials-title").textContent = "e_MAX and e_RMS per trial" +
    (trials.every > 1 ? ` (1 in ${trials.every} of ${trials.count} trials, and the last)` : "");
  el.dataset.trials = trials.trial.length;
}

function drawError(c) {
  const el = $("error-chart");
  $("error-title").textContent = `e(t) of trial ${c.trial} (${c.samples} samples${c.t.length < c.samples ? `, ${c.t.length} drawn: min and max of each run` : ""})`;
  const data = [c.t, c.e];
  if (!charts.error || charts.error.unit !== c.unit || charts.error.x !== c.x) {
    charts.error = makeChart(el, {
      scales: { x: { time: false } },
      series: [{ label: c.x }, { label: `e (${c.unit})`, stroke: "#117a65", width: 1 }],
      axes: [{ label: c.x }, { label: `e = x_d - x (${c.unit})`, size: 70 }],
    }, data);
    charts.error.unit = c.unit;
    charts.error.x = c.x;
  } else {
    charts.error.setData(data);
  }
  el.dataset.trial = c.trial;
  el.dataset.points = c.t.length;
}

function onStatus(s) {
  $("where").textContent = `- domain ${s.domain}` + (s.run !== "0" ? `, run ${s.run}` : "");
  drawNodes(s.nodes);
  drawProgress(s.progress);
  if (s.unit !== unit) {
    unit = s.unit;
    drawTrials();  // its axis names the unit
  }
}

const events = new EventSource("/events");
events.addEventListener("open", () => {
  $("link").textContent = "live";
  $("link").className = "up";
});
events.addEventListener("error", () => {
  $("link").textContent = "disconnected, retrying...";
  $("link").className = "";
});
events.addEventListener("status", (e) => onStatus(JSON.parse(e.data)));
events.addEventListener("trials", (e) => {
  trials = JSON.parse(e.data);
  drawTrials();
});
events.addEventListener("curve", (e) => drawError(JSON.parse(e.data)));
window.addEventListener("resize", () => {
  for (const id of ["trials-chart", "error-chart"]) {
    const u = charts[id === "trials-chart" ? "trials" : "error"];
    if (u) u.setSize({ width: chartWidth($(id)), height: 300 });
  }
});
