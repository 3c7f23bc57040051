// The documentation site (scripts/docs) in headless Chromium, opened from disk: the home page
// loads with no console error and no network request; the search page finds a scene key by its
// name (flotilla/current) and a topic by a word (saturation) on the pages that hold them.
//   node web/test/docs_test.mjs SITE_DIR      exit 0: all hold; 1: the first that does not
import { readFileSync } from 'node:fs';
import { launch, open, check } from './browser.mjs';

const site = process.argv[2];
if (!site) { console.error('usage: docs_test.mjs SITE_DIR'); process.exit(2); }
const browser = await launch();
try {
  const home = await open(browser, `${site}/index.html`);
  const pages = await home.page.evaluate(() => document.querySelectorAll('.toctree-wrapper a').length);
  check(pages >= 15, `the home page lists ${pages} pages`);
  check(home.problems.length === 0, `index.html: ${home.problems.join('; ')}`);
  for (const [query, want] of [['flotilla/current', 'seas.html'], ['saturation', 'actuators.html']]) {
    const { page, problems } = await open(browser, `${site}/search.html?q=${encodeURIComponent(query)}`);
    await page.waitForFunction(() => /Search finished/.test(document.querySelector('#search-results p')?.textContent ?? ''), { timeout: 20000 });
    const found = await page.evaluate(() => [...document.querySelectorAll('#search-results li a')].map((a) => a.getAttribute('href').split('#')[0]));
    check(found.includes(want), `searching '${query}' found ${found.join(', ')}, not ${want}`);
    for (const f of found) check(readFileSync(`${site}/${f}`, 'utf8').toLowerCase().includes(query.split('/').pop().slice(0, 5)), `${f} was found for '${query}' but holds no word of its stem`);  // the search stems: saturated, saturation
    check(problems.length === 0, `search for '${query}': ${problems.join('; ')}`);
    console.log(`'${query}': ${found.length} pages, ${want} among them`);
  }
} finally {
  await browser.close();
}
