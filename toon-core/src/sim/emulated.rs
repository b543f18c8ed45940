//! The toon pass's fragment stage, emulated: a drop-in for the CPU simulator's
//! `toon_fragment`, computing `toon_fs`'s naga IR at a chosen precision.
//!
//! ```no_run
//! use toon_core::emulate::Precision;
//! use toon_core::sim::emulated::emulated_toon_fragment;
//! use toon_core::scene::Scene;
//! use toon_core::sim::{render_with, SimOptions};
//!
//! let reference = emulated_toon_fragment(Precision::F64).unwrap();
//! let scene = Scene::default_scene();
//! let image = render_with(&scene, &SimOptions::default(), &reference.as_fragment()).unwrap();
//! ```

use std::cell::RefCell;

use crate::dsl::lanes::{F32x4, F32xN, Vec4x4};
use crate::dsl::texture::{ColorSpace, Texture2d};
use crate::emulate::{Bindings, EmulateError, Emulator, Precision, Quad, Scratch};
use crate::ir::ShaderType;
use crate::program::effects::Effects;
use crate::program::interface::{bindings, Material, SceneUniforms};
use crate::program::numerics::Numerics;
use crate::program::toon::{toon_fs, ToonVaryingsLanes};
use crate::sim::ToonContext;

thread_local! {
    /// Each rendering thread's working memory, reused for every quad it shades.
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::new());
}

/// The feature sets `toon_fs` can be built for: the outline and its options do not
/// concern it, and without soft light neither do the halftone and the ramp
/// (`Effects::normalized`). A key is the set's bits from the halftone's last option up
/// (`Effects::OBJECT`, the lowest bit `toon_fs` reads).
pub(crate) const KEYS: usize = 128;

/// How far a set's bits are shifted to make its key.
const KEY_SHIFT: u32 = Effects::OBJECT.bits().trailing_zeros();

fn key(effects: Effects) -> usize {
    let set = (effects.normalized()).difference(Effects::OUTLINE | Effects::OUTLINE_OPTIONS);
    usize::from(set.bits() >> KEY_SHIFT)
}

/// The feature set of a key (normalized, so several keys give the same set).
pub(crate) fn effects_of(key: usize) -> Effects {
    Effects::from_bits_truncate((key as u16) << KEY_SHIFT).normalized()
}

/// `toon_fs`'s stage input of a quad as an emulator argument: `ToonVaryings` in member
/// order (clip, world_position, normal, uv, screen).
#[cfg(test)]
pub(crate) fn varyings_value(v: ToonVaryingsLanes) -> crate::emulate::Value {
    crate::emulate::Value::Struct(vec![
        v.clip.into(),
        v.world_position.into(),
        v.normal.into(),
        v.uv.into(),
        v.screen.into(),
    ])
}

/// The toon pass's two uniform blocks of a context as the GPU gets them.
pub(crate) struct UniformBytes {
    scene: [u8; SceneUniforms::LAYOUT.size as usize],
    material: [u8; Material::LAYOUT.size as usize],
}

impl UniformBytes {
    pub(crate) fn of(cx: &ToonContext<'_>) -> Self {
        let mut blocks = UniformBytes {
            scene: [0; SceneUniforms::LAYOUT.size as usize],
            material: [0; Material::LAYOUT.size as usize],
        };
        cx.uniforms.write_uniform(&mut blocks.scene);
        cx.material.write_uniform(&mut blocks.material);
        blocks
    }

    /// Every binding of `program::interface::bindings` for `cx`: these blocks, the
    /// maps and the two samplers.
    pub(crate) fn bindings<'a>(&'a self, cx: &ToonContext<'a>) -> Bindings<'a> {
        Bindings::new()
            .uniform(0, bindings::SCENE, &self.scene)
            .uniform(0, bindings::MATERIAL, &self.material)
            .texture(0, bindings::DIFFUSE_MAP, &cx.maps.diffuse)
            .texture(0, bindings::LIGHT_RAMP, &cx.maps.ramp)
            .texture(0, bindings::EMISSION_MAP, &cx.maps.emission)
            .sampler(0, bindings::LINEAR_SAMPLER, cx.linear_sampler)
            .sampler(0, bindings::RAMP_SAMPLER, cx.ramp_sampler)
    }
}

/// `toon_fs` compiled for every feature set at one precision, with the bindings of
/// `program::interface::bindings`. Build it once ([`emulated_toon_fragment`]) and share
/// it between threads: it is `Sync`, and each thread keeps its own working memory.
#[derive(Clone, Debug)]
pub struct EmulatedToon {
    precision: Precision,
    /// By feature-set key; a key that normalizes to another shares its emulator.
    variants: Vec<Emulator>,
    index: [u8; KEYS],
}

/// Builds the emulated toon fragment stage at `precision`: `toon_fs::try_module_for`
/// for each distinct feature set (uniform blocks whole, so the bytes are those of
/// `UniformBlock::to_bytes`), compiled, and checked by one run on a blank quad, so
/// that shading a quad cannot fail later.
pub fn emulated_toon_fragment(precision: Precision) -> Result<EmulatedToon, EmulateError> {
    emulated_toon_fragment_with(precision, Numerics::default())
}

/// [`emulated_toon_fragment`] with `toon_fs` built for `numerics` (the anti-aliasing
/// form and display curve; the ramp filter is the context's sampler, as on the GPU).
/// The stage ignores `ToonContext::numerics`: it runs the shader it was built with.
pub fn emulated_toon_fragment_with(
    precision: Precision,
    numerics: Numerics,
) -> Result<EmulatedToon, EmulateError> {
    let mut variants: Vec<(Effects, Emulator)> = Vec::new();
    let mut index = [0u8; KEYS];
    for (k, slot) in index.iter_mut().enumerate() {
        let effects = effects_of(k);
        if let Some(i) = variants.iter().position(|(e, _)| *e == effects) {
            *slot = i as u8;
            continue;
        }
        let module =
            toon_fs::try_module_for(effects, numerics).map_err(|e| EmulateError::Invalid {
                message: e.to_string(),
            })?;
        let highp = crate::ir::highp_functions(&module);
        let highp: Vec<&str> = highp.iter().map(String::as_str).collect();
        let emulator = Emulator::with_highp_functions(&module, toon_fs::NAME, precision, &highp)?;
        *slot = variants.len() as u8;
        variants.push((effects, emulator));
    }
    let toon = EmulatedToon {
        precision,
        variants: variants.into_iter().map(|(_, e)| e).collect(),
        index,
    };
    let blank =
        Texture2d::from_fn(1, 1, ColorSpace::Linear, |_, _| [0, 0, 0, 255]).map_err(|e| {
            EmulateError::Invalid {
                message: e.to_string(),
            }
        })?;
    let maps = crate::scene::Maps {
        diffuse: blank.clone(),
        ramp: blank.clone(),
        emission: blank.clone(),
        thickness: blank,
    };
    for k in 0..KEYS {
        let cx = ToonContext {
            effects: effects_of(k),
            numerics,
            uniforms: SceneUniforms {
                model: glam::Mat4::IDENTITY,
                view_proj: glam::Mat4::IDENTITY,
                normal_matrix: glam::Mat3::IDENTITY,
                camera_position: glam::Vec3::ZERO,
                light_direction: glam::Vec3::Y,
                viewport: glam::Vec2::ONE,
            },
            material: Material::default(),
            maps: &maps,
            linear_sampler: bindings::LINEAR_SAMPLER_STATE,
            ramp_sampler: bindings::RAMP_SAMPLER_STATE,
        };
        toon.try_shade(&cx, ToonVaryingsLanes::default())?;
    }
    Ok(toon)
}

impl EmulatedToon {
    /// The precision it computes in.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// The emulator of `toon_fs` for `effects`.
    pub fn emulator(&self, effects: Effects) -> &Emulator {
        &self.variants[self.index[key(effects)] as usize]
    }

    /// One quad's colours, as `sim::toon_fragment` computes them, rounded to f32 at the
    /// end (what an `Rgba32Float` target would hold before the 8-bit encoding).
    pub fn shade(&self, cx: &ToonContext<'_>, v: ToonVaryingsLanes) -> Vec4x4 {
        // Cannot fail: `emulated_toon_fragment` ran every variant with these bindings.
        self.shade_f64(cx, v).map_or_else(
            |_| {
                let nan = F32x4::splat(f32::NAN);
                Vec4x4 {
                    x: nan,
                    y: nan,
                    z: nan,
                    w: nan,
                }
            },
            |c| {
                let f = |l: Quad| F32xN([l[0] as f32, l[1] as f32, l[2] as f32, l[3] as f32]);
                Vec4x4 {
                    x: f(c[0]),
                    y: f(c[1]),
                    z: f(c[2]),
                    w: f(c[3]),
                }
            },
        )
    }

    /// One quad's colours as the emulation computed them (r, g, b, a).
    pub fn shade_f64(
        &self,
        cx: &ToonContext<'_>,
        v: ToonVaryingsLanes,
    ) -> Result<[Quad; 4], EmulateError> {
        self.try_shade(cx, v)
    }

    fn try_shade(
        &self,
        cx: &ToonContext<'_>,
        v: ToonVaryingsLanes,
    ) -> Result<[Quad; 4], EmulateError> {
        let emulator = self.emulator(cx.effects);
        let blocks = UniformBytes::of(cx);
        let resources = blocks.bindings(cx);
        let l = |x: F32x4| {
            let [a, b, c, d] = x.0;
            [f64::from(a), f64::from(b), f64::from(c), f64::from(d)]
        };
        let (c, p, n, uv, s) = (v.clip, v.world_position, v.normal, v.uv, v.screen);
        // `ToonVaryings` in member order: clip, world_position, normal, uv, screen.
        let inputs = [
            l(c.x),
            l(c.y),
            l(c.z),
            l(c.w),
            l(p.x),
            l(p.y),
            l(p.z),
            l(n.x),
            l(n.y),
            l(n.z),
            l(uv.x),
            l(uv.y),
            l(s.x),
            l(s.y),
            l(s.z),
            l(s.w),
        ];
        let mut out = [[0.0; 4]; 4];
        SCRATCH.with(|scratch| {
            emulator.run_flat(&mut scratch.borrow_mut(), &resources, &inputs, &mut out)
        })?;
        Ok(out)
    }

    /// [`EmulatedToon::shade`] as a closure, for `sim::render_with`.
    pub fn as_fragment(
        &self,
    ) -> impl Fn(&ToonContext<'_>, ToonVaryingsLanes) -> Vec4x4 + Sync + '_ {
        move |cx, v| self.shade(cx, v)
    }
}

#[cfg(test)]
mod demote_tests;
#[cfg(test)]
mod tests;
