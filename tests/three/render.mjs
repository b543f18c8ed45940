// Renders a page of a `toon export --engine three` folder in headless Chromium (the
// system's), reads the canvas back and writes it as a PNG. The page's import map points
// `three` at a CDN; those requests are answered from node_modules, and everything else
// from a loopback server over the export folder, so nothing leaves the machine.
//
// node render.mjs --dir DIR [--page PAGE.html] --width W --height H --angle gl-egl|swiftshader --out FILE.png [--lights X,Y,Z;X,Y,Z...]
// Prints the WebGL renderer's name on stdout; exits non-zero with the page's error.
// With --lights, the page's light is then moved to each direction in turn, in the same
// page (`window.toonMoveLight`, which redraws), and each frame is written as
// FILE.light<i>.png: the engine's own light, moved between frames.

import http from 'node:http';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import puppeteer from 'puppeteer-core';

const here = path.dirname(fileURLToPath(import.meta.url));
const args = Object.fromEntries(
  process.argv.slice(2).reduce((pairs, a, i, all) => (a.startsWith('--') ? [...pairs, [a.slice(2), all[i + 1]]] : pairs), []),
);
for (const key of ['dir', 'width', 'height', 'angle', 'out']) {
  if (!args[key]) throw new Error(`render.mjs: --${key} is required`);
}
const dir = path.resolve(args.dir);
const page = args.page ?? 'index.html';
const threeRoot = path.join(here, 'node_modules', 'three');
const types = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.glb': 'model/gltf-binary', '.png': 'image/png' };

function serveFile(file, res) {
  fs.readFile(file, (err, data) => {
    if (err) { res.writeHead(404); res.end(); return; }
    res.writeHead(200, { 'content-type': types[path.extname(file)] ?? 'application/octet-stream' });
    res.end(data);
  });
}

const server = http.createServer((req, res) => {
  const url = new URL(req.url, 'http://localhost');
  const file = path.join(dir, path.normalize(decodeURIComponent(url.pathname)));
  if (!file.startsWith(dir)) { res.writeHead(403); res.end(); return; }
  serveFile(file, res);
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const port = server.address().port;

const flags = {
  'gl-egl': ['--use-angle=gl-egl', '--ignore-gpu-blocklist'],
  swiftshader: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
}[args.angle];
if (!flags) throw new Error(`render.mjs: unknown --angle ${args.angle}`);
const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-dev-shm-usage', ...flags],
});
let failure = null;
try {
  const tab = await browser.newPage();
  const errors = [];
  tab.on('requestfailed', (r) => errors.push(`failed to load ${r.url()}`));
  tab.on('pageerror', (e) => errors.push(e.message));
  tab.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  await tab.setRequestInterception(true);
  const cdn = 'https://cdn.jsdelivr.net/npm/three@0.187.0/';
  tab.on('request', (request) => {
    const url = request.url();
    if (url.startsWith(cdn)) {
      const file = path.join(threeRoot, url.slice(cdn.length));
      fs.readFile(file, (err, body) => (err
        ? request.respond({ status: 404, body: '' })
        : request.respond({
          status: 200,
          contentType: 'text/javascript',
          headers: { 'access-control-allow-origin': '*' },
          body,
        })));
    } else if (url.startsWith(`http://127.0.0.1:${port}/`)) {
      request.continue();
    } else {
      request.abort();
    }
  });
  await tab.setViewport({ width: Number(args.width), height: Number(args.height) });
  await tab.goto(`http://127.0.0.1:${port}/${page}?width=${args.width}&height=${args.height}`);
  await tab
    .waitForFunction('window.toonStatus !== undefined', { timeout: 60000 })
    .catch((e) => { throw new Error(`the page did not finish: ${e.message}\n${errors.join('\n')}`); });
  const status = await tab.evaluate('window.toonStatus');
  if (status !== 'rendered') throw new Error(`${status}\n${errors.join('\n')}`);
  const capture = () => tab.evaluate(() => {
    const canvas = document.querySelector('canvas');
    const gl = canvas.getContext('webgl2');
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    return {
      png: canvas.toDataURL('image/png'),
      renderer: gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER),
    };
  });
  const { png, renderer } = await capture();
  fs.writeFileSync(args.out, Buffer.from(png.split(',')[1], 'base64'));
  const lights = args.lights ? args.lights.split(';').map((l) => l.split(',').map(Number)) : [];
  for (const [i, direction] of lights.entries()) {
    if (direction.length !== 3 || direction.some(Number.isNaN)) throw new Error(`render.mjs: --lights: \`${args.lights}\` is not X,Y,Z;X,Y,Z...`);
    const moved = await tab.evaluate((d) => {
      if (typeof window.toonMoveLight !== 'function') return 'the page has no window.toonMoveLight';
      window.toonMoveLight(d);
      return null;
    }, direction);
    if (moved) throw new Error(moved);
    const frame = await capture();
    fs.writeFileSync(args.out.replace(/\.png$/, `.light${i}.png`), Buffer.from(frame.png.split(',')[1], 'base64'));
  }
  console.log(renderer);
} catch (e) {
  failure = e;
} finally {
  await browser.close();
  server.close();
}
if (failure) {
  console.error(failure.message ?? failure);
  process.exit(1);
}
