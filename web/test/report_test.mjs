// report.html in headless Chromium: for a finished study's directory, the page opens from file://
// with no console error and no network request; its table lists every run with the values of
// results.csv; filtering and sorting do what they say; hovering a plot's point shows that run's
// row; the plots are drawn (the points' colour where the plots are); a saved run's replay link
// opens its replay.
//   node web/test/report_test.mjs DIR      exit 0: all hold; 1: the first that does not
import { readFileSync } from 'node:fs';
import { launch, open, pixels, check } from './browser.mjs';

const dir = process.argv[2];
if (!dir) { console.error('usage: report_test.mjs DIR'); process.exit(2); }
// RFC 4180 (a diverged run's reason is quoted and holds commas), written here apart from the page's
function records(text) {
  const out = [];
  let row = [], field = '', quoted = false;
  for (let i = 0; i < text.length; i++) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') { field += '"'; i++; } else if (c === '"') quoted = false; else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ',') { row.push(field); field = ''; }
    else if (c === '\n') { row.push(field); out.push(row); row = []; field = ''; }
    else field += c;
  }
  return out;
}
const csv = records(readFileSync(`${dir}/results.csv`, 'utf8'));
const header = csv[0], rows = csv.slice(1);
const col = (name) => header.indexOf(name);

const browser = await launch();
try {
  const { page, problems } = await open(browser, `${dir}/report.html`, { width: 1300, height: 1000 });
  await page.waitForFunction(() => window.flotillaReport || document.getElementById('flotilla-error'), { timeout: 20000 });
  const error = await page.evaluate(() => document.getElementById('flotilla-error')?.textContent);
  check(!error, `the page says ${error}`);

  // every run, in index order, with results.csv's values as they are
  const shown = await page.evaluate(() => window.flotillaReport.shownRows());
  check(shown.length === rows.length, `the table shows ${shown.length} runs, results.csv has ${rows.length}`);
  rows.forEach((r, i) => check(JSON.stringify(shown[i]) === JSON.stringify(r), `row ${i}: the table shows ${shown[i]}, results.csv ${r}`));

  // filter by a grid parameter's value: exactly the runs with it
  const study = JSON.parse(readFileSync(`${dir}/study.json`, 'utf8')).study;
  const g = study.grid[0].parameter, value = String(study.grid[0].values[1]);
  const option = await page.evaluate((g, v) => [...document.querySelector(`select[data-column="${g}"]`).options].find((o) => o.textContent === v)?.value, g, value);
  check(option !== undefined, `the ${g} filter offers no ${value}`);
  await page.select(`select[data-column="${g}"]`, option);
  const filtered = await page.evaluate(() => window.flotillaReport.shownRows());
  const want = rows.filter((r) => r[col(g)] === value);
  check(filtered.length === want.length && filtered.every((r) => r[col(g)] === value), `filtering ${g} = ${value} shows ${filtered.length} runs, not the ${want.length} with it`);
  await page.select(`select[data-column="${g}"]`, '');

  // sort by a metric, twice: ascending, then descending
  const metric = study.metrics.find((m) => m !== 'converged');
  await page.click(`th[data-i="${col(metric)}"]`);
  let sorted = (await page.evaluate(() => window.flotillaReport.shownRows())).map((r) => r[col(metric)]).filter((v) => v !== '').map(Number);
  check(sorted.every((v, i) => i === 0 || sorted[i - 1] <= v), `sorting by ${metric} gave ${sorted}`);
  await page.click(`th[data-i="${col(metric)}"]`);
  sorted = (await page.evaluate(() => window.flotillaReport.shownRows())).map((r) => r[col(metric)]).filter((v) => v !== '').map(Number);
  check(sorted.every((v, i) => i === 0 || sorted[i - 1] >= v), `sorting by ${metric} again gave ${sorted}`);

  // the plots: drawn, in the points' colour; hovering the first plot's points names their runs
  const plots = await page.evaluate(() => window.flotillaReport.plots());
  check(plots >= study.metrics.length, `${plots} plots for ${study.metrics.length} metrics`);
  const box = await page.evaluate(() => { document.querySelector('#plots .uplot').scrollIntoView(); const r = document.querySelector('#plots .uplot .u-over').getBoundingClientRect(); return [r.left, r.top, r.width, r.height]; });
  const all = await page.evaluate(() => { const r = document.getElementById('plots').getBoundingClientRect(); return [r.left, r.top, r.width, Math.min(r.height, innerHeight - r.top)]; });
  const shot = await pixels(page, [], { colour: '#1f77b4', rect: all });
  check(shot.counted >= 100, `the plots in view show ${shot.counted} pixels of their points' colour`);
  let named = 0;
  for (let x = box[0] + 1; x < box[0] + box[2]; x += 3) {
    await page.mouse.move(x, box[1] + box[3] / 2);
    const text = await page.evaluate(() => document.getElementById('hover').textContent);
    const m = /^run index (\d+)/.exec(text);
    if (m) {
      const r = rows.find((row) => row[0] === m[1]);
      check(r && r.every((v) => text.includes(v)), `hovering shows '${text}', not run ${m[1]}'s row of results.csv`);
      named++;
    }
  }
  check(named > 0, 'hovering the first plot never named a run');

  // a saved run's replay link opens its replay
  const links = await page.evaluate(() => [...document.querySelectorAll('#body a')].map((a) => a.getAttribute('href')));
  check(links.length > 0, 'the table links no saved run\'s replay');
  check(problems.length === 0, problems.join('; '));
  await page.click('#body a');
  await page.waitForFunction(() => window.flotillaReplay || document.getElementById('flotilla-error'), { timeout: 20000 });
  check(await page.evaluate(() => !!window.flotillaReplay), `the link ${links[0]} did not open a replay`);
  check(problems.length === 0, problems.join('; '));
  const quoted = rows.filter((r) => r[col('reason')].includes(',')).length;
  console.log(`${dir}: ${rows.length} runs as results.csv has them (${quoted} reasons with commas), filter, sort, ${plots} plots, hover, ${links.length} replay links`);
} finally {
  await browser.close();
}
