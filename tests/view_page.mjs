// view_page.mjs URL OUT CAMERA SIZE [PARAMS]: opens the viewer's page in headless Chromium (Debian's, driven
// by playwright-core from web/node_modules; WebGL through SwiftShader) and writes into OUT:
//   splat.png, world.png  the two canvases, SIZExSIZE, through dataset camera CAMERA, over green
//   page.png              the whole page in split mode with the cameras and the training panel
//                         (PARAMS: more of the page's URL parameters, e.g. back=1.8)
//   status.json           what the page reports (window.vwStatus): instance and mesh counts, ...
//   click.json            a click on another camera's frustum: the camera aimed at, the view the
//                         page then looks through and the width of the photo it shows
// view_page.mjs --live URL OUT: opens the page of a run folder (OUT/ready once it polls) and, as a
// training run fills the folder, writes OUT/live.json once
// the run's finished splat and its world are on the page (or after 10 minutes): the splat and
// world versions and the training panel's lines the page went through, and the page's errors.
// tests/test_view_page_slow.c runs both and checks what they write.
import { createRequire } from 'module';
import { writeFileSync } from 'fs';
import { fileURLToPath } from 'url';
import path from 'path';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '..', 'web', 'package.json'));
const { chromium } = require('playwright-core');
const live = process.argv[2] === '--live';
const [url, out, cameraIndex, size, extra] = process.argv.slice(live ? 3 : 2);
const log = (...a) => console.log(new Date().toISOString().slice(11, 19), ...a);

const browser = await chromium.launch({
  executablePath: process.env.VW_CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
         '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run',
         '--disable-default-apps', '--disable-extensions'],
});
// Follows a training run: what the page has loaded, each second, until it shows the final splat.
async function followLive(page) {
  const seen = { splat: [], world: [], steps: [], errors: [] };
  const add = (list, x) => { if (x && !list.includes(x)) list.push(x); };
  page.on('pageerror', (e) => seen.errors.push(e.message));
  await page.goto(`${url}?mode=split&still=1&bare=1`);
  await page.waitForFunction(() => document.getElementById('status').textContent !== 'loading', null,
                             { timeout: 240000, polling: 500 });
  writeFileSync(path.join(out, 'ready'), ''); // the page polls: the test may start training now
  for (let t = 0; t < 600; t++) {
    await new Promise((r) => setTimeout(r, 1000));
    const s = await page.evaluate(() => ({ ...window.vwStatus, step: document.getElementById('trainStep').textContent }));
    add(seen.splat, s.splatVersion), add(seen.world, s.worldVersion), add(seen.steps, s.step);
    const server = await (await fetch(`${url}api/state.json`)).json();
    if (server.splat_kind === 'splat.ply' && server.world_version === server.splat_version &&
        s.splatVersion === server.splat_version && s.worldVersion === server.world_version) break;
  }
  seen.errors.push(...(await page.evaluate(() => window.vwStatus.errors)));
  writeFileSync(path.join(out, 'live.json'), JSON.stringify(seen));
  log('live', JSON.stringify(seen));
}

try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 860 }, deviceScaleFactor: 1 });
  if (live) {
    await followLive(page);
    process.exit(0);
  }
  page.on('pageerror', (e) => log('page error:', e.message));
  page.on('console', (m) => { if (m.type() === 'error' && !m.text().includes('favicon')) log('console:', m.text()); });
  const loaded = () => window.vwStatus && window.vwStatus.splatLoaded && window.vwStatus.worldInstances > 0;
  // 1. both canvases through the dataset camera, nothing else drawn
  await page.goto(`${url}?mode=split&still=1&bare=1&frustums=0&bg=00ff00&camera=${cameraIndex}&w=${size}&h=${size}`);
  await page.waitForFunction(loaded, null, { timeout: 240000, polling: 500 });
  log('loaded');
  const shots = await page.evaluate(() => window.vwDraw());
  for (const k of ['splat', 'world'])
    writeFileSync(path.join(out, `${k}.png`), Buffer.from(shots[k].split(',')[1], 'base64'));
  const status = await page.evaluate(() => window.vwStatus);
  writeFileSync(path.join(out, 'status.json'), JSON.stringify(status, null, 1));
  log('drawn', JSON.stringify(status));
  // 2. the page as a user sees it: split view from a raised camera, frustums, the training panel
  await page.goto(`${url}?mode=split&still=1&camera=${cameraIndex}${extra ? '&' + extra : ''}`);
  await page.waitForFunction(loaded, null, { timeout: 240000, polling: 500 });
  await page.waitForFunction(() => !document.getElementById('training').hidden, null, { timeout: 60000 });
  await page.evaluate(() => window.vwDraw());
  await page.screenshot({ path: path.join(out, 'page.png'), timeout: 240000 });
  log('page.png');
  // 3. a click on another camera's frustum looks through it and shows its photo
  const target = await page.evaluate((k) => {
    for (let i = 0; i < window.vwStatus.cameras; i++) {
      const p = i !== k && window.vwScreenOf(i);
      if (p && p.picks === i) return { i, ...p };
    }
    return null;
  }, +cameraIndex);
  const click = { target, view: -1, photoWidth: 0 };
  if (target) {
    await page.mouse.click(target.x, target.y);
    await page.waitForFunction((i) => window.vwStatus.view === i, target.i, { timeout: 30000 }).catch(() => {});
    await page.waitForFunction(() => document.getElementById('photoImg').naturalWidth > 0, null, { timeout: 30000 })
      .catch(() => {});
    click.view = await page.evaluate(() => window.vwStatus.view);
    click.photoWidth = await page.evaluate(() => document.getElementById('photoImg').naturalWidth);
  }
  writeFileSync(path.join(out, 'click.json'), JSON.stringify(click));
  log('click', JSON.stringify(click));
} finally {
  await browser.close();
}
