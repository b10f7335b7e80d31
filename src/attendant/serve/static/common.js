// Shared by the operator page and the robot's screen: the state over the websocket, actions over REST.
"use strict";

const attendant = (() => {
  const token = new URLSearchParams(window.location.search).get("token");
  const listeners = [];
  const stats = { updates: 0, first_ms: null, last_ms: null, last: null, connected: false };

  function connect() {
    const scheme = window.location.protocol === "https:" ? "wss" : "ws";
    const ws = new WebSocket(`${scheme}://${window.location.host}/ws`);
    ws.onopen = () => { stats.connected = true; };
    ws.onmessage = (event) => {
      let msg;
      try { msg = JSON.parse(event.data); } catch (e) { return; }
      if (msg.type !== "state") { return; }
      const now = performance.now();
      stats.updates += 1;
      if (stats.first_ms === null) { stats.first_ms = now; }
      stats.last_ms = now;
      stats.last = msg;
      for (const fn of listeners) { fn(msg); }
    };
    ws.onclose = () => { stats.connected = false; setTimeout(connect, 1000); };
  }

  async function act(action, body, source) {
    const headers = { "Content-Type": "application/json" };
    if (token) { headers["X-Attendant-Token"] = token; }
    const response = await fetch(`/api/${action}?source=${source}`, {
      method: "POST", headers, body: JSON.stringify(body || {}),
    });
    let out = {};
    try { out = await response.json(); } catch (e) { out = { ok: false, error: `HTTP ${response.status}` }; }
    out.status = response.status;
    return out;
  }

  function rate() {
    if (stats.updates < 2) { return 0; }
    return (stats.updates - 1) / ((stats.last_ms - stats.first_ms) / 1000);
  }

  connect();
  return { onState: (fn) => listeners.push(fn), act, stats, rate, token };
})();
