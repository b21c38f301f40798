// Browser test of the `livgo serve` web UI: starts the real server on a free loopback port,
// drives Debian's chromium through playwright-core, uploads a small simulated log through the
// page, waits for the job to complete and checks the 3D viewer shows the whole map.
//
// Environment: LIVGO_BIN (livgo executable), LIVGO_WEB_DIR (BUILD/web), LIVGO_WEB_DEPS
// (BUILD/web-deps, holding playwright-core), LIVGO_TEST_LOG (folder with log.bag, livgo.yaml).
// When one is missing, chromium is absent or playwright-core does not load, the test is skipped:
// run directly (`node tests/server/web_ui.test.mjs`, as ctest does) it exits 77; under
// `node --test` it reports a skipped test.
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { createWriteStream, existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { setTimeout as sleep } from 'node:timers/promises';

const CHROMIUM = '/usr/bin/chromium';
const JOB_TIMEOUT_MS = 240_000;

async function loadPlaywright() {
  const env = ['LIVGO_BIN', 'LIVGO_WEB_DIR', 'LIVGO_WEB_DEPS', 'LIVGO_TEST_LOG'];
  const missing = env.filter((name) => !process.env[name]);
  if (missing.length) return { reason: `${missing.join(', ')} not set` };
  for (const file of [process.env.LIVGO_BIN, path.join(process.env.LIVGO_WEB_DIR, 'index.html'),
    path.join(process.env.LIVGO_TEST_LOG, 'log.bag'), path.join(process.env.LIVGO_TEST_LOG, 'livgo.yaml'), CHROMIUM]) {
    if (!existsSync(file)) return { reason: `${file} does not exist` };
  }
  const entry = path.join(process.env.LIVGO_WEB_DEPS, 'node_modules', 'playwright-core', 'index.mjs');
  try {
    const { chromium } = await import(pathToFileURL(entry).href);
    return { chromium };
  } catch (error) {
    return { reason: `cannot import playwright-core from ${entry}: ${error.message}` };
  }
}

const { chromium, reason: skipReason } = await loadPlaywright();
if (skipReason) {
  console.log(`web_ui.test: skipped: ${skipReason}`);
  // Under `node --test` the file runs in a child whose exit code would count as a failure.
  if (!process.env.NODE_TEST_CONTEXT) process.exit(77);
}

let tmp = '';
const cleanups = [];
let passed = false;
after(async () => {
  for (const cleanup of cleanups.reverse()) {
    try {
      await cleanup();
    } catch (error) {
      console.log(`cleanup: ${error.message}`);
    }
  }
  // Keep the screenshot and the server log; drop the job data unless something failed.
  if (passed && tmp) rmSync(path.join(tmp, 'data'), { recursive: true, force: true });
});

/** Starts `livgo serve` on a free port; resolves to its base URL once /api/v1/health answers. */
async function startServer() {
  const dataDir = path.join(tmp, 'data');
  const portFile = path.join(tmp, 'port');
  mkdirSync(dataDir);
  const logPath = path.join(tmp, 'server.log');
  const log = createWriteStream(logPath);
  const args = ['serve', '--data', dataDir, '--port', '0', '--port-file', portFile,
    '--web', process.env.LIVGO_WEB_DIR, '--workers', '1'];
  const server = spawn(process.env.LIVGO_BIN, args, { stdio: ['ignore', 'pipe', 'pipe'] });
  server.stdout.pipe(log);
  server.stderr.pipe(log);
  let exited = null;
  server.on('exit', (code, signal) => { exited = signal || `exit code ${code}`; });
  cleanups.push(async () => {
    if (exited === null) {
      server.kill('SIGTERM');
      for (let i = 0; i < 50 && exited === null; i += 1) await sleep(100);
      if (exited === null) server.kill('SIGKILL');
    }
  });
  const serverLog = () => (existsSync(logPath) ? readFileSync(logPath, 'utf8').slice(-4000) : '');

  const deadline = Date.now() + 30_000;
  let port = 0;
  while (!port) {
    if (exited !== null) throw new Error(`livgo serve ended (${exited}):\n${serverLog()}`);
    if (Date.now() > deadline) throw new Error(`no port file ${portFile} after 30 s:\n${serverLog()}`);
    if (existsSync(portFile)) port = Number.parseInt(readFileSync(portFile, 'utf8'), 10) || 0;
    if (!port) await sleep(100);
  }
  const base = `http://127.0.0.1:${port}`;
  for (;;) {
    try {
      const res = await fetch(`${base}/api/v1/health`);
      if (res.ok && (await res.json()).status === 'ok') break;
    } catch {
      // not listening yet
    }
    if (exited !== null) throw new Error(`livgo serve ended (${exited}):\n${serverLog()}`);
    if (Date.now() > deadline) throw new Error(`/api/v1/health never answered ok:\n${serverLog()}`);
    await sleep(100);
  }
  return { base, serverLog };
}

/** The N of `element vertex N` in the header of a PLY file. */
function plyVertexCount(bytes) {
  const head = Buffer.from(bytes.slice(0, Math.min(bytes.byteLength, 4096))).toString('latin1');
  const end = head.indexOf('end_header');
  assert.ok(end > 0, 'map.ply has no end_header in its first 4 KiB');
  const match = /^element vertex (\d+)\s*$/m.exec(head.slice(0, end));
  assert.ok(match, `map.ply header has no "element vertex N" line:\n${head.slice(0, end)}`);
  return Number(match[1]);
}

test('web UI: upload a log, follow the job, view its map', { skip: skipReason, timeout: 420_000 }, async () => {
  tmp = mkdtempSync(path.join(tmpdir(), 'livgo-webui-'));
  const { base, serverLog } = await startServer();
  const origin = new URL(base).origin;

  const browser = await chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--disable-default-apps', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  cleanups.push(() => browser.close());
  const context = await browser.newContext({ viewport: { width: 1280, height: 1400 }, acceptDownloads: false });
  // Nothing but the server under test may be loaded.
  const blocked = [];
  await context.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith(`${origin}/`)) return route.continue();
    blocked.push(url);
    return route.abort();
  });
  const page = await context.newPage();
  const pageErrors = [];
  const consoleErrors = [];
  page.on('pageerror', (error) => pageErrors.push(error));
  page.on('console', (msg) => { if (msg.type() === 'error') consoleErrors.push(msg.text()); });
  const diagnostics = () => `page errors: ${pageErrors.join('; ') || 'none'}\n`
    + `console errors: ${consoleErrors.join('; ') || 'none'}\nserver log:\n${serverLog()}`;

  await page.goto(`${base}/`);
  await page.waitForSelector('#submit');
  // The presets list comes from /api/v1/info.
  await page.waitForFunction(() => document.querySelector('#server-info').textContent !== '');

  // Upload through the form.
  const name = `webui-${process.pid}`;
  await page.setInputFiles('#files', path.join(process.env.LIVGO_TEST_LOG, 'log.bag'));
  await page.setInputFiles('#config', path.join(process.env.LIVGO_TEST_LOG, 'livgo.yaml'));
  await page.fill('#name', name);
  await page.fill('#set', 'map_output.voxel_m=0.2');
  await page.click('#submit');
  const status = await page.waitForSelector('#upload-status[data-job-id], #upload-status[data-error]', { timeout: 60_000 });
  const id = await status.getAttribute('data-job-id');
  assert.ok(id, `upload failed: ${await status.textContent()}\n${diagnostics()}`);
  console.log(`job ${id} created`);

  // The job row shows its progress until the job ends.
  const row = `#jobs tr.job[data-id="${id}"]`;
  await page.waitForSelector(row, { timeout: 10_000 });
  assert.equal(await page.textContent(`${row} .name`), name);
  await page.waitForFunction(
    (sel) => ['completed', 'failed', 'canceled'].includes(document.querySelector(sel)?.dataset.status),
    row, { timeout: JOB_TIMEOUT_MS, polling: 500 },
  );
  const finalStatus = await page.getAttribute(row, 'data-status');
  assert.equal(finalStatus, 'completed',
    `job ended ${finalStatus}: ${await page.textContent(`${row} .job-error`)}\n${diagnostics()}`);
  assert.equal(await page.textContent(`${row} .status-name`), 'completed');
  assert.equal(await page.getAttribute(`${row} progress`, 'value'), '100');

  // Details: the assets as download links, then the viewer.
  await page.click(`${row} a.details`);
  const mapLink = await page.waitForSelector('#assets a[data-name="map.ply"]', { timeout: 20_000 });
  assert.equal(await mapLink.getAttribute('href'), `/api/v1/jobs/${encodeURIComponent(id)}/assets/map.ply`);
  const ply = await (await fetch(`${base}/api/v1/jobs/${id}/assets/map.ply`)).arrayBuffer();
  const vertices = plyVertexCount(ply);
  assert.ok(vertices > 0, 'map.ply is empty');

  await page.click('#view-btn');
  const count = await page.waitForSelector('#point-count[data-count]', { timeout: 60_000 })
    .catch(async (error) => {
      throw new Error(`${error.message}\nviewer status: ${await page.textContent('#viewer-status')}\n${diagnostics()}`);
    });
  assert.equal(Number(await count.getAttribute('data-count')), vertices);
  assert.equal(await count.textContent(), `${vertices} points`);

  // The canvas is not blank: count pixels that differ from the background colour.
  const pixels = await page.evaluate(() => {
    const container = document.querySelector('#viewer');
    const gl = container.querySelector('canvas');
    const hex = container.dataset.background;
    const bg = [1, 3, 5].map((i) => Number.parseInt(hex.slice(i, i + 2), 16));
    const canvas = document.createElement('canvas');
    canvas.width = gl.width;
    canvas.height = gl.height;
    const ctx = canvas.getContext('2d');
    ctx.drawImage(gl, 0, 0);
    const { data } = ctx.getImageData(0, 0, canvas.width, canvas.height);
    let differing = 0;
    for (let i = 0; i < data.length; i += 4) {
      const d = Math.abs(data[i] - bg[0]) + Math.abs(data[i + 1] - bg[1]) + Math.abs(data[i + 2] - bg[2]);
      if (d > 24) differing += 1;
    }
    return { differing, total: data.length / 4, width: canvas.width, height: canvas.height };
  });
  console.log(`viewer: ${vertices} points, ${pixels.differing} of ${pixels.total} pixels (${pixels.width}x${pixels.height}) differ from the background`);
  const screenshot = path.join(tmp, 'viewer.png');
  await page.screenshot({ path: screenshot, fullPage: true });
  console.log(`screenshot: ${screenshot}`);
  assert.ok(pixels.differing > 500, `the viewer looks blank: ${pixels.differing} non-background pixels`);

  assert.deepEqual(pageErrors.map(String), [], 'page errors');
  assert.deepEqual(blocked, [], 'requests to other hosts');
  passed = true;
});
