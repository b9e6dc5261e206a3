// The study page: every control change asks the server for the new design's response
// and analysis (GET /api/page/response and /api/page/analysis, docs/app.md) and draws
// them with plotly.js. The design lives in the controls only: the server keeps nothing
// per page, so two pages never see each other's changes.
"use strict";

const PLOT_CONFIG = {displaylogo: false, responsive: true};
const MODE_HEADER = ["#", "mode", "eigenvalue [1/s]", "f [Hz]", "damping [-]",
                     "baseline f [Hz]", "baseline damping [-]"];
const METRIC_HEADER = ["metric", "unit", "current", "baseline", "change"];
const MANOEUVRE_FIELDS = ["maneuver", "throttle", "t_step", "t_end", "v0", "gear"];

const $ = (id) => document.getElementById(id);

// The API query of the controls: the manoeuvre, the lash and every parameter box that
// holds a number (an empty box keeps the baseline's value).
function designQuery() {
  const q = new URLSearchParams();
  for (const name of MANOEUVRE_FIELDS) {
    const value = $(name).value;
    if (value !== "") q.append(name, value);
  }
  if ($("lash_on").checked) q.append("lash", `${$("lash_location").value}=${$("lash_size").value}`);
  for (const box of document.querySelectorAll("input.param")) {
    if (box.value !== "") q.append(box.name, box.value);
  }
  return q.toString();
}

function table(id, header, rows) {
  const t = document.createElement("table");
  t.id = id;
  const head = t.createTHead().insertRow();
  for (const h of header) head.appendChild(document.createElement("th")).textContent = h;
  const body = t.createTBody();
  for (const row of rows) {
    const tr = body.insertRow();
    for (const cell of row) tr.insertCell().textContent = cell;
  }
  return t;
}

function bar(tr, share, color) {
  const td = tr.insertCell();
  if (share === null) { td.textContent = "-"; return; }
  td.className = "bar";
  const div = td.appendChild(document.createElement("div"));
  div.style.width = `${Math.round(120 * share)}px`;
  div.style.background = color;
}

// The shuffle mode's energy share per state, current beside baseline, with bars.
function shapeTable(rows) {
  if (!rows.length) {
    const p = document.createElement("p");
    p.textContent = "This design has no shuffle mode.";
    return p;
  }
  const t = table("shape", ["state", "share", "", "baseline", ""], []);
  const body = t.tBodies[0];
  for (const [state, share, base] of rows) {
    const tr = body.insertRow();
    tr.insertCell().textContent = state;
    tr.insertCell().textContent = share.toFixed(3);
    bar(tr, share, "#1f5fa8");
    tr.insertCell().textContent = base === null ? "-" : base.toFixed(3);
    bar(tr, base, "#9a9a9a");
  }
  return t;
}

const DASH_WORDS = {solid: "solid", dash: "dashed", dot: "dotted"};

// Which line is which: per panel, each output's line style (the current design in
// blue, the baseline in grey); plain text, so the plots keep their drawing time.
function timeKey(fig) {
  const panels = new Map();
  for (const trace of fig.data) {
    if (trace.meta.design !== "current") continue;
    const axis = `yaxis${trace.yaxis.slice(1)}`;
    const title = fig.layout[axis].title.text.replace(/ \[.*\]$/, "");
    if (!panels.has(title)) panels.set(title, []);
    panels.get(title).push(`${trace.meta.output.replace(/_/g, " ")} ${DASH_WORDS[trace.line.dash]}`);
  }
  const parts = [...panels].filter(([, lines]) => lines.length > 1)
    .map(([title, lines]) => `${title}: ${lines.join(", ")}`);
  return ["current design blue, baseline grey", ...parts].join(" · ");
}

const SHOW = {
  response(doc) {
    Plotly.react($("time-plots"), doc.time.data, doc.time.layout, PLOT_CONFIG);
    $("time-key").textContent = timeKey(doc.time);
    $("metrics-table").replaceChildren(table("metrics", METRIC_HEADER, doc.metrics));
    $("summary").textContent = doc.summary;
  },
  analysis(doc) {
    Plotly.react($("bode-plot"), doc.bode.data, doc.bode.layout, PLOT_CONFIG);
    $("shape-table").replaceChildren(shapeTable(doc.shape));
    $("modes-table").replaceChildren(table("modes", MODE_HEADER, doc.modes));
  },
};

let asked = 0;  // number of the latest change
const shown = {response: 0, analysis: 0};  // number of the change each part shows

async function fetchPart(part, query) {
  try {
    const reply = await fetch(`/api/page/${part}?${query}`);
    return await reply.json();
  } catch (err) {
    return {error: `the server did not answer (${err})`};
  }
}

function showPart(part, number, doc) {
  if (number < shown[part]) return;  // a later change is shown already
  shown[part] = number;
  // both parts refuse a bad design with the same message: the response shows it
  if (part === "response") $("error").textContent = doc.error || "";
  if (!doc.error) SHOW[part](doc);
}

// Both parts are asked at once; the time plots are drawn first (what the change is
// about), then the analysis: the browser draws one plot at a time.
async function update() {
  const number = ++asked;
  const query = designQuery();
  const analysis = fetchPart("analysis", query);
  showPart("response", number, await fetchPart("response", query));
  showPart("analysis", number, await analysis);
}

function reset() {
  for (const el of document.querySelectorAll("#controls [data-default]")) {
    if (el.type === "checkbox") el.checked = el.dataset.default === "on";
    else el.value = el.dataset.default;
  }
  return update();
}

// A file of the current design from the API, or the server's message in the error line.
async function download(path) {
  const reply = await fetch(`${path}?${designQuery()}`);
  if (!reply.ok) {
    $("error").textContent = (await reply.json()).error;
    return;
  }
  const name = /filename="([^"]+)"/.exec(reply.headers.get("Content-Disposition") || "");
  const link = document.createElement("a");
  link.href = URL.createObjectURL(await reply.blob());
  link.download = name ? name[1] : "download";
  link.click();
  URL.revokeObjectURL(link.href);
}

// A box's value is taken when Enter is pressed or the box is left (its change event).
$("controls").addEventListener("change", update);
$("reset").addEventListener("click", reset);
$("download-csv").addEventListener("click", () => download("/api/csv"));
$("download-toml").addEventListener("click", () => download("/api/toml"));
update();
