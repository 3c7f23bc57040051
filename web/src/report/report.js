// report.html: a study's settings, its results table (sort, filter by parameter and outcome),
// each metric against each parameter (hover a point for its run's row), the convergence rate, and
// a link to each saved run's replay. The data are the study's own files, embedded by the C++
// writer (render/replay/report.cc): study.json, and results.csv as its text, parsed here.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import './report.css';
import { readMeta, colours, fmt, showError } from '../common/data.js';

const PAGE = 1000;  // table rows at a time

// RFC 4180, as the study writes it (a reason may be quoted, with doubled quotes)
function parseCsv(text) {
  const rows = [];
  let row = [], field = '', quoted = false;
  for (let i = 0; i < text.length; i++) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') { field += '"'; i++; } else if (c === '"') quoted = false; else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ',') { row.push(field); field = ''; }
    else if (c === '\n') { row.push(field); rows.push(row); row = []; field = ''; }
    else if (c !== '\r') field += c;
  }
  if (field !== '' || row.length) { row.push(field); rows.push(row); }
  return rows;
}

const escape = (s) => String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);

function main() {
  const meta = readMeta();
  if (meta.format !== 'flotilla-report' || meta.version !== 1) throw new Error('not a study report of this version');
  const table = parseCsv(meta.results_csv);
  const header = table[0];
  const rows = table.slice(1);
  for (const r of rows) if (r.length !== header.length) throw new Error(`a row of results.csv has ${r.length} fields, its header ${header.length}`);
  const study = meta.study.study || {};
  const parameters = [...(study.grid || []).map((g) => g.parameter), ...(study.random || []).map((r) => r.parameter)];
  const metrics = study.metrics || header.filter((h) => !['index', 'seed', 'outcome', 'end_time', 'reason', ...parameters].includes(h));
  const col = (name) => header.indexOf(name);
  const $ = (id) => document.getElementById(id);

  // heading and settings
  $('title').textContent = meta.title;
  const counts = ['completed', 'diverged', 'failed', 'collided'].map((k) => `${meta.study[k] ?? 0} ${k}`).join(', ');
  $('subtitle').textContent = `${rows.length} runs (${counts}) · scene ${meta.study.scene}`;
  $('settings').textContent = JSON.stringify(study, null, 2);

  // the convergence rate: over all runs and per value of each grid parameter
  const conv = col('converged');
  if (conv >= 0) {
    const rate = (list) => { const c = list.filter((r) => r[conv] === '1').length; return [c, list.length]; };
    const [c, all] = rate(rows);
    let html = `<p>converged (final error below ${escape(meta.study.converged_below ?? study.converged_below ?? '?')} m): <b>${c} of ${all}</b> (${(100 * c / Math.max(1, all)).toFixed(1)} %)</p>`;
    for (const g of study.grid || []) {
      const i = col(g.parameter);
      const values = [...new Set(rows.map((r) => r[i]))];
      html += `<table class="rate"><tr><th>${escape(g.parameter)}</th>${values.map((v) => `<td>${escape(v)}</td>`).join('')}</tr>` +
        `<tr><th>converged</th>${values.map((v) => { const [a, b] = rate(rows.filter((r) => r[i] === v)); return `<td>${a}/${b}</td>`; }).join('')}</tr></table>`;
    }
    $('convergence').innerHTML = html;
  } else {
    $('convergence').innerHTML = '<p class="hint">The study has no "converged" metric.</p>';
  }

  // each metric against each numeric parameter (a vector parameter: each of its components)
  const axes = [];
  for (const p of parameters) {
    const i = col(p);
    let width = 1;
    for (const r of rows) width = Math.max(width, r[i].split(' ').length);  // a loop: a spread of 100,000 runs overflows
    for (let c = 0; c < width; c++) axes.push({ label: width > 1 ? `${p}[${c}]` : p, value: (r) => parseFloat(r[i].split(' ')[c]) });
  }
  const plotsDiv = $('plots');
  const hover = $('hover');
  for (const m of metrics) {
    const mi = col(m);
    if (mi < 0) continue;
    for (const axis of axes) {
      const points = rows.map((r, k) => [axis.value(r), parseFloat(r[mi]), k]).filter(([x, y]) => Number.isFinite(x) && Number.isFinite(y));
      if (!points.length) continue;
      points.sort((a, b) => a[0] - b[0]);
      const div = document.createElement('div');
      div.className = 'plot';
      plotsDiv.appendChild(div);
      const runOf = points.map((p) => p[2]);
      new uPlot({
        title: `${m} against ${axis.label}`, width: 380, height: 230,
        scales: { x: { time: false } }, legend: { show: false },
        cursor: { drag: { x: false, y: false }, points: { size: 9 } },
        series: [{ label: axis.label }, { label: m, stroke: colours.follower, paths: () => null, points: { show: true, size: 5, fill: colours.follower } }],
        axes: [{ label: axis.label }, { label: m, size: 60 }],
        hooks: {
          setCursor: [(u) => {
            const k = u.cursor.idx;
            if (k === null || k === undefined) return;
            const r = rows[runOf[k]];
            hover.innerHTML = 'run ' + header.map((h, i) => `<b>${escape(h)}</b> ${escape(r[i])}`).join(' · ');
          }],
        },
      }, [points.map((p) => p[0]), points.map((p) => p[1])], div);
    }
  }
  if (!plotsDiv.children.length) plotsDiv.innerHTML = '<p class="hint">No numeric metric against a numeric parameter to plot.</p>';

  // the table: sort by a column, filter by parameter values and outcome
  const filters = $('filters');
  const chosen = {};
  const addFilter = (name) => {
    const i = col(name);
    const values = [...new Set(rows.map((r) => r[i]))];
    if (values.length > 50 || values.length < 2) return;
    const label = document.createElement('label');
    label.textContent = name + ' ';
    const sel = document.createElement('select');
    sel.dataset.column = name;
    sel.innerHTML = '<option value="">all</option>' + values.map((v, k) => `<option value="${k}">${escape(v)}</option>`).join('');
    sel.addEventListener('change', () => { chosen[name] = sel.value === '' ? undefined : values[+sel.value]; page = 0; render(); });
    label.appendChild(sel);
    filters.appendChild(label);
  };
  for (const g of study.grid || []) addFilter(g.parameter);  // drawn parameters take too many values
  addFilter('outcome');
  let sortBy = 0, ascending = true, page = 0;
  const numeric = header.map((_, i) => rows.every((r) => r[i] === '' || Number.isFinite(+r[i])));
  const thead = $('head'), tbody = $('body');
  thead.innerHTML = '<tr>' + header.map((h, i) => `<th data-i="${i}">${escape(h)}</th>`).join('') + '<th>replay</th></tr>';
  thead.addEventListener('click', (e) => {
    const i = e.target.dataset.i;
    if (i === undefined) return;
    if (+i === sortBy) ascending = !ascending; else { sortBy = +i; ascending = true; }
    render();
  });
  function shown() {
    let list = rows.filter((r) => Object.entries(chosen).every(([name, v]) => v === undefined || r[col(name)] === v));
    const i = sortBy, sign = ascending ? 1 : -1;
    list = list.slice().sort((a, b) => {
      if (numeric[i]) {
        const x = a[i] === '' ? Infinity : +a[i], y = b[i] === '' ? Infinity : +b[i];
        return sign * (x - y) || (+a[0] - +b[0]);
      }
      return sign * a[i].localeCompare(b[i]) || (+a[0] - +b[0]);
    });
    return list;
  }
  function render() {
    const list = shown();
    const pages = Math.max(1, Math.ceil(list.length / PAGE));
    page = Math.min(page, pages - 1);
    const part = list.slice(page * PAGE, (page + 1) * PAGE);
    tbody.innerHTML = part.map((r) => {
      const link = meta.replays[r[0]];
      return '<tr>' + r.map((v, i) => `<td class="${numeric[i] ? 'num' : ''}">${escape(v)}</td>`).join('') +
        `<td>${link ? `<a href="${escape(link)}">replay</a>` : ''}</td></tr>`;
    }).join('');
    for (const th of thead.querySelectorAll('th[data-i]')) th.className = +th.dataset.i === sortBy ? (ascending ? 'up' : 'down') : '';
    $('count').textContent = `${list.length} of ${rows.length} runs` + (pages > 1 ? ` · page ${page + 1} of ${pages}` : '');
    $('prev').disabled = page === 0;
    $('next').disabled = page >= pages - 1;
  }
  $('prev').addEventListener('click', () => { page--; render(); });
  $('next').addEventListener('click', () => { page++; render(); });
  render();

  window.flotillaReport = {
    meta, header, rows,
    shownRows: () => [...tbody.querySelectorAll('tr')].map((tr) => [...tr.cells].slice(0, header.length).map((td) => td.textContent)),
    plots: () => plotsDiv.querySelectorAll('.uplot').length,
  };
}

try {
  main();
} catch (e) {
  showError(e.message);
  throw e;
}
