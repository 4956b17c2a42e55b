// mogaslam dashboard charts, drawn in the browser with uPlot (vendored: /static/uplot.iife.min.js) from the JSON
// the API serves. Drag a rectangle to zoom, double-click to zoom out; a refresh keeps the zoom.
"use strict";

const POINT_CLASSES = [  // the pool's members, drawn as three point series
  { label: "Pareto front (rank 0)", colour: "#c0392b", has: (m) => m.nondominated && !(m.violation > 0) },
  { label: "dominated", colour: "#2d7dd2", has: (m) => !m.nondominated && !(m.violation > 0) },
  { label: "infeasible", colour: "#b0b0b0", has: (m) => m.violation > 0 },
];
const STUDY_COLOURS = ["#c0392b", "#2d7dd2", "#3c9d5d", "#8e44ad", "#e67e22", "#16a085", "#7f8c8d", "#d35400"];
const HOVER_PX = 14;  // a point within this distance of the pointer is the one hovered
const WHOLE_STEPS = [1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000];  // axis ticks for counts (no 50.2 corners)

const cell = (v) => v === null || v === undefined ? "–" : typeof v === "number" && !Number.isInteger(v) ? v.toPrecision(4) : String(v);
const escape = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));

/** A scale's range with a margin on both sides, so no point sits on an axis (uPlot's own x range is min..max). */
function padded(u, min, max) {
  if (min === null || max === null) return [min, max];
  const margin = max > min ? 0.06 * (max - min) : Math.abs(min) * 0.1 || 1;
  return [min - margin, max + margin];
}

/** A chart that keeps the user's zoom across refreshes: setData resets the scales only while not zoomed. */
class ZoomableChart {
  constructor(box, options) {
    this.zoomed = false;
    const hooks = { setSelect: [(u) => { if (u.select.width > 0) this.zoomed = true; }] };
    const { data, cursor, ...rest } = options;
    this.plot = new uPlot({ ...rest, width: Math.max(box.clientWidth, 320), hooks,
      cursor: { drag: { x: true, y: true, uni: 30 }, points: { show: false }, ...(cursor || {}) } }, data, box);
    this.plot.over.addEventListener("dblclick", () => { this.zoomed = false; });
    this.resize = () => this.plot.setSize({ width: Math.max(box.clientWidth, 320), height: options.height });
    window.addEventListener("resize", this.resize);
  }
  update(data) { this.plot.setData(data, !this.zoomed); }
  destroy() { window.removeEventListener("resize", this.resize); this.plot.destroy(); }
}

/** The pool of one generation in two objectives: hover shows a member, a click opens its map. */
class ParetoView {
  constructor(box, onPick) {
    this.box = box;
    this.onPick = onPick;
    this.axes = null;
    this.chart = null;
    this.members = [];
  }

  show(record) {
    this.record = record;
    const names = record.members.find((m) => m.objectives) ? Object.keys(record.members.find((m) => m.objectives).objectives) : [];
    if (!names.length) { this.box.innerHTML = `<p class="muted">no member of generation ${record.generation} succeeded: nothing to draw</p>`; return; }
    if (names.length < 2) { this.box.innerHTML = `<p class="muted">one objective: no trade-off to draw</p>`; return; }
    if (!this.axes || !names.includes(this.axes[0]) || !names.includes(this.axes[1])) this.axes = [names[0], names[1]];
    if (!this.chart) this.build(names);
    this.chart.update(this.data());
  }

  build(names) {
    const [x, y] = this.axes;
    const choose = (id, chosen) => `<select id="${id}">${names.map((n) => `<option${n === chosen ? " selected" : ""}>${escape(n)}</option>`).join("")}</select>`;
    this.box.innerHTML = `<div class="chartctl">x ${choose("pareto-x", x)} y ${choose("pareto-y", y)}
      <span class="muted">drag to zoom, double-click to zoom out, click a point for its map</span></div>
      <div class="chart" id="pareto-chart"><div class="tip" id="pareto-tip" hidden></div></div>`;
    for (const [i, id] of ["pareto-x", "pareto-y"].entries()) {
      this.box.querySelector(`#${id}`).onchange = (e) => { this.axes[i] = e.target.value; this.rebuild(names); };
    }
    const area = this.box.querySelector("#pareto-chart");
    const whole = (name) => this.record.members.every((m) => !m.objectives || Number.isInteger(m.objectives[name]));
    const axis = (name) => whole(name) ? { label: name, incrs: WHOLE_STEPS } : { label: name };
    this.chart = new ZoomableChart(area, {
      height: 340, data: [[], ...POINT_CLASSES.map(() => [])],
      scales: { x: { time: false, range: padded }, y: { range: padded } },
      axes: [axis(x), axis(y)],
      series: [{ label: x }, ...POINT_CLASSES.map((c) => ({ label: c.label, stroke: c.colour, paths: () => null,
        points: { show: true, size: 9, fill: c.colour, stroke: c.colour } }))],
      legend: { live: false },
    });
    const over = this.chart.plot.over, tip = area.querySelector("#pareto-tip");
    over.addEventListener("mousemove", (e) => this.hover(e, tip));
    over.addEventListener("mouseleave", () => { tip.hidden = true; });
    over.addEventListener("click", (e) => { const m = this.nearest(e); if (m) this.onPick(m.candidate, this.record.generation); });
  }

  rebuild(names) { this.chart.destroy(); this.chart = null; this.build(names); this.chart.update(this.data()); }

  data() {
    const [x, y] = this.axes;
    // uPlot wants ascending x shared by every series: one column per member, a value only in its class's series
    this.members = this.record.members.filter((m) => m.objectives).sort((a, b) => a.objectives[x] - b.objectives[x]);
    return [this.members.map((m) => m.objectives[x]), ...POINT_CLASSES.map((c) => this.members.map((m) => c.has(m) ? m.objectives[y] : null))];
  }

  /** Members by their distance to the pointer (CSS px), nearest first, those within HOVER_PX only. */
  near(e) {
    const u = this.chart.plot, rect = u.over.getBoundingClientRect();
    const px = e.clientX - rect.left, py = e.clientY - rect.top, [x, y] = this.axes;
    return this.members.map((m) => [Math.hypot(u.valToPos(m.objectives[x], "x") - px, u.valToPos(m.objectives[y], "y") - py), m])
      .filter(([d]) => d <= HOVER_PX).sort((a, b) => a[0] - b[0] || a[1].place - b[1].place);
  }

  nearest(e) { const found = this.near(e); return found.length ? found[0][1] : null; }

  hover(e, tip) {
    const found = this.near(e), m = found.length ? found[0][1] : null;
    const [x, y] = this.axes;
    const same = found.slice(1).map(([, o]) => o).filter((o) => o.objectives[x] === m.objectives[x] && o.objectives[y] === m.objectives[y]);
    if (!m) { tip.hidden = true; this.chart.plot.over.style.cursor = ""; return; }
    this.chart.plot.over.style.cursor = "pointer";
    const std = m.objectives_std || {};
    tip.innerHTML = `<b>candidate #${m.candidate}</b> <span class="muted">place ${m.place}${m.nondominated ? ", rank 0" : ""}${m.violation > 0 ? ", infeasible" : ""}</span><br>` +
      Object.entries(m.params).map(([k, v]) => `${escape(k)} = ${cell(v)}`).join("<br>") + "<hr>" +
      Object.entries(m.objectives).map(([k, v]) => `${escape(k)} ${cell(v)}${k in std ? ` ± ${cell(std[k])}` : ""}`).join("<br>") +
      (same.length ? `<hr><span class="muted">also at this point: ${same.map((o) => `#${o.candidate}`).join(", ")}</span>` : "");
    const area = tip.parentElement.getBoundingClientRect();
    tip.style.left = `${Math.min(e.clientX - area.left + 14, area.width - 230)}px`;
    tip.style.top = `${e.clientY - area.top + 14}px`;
    tip.hidden = false;
  }
}

/** Several studies' curves on one chart: a value per generation and study (the thesis's DC vs DR vs SF). */
class CurvesView {
  constructor(box, label) { this.box = box; this.label = label; this.chart = null; this.key = ""; }

  show(studies, valueOf) {
    const longest = Math.max(0, ...studies.map((s) => s.generations.length));
    const data = [[...Array(longest).keys()], ...studies.map((s) => [...Array(longest).keys()].map((g) => {
      const v = s.generations[g] ? valueOf(s.generations[g]) : null;
      return v === undefined ? null : v;
    }))];
    const key = studies.map((s) => s.id).join(",") + this.label;
    if (this.chart && this.key !== key) { this.chart.destroy(); this.chart = null; }
    if (!this.chart) {
      this.key = key;
      this.box.innerHTML = "";
      this.chart = new ZoomableChart(this.box, {
        height: 300, data, scales: { x: { time: false } }, axes: [{ label: "generation", incrs: WHOLE_STEPS }, { label: this.label }],
        series: [{ label: "generation" }, ...studies.map((s, i) => ({ label: `${s.name} (${s.ranking.toUpperCase()})`,
          stroke: STUDY_COLOURS[i % STUDY_COLOURS.length], width: 2, points: { show: false } }))],
        cursor: { drag: { x: true, y: true, uni: 30 } },
      });
    }
    this.chart.update(data);
  }

  destroy() { if (this.chart) this.chart.destroy(); this.chart = null; }
}

window.mogaslamCharts = { ParetoView, CurvesView, STUDY_COLOURS };
