//! The toon program on the CPU: per object, the outline pass then the toon pass, with
//! the GPU pipelines' state, through the rasterizer.
//!
//! The vertex stages are the untouched scalar functions (`toon_vs`, `outline_vs`), run
//! once per vertex. The toon pass's fragment stage is a quad twin (`toon_fs::quad`);
//! `outline_fs` reads uniforms only, so its scalar form runs once per draw and the
//! rasterizer writes its colour (`sim::UniformStage`). The toon pass's stage is a
//! parameter so that other programs with the same inputs and bindings (the technique's
//! intermediate stages) can be rendered the same way.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

use super::cpu_features;
use super::raster::{
    execute, render_into, BandRaster, Cull, DepthTest, Draw, FragmentStage, QuadInput, RasterState,
    UniformStage,
};
use super::target::Target;
use super::{ClipVertex, SimError, SimOptions, MAX_SIZE};
use crate::dsl::lanes::{Vec2x4, Vec2x8, Vec3x4, Vec3x8, Vec4x4, Vec4x8};
use crate::dsl::texture::Sampler;
use crate::ir::UniformBlock;
use crate::program::effects::Effects;
use crate::program::interface::{bindings, Material, SceneUniforms, ToonVertex};
use crate::program::numerics::Numerics;
use crate::program::outline::{
    outline_fade_fs, outline_fade_vs, outline_fs, outline_vs, OutlineVaryingsLanes,
};
use crate::program::toon::{toon_fs, toon_vs, ToonVaryings, ToonVaryingsLanes};
use crate::scene::{Maps, Object, Scene};

/// The bindings the toon pass's fragment stage reads: the object's uniform blocks and
/// maps, with the two samplers of `program::interface::bindings`.
#[derive(Clone, Copy, Debug)]
pub struct ToonContext<'a> {
    /// The effects of the object's material: the variant its fragment stage runs.
    pub effects: Effects,
    /// The numeric choices the fragment stage is built with (`SimOptions::numerics`);
    /// the ramp sampler's state follows its ramp filter.
    pub numerics: Numerics,
    /// The per-object scene block.
    pub uniforms: SceneUniforms,
    /// The material block.
    pub material: Material,
    /// The material's textures.
    pub maps: &'a Maps,
    /// Binding 6: bilinear, repeat.
    pub linear_sampler: Sampler,
    /// Binding 7: nearest, clamp to edge (or linear, for the linear ramp filter).
    pub ramp_sampler: Sampler,
}

/// A fragment stage for the toon pass: the bindings and one quad's varyings in, the
/// quad's colours (display-encoded) out. [`toon_fragment`] is the technique's own.
/// `'f` is how long what the stage borrows lives.
pub type ToonFragment<'f> = dyn Fn(&ToonContext<'_>, ToonVaryingsLanes) -> Vec4x4 + Sync + 'f;

/// The toon pass's fragment stage: `toon_fs` on a quad.
pub fn toon_fragment(cx: &ToonContext<'_>, v: ToonVaryingsLanes) -> Vec4x4 {
    #[cfg(target_arch = "x86_64")]
    if cpu_features::wide() {
        // SAFETY: the CPU has AVX2 and FMA, checked just above.
        return unsafe { toon_fragment_wide(cx, v) };
    }
    toon_fragment_body(cx, v)
}

/// [`toon_fragment`] compiled with AVX2 and FMA (see `sim::cpu_features`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn toon_fragment_wide(cx: &ToonContext<'_>, v: ToonVaryingsLanes) -> Vec4x4 {
    toon_fragment_body(cx, v)
}

/// [`toon_fragment`] on each of `quads`, into the same place of `out`, in one call: the
/// loop is inside the compiled function, so what is the same for every quad of a draw
/// (the bindings' loads, the shading's uniform parts) is done once per batch.
fn toon_fragment_batch(
    cx: &ToonContext<'_>,
    quads: &[QuadInput<TOON_VARYINGS>],
    out: &mut [Vec4x4],
) {
    #[cfg(target_arch = "x86_64")]
    if cpu_features::wide() {
        // SAFETY: the CPU has AVX2 and FMA, checked just above.
        return unsafe { toon_fragment_batch_wide(cx, quads, out) };
    }
    toon_fragment_batch_body(cx, quads, out);
}

/// [`toon_fragment_batch`] compiled with AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn toon_fragment_batch_wide(
    cx: &ToonContext<'_>,
    quads: &[QuadInput<TOON_VARYINGS>],
    out: &mut [Vec4x4],
) {
    toon_fragment_batch_body(cx, quads, out);
}

///
/// The quads are shaded two at a time, through `toon_fs::pair`: eight lanes fill the
/// 256-bit registers of AVX2, where one quad fills half. Each lane gets the bits the
/// quad twin gives it (every lane operation is lane by lane, and derivatives stay
/// within each quad), so pairing changes no pixel. An odd last quad goes through the
/// quad twin.
#[inline(always)]
fn toon_fragment_batch_body(
    cx: &ToonContext<'_>,
    quads: &[QuadInput<TOON_VARYINGS>],
    out: &mut [Vec4x4],
) {
    let mut pairs = quads.chunks_exact(2);
    let mut colors = out.chunks_exact_mut(2);
    for (pair, color) in (&mut pairs).zip(&mut colors) {
        let (a, b) = toon_fragment_pair_body(cx, pair_lanes(&pair[0], &pair[1])).quads();
        color[0] = a;
        color[1] = b;
    }
    if let ([quad], [color]) = (pairs.remainder(), colors.into_remainder()) {
        *color = toon_fragment_body(cx, lanes(quad));
    }
}

/// A call of `toon_fs`'s lane twin `$twin` (`quad` or `pair`) with the bindings of `$cx`.
macro_rules! toon_fs_twin {
    ($twin:ident, $cx:expr, $v:expr) => {{
        let cx: &ToonContext<'_> = $cx;
        toon_fs::$twin(
            cx.effects,
            cx.numerics,
            $v,
            cx.uniforms,
            cx.material,
            &cx.maps.diffuse,
            &cx.maps.ramp,
            &cx.maps.emission,
            &cx.linear_sampler,
            &cx.ramp_sampler,
        )
    }};
}

/// `toon_fs`'s pair twin on two quads' varyings (see [`toon_fragment_batch_body`]).
#[inline(always)]
fn toon_fragment_pair_body(cx: &ToonContext<'_>, v: ToonVaryingsLanes<8>) -> Vec4x8 {
    toon_fs_twin!(pair, cx, v)
}

#[inline(always)]
fn toon_fragment_body(cx: &ToonContext<'_>, v: ToonVaryingsLanes) -> Vec4x4 {
    toon_fs_twin!(quad, cx, v)
}

/// Varyings of the toon pass, flattened: world position (3), normal (3), uv (2),
/// screen (4).
const TOON_VARYINGS: usize = 12;

fn flatten(v: &ToonVaryings) -> ClipVertex<TOON_VARYINGS> {
    let (p, n, uv, s) = (v.world_position, v.normal, v.uv, v.screen);
    ClipVertex {
        position: v.clip,
        varyings: [p.x, p.y, p.z, n.x, n.y, n.z, uv.x, uv.y, s.x, s.y, s.z, s.w],
    }
}

/// The varyings of two quads as eight lanes: `a`'s in lanes 0 to 3, `b`'s in 4 to 7.
fn pair_lanes(a: &QuadInput<TOON_VARYINGS>, b: &QuadInput<TOON_VARYINGS>) -> ToonVaryingsLanes<8> {
    let (a, b) = (lanes(a), lanes(b));
    ToonVaryingsLanes {
        clip: Vec4x8::from_quads(a.clip, b.clip),
        world_position: Vec3x8::from_quads(a.world_position, b.world_position),
        normal: Vec3x8::from_quads(a.normal, b.normal),
        uv: Vec2x8::from_quads(a.uv, b.uv),
        screen: Vec4x8::from_quads(a.screen, b.screen),
    }
}

fn lanes(q: &QuadInput<TOON_VARYINGS>) -> ToonVaryingsLanes {
    let v = &q.varyings;
    ToonVaryingsLanes {
        clip: q.position,
        world_position: Vec3x4::new(v[0], v[1], v[2]),
        normal: Vec3x4::new(v[3], v[4], v[5]),
        uv: Vec2x4::new(v[6], v[7]),
        screen: Vec4x4::new(v[8], v[9], v[10], v[11]),
    }
}

/// Renders `scene` with the technique's own fragment stages.
pub fn render(scene: &Scene, options: &SimOptions) -> Result<image::RgbaImage, SimError> {
    let mut renderer = Renderer::new();
    renderer.render(scene, options)?;
    Ok(renderer.into_target().into_image())
}

/// Renders `scene` with `fragment` as the toon pass's fragment stage (the outline pass,
/// if enabled, is the technique's).
pub fn render_with(
    scene: &Scene,
    options: &SimOptions,
    fragment: &ToonFragment<'_>,
) -> Result<image::RgbaImage, SimError> {
    let mut renderer = Renderer::new();
    renderer.render_with(scene, options, fragment)?;
    Ok(renderer.into_target().into_image())
}

/// [`render_with`] that returns every pixel's colour as the fragment stage wrote it,
/// before the 8-bit encoding (unclamped, row-major from the top row; the background is
/// the scene's, unencoded): for measurements finer than the target's rounding.
pub fn render_linear_with(
    scene: &Scene,
    options: &SimOptions,
    fragment: &ToonFragment<'_>,
) -> Result<Vec<glam::Vec4>, SimError> {
    let mut target = Target::with_linear(scene.width, scene.height, scene.background);
    draw_scene(scene, options, fragment, |draws, threads| {
        execute(&mut target, draws, threads);
    })?;
    Ok(target.linear().expect("made with a linear buffer").to_vec())
}

/// Renders frame after frame into buffers it keeps: what [`render`] and [`render_with`]
/// do, for a caller that draws many frames (an animation, a benchmark) and can read
/// each one before drawing the next.
///
/// A frame of `render` gets new colour and depth buffers (8 bytes a pixel, 16 MB at
/// 1920x1080), whose pages the kernel maps and zeroes on first touch and unmaps when the
/// image is dropped; that costs about as much as a tenth of the frame. A `Renderer`
/// draws each frame into the previous one's buffers (cleared band by band as always),
/// so from the second frame of a size on no memory is allocated for the target, and
/// the bytes are the same as `render`'s.
#[derive(Debug)]
pub struct Renderer {
    target: Target,
    /// The programs of scenes with `[object.program]` objects, built and compiled once.
    programs: super::program::SceneRenderer,
}

impl Default for Renderer {
    fn default() -> Self {
        Self::new()
    }
}

impl Renderer {
    /// A renderer that holds no memory yet (the first frame allocates its buffers).
    pub fn new() -> Self {
        Self {
            target: Target::empty(),
            programs: super::program::SceneRenderer::default(),
        }
    }

    /// Renders `scene` with the technique's own fragment stages, as [`render`] does; the
    /// frame stays in the renderer until the next call.
    pub fn render(&mut self, scene: &Scene, options: &SimOptions) -> Result<&Target, SimError> {
        if scene.objects.iter().any(|o| o.program.is_some()) {
            // Objects of other programs: every object through the generic path.
            self.target = (self.programs.render(scene, options))
                .map_err(|e| SimError::Program(e.to_string()))?;
            return Ok(&self.target);
        }
        // The technique's own stage, which shades the rasterizer's batches in one call.
        self.render_generic(scene, options, &TechniqueFragment)
    }

    /// Renders `scene` with `fragment` as the toon pass's fragment stage, as
    /// [`render_with`] does.
    pub fn render_with(
        &mut self,
        scene: &Scene,
        options: &SimOptions,
        fragment: &ToonFragment<'_>,
    ) -> Result<&Target, SimError> {
        if let Some(object) = scene.objects.iter().find(|o| o.program.is_some()) {
            return Err(SimError::Program(format!(
                "object `{}` is drawn by a program of its own, which a replacement of toon's \
                 fragment stage does not apply to; render the scene with `sim::render`",
                object.name
            )));
        }
        self.render_generic(scene, options, fragment)
    }

    /// The last frame rendered (an empty target before the first).
    pub fn target(&self) -> &Target {
        &self.target
    }

    /// The last frame rendered, taken out of the renderer.
    pub fn into_target(self) -> Target {
        self.target
    }

    /// [`Self::render_with`] for any fragment stage type.
    fn render_generic<F>(
        &mut self,
        scene: &Scene,
        options: &SimOptions,
        fragment: &F,
    ) -> Result<&Target, SimError>
    where
        F: ToonShader + ?Sized,
    {
        let target = &mut self.target;
        draw_scene(scene, options, fragment, |draws, threads| {
            let (width, height) = (scene.width, scene.height);
            render_into(target, width, height, scene.background, draws, threads);
        })?;
        Ok(&self.target)
    }
}

/// Checks `scene`, builds its draws and hands them, with the thread count, to `run`.
fn draw_scene<F>(
    scene: &Scene,
    options: &SimOptions,
    fragment: &F,
    run: impl FnOnce(&[&dyn BandRaster], usize),
) -> Result<(), SimError>
where
    F: ToonShader + ?Sized,
{
    let (width, height) = (scene.width, scene.height);
    if width == 0 || height == 0 {
        return Err(SimError::EmptyTarget { width, height });
    }
    if width > MAX_SIZE || height > MAX_SIZE {
        return Err(SimError::TooLarge { width, height });
    }
    for object in &scene.objects {
        check_indices(object)?;
    }

    let threads = options.threads.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    // Vertex stages, clipping and triangle setup per pass of each object, spread over
    // the threads (an object's two passes cost about the same, so the largest object no
    // longer keeps one thread busy while the others wait); the draws keep the scene's
    // order.
    let passes: Vec<(&Object, Pass)> = scene
        .objects
        .iter()
        .flat_map(|object| {
            // No outline pass at all for a material without an outline.
            let outline = options.outline && object.effects.contains(Effects::OUTLINE);
            outline
                .then_some((object, Pass::Outline))
                .into_iter()
                .chain([(object, Pass::Toon)])
        })
        .collect();
    let draws = map_in_parallel(&passes, threads, |&(object, pass)| {
        pass_draw(scene, object, pass, options, fragment)
    });
    let refs: Vec<&dyn BandRaster> = draws
        .iter()
        .map(|d| d.as_ref() as &dyn BandRaster)
        .collect();
    run(&refs, threads);
    Ok(())
}

/// A draw that can be built on one thread and rasterized on others.
type BoxedDraw<'a> = Box<dyn BandRaster + Send + 'a>;

/// The two passes of an object.
#[derive(Clone, Copy)]
enum Pass {
    Outline,
    Toon,
}

/// One pass of an object: its outline pass, or its toon pass with `fragment`.
fn pass_draw<'a, F>(
    scene: &Scene,
    object: &'a Object,
    pass: Pass,
    options: &SimOptions,
    fragment: &'a F,
) -> BoxedDraw<'a>
where
    F: ToonShader + ?Sized,
{
    let (width, height) = (scene.width, scene.height);
    // The blocks as `to_bytes` uploads them to a GPU: each member in its declared range.
    let uniforms = scene.uniforms(object).kept_in_range();
    let material = object.material.kept_in_range();
    let mesh = &object.mesh;
    if let Pass::Outline = pass {
        return outline_draw(width, height, object, &uniforms, material);
    }
    let vertices: Vec<_> = mesh
        .vertices
        .iter()
        .map(|&v| flatten(&toon_vs(v, uniforms)))
        .collect();
    let cx = ToonContext {
        effects: object.effects,
        numerics: options.numerics,
        uniforms,
        material,
        maps: &object.maps,
        linear_sampler: bindings::LINEAR_SAMPLER_STATE,
        ramp_sampler: options.numerics.ramp_sampler_state(),
    };
    let state = RasterState {
        depth_test: DepthTest::Less,
        cull: Cull::Back,
        depth_write: true,
        blend: false,
    };
    let stage = ToonPassStage { cx, fragment };
    Box::new(Draw::new(
        width,
        height,
        &vertices,
        &mesh.indices,
        state,
        stage,
    ))
}

/// What can be the toon pass's fragment stage: any [`ToonFragment`] (a closure), shaded
/// quad by quad, or [`TechniqueFragment`].
trait ToonShader: Sync {
    /// See [`FragmentStage::BATCHED`].
    const BATCHED: bool = false;

    /// The colours of one quad.
    fn shade(&self, cx: &ToonContext<'_>, v: ToonVaryingsLanes) -> Vec4x4;

    /// The colours of each of `quads` (see [`FragmentStage::shade_batch`]).
    #[inline(always)]
    fn shade_batch(
        &self,
        cx: &ToonContext<'_>,
        quads: &[QuadInput<TOON_VARYINGS>],
        out: &mut [Vec4x4],
    ) {
        for (quad, color) in quads.iter().zip(out) {
            *color = self.shade(cx, lanes(quad));
        }
    }
}

impl<F> ToonShader for F
where
    F: Fn(&ToonContext<'_>, ToonVaryingsLanes) -> Vec4x4 + Sync + ?Sized,
{
    #[inline(always)]
    fn shade(&self, cx: &ToonContext<'_>, v: ToonVaryingsLanes) -> Vec4x4 {
        self(cx, v)
    }
}

/// The technique's own toon pass stage: [`toon_fragment`], with batches shaded in one
/// call ([`toon_fragment_batch`]). The same bytes as `toon_fragment` quad by quad.
struct TechniqueFragment;

impl ToonShader for TechniqueFragment {
    const BATCHED: bool = true;

    fn shade(&self, cx: &ToonContext<'_>, v: ToonVaryingsLanes) -> Vec4x4 {
        toon_fragment(cx, v)
    }

    fn shade_batch(
        &self,
        cx: &ToonContext<'_>,
        quads: &[QuadInput<TOON_VARYINGS>],
        out: &mut [Vec4x4],
    ) {
        toon_fragment_batch(cx, quads, out);
    }
}

/// A toon pass draw's fragment stage: its object's bindings and the shader.
struct ToonPassStage<'a, F: ?Sized> {
    cx: ToonContext<'a>,
    fragment: &'a F,
}

impl<F: ToonShader + ?Sized> FragmentStage<TOON_VARYINGS> for ToonPassStage<'_, F> {
    const BATCHED: bool = F::BATCHED;

    #[inline(always)]
    fn shade(&self, quad: &QuadInput<TOON_VARYINGS>) -> Vec4x4 {
        self.fragment.shade(&self.cx, lanes(quad))
    }

    #[inline(always)]
    fn shade_batch(&self, quads: &[QuadInput<TOON_VARYINGS>], out: &mut [Vec4x4]) {
        self.fragment.shade_batch(&self.cx, quads, out);
    }
}

/// `f` of every item, in order, computed on up to `threads` threads that take items as
/// they finish (objects differ widely in size).
fn map_in_parallel<'a, T: Sync, R: Send>(
    items: &'a [T],
    threads: usize,
    f: impl Fn(&'a T) -> R + Sync,
) -> Vec<R> {
    let threads = threads.clamp(1, items.len().max(1));
    if threads == 1 {
        return items.iter().map(f).collect();
    }
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<R>>> = Mutex::new(items.iter().map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(item) = items.get(i) else { break };
                let r = f(item);
                results.lock().unwrap_or_else(PoisonError::into_inner)[i] = Some(r);
            });
        }
    });
    results
        .into_inner()
        .unwrap_or_else(PoisonError::into_inner)
        .into_iter()
        .map(|r| r.expect("every item was mapped"))
        .collect()
}

/// The outline pass of one object: the hull pushed out by `outline_vs`, front faces
/// culled, depth tested but not written, one colour; with the thin outline's fade
/// (`Effects::THIN_FADE`), `outline_fade_vs` and `outline_fade_fs`, blended.
fn outline_draw<'a>(
    width: u32,
    height: u32,
    object: &'a Object,
    uniforms: &SceneUniforms,
    material: Material,
) -> BoxedDraw<'a> {
    let linear = bindings::LINEAR_SAMPLER_STATE;
    let thickness = &object.maps.thickness;
    let indices = &object.mesh.indices;
    let fade = object.effects.contains(Effects::THIN_FADE);
    let state = RasterState {
        depth_test: DepthTest::Less,
        cull: Cull::Front,
        depth_write: false,
        blend: fade,
    };
    if fade {
        let vertices: Vec<ClipVertex<1>> = (object.mesh.vertices.iter())
            .map(|&v: &ToonVertex| {
                let out =
                    outline_fade_vs(object.effects, v, *uniforms, material, thickness, &linear);
                ClipVertex {
                    position: out.clip,
                    varyings: [out.coverage],
                }
            })
            .collect();
        let stage = move |quad: &QuadInput<1>| {
            let v = OutlineVaryingsLanes {
                clip: quad.position,
                coverage: quad.varyings[0],
            };
            outline_fade_fs::quad(v, material)
        };
        return Box::new(Draw::new(width, height, &vertices, indices, state, stage));
    }
    let vertices: Vec<ClipVertex<0>> = (object.mesh.vertices.iter())
        .map(|&v: &ToonVertex| ClipVertex {
            position: outline_vs(object.effects, v, *uniforms, material, thickness, &linear),
            varyings: [],
        })
        .collect();
    // `outline_fs` reads the material block only: its scalar form, run once, gives
    // every lane's colour.
    let stage = UniformStage(outline_fs(material));
    Box::new(Draw::new(width, height, &vertices, indices, state, stage))
}

fn check_indices(object: &Object) -> Result<(), SimError> {
    let count = object.mesh.vertices.len();
    match object.mesh.indices.iter().find(|&&i| i as usize >= count) {
        Some(&index) => Err(SimError::IndexOutOfRange {
            object: object.name.clone(),
            index,
            vertices: count,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsl::lanes::F32x4;
    use crate::dsl::texture::{ColorSpace, Texture2d};
    use crate::dsl::{Mat3, Mat4, Vec2, Vec3, Vec4};
    use crate::mesh::Mesh;
    use crate::scene::Camera;
    use crate::sim::batch;
    use crate::sim::target::encode_unorm8;

    fn texture(rgba: [u8; 4], color_space: ColorSpace) -> Texture2d {
        Texture2d::from_fn(1, 1, color_space, |_, _| rgba).unwrap()
    }

    /// A cube with per-face normals and averaged normals as the smooth normal, its
    /// faces counter-clockwise seen from outside.
    fn cube() -> Mesh {
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        let axes = [Vec3::X, Vec3::Y, Vec3::Z];
        for (k, &n) in axes.iter().enumerate() {
            for sign in [1.0f32, -1.0] {
                let n = n * sign;
                let u = axes[(k + 1) % 3] * sign;
                let v = axes[(k + 2) % 3];
                let base = vertices.len() as u32;
                for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                    let position = n + u * a + v * b;
                    vertices.push(ToonVertex {
                        position,
                        normal: n,
                        uv: Vec2::new((a + 1.0) / 2.0, (b + 1.0) / 2.0),
                        smooth_normal: position.normalize(),
                    });
                }
                indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
            }
        }
        Mesh {
            name: "cube".into(),
            vertices,
            indices,
        }
    }

    fn scene(width: u32, height: u32) -> Scene {
        let maps = Maps {
            diffuse: texture([200, 120, 60, 255], ColorSpace::Srgb),
            ramp: texture([180, 180, 180, 255], ColorSpace::Linear),
            emission: texture([0, 0, 0, 255], ColorSpace::Srgb),
            thickness: texture([255, 255, 255, 255], ColorSpace::Linear),
        };
        let material = Material {
            outline_color: Vec4::new(1.0, 0.0, 1.0, 1.0),
            ..Material::default()
        };
        Scene {
            width,
            height,
            background: Vec4::new(0.0, 0.25, 0.5, 1.0),
            camera: Camera {
                position: Vec3::new(2.5, 2.0, 4.0),
                target: Vec3::ZERO,
                up: Vec3::Y,
                fov_y_degrees: 45.0,
                near: 0.1,
                far: 50.0,
                jitter: glam::Vec2::ZERO,
            },
            light_direction: Vec3::new(0.3, 1.0, 0.5),
            light_color: Vec3::ONE,
            ambient_color: Vec3::ZERO,
            objects: vec![Object {
                name: "cube".into(),
                mesh: cube(),
                transform: Mat4::from_rotation_y(0.3),
                material,
                maps,
                effects: crate::program::effects::Effects::ALL,
                program: None,
            }],
        }
    }

    fn options(outline: bool, threads: usize) -> SimOptions {
        SimOptions {
            outline,
            threads: Some(threads),
            ..SimOptions::default()
        }
    }

    const BACKGROUND: [u8; 4] = [0, 64, 128, 255];
    const OUTLINE: [u8; 4] = [255, 0, 255, 255];

    #[test]
    fn the_object_covers_the_centre_and_the_background_the_corners() {
        let img = render(&scene(64, 48), &options(true, 1)).unwrap();
        assert_eq!(img.get_pixel(0, 0).0, BACKGROUND);
        assert_eq!(img.get_pixel(63, 47).0, BACKGROUND);
        let centre = img.get_pixel(32, 24).0;
        assert_ne!(centre, BACKGROUND);
        assert_ne!(centre, OUTLINE);
        assert_eq!(centre[3], 255);
    }

    #[test]
    fn the_outline_pass_draws_a_rim_only_when_enabled() {
        let s = scene(96, 72);
        let with = render(&s, &options(true, 1)).unwrap();
        let without = render(&s, &options(false, 1)).unwrap();
        let rim = |img: &image::RgbaImage| img.pixels().filter(|p| p.0 == OUTLINE).count();
        assert!(rim(&with) > 20, "{} outline pixels", rim(&with));
        assert_eq!(rim(&without), 0);
        // Where the outline is not, the two agree: the hull never covers the object.
        for (a, b) in with.pixels().zip(without.pixels()) {
            if a.0 != OUTLINE {
                assert_eq!(a, b);
            }
        }
    }

    #[test]
    fn band_parallel_render_equals_single_threaded_byte_for_byte() {
        let s = scene(200, 150);
        let one = render(&s, &options(true, 1)).unwrap();
        for threads in [2, 3, 8] {
            assert!(one == render(&s, &options(true, threads)).unwrap());
        }
    }

    #[test]
    fn a_linear_render_keeps_the_colours_that_the_image_encodes() {
        // Every pixel of the linear render, encoded, is the image's pixel; and somewhere
        // the shader wrote a value the encoding rounds (so the linear buffer holds more
        // than the bytes do).
        let s = Scene::default_scene().with_resolution(160, 90).unwrap();
        for threads in [1, 2] {
            let image = render(&s, &options(true, threads)).unwrap();
            let linear = render_linear_with(&s, &options(true, threads), &toon_fragment).unwrap();
            assert_eq!(linear.len(), image.pixels().len());
            for (c, p) in linear.iter().zip(image.pixels()) {
                assert_eq!(crate::sim::encode_unorm8(*c), p.0);
            }
            let rounded = linear
                .iter()
                .filter(|c| (c.x * 255.0 - (c.x * 255.0).round()).abs() > 1e-3)
                .count();
            assert!(rounded > 100, "{rounded} pixels off the 8-bit grid");
        }
    }

    #[test]
    fn a_jitter_of_two_pixels_shifts_the_image_by_two_pixels() {
        // Two pixels right and two down (a whole quad, so every pixel keeps its place
        // in its 2x2 quad and its derivatives): pixel (x, y) of the plain frame is pixel
        // (x + 2, y + 2) of the jittered one, within one 8-bit step: the shifted clip
        // coordinates round differently in their last bits, which moves interpolated
        // values (and so an encoded channel) by about one ULP.
        // The halftone is off: its dots are fixed to the screen, not to the surfaces.
        let mut plain = Scene::default_scene().with_resolution(160, 90).unwrap();
        for object in &mut plain.objects {
            object.effects.remove(Effects::HALFTONE);
        }
        let mut shifted = plain.clone();
        shifted.camera.jitter = glam::Vec2::new(2.0, 2.0);
        let a = render(&plain, &options(true, 2)).unwrap();
        let b = render(&shifted, &options(true, 2)).unwrap();
        let (mut same, mut total) = (0, 0);
        for y in 0..88 {
            for x in 0..158 {
                total += 1;
                let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x + 2, y + 2).0);
                same += usize::from((0..4).all(|c| p[c].abs_diff(q[c]) <= 1));
            }
        }
        assert!(
            same * 100 >= total * 99,
            "{same} of {total} pixels moved along"
        );
        // And it did move: in place, far fewer pixels are equal.
        let stayed = (0..88)
            .flat_map(|y| (0..158).map(move |x| (x, y)))
            .filter(|&(x, y)| a.get_pixel(x, y) == b.get_pixel(x, y))
            .count();
        assert!(
            stayed < same,
            "{stayed} pixels equal in place vs {same} shifted"
        );
    }

    #[test]
    fn a_renderer_reusing_its_buffers_renders_what_a_fresh_render_does() {
        // Larger, smaller (the old frame's pixels are still in the buffers), the same
        // size again, and larger than ever (new buffers), on one thread and on two.
        let mut renderer = Renderer::new();
        assert_eq!(renderer.target().width(), 0);
        for (i, (w, h)) in [(120, 90), (64, 48), (64, 48), (150, 97)]
            .into_iter()
            .enumerate()
        {
            let s = scene(w, h);
            let options = options(true, 1 + i % 2);
            let fresh = render(&s, &options).unwrap();
            let frame = renderer.render(&s, &options).unwrap();
            assert_eq!((frame.width(), frame.height()), (w, h));
            assert!(frame.color() == fresh.as_raw().as_slice(), "frame {i}");
            assert_eq!(frame.image().dimensions(), fresh.dimensions());
        }
        let fragment: &ToonFragment<'_> = &toon_fragment;
        let s = scene(64, 48);
        let with = renderer
            .render_with(&s, &options(false, 2), fragment)
            .unwrap();
        assert!(with.color() == render(&s, &options(false, 2)).unwrap().as_raw().as_slice());
    }

    #[test]
    fn batched_shading_renders_the_bytes_of_quad_by_quad_shading() {
        // The default scene has triangles of every size, overlapping ones (the knot)
        // and both passes; an odd size gives partial quads. One thread, so that the
        // one-quad switch covers every band.
        let default = Scene::default_scene().with_resolution(333, 191).unwrap();
        let batched = render(&default, &options(true, 1)).unwrap();
        // Each quad shaded and written as soon as it passes the depth test.
        let at_once = batch::one_quad_batches(|| render(&default, &options(true, 1)).unwrap());
        assert!(batched == at_once);
        // The technique's batch function against its quad-by-quad form through `dyn`.
        let quads = AtomicUsize::new(0);
        let one_by_one = |cx: &ToonContext<'_>, v: ToonVaryingsLanes| {
            quads.fetch_add(1, Ordering::Relaxed);
            toon_fragment(cx, v)
        };
        let single = render_with(&default, &options(true, 2), &one_by_one).unwrap();
        assert!(batched == single);
        assert!(quads.load(Ordering::Relaxed) > 1000);
    }

    #[test]
    fn the_wide_and_baseline_compilations_render_the_same_bytes() {
        // The default scene (textures, halftone, gamma, outlines) at an odd size, and
        // the test cube; one thread, so that the baseline switch covers every band.
        let default = Scene::default_scene().with_resolution(331, 187).unwrap();
        for s in [default, scene(97, 65)] {
            let wide = render(&s, &options(true, 1)).unwrap();
            let baseline = cpu_features::baseline_only(|| render(&s, &options(true, 1)).unwrap());
            assert!(wide == baseline);
        }
    }

    #[test]
    fn the_fragment_stage_is_pluggable_and_sees_whole_quads() {
        let s = scene(64, 48);
        let quads = AtomicUsize::new(0);
        let normal_only = |_: &ToonContext<'_>, v: ToonVaryingsLanes| {
            quads.fetch_add(1, Ordering::Relaxed);
            let n = v.normal;
            Vec4x4::new(n.x, n.y, n.z, F32x4::splat(1.0))
        };
        let img = render_with(&s, &options(false, 1), &normal_only).unwrap();
        assert!(quads.load(Ordering::Relaxed) > 0);
        // Flat shading: the centre shows one face's world-space normal, encoded.
        let p = img.get_pixel(32, 24).0;
        let rotation = Mat3::from_rotation_y(0.3);
        let faces = [
            Vec3::X,
            Vec3::NEG_X,
            Vec3::Y,
            Vec3::NEG_Y,
            Vec3::Z,
            Vec3::NEG_Z,
        ];
        let near = |a: [u8; 4], b: [u8; 4]| a.iter().zip(b).all(|(&a, b)| a.abs_diff(b) <= 1);
        assert!(
            faces
                .iter()
                .any(|&n| near(p, encode_unorm8((rotation * n).extend(1.0)))),
            "{p:?}"
        );
    }

    #[test]
    fn broken_scenes_are_errors_not_panics() {
        let mut s = scene(0, 10);
        assert!(matches!(
            render(&s, &SimOptions::default()),
            Err(SimError::EmptyTarget { .. })
        ));
        s.width = MAX_SIZE + 1;
        assert!(matches!(
            render(&s, &SimOptions::default()),
            Err(SimError::TooLarge { .. })
        ));
        let mut s = scene(16, 16);
        s.objects[0].mesh.indices.push(1000);
        let e = render(&s, &SimOptions::default()).unwrap_err();
        assert!(e.to_string().contains("index 1000"), "{e}");
    }

    #[test]
    fn nan_positions_drop_triangles_without_panicking() {
        let mut s = scene(32, 32);
        s.objects[0].mesh.vertices[0].position = Vec3::NAN;
        s.objects[0].mesh.vertices[5].position = Vec3::new(f32::INFINITY, 0.0, 0.0);
        let img = render(&s, &options(true, 2)).unwrap();
        assert_eq!(img.dimensions(), (32, 32));
        let mut s = scene(32, 32);
        s.objects[0].transform = Mat4::from_scale(Vec3::splat(f32::NAN));
        let img = render(&s, &options(true, 2)).unwrap();
        assert!(img.pixels().all(|p| p.0 == BACKGROUND));
    }
}
