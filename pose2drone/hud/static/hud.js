// The HUD page: shows the app's state (polled) over the MJPEG video, sends the paper's keys.
"use strict";

const TOKEN = new URLSearchParams(location.search).get("token");
const AUTH = TOKEN ? { "X-Pose2drone-Token": TOKEN } : {};
const POLL_MS = 100;
// No new state for this long (the app gone or stalled): the page shows itself disconnected.
const STALE_MS = 1000;
// Full scale of the setpoint drawing (the arrows clip beyond it).
const FULL_MPS = 1.0;
const FULL_DPS = 90;

// The paper's keys: KeyboardEvent.key -> Key value (pose2drone/control/modes.py).
const NAMED_KEYS = { ArrowUp: "up", ArrowDown: "down", ArrowLeft: "left", ArrowRight: "right", " ": "space", Escape: "esc" };
const LETTER_KEYS = new Set(["t", "l", "w", "s", "a", "d", "p", "v", "1", "2"]);
// Held motion keys repeat (the manual velocity lasts a moment after each); commands do not.
const REPEATING = new Set(["up", "down", "left", "right", "w", "s", "a", "d", "space"]);

const $ = (id) => document.getElementById(id);

function keyOf(event) {
  if (event.key in NAMED_KEYS) return NAMED_KEYS[event.key];
  const k = event.key.length === 1 ? event.key.toLowerCase() : "";
  return LETTER_KEYS.has(k) ? k : null;
}

function mark(key, cls) {
  const button = document.querySelector(`button[data-key="${key}"]`);
  if (!button) return;
  button.classList.add(cls);
  setTimeout(() => button.classList.remove(cls), 150);
}

async function press(key) {
  try {
    const response = await fetch("/api/key", {
      method: "POST", cache: "no-store",
      headers: { ...AUTH, "Content-Type": "application/json" },
      body: JSON.stringify({ key }),
    });
    mark(key, response.ok ? "pressed" : "refused");
    if (!response.ok) refused(key, response.status === 409 ? null : "the app did not take it");
  } catch (error) {
    mark(key, "refused");
    refused(key, "the app does not answer");
  }
}

// A refused key says why: the reason the app's state carries (the supervisor's, or the newest warning).
let latestState = null;
let refusalTimer = null;

function refused(key, why) {
  const s = latestState || {};
  const newest = (s.warnings || [])[0];
  const reason = why || s.reason || (newest ? newest.text : "") || "no reason given";
  const el = $("refusal");
  el.textContent = `${key.toUpperCase()} refused: ${reason}`;
  el.hidden = false;
  clearTimeout(refusalTimer);
  refusalTimer = setTimeout(() => { el.hidden = true; }, 4000);
}

document.addEventListener("keydown", (event) => {
  if (event.ctrlKey || event.metaKey || event.altKey) return;  // leave the browser's shortcuts alone
  if (latestState && latestState.teaching) return;  // a teaching session: there is nothing to fly
  const key = keyOf(event);
  if (key === null) return;
  event.preventDefault();  // no scrolling on arrows and space
  if (event.repeat && !REPEATING.has(key)) return;
  press(key);
});

for (const button of document.querySelectorAll("button[data-key]")) {
  // Never focused, so Space cannot also "click" the last button used.
  button.addEventListener("mousedown", (event) => event.preventDefault());
  button.addEventListener("click", () => press(button.dataset.key));
}

// --- video -------------------------------------------------------------------------------

function startVideo() {
  const img = $("video");
  const src = "/video.mjpg" + (TOKEN ? "?token=" + encodeURIComponent(TOKEN) : "");
  img.addEventListener("load", () => { $("novideo").hidden = true; });
  img.addEventListener("error", () => {
    $("novideo").hidden = false;
    setTimeout(() => { img.src = src + (TOKEN ? "&" : "?") + "retry=" + Date.now(); }, 1000);
  });
  img.src = src;
}

// --- state -------------------------------------------------------------------------------

const fmt = (value, digits = 0, unit = "") =>
  value === null || value === undefined || Number.isNaN(value) ? "—" : value.toFixed(digits) + unit;

function text(id, value) {
  $(id).textContent = value === null || value === undefined || value === "" ? "—" : String(value);
}

function chip(id, label, cls) {
  const el = $(id);
  el.textContent = label;
  el.className = "chip" + (cls ? " " + cls : "");
}

const clip = (v) => Math.max(-1, Math.min(1, v || 0));

function arrow(id, x, y) {
  const line = $(id);
  line.setAttribute("x2", (x * 40).toFixed(1));
  line.setAttribute("y2", (y * 40).toFixed(1));
  line.style.visibility = Math.hypot(x, y) < 0.01 ? "hidden" : "visible";  // hover: no arrow
}

function yawArc(rate) {
  // An arc from the top, clockwise for positive yaw (seen from above), half a turn at full scale.
  const share = clip(rate / FULL_DPS);
  if (Math.abs(share) < 0.01) return "";
  const r = 30, angle = share * Math.PI;
  const x = r * Math.sin(angle), y = -r * Math.cos(angle);
  return `M 0 ${-r} A ${r} ${r} 0 0 ${share > 0 ? 1 : 0} ${x.toFixed(1)} ${y.toFixed(1)}`;
}

function renderSetpoint(sent, requested) {
  const s = sent || {}, q = requested || {};
  arrow("sent-planar", clip(s.right / FULL_MPS), -clip(s.forward / FULL_MPS));
  arrow("req-planar", clip(q.right / FULL_MPS), -clip(q.forward / FULL_MPS));
  arrow("sent-up", 0, -clip(s.up / FULL_MPS));
  $("sent-yaw").setAttribute("d", yawArc(s.yaw_rate_dps));
  $("setpoint-text").textContent = sent
    ? `fwd ${fmt(s.forward, 2)} · right ${fmt(s.right, 2)} · up ${fmt(s.up, 2)} m/s · yaw ${fmt(s.yaw_rate_dps, 0)} °/s`
    : "—";
}

function renderFrame(frame, state) {
  const f = frame || {};
  const user = f.user;
  text("user-name", user ? user.name || "unregistered" : "nobody in view");
  const tag = $("user-state");
  tag.textContent = user ? user.state : "—";
  tag.className = "tag" + (user ? " " + user.state : "");
  text("view", f.view);
  text("arm-right", f.arms ? f.arms[0] : null);
  text("arm-left", f.arms ? f.arms[1] : null);
  const forming = f.forming;
  text("forming-name", forming ? forming.name : "no gesture forming");
  $("forming-count").textContent = forming ? `${forming.count} of ${forming.needed}` : "";
  $("forming-bar").style.width = forming && forming.needed > 0
    ? Math.min(100, (100 * forming.count) / forming.needed) + "%" : "0";
  text("gesture", f.gesture);
  const d = f.distance;
  $("distance").textContent = d && d.distance_cm !== null
    ? `${fmt(d.distance_cm, 0)} cm` + (d.spread_cm !== null ? ` ± ${fmt(d.spread_cm, 0)}` : "") : "—";
  $("distance-method").textContent = d ? d.method : "";
  const last = state.last_gesture;
  const age = last ? Math.max(0, last.age_s !== undefined ? last.age_s : state.t - last.t) : null;
  text("last-gesture", last ? `${last.name} (${fmt(age, 1)} s ago)` : null);
}

function renderTelemetry(tm) {
  const t = tm || {};
  text("vehicle", t.speed_scale === "uncalibrated" ? `${t.vehicle} (speeds uncalibrated)` : t.vehicle);
  chip("link", t.link_alive ? "link ok" : "LINK LOST", t.link_alive ? "ok" : "bad");
  // A MAVLink vehicle's own failsafe settings, read at connect; amber when one is unsafe.
  const unsafe = t.failsafe_warnings || [];
  chip("failsafe", t.failsafe ? `failsafe ${t.failsafe}` : "", unsafe.length ? "warn" : "");
  $("failsafe").hidden = !t.failsafe;
  $("failsafe").title = unsafe.length ? unsafe.join("\n") : "vehicle failsafe settings";
  chip("flight", t.in_air ? "in air" : t.armed ? "armed" : "on ground", t.in_air ? "warn" : "");
  const battery = t.battery_pct;
  $("battery").textContent = fmt(battery, 0, " %");
  const bar = $("battery-bar");
  bar.style.width = battery === null || battery === undefined ? "0" : Math.max(0, Math.min(100, battery)) + "%";
  bar.classList.toggle("low", battery !== null && battery < 20);
  text("height", fmt(t.height_m, 2, " m"));
}

let lastPhotoT = null;
let seenState = false;

function flashForPhoto(photo) {
  if (!photo || photo.t === null) return;
  if (seenState && (lastPhotoT === null || photo.t > lastPhotoT)) {
    const flash = $("flash");
    flash.classList.remove("on");
    void flash.offsetWidth;  // restart the animation
    flash.classList.add("on");
  }
  lastPhotoT = photo.t;
}

// A teaching session (`gestures teach`): the prompt and its seconds, the frames kept, the outcome.
function renderTeaching(t) {
  text("teach-gesture", t.gesture);
  text("teach-user", t.user);
  const live = t.phase !== null && t.phase !== undefined;
  const recording = t.stage === "recording";
  text("teach-prompt", !recording ? (t.stage === "training" ? "training…" : "done")
    : live ? t.prompt : `recording ${t.source}`);
  $("teach-phase").textContent = !recording
    ? (t.training_s !== null && t.training_s !== undefined ? `${fmt(t.training_s, 0)} s` : "")
    : live ? `phase ${t.phase + 1} of ${t.phases} · ${fmt(t.seconds_left, 0)} s left` : "";
  $("teach-bar").style.width = recording && live && t.seconds_left !== null
    ? Math.max(0, Math.min(100, 100 * t.seconds_left / t.phase_s)) + "%" : "0";
  const unseen = $("teach-unseen");
  unseen.hidden = !recording || t.seen || t.frames === 0;
  unseen.textContent = `${t.user} not seen: step into the picture, face the camera`;
  $("teach-kept").textContent = `${t.kept} frame${t.kept === 1 ? "" : "s"} of ${t.user}`;
  $("teach-frames").textContent = `${t.frames} frame${t.frames === 1 ? "" : "s"} of ${t.source}`;
  const outcome = $("teach-outcome");
  outcome.hidden = !t.outcome;
  outcome.textContent = t.outcome || "";
  outcome.className = "outcome " + (t.stage || "");
}

function render(s) {
  document.body.classList.toggle("teaching", Boolean(s.teaching));
  if (s.teaching) {
    renderTeaching(s.teaching);
    seenState = true;
    latestState = s;
    return;
  }
  text("backend", s.backend);
  const autonomous = s.mode && s.mode !== "manual";
  chip("mode", s.mode || "—", autonomous ? "ok" : "");
  chip("action", s.action || "—", s.action === "emergency" ? "bad" : s.action === "land" ? "warn" : "");
  text("reason", s.reason);
  text("maneuver", s.maneuver);
  $("fps").textContent = fmt(s.fps, 1, " FPS");
  $("latency").textContent = fmt(s.latency_ms, 0, " ms");
  renderSetpoint(s.sent, s.requested);
  renderTelemetry(s.telemetry);
  renderFrame(s.frame, s);
  const list = $("warnings");
  list.replaceChildren(...(s.warnings || []).map((w) => {
    const li = document.createElement("li");
    if (typeof w === "string") {
      li.textContent = w;
      return li;
    }
    li.textContent = w.text;
    const when = document.createElement("span");
    when.className = "when";
    when.textContent = w.count > 1
      ? ` ×${w.count}, ${clock(w.first)}–${clock(w.last)}` : ` ${clock(w.last)}`;
    li.appendChild(when);
    return li;
  }));
  $("fault").hidden = !s.fault;
  $("fault").textContent = s.fault ? "FAULT: " + s.fault : "";
  flashForPhoto(s.photo);
  const recording = typeof s.recording_s === "number";
  $("rec").hidden = !recording;
  if (recording) {
    const m = Math.floor(s.recording_s / 60), sec = Math.floor(s.recording_s % 60);
    $("rec").textContent = `REC ${m}:${String(sec).padStart(2, "0")}`;
  }
  seenState = true;
  latestState = s;
}

const clock = (seconds) => new Date(seconds * 1000).toLocaleTimeString([], { hour12: false });

// --- liveness ----------------------------------------------------------------------------

let lastT = null;
let lastChange = Date.now();
let disconnected = false;

function showLiveness() {
  const teaching = latestState && latestState.teaching;
  if (teaching && teaching.outcome) {  // over, and it said how: the outcome stays readable
    $("stale").hidden = Date.now() - lastChange < STALE_MS;
    $("stale").textContent = "The teaching session is over: the command has ended";
    return;
  }
  const stale = Date.now() - lastChange >= STALE_MS;
  if (stale && !disconnected) {
    $("stale").textContent = (seenState ? "Disconnected since " + clock(lastChange / 1000) : "Waiting for the app")
      + ": no state from the app, nothing here is live";
  }
  disconnected = stale;
  document.body.classList.toggle("disconnected", stale);
  $("stale").hidden = !stale;
  if (stale) {  // what the vehicle does now is unknown: no pill may claim a link or a flight
    chip("link", "link ?", "unknown");
    chip("flight", "in air ?", "unknown");
  }
}

async function poll() {
  try {
    const response = await fetch("/api/state", { headers: AUTH, cache: "no-store" });
    if (response.ok) {
      const state = await response.json();
      if (state) {
        if (state.t !== lastT) { lastT = state.t; lastChange = Date.now(); }
        render(state);
      }
    }
  } catch (error) {
    // the app is gone or restarting: showLiveness says so
  } finally {
    showLiveness();
    setTimeout(poll, POLL_MS);
  }
}

startVideo();
poll();
