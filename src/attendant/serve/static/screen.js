// The robot's screen, for the seated person: what the robot does, "call staff" and "go away".
"use strict";

const DOING = {
  wait: "Hello! I will follow you when you walk.",
  hold: "I am holding here.",
  follow: "I am following you.",
  keep_distance: "I am keeping my distance.",
  go_to_waiting_position: "I am waiting beside you.",
};
let staffCalled = false;
let goAway = false;

function say(s) {
  let doing = DOING[s.action] || "Starting...";
  let detail = "";
  if (s.software_stop) { doing = "I have stopped."; detail = "The operator stopped me."; }
  else if (s.go_away) { doing = "I am giving you room."; detail = s.override || ""; }
  else if (s.phase === "paused") { doing = "I am paused."; }
  else if (s.phase === "finished") { doing = "Thank you!"; }
  else if (s.stopped_by) { detail = `Stopped: ${s.stopped_by}`; }
  else if (s.target_state === "sitting") { detail = "You can reach this screen."; }
  document.getElementById("doing").textContent = doing;
  document.getElementById("detail").textContent = detail;
  staffCalled = s.staff_called;
  goAway = s.go_away;
  document.getElementById("btn-call").textContent = staffCalled ? "Cancel the call" : "Please wait / call staff";
  document.getElementById("btn-away").textContent = goAway ? "Come back" : "Go away";
  document.getElementById("screen-status").textContent = staffCalled ? "Staff have been called. Please wait." : "";
}

attendant.onState(say);

document.getElementById("btn-call").addEventListener("click", async () => {
  const out = await attendant.act("screen", { request: staffCalled ? "cancel_call" : "call_staff" }, "screen");
  if (!out.ok) { document.getElementById("screen-status").textContent = out.error; }
});
document.getElementById("btn-away").addEventListener("click", async () => {
  const out = await attendant.act("screen", { request: goAway ? "come_back" : "go_away" }, "screen");
  if (!out.ok) { document.getElementById("screen-status").textContent = out.error; }
});
