// The tactile-hil web view: one WebSocket, messages of docs/web.md, SVG torso, canvas charts.
// Plain JS, no build step, nothing fetched from elsewhere.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const CUE_WORDS = {
  off: "Display off",
  display: "Flight path shown",
  alert_vertical: "Axis alert: climb angle or pitch limit (vertical tactors)",
  alert_side: "Axis alert: bank limit (side tactors)",
  alert_envelope: "Envelope alert: load-factor limit (all 16)",
  no_data: "No data: the sim stream is stale",
};
// Chart row columns (hello.chart_fields): looked up by name once the hello arrives.
let C = {};
// The page's state, also read by the tests and the bench (window.thv).
const thv = { hello: null, tick: null, hist: [], latencies: [], shownVersion: 0, player: null };
window.thv = thv;
const tactorEls = new Map(); // number -> {g, circle, hz, meas}
const phases = new Map(); // number -> {on, off, since}: where each rhythm started
let ws = null;
let chartsDirty = false;
let speed = 1;

function el(id) { return document.getElementById(id); }
function setText(node, text) { if (node.textContent !== text) node.textContent = text; }

function connect() {
  const token = new URLSearchParams(location.search).get("token");
  const proto = location.protocol === "https:" ? "wss://" : "ws://";
  ws = new WebSocket(proto + location.host + "/ws" + (token ? "?token=" + encodeURIComponent(token) : ""));
  ws.onopen = () => setConn(thv.hello ? thv.hello.mode : "connected", "up");
  ws.onclose = () => { setConn("disconnected: retrying", "down"); setTimeout(connect, 1000); };
  ws.onmessage = (e) => handle(JSON.parse(e.data));
}

function setConn(text, cls) { const b = el("conn"); b.textContent = text; b.className = "badge " + cls; }

function handle(msg) {
  if (msg.k === "hello") onHello(msg);
  else if (msg.k === "tick") onTick(msg);
  else if (msg.k === "hist") { thv.hist = msg.rows; chartsDirty = true; }
  else if (msg.k === "health") onHealth(msg);
  else if (msg.k === "player") onPlayer(msg);
}

function onHello(msg) {
  thv.hello = msg;
  C = Object.fromEntries(msg.chart_fields.map((name, i) => [name, i]));
  el("title").textContent = "tactile-hil: " + msg.title;
  document.title = "tactile-hil " + msg.mode;
  setConn(msg.mode, "up");
  buildTorso(msg.tactors);
  if (msg.mode === "recording") buildTimeline(msg.timeline);
}

// --- torso ---------------------------------------------------------------------------
// Unrolled around the body's vertical axis: the angle atan2(y, x) (x forward, y right),
// cut at the left-back diagonal, so left side, abdomen, right side and back sit in turn.
const PX_PER_DEG = 2, PX_PER_MM = 0.9, R = 20, TOP = 40;

function unroll(t) {
  const deg = Math.atan2(t.y_mm, t.x_mm) * 180 / Math.PI;
  return (((deg + 135) % 360) + 360) % 360;
}

function svg(name, attrs, parent) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  if (parent) parent.appendChild(node);
  return node;
}

function buildTorso(tactors) {
  const root = el("torso");
  root.replaceChildren();
  tactorEls.clear();
  const zMax = Math.max(...tactors.map((t) => t.z_mm));
  const height = TOP + zMax * PX_PER_MM + 90;
  root.setAttribute("viewBox", `0 0 ${360 * PX_PER_DEG} ${height}`);
  for (let q = 0; q < 4; q++) {
    svg("rect", { class: "panel", x: q * 90 * PX_PER_DEG + 4, y: 8, width: 90 * PX_PER_DEG - 8,
      height: height - 16, rx: 14 }, root);
  }
  const columns = new Map();
  for (const t of tactors) {
    const x = unroll(t) * PX_PER_DEG;
    const y = TOP + (zMax - t.z_mm) * PX_PER_MM + R;
    if (!columns.has(t.column)) columns.set(t.column, []);
    columns.get(t.column).push(x);
    const g = svg("g", { class: "tactor", "data-n": t.n, "data-name": t.name, "data-active": "0", "data-lit": "0", "data-hz": "0" }, root);
    const circle = svg("circle", { cx: x, cy: y, r: R, fill: "#2a2f35" }, g);
    svg("text", { class: "name", x: x - R - 30, y: y + 4 }, g).textContent = t.name;
    const hz = svg("text", { class: "hz", x: x + R + 28, y: y - 2 }, g);
    const meas = svg("text", { class: "meas", x: x + R + 28, y: y + 12 }, g);
    tactorEls.set(t.n, { g, circle, hz, meas, fill: "" });
  }
  for (const [name, xs] of columns) {
    const x = xs.reduce((a, b) => a + b, 0) / xs.length;
    svg("text", { class: "col", x, y: height - 24 }, root).textContent = name;
  }
}

function hue(hz) {
  const [lo, hi] = thv.hello.freq_hz;
  const f = Math.min(Math.max((hz - lo) / (hi - lo), 0), 1);
  return 240 - 240 * f; // blue (low) to red (high)
}

function showTactors(msg) {
  for (const [n, e] of tactorEls) {
    const i = n - 1, hz = msg.hz[i], on = msg.on[i], off = msg.off[i];
    const active = hz > 0 && on > 0;
    setText(e.hz, active ? hz + " Hz" : "off");
    const m = msg.meas ? msg.meas[i] : null;
    setText(e.meas, m === null ? "" : "≈" + Math.round(m) + " Hz");
    e.g.dataset.hz = String(hz);
    e.g.dataset.active = active ? "1" : "0";
    const p = phases.get(n);
    if (!active) phases.delete(n);
    else if (!p || p.on !== on || p.off !== off) phases.set(n, { on, off, since: performance.now() });
  }
}

// The rhythm as it plays: each tactor's on/off cycle from when its rhythm last changed.
// Only what changed is written (a repaint costs more than the check), and the charts are
// redrawn at most CHART_PERIOD_MS apart: the tick's text and tactors never wait on them.
const CHART_PERIOD_MS = 100;
let chartsDrawn = 0;

function animate(now) {
  for (const [n, e] of tactorEls) {
    const p = phases.get(n);
    let lit = false, fill = "#2a2f35";
    if (p) {
      lit = p.off === 0 || (now - p.since) % (p.on + p.off) < p.on;
      const h = Math.round(hue(Number(e.g.dataset.hz)));
      fill = lit ? `hsl(${h},90%,55%)` : `hsl(${h},65%,24%)`;
    }
    if (e.fill !== fill) { e.circle.setAttribute("fill", fill); e.fill = fill; }
    const litText = lit ? "1" : "0";
    if (e.g.dataset.lit !== litText) e.g.dataset.lit = litText;
  }
  if (chartsDirty && now - chartsDrawn >= CHART_PERIOD_MS) {
    drawCharts(); chartsDirty = false; chartsDrawn = now;
  }
  requestAnimationFrame(animate);
}

// --- ticks ---------------------------------------------------------------------------
function fmt(v, digits, unit) { return v === null ? "—" : v.toFixed(digits) + (unit || ""); }

function onTick(msg) {
  thv.tick = msg;
  showTactors(msg);
  const cue = el("cue");
  cue.textContent = CUE_WORDS[msg.cue] || msg.cue;
  cue.className = "cue" + (msg.cue.startsWith("alert") ? " alert" : msg.cue === "no_data" ? " nodata" : "");
  const c = msg.c;
  el("tick-t").textContent = `t = ${fmt(c[C.t_s], 1, " s")}  γ ${fmt(c[C.gamma_deg], 1, "°")}  ` +
    `turn ${fmt(c[C.turn_rate_dps], 1, "°/s")}  bank ${fmt(c[C.bank_deg], 0, "°")}  ` +
    `n_z ${fmt(c[C.nz_g], 2, " g")}  IAS ${fmt(c[C.ias_kt], 0, " kt")}`;
  el("binding").textContent = msg.bind === "none" ? "Binding limit: none near"
    : `Binding limit: ${msg.bind}, margin ${fmt(msg.margin, 2, " " + msg.unit)}`;
  const hist = thv.hist;
  if (hist.length && c[C.t_s] < hist[hist.length - 1][C.t_s]) hist.length = 0;
  hist.push(c);
  while (hist.length && hist[0][C.t_s] < c[C.t_s] - thv.hello.history_s) hist.shift();
  chartsDirty = true;
  thv.shownVersion = msg.v;
  if (thv.hello.mode === "live" && msg.w !== null) {
    thv.latencies.push(Date.now() - msg.w * 1000); // the tick's wall stamp to this DOM
    if (thv.latencies.length > 5000) thv.latencies.shift();
  }
}

// --- charts --------------------------------------------------------------------------
function axes(ctx, w, h, y0, y1, label) {
  ctx.clearRect(0, 0, w, h);
  ctx.strokeStyle = "#2c333b"; ctx.fillStyle = "#7d8894"; ctx.font = "10px sans-serif";
  for (const v of [y0, (y0 + y1) / 2, y1]) {
    const y = h - (v - y0) / (y1 - y0) * h;
    ctx.beginPath(); ctx.moveTo(0, y); ctx.lineTo(w, y); ctx.stroke();
    ctx.fillText(v.toFixed(1), 2, Math.min(Math.max(y - 2, 10), h - 2));
  }
  if (label) ctx.fillText(label, w - 70, 10);
}

function line(ctx, rows, xOf, yOf, col, sign, colour, dash) {
  ctx.strokeStyle = colour; ctx.setLineDash(dash || []); ctx.beginPath();
  let pen = false;
  for (const r of rows) {
    const v = r[col];
    if (v === null) { pen = false; continue; }
    const x = xOf(r), y = yOf(sign * v);
    if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
    pen = true;
  }
  ctx.stroke(); ctx.setLineDash([]);
}

function strip(id, series) {
  const canvas = el(id), ctx = canvas.getContext("2d"), w = canvas.width, h = canvas.height;
  const rows = thv.hist;
  if (!rows.length) { ctx.clearRect(0, 0, w, h); return; }
  const t1 = rows[rows.length - 1][C.t_s], t0 = t1 - thv.hello.history_s;
  let lo = Infinity, hi = -Infinity;
  for (const r of rows) for (const [col, sign] of series) {
    const v = r[col];
    if (v !== null) { lo = Math.min(lo, sign * v); hi = Math.max(hi, sign * v); }
  }
  if (!isFinite(lo)) { lo = -1; hi = 1; }
  const pad = Math.max((hi - lo) * 0.1, 0.5); lo -= pad; hi += pad;
  axes(ctx, w, h, lo, hi, "last 60 s");
  const xOf = (r) => (r[C.t_s] - t0) / (t1 - t0) * w, yOf = (v) => h - (v - lo) / (hi - lo) * h;
  for (const [col, sign, colour, dash] of series) line(ctx, rows, xOf, yOf, col, sign, colour, dash);
}

function drawVn() {
  const canvas = el("chart-vn"), ctx = canvas.getContext("2d"), w = canvas.width, h = canvas.height;
  const vn = thv.hello.vn, rows = thv.hist;
  const vMax = vn ? vn.ias_kt[vn.ias_kt.length - 1] * 1.1 : 200;
  const nLo = vn ? Math.min(...vn.n_min_g) - 0.5 : -2, nHi = vn ? Math.max(...vn.n_max_g) + 0.5 : 5;
  axes(ctx, w, h, nLo, nHi, "V-n");
  const xOf = (v) => v / vMax * w, yOf = (n) => h - (n - nLo) / (nHi - nLo) * h;
  if (vn) {
    ctx.strokeStyle = "#e05d5d"; ctx.beginPath();
    vn.ias_kt.forEach((v, i) => (i ? ctx.lineTo : ctx.moveTo).call(ctx, xOf(v), yOf(vn.n_max_g[i])));
    ctx.lineTo(xOf(vn.ias_kt[vn.ias_kt.length - 1]), yOf(vn.n_min_g[vn.n_min_g.length - 1]));
    for (let i = vn.ias_kt.length - 1; i >= 0; i--) ctx.lineTo(xOf(vn.ias_kt[i]), yOf(vn.n_min_g[i]));
    ctx.stroke();
  }
  ctx.fillStyle = "rgba(120,180,255,0.35)";
  for (const r of rows) {
    if (r[C.ias_kt] !== null && r[C.nz_g] !== null) ctx.fillRect(xOf(r[C.ias_kt]) - 1, yOf(r[C.nz_g]) - 1, 2, 2);
  }
  const last = rows[rows.length - 1];
  if (last && last[C.ias_kt] !== null && last[C.nz_g] !== null) {
    ctx.fillStyle = "#ffffff"; ctx.beginPath();
    ctx.arc(xOf(last[C.ias_kt]), yOf(last[C.nz_g]), 5, 0, 2 * Math.PI); ctx.fill();
  }
}

function drawCharts() {
  if (!thv.hello) return;
  const limit = "#e05d5d", height = "#e0a040", dash = [4, 3];
  strip("chart-gamma", [[C.gamma_deg, 1, "#ffffff"], [C.gamma_upper, 1, limit, dash], [C.gamma_lower, 1, limit, dash]]);
  strip("chart-turn", [[C.turn_rate_dps, 1, "#ffffff"]]);
  strip("chart-bank", [[C.bank_deg, 1, "#ffffff"], [C.bank, 1, limit, dash], [C.bank, -1, limit, dash],
    [C.bank_height, 1, height, dash], [C.bank_height, -1, height, dash]]);
  drawVn();
}

// --- health --------------------------------------------------------------------------
function yesNo(v, goodWhen) {
  if (v === null || v === undefined) return ["—", ""];
  return [v ? "yes" : "no", v === goodWhen ? "ok" : "bad"];
}

// The profile flown, how it was chosen (--aircraft auto), and what is wrong with it.
function aircraftRows(a) {
  if (!a) return [["aircraft", "—"]];
  const named = [a.icao && `ICAO ${a.icao}`, a.acf_file].filter(Boolean).join(", ");
  const rows = [["aircraft", `${a.name} (${a.how}${named ? ": " + named : ""})`,
    a.alerts.length ? "bad" : a.warnings.length ? "warn" : "ok"]];
  for (const w of a.warnings) rows.push(["aircraft warning", w, "warn"]);
  for (const x of a.alerts) rows.push(["aircraft ALERT", x, "bad"]);
  return rows;
}

function onHealth(msg) {
  const s = msg.sim, l = msg.link, t = msg.tcu, r = msg.rec, w = msg.web;
  const stale = new Set(s.stale || []);
  const ages = s.ages_ms ? Object.entries(s.ages_ms).map(([k, v]) => `${k} ${v === null ? "—" : v + " ms"}`).join(", ") : "not recorded";
  const rows = [
    ["sim", `${s.source}, ×${s.rate_x ?? "—"} real time, ${s.states_hz ?? "—"} states/s`],
    ["sim fresh", ...yesNo(s.fresh, true)],
    ["stale fields", stale.size ? [...stale].join(", ") : "none", stale.size ? "bad" : "ok"],
    ["field ages", ages],
    ["TCU link", `${l.state ?? "—"} ${l.url ?? ""}`, l.state === "up" ? "ok" : "bad"],
    ["frames", `sent ${l.sent ?? "—"}, acknowledged ${l.acked ?? "—"}, reconnects ${l.reconnects ?? "—"}`],
    ["drops", `periods skipped ${l.skipped ?? "—"}, telemetry dropped ${l.rx_dropped ?? "—"}, ` +
      `TCU rx errors ${t.rx_errors ?? "—"}, web messages dropped ${w ? w.dropped : "—"}`],
    ["TCU armed", ...yesNo(t.armed, true)],
    ["TCU tripped", ...yesNo(t.tripped, false)],
    ["recording", `${r.path ?? "none"}: ${r.state}${r.rows !== undefined ? ", " + r.rows + " rows" : ""}`,
      String(r.state).startsWith("failing") ? "bad" : ""],
    ...aircraftRows(msg.aircraft),
  ];
  const j = s.joystick;
  if (j) rows.splice(1, 0, ["joystick", j.connected ? `${j.device}, unplugged ${j.unplugs}×` : j.warning,
    j.connected ? "ok" : "bad"]);
  // The header cue: a pilot flying by hand must see at once that the stick no longer flies.
  const stick = el("stick");
  stick.hidden = !j || j.connected;
  stick.textContent = j && !j.connected ? `⚠ ${j.warning}` : "";
  const table = el("health-table");
  table.replaceChildren();
  for (const [name, text, cls] of rows) {
    const tr = table.insertRow();
    const th = document.createElement("th"); th.textContent = name; tr.appendChild(th);
    const td = tr.insertCell(); td.textContent = text; if (cls) td.className = cls;
  }
}

// --- recordings: the timeline ----------------------------------------------------------
function send(obj) { if (ws && ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(obj)); }

function buildTimeline(tl) {
  el("timeline").hidden = false;
  const scrub = el("scrub");
  scrub.min = tl.t0; scrub.max = tl.t1; scrub.value = tl.t0;
  scrub.oninput = () => send({ k: "seek", t: Number(scrub.value) });
  el("play").onclick = () => send(thv.player && thv.player.playing ? { k: "pause" } : { k: "play", speed });
  for (const b of el("speeds").querySelectorAll("button")) {
    b.onclick = () => {
      speed = Number(b.dataset.speed);
      for (const o of el("speeds").querySelectorAll("button")) o.classList.toggle("on", o === b);
      if (thv.player && thv.player.playing) send({ k: "play", speed });
    };
  }
  const canvas = el("marks"), ctx = canvas.getContext("2d");
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const colour = (kind) => kind.startsWith("alert") ? "#ff9a3c" : kind.startsWith("link") ? "#5fa8ff"
    : kind === "tcu_tripped" || kind === "tcu_disarmed" ? "#ff5f5f" : "#bbbbbb";
  for (const [t, kind] of tl.marks) {
    ctx.fillStyle = colour(kind);
    ctx.fillRect((t - tl.t0) / Math.max(tl.t1 - tl.t0, 1e-9) * (canvas.width - 2), 0, 2, canvas.height);
  }
}

function onPlayer(msg) {
  thv.player = msg;
  el("play").textContent = msg.playing ? "❚❚ pause" : "▶ play";
  if (document.activeElement !== el("scrub")) el("scrub").value = msg.t;
  el("time").textContent = `${msg.t.toFixed(1)} s / ${thv.hello.timeline.t1.toFixed(1)} s` +
    (msg.playing ? ` at ${msg.speed}x` : "");
}

connect();
requestAnimationFrame(animate);
