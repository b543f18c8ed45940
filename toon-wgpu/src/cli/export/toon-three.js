// The binder: three.js materials for any program toon wrote, from the program's WebGL 2
// GLSL ES (no Y flip) and its interface.json alone, embedded above as PROGRAMS. Nothing
// here knows a program's names: vertex inputs, uniform members, maps and pipeline state
// are bound by what the manifest says they mean (their semantics), so toon's own
// materials and a user's programs take the same path.
//
// API: configureRenderer, createProgramMaterials, addProgramMeshes, sceneLights,
// loadToonScene (and PROGRAMS).

/**
 * A uniform member's declared range, as interface.json states it.
 * @typedef {Object} MemberRange
 * @property {number} min
 * @property {number} max
 * @property {number} nan The value NaN becomes.
 * @property {boolean} [wrap] Whether values outside are moved by whole periods (angles).
 */

/**
 * A member of a uniform block, as interface.json states it.
 * @typedef {Object} UniformMember
 * @property {string} name The Rust member name: a material parameter's key.
 * @property {number} offset Byte offset in the block (std140).
 * @property {string} type Its WGSL type (`f32`, `vec3<f32>`, `mat4x4<f32>`, ...).
 * @property {string} [semantic] What a host fills it with (`MODEL`, `LIGHT_COLOR`, ...); none for a material parameter.
 * @property {MemberRange} [range]
 * @property {string} [color_space]
 * @property {number[]} [default] A material parameter's default, its components in memory order.
 */

/**
 * One pass's part of interface.json (the fields the binder reads).
 * @typedef {Object} PassInterface
 * @property {{name: string, glsl_name: string, location: number, format: string, semantic?: string}[]} vertex_attributes
 * @property {{name: string, type_name: string, glsl_name: {vertex?: string, fragment?: string}, size: number, members: UniformMember[]}[]} uniform_blocks
 * @property {{name: string, glsl_name: {vertex?: string, fragment?: string}, sampler?: string, color_space?: string}[]} textures
 * @property {{name: string, state?: {filter: string, address_u: string, address_v: string}}[]} samplers
 * @property {{order: number, cull: string, depth_compare?: string|null, depth_write: boolean, color_encoding: string, blend?: string}} [pipeline]
 */

/**
 * One pass of a program: its shaders and its manifest.
 * @typedef {Object} Pass
 * @property {string} name The pass's name (its files' stem).
 * @property {string} vertex The vertex stage, GLSL ES 3.00 without its version directive (three.js writes it).
 * @property {string} fragment The fragment stage, likewise.
 * @property {PassInterface} interface
 */

/**
 * A program: its passes, in the order each object draws them.
 * @typedef {Object} Program
 * @property {Pass[]} passes
 */

/**
 * A material parameter's value: a number, or its components (a colour `[r, g, b]`).
 * @typedef {number | number[]} ParameterValue
 */

/**
 * The materials of one object drawn by one program.
 * @typedef {Object} ProgramMaterials
 * @property {Program} program
 * @property {THREE.RawShaderMaterial[]} passes One material per pass, in draw order.
 * @property {Record<string, ParameterValue>} parameters Every material parameter by its
 *   uniform member name, starting from the manifest's defaults: change a value and the
 *   next frame draws with it (kept in its declared range, as the program's own
 *   `to_bytes` keeps it).
 * @property {Record<string, THREE.Texture>} maps The maps by texture name, as given.
 */

/**
 * The light a frame's materials read from the three.js scene ({@link sceneLights}).
 * @typedef {Object} Lights
 * @property {THREE.Vector3} direction `LIGHT_DIRECTION`: towards the first visible
 *   DirectionalLight (from its world position to its target's), normalized; zero
 *   without one.
 * @property {THREE.Vector3} color `LIGHT_COLOR`: that light's colour times its
 *   intensity, linear; zero without one.
 * @property {THREE.Vector3} ambient `AMBIENT_COLOR`: every visible AmbientLight's
 *   colour times its intensity, plus every HemisphereLight's mean of sky and ground
 *   colour times its intensity, linear.
 */

/**
 * Sets what toon's shaders need: they write display-encoded colour (the manifest's
 * `color_encoding: display`), so no tone mapping and no output conversion; front faces
 * are counter-clockwise, three's default; objects are drawn in `renderOrder`.
 * @param {THREE.WebGLRenderer} renderer
 * @returns {THREE.WebGLRenderer} The same renderer.
 */
export function configureRenderer(renderer) {
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
  renderer.toneMapping = THREE.NoToneMapping;
  renderer.sortObjects = true;
  return renderer;
}

/**
 * The materials that draw one object with `program`: one RawShaderMaterial per pass,
 * in draw order, each filling its uniform blocks every frame (in `onBeforeRender`)
 * from the object, the camera, the scene's lights ({@link sceneLights}) and the
 * returned `parameters`. Give them to a mesh with {@link addProgramMeshes}.
 * @param {string | Program} program A key of {@link PROGRAMS} (what a `.glb`
 *   material's `extras.toon.program` names, or a library program's name), or a program.
 * @param {Object} [options]
 * @param {Record<string, ParameterValue>} [options.parameters] The material parameters by
 *   uniform member name; the others take the manifest's defaults. A name no pass has,
 *   or a value of the wrong size, is an error.
 * @param {Record<string, THREE.Texture>} [options.maps] The maps by the program's
 *   texture names; each is bound as a clone with the colour space and sampler state the
 *   manifest declares (the texture given is left as it is).
 * @param {() => number} [options.clock] Seconds, for `TIME`; by default since this call.
 * @returns {ProgramMaterials}
 */
export function createProgramMaterials(program, { parameters = {}, maps = {}, clock } = {}) {
  const resolved = typeof program === 'string' ? PROGRAMS[program] : program;
  if (!resolved) {
    throw new Error(`toon-three.js: no program \`${program}\`; this module has ${Object.keys(PROGRAMS).join(', ')}`);
  }
  const label = typeof program === 'string' ? `program \`${program}\`` : 'the program';
  const live = programParameters(resolved, parameters, label);
  const start = performance.now();
  const seconds = clock ?? (() => (performance.now() - start) / 1000);
  const passes = resolved.passes.map((pass) => passMaterial(pass, live, maps, seconds, `${label}, pass \`${pass.name}\``));
  return { program: resolved, passes, parameters: live, maps };
}

/**
 * Draws `mesh` with `materials`: the first pass on `mesh` itself, every further pass
 * (an outline, a glaze) as a child mesh over the same vertex data, each pass's
 * geometry naming the mesh's attributes as the pass's shaders name them, found by
 * semantic: `POSITION` as `position`, `NORMAL` as `normal`, `TANGENT` as `tangent`,
 * `TEXCOORD_0` and `_1` as `uv` and `uv1`, `COLOR_0` as `color`, `JOINTS_0` and
 * `WEIGHTS_0` as `skinIndex` and `skinWeight`, and a custom `_NAME` by that name or, as
 * GLTFLoader keeps it, lowercased. Passes are drawn `renderOrder`, `renderOrder + 1`,
 * ...: each stays in three's opaque list (a blended pass too), so an object's passes
 * are drawn in their declared order, object by object, as toon draws them.
 * @param {THREE.Mesh} mesh A mesh whose geometry has the attributes the passes read.
 * @param {ProgramMaterials} materials From {@link createProgramMaterials}.
 * @param {Object} [options]
 * @param {number} [options.renderOrder] The first pass's `renderOrder` (0).
 * @returns {THREE.Mesh[]} The mesh of each pass, in draw order (`mesh` first).
 */
export function addProgramMeshes(mesh, materials, { renderOrder = 0 } = {}) {
  const source = mesh.geometry;
  const meshes = materials.passes.map((material, i) => {
    const geometry = passGeometry(source, material.userData.pass, materials.program.passes[i].name);
    const drawn = i === 0 ? mesh : new THREE.Mesh(geometry, material);
    drawn.geometry = geometry;
    drawn.material = material;
    drawn.renderOrder = renderOrder + i;
    drawn.frustumCulled = mesh.frustumCulled;
    if (i > 0) mesh.add(drawn);
    return drawn;
  });
  return meshes;
}

/**
 * The light `scene` gives this frame, as the materials read it (see {@link Lights}).
 * @param {THREE.Object3D} scene
 * @returns {Lights}
 */
export function sceneLights(scene) {
  const lights = {
    direction: new THREE.Vector3(),
    color: new THREE.Vector3(),
    ambient: new THREE.Vector3(),
  };
  let directional = null;
  const rgb = (c) => new THREE.Vector3(c.r, c.g, c.b);
  scene.traverseVisible((o) => {
    if (o.isDirectionalLight && !directional) directional = o;
    else if (o.isAmbientLight) lights.ambient.add(rgb(o.color).multiplyScalar(o.intensity));
    else if (o.isHemisphereLight) {
      lights.ambient.add(rgb(o.color).add(rgb(o.groundColor)).multiplyScalar(o.intensity / 2));
    }
  });
  if (directional) {
    directional.updateWorldMatrix(true, false);
    directional.target.updateWorldMatrix(true, false);
    const to = new THREE.Vector3().setFromMatrixPosition(directional.target.matrixWorld);
    lights.direction.setFromMatrixPosition(directional.matrixWorld).sub(to).normalize();
    lights.color.copy(rgb(directional.color)).multiplyScalar(directional.intensity);
  }
  return lights;
}

/**
 * Loads a scene that `toon export --engine three` wrote: its camera, a DirectionalLight
 * and an AmbientLight made from the scene's light (move them and the next frame is lit
 * so), and every object drawn by the program its material's `extras.toon` names, with
 * its parameters and maps.
 * @param {string} url The `.glb`.
 * @param {Object} [size] The canvas's size in pixels, for the camera's aspect (the
 *   scene's own by default).
 * @param {number} [size.width]
 * @param {number} [size.height]
 * @returns {Promise<{scene: THREE.Scene, camera: THREE.PerspectiveCamera, light: THREE.DirectionalLight, ambient: THREE.AmbientLight, objects: ProgramMaterials[]}>}
 */
export async function loadToonScene(url, { width, height } = {}) {
  const gltf = await new GLTFLoader().loadAsync(url);
  const setup = gltf.parser.json.extras?.toon;
  if (!setup) throw new Error(`toon-three.js: \`${url}\` has no extras.toon; write it with \`toon export --engine three\``);
  const w = width ?? setup.width;
  const h = height ?? setup.height;
  const c = setup.camera;
  const camera = new THREE.PerspectiveCamera(c.fov_y_degrees, w / h, c.near, c.far);
  camera.position.fromArray(c.position);
  camera.up.fromArray(c.up);
  camera.lookAt(new THREE.Vector3().fromArray(c.target));
  camera.updateMatrixWorld(true);
  const scene = new THREE.Scene();
  const [r, g, b] = setup.background;
  scene.background = new THREE.Color().setRGB(r, g, b, THREE.LinearSRGBColorSpace);
  const linear = (v) => new THREE.Color().setRGB(v[0], v[1], v[2], THREE.LinearSRGBColorSpace);
  // The light's colour already holds its intensity; only its direction matters, so it
  // stands at unit distance from its target.
  const light = new THREE.DirectionalLight(linear(setup.light.color), 1);
  light.position.fromArray(setup.light.direction);
  light.target.position.set(0, 0, 0);
  const ambient = new THREE.AmbientLight(linear(setup.light.ambient), 1);
  scene.add(light, light.target, ambient);
  const meshes = [];
  gltf.scene.traverse((o) => {
    if (o.isMesh) meshes.push(o);
  });
  const objects = [];
  let order = 0;
  for (const mesh of meshes) {
    const extras = mesh.material.userData.toon;
    if (!extras) throw new Error(`toon-three.js: the mesh \`${mesh.name}\` of \`${url}\` has no extras.toon`);
    const maps = {};
    for (const [name, index] of Object.entries(extras.maps)) {
      maps[name] = await gltf.parser.getDependency('texture', index);
    }
    const materials = createProgramMaterials(extras.program, { parameters: extras.parameters, maps });
    const names = materials.program.passes.map((p) => p.name).join(', ');
    if (names !== extras.passes.join(', ')) {
      throw new Error(`toon-three.js: \`${mesh.name}\` is drawn by the passes ${extras.passes.join(', ')}, but this module's \`${extras.program}\` has ${names}; export the scene and the module together`);
    }
    mesh.frustumCulled = false;
    addProgramMeshes(mesh, materials, { renderOrder: order });
    order += materials.passes.length;
    objects.push(materials);
  }
  scene.add(gltf.scene);
  scene.updateMatrixWorld(true);
  return { scene, camera, light, ambient, objects };
}

const SIDES = { back: THREE.FrontSide, front: THREE.BackSide, none: THREE.DoubleSide };
const DEPTH = {
  less: THREE.LessDepth, 'less-equal': THREE.LessEqualDepth, always: THREE.AlwaysDepth,
  greater: THREE.GreaterDepth, 'greater-equal': THREE.GreaterEqualDepth, equal: THREE.EqualDepth,
  'not-equal': THREE.NotEqualDepth, never: THREE.NeverDepth,
};
const WRAP = {
  repeat: THREE.RepeatWrapping, 'clamp-to-edge': THREE.ClampToEdgeWrapping,
  'mirror-repeat': THREE.MirroredRepeatWrapping,
};
const FILTER = { linear: THREE.LinearFilter, nearest: THREE.NearestFilter };
/** Vertex semantics by the names three.js gives their attributes. */
const ATTRIBUTES = {
  POSITION: 'position', NORMAL: 'normal', TANGENT: 'tangent', TEXCOORD_0: 'uv',
  TEXCOORD_1: 'uv1', COLOR_0: 'color', JOINTS_0: 'skinIndex', WEIGHTS_0: 'skinWeight',
};
/** The WGSL types a uniform group holds: components, std140 alignment and size. */
const TYPES = {
  f32: { n: 1, align: 4, size: 4, make: () => 0 },
  'vec2<f32>': { n: 2, align: 8, size: 8, make: () => new THREE.Vector2() },
  'vec3<f32>': { n: 3, align: 16, size: 12, make: () => new THREE.Vector3() },
  'vec4<f32>': { n: 4, align: 16, size: 16, make: () => new THREE.Vector4() },
  'mat3x3<f32>': { n: 9, align: 16, size: 48, make: () => new THREE.Matrix3() },
  'mat4x4<f32>': { n: 16, align: 16, size: 64, make: () => new THREE.Matrix4() },
};

/** The attribute of `geometry` for `semantic`, or undefined. */
function attributeFor(geometry, semantic) {
  const named = ATTRIBUTES[semantic];
  if (named) return geometry.getAttribute(named);
  if (semantic?.startsWith('_')) {
    return geometry.getAttribute(semantic) ?? geometry.getAttribute(semantic.toLowerCase());
  }
  return undefined;
}

/** A geometry over `source`'s vertex data with each attribute named as `iface` names it. */
function passGeometry(source, iface, pass) {
  const geometry = new THREE.BufferGeometry();
  geometry.setIndex(source.index);
  for (const a of iface.vertex_attributes) {
    const attribute = attributeFor(source, a.semantic);
    if (!attribute) {
      const has = Object.keys(source.attributes).join(', ');
      throw new Error(`toon-three.js: pass \`${pass}\` reads \`${a.name}\` (${a.semantic ?? 'no semantic'}), which the geometry has no attribute for; it has ${has}`);
    }
    geometry.setAttribute(a.glsl_name, attribute);
  }
  // three counts an unindexed draw by `position`.
  if (!geometry.getAttribute('position') && source.getAttribute('position')) {
    geometry.setAttribute('position', source.getAttribute('position'));
  }
  geometry.drawRange = { ...source.drawRange };
  for (const group of source.groups) geometry.addGroup(group.start, group.count, group.materialIndex);
  if (!source.boundingSphere) source.computeBoundingSphere();
  geometry.boundingSphere = source.boundingSphere?.clone() ?? null;
  return geometry;
}

/** A value's components as an array (a number is one). */
const componentsOf = (value) => (Array.isArray(value) ? value : typeof value === 'number' ? [value] : null);

/**
 * Every material parameter of `program` by name: `given`'s, else the manifest's
 * default. A name no pass has, a value of the wrong size, or a parameter with neither
 * a value nor a default is an error naming it.
 */
function programParameters(program, given, label) {
  const members = new Map();
  for (const pass of program.passes) {
    for (const block of pass.interface.uniform_blocks) {
      for (const m of block.members) if (!m.semantic) members.set(m.name, m);
    }
  }
  const known = [...members.keys()].sort().join(', ');
  const live = {};
  for (const [name, value] of Object.entries(given ?? {})) {
    const member = members.get(name);
    if (!member) throw new Error(`toon-three.js: ${label} has no parameter \`${name}\`; its parameters are: ${known}`);
    // A member of a type no uniform group holds is refused with its type when its
    // pass's material is built.
    const n = TYPES[member.type]?.n;
    const c = componentsOf(value);
    if (n !== undefined && (!c || c.length !== n)) {
      throw new Error(`toon-three.js: ${label}: \`${name}\` takes ${n} component(s), but ${JSON.stringify(value)} was given`);
    }
    live[name] = value;
  }
  for (const [name, member] of members) {
    if (name in live) continue;
    if (!member.default) throw new Error(`toon-three.js: ${label}: \`${name}\` is a parameter with no default; give it a value`);
    live[name] = member.default.length === 1 ? member.default[0] : [...member.default];
  }
  return live;
}

/**
 * `x` kept in a member's declared range, as interface.json states it: clamped, or with
 * `wrap` (angles) moved by whole periods `max - min` into the range, NaN and ±Infinity
 * then giving `nan`; NaN clamped gives `nan` too. What the program's `to_bytes` does.
 */
function keep(range, x) {
  if (!range) return x;
  const clamp = (c) => Math.min(Math.max(c, range.min), range.max);
  if (range.wrap) {
    if (!Number.isFinite(x)) return range.nan;
    if (x >= range.min && x <= range.max) return x;
    const period = range.max - range.min;
    const turns = (x - range.min) / period;
    return clamp(range.min + (turns - Math.floor(turns)) * period);
  }
  return Number.isNaN(x) ? range.nan : clamp(x);
}

/** WebGPU's clip depth 0..1 from GL's -1..1, which the shaders remap back. */
const CLIP_DEPTH = new THREE.Matrix4().set(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0.5, 0.5, 0, 0, 0, 1);

/**
 * What one draw knows: the object's and the camera's matrices (projection in WebGPU's
 * clip depth), the target's size, the lights and the time. Each semantic's value is
 * what toon_core::bind::Frame::value gives for the same object, camera and light.
 */
function frameOf(renderer, scene, camera, object, seconds) {
  const size = new THREE.Vector2();
  const target = renderer.getRenderTarget();
  if (target) size.set(target.width, target.height);
  else renderer.getDrawingBufferSize(size);
  return {
    model: object.matrixWorld,
    view: camera.matrixWorldInverse,
    projection: new THREE.Matrix4().multiplyMatrices(CLIP_DEPTH, camera.projectionMatrix),
    camera: new THREE.Vector3().setFromMatrixPosition(camera.matrixWorld),
    size,
    lights: lightsOf(renderer, scene),
    seconds,
  };
}

/** {@link sceneLights}, once per rendered frame and scene. */
const lightCache = new WeakMap();
function lightsOf(renderer, scene) {
  const frame = renderer.info.render.frame;
  const cached = lightCache.get(scene);
  if (cached && cached.frame === frame && cached.renderer === renderer) return cached.lights;
  const lights = sceneLights(scene);
  lightCache.set(scene, { frame, renderer, lights });
  return lights;
}

const times = (...ms) => ms.reduce((a, m) => a.multiply(m), new THREE.Matrix4());
const inverse = (m) => m.clone().invert();
/** Each uniform semantic's value for a frame ({@link frameOf}), components in memory order. */
const SEMANTICS = {
  MODEL: (f) => f.model.elements,
  VIEW: (f) => f.view.elements,
  PROJECTION: (f) => f.projection.elements,
  MODELVIEW: (f) => times(f.view, f.model).elements,
  MODELVIEWPROJECTION: (f) => times(f.projection, f.view, f.model).elements,
  VIEWPROJECTION: (f) => times(f.projection, f.view).elements,
  MODELINVERSE: (f) => inverse(f.model).elements,
  VIEWINVERSE: (f) => inverse(f.view).elements,
  PROJECTIONINVERSE: (f) => inverse(f.projection).elements,
  MODELVIEWINVERSE: (f) => inverse(times(f.view, f.model)).elements,
  MODELVIEWPROJECTIONINVERSE: (f) => inverse(times(f.projection, f.view, f.model)).elements,
  MODELINVERSETRANSPOSE: (f) => new THREE.Matrix3().getNormalMatrix(f.model).elements,
  MODELVIEWINVERSETRANSPOSE: (f) => new THREE.Matrix3().getNormalMatrix(times(f.view, f.model)).elements,
  VIEWPORT: (f) => [0, 0, f.size.x, f.size.y],
  VIEWPORT_SIZE: (f) => [f.size.x, f.size.y],
  CAMERA_POSITION: (f) => f.camera.toArray(),
  LIGHT_DIRECTION: (f) => f.lights.direction.toArray(),
  LIGHT_COLOR: (f) => f.lights.color.toArray(),
  AMBIENT_COLOR: (f) => f.lights.ambient.toArray(),
  TIME: (f) => [f.seconds()],
};

/** Writes `components` (memory order) into a uniform, each kept in `range`. */
function store(uniform, components, range) {
  const c = Array.from(components, (x) => keep(range, x));
  if (typeof uniform.value === 'number') uniform.value = c[0];
  else uniform.value.fromArray(c);
}

/**
 * The uniform groups of one block, one per distinct GLSL block name of its stages, and
 * where each member's uniform is in them. three lays a group out by std140 from its
 * uniforms' types; a gap the manifest's offsets leave is filled with padding floats.
 */
function blockGroups(block, label) {
  const layout = [];
  let end = 0;
  for (const m of block.members) {
    const type = TYPES[m.type];
    if (!type) {
      throw new Error(`toon-three.js: ${label}: \`${block.type_name}.${m.name}\` has type ${m.type}, which three.js's uniform groups cannot hold (f32 scalars, vectors and 3x3 or 4x4 matrices only)`);
    }
    const at = Math.ceil(end / type.align) * type.align;
    if (m.offset < at || (m.offset - end) % 4 !== 0) {
      throw new Error(`toon-three.js: ${label}: \`${block.type_name}.${m.name}\` lies at byte ${m.offset}, where std140 cannot put it after the member before (${at})`);
    }
    // Padding floats up to the member where it lies past its aligned place.
    const padding = m.offset > at ? (m.offset - end) / 4 : 0;
    layout.push({ padding, type });
    end = m.offset + type.size;
  }
  const names = [...new Set(Object.values(block.glsl_name))];
  const slots = [];
  const groups = names.map((name) => {
    const group = new THREE.UniformsGroup();
    group.setName(name);
    slots.length = 0;
    for (const { padding, type } of layout) {
      for (let i = 0; i < padding; i += 1) group.add(new THREE.Uniform(0));
      slots.push(group.uniforms.length);
      group.add(new THREE.Uniform(type.make()));
    }
    return group;
  });
  return { groups, slots };
}

/** `map` as a clone sampled the way `texture` and its sampler declare. */
function boundMap(map, texture, sampler) {
  const bound = map.clone();
  bound.colorSpace = texture.color_space === 'srgb' ? THREE.SRGBColorSpace : THREE.NoColorSpace;
  const state = sampler?.state;
  if (state) {
    bound.magFilter = FILTER[state.filter];
    bound.minFilter = FILTER[state.filter];
    bound.wrapS = WRAP[state.address_u];
    bound.wrapT = WRAP[state.address_v];
  }
  bound.generateMipmaps = false;
  bound.flipY = false;
  bound.needsUpdate = true;
  return bound;
}

/** One pass's material (see {@link createProgramMaterials}). */
function passMaterial(pass, parameters, maps, seconds, label) {
  const iface = pass.interface;
  const uniforms = {};
  for (const texture of iface.textures) {
    const map = maps[texture.name];
    if (!map) {
      throw new Error(`toon-three.js: ${label} samples the map \`${texture.name}\`; give it in \`maps\` (given: ${Object.keys(maps).join(', ') || 'none'})`);
    }
    const sampler = iface.samplers.find((s) => s.name === texture.sampler);
    const bound = boundMap(map, texture, sampler);
    for (const name of new Set(Object.values(texture.glsl_name))) uniforms[name] = { value: bound };
  }
  const blocks = iface.uniform_blocks.map((block) => ({ block, ...blockGroups(block, label) }));
  const state = iface.pipeline ?? { cull: 'back', depth_compare: 'less', depth_write: true, color_encoding: 'display' };
  if (state.color_encoding && state.color_encoding !== 'display') {
    throw new Error(`toon-three.js: ${label} writes ${state.color_encoding} colour for a target that encodes it; this binder draws into three's canvas as it is (display), so emit the pass with display encoding`);
  }
  const material = new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3,
    vertexShader: pass.vertex,
    fragmentShader: pass.fragment,
    uniforms,
    side: SIDES[state.cull] ?? THREE.FrontSide,
    depthTest: state.depth_compare != null,
    depthWrite: state.depth_write,
    depthFunc: DEPTH[state.depth_compare] ?? THREE.LessDepth,
  });
  material.name = pass.name;
  material.userData.pass = iface;
  if (state.blend === 'alpha') {
    // interface.json's `alpha` blend: colour by the source alpha, alpha kept opaque.
    // Custom blending applies without `transparent`, which would move the pass out of
    // the opaque list and its place among the object's passes.
    material.blending = THREE.CustomBlending;
    material.blendEquation = THREE.AddEquation;
    material.blendSrc = THREE.SrcAlphaFactor;
    material.blendDst = THREE.OneMinusSrcAlphaFactor;
    material.blendSrcAlpha = THREE.OneFactor;
    material.blendDstAlpha = THREE.OneMinusSrcAlphaFactor;
  } else if (state.blend === undefined || state.blend === 'replace') {
    material.blending = THREE.NoBlending;
  } else {
    throw new Error(`toon-three.js: ${label} blends \`${state.blend}\`, which this binder does not know`);
  }
  material.uniformsGroups = blocks.flatMap((b) => b.groups);
  material.onBeforeRender = function (renderer, scene, camera, geometry, object) {
    const frame = frameOf(renderer, scene, camera, object, seconds);
    for (const { block, groups, slots } of blocks) {
      block.members.forEach((member, i) => {
        const value = member.semantic
          ? SEMANTICS[member.semantic]?.(frame) ?? new Array(TYPES[member.type].n).fill(0)
          : componentsOf(parameters[member.name]);
        if (!value || value.length !== TYPES[member.type].n) {
          throw new Error(`toon-three.js: ${label}: the parameter \`${member.name}\` is ${JSON.stringify(parameters[member.name])}, not ${TYPES[member.type].n} number(s)`);
        }
        for (const group of groups) store(group.uniforms[slots[i]], value, member.range);
      });
    }
  };
  return material;
}
