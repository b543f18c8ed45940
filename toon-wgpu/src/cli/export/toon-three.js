// The toon shaders in three.js: the module `toon export --engine three` writes, with
// the program's GLSL ES (WebGL 2, no Y flip) and its interface.json embedded above as
// PROGRAM. Its API: configureRenderer, loadToonScene, createToonMaterials.

/** Sets what the shaders need: they write display-encoded colour, so no tone mapping
 * and no output conversion; front faces are counter-clockwise, three's default. */
export function configureRenderer(renderer) {
  renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
  renderer.toneMapping = THREE.NoToneMapping;
  renderer.sortObjects = true;
  return renderer;
}

/** Loads a scene that `toon export --engine three` wrote: resolves to
 * `{ scene, camera }`, both passes of every object ready for `renderer.render`. */
export async function loadToonScene(url, { width, height } = {}) {
  const gltf = await new GLTFLoader().loadAsync(url);
  const toon = gltf.parser.json.extras.toon;
  const w = width ?? toon.width;
  const h = height ?? toon.height;
  const c = toon.camera;
  const camera = new THREE.PerspectiveCamera(c.fov_y_degrees, w / h, c.near, c.far);
  camera.position.fromArray(c.position);
  camera.up.fromArray(c.up);
  camera.lookAt(new THREE.Vector3().fromArray(c.target));
  camera.updateMatrixWorld(true);
  const scene = new THREE.Scene();
  const [r, g, b] = toon.background;
  scene.background = new THREE.Color().setRGB(r, g, b, THREE.LinearSRGBColorSpace);
  const light = new THREE.Vector3().fromArray(toon.light_direction);
  const meshes = [];
  gltf.scene.traverse((o) => {
    if (o.isMesh) meshes.push(o);
  });
  let order = 0;
  for (const mesh of meshes) {
    const params = mesh.material.userData.toon;
    // GLTFLoader keeps glTF's `_SMOOTH_NORMAL` as `_smooth_normal`.
    const smooth = mesh.geometry.getAttribute('_smooth_normal');
    if (smooth) mesh.geometry.setAttribute('smooth_normal', smooth);
    const maps = {};
    for (const [name, index] of Object.entries(params.maps)) {
      maps[name] = await gltf.parser.getDependency('texture', index);
    }
    const { outline, toon: shaded } = createToonMaterials(params, maps, { light });
    mesh.material = shaded;
    mesh.renderOrder = order * 2 + 1;
    mesh.frustumCulled = false;
    if (outline) {
      const hull = new THREE.Mesh(mesh.geometry, outline);
      hull.renderOrder = order * 2;
      hull.frustumCulled = false;
      mesh.add(hull);
    }
    order += 1;
  }
  scene.add(gltf.scene);
  scene.updateMatrixWorld(true);
  return { scene, camera };
}

/** The outline and toon materials for one mesh: `params` as a toon material's glTF
 * extras hold them (`{ parameters, maps, effects, passes }`), `maps` the textures by
 * name (`diffuse_map`, `light_ramp`, `emission_map`, `outline_thickness_map`).
 * The mesh needs the attributes `position`, `normal` (per face), `uv` and
 * `smooth_normal` (welded, angle-weighted normals; `_smooth_normal` from a toon glTF
 * is used as that). `outline` is null for a material without the outline. */
export function createToonMaterials(params, maps, { light } = {}) {
  const lightDirection = light ?? new THREE.Vector3(0, 1, 0);
  const make = (passName) =>
    passName ? passMaterial(PROGRAM.passes[passName], params.parameters, maps, lightDirection) : null;
  return { outline: make(params.passes.outline), toon: make(params.passes.toon) };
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

/** A value of WGSL type `type` from a number or an array. */
function uniformValue(type, value) {
  const v = Array.isArray(value) ? value : [value];
  if (type.startsWith('mat4x4')) return new THREE.Matrix4().fromArray(v.length === 16 ? v : new Array(16).fill(0));
  if (type.startsWith('mat3x3')) return new THREE.Matrix3().fromArray(v.length === 9 ? v : new Array(9).fill(0));
  if (type.startsWith('vec4')) return new THREE.Vector4().fromArray(v);
  if (type.startsWith('vec3')) return new THREE.Vector3().fromArray(v);
  if (type.startsWith('vec2')) return new THREE.Vector2().fromArray(v);
  return v[0] ?? 0;
}

/**
 * `x` kept in a member's declared range, as interface.json states it: clamped, or with
 * `wrap` (angles) moved by whole periods `max - min` into the range, NaN and ±Infinity
 * then giving `nan`.
 */
function keep(range, x) {
  if (!range) return x;
  const clamp = (c) => Math.min(Math.max(c, range.min), range.max);
  const wrap = (c) => {
    if (!Number.isFinite(c)) return range.nan;
    if (c >= range.min && c <= range.max) return c;
    const period = range.max - range.min;
    const turns = (c - range.min) / period;
    return clamp(range.min + (turns - Math.floor(turns)) * period);
  };
  const one = (c) => (range.wrap ? wrap(c) : Number.isNaN(c) ? range.nan : clamp(c));
  if (typeof x === 'number') return one(x);
  if (x.elements) { x.elements.forEach((c, i) => { x.elements[i] = one(c); }); return x; }
  x.fromArray(x.toArray().map(one));
  return x;
}

function passMaterial(pass, parameters, maps, lightDirection) {
  const iface = pass.interface;
  const uniforms = {};
  for (const texture of iface.textures) {
    const map = maps[texture.name];
    if (!map) throw new Error(`toon: no texture for \`${texture.name}\``);
    const sampler = iface.samplers.find((s) => s.name === texture.sampler);
    map.colorSpace = texture.color_space === 'srgb' ? THREE.SRGBColorSpace : THREE.NoColorSpace;
    if (sampler) {
      map.magFilter = FILTER[sampler.state.filter];
      map.minFilter = FILTER[sampler.state.filter];
      map.wrapS = WRAP[sampler.state.address_u];
      map.wrapT = WRAP[sampler.state.address_v];
    }
    map.generateMipmaps = false;
    map.flipY = false;
    map.needsUpdate = true;
    uniforms[texture.name] = { value: map };
  }
  const groups = [];
  let sceneBlock = null;
  for (const block of iface.uniform_blocks) {
    const group = new THREE.UniformsGroup();
    group.setName(block.glsl_name.vertex ?? block.glsl_name.fragment);
    for (const member of block.members) {
      const initial = block.type_name === 'Material' ? parameters[member.name] : 0;
      group.add(new THREE.Uniform(keep(member.range, uniformValue(member.type, initial ?? 0))));
    }
    if (block.type_name === 'SceneUniforms') sceneBlock = { group, block };
    groups.push(group);
  }
  const state = iface.pipeline ?? { cull: 'back', depth_compare: 'less', depth_write: true };
  const material = new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3,
    vertexShader: pass.vertex,
    fragmentShader: pass.fragment,
    uniforms,
    side: SIDES[state.cull] ?? THREE.FrontSide,
    depthTest: true,
    depthWrite: state.depth_write,
    depthFunc: DEPTH[state.depth_compare] ?? THREE.LessDepth,
  });
  if (state.blend === 'alpha') {
    // interface.json's `alpha` blend: colour by the source alpha, alpha kept opaque.
    // Custom blending applies without `transparent`, which would move the pass out of
    // the opaque list and its order (outline, then the toon pass, object by object).
    material.blending = THREE.CustomBlending;
    material.blendEquation = THREE.AddEquation;
    material.blendSrc = THREE.SrcAlphaFactor;
    material.blendDst = THREE.OneMinusSrcAlphaFactor;
    material.blendSrcAlpha = THREE.OneFactor;
    material.blendDstAlpha = THREE.OneMinusSrcAlphaFactor;
  }
  material.uniformsGroups = groups;
  if (sceneBlock) {
    // The per-object block: the mesh's placement and the camera, each frame.
    const { group, block } = sceneBlock;
    const clipDepth = new THREE.Matrix4().set(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0.5, 0.5, 0, 0, 0, 1);
    material.onBeforeRender = function (renderer, scene, camera, geometry, object) {
      block.members.forEach((member, i) => {
        const u = group.uniforms[i];
        switch (member.name) {
          case 'model': u.value.copy(object.matrixWorld); break;
          // WebGPU's clip depth 0..1, which the shaders remap to GL's.
          case 'view_proj': u.value.multiplyMatrices(clipDepth, camera.projectionMatrix).multiply(camera.matrixWorldInverse); break;
          case 'normal_matrix': u.value.getNormalMatrix(object.matrixWorld); break;
          case 'camera_position': u.value.setFromMatrixPosition(camera.matrixWorld); break;
          case 'light_direction': u.value.copy(lightDirection).normalize(); break;
          // The size of what is drawn into, in pixels: a render target's, or the canvas's.
          case 'viewport': {
            const target = renderer.getRenderTarget();
            if (target) u.value.set(target.width, target.height);
            else renderer.getDrawingBufferSize(u.value);
            break;
          }
          default: break;
        }
        keep(member.range, u.value);
      });
    };
  }
  return material;
}
