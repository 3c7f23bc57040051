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

// a screenshot (device scale 1) as pixels: at(x, y) in css px gives [r, g, b]; decoded in a page
// of its own, so that the page under test sees no data: request
export async function pixels(page) {
  const png = await page.screenshot({ encoding: 'base64' });
  const decoder = await page.browser().newPage();
  const rgba = await decoder.evaluate(async (b64) => {
    const img = new Image();
    img.src = 'data:image/png;base64,' + b64;
    await img.decode();
    const c = document.createElement('canvas');
    c.width = img.width;
    c.height = img.height;
    const g = c.getContext('2d');
    g.drawImage(img, 0, 0);
    return { w: img.width, h: img.height, data: Array.from(g.getImageData(0, 0, img.width, img.height).data) };
  }, png);
  await decoder.close();
  return {
    at: (x, y) => {
      const i = 4 * (Math.round(y) * rgba.w + Math.round(x));
      return [rgba.data[i], rgba.data[i + 1], rgba.data[i + 2]];
    },
    distinct: () => new Set(rgba.data.filter((_, i) => i % 4 === 0).map((v, i) => v * 65536 + rgba.data[4 * i + 1] * 256 + rgba.data[4 * i + 2])).size,
    w: rgba.w,
    h: rgba.h,
  };
}

export function near(rgb, hex, tolerance = 40) {
  const want = [1, 3, 5].map((i) => parseInt(hex.slice(i, i + 2), 16));
  return rgb.every((v, i) => Math.abs(v - want[i]) <= tolerance);
}
