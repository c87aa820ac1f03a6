// The pilot's input: keyboard and the browser Gamepad API -> demands (surge, sway, heave, yaw) in [-1, 1].
// Loaded by rda_app/components/pilot_input.py (a Panel JSComponent); no network access.
// A key held gives a full demand on its axis (opposite keys together cancel); a gamepad's
// sticks give proportional demands where no key is held.  Keys typed into a field are ignored.
const KEYS = {
  KeyW: [0, 1], KeyS: [0, -1],            // surge: forward / back
  KeyD: [1, 1], KeyA: [1, -1],            // sway: starboard / port
  KeyF: [2, 1], PageDown: [2, 1],         // heave: down (z grows, NED)
  KeyR: [2, -1], PageUp: [2, -1],         // heave: up
  KeyE: [3, 1], KeyQ: [3, -1],            // yaw: starboard (clockwise from above) / port
};
const DEAD_ZONE = 0.1;   // stick travel read as zero (sticks rarely centre exactly)
let SEQ = 0;             // demand changes sent from this page (the module outlives a re-render)

function typing(event) {
  const target = event.composedPath ? event.composedPath()[0] : event.target;
  if (!target || !target.tagName) return false;
  return ["INPUT", "TEXTAREA", "SELECT"].includes(target.tagName) || target.isContentEditable;
}

function stick(value) {
  const a = Math.abs(value);
  if (!(a > DEAD_ZONE)) return 0;
  return Math.round(Math.sign(value) * Math.min(1, (a - DEAD_ZONE) / (1 - DEAD_ZONE)) * 100) / 100;
}

export function render({ model, el, view }) {
  const down = new Set();
  let pad = [0, 0, 0, 0];
  let last = [0, 0, 0, 0];
  let frame = null;
  const status = document.createElement("span");
  status.className = "rda-pilot-gamepad";
  status.textContent = "No gamepad (press a button on one to connect it).";
  el.appendChild(status);
  const table = document.createElement("table");
  table.className = "rda-pilot-readout";
  el.appendChild(table);

  // readouts: text only (textContent), never markup
  function showReadout() {
    const r = model.readout || {};
    const rows = r.rows || [];
    while (table.rows.length > rows.length) table.deleteRow(-1);
    rows.forEach(([label, text], i) => {
      const row = table.rows[i] || table.insertRow();
      while (row.cells.length < 2) row.insertCell();
      if (row.cells[0].textContent !== label) row.cells[0].textContent = label;
      if (row.cells[1].textContent !== text) row.cells[1].textContent = text;
    });
    table.dataset.t = String(r.t); table.dataset.ticks = String(r.ticks);
    table.dataset.rt = String(r.rt); table.dataset.held = r.held || ""; table.dataset.running = r.running ? "1" : "0";
  }
  showReadout();
  model.on("readout", showReadout);

  function keyDemand() {
    const plus = [0, 0, 0, 0], minus = [0, 0, 0, 0];
    for (const code of down) {
      const [axis, sign] = KEYS[code];
      if (sign > 0) plus[axis] = 1; else minus[axis] = 1;
    }
    return plus.map((p, i) => p - minus[i]);
  }

  function send() {
    const keys = keyDemand();
    const demand = keys.map((k, i) => (k !== 0 ? k : pad[i]));
    if (demand.every((v, i) => v === last[i])) return;
    last = demand;
    const seq = ++SEQ;
    const sent = window.__rdaPilotSent || (window.__rdaPilotSent = {});
    sent[seq] = performance.now();
    // one message: the demand and its number arrive together, handled by the session as it arrives
    model.send_msg({ command: [seq, ...demand] });
  }

  function onDown(event) {
    if (!(event.code in KEYS) || typing(event) || event.ctrlKey || event.metaKey || event.altKey) return;
    event.preventDefault();
    if (!down.has(event.code)) { down.add(event.code); send(); }
  }
  function onUp(event) {
    if (!(event.code in KEYS)) return;
    if (down.delete(event.code)) send();
  }
  function onBlur() { if (down.size) { down.clear(); send(); } }

  function poll() {
    frame = requestAnimationFrame(poll);
    const pads = navigator.getGamepads ? Array.from(navigator.getGamepads()).filter((g) => g) : [];
    const g = pads[0];
    if (!g) return;
    status.textContent = `Gamepad: ${g.id}`;
    // standard mapping: left stick x -> sway, y -> surge (up is -1); right stick x -> yaw, y -> heave
    const ax = (i) => (i < g.axes.length ? g.axes[i] : 0);
    const next = [stick(-ax(1)), stick(ax(0)), stick(ax(3)), stick(ax(2))];
    if (next.some((v, i) => v !== pad[i])) { pad = next; send(); }
  }
  function onPad() { if (frame === null) poll(); }

  // flow control: acknowledge each plot update once it is in the page (the frame it is drawn in)
  let ackFrame = null;
  let acked = 0;
  function ack() {
    ackFrame = requestAnimationFrame(ack);
    const doc = (view && view.model && view.model.document) || (window.Bokeh && window.Bokeh.documents[0]);
    const source = doc && doc.get_model_by_name("rda-pilot-vehicle");
    const shown = source && source.data.frame ? source.data.frame[0] : 0;
    if (shown !== acked) { acked = shown; model.send_msg({ acked: shown }); }
  }
  ack();

  window.addEventListener("keydown", onDown);
  window.addEventListener("keyup", onUp);
  window.addEventListener("blur", onBlur);
  window.addEventListener("gamepadconnected", onPad);
  if (navigator.getGamepads && Array.from(navigator.getGamepads()).some((g) => g)) poll();
  model.on("remove", () => {
    window.removeEventListener("keydown", onDown);
    window.removeEventListener("keyup", onUp);
    window.removeEventListener("blur", onBlur);
    window.removeEventListener("gamepadconnected", onPad);
    if (frame !== null) cancelAnimationFrame(frame);
    cancelAnimationFrame(ackFrame);
  });
}
