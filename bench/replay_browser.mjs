// The replay page's speed in headless Chromium (the issue 29 targets), for each run directory
// given: the page's size, the time from navigation to its first frame, and the frames per second
// it draws while it plays (each frame a new sample, the whole fleet in view).
//   node bench/replay_browser.mjs DIR...      (bench/replay_benchmark.sh makes the runs)
import { statSync } from 'node:fs';
import { launch, open } from '../web/test/browser.mjs';

const browser = await launch();
console.log('| run | agents | samples | replay.html | navigation to first frame | frames per second, whole run in view | zoomed in ×3 | ×10 |');
console.log('|---|---|---|---|---|---|---|---|');
try {
  for (const dir of process.argv.slice(2)) {
    const file = `${dir}/replay.html`;
    const t0 = Date.now();
    const { page, problems } = await open(browser, file);
    await page.waitForFunction(() => window.flotillaReplay && window.flotillaReplay.firstFrameMs() !== null, { timeout: 120000, polling: 50 });
    const loaded = Date.now() - t0;
    const first = await page.evaluate(() => window.flotillaReplay.firstFrameMs());
    const meta = await page.evaluate(() => ({ n: window.flotillaReplay.meta.agents.length, S: window.flotillaReplay.meta.samples }));
    const fps = await page.evaluate(() => window.flotillaReplay.fps(3000));
    // a tenth of the width in view: hulls drawn as hulls, the triangles in view drawn
    const zoom = (f) => page.evaluate((f) => { const v = window.flotillaReplay.view(); window.flotillaReplay.setView(v.cx, v.cy, v.scale * f); return window.flotillaReplay.fps(3000); }, f);
    const zoom3 = await zoom(3);
    await page.click('#fit');
    const zoom10 = await zoom(10);
    if (problems.length) throw new Error(problems.join('; '));
    console.log(`| ${dir} | ${meta.n} | ${meta.S} | ${(statSync(file).size / 1e6).toFixed(2)} MB | ${first.toFixed(0)} ms (goto returned after ${loaded} ms) | ${fps.toFixed(1)} | ${zoom3.toFixed(1)} | ${zoom10.toFixed(1)} |`);
    await page.close();
  }
} finally {
  await browser.close();
}
