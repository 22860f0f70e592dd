// stereonav live view: draws what the server pushes (Server-Sent Events) and sends goals and stops.
'use strict';

const token = new URLSearchParams(location.search).get('token');
const withToken = (path) => (token ? `${path}?token=${encodeURIComponent(token)}` : path);
const $ = (id) => document.getElementById(id);

const view = {
  state: null,   // the latest state event
  frame: null,   // the latest frame event (arcs, grid geometry, image size)
  map: null,     // the latest map event (picture scale)
  tracks: { estimated: [], truth: [], goal: null },
  frames: 0,     // frames drawn
  maps: 0,       // map pictures drawn
  ended: null,   // the end event
  history: [],   // the latest states: {time_s, layer, v_mps, omega_radps, control}
  recorded: false, // stereonav view LOG: a recording with a time slider, no commands
  timeline: null,  // the timeline event: {start_s, end_s, summary, end}
  seeks: 0,        // seek requests answered
};
window.stereonav = view;

function message(text, isError) {
  const m = $('message');
  m.textContent = text;
  m.className = isError ? 'error' : '';
}

function loadImage(url) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = reject;
    img.src = url;
  });
}

function drawImage(canvas, img) {
  if (canvas.width !== img.width || canvas.height !== img.height) {
    canvas.width = img.width;
    canvas.height = img.height;
  }
  canvas.getContext('2d').drawImage(img, 0, 0);
}

// --- the local map: level-frame metres -> picture pixels (forward up, left left), as the server draws it
function levelToLocal(g, x, y) {
  const s = g.px_per_cell;
  return [((g.y_min_m + g.rows * g.cell_m - y) / g.cell_m) * s, ((g.x_min_m + g.cols * g.cell_m - x) / g.cell_m) * s];
}

let localBase = null;
let hoverArc = -1;

function drawLocal() {
  const f = view.frame;
  if (!f || !localBase) return;
  const c = $('local');
  drawImage(c, localBase);
  const ctx = c.getContext('2d');
  f.arcs.forEach((a, i) => {
    ctx.beginPath();
    a.points.forEach(([x, y], k) => {
      const [u, v] = levelToLocal(f.grid, x, y);
      if (k === 0) ctx.moveTo(u, v);
      else ctx.lineTo(u, v);
    });
    ctx.strokeStyle = a.chosen ? '#ffffff' : a.feasible ? '#7ddc6f' : '#e05555';
    ctx.lineWidth = a.chosen ? 4 : i === hoverArc ? 3 : 1.5;
    ctx.stroke();
  });
}

function nearestArc(u, v) {
  const f = view.frame;
  if (!f) return -1;
  let best = -1;
  let bestD = 8; // px
  f.arcs.forEach((a, i) => {
    for (const [x, y] of a.points) {
      const [pu, pv] = levelToLocal(f.grid, x, y);
      const d = Math.hypot(pu - u, pv - v);
      if (d < bestD) {
        bestD = d;
        best = i;
      }
    }
  });
  return best;
}

function canvasPoint(canvas, event) {
  const r = canvas.getBoundingClientRect();
  return [((event.clientX - r.left) * canvas.width) / r.width, ((event.clientY - r.top) * canvas.height) / r.height];
}

// --- the world map: world metres <-> picture pixels (the bottom row is y0)
view.worldToCanvas = (x, y) => {
  const m = view.map;
  if (!m) return null;
  return [(x - m.x0_m) * m.px_per_m, m.size[1] - (y - m.y0_m) * m.px_per_m];
};
view.canvasToWorld = (u, v) => {
  const m = view.map;
  if (!m) return null;
  return [m.x0_m + u / m.px_per_m, m.y0_m + (m.size[1] - v) / m.px_per_m];
};

let worldBase = null;

function drawWorld() {
  if (!worldBase || !view.map) return;
  const c = $('world');
  drawImage(c, worldBase);
  const ctx = c.getContext('2d');
  const line = (points, colour, width) => {
    if (points.length < 2) return;
    ctx.beginPath();
    points.forEach(([x, y], k) => {
      const [u, v] = view.worldToCanvas(x, y);
      if (k === 0) ctx.moveTo(u, v);
      else ctx.lineTo(u, v);
    });
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.stroke();
  };
  line(view.tracks.truth, '#0044ff', 3);
  line(view.tracks.estimated, '#ff9900', 2);
  const g = view.tracks.goal;
  if (g && view.state && view.state.goal) {
    const [u, v] = view.worldToCanvas(g[0], g[1]);
    ctx.strokeStyle = '#ff00ff';
    ctx.lineWidth = 3;
    ctx.beginPath();
    ctx.moveTo(u - 9, v - 9); ctx.lineTo(u + 9, v + 9);
    ctx.moveTo(u + 9, v - 9); ctx.lineTo(u - 9, v + 9);
    ctx.stroke();
  }
  if (view.state) {
    const p = view.state.pose;
    const [u, v] = view.worldToCanvas(p.x_m, p.y_m);
    const yaw = (p.yaw_deg * Math.PI) / 180;
    ctx.fillStyle = '#ffcc00';
    ctx.beginPath();
    ctx.arc(u, v, 6, 0, 2 * Math.PI);
    ctx.fill();
    ctx.strokeStyle = '#ffcc00';
    ctx.beginPath();
    ctx.moveTo(u, v);
    ctx.lineTo(u + 16 * Math.cos(yaw), v - 16 * Math.sin(yaw));
    ctx.stroke();
  }
}

function showState(s) {
  view.state = s;
  view.history.push({ time_s: s.time_s, layer: s.layer, v_mps: s.command.v_mps, omega_radps: s.command.omega_radps, control: s.control });
  if (view.history.length > 3000) view.history.splice(0, 1000);
  $('time').textContent = `${s.time_s.toFixed(1)} s`;
  $('layer').textContent = s.layer;
  $('pose').textContent = `x ${s.pose.x_m.toFixed(2)} m, y ${s.pose.y_m.toFixed(2)} m, yaw ${s.pose.yaw_deg.toFixed(1)}°`;
  $('command').textContent = `v ${s.command.v_mps.toFixed(2)} m/s, ω ${s.command.omega_radps.toFixed(2)} rad/s`;
  $('goal').textContent = s.goal
    ? `(${s.goal[0].toFixed(2)}, ${s.goal[1].toFixed(2)}); reached so far: ${s.goals_reached}`
    : `none: click the map or the image (reached so far: ${s.goals_reached})`;
  $('control').textContent = s.running ? s.control : 'mission ended';
  if (view.recorded) {
    if (view.timeline) $('slidertime').textContent = `${s.time_s.toFixed(1)} of ${view.timeline.end_s.toFixed(1)} s`;
    else $('slidertime').textContent = `replaying the log: ${s.time_s.toFixed(1)} of ${view.duration_s.toFixed(1)} s`;
  }
  const p = s.positioning;
  $('compass').textContent = `${p.compass_used} used, ${p.compass_rejected} rejected`;
  $('visual').textContent = `${p.visual_used} used, ${p.visual_rejected} rejected`;
  drawWorld();
}

async function showFrame(f) {
  const [left, disparity, local] = await Promise.all([loadImage(f.left), loadImage(f.disparity), loadImage(f.local_map)]);
  view.frame = f;
  drawImage($('left'), left);
  drawImage($('disparity'), disparity);
  localBase = local;
  drawLocal();
  const t = f.times_ms;
  $('times').textContent =
    `match ${t.match.toFixed(1)}, grid ${t.grid.toFixed(1)}, evaluate ${t.evaluate.toFixed(2)}, ` +
    `fuse ${t.fuse.toFixed(2)}, plan ${t.plan.toFixed(3)} ms`;
  const feasible = f.arcs.filter((a) => a.feasible).length;
  $('plan').textContent = `${feasible} of ${f.arcs.length} arcs feasible (${f.plan_status})`;
  view.frames += 1;
}

async function showMap(m) {
  worldBase = await loadImage(m.image);
  view.map = m;
  drawWorld();
  view.maps += 1;
}

async function post(path, body) {
  try {
    const r = await fetch(withToken(path), {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: body === undefined ? '{}' : JSON.stringify(body),
    });
    const answer = await r.json();
    if (!r.ok) {
      message(`refused: ${answer.error}`, true);
      return null;
    }
    return answer;
  } catch (e) {
    message(`the robot does not answer (${e})`, true);
    return null;
  }
}

async function sendGoal(body, what) {
  const a = await post('/api/goal', body);
  if (a) message(`${what}: goal (${a.goal[0].toFixed(2)}, ${a.goal[1].toFixed(2)}) sent`, false);
}

const recordedRefusal = () => {
  if (view.recorded) message('a recorded run takes no goals: move the time slider to see its moments', true);
  return view.recorded;
};

$('left').addEventListener('click', (e) => {
  if (!view.frame || recordedRefusal()) return;
  const [u, v] = canvasPoint($('left'), e);
  sendGoal({ u: Math.round(u), v: Math.round(v) }, `pixel (${Math.round(u)}, ${Math.round(v)})`);
});
$('world').addEventListener('click', (e) => {
  if (!view.map || recordedRefusal()) return;
  const [u, v] = canvasPoint($('world'), e);
  const [x, y] = view.canvasToWorld(u, v);
  sendGoal({ x, y }, 'map click');
});
$('local').addEventListener('mousemove', (e) => {
  const [u, v] = canvasPoint($('local'), e);
  const i = nearestArc(u, v);
  if (i !== hoverArc) {
    hoverArc = i;
    drawLocal();
  }
  const a = i >= 0 ? view.frame.arcs[i] : null;
  $('arcinfo').textContent = a
    ? `arc ${i} (${a.diameter_m < 0 ? 'straight' : `diameter ${a.diameter_m.toFixed(2)} m`}): ` +
      (a.chosen ? 'chosen' : a.feasible ? 'feasible' : `infeasible: ${a.reason}`)
    : '\u00a0';
});
$('estop').addEventListener('click', () => post('/api/estop').then((a) => a && message('emergency stop: motors held at zero', false)));
$('resume').addEventListener('click', () => post('/api/resume').then((a) => a && message('resumed', false)));
$('stop').addEventListener('click', () => post('/api/stop').then((a) => a && message('stopping the mission', false)));

// --- a recording's time slider (stereonav view LOG): the server sends the moment asked for
let seekInFlight = false;
let seekWanted = null;
async function seek(timeS) {
  seekWanted = timeS;
  if (seekInFlight) return; // the latest wish is sent when this one is answered
  seekInFlight = true;
  while (seekWanted !== null) {
    const t = seekWanted;
    seekWanted = null;
    if (await post('/api/seek', { time_s: t })) view.seeks += 1;
  }
  seekInFlight = false;
}
view.seek = (timeS) => {
  $('slider').value = String(timeS);
  return seek(timeS);
};

let playTimer = null;
function stopPlaying() {
  clearInterval(playTimer);
  playTimer = null;
  $('play').textContent = 'Play';
}
$('play').addEventListener('click', () => {
  if (playTimer) {
    stopPlaying();
    return;
  }
  const slider = $('slider');
  if (Number(slider.value) >= view.timeline.end_s) slider.value = String(view.timeline.start_s);
  $('play').textContent = 'Pause';
  let last = performance.now();
  playTimer = setInterval(() => {
    const now = performance.now();
    const t = Math.min(view.timeline.end_s, Number(slider.value) + (now - last) / 1000);
    last = now;
    slider.value = String(t);
    seek(t);
    if (t >= view.timeline.end_s) stopPlaying();
  }, 100);
});
$('slider').addEventListener('input', () => {
  stopPlaying();
  seek(Number($('slider').value));
});

const events = new EventSource(withToken('/events'));
events.addEventListener('hello', (e) => {
  const h = JSON.parse(e.data);
  $('title').textContent = `— ${h.title}${h.simulated ? ' (simulated)' : ''}${h.recorded ? ', recorded' : ''}`;
  document.title = `stereonav: ${h.title}`;
  view.recorded = h.recorded;
  view.duration_s = h.duration_s;
  if (h.recorded) {
    document.querySelector('header .buttons').hidden = true;
    $('timeline').hidden = false;
  }
});
events.addEventListener('timeline', (e) => {
  const t = JSON.parse(e.data);
  view.timeline = t;
  const slider = $('slider');
  slider.min = String(t.start_s);
  slider.max = String(t.end_s);
  slider.value = String(t.end_s);
  slider.disabled = false;
  $('play').disabled = false;
  $('timelinenote').textContent = t.summary + (t.end ? `; the mission ended ${t.end.status} (${t.end.reason})` : '');
  if (view.state) $('slidertime').textContent = `${view.state.time_s.toFixed(1)} of ${t.end_s.toFixed(1)} s`;
});
events.addEventListener('state', (e) => showState(JSON.parse(e.data)));
events.addEventListener('frame', (e) => showFrame(JSON.parse(e.data)));
events.addEventListener('map', (e) => showMap(JSON.parse(e.data)));
events.addEventListener('tracks', (e) => {
  view.tracks = JSON.parse(e.data);
  drawWorld();
});
events.addEventListener('end', (e) => {
  view.ended = JSON.parse(e.data);
  message(`mission ended: ${view.ended.status} (${view.ended.reason})`, false);
  events.close();
});
events.onerror = () => {
  if (!view.ended) message('connection to the robot lost; retrying…', true);
};
