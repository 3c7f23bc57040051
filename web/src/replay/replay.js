// replay.html: a run drawn from its own samples (the C++ writer embeds them, render/replay).
// The scene is a 2D canvas: hulls at their poses, trails, the formation's triangles, the desired
// hand points, obstacles and collisions; uPlot draws the selected vessel's and the fleet's curves.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import './replay.css';
import { readMeta, readPayload, colours, fmt, showError } from '../common/data.js';

const SPEEDS = [0.1, 0.25, 0.5, 1, 2, 4, 8, 16, 32, 64];
const TRAIL_AGENTS = 300;      // more agents draw no trails (the selected one keeps its own)
const TRAIL_POINTS = 600;      // a trail's points, at most
const LINE_CAP = 20000;        // triangles and desired points in view, at most, else hidden
const DOT_PX = 1.5;            // a hull smaller than this many px is drawn as a dot
const FAST_DOTS = 2000;        // from this many dots on, they go straight into the pixels
const HULL_CAP = 15000;        // more hulls in view are drawn as dots

function load() {
  const meta = readMeta();
  if (meta.format !== 'flotilla-replay' || meta.version !== 1) throw new Error('not a replay of this version');
  const buffer = readPayload(meta.bytes);
  const S = meta.samples, n = meta.agents.length;
  let at = 0;
  const t = new Float64Array(buffer, at, S);
  at += 8 * S;
  const frame = {};
  for (const c of meta.frame_channels) { frame[c] = new Float32Array(buffer, at, S); at += 4 * S; }
  const ch = {};
  for (const c of meta.channels) { ch[c] = new Float32Array(buffer, at, S * n); at += 4 * S * n; }
  if (at !== meta.bytes) throw new Error('the data do not match the header\'s channels');
  return { meta, t, frame, ch, S, n };
}

function main() {
  const started = performance.now();
  const run = load();
  const { meta, t, frame, ch, S, n } = run;
  const ox = meta.origin[0], oy = meta.origin[1];
  const leader = meta.agents.map((a) => a.role === 'leader');
  const hulls = meta.agents.map((a) => a.hull);
  const reach = hulls.map((h) => h.reduce((m, p) => Math.max(m, Math.hypot(p[0], p[1])), 0));
  const triangles = Int32Array.from(meta.triangles.flat());
  const visible = new Int32Array(LINE_CAP + 1);

  // the fleet's error: the largest follower error at each sample
  const fleetError = new Float32Array(S);
  for (let k = 0; k < S; k++) {
    let m = 0;
    for (let a = 0; a < n; a++) if (!leader[a]) m = Math.max(m, ch.error[k * n + a]);
    fleetError[k] = m;
  }

  // the extent of everything drawn over the run, for "fit"
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  const grow = (x, y) => { if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y; };
  for (let i = 0; i < S * n; i += Math.max(1, Math.floor(S * n / 2e6))) grow(ch.x[i], ch.y[i]);
  for (let a = 0; a < n; a++) { grow(ch.x[a], ch.y[a]); grow(ch.x[(S - 1) * n + a], ch.y[(S - 1) * n + a]); }
  for (const o of meta.obstacles) for (const p of o.outline) grow(p[0] - ox, p[1] - oy);
  const maxReach = reach.reduce((m, r) => Math.max(m, r), 0);
  x0 -= maxReach; x1 += maxReach; y0 -= maxReach; y1 += maxReach;

  const $ = (id) => document.getElementById(id);
  $('title').textContent = meta.title;
  $('subtitle').textContent = `${meta.law} · ${n} agents · ${meta.status}` +
      (meta.stride > 1 ? ` · every ${meta.stride}th of ${meta.csv_samples} samples` : '');
  document.title = meta.title + ' · Flotilla replay';

  const canvas = $('scene');
  const ctx = canvas.getContext('2d');
  const view = { cx: (x0 + x1) / 2, cy: (y0 + y1) / 2, scale: 1, w: 1, h: 1, dpr: 1 };
  const state = { k: 0, time: t[0], playing: false, speed: 1, selected: -1, follow: false, dirty: true };
  const drawnXY = new Float32Array(2 * n);  // css px of each vessel as drawn last (NaN: not drawn)
  let image = null, pixels = null, hidden = '';
  let firstFrame = null;

  function fit() {
    const w = Math.max(x1 - x0, 1e-3), h = Math.max(y1 - y0, 1e-3);
    view.cx = (x0 + x1) / 2;
    view.cy = (y0 + y1) / 2;
    view.scale = Math.min(view.w / (w * 1.08), view.h / (h * 1.08));
    state.dirty = true;
  }
  function resize() {
    const r = canvas.parentElement.getBoundingClientRect();
    view.dpr = window.devicePixelRatio || 1;
    const first = view.w === 1;
    view.w = Math.max(1, Math.floor(r.width));
    view.h = Math.max(1, Math.floor(r.height));
    canvas.width = Math.round(view.w * view.dpr);
    canvas.height = Math.round(view.h * view.dpr);
    canvas.style.width = view.w + 'px';
    canvas.style.height = view.h + 'px';
    image = null;
    if (first) fit();
    state.dirty = true;
  }
  // data coordinates (relative to the origin) to css px
  const sx = (x) => view.w / 2 + (x - view.cx) * view.scale;
  const sy = (y) => view.h / 2 - (y - view.cy) * view.scale;

  function sampleAt(time) {
    let lo = 0, hi = S - 1;
    if (time <= t[0]) return 0;
    if (time >= t[hi]) return hi;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (t[mid] <= time) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function polygon(outline, dx, dy) {
    ctx.beginPath();
    outline.forEach((p, i) => {
      const X = sx(p[0] - dx), Y = sy(p[1] - dy);
      if (i) ctx.lineTo(X, Y); else ctx.moveTo(X, Y);
    });
    ctx.closePath();
  }

  function draw() {
    const k = state.k, base = k * n;
    if (state.follow && state.selected >= 0) {
      view.cx = ch.x[base + state.selected];
      view.cy = ch.y[base + state.selected];
    }
    ctx.setTransform(view.dpr, 0, 0, view.dpr, 0, 0);
    // the view in data coordinates, with a margin
    const margin = 50 / view.scale;
    const bx0 = view.cx - view.w / 2 / view.scale - margin, bx1 = view.cx + view.w / 2 / view.scale + margin;
    const by0 = view.cy - view.h / 2 / view.scale - margin, by1 = view.cy + view.h / 2 / view.scale + margin;
    let inView = 0;
    for (let a = 0; a < n; a++) {
      const x = ch.x[base + a], y = ch.y[base + a];
      if (x >= bx0 && x <= bx1 && y >= by0 && y <= by1) inView++;
    }
    // dots when hulls are too small to see, or too many to draw as hulls at a frame rate
    const dots = maxReach * view.scale < DOT_PX || inView > HULL_CAP;
    let fast = false;
    if (dots && inView >= FAST_DOTS) {
      if (!image || image.width !== canvas.width || image.height !== canvas.height) {
        image = ctx.createImageData(canvas.width, canvas.height);
        pixels = new Uint32Array(image.data.buffer);
      }
      fast = true;
      pixels.fill(0xffffffff);
      const W = canvas.width, H = canvas.height, d = view.dpr;
      const lc = 0xff2827d6, fc = 0xffb4771f;  // ABGR: the leaders' and followers' colours
      for (let a = 0; a < n; a++) {
        const X = sx(ch.x[base + a]), Y = sy(ch.y[base + a]);
        const px = Math.round(X * d - 1), py = Math.round(Y * d - 1);
        if (px < 0 || py < 0 || px + 2 > W || py + 2 > H) { drawnXY[2 * a] = NaN; drawnXY[2 * a + 1] = NaN; continue; }
        drawnXY[2 * a] = X; drawnXY[2 * a + 1] = Y;
        const c = leader[a] ? lc : fc, i = py * W + px;
        pixels[i] = c; pixels[i + 1] = c; pixels[i + W] = c; pixels[i + W + 1] = c;
      }
      ctx.putImageData(image, 0, 0);
    } else {
      ctx.fillStyle = '#ffffff';
      ctx.fillRect(0, 0, view.w, view.h);
    }
    grid();
    // obstacles
    ctx.fillStyle = colours.obstacle;
    for (const o of meta.obstacles) { polygon(o.outline, ox, oy); ctx.fill(); }
    // trails: each vessel's path so far
    const trails = n <= TRAIL_AGENTS ? [...Array(n).keys()] : state.selected >= 0 ? [state.selected] : [];
    if (k > 0) {
      const step = Math.max(1, Math.ceil(k / TRAIL_POINTS));
      ctx.lineWidth = 1.2;
      for (const a of trails) {
        ctx.strokeStyle = leader[a] ? 'rgba(214,39,40,0.35)' : 'rgba(31,119,180,0.35)';
        ctx.beginPath();
        ctx.moveTo(sx(ch.x[a]), sy(ch.y[a]));
        for (let j = step; j < k; j += step) ctx.lineTo(sx(ch.x[j * n + a]), sy(ch.y[j * n + a]));
        ctx.lineTo(sx(ch.x[base + a]), sy(ch.y[base + a]));
        ctx.stroke();
      }
    }
    // the formation's triangles between hand points, and the desired hand points (those in view)
    const hx = ch.hx, hy = ch.hy;
    const seen = (i) => { const x = hx[i], y = hy[i]; return x >= bx0 && x <= bx1 && y >= by0 && y <= by1; };
    let count = 0;
    for (let j = 0; j < triangles.length && count <= LINE_CAP; j += 3) {
      if (seen(base + triangles[j]) || seen(base + triangles[j + 1]) || seen(base + triangles[j + 2])) visible[count++] = j;
    }
    hidden = inView > HULL_CAP && maxReach * view.scale >= DOT_PX ? `${inView} vessels in view, drawn as dots: zoom in to see their hulls. ` : '';
    if (count > LINE_CAP) {
      hidden += `${triangles.length / 3} triangles: zoom in to see them`;
    } else {
      ctx.strokeStyle = colours.triangle;
      ctx.lineWidth = 0.8;
      ctx.beginPath();
      for (let v = 0; v < count; v++) {
        const j = visible[v];
        for (let e = 0; e < 3; e++) {
          const a = base + triangles[j + e], b = base + triangles[j + (e + 1) % 3];
          ctx.moveTo(sx(hx[a]), sy(hy[a]));
          ctx.lineTo(sx(hx[b]), sy(hy[b]));
        }
      }
      ctx.stroke();
      ctx.strokeStyle = colours.desired;
      ctx.lineWidth = 1.5;
      ctx.beginPath();
      let shown = 0;
      const dx = ch.hx_des, dy = ch.hy_des;
      for (let a = 0; a < n && shown <= LINE_CAP; a++) {
        const x = dx[base + a], y = dy[base + a];
        if (leader[a] || x < bx0 || x > bx1 || y < by0 || y > by1) continue;
        const X = sx(x), Y = sy(y);
        ctx.moveTo(X + 3.5, Y);
        ctx.arc(X, Y, 3.5, 0, 2 * Math.PI);
        shown++;
      }
      ctx.stroke();
    }
    // hulls
    if (!fast) {
      for (const role of [false, true]) {
        ctx.fillStyle = role ? colours.leader : colours.follower;
        ctx.beginPath();
        for (let a = 0; a < n; a++) {
          if (leader[a] !== role) continue;
          const x = ch.x[base + a], y = ch.y[base + a];
          if (x < bx0 - reach[a] || x > bx1 + reach[a] || y < by0 - reach[a] || y > by1 + reach[a]) { drawnXY[2 * a] = NaN; drawnXY[2 * a + 1] = NaN; continue; }
          const X = sx(x), Y = sy(y), psi = ch.psi[base + a];
          drawnXY[2 * a] = X; drawnXY[2 * a + 1] = Y;
          if (dots) { ctx.rect(X - 1, Y - 1, 2, 2); continue; }
          const c = Math.cos(psi), s = Math.sin(psi);
          hulls[a].forEach((p, i) => {
            const px = X + (c * p[0] - s * p[1]) * view.scale, py = Y - (s * p[0] + c * p[1]) * view.scale;
            if (i) ctx.lineTo(px, py); else ctx.moveTo(px, py);
          });
          // no closePath: fill closes each subpath, and closePath makes a long path quadratic in Chromium
        }
        ctx.fill();
      }
    }
    // collisions in progress, and the selected vessel
    ctx.lineWidth = 2.5;
    ctx.strokeStyle = colours.collision;
    for (const c of meta.collisions) {
      if (state.time < c.start || (c.end !== null && state.time >= c.end)) continue;
      for (const a of [c.a, c.b]) {
        if (a >= n) continue;
        ctx.beginPath();
        ctx.arc(sx(ch.x[base + a]), sy(ch.y[base + a]), Math.max(8, reach[a] * view.scale + 4), 0, 2 * Math.PI);
        ctx.stroke();
      }
    }
    if (state.selected >= 0) {
      const a = state.selected;
      ctx.strokeStyle = '#000000';
      ctx.lineWidth = 1.5;
      ctx.setLineDash([4, 3]);
      ctx.beginPath();
      ctx.arc(sx(ch.x[base + a]), sy(ch.y[base + a]), Math.max(9, reach[a] * view.scale + 5), 0, 2 * Math.PI);
      ctx.stroke();
      ctx.setLineDash([]);
    }
    $('note').textContent = hidden;
    $('clock').textContent = `t = ${t[k].toFixed(2)} s of ${t[S - 1].toFixed(2)} s · sample ${k + 1}/${S} · ×${state.speed}`;
    $('timeline').value = String(k);
    $('play').textContent = state.playing ? '❚❚' : '▶';
    panel();
    for (const p of plots) p.redraw(false, false);
    fleet.redraw(false, false);
    if (firstFrame === null) firstFrame = performance.now();
    state.dirty = false;
  }

  function grid() {
    // lines every 1, 2 or 5 × 10^k m, about 80 px apart; counted, so that no zoom makes them endless
    const raw = 80 / view.scale, p = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = raw / p < 2 ? 2 * p : raw / p < 5 ? 5 * p : 10 * p;
    const wx0 = view.cx - view.w / 2 / view.scale + ox, wy0 = view.cy - view.h / 2 / view.scale + oy;
    const i0 = Math.ceil(wx0 / step), j0 = Math.ceil(wy0 / step);
    const nx = Math.min(200, Math.ceil(view.w / view.scale / step) + 1), ny = Math.min(200, Math.ceil(view.h / view.scale / step) + 1);
    ctx.strokeStyle = '#ececec';
    ctx.lineWidth = 1;
    ctx.fillStyle = '#9a9a9a';
    ctx.font = '10px sans-serif';
    ctx.beginPath();
    for (let i = 0; i < nx; i++) { const X = sx((i0 + i) * step - ox); ctx.moveTo(X, 0); ctx.lineTo(X, view.h); }
    for (let j = 0; j < ny; j++) { const Y = sy((j0 + j) * step - oy); ctx.moveTo(0, Y); ctx.lineTo(view.w, Y); }
    ctx.stroke();
    for (let i = 0; i < nx; i++) ctx.fillText(+((i0 + i) * step).toPrecision(6) + ' m', sx((i0 + i) * step - ox) + 2, view.h - 4);
    for (let j = 0; j < ny; j++) ctx.fillText(+((j0 + j) * step).toPrecision(6) + ' m', 2, sy((j0 + j) * step - oy) - 2);
  }

  // the selected vessel's values and curves
  const plots = [];
  let plotted = -2;
  function values(a, k) {
    const i = k * n + a;
    const rows = [['agent', meta.agents[a].name], ['role', `${meta.agents[a].role} ${meta.agents[a].kind}`], ['t', fmt(t[k]) + ' s'],
      ['x, y', `${(ch.x[i] + ox).toFixed(3)}, ${(ch.y[i] + oy).toFixed(3)} m`],
      ['ψ', fmt(ch.psi[i]) + ' rad'], ['error', fmt(ch.error[i]) + ' m'], ['F', fmt(ch.F[i]) + ' N'], ['T', fmt(ch.T[i]) + ' N·m']];
    if (ch.gamma && !Number.isNaN(ch.gamma[i])) rows.push(['γ', fmt(ch.gamma[i])]);
    if (ch.F_saturated) rows.push(['saturated', (ch.F_saturated[i] ? 'F ' : '') + (ch.T_saturated[i] ? 'T' : '') || 'no']);
    return rows;
  }
  function table(rows) {
    return '<table>' + rows.map(([k, v]) => `<tr><th>${k}</th><td>${escape(String(v))}</td></tr>`).join('') + '</table>';
  }
  function panel() {
    const a = state.selected;
    $('info').innerHTML = a < 0 ? '<p class="hint">Click a vessel for its values and curves.</p>' : table(values(a, state.k));
    if (plotted !== a) makePlots(a);
  }
  function series(a, c) {
    const out = new Float64Array(S);
    for (let k = 0; k < S; k++) out[k] = ch[c][k * n + a];
    return out;
  }
  const cursor = () => ({
    hooks: {
      draw: [(u) => {
        const X = u.valToPos(state.time < t[0] ? t[0] : t[state.k], 'x', true);
        const c = u.ctx;
        c.save();
        c.strokeStyle = '#d00';
        c.lineWidth = 1.5 * devicePixelRatio;
        c.beginPath();
        c.moveTo(X, u.bbox.top);
        c.lineTo(X, u.bbox.top + u.bbox.height);
        c.stroke();
        c.restore();
      }],
    },
  });
  function makePlots(a) {
    for (const p of plots.splice(0)) p.destroy();
    const box = $('plots');
    box.innerHTML = '';
    plotted = a;
    if (a < 0) return;
    const width = Math.max(200, box.clientWidth - 8);
    const add = (title, list) => {
      const div = document.createElement('div');
      box.appendChild(div);
      const opts = {
        title, width, height: 110, plugins: [cursor()], legend: { show: false },
        cursor: { drag: { x: false, y: false } },
        scales: { x: { time: false } },
        series: [{ label: 't (s)' }, ...list.map(([label], i) => ({ label, stroke: colours.curves[i], width: 1.2 }))],
        axes: [{}, { size: 55 }],
      };
      plots.push(new uPlot(opts, [t, ...list.map(([, d]) => d)], div));
    };
    add('error (m)', [['error', series(a, 'error')]]);
    add('F (N)', [['F', series(a, 'F')]]);
    add('T (N·m)', [['T', series(a, 'T')]]);
    if (ch.gamma && !leader[a]) add('γ', [['γ', series(a, 'gamma')]]);
    if (ch.F_saturated) add('saturated (1: at a limit)', [['F', series(a, 'F_saturated')], ['T', series(a, 'T_saturated')]]);
  }

  // the fleet's curves under the timeline; a click there seeks
  const fleetDiv = $('fleet');
  const collisionBands = {
    hooks: {
      drawClear: [(u) => {
        const c = u.ctx;
        c.save();
        c.fillStyle = 'rgba(255,0,255,0.18)';
        for (const e of meta.collisions) {
          const a = u.valToPos(e.start, 'x', true), b = u.valToPos(e.end === null ? t[S - 1] : e.end, 'x', true);
          c.fillRect(a, u.bbox.top, Math.max(2, b - a), u.bbox.height);
        }
        c.restore();
      }],
    },
  };
  // the closest footprints (two vessels', a vessel's from an obstacle), where the run logged them
  const fleetSeries = [{ label: 't (s)' }, { label: 'largest follower error (m)', stroke: colours.follower, width: 1.2, scale: 'm' },
    { label: 'shape error (rad)', stroke: colours.curves[1], width: 1.2, scale: 'rad' }];
  const fleetData = [t, fleetError, frame.shape_error];
  for (const [c, label, stroke] of [['separation', 'closest hulls (m)', colours.curves[3]], ['clearance', 'closest to an obstacle (m)', colours.curves[6]]]) {
    if (!frame[c].some((v) => Number.isFinite(v))) continue;
    fleetSeries.push({ label, stroke, width: 1, scale: 'm', dash: [4, 3] });
    fleetData.push(Array.from(frame[c], (v) => (Number.isFinite(v) ? v : null)));
  }
  const fleet = new uPlot({
    width: Math.max(300, fleetDiv.clientWidth - 20), height: 150, plugins: [cursor(), collisionBands],
    cursor: { drag: { x: false, y: false } },
    scales: { x: { time: false }, m: { auto: true }, rad: { auto: true } },
    series: fleetSeries,
    axes: [{}, { scale: 'm', size: 55 }, { scale: 'rad', side: 1, size: 55, grid: { show: false } }],
  }, fleetData, fleetDiv);
  fleet.over.addEventListener('click', (e) => {
    const r = fleet.over.getBoundingClientRect();
    seekTime(fleet.posToVal(e.clientX - r.left, 'x'));
  });

  // controls
  const timeline = $('timeline');
  timeline.max = String(S - 1);
  timeline.addEventListener('input', () => seekSample(+timeline.value));
  const speed = $('speed');
  for (const s of SPEEDS) { const o = document.createElement('option'); o.value = String(s); o.textContent = '×' + s; speed.appendChild(o); }
  speed.value = '1';
  speed.addEventListener('change', () => setSpeed(+speed.value));
  $('play').addEventListener('click', () => (state.playing ? pause() : play()));
  $('back').addEventListener('click', () => step(-1));
  $('forward').addEventListener('click', () => step(1));
  $('fit').addEventListener('click', fit);
  const follow = $('follow');
  follow.addEventListener('change', () => { state.follow = follow.checked; state.dirty = true; });

  function seekSample(k) {
    state.k = Math.max(0, Math.min(S - 1, Math.round(k)));
    state.time = t[state.k];
    state.dirty = true;
  }
  function seekTime(time) { state.time = Math.max(t[0], Math.min(t[S - 1], time)); state.k = sampleAt(state.time); state.dirty = true; }
  function play() { if (state.k >= S - 1) seekSample(0); state.playing = true; last = null; state.dirty = true; }
  function pause() { state.playing = false; state.dirty = true; }
  function step(d) { pause(); seekSample(state.k + d); }
  function setSpeed(s) { state.speed = s; speed.value = String(s); state.dirty = true; }
  function faster(d) {
    const i = SPEEDS.indexOf(state.speed);
    setSpeed(SPEEDS[Math.max(0, Math.min(SPEEDS.length - 1, (i < 0 ? 3 : i) + d))]);
  }
  function select(a) {
    state.selected = a;
    if (a < 0) { state.follow = false; follow.checked = false; }
    state.dirty = true;
  }
  window.addEventListener('keydown', (e) => {
    if (e.target.tagName === 'SELECT' || e.target.tagName === 'INPUT' && e.target.type !== 'range') return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;  // the browser's own shortcuts (zoom, find)
    if (e.key === ' ') { e.preventDefault(); state.playing ? pause() : play(); }
    else if (e.key === 'ArrowRight') { e.preventDefault(); step(e.shiftKey ? 10 : 1); }
    else if (e.key === 'ArrowLeft') { e.preventDefault(); step(e.shiftKey ? -10 : -1); }
    else if (e.key === '+' || e.key === '=') faster(1);
    else if (e.key === '-' || e.key === '_') faster(-1);
    else if (e.key === 'Home') seekSample(0);
    else if (e.key === 'End') seekSample(S - 1);
    else if (e.key === 'f' && state.selected >= 0) { state.follow = !state.follow; follow.checked = state.follow; state.dirty = true; }
  });

  // pointer: hover names, click selects, drag pans, the wheel zooms about the pointer
  function hit(X, Y) {
    let best = -1, bestD = Infinity;
    for (let a = 0; a < n; a++) {
      const dx = drawnXY[2 * a] - X, dy = drawnXY[2 * a + 1] - Y, d = dx * dx + dy * dy;
      const r = Math.max(8, reach[a] * view.scale);
      if (d <= r * r && d < bestD) { best = a; bestD = d; }
    }
    return best;
  }
  let drag = null;
  const tooltip = $('tooltip');
  canvas.addEventListener('mousedown', (e) => { drag = { x: e.offsetX, y: e.offsetY, cx: view.cx, cy: view.cy, moved: false }; });
  window.addEventListener('mouseup', (e) => {
    if (drag && !drag.moved && e.target === canvas) select(hit(e.offsetX, e.offsetY));
    drag = null;
  });
  canvas.addEventListener('mousemove', (e) => {
    if (drag) {
      const dx = e.offsetX - drag.x, dy = e.offsetY - drag.y;
      if (Math.abs(dx) + Math.abs(dy) > 3) drag.moved = true;
      if (drag.moved) {
        view.cx = drag.cx - dx / view.scale;
        view.cy = drag.cy + dy / view.scale;
        state.follow = false;
        follow.checked = false;
        state.dirty = true;
      }
      return;
    }
    const a = hit(e.offsetX, e.offsetY);
    if (a < 0) { tooltip.style.display = 'none'; return; }
    const i = state.k * n + a;
    tooltip.innerHTML = `<b>${escape(meta.agents[a].name)}</b> ${meta.agents[a].role} ${meta.agents[a].kind}<br>error ${fmt(ch.error[i])} m`;
    tooltip.style.left = e.offsetX + 14 + 'px';
    tooltip.style.top = e.offsetY + 10 + 'px';
    tooltip.style.display = 'block';
  });
  canvas.addEventListener('mouseleave', () => { tooltip.style.display = 'none'; });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    const f = Math.exp(-e.deltaY * 0.0015);
    const wx = view.cx + (e.offsetX - view.w / 2) / view.scale, wy = view.cy - (e.offsetY - view.h / 2) / view.scale;
    view.scale = Math.min(1e6, Math.max(1e-6, view.scale * f));  // px per m
    view.cx = wx - (e.offsetX - view.w / 2) / view.scale;
    view.cy = wy + (e.offsetY - view.h / 2) / view.scale;
    state.dirty = true;
  }, { passive: false });

  // playback
  let last = null, bench = null;
  function frameLoop(now) {
    if (bench) {
      seekSample((state.k + 1) % S);
      bench.frames++;
    } else if (state.playing) {
      if (last !== null) {
        state.time = Math.min(t[S - 1], state.time + (now - last) / 1000 * state.speed);
        const k = sampleAt(state.time);
        if (k !== state.k) { state.k = k; state.dirty = true; }
        if (state.time >= t[S - 1]) { state.playing = false; state.dirty = true; }
      }
      last = now;
    }
    if (state.dirty) draw();
    requestAnimationFrame(frameLoop);
  }

  new ResizeObserver(() => { resize(); draw(); }).observe(canvas.parentElement);
  window.addEventListener('resize', () => fleet.setSize({ width: Math.max(300, fleetDiv.clientWidth - 20), height: 150 }));
  resize();
  draw();
  requestAnimationFrame(frameLoop);

  // what the tests and benchmarks read
  window.flotillaReplay = {
    meta,
    loadMs: performance.now() - started,
    firstFrameMs: () => firstFrame,
    state: () => ({ sample: state.k, time: t[state.k], clock: state.time, playing: state.playing, speed: state.speed,
      selected: state.selected >= 0 ? meta.agents[state.selected].name : null, follow: state.follow }),
    view: () => ({ cx: view.cx + ox, cy: view.cy + oy, scale: view.scale, width: view.w, height: view.h }),
    toScreen: (x, y) => [sx(x - ox), sy(y - oy)],  // world m to css px of the canvas
    setView: (cx, cy, scale) => { view.cx = cx - ox; view.cy = cy - oy; view.scale = scale; state.follow = false; draw(); },
    drawn: () => meta.agents.map((a, i) => ({ name: a.name, x: drawnXY[2 * i], y: drawnXY[2 * i + 1] })),
    seekSample: (k) => { seekSample(k); draw(); },
    seekTime: (time) => { seekTime(time); draw(); },
    select: (name) => { select(meta.agents.findIndex((a) => a.name === name)); draw(); },
    // frames drawn per second over `ms`, each a new sample
    fps: (ms) => new Promise((done) => {
      bench = { frames: 0 };
      const t0 = performance.now();
      setTimeout(() => { const f = bench.frames; bench = null; done(f / ((performance.now() - t0) / 1000)); }, ms);
    }),
  };
}

function escape(s) {
  return s.replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);
}

try {
  main();
} catch (e) {
  showError(e.message);
  throw e;
}
