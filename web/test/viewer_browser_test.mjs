// The browser test of a `caoa view` page (ctest caoa_viewer_browser_test, run by
// run_viewer_browser_test.sh; docs/viewer.md): Debian's headless Chromium, driven by
// puppeteer-core, opens the page from file:// with software WebGL (SwiftShader) and checks
//   - no console error, no page error, no request other than file:// / data: / blob:;
//   - the scene graph holds one model per row of the scan's prediction CSV and one wireframe per
//     annotated model (counts read from the result's files, not from the page);
//   - the layer check boxes hide and show their layers;
//   - a real mouse click on each visible model opens its panel with that object's model id (from
//     alignment.json) and its pass / fail cells;
//   - screenshots: the page as it is (written to --screenshot), not blank; the models alone, in
//     which the colour of every visible model (render.png's palette) is present.
// Usage: node viewer_browser_test.mjs --page P.html --alignment A.json --csv C.csv
//        [--annotation ANN --scan-id ID] --screenshot OUT.png [--chromium PATH]
import {readFileSync, writeFileSync} from 'node:fs';
import {resolve} from 'node:path';
import {pathToFileURL} from 'node:url';
import puppeteer from 'puppeteer-core';

function parseArgs(argv) {
  const args = {};
  for (let i = 0; i < argv.length; i += 2) {
    if (!argv[i].startsWith('--') || i + 1 >= argv.length) throw new Error(`bad argument ${argv[i]}`);
    args[argv[i].slice(2)] = argv[i + 1];
  }
  for (const required of ['page', 'alignment', 'csv', 'screenshot']) {
    if (!args[required]) throw new Error(`--${required} is required`);
  }
  return args;
}

const args = parseArgs(process.argv.slice(2));
const failures = [];
const check = (ok, message) => {
  if (!ok) failures.push(message);
  return ok;
};

// What the page must show, from the result's own files.
const alignment = JSON.parse(readFileSync(args.alignment, 'utf8'));
const csvRows = readFileSync(args.csv, 'utf8').split('\n').filter((l) => l.trim()).length - 1;
let annotatedModels = null;
if (args.annotation) {
  const annotation = JSON.parse(readFileSync(args.annotation, 'utf8'));
  const scans = Array.isArray(annotation) ? annotation : [annotation];
  const scan = scans.find((s) => s.id_scan === args['scan-id']);
  if (!scan) throw new Error(`${args.annotation} has no scan ${args['scan-id']}`);
  annotatedModels = scan.aligned_models.length;
}

const browser = await puppeteer.launch({
  executablePath: args.chromium || '/usr/bin/chromium',
  headless: true,
  // Root needs --no-sandbox; WebGL on the CPU through SwiftShader (no GPU here).
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
         '--disable-dev-shm-usage', '--window-size=1280,800'],
});
try {
  const page = await browser.newPage();
  await page.setViewport({width: 1280, height: 800});
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push('console: ' + m.text()); });
  page.on('pageerror', (e) => errors.push('page error: ' + e.message));
  page.on('request', (r) => {
    if (!/^(file|data|blob):/.test(r.url())) errors.push('network request: ' + r.url());
  });
  page.on('requestfailed', (r) => errors.push('failed request: ' + r.url()));
  const started = Date.now();
  await page.goto(pathToFileURL(resolve(args.page)).href, {waitUntil: 'load', timeout: 120000});
  await page.waitForFunction(() => window.caoaViewer && window.caoaViewer.ready, {timeout: 120000});
  const loadSeconds = (Date.now() - started) / 1000;
  const webgl = await page.evaluate(() => {
    const gl = document.querySelector('#view canvas').getContext('webgl2');
    return gl ? gl.getParameter(gl.RENDERER) : null;
  });
  check(webgl, 'no WebGL 2 context');

  // The scene graph.
  const counts = await page.evaluate(() => {
    let objects = 0, truth = 0;
    window.caoaViewer.scene.traverse((node) => {
      if (node.name.startsWith('object:')) ++objects;
      if (node.name.startsWith('truth:')) ++truth;
    });
    return {objects, truth, layers: window.caoaViewer.layerNames()};
  });
  check(counts.objects === csvRows,
        `scene graph has ${counts.objects} models, the CSV ${csvRows} rows`);
  check(counts.objects === alignment.objects.length,
        `scene graph has ${counts.objects} models, alignment.json ${alignment.objects.length}`);
  if (annotatedModels !== null) {
    check(counts.truth === annotatedModels,
          `scene graph has ${counts.truth} ground-truth wireframes, the annotation ${annotatedModels} models`);
  }

  // Layer toggles: unchecking hides the layer, checking shows it again.
  for (const layer of counts.layers) {
    const visible = () => page.evaluate((n) => window.caoaViewer.scene.getObjectByName('layer:' + n).visible, layer);
    const before = await visible();
    await page.click('#layer-' + layer);
    const after = await visible();
    await page.click('#layer-' + layer);
    check(after === !before && (await visible()) === before, `toggle of layer ${layer} does not work`);
  }

  // Clicks on the models: each visible one opens its own panel.
  let clicked = 0, visibleObjects = [];
  for (let row = 0; row < alignment.objects.length; ++row) {
    const pixel = await page.evaluate((r) => window.caoaViewer.pixelOf(r), row);
    if (!pixel) continue;
    visibleObjects.push(row);
    await page.mouse.click(pixel.x, pixel.y);
    const panel = await page.evaluate(() => {
      const p = document.getElementById('object-panel');
      const cell = (f) => p.querySelector(`[data-field="${f}"]`);
      return {hidden: p.hidden, row: Number(p.dataset.row), id: cell('id_cad')?.textContent,
              translation: cell('translation')?.className};
    });
    const expected = alignment.objects[row].id_cad;
    if (check(!panel.hidden && panel.row === row && panel.id === expected,
              `click on object ${row} at (${pixel.x.toFixed(0)}, ${pixel.y.toFixed(0)}): panel ` +
              `${panel.hidden ? 'hidden' : `of row ${panel.row}, model ${panel.id}`}, expected ${expected}`)) {
      ++clicked;
    }
    if (annotatedModels !== null) {
      check(['pass', 'fail'].includes(panel.translation) || panel.translation === undefined,
            `object ${row}: translation cell without pass / fail`);
    }
  }
  check(visibleObjects.length >= Math.ceil(alignment.objects.length / 2),
        `only ${visibleObjects.length} of ${alignment.objects.length} models visible from the start view`);

  // The screenshot for people (a selected object shows its panel), then two for the checks.
  if (visibleObjects.length) await page.evaluate((r) => window.caoaViewer.select(r), visibleObjects[0]);
  await page.screenshot({path: args.screenshot});
  await page.evaluate(() => {
    window.caoaViewer.select(null);
    document.querySelectorAll('.panel').forEach((p) => { p.style.display = 'none'; });
  });
  const full = await page.screenshot({encoding: 'base64'});
  await page.evaluate(() => {
    for (const name of window.caoaViewer.layerNames()) {
      window.caoaViewer.scene.getObjectByName('layer:' + name).visible = name === 'cad';
    }
    window.dispatchEvent(new Event('resize'));  // Renders again.
  });
  const models = await page.screenshot({encoding: 'base64'});

  // Pixel statistics in the browser itself (it decodes the PNGs).
  const stats = await page.evaluate(async (shots, colors) => {
    const pixels = async (b64) => {
      const image = new Image();
      image.src = 'data:image/png;base64,' + b64;
      await image.decode();
      const canvas = document.createElement('canvas');
      canvas.width = image.width;
      canvas.height = image.height;
      const context = canvas.getContext('2d');
      context.drawImage(image, 0, 0);
      return context.getImageData(0, 0, image.width, image.height).data;
    };
    const hsv = (r, g, b) => {
      const max = Math.max(r, g, b), min = Math.min(r, g, b), d = max - min;
      let h = 0;
      if (d > 0) {
        if (max === r) h = ((g - b) / d) % 6;
        else if (max === g) h = (b - r) / d + 2;
        else h = (r - g) / d + 4;
      }
      return [(h * 60 + 360) % 360, max ? d / max : 0, max / 255];
    };
    const full = await pixels(shots[0]), models = await pixels(shots[1]);
    let nonWhite = 0;
    const distinct = new Set();
    for (let i = 0; i < full.length; i += 4) {
      if (full[i] < 245 || full[i + 1] < 245 || full[i + 2] < 245) ++nonWhite;
      distinct.add((full[i] >> 3) << 10 | (full[i + 1] >> 3) << 5 | (full[i + 2] >> 3));
    }
    const present = colors.map((c) => {
      const [h, s] = hsv(...c);
      if (s < 0.3) return null;  // Greys: indistinguishable from shading.
      let count = 0;
      for (let i = 0; i < models.length; i += 4) {
        const [ph, ps, pv] = hsv(models[i], models[i + 1], models[i + 2]);
        const dh = Math.min(Math.abs(ph - h), 360 - Math.abs(ph - h));
        if (ps > 0.25 && pv > 0.12 && dh < 15) ++count;
      }
      return count;
    });
    return {nonWhite: nonWhite / (full.length / 4), distinct: distinct.size, present};
  }, [full, models], alignment.objects.map((_, row) => palette(row)));

  // A room's scan fills much of the view; the models alone (a page without --scan) much less.
  const minNonWhite = counts.layers.includes('scan') ? 0.1 : 0.02;
  check(stats.nonWhite > minNonWhite,
        `screenshot nearly blank: ${(100 * stats.nonWhite).toFixed(1)}% non-white`);
  check(stats.distinct > 100, `screenshot has only ${stats.distinct} distinct colours`);
  let coloured = 0, tested = 0;
  for (const row of visibleObjects) {
    const count = stats.present[row];
    if (count === null) continue;
    ++tested;
    if (check(count >= 20, `colour of object ${row} (${palette(row)}) on ${count} pixels only`)) ++coloured;
  }
  check(errors.length === 0, errors.join('\n'));
  const summary = {
    page: args.page, webgl, load_seconds: loadSeconds, objects: counts.objects,
    truth_wireframes: counts.truth, layers: counts.layers, visible: visibleObjects.length,
    clicked, colours_present: `${coloured} of ${tested}`,
    non_white: Number(stats.nonWhite.toFixed(3)), distinct_colours: stats.distinct,
    console_errors: errors.length,
  };
  console.log(JSON.stringify(summary));
  if (args.summary) writeFileSync(args.summary, JSON.stringify(summary, null, 1) + '\n');
} finally {
  await browser.close();
}
if (failures.length) {
  console.error('viewer browser test FAILED:\n  ' + failures.join('\n  '));
  process.exit(1);
}
console.log('viewer browser test passed');

// render/color.cc PaletteColor: object i of a scan has colour i (as in render.png).
function palette(i) {
  const colors = [[0, 114, 189], [230, 97, 1], [52, 160, 64], [204, 34, 51], [125, 80, 180],
                  [140, 86, 60], [222, 100, 175], [100, 100, 100], [175, 175, 20], [20, 175, 200],
                  [125, 180, 235], [250, 175, 100], [150, 220, 130], [250, 145, 145],
                  [195, 170, 225], [205, 160, 135], [245, 185, 220], [185, 185, 185],
                  [220, 220, 120], [150, 220, 235]];
  return colors[i % colors.length];
}
