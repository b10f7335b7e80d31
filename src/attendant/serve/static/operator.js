// The operator page: the map with the robot, people, target, plan, waiting position and score map.
"use strict";

const canvas = document.getElementById("map");
const ctx = canvas.getContext("2d");
const mapImage = new Image();
const scoreImage = new Image();
let world = null;       // GET /api/map
let scoreId = null;     // the score map shown
let scoreExtent = null;
let lastState = null;

function scale() { return canvas.width / (world.extent_m[1] - world.extent_m[0]); }
function toCanvas(x, y) {
  const s = scale();
  return [(x - world.extent_m[0]) * s, canvas.height - (y - world.extent_m[2]) * s];
}
function toWorld(cx, cy) {
  const s = scale();
  return [cx / s + world.extent_m[0], (canvas.height - cy) / s + world.extent_m[2]];
}

// For scripts and tests: where a map point is on the page (CSS pixels).
window.attendantView = {
  stats: attendant.stats,
  rate: attendant.rate,
  pagePoint(x, y) {
    const [cx, cy] = toCanvas(x, y);
    const r = canvas.getBoundingClientRect();
    return [r.left + cx * r.width / canvas.width, r.top + cy * r.height / canvas.height];
  },
};

async function loadWorld() {
  world = await (await fetch("/api/map")).json();
  const [x0, x1, y0, y1] = world.extent_m;
  const width = Math.min(1400, Math.max(600, document.getElementById("mapbox").clientWidth - 16));
  canvas.width = width;
  canvas.height = Math.round(width * (y1 - y0) / (x1 - x0));
  mapImage.src = "/api/map.png";
  await mapImage.decode();
  draw();
}

function circle(x, y, r, fill, stroke, width) {
  const [cx, cy] = toCanvas(x, y);
  ctx.beginPath();
  ctx.arc(cx, cy, r * scale(), 0, 2 * Math.PI);
  if (fill) { ctx.fillStyle = fill; ctx.fill(); }
  if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = width || 2; ctx.stroke(); }
}

function label(x, y, text, color) {
  const [cx, cy] = toCanvas(x, y);
  ctx.fillStyle = color;
  ctx.font = "bold 13px sans-serif";
  ctx.fillText(text, cx + 8, cy - 8);
}

function draw() {
  if (!world) { return; }
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.drawImage(mapImage, 0, 0, canvas.width, canvas.height);
  for (const seat of world.seats) {
    ctx.beginPath();
    seat.corners_m.forEach(([x, y], i) => { const [cx, cy] = toCanvas(x, y); if (i) { ctx.lineTo(cx, cy); } else { ctx.moveTo(cx, cy); } });
    ctx.closePath();
    ctx.fillStyle = "rgba(141, 98, 60, 0.6)";
    ctx.fill();
  }
  const s = lastState;
  if (!s || !s.robot) { return; }
  if (s.score_map && scoreExtent && scoreImage.complete && scoreImage.naturalWidth) {
    const [a, b, c, d] = scoreExtent;
    const [px, py] = toCanvas(a, d);
    ctx.drawImage(scoreImage, px, py, (b - a) * scale(), (d - c) * scale());
  }
  if (s.plan && s.plan.length > 1) {
    ctx.beginPath();
    s.plan.forEach(([x, y], i) => { const [cx, cy] = toCanvas(x, y); if (i) { ctx.lineTo(cx, cy); } else { ctx.moveTo(cx, cy); } });
    ctx.strokeStyle = "#2e7d32"; ctx.lineWidth = 2; ctx.stroke();
  }
  if (s.waiting_position) {
    const w = s.waiting_position;
    circle(w.x_m, w.y_m, 0.12, "#ffb300", "#6d4c00", 2);
    label(w.x_m, w.y_m, "wait here", "#6d4c00");
  }
  if (s.goal && !s.waiting_position) { circle(s.goal.x_m, s.goal.y_m, 0.08, null, "#2e7d32", 2); }
  for (const p of s.true_people || []) { circle(p.x_m, p.y_m, 0.3, null, "rgba(90, 98, 114, 0.6)", 1); }
  for (const p of s.people) {
    if (p.x_m === null || p.y_m === null) { continue; }
    const target = p.id === s.target_id;
    circle(p.x_m, p.y_m, 0.22, target ? "#d32f2f" : "#3b6fd6", p.coasting ? "#999" : null, 2);
    label(p.x_m, p.y_m, target ? `${p.id} ${s.target_state}` : `${p.id}`, target ? "#b71c1c" : "#1a3f8f");
  }
  const r = s.robot;
  const stopped = s.software_stop || s.stopped_by;
  circle(r.x_m, r.y_m, 0.3, "rgba(46, 125, 50, 0.85)", stopped ? "#c62828" : "#1b5e20", stopped ? 4 : 2);
  const [cx, cy] = toCanvas(r.x_m, r.y_m);
  const [hx, hy] = toCanvas(r.x_m + 0.45 * Math.cos(r.yaw_rad), r.y_m + 0.45 * Math.sin(r.yaw_rad));
  ctx.beginPath(); ctx.moveTo(cx, cy); ctx.lineTo(hx, hy); ctx.strokeStyle = "#fff"; ctx.lineWidth = 3; ctx.stroke();
  if (s.robot_estimate && s.robot_estimate.x_m !== null) { circle(s.robot_estimate.x_m, s.robot_estimate.y_m, 0.3, null, "rgba(27, 94, 32, 0.5)", 1); }
}

function text(id, value) { document.getElementById(id).textContent = value === null || value === undefined || value === "" ? "-" : value; }

attendant.onState((s) => {
  lastState = s;
  document.getElementById("scenario").textContent = `${s.scenario} (${s.condition === "adaptive" ? "adaptive" : "follow only"})`;
  const t = s.stamp_s === null ? "-" : s.stamp_s.toFixed(1);
  const rtf = s.rtf === null || s.rtf === undefined ? "-" : s.rtf.toFixed(1);
  document.getElementById("clock").textContent = `t = ${t} s, real-time factor ${rtf}, page ${attendant.rate().toFixed(0)} Hz`;
  text("phase", s.phase + (s.software_stop ? " (software stop)" : ""));
  text("action", s.action);
  text("target", s.target_id);
  text("target-state", s.target_state);
  text("lock", s.lock);
  text("stopped-by", s.stopped_by);
  text("speed", s.robot_speed_mps === undefined || s.robot_speed_mps === null ? null : `${s.robot_speed_mps.toFixed(2)} m/s`);
  text("note", s.note);
  const alert = document.getElementById("alert");
  const alerts = [];
  if (s.staff_called) { alerts.push("The seated person asks for staff"); }
  if (s.go_away) { alerts.push("The seated person asked the robot to go away"); }
  if (s.phase === "failed") { alerts.push(`The loop failed: ${s.error}`); }
  alert.textContent = alerts.join(" \u00b7 ");
  alert.style.display = alerts.length ? "block" : "none";
  const events = document.getElementById("events");
  events.innerHTML = "";
  for (const e of (s.events || []).slice().reverse()) {
    const li = document.createElement("li");
    const when = new Date(e.wall_s * 1000).toLocaleTimeString();
    li.textContent = `${when} ${e.kind} (${e.source})${e.reason ? ": " + e.reason : ""}${e.id !== undefined ? " id " + e.id : ""}${e.after_ms !== undefined ? ` after ${e.after_ms.toFixed(1)} ms` : ""}`;
    events.appendChild(li);
  }
  if (s.score_map && s.score_map.id !== scoreId) {
    scoreId = s.score_map.id;
    scoreExtent = s.score_map.extent_m;
    scoreImage.src = `/api/scoremap.png?id=${scoreId}`;
  } else if (!s.score_map) {
    scoreId = null; scoreExtent = null;
  }
  draw();
});

for (const button of document.querySelectorAll("button[data-action]")) {
  button.addEventListener("click", async () => {
    const out = await attendant.act(button.dataset.action, {}, "operator");
    document.getElementById("message").textContent = out.ok ? `${button.dataset.action}: done` : `${button.dataset.action}: ${out.error}`;
  });
}

canvas.addEventListener("click", async (event) => {
  if (!world) { return; }
  const r = canvas.getBoundingClientRect();
  const [x, y] = toWorld((event.clientX - r.left) * canvas.width / r.width, (event.clientY - r.top) * canvas.height / r.height);
  const out = await attendant.act("target", { x_m: x, y_m: y }, "operator");
  document.getElementById("message").textContent = out.ok ? `target: person ${out.target_id}` : `target: ${out.error}`;
});

loadWorld();
