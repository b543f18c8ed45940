// Compiles and links GLSL ES file sets that `toon emit --target glsl-es` wrote, in
// WebGL 2 in headless Chromium (the system's), and checks that every name the folder's
// interface.json gives (attributes, uniform blocks, samplers) binds in the linked
// program at the location it states.
//
// node link.mjs --angle gl-egl|swiftshader DIR...
// Prints one line per pass; exits non-zero if any pass fails.

import fs from 'node:fs';
import path from 'node:path';
import puppeteer from 'puppeteer-core';

const argv = process.argv.slice(2);
const angleAt = argv.indexOf('--angle');
const angle = argv[angleAt + 1];
const dirs = argv.filter((_, i) => i !== angleAt && i !== angleAt + 1);
const flags = {
  'gl-egl': ['--use-angle=gl-egl', '--ignore-gpu-blocklist'],
  swiftshader: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
}[angle];
if (!flags || dirs.length === 0) throw new Error('usage: node link.mjs --angle gl-egl|swiftshader DIR...');

const sets = [];
for (const dir of dirs) {
  const manifest = JSON.parse(fs.readFileSync(path.join(dir, 'interface.json'), 'utf8'));
  for (const [pass, iface] of Object.entries(manifest.passes)) {
    sets.push({
      name: `${dir}: ${pass}`,
      vertex: fs.readFileSync(path.join(dir, `${pass}.vert`), 'utf8'),
      fragment: fs.readFileSync(path.join(dir, `${pass}.frag`), 'utf8'),
      iface,
    });
  }
}

const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-dev-shm-usage', ...flags],
});
let results;
try {
  const tab = await browser.newPage();
  await tab.goto('about:blank');
  results = await tab.evaluate((sets) => {
    const gl = document.createElement('canvas').getContext('webgl2');
    if (!gl) return [{ name: 'WebGL 2', error: 'no WebGL 2 context' }];
    return sets.map(({ name, vertex, fragment, iface }) => {
      const shader = (type, source) => {
        const s = gl.createShader(type);
        gl.shaderSource(s, source);
        gl.compileShader(s);
        return s;
      };
      const vs = shader(gl.VERTEX_SHADER, vertex);
      const fs = shader(gl.FRAGMENT_SHADER, fragment);
      const program = gl.createProgram();
      gl.attachShader(program, vs);
      gl.attachShader(program, fs);
      gl.linkProgram(program);
      if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
        return { name, error: `does not link: ${gl.getShaderInfoLog(vs)} ${gl.getShaderInfoLog(fs)} ${gl.getProgramInfoLog(program)}` };
      }
      const unbound = [];
      for (const a of iface.vertex_attributes) {
        if (gl.getAttribLocation(program, a.glsl_name) !== a.location) unbound.push(`attribute ${a.glsl_name}`);
      }
      for (const b of iface.uniform_blocks) {
        for (const n of Object.values(b.glsl_name)) {
          if (gl.getUniformBlockIndex(program, n) === gl.INVALID_INDEX) unbound.push(`block ${n}`);
        }
      }
      for (const t of iface.textures) {
        for (const n of Object.values(t.glsl_name)) {
          if (gl.getUniformLocation(program, n) === null) unbound.push(`sampler ${n}`);
        }
      }
      return unbound.length ? { name, error: `names that do not bind: ${unbound.join(', ')}` } : { name };
    });
  }, sets);
} finally {
  await browser.close();
}
let failed = 0;
for (const r of results) {
  console.log(`${r.name}: ${r.error ?? 'linked, every name binds'}`);
  if (r.error) failed += 1;
}
process.exit(failed ? 1 : 0);
