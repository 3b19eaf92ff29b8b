// Opens a viewer page in headless Chromium (playwright-core, Debian's /usr/bin/chromium) and
// checks what a person would: no console errors, the figure and obstacles are drawn, the timeline
// moves the figure, toggles work, and the first and last frames look different.
// Usage: node viewer_check.mjs PAGE.html EXPECT.json [OUTDIR]
//   EXPECT: {"segments": n, "figure_meshes": n, "obstacles": n, "frames": n, optional "red_segment",
//            "red_frame", "self_frame", "self_points": [[x,y,z],[x,y,z]], "clear_frame"}
// Prints "viewer_check: ok ..." and exits 0, or exits 1 with what failed.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const modules = process.env.POSTURE_VIEWER_MODULES || path.join(here, '..', 'node_modules');
const require = createRequire(path.join(modules, 'noop.js'));
const { chromium } = require('playwright-core');

const [pagePath, expectPath, outDir] = process.argv.slice(2);
const expect = JSON.parse(fs.readFileSync(expectPath, 'utf8'));
const problems = [];
const check = (ok, msg) => { if (!ok) problems.push(msg); };

const browser = await chromium.launch({
  executablePath: process.env.POSTURE_CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
try {
  const page = await browser.newPage({ viewport: { width: 800, height: 600 } });
  const errors = [];
  const requests = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('request', (r) => { if (!r.url().startsWith('file:') && !r.url().startsWith('data:')) requests.push(r.url()); });
  await page.goto(pathToFileURL(path.resolve(pagePath)).href + '#play=0');
  await page.waitForFunction(() => window.posture && window.posture.ready, null, { timeout: 20000 });

  const counts = await page.evaluate(() => window.posture.meshCounts());
  check(counts.segments === expect.segments, `segments ${counts.segments}, expected ${expect.segments}`);
  check(counts.figure === expect.figure_meshes, `figure meshes drawn ${counts.figure}, expected ${expect.figure_meshes}`);
  check(counts.obstacles === expect.obstacles, `obstacle meshes ${counts.obstacles}, expected ${expect.obstacles}`);
  const frames = await page.evaluate(() => window.posture.frameCount);
  check(frames === expect.frames, `frames ${frames}, expected ${expect.frames}`);

  // The timeline (the range input a person drags) moves the figure.
  await page.evaluate(() => window.posture.setFrame(0));
  const p0 = await page.evaluate(() => window.posture.segmentWorldPosition(0));
  const shot0 = await page.screenshot();
  await page.$eval('#pv-timeline', (el, last) => { el.value = String(last); el.dispatchEvent(new Event('input')); }, frames - 1);
  const frameNow = await page.evaluate(() => window.posture.frame);
  check(frameNow === frames - 1, `timeline input went to frame ${frameNow}, expected ${frames - 1}`);
  const p1 = await page.evaluate(() => window.posture.segmentWorldPosition(0));
  const moved = Math.hypot(p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]);
  check(moved > 0.01, `the root moved only ${moved} m between the first and last frame`);
  const shot1 = await page.screenshot();
  check(!shot0.equals(shot1), 'screenshots of the first and last frames are identical');
  const caption = await page.$eval('#pv-caption', (el) => el.textContent);
  check(caption.includes(`frame ${frames} / ${frames}`), `caption does not show the last frame: ${caption}`);

  // Play advances the frame.
  await page.evaluate(() => window.posture.setFrame(0));
  await page.click('#pv-play');
  await page.waitForFunction(() => window.posture.frame > 0, null, { timeout: 10000 });

  // Clearance colours: a penetrating segment turns red.
  if (expect.red_segment !== undefined) {
    await page.evaluate((f) => { window.posture.setFrame(f); window.posture.setToggle('clearance', true); }, expect.red_frame);
    const c = await page.evaluate((j) => window.posture.segmentColor(j), expect.red_segment);
    check(c[0] > 0.5 && c[1] < 0.15 && c[2] < 0.15,  // linear RGB of #e53935
       `segment ${expect.red_segment} is not red when penetrating: ${c}`);
  }
  // Self pairs: at a frame where two segments that may not touch interpenetrate, the self-pair
  // toggle shows a red witness line between the expected points.
  if (expect.self_frame !== undefined) {
    await page.evaluate((f) => { window.posture.setToggle('clearance', false); window.posture.setFrame(f); }, expect.self_frame);
    const hidden = await page.evaluate(() => window.posture.selfPairLines().filter((l) => l.visible).length);
    check(hidden === 0, `self-pair lines visible before the toggle: ${hidden}`);
    const ok = await page.evaluate(() => window.posture.setToggle('self', true));
    check(ok, 'no self pairs toggle');
    const lines = await page.evaluate(() => window.posture.selfPairLines().filter((l) => l.visible));
    const red = lines.filter((l) => l.color[0] > 0.5 && l.color[1] < 0.15 && l.color[2] < 0.15);
    check(red.length > 0, `no red self-pair line at frame ${expect.self_frame}: ${JSON.stringify(lines)}`);
    if (red.length && expect.self_points) {
      const near = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]) < 1e-4;
      const [pa, pb] = expect.self_points;
      check(near(red[0].from, pa) && near(red[0].to, pb) || near(red[0].from, pb) && near(red[0].to, pa),
        `red self-pair line ${JSON.stringify(red[0])} is not between ${JSON.stringify(expect.self_points)}`);
    }
    // And a frame without self contact draws no red self line.
    if (expect.clear_frame !== undefined) {
      await page.evaluate((f) => window.posture.setFrame(f), expect.clear_frame);
      const redThere = await page.evaluate(() => window.posture.selfPairLines()
        .filter((l) => l.visible && l.color[0] > 0.5 && l.color[1] < 0.15).length);
      check(redThere === 0, `red self-pair lines at frame ${expect.clear_frame}, which has no self contact`);
    }
    await page.evaluate(() => window.posture.setToggle('self', false));
  }
  for (const name of ['sensors', 'witness']) {
    const ok = await page.evaluate((n) => window.posture.setToggle(n, true) !== false, name);
    check(ok, `no ${name} toggle`);
  }
  const sensorsVisible = await page.evaluate(() => {
    let n = 0; window.posture.scene.traverse((o) => { if (o.name.startsWith('sensor:') && o.visible) n += 1; }); return n;
  });
  check(sensorsVisible > 0, 'sensor toggle shows no sensors');
  if (outDir) {
    fs.mkdirSync(outDir, { recursive: true });
    fs.writeFileSync(path.join(outDir, 'first.png'), shot0);
    fs.writeFileSync(path.join(outDir, 'last.png'), shot1);
  }
  check(requests.length === 0, 'the page fetched: ' + requests.join(', '));
  check(errors.length === 0, 'console errors: ' + errors.join(' | '));
  if (problems.length) {
    console.error('viewer_check: ' + problems.join('\nviewer_check: '));
    process.exitCode = 1;
  } else {
    console.log(`viewer_check: ok ${counts.figure} figure meshes, ${counts.obstacles} obstacles, ${frames} frames, root moved ${moved.toFixed(3)} m`);
  }
} finally {
  await browser.close();
}
