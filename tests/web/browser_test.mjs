// Loads the web build (examples/web) in headless Chromium with WebGPU on SwiftShader, waits
// for frames, saves the canvas, and checks the page's health: no console error, no page
// exception, and each broken glTF dropped on it shows the importer's message while it keeps
// rendering; its frame time is never shorter than the GPU's; a lost device is followed by a new
// one; and a browser without WebGPU gets a message instead of a blank canvas. A glTF file with
// alpha-blended materials, dropped on a four-sample page, is saved beside OUT.png as
// OUT-glass.png for the native comparison.
// Usage: node browser_test.mjs WEB_FOLDER OUT.png BROKEN.gltf[,BROKEN.gltf...] GLASS.gltf [PAGE_SCREENSHOT.png]
import { createServer } from 'node:http';
import { readFile, writeFile } from 'node:fs/promises';
import { extname, join } from 'node:path';
import puppeteer from 'puppeteer-core';

const [root, out, broken, glass, pageShot] = process.argv.slice(2);
const types = { '.html': 'text/html', '.js': 'text/javascript', '.wasm': 'application/wasm' };
const server = createServer(async (req, res) => {
  const path = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  try {
    const data = await readFile(join(root, path === '/' ? 'index.html' : path));
    res.writeHead(200, { 'Content-Type': types[extname(path)] || 'application/octet-stream' });
    res.end(data);
  } catch {
    res.writeHead(404);
    res.end();
  }
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const port = server.address().port;

const browser = await puppeteer.launch({
  executablePath: '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--enable-unsafe-webgpu', '--enable-features=Vulkan', '--use-vulkan=swiftshader',
    '--use-webgpu-adapter=swiftshader', '--use-angle=swiftshader', '--disable-vulkan-surface',
    '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const problems = [];
let failed = false;
try {
  const page = await browser.newPage();
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page exception: ${e.message}`));
  await page.setViewport({ width: 400, height: 260 });
  await page.goto(`http://127.0.0.1:${port}/index.html?width=320&height=180&lights=256&seed=3&t=0&markers=0&msaa=1`);
  const waitFrames = (n) => page.waitForFunction(
    (n) => window.tilelight.error !== null || window.tilelight.frames >= n, { timeout: 120000, polling: 200 }, n);
  await waitFrames(3);
  const state = await page.evaluate(() => ({ ...window.tilelight, status: document.getElementById('status').textContent }));
  console.log(`page: ${JSON.stringify(state)}`);
  if (state.error) throw new Error(`the page failed: ${state.error}`);
  const dataUrl = await page.evaluate(() => document.getElementById('canvas').toDataURL('image/png'));
  await waitFrames(13);
  console.log(`after 13 frames: ${await page.evaluate(() => document.getElementById('status').textContent)}`);
  // The frame time is the GPU's pace: never shorter than the GPU's own time for a frame.
  const pace = await page.evaluate(() => ({ frameMs: window.tilelight.frameMs, gpuMs: window.tilelight.gpuMs }));
  console.log(`frame time ${pace.frameMs.toFixed(1)} ms, GPU time ${pace.gpuMs?.toFixed(1)} ms`);
  if (!(pace.frameMs > 0)) problems.push(`no frame time after 13 frames: ${JSON.stringify(pace)}`);
  // SwiftShader's WebGPU has timestamp queries: without GPU times there is nothing to hold the
  // frame time to, and the check must not pass by skipping.
  if (pace.gpuMs === null) problems.push('no GPU time after 13 frames: the frame time is held to nothing');
  else if (pace.frameMs < 0.9 * pace.gpuMs) {
    problems.push(`the frame time ${pace.frameMs} ms is shorter than the GPU time ${pace.gpuMs} ms`);
  }
  await writeFile(out, Buffer.from(dataUrl.split(',')[1], 'base64'));
  // The shading control: every culling variant and brute force draw the same frame (the
  // time is fixed). The canvas's pixels, through a 2D canvas, against the first frame's.
  // (A WebGPU canvas drawn straight into a 2D one comes out blank in headless Chromium; its
  // PNG, decoded, does not.)
  const grab = (keep) => page.evaluate(async (keep) => {
    const source = document.getElementById('canvas');
    const image = new Image();
    image.src = source.toDataURL('image/png');
    await image.decode();
    const copy = document.createElement('canvas');
    [copy.width, copy.height] = [source.width, source.height];
    const context = copy.getContext('2d');
    context.drawImage(image, 0, 0);
    const data = context.getImageData(0, 0, copy.width, copy.height).data;
    if (keep) {
      window.firstFrame = data;
      let lit = 0;
      for (let i = 0; i < data.length; i += 4) lit += data[i] + data[i + 1] + data[i + 2] > 30 ? 1 : 0;
      return lit;
    }
    let [worst, differing] = [0, 0];
    for (let i = 0; i < data.length; i++) {
      const d = Math.abs(data[i] - window.firstFrame[i]);
      worst = Math.max(worst, d);
      differing += d > 0 ? 1 : 0;
    }
    return { worst, differing };
  }, keep);
  // A blank copy would make every comparison pass: the frame must be mostly lit.
  const lit = await grab(true);
  if (!(lit > 320 * 180 / 4)) problems.push(`the canvas copy has only ${lit} lit pixels`);
  for (const shading of ['flat', 'binned-depth', 'clustered', 'brute', 'binned']) {
    await page.select('#shading', shading);
    await waitFrames((await page.evaluate(() => window.tilelight.frames)) + 2);
    const { worst, differing } = await grab(false);
    console.log(`shading ${shading}: ${differing} channels differ from binned, by at most ${worst}`);
    // One 8-bit step is what a one-ULP difference in HDR can become.
    if (worst > 1) problems.push(`shading ${shading} differs from binned by ${worst} steps`);
  }
  // The tile-class control: unclassed and at each threshold, the same frame again.
  for (const classes of ['off', '16', '4']) {
    await page.select('#classes', classes);
    await waitFrames((await page.evaluate(() => window.tilelight.frames)) + 2);
    const { worst, differing } = await grab(false);
    console.log(`classes ${classes}: ${differing} channels differ from the default, by at most ${worst}`);
    if (worst > 1) problems.push(`classes ${classes} differ from the default by ${worst} steps`);
  }
  // Four samples a pixel: the same frame, for the native comparison beside the first.
  {
    const msaa = await browser.newPage();
    await msaa.setViewport({ width: 400, height: 260 });
    await msaa.goto(`http://127.0.0.1:${port}/index.html?width=320&height=180&lights=256&seed=3&t=0&markers=0&msaa=4&shadows=16`);
    await msaa.waitForFunction(() => window.tilelight.error !== null || window.tilelight.frames >= 3, { timeout: 120000, polling: 200 });
    const error = await msaa.evaluate(() => window.tilelight.error);
    if (error) problems.push(`the page failed at 4 samples: ${error}`);
    const url = await msaa.evaluate(() => document.getElementById('canvas').toDataURL('image/png'));
    await writeFile(out.replace(/\.png$/, '-msaa4.png'), Buffer.from(url.split(',')[1], 'base64'));
    // Glass: the file with blended materials replaces the scene on the same page.
    const before = await msaa.evaluate(() => window.tilelight.frames);
    const bytes = [...await readFile(glass)];
    await msaa.evaluate((name, bytes) => window.tilelight.loadFile(name, new Uint8Array(bytes)),
      glass.split('/').pop(), bytes);
    await msaa.waitForFunction((n) => window.tilelight.error !== null || window.tilelight.frames >= n,
      { timeout: 120000, polling: 200 }, before + 3);
    const line = await msaa.evaluate(() => document.getElementById('error').textContent);
    if (line) problems.push(`the glass file gave a message: '${line}'`);
    const glassUrl = await msaa.evaluate(() => document.getElementById('canvas').toDataURL('image/png'));
    await writeFile(out.replace(/\.png$/, '-glass.png'), Buffer.from(glassUrl.split(',')[1], 'base64'));
    console.log(`glass: ${glass.split('/').pop()} drawn at 4 samples`);
    await msaa.close();
  }
  // Broken files: the importer's message on the page, and frames go on.
  for (const path of broken.split(',')) {
    const name = path.split('/').pop();
    const bytes = [...await readFile(path)];
    const before = await page.evaluate(() => window.tilelight.frames);
    await page.evaluate((name, bytes) => window.tilelight.loadFile(name, new Uint8Array(bytes)), name, bytes);
    await waitFrames(before + 3);
    const errorText = await page.evaluate(() => document.getElementById('error').textContent);
    console.log(`after the broken file ${name}: ${errorText}`);
    if (!errorText.startsWith(`${name}: `)) problems.push(`no importer message on the page for ${name}: '${errorText}'`);
  }
  // A lost device: a message, then frames again on a new one.
  {
    const before = await page.evaluate(() => window.tilelight.frames);
    await page.evaluate(() => window.tilelight.loseDevice());
    await page.waitForFunction(() => window.tilelight.recoveries >= 1 || window.tilelight.error !== null,
      { timeout: 120000, polling: 200 });
    await waitFrames(before + 3);
    const after = await page.evaluate(() => ({ ...window.tilelight, line: document.getElementById('error').textContent }));
    console.log(`after a lost device: ${after.line}; ${after.frames - before} frames since`);
    if (after.error) problems.push(`the page failed after a lost device: ${after.error}`);
    if (!after.line.startsWith('recovered from a lost device')) problems.push(`no recovery message: '${after.line}'`);
  }
  if (pageShot) {
    // The page as a person sees it: 1024 animated lights with their markers.
    await page.setViewport({ width: 800, height: 450 });
    await page.goto(`http://127.0.0.1:${port}/index.html?lights=1024&seed=3`);
    await waitFrames(8);
    // Headless Chromium does not composite a WebGPU canvas into page screenshots: lay the
    // canvas's own pixels over it first.
    await page.evaluate(() => {
      const shot = document.createElement('img');
      shot.src = document.getElementById('canvas').toDataURL('image/png');
      shot.style.cssText = 'position: fixed; inset: 0; width: 100%; height: 100%';
      document.body.insertBefore(shot, document.getElementById('panel'));
      return new Promise((resolve) => { shot.onload = resolve; });
    });
    await page.screenshot({ path: pageShot });
  }
  // Without WebGPU: a message, not a blank canvas.
  const plain = await browser.newPage();
  await plain.evaluateOnNewDocument(() => {
    Object.defineProperty(Navigator.prototype, 'gpu', { get: () => undefined });
  });
  await plain.goto(`http://127.0.0.1:${port}/index.html`);
  await plain.waitForFunction(() => document.getElementById('message').style.display === 'flex', { timeout: 30000 });
  const message = await plain.evaluate(() => document.getElementById('message').textContent);
  console.log(`without WebGPU: ${message}`);
  if (!message.includes('no WebGPU')) problems.push(`without WebGPU the page says '${message}'`);
} catch (e) {
  problems.push(String(e));
} finally {
  await browser.close();
  server.close();
}
for (const p of problems) console.log(p);
failed = problems.length > 0;
console.log(failed ? 'browser test FAILED' : 'browser test passed');
process.exit(failed ? 1 : 0);
