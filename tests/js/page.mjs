// Opens a gltf-pace plots page in Debian's Chromium (headless, no
// network) and prints one JSON object: console errors, requests that
// failed or left file://, each channel section with the measures its DOM
// shows, each chart's plot area and series (pixel points), what the
// filter shows for a query, and how much of each chart a screenshot
// fills (fraction of pixels that are not the background).
//
// Usage: node page.mjs PAGE.html SCREENSHOT.png FILTER_QUERY
import { readFileSync } from "node:fs";
import { pathToFileURL } from "node:url";
import { chromium } from "playwright-core";
import { PNG } from "pngjs";

const [page_path, shot_path, query] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  args: [
    "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
  ],
});
const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
const consoleErrors = [];
const requests = [];
page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
page.on("pageerror", (e) => consoleErrors.push(String(e)));
page.on("requestfailed", (r) => requests.push({ url: r.url(), failed: true }));
page.on("request", (r) => { if (!r.url().startsWith("file:")) requests.push({ url: r.url(), failed: false }); });
await page.goto(pathToFileURL(page_path).href, { waitUntil: "load" });

const dom = await page.evaluate(() => {
  const sections = [...document.querySelectorAll("section.channel")].map((s) => {
    const measures = {};
    s.querySelectorAll("td[data-measure]").forEach((td) => {
      measures[td.dataset.measure] = { value: td.dataset.value, text: td.textContent };
    });
    const keys = s.querySelector("td[data-keys-in]");
    const charts = [...s.querySelectorAll("svg.chart")].map((svg) => {
      const d = svg.dataset;
      const series = {};
      svg.querySelectorAll("polyline[data-name]").forEach((pl) => {
        series[pl.dataset.name] = pl.getAttribute("points").trim().split(/\s+/).map((p) => p.split(",").map(Number));
      });
      const r = svg.getBoundingClientRect();
      return {
        class: svg.getAttribute("class"),
        left: +d.left, top: +d.top, w: +d.w, h: +d.h,
        x0: +d.x0, x1: +d.x1, y0: +d.y0, y1: +d.y1, column: +(d.column ?? 1),
        series,
        box: { x: r.left + window.scrollX, y: r.top + window.scrollY, width: r.width, height: r.height },
      };
    });
    return {
      place: s.dataset.place, node: s.dataset.node, animation: s.dataset.animation,
      status: s.querySelector("[data-status]")?.dataset.status,
      keys_in: keys ? +keys.dataset.keysIn : null, keys_out: keys ? +keys.dataset.keysOut : null,
      measures, charts,
    };
  });
  return { sections, title: document.title };
});

// the filter: how many sections stay visible for the query, and back
const visible = () => page.evaluate(() =>
  [...document.querySelectorAll("section.channel")].filter((s) => !s.hidden).map((s) => s.dataset.place));
const before = await visible();
await page.fill("#filter", query);
const during = await visible();
await page.fill("#filter", "");
const after = await visible();

// hover over the middle of the first chart: the readout appears
let hover = null;
const first = await page.$("svg.chart");
if (first) {
  const b = await first.boundingBox();
  await page.mouse.move(b.x + b.width / 2, b.y + b.height / 2);
  hover = await page.evaluate(() => { const t = document.getElementById("tip"); return t.hidden ? null : t.textContent; });
}

await page.screenshot({ path: shot_path, fullPage: true });
const png = PNG.sync.read(readFileSync(shot_path));
const filled = (box) => {
  let n = 0, ink = 0;
  for (let y = Math.floor(box.y); y < Math.min(png.height, box.y + box.height); y += 2) {
    for (let x = Math.floor(box.x); x < Math.min(png.width, box.x + box.width); x += 2) {
      const i = (y * png.width + x) * 4;
      n++;
      if (png.data[i] < 235 || png.data[i + 1] < 235 || png.data[i + 2] < 235) ink++;
    }
  }
  return n ? ink / n : 0;
};
const fills = dom.sections.flatMap((s) => s.charts.map((c) => ({ place: s.place, class: c.class, filled: filled(c.box) })));
await browser.close();
process.stdout.write(JSON.stringify({
  consoleErrors, requests, title: dom.title, sections: dom.sections,
  filter: { query, before, during, after }, hover, fills,
  screenshot: { width: png.width, height: png.height },
}) + "\n");
