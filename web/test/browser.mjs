// What the browser tests share: Debian's Chromium, headless, through puppeteer-core, and a page
// opened from file:// with every console error, page error and non-file request collected.
import puppeteer from 'puppeteer-core';
import { readFileSync } from 'node:fs';

export function fail(why) {
  console.error(`FAIL: ${why}`);
  process.exitCode = 1;
  throw new Error(why);
}

export function check(ok, why) {
  if (!ok) fail(why);
}

export async function launch() {
  const executablePath = process.env.FLOTILLA_CHROMIUM || '/usr/bin/chromium';
  // the sandbox needs user namespaces CI's containers (as root) do not give
  return puppeteer.launch({ executablePath, headless: true, args: ['--no-sandbox', '--disable-gpu', '--font-render-hinting=none'] });
}

export async function open(browser, file, { width = 1400, height = 900 } = {}) {
  const page = await browser.newPage();
  await page.setViewport({ width, height });
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push('console error: ' + m.text()); });
  page.on('pageerror', (e) => problems.push('page error: ' + e.message));
  page.on('request', (r) => { if (!r.url().startsWith('file://')) problems.push('network request: ' + r.url()); });
  page.on('requestfailed', (r) => problems.push('failed request: ' + r.url()));
  await page.goto('file://' + file, { waitUntil: 'load' });
  return { page, problems };
}

// trajectory.csv as rows of named fields (the writer's names are plain: no quotes)
export function readCsv(path) {
  const lines = readFileSync(path, 'utf8').trimEnd().split('\n');
  const header = lines[0].split(',');
  return lines.slice(1).map((line) => {
    const f = line.split(',');
    const row = {};
    header.forEach((h, i) => { row[h] = f[i]; });
    return row;
  });
}

// a screenshot (device scale 1): the [r, g, b] at each of `points` (css px) and the number of
// distinct colours; decoded in a page of its own, so that the page under test sees no data: request
export async function pixels(page, points, count = null) {
  const png = await page.screenshot({ encoding: 'base64' });
  const decoder = await page.browser().newPage();
  const result = await decoder.evaluate(async (b64, points, count) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width;
    c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    const d = g.getImageData(0, 0, img.width, img.height).data;
    const seen = new Set();
    for (let i = 0; i < d.length; i += 4 * 7) seen.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
    const at = points.map(([x, y]) => { const i = 4 * (Math.round(y) * img.width + Math.round(x)); return [d[i], d[i + 1], d[i + 2]]; });
    // pixels within 40 of `count.colour` in `count.rect` [x, y, w, h]
    let counted = 0;
    if (count) {
      const want = [1, 3, 5].map((i) => parseInt(count.colour.slice(i, i + 2), 16));
      const [x0, y0, w, h] = count.rect.map(Math.round);
      for (let y = Math.max(0, y0); y < Math.min(img.height, y0 + h); y++) {
        for (let x = Math.max(0, x0); x < Math.min(img.width, x0 + w); x++) {
          const i = 4 * (y * img.width + x);
          if (Math.abs(d[i] - want[0]) <= 40 && Math.abs(d[i + 1] - want[1]) <= 40 && Math.abs(d[i + 2] - want[2]) <= 40) counted++;
        }
      }
    }
    return { at, distinct: seen.size, counted };
  }, png, points, count);
  await decoder.close();
  return result;
}

export function near(rgb, hex, tolerance = 40) {
  const want = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
  return rgb.every((v, i) => Math.abs(v - want[i]) <= tolerance);
}
