//! Two programs that are not toon's, declared through the public API alone, as a user's
//! crate declares its own materials. Their names are taken from the targets' reserved
//! lists on purpose (`input`, `output`, `texture`, `sampler`, `uniform`, `smooth`,
//! `matrix`, `half`, `filter`, `template`, `constant`, ...): the exporters must keep them
//! readable where they are safe and make them safe where they are not.
//!
//! - [`gooch`]: Gooch shading with a Fresnel rim over a textured albedo (one pass, a
//!   texture and a sampler).
//! - [`anime`]: an anime toon material in the manner of MToon (one directional light,
//!   a shade colour and toony factor, a parametric rim and a matcap), with a second pass
//!   that is not an outline: a glaze drawn over the base with alpha blending.

/// Gooch shading plus a Fresnel rim over a textured albedo.
pub mod gooch {
    use toon_core::declare::{Pass, Program};
    use toon_core::dsl::*;
    use toon_core::export::CullFace;

    /// One vertex of the mesh.
    #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
    pub struct GoochVertex {
        /// Object-space position (GLSL ES reserves `input`).
        #[location(0)]
        #[semantic(POSITION)]
        pub input: Vec3,
        /// Object-space normal.
        #[location(1)]
        #[semantic(NORMAL)]
        pub normal: Vec3,
        /// Texture coordinates (a GLSL ES 1.00 keyword, reserved in 3.00).
        #[location(2)]
        #[semantic(TEXCOORD_0)]
        pub attribute: Vec2,
    }

    /// What the vertex stage hands the fragment stage.
    #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
    pub struct GoochVaryings {
        /// Clip-space position.
        #[builtin(position)]
        pub clip: Vec4,
        /// World-space normal (GLSL ES reserves `output`).
        #[location(0)]
        pub output: Vec3,
        /// World-space position (a GLSL ES 1.00 keyword).
        #[location(1)]
        pub varying: Vec3,
        /// Texture coordinates (a GLSL interpolation keyword).
        #[location(2)]
        pub smooth: Vec2,
    }

    /// Per-object and per-frame values, each filled by the host from its own scene.
    #[derive(Uniform, Clone, Copy, Debug, PartialEq)]
    pub struct GoochScene {
        /// Object to world.
        #[semantic(MODEL)]
        pub model: Mat4,
        /// World to clip (`matrix` is an HLSL keyword).
        #[semantic(VIEWPROJECTION)]
        pub matrix: Mat4,
        /// Normals to world space (`vector` is an HLSL keyword).
        #[semantic(MODELINVERSETRANSPOSE)]
        pub vector: Mat3,
        /// The camera, world space (`constant` is an MSL address space).
        #[semantic(CAMERA_POSITION)]
        pub constant: Vec3,
        /// Towards the light, world space (GLSL ES reserves `half`).
        #[semantic(LIGHT_DIRECTION)]
        pub half: Vec3,
        /// The light's colour and intensity (`sample` is a GLSL and HLSL word).
        #[semantic(LIGHT_COLOR)]
        pub sample: Vec3,
    }

    /// The material's parameters.
    #[derive(Uniform, Clone, Copy, Debug, PartialEq)]
    pub struct Gooch {
        /// The warm tone, towards the light.
        #[color]
        #[range(0.0, 1.0)]
        pub warm: Vec3,
        /// The cool tone, away from it.
        #[color]
        #[range(0.0, 1.0)]
        pub cool: Vec3,
        /// How much albedo the cool tone takes (GLSL ES reserves `fixed`).
        #[range(0.0, 1.0)]
        pub fixed: f32,
        /// How much albedo the warm tone takes (GLSL ES reserves `filter`).
        #[range(0.0, 1.0)]
        pub filter: f32,
        /// The rim's colour (GLSL ES reserves `common`).
        #[color]
        #[range(0.0, 1.0)]
        pub common: Vec3,
        /// The rim's exponent (GLSL ES reserves `partition`).
        #[range(0.5, 16.0, nan = 4.0)]
        pub partition: f32,
        /// The rim's strength (GLSL ES reserves `active`).
        #[range(0.0, 4.0)]
        pub active: f32,
    }

    impl Default for Gooch {
        fn default() -> Self {
            Gooch {
                warm: Vec3::new(0.45, 0.35, 0.05),
                cool: Vec3::new(0.05, 0.1, 0.35),
                fixed: 0.25,
                filter: 0.5,
                common: Vec3::new(1.0, 0.9, 0.8),
                partition: 3.0,
                active: 0.6,
            }
        }
    }

    /// The Fresnel rim: `(1 - n·v)^power`, for unit `n` and `v` (`template` is reserved
    /// by GLSL ES and C++).
    #[shader]
    pub fn template(n: Vec3, v: Vec3, power: f32) -> f32 {
        pow(1.0 - saturate(dot(n, v)), power)
    }

    /// Places the vertex; hands on its world normal, position and coordinates.
    #[shader(vertex)]
    pub fn gooch_vs(v: GoochVertex, #[uniform(binding = 0)] uniform: GoochScene) -> GoochVaryings {
        let world = uniform.model * vec4(v.input.x, v.input.y, v.input.z, 1.0);
        GoochVaryings {
            clip: uniform.matrix * world,
            output: uniform.vector * v.normal,
            varying: world.xyz(),
            smooth: v.attribute,
        }
    }

    /// Gooch's tone between the cool and the warm colour by `(1 + n·l) / 2`, each tone
    /// taking some of the albedo, lit by the light's colour, plus the rim.
    #[shader(fragment)]
    pub fn gooch_fs(
        v: GoochVaryings,
        #[uniform(binding = 0)] uniform: GoochScene,
        #[uniform(binding = 1)] cbuffer: Gooch,
        #[texture(binding = 2, color_space = srgb)] texture: &Texture2d,
        #[sampler(binding = 3, filter = linear, address = repeat)] sampler: &Sampler,
    ) -> Vec4 {
        let n = normalize(v.output);
        let l = normalize(uniform.half);
        let packed = sample(texture, sampler, v.smooth).xyz();
        let t = (1.0 + dot(n, l)) * 0.5;
        let k_cool = cbuffer.cool + packed * cbuffer.fixed;
        let k_warm = cbuffer.warm + packed * cbuffer.filter;
        let tone = mix(k_cool, k_warm, t) * uniform.sample;
        let view = normalize(uniform.constant - v.varying);
        let rim = template(n, view, cbuffer.partition) * cbuffer.active;
        let lit = saturate_stable_vec3(tone + cbuffer.common * rim);
        vec4(lit.x, lit.y, lit.z, 1.0)
    }

    /// The program: one opaque pass, drawn double-sided.
    pub fn program() -> Program {
        Program::new("gooch")
            .pass(Pass::new("gooch", gooch_vs::entry(), gooch_fs::entry()).cull(CullFace::None))
    }
}

/// An anime toon material in the manner of MToon, with a glaze pass over it.
pub mod anime {
    use toon_core::declare::{DepthCompare, Pass, Program};
    use toon_core::dsl::*;
    use toon_core::export::{Blend, CullFace};

    /// One vertex of the mesh.
    #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
    pub struct AnimeVertex {
        /// Object-space position (`layout` is a GLSL keyword).
        #[location(0)]
        #[semantic(POSITION)]
        pub layout: Vec3,
        /// Object-space normal (`uniform` is a GLSL keyword).
        #[location(1)]
        #[semantic(NORMAL)]
        pub uniform: Vec3,
    }

    /// What the vertex stage hands the fragment stage.
    #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
    pub struct AnimeVaryings {
        /// Clip-space position.
        #[builtin(position)]
        pub clip: Vec4,
        /// World-space normal (`centroid` is a GLSL keyword).
        #[location(0)]
        pub centroid: Vec3,
        /// View-space normal, for the matcap (`invariant` is a GLSL keyword).
        #[location(1)]
        pub invariant: Vec3,
        /// World-space position (`precision` is a GLSL keyword).
        #[location(2)]
        pub precision: Vec3,
    }

    /// Per-object and per-frame values.
    #[derive(Uniform, Clone, Copy, Debug, PartialEq)]
    pub struct AnimeScene {
        /// Object to world (`device` is an MSL address space).
        #[semantic(MODEL)]
        pub device: Mat4,
        /// World to view (`thread` is an MSL address space).
        #[semantic(VIEW)]
        pub thread: Mat4,
        /// View to clip (`kernel` is an MSL keyword).
        #[semantic(PROJECTION)]
        pub kernel: Mat4,
        /// Normals to world space (`line` is an HLSL keyword).
        #[semantic(MODELINVERSETRANSPOSE)]
        pub line: Mat3,
        /// The camera, world space (`point` is an HLSL keyword).
        #[semantic(CAMERA_POSITION)]
        pub point: Vec3,
        /// Towards the light, world space (`discard` is a GLSL keyword).
        #[semantic(LIGHT_DIRECTION)]
        pub discard: Vec3,
        /// The light's colour and intensity (`lowp` is a GLSL keyword).
        #[semantic(LIGHT_COLOR)]
        pub lowp: Vec3,
        /// The ambient light (`highp` is a GLSL keyword).
        #[semantic(AMBIENT_COLOR)]
        pub highp: Vec3,
    }

    /// The material's parameters.
    #[derive(Uniform, Clone, Copy, Debug, PartialEq)]
    pub struct Anime {
        /// The lit colour (`vec3` is a GLSL type).
        #[color]
        #[range(0.0, 1.0)]
        pub vec3: Vec3,
        /// The shade colour (`mat2` is a GLSL type).
        #[color]
        #[range(0.0, 1.0)]
        pub mat2: Vec3,
        /// Where the shade starts, in `n·l` (`shading_shift`; `buffer` is a GLSL ES
        /// 3.10 keyword).
        #[range(-1.0, 1.0)]
        pub buffer: f32,
        /// How hard the shade's edge is: 0 soft, 1 a step (`shading_toony`; `switch` is
        /// a GLSL keyword).
        #[range(0.0, 1.0)]
        pub switch: f32,
        /// The parametric rim's colour (`typedef` is reserved).
        #[color]
        #[range(0.0, 1.0)]
        pub typedef: Vec3,
        /// The rim's Fresnel exponent (`sizeof` is reserved).
        #[range(0.5, 16.0, nan = 5.0)]
        pub sizeof: f32,
        /// How far the rim reaches into the lit side (`cast` is reserved).
        #[range(0.0, 1.0)]
        pub cast: f32,
        /// How much the matcap adds (`namespace` is reserved).
        #[range(0.0, 1.0)]
        pub namespace: f32,
        /// The glaze's colour and opacity (`using` is reserved).
        #[color]
        #[range(0.0, 1.0)]
        pub using: Vec4,
        /// The glaze's Fresnel exponent (`superp` is reserved).
        #[range(0.5, 16.0, nan = 2.0)]
        pub superp: f32,
    }

    impl Default for Anime {
        fn default() -> Self {
            Anime {
                vec3: Vec3::new(0.95, 0.78, 0.72),
                mat2: Vec3::new(0.6, 0.42, 0.5),
                buffer: -0.05,
                switch: 0.9,
                typedef: Vec3::new(0.9, 0.85, 1.0),
                sizeof: 5.0,
                cast: 0.3,
                namespace: 0.35,
                using: Vec4::new(0.7, 0.85, 1.0, 0.6),
                superp: 2.0,
            }
        }
    }

    /// MToon's shade term: `n·l` shifted by `shift` and made `toony` hard, in [0, 1]
    /// (`union` is reserved).
    #[shader]
    pub fn union(n_dot_l: f32, shift: f32, toony: f32) -> f32 {
        let edge = 1.0 - toony;
        smoothstep_stable(shift - edge * 0.5, shift + edge * 0.5 + 0.0001, n_dot_l)
    }

    /// `m` applied to the point `p` (`w = 1`); both passes place their vertices with it,
    /// so the glaze lands at the base's depth bit for bit (`volatile` is reserved).
    #[shader]
    pub fn volatile(m: Mat4, p: Vec3) -> Vec4 {
        m * vec4(p.x, p.y, p.z, 1.0)
    }

    /// The world-space normal, the view-space normal and the clip position.
    #[shader(vertex)]
    pub fn anime_vs(v: AnimeVertex, #[uniform(binding = 0)] packed: AnimeScene) -> AnimeVaryings {
        let world = volatile(packed.device, v.layout);
        let n = packed.line * v.uniform;
        let viewed = packed.thread * vec4(n.x, n.y, n.z, 0.0);
        AnimeVaryings {
            clip: packed.kernel * (packed.thread * world),
            centroid: n,
            invariant: viewed.xyz(),
            precision: world.xyz(),
        }
    }

    /// The base: shade and lit colour mixed by the toony shade term, lit by the light
    /// and the ambient, plus the parametric rim and the matcap (sampled at the
    /// view-space normal's `xy`).
    #[shader(fragment)]
    pub fn anime_fs(
        v: AnimeVaryings,
        #[uniform(binding = 0)] packed: AnimeScene,
        #[uniform(binding = 1)] interface: Anime,
        #[texture(binding = 2, color_space = srgb)] matcap: &Texture2d,
        #[sampler(binding = 3, filter = linear, address = clamp_to_edge)] resource: &Sampler,
    ) -> Vec4 {
        let n = normalize(v.centroid);
        let l = normalize(packed.discard);
        let shade = union(dot(n, l), interface.buffer, interface.switch);
        let base = mix(interface.mat2, interface.vec3, shade) * packed.lowp
            + interface.mat2 * packed.highp;
        let view = normalize(packed.point - v.precision);
        let fresnel = pow(1.0 - saturate(dot(n, view)), interface.sizeof);
        let rim = interface.typedef * fresnel * mix(1.0, shade, interface.cast);
        let m = normalize(v.invariant);
        let cap = sample(matcap, resource, vec2(m.x * 0.5 + 0.5, 0.5 - m.y * 0.5)).xyz();
        let lit = saturate_stable_vec3(base + rim + cap * interface.namespace);
        vec4(lit.x, lit.y, lit.z, 1.0)
    }

    /// What the glaze's vertex stage hands its fragment stage.
    #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
    pub struct GlazeVaryings {
        /// Clip-space position.
        #[builtin(position)]
        pub clip: Vec4,
        /// World-space normal (`flat` is a GLSL keyword).
        #[location(0)]
        pub flat: Vec3,
        /// World-space position (`out` is a GLSL keyword).
        #[location(1)]
        pub out: Vec3,
    }

    /// The glaze's vertex stage: placed as the base's, so both passes cover the same
    /// pixels at the same depth.
    #[shader(vertex)]
    pub fn glaze_vs(v: AnimeVertex, #[uniform(binding = 0)] packed: AnimeScene) -> GlazeVaryings {
        let world = volatile(packed.device, v.layout);
        GlazeVaryings {
            clip: packed.kernel * (packed.thread * world),
            flat: packed.line * v.uniform,
            out: world.xyz(),
        }
    }

    /// A Fresnel glaze: the glaze colour with its opacity times `(1 - n·v)^superp`,
    /// blended over the base.
    #[shader(fragment)]
    pub fn glaze_fs(
        v: GlazeVaryings,
        #[uniform(binding = 0)] packed: AnimeScene,
        #[uniform(binding = 1)] interface: Anime,
    ) -> Vec4 {
        let n = normalize(v.flat);
        let view = normalize(packed.point - v.out);
        let fresnel = pow(1.0 - saturate(dot(n, view)), interface.superp);
        let alpha = saturate(interface.using.w * fresnel);
        vec4(
            interface.using.x,
            interface.using.y,
            interface.using.z,
            alpha,
        )
    }

    /// The program: the base, then the glaze over it (depth tested `less-equal` against
    /// the base's depth, not written, blended by its alpha).
    pub fn program() -> Program {
        Program::new("anime")
            .pass(Pass::new("base", anime_vs::entry(), anime_fs::entry()).cull(CullFace::Back))
            .pass(
                Pass::new("glaze", glaze_vs::entry(), glaze_fs::entry())
                    .cull(CullFace::Back)
                    .depth_test(Some(DepthCompare::LessEqual))
                    .depth_write(false)
                    .blend(Blend::Alpha),
            )
    }
}
