// replay.html in headless Chromium: for each run directory given, the page opens from file://
// with no console error and no network request; scrubbing puts every drawn vessel where the CSV
// says (the page's own record and the screenshot's pixels); play, pause, speed and step do what
// they say; a click on a vessel shows its name and its error at that time.
//   node web/test/replay_test.mjs DIR...     exit 0: all hold; 1: the first that does not
import { launch, open, readCsv, pixels, near, check } from './browser.mjs';

const colours = { leader: '#d62728', follower: '#1f77b4' };
const dirs = process.argv.slice(2);
if (!dirs.length) { console.error('usage: replay_test.mjs DIR...'); process.exit(2); }

const browser = await launch();
try {
  for (const dir of dirs) await testRun(dir);
} finally {
  await browser.close();
}

async function testRun(dir) {
  const rows = readCsv(`${dir}/trajectory.csv`);
  const { page, problems } = await open(browser, `${dir}/replay.html`);
  await page.waitForFunction(() => window.flotillaReplay || document.getElementById('flotilla-error'), { timeout: 20000 });
  const error = await page.evaluate(() => document.getElementById('flotilla-error')?.textContent);
  check(!error, `${dir}: the page says ${error}`);
  const meta = await page.evaluate(() => window.flotillaReplay.meta);
  const n = meta.agents.length;
  check(rows.length === meta.csv_samples * n, `${dir}: the page has ${meta.csv_samples} samples of ${n}, the CSV ${rows.length} rows`);
  const at = (k) => rows.slice(k * n, (k + 1) * n);  // the CSV's sample k (the page keeps all when stride 1)
  check(meta.stride === 1, `${dir}: a small run's page must keep every sample (stride ${meta.stride})`);

  // scrubbing with the timeline (as a user drags it) to several samples
  const S = meta.samples;
  for (const k of [0, Math.floor(S / 3), Math.floor((2 * S) / 3), S - 1]) {
    await page.evaluate((k) => {
      const tl = document.getElementById('timeline');
      tl.value = String(k);
      tl.dispatchEvent(new Event('input', { bubbles: true }));
    }, k);
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    const { state, view, drawn } = await page.evaluate(() => ({ state: window.flotillaReplay.state(), view: window.flotillaReplay.view(),
      drawn: window.flotillaReplay.drawn() }));
    const sample = at(k);
    check(Math.abs(state.time - +sample[0].t) < 1e-9, `${dir}: at sample ${k} the page is at t = ${state.time}, the CSV at ${sample[0].t}`);
    const canvasBox = await page.evaluate(() => { const r = document.getElementById('scene').getBoundingClientRect(); return [r.left, r.top]; });
    const points = [];
    for (let a = 0; a < n; a++) {
      // where the CSV puts the vessel, through the page's view (centre and scale), computed here
      const X = view.width / 2 + (+sample[a].x - view.cx) * view.scale, Y = view.height / 2 - (+sample[a].y - view.cy) * view.scale;
      check(drawn[a].name === sample[a].agent, `${dir}: agent ${a} is ${drawn[a].name} in the page, ${sample[a].agent} in the CSV`);
      check(Math.hypot(drawn[a].x - X, drawn[a].y - Y) <= 1,
        `${dir}: at t = ${sample[a].t} ${sample[a].agent} is drawn at (${drawn[a].x}, ${drawn[a].y}) px, the CSV puts it at (${X}, ${Y})`);
      points.push([canvasBox[0] + X, canvasBox[1] + Y]);
    }
    const shot = await pixels(page, points);
    const coloured = shot.at.filter((rgb, a) => near(rgb, colours[sample[a].role])).length;
    // hulls may overlap (a collision): most, not all, show their own colour at their centre
    check(coloured >= Math.ceil(0.75 * n), `${dir}: at t = ${sample[0].t} only ${coloured} of ${n} vessels show their role's colour at their CSV position`);
    check(shot.distinct > 8, `${dir}: the screenshot is blank`);
  }

  // close up (5000 px per m: a sample's step is many px), each vessel where the CSV puts it at a sample
  for (const k of [1, Math.floor(S / 2)]) {
    await page.evaluate((k) => window.flotillaReplay.seekSample(k), k);
    for (let a = 0; a < n; a++) {
      const row = at(k)[a];
      const drawn = await page.evaluate((x, y, a) => { window.flotillaReplay.setView(x, y, 5000); return [window.flotillaReplay.drawn()[a], window.flotillaReplay.view()]; }, +row.x, +row.y, a);
      const [d, v] = drawn;
      check(Math.hypot(d.x - v.width / 2, d.y - v.height / 2) <= 1,
        `${dir}: close up at t = ${row.t}, ${row.agent} is drawn ${Math.hypot(d.x - v.width / 2, d.y - v.height / 2).toFixed(1)} px from where the CSV puts it`);
    }
  }
  await page.click('#fit');

  // keyboard: space plays, the clock runs at the speed chosen; + doubles it; space pauses
  await page.keyboard.press('Home');
  await page.keyboard.press('Space');
  const t0 = await page.evaluate(() => { const s = window.flotillaReplay.state(); return [s.playing, s.clock, performance.now()]; });
  check(t0[0], `${dir}: space did not start the playback`);
  await new Promise((r) => setTimeout(r, 600));
  const t1 = await page.evaluate(() => { const s = window.flotillaReplay.state(); return [s.playing, s.clock, performance.now()]; });
  const rate1 = (t1[1] - t0[1]) / ((t1[2] - t0[2]) / 1000);
  const end = +rows[rows.length - 1].t;
  if (t1[1] < end) check(rate1 > 0.6 && rate1 < 1.3, `${dir}: at speed 1 the clock ran at ${rate1} s per s`);
  await page.keyboard.press('+');
  const speed = await page.evaluate(() => window.flotillaReplay.state().speed);
  check(speed === 2, `${dir}: + made the speed ${speed}, not 2`);
  const t2 = await page.evaluate(() => { const s = window.flotillaReplay.state(); return [s.clock, performance.now()]; });
  await new Promise((r) => setTimeout(r, 600));
  const t3 = await page.evaluate(() => { const s = window.flotillaReplay.state(); return [s.clock, performance.now()]; });
  const rate2 = (t3[0] - t2[0]) / ((t3[1] - t2[1]) / 1000);
  if (t3[0] < end) check(rate2 > 1.3 && rate2 < 2.5, `${dir}: at speed 2 the clock ran at ${rate2} s per s`);
  await page.keyboard.press('-');
  check(await page.evaluate(() => window.flotillaReplay.state().speed) === 1, `${dir}: - did not bring the speed back to 1`);
  await page.keyboard.press('Space');
  const paused = await page.evaluate(() => window.flotillaReplay.state());
  check(!paused.playing, `${dir}: space did not pause`);
  await new Promise((r) => setTimeout(r, 300));
  const still = await page.evaluate(() => window.flotillaReplay.state());
  check(still.sample === paused.sample, `${dir}: paused, the page went on from sample ${paused.sample} to ${still.sample}`);
  // a step is one sample, either way
  await page.keyboard.press('ArrowRight');
  const stepped = await page.evaluate(() => window.flotillaReplay.state());
  check(stepped.sample === Math.min(S - 1, still.sample + 1), `${dir}: → went from sample ${still.sample} to ${stepped.sample}`);
  await page.keyboard.press('ArrowLeft');
  check((await page.evaluate(() => window.flotillaReplay.state())).sample === still.sample, `${dir}: ← did not step back`);
  await page.click('#forward');
  check((await page.evaluate(() => window.flotillaReplay.state())).sample === Math.min(S - 1, still.sample + 1), `${dir}: the step button did not step`);

  // a click on a follower shows its name and its error at that time
  const k = Math.floor(S / 2);
  await page.evaluate((k) => window.flotillaReplay.seekSample(k), k);
  const a = meta.agents.findIndex((x) => x.role === 'follower');
  const [X, Y] = await page.evaluate((a) => { const d = window.flotillaReplay.drawn()[a]; const r = document.getElementById('scene').getBoundingClientRect(); return [r.left + d.x, r.top + d.y]; }, a);
  await page.mouse.click(X, Y);
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const info = await page.evaluate(() => [...document.querySelectorAll('#info tr')].map((tr) => [tr.cells[0]?.textContent ?? tr.querySelector('th').textContent, tr.querySelector('td').textContent]));
  const field = (name) => (info.find(([k]) => k === name) || [])[1];
  const row = at(k)[a];
  check(field('agent') === row.agent, `${dir}: a click on ${row.agent} shows '${field('agent')}'`);
  const shown = parseFloat(field('error'));
  check(Math.abs(shown - +row.error) <= 1e-3 * Math.abs(+row.error) + 1e-12, `${dir}: ${row.agent}'s error at t = ${row.t} shows ${field('error')}, the CSV ${row.error}`);
  const plots = await page.evaluate(() => document.querySelectorAll('#plots .uplot').length);
  check(plots >= 3, `${dir}: the selected vessel has ${plots} plots (error, F, T at least)`);

  check(problems.length === 0, `${dir}: ${problems.join('; ')}`);
  await page.close();
  console.log(`${dir}: ${n} agents, ${S} samples: scrubbing, playback, steps and a click as the CSV says`);
}
