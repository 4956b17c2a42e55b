// mogaslam dashboard: no build step, no CDN. Hash routes: #/ (studies) and #/studies/<id> (one study, live).
"use strict";
const app = document.getElementById("app");
const POLL_MS = 2000;
let timer = null, state = { sort: { key: "place", asc: true }, selected: null, lastDone: -1 };

const api = async (path) => {
  const r = await fetch(path);
  if (!r.ok) throw new Error(`${path}: ${r.status}`);
  return r.json();
};
const esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c]));
const fmt = (v, k) => v === null || v === undefined ? "–" : (String(k).startsWith("eta") ? Number(v).toFixed(5)
  : typeof v === "number" && !Number.isInteger(v) ? Number(v).toPrecision(3) : String(v));
const eta = (s) => s === null ? "–" : `${Math.floor(s / 60)}m${String(Math.floor(s % 60)).padStart(2, "0")}s`;

async function studiesPage() {
  const studies = await api("/studies");
  const rows = await Promise.all(studies.map((s) => api(`/studies/${s.id}`)));
  const chosen = state.compare = new Set([...(state.compare || [])].filter((id) => rows.some((s) => s.id === id)));
  app.innerHTML = `<h1>Studies</h1>` + (rows.length === 0 ? `<p class="muted">No study yet: <code>mogaslam submit examples/demo.yaml</code></p>` :
    `<p><button id="compare" ${chosen.size < 2 ? "disabled" : ""}>compare ${chosen.size} selected</button>
     <span class="muted">tick two or more studies to see their curves on one chart</span></p>
    <table id="studies"><thead><tr><th></th><th>study</th><th>status</th><th>setup</th><th>ranking</th><th>generation</th>
     <th>evaluations</th><th>eval/s</th><th>ETA</th></tr></thead><tbody>` +
    rows.map((s) => `<tr data-id="${s.id}"><td><input type="checkbox" class="pick" data-id="${s.id}" ${chosen.has(s.id) ? "checked" : ""}
      aria-label="compare ${esc(s.name)}"></td><td><a href="#/studies/${s.id}">${esc(s.name)}</a> <span class="muted">${s.id}</span></td>
      <td><span class="status ${s.status}">${s.status}</span></td><td>${s.spec.setup}</td><td>${s.spec.ranking.toUpperCase()}</td>
      <td>${s.generations_done}/${s.generations}</td><td>${s.evaluations.done}/${s.evaluations.expected}</td>
      <td>${s.throughput_per_s.toFixed(1)}</td><td>${eta(s.eta_s)}</td></tr>`).join("") + `</tbody></table>`);
  app.querySelectorAll("#studies tbody tr").forEach((tr) => tr.onclick = () => location.hash = `#/studies/${tr.dataset.id}`);
  app.querySelectorAll("#studies .pick").forEach((box) => box.onclick = (e) => {
    e.stopPropagation();  // ticking is not opening
    if (box.checked) chosen.add(box.dataset.id); else chosen.delete(box.dataset.id);
    const button = document.getElementById("compare");
    button.disabled = chosen.size < 2;
    button.textContent = `compare ${chosen.size} selected`;
  });
  const button = document.getElementById("compare");
  if (button) button.onclick = () => { location.hash = `#/compare/${[...chosen].join(",")}`; };
}

async function comparePage(ids) {
  // several studies side by side: hypervolume and the fittest's objective per generation, one curve per study
  const { CurvesView, STUDY_COLOURS } = window.mogaslamCharts;
  const studies = await Promise.all(ids.map(async (id) => {
    const s = await api(`/studies/${id}`);
    const generations = await api(`/studies/${id}/generations`);
    const last = generations.length ? await api(`/studies/${id}/generations/${generations.length - 1}`) : null;
    return { id, name: s.name, ranking: s.spec.ranking, setup: s.spec.setup, seed: s.spec.seed, status: s.status,
      objectives: s.spec.objectives, generations, reference: last ? JSON.stringify(last.hypervolume_reference) : null, done: s.generations_done, total: s.generations };
  }));
  const objectives = [...new Set(studies.flatMap((s) => s.objectives))];
  if (state.page !== `compare:${ids}`) {
    dropCharts();
    state = { ...state, page: `compare:${ids}`, id: null, objective: objectives[0] };
    app.innerHTML = `<p><a href="#/">← studies</a></p><h1>Comparing ${studies.length} studies</h1>
      <div id="comparetable"></div><p id="hvnote" class="muted"></p>
      <h2>Hypervolume over generations <span class="muted">(higher is better; drag to zoom)</span></h2><div class="chart" id="hvchart"></div>
      <h2>Fittest candidate's <select id="objective">${objectives.map((o) => `<option>${esc(o)}</option>`).join("")}</select>
        over generations <span class="muted">(lower is better)</span></h2><div class="chart" id="fitchart"></div>`;
    state.curves = [new CurvesView(document.getElementById("hvchart"), "hypervolume"), null];
    document.getElementById("objective").onchange = (e) => { state.objective = e.target.value; drawFittest(studies); };
  }
  document.getElementById("comparetable").innerHTML = `<table id="compared"><thead><tr><th>study</th><th>ranking</th><th>setup</th>
    <th>seed</th><th>status</th><th>generations</th><th>last hypervolume</th></tr></thead><tbody>` +
    studies.map((s, i) => `<tr><td><span class="swatch" style="background:${STUDY_COLOURS[i % STUDY_COLOURS.length]}"></span>
      <a href="#/studies/${s.id}">${esc(s.name)}</a> <span class="muted">${s.id}</span></td><td>${s.ranking.toUpperCase()}</td><td>${s.setup}</td>
      <td>${s.seed}</td><td><span class="status ${s.status}">${s.status}</span></td><td>${s.done}/${s.total}</td>
      <td>${fmt(s.generations.length ? s.generations[s.generations.length - 1].hypervolume : null)}</td></tr>`).join("") + `</tbody></table>`;
  const references = new Set(studies.filter((s) => s.reference).map((s) => s.reference));
  document.getElementById("hvnote").textContent = references.size > 1
    ? "These studies measure hypervolume from different reference points (different seeds, setups or worlds): compare each curve's shape, not their heights."
    : "Every study here measures hypervolume from the same reference point, so the heights compare.";
  state.curves[0].show(studies, (g) => g.hypervolume);
  drawFittest(studies);
  if (studies.some((s) => s.status === "running")) timer = setTimeout(route, POLL_MS * 2);
}

function drawFittest(studies) {
  const { CurvesView } = window.mogaslamCharts;
  const objective = state.objective;
  if (!state.curves[1] || state.curves[1].label !== objective) {
    if (state.curves[1]) state.curves[1].destroy();
    state.curves[1] = new CurvesView(document.getElementById("fitchart"), objective);
  }
  state.curves[1].show(studies, (g) => g.fittest && g.fittest.objectives ? g.fittest.objectives[objective] : null);
}

function poolTable(record) {
  const names = record.members.length ? Object.keys(record.members[0].params) : [];
  const objectives = record.members.find((m) => m.objectives) ? Object.keys(record.members.find((m) => m.objectives).objectives) : [];
  const value = (m, key) => key in m.params ? m.params[key] : (m.objectives && key in m.objectives ? m.objectives[key]
    : key === "ate" ? (m.ground_truth ? m.ground_truth.ate_m : null) : m[key]);
  const { key, asc } = state.sort;
  const members = [...record.members].sort((a, b) => {
    const x = value(a, key), y = value(b, key);
    if (x === y) return a.place - b.place;
    if (x === null || x === undefined) return 1;
    if (y === null || y === undefined) return -1;
    return (x < y ? -1 : 1) * (asc ? 1 : -1);
  });
  const raced = record.runs !== null && record.runs !== undefined;  // racing: how many runs each got, who was out
  const cols = ["place", "candidate", "score", ...names, ...objectives, ...(objectives.includes("ate") ? [] : ["ate"]),
    ...(raced ? ["runs"] : []), "survived"];
  // a parameter's name may break after its group ("Mem/ RehearsalSimilarity"): the table fits 1,280 px
  const head = cols.map((c) => `<th data-key="${esc(c)}" class="${c === key ? "sorted" + (asc ? " asc" : "") : ""}">${esc(c).replace("/", "/<wbr>")}</th>`).join("");
  const body = members.map((m) => `<tr data-cid="${m.candidate}" class="${m.nondominated ? "front" : ""} ${m.violation > 0 ? "infeasible" : ""} ${m.candidate === state.selected ? "selected" : ""}"` +
    (m.violation > 0 ? ` title="infeasible: its map misses the coverage constraint by ${Math.round(m.violation * 100)} %"` : "") + ">" +
    cols.map((c) => `<td>${c === "survived" ? (m.survived ? "yes" : "")
      : c === "runs" ? m.runs + (m.eliminated_by !== null && m.eliminated_by !== undefined ? ` (out: #${m.eliminated_by})` : "")
      : c === "ate" ? fmt(value(m, c) === null ? null : value(m, c) * 100) + (value(m, c) === null ? "" : " cm")
      : fmt(value(m, c), c) + (m.objectives_std && m.objectives_std[c] !== undefined ? ` ± ${fmt(m.objectives_std[c], c)}` : "")}</td>`).join("") + `</tr>`).join("");
  return `<table id="pool"><thead><tr>${head}</tr></thead><tbody>${body}</tbody></table>`;
}

function showCandidate(id, cid, generation) {
  state.selected = cid;
  document.querySelectorAll("#pool tr").forEach((tr) => tr.classList.toggle("selected", Number(tr.dataset.cid) === cid));
  const box = document.getElementById("candidate");
  box.innerHTML = `<b>candidate #${cid}</b> <span class="muted">generation ${generation}</span>
    <img alt="map of candidate ${cid}" src="/studies/${id}/candidates/${cid}/map.png?generation=${generation}&t=${Date.now()}">`;
  api(`/studies/${id}/candidates/${cid}`).then((c) => {
    const e = c.evaluations.filter((x) => x.objectives).pop();
    box.insertAdjacentHTML("beforeend", `<p>${Object.entries(c.params).map(([k, v]) => `${esc(k)} = ${fmt(v)}`).join("<br>")}</p>` +
      (e && e.ground_truth ? `<p class="muted">truth: ATE ${(e.ground_truth.ate_m * 100).toFixed(1)} cm, occupied precision ${e.ground_truth.occupied_precision.toFixed(3)}</p>` : ""));
  }).catch(() => {});
}

async function studyPage(id) {
  const s = await api(`/studies/${id}`);
  const p = s.generation_progress;
  const pct = p.total ? Math.round(100 * p.evaluated / p.total) : 0;
  const bar = s.status === "running"
    ? `<span><span class="bar"><span style="width:${pct}%"></span></span> ${p.evaluated}/${p.total} this generation</span>` : "";
  const facts = `<div class="facts" id="facts"><span><span class="status ${s.status}">${s.status}</span></span>
    <span>generation <b id="generation">${s.generation}</b> (${s.generations_done}/${s.generations} done)</span>
    ${bar}
    <span>evaluations <b>${s.evaluations.done}</b>/${s.evaluations.expected}, ${s.evaluations.failed} failed, ${s.evaluations.running} in flight</span>
    <span>${s.throughput_per_s.toFixed(1)} eval/s, ETA ${eta(s.eta_s)}</span>
    <span>setup ${s.spec.setup}, ${s.spec.ranking.toUpperCase()}, population ${s.spec.population}</span>
    <span><a href="/studies/${id}/report?format=md">report</a></span>
    ${s.status === "running" ? `<span><button id="cancel" data-id="${id}">cancel study</button></span>` : ""}</div>
    ${s.status === "failed" ? `<p class="failedbox" id="failedreason"><b>This study failed:</b> ${esc((s.reason || "it stopped early").replace(/\.$/, ""))}.
      Nothing to recommend; every failed attempt is listed below.</p>` : ""}`;
  const changed = s.generations_done !== state.lastDone;
  if (!document.getElementById("facts") || state.id !== id) {
    dropCharts();
    state = { sort: { key: "place", asc: true }, selected: null, lastDone: -1, failed: null, id, compare: state.compare };
    app.innerHTML = `<p><a href="#/">← studies</a></p><h1>${esc(s.name)} <span class="muted">${id}</span></h1><div id="factsbox"></div>
      <p id="notice" class="muted"></p><div id="studybody">
      <h2>Recommended parameters</h2><div id="verifybox"><p class="muted">no generation finished yet</p></div>
      <h2 id="paretotitle">Objective space</h2><div id="paretobox"><p class="muted">no generation finished yet</p></div>
      <h2>Figures <span class="muted">(click one to enlarge)</span></h2><div class="plots" id="plots"></div>
      <h2 id="pooltitle">Pool</h2><div class="split"><div class="pool" id="poolbox"><p class="muted">no generation finished yet</p></div>
      <div id="candidate" class="muted">Click a candidate to see its map.</div></div></div>
      <div id="failuresbox"></div>`;
  }
  if (s.evaluations.failed !== state.failed) {
    state.failed = s.evaluations.failed;
    showFailures(id, s.evaluations.failed);
  }
  document.getElementById("factsbox").innerHTML = facts;
  if (s.status === "failed") {
    document.getElementById("studybody").innerHTML = "";  // no recommendation, chart or figure drawn from nothing
    return;
  }
  if (changed && s.generations_done > 0) {
    state.lastDone = s.generations_done;
    const g = s.generations_done - 1;
    const captions = { fittest: "fittest candidate's objectives over generations", pareto: `generation ${g}: pool, rank 0 in red`,
      hypervolume: "hypervolume over generations", parameters: "parameter values over generations", maps: `default, best and worst maps (generation ${g})` };
    const plots = document.getElementById("plots");
    if (!plots.children.length) {
      plots.innerHTML = Object.keys(captions).map((name) =>
        `<figure><img alt="${name}" id="plot-${name}"><figcaption></figcaption></figure>`).join("");
    }
    for (const [name, caption] of Object.entries(captions)) {
      // swap in the new figure once it has loaded, so the old one stays until then (no flicker)
      const img = document.getElementById(`plot-${name}`), next = new Image();
      // a slower, older response must not replace a newer figure, but any figure beats none (a busy server may
      // answer after the next generation has already been asked for)
      next.onload = () => {
        if (g >= Number(img.dataset.shown ?? -1)) {
          img.dataset.shown = String(g); img.src = next.src; img.nextElementSibling.textContent = caption;
        }
      };
      next.src = `/studies/${id}/plots/${name}.png?t=${Date.now()}`;
    }
    const record = await api(`/studies/${id}/generations/${g}`);
    state.record = record;
    await showVerification(id, record).catch(() => {}); // before the charts: the box's height never moves them
    renderPool(id);
    if (!state.pareto) state.pareto = new window.mogaslamCharts.ParetoView(document.getElementById("paretobox"), (cid, gen) => showCandidate(id, cid, gen));
    document.getElementById("paretotitle").textContent = `Objective space, generation ${record.generation} (the pool: red rank 0, blue dominated, grey infeasible)`;
    state.pareto.show(record);
  }
  if (s.status === "running") timer = setTimeout(() => route(), POLL_MS);
}

async function showVerification(id, record) {
  // the verdict on held-out seeds leads; before a verification, say plainly that there is none
  const box = document.getElementById("verifybox");
  const best = record.members.find((m) => m.candidate === record.best);
  if (!best) { box.innerHTML = `<p class="muted">no successful evaluation to recommend</p>`; return; }
  const params = Object.entries(best.params).map(([k, v]) => `${esc(k)} = ${fmt(v)}`).join(", ");
  const done = (await api(`/studies/${id}/verifications`)).filter((v) => v.status === "finished" && v.candidate === best.candidate);
  const latest = done[done.length - 1];
  box.innerHTML = `<p>#${best.candidate}: ${params}</p>` + (latest
    ? `<p id="verdict"><b>Verified</b> (verification ${esc(latest.id)}, ${latest.seeds.length} held-out seeds, paired):</p><ul>` +
      latest.verdicts.map((w) => `<li>${esc(w.headline)}</li>`).join("") + `</ul>`
    : `<p id="verdict"><b>Not verified.</b> <span class="muted">Its figures are single runs; <code>mogaslam verify ${esc(id)}</code>
       runs it and the defaults on held-out seeds and says whether it is better.</span></p>`);
}

async function showFailures(id, count) {
  const box = document.getElementById("failuresbox");
  if (!count) { box.innerHTML = ""; return; }
  const failures = await api(`/studies/${id}/failures?limit=50`);
  box.innerHTML = `<h2>Failures <span class="muted">(${count} attempt${count === 1 ? "" : "s"}, each retried up to the study's retries; newest first)</span></h2>
    <table id="failures"><thead><tr><th>evaluation</th><th>generation</th><th>candidate</th><th>attempt</th><th>worker</th><th>reason</th></tr></thead><tbody>` +
    failures.map((f) => `<tr><td>${esc(f.key)}</td><td>${f.generation}</td><td>${f.candidate === -1 ? "default" : f.candidate}</td><td>${f.attempt}</td>
      <td>${esc(f.worker ?? "–")}</td><td class="reason">${esc(f.error)}</td></tr>`).join("") + `</tbody></table>`;
}

async function cancelStudy(id) {
  // changes need the API's token (MOGASLAM_API_TOKEN; `mogaslam up` keeps it in ~/.mogaslam/credentials.json);
  // it is kept for this tab only
  const notice = document.getElementById("notice");
  const token = sessionStorage.getItem("mogaslam-token") || prompt("The API token (api_token in ~/.mogaslam/credentials.json):");
  if (!token) return;
  const r = await fetch(`/studies/${id}/cancel`, { method: "POST", headers: { Authorization: `Bearer ${token}` } });
  if (r.status === 401) { sessionStorage.removeItem("mogaslam-token"); notice.textContent = "The token was refused: nothing was cancelled."; return; }
  if (!r.ok) { notice.textContent = `Could not cancel: ${r.status}`; return; }
  sessionStorage.setItem("mogaslam-token", token);
  notice.textContent = "Cancelling: running jobs finish, nothing new starts.";
  route();
}

function enlarge(img) {
  const box = document.getElementById("lightbox");
  box.querySelector("img").src = img.src;
  box.querySelector("figcaption").textContent = img.nextElementSibling ? img.nextElementSibling.textContent : "";
  box.hidden = false;
}

document.addEventListener("click", (e) => {
  if (e.target.id === "cancel") cancelStudy(e.target.dataset.id);
  else if (e.target.matches("#plots img") && e.target.dataset.shown !== undefined) enlarge(e.target);
  else if (e.target.closest("#lightbox")) document.getElementById("lightbox").hidden = true;
});
document.addEventListener("keydown", (e) => { if (e.key === "Escape") document.getElementById("lightbox").hidden = true; });

function renderPool(id) {
  const record = state.record;
  document.getElementById("pooltitle").textContent = `Pool of generation ${record.generation} (red: Pareto front; click a header to sort)`;
  const box = document.getElementById("poolbox"), scrolled = box.scrollTop;  // a refresh must not move the table
  box.innerHTML = poolTable(record);
  box.scrollTop = scrolled;
  document.querySelectorAll("#pool th").forEach((th) => th.onclick = () => {
    const key = th.dataset.key;
    state.sort = { key, asc: state.sort.key === key ? !state.sort.asc : true };
    renderPool(id);
  });
  document.querySelectorAll("#pool tbody tr").forEach((tr) => tr.onclick = () => showCandidate(id, Number(tr.dataset.cid), record.generation));
}

function dropCharts() {
  // a page that goes away takes its charts' window listeners with it
  if (state.pareto && state.pareto.chart) state.pareto.chart.destroy();
  (state.curves || []).forEach((c) => c && c.destroy());
  state.pareto = null;
  state.curves = null;
}

async function route() {
  clearTimeout(timer);
  const m = location.hash.match(/^#\/studies\/([A-Za-z0-9]+)/);
  const compare = location.hash.match(/^#\/compare\/([A-Za-z0-9,]+)/);
  try {
    if (m) await studyPage(m[1]);
    else if (compare) await comparePage(compare[1].split(",").filter(Boolean).slice(0, 8));
    else { dropCharts(); state.id = null; state.page = null; await studiesPage(); timer = setTimeout(route, POLL_MS * 2); }
  } catch (err) {
    app.innerHTML = `<p>Could not load: ${esc(err.message)}</p>`;
    timer = setTimeout(route, POLL_MS * 2);
  }
}
window.addEventListener("hashchange", route);
route();
