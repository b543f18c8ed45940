//! The emulator against the DSL's CPU forms (the quad twins and the scalar functions),
//! and each precision's own behaviour.
//!
//! Where the F32 emulation and the CPU forms must agree bit for bit, and why: both
//! compute `+ - * /` and `sqrt` as correctly rounded binary32 operations in the same
//! order (the emulator computes them in f64 and rounds once, which gives the same value
//! because f64 has more than twice binary32's precision plus two bits), with the same
//! texture code and the same lane differences for derivatives. They differ only in
//! `pow`/`exp2`/`log2` (the DSL's polynomials are within 0.531 ULP, the emulator
//! correctly rounded: two binary32 values within 1.031 ULP of each other are at most
//! 1 ULP apart) and in `sin`/`cos` (glibc's `sinf`/`cosf` against the correctly rounded
//! value: at most 1 ULP apart, and equal for most arguments).

#![allow(
    clippy::needless_range_loop,
    reason = "tests walk the four lanes by index"
)]

use std::sync::Mutex;

use super::*;
use crate::dsl::lanes::{F32x4, Vec2x4, Vec3x4, Vec4x4};
use crate::dsl::texture::{ColorSpace, Sampler, Texture2d};
use crate::dsl::*;
use crate::emulate::*;
use crate::ir::ShaderType;
use crate::program::effects::Effects;
use crate::program::interface::{Material, SceneUniforms, ToonVertex};
use crate::program::toon::{toon_fs, toon_vs, ToonVaryings, ToonVaryingsLanes};
use crate::scene::Scene;
use crate::shading;
use crate::sim::{encode_unorm8, render, render_with, toon_fragment, SimOptions, ToonContext};

/// A fixed pseudo-random sequence (xorshift), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed | 1)
    }
    /// Uniform in [0, 1).
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
    fn lanes(&mut self, lo: f32, hi: f32) -> F32x4 {
        F32xN([(); 4].map(|_| self.range(lo, hi)))
    }
}

/// The distance in binary32 steps between `a` and `b` (0 for equal values or two NaNs).
fn ulps(a: f32, b: f32) -> u32 {
    if a == b || (a.is_nan() && b.is_nan()) {
        return 0;
    }
    let key = |x: f32| {
        let bits = x.to_bits() as i32;
        if bits < 0 {
            i32::MIN - bits
        } else {
            bits
        }
    };
    key(a).abs_diff(key(b))
}

/// Whether libm's binary32 `sin` and `cos` of `a` are the correctly rounded values, as
/// the emulator computes them.
fn trig_agrees(a: f32) -> bool {
    let agrees = |a: f32| (a as f64).sin() as f32 == a.sin() && (a as f64).cos() as f32 == a.cos();
    // `rotate_uv` takes sin and cos of the angle reduced to (-pi, pi] in turns, as it
    // computes it: both the angle and its reduction must agree.
    let turns = (a * (1.0 / std::f32::consts::TAU)).rem_euclid(1.0);
    let reduced = if turns > 0.5 { turns - 1.0 } else { turns } * std::f32::consts::TAU;
    agrees(a) && agrees(reduced)
}

/// Every feature set `toon_fs` can be built for.
fn every_effects() -> Vec<Effects> {
    let mut all: Vec<Effects> = (0..super::KEYS).map(super::effects_of).collect();
    all.sort();
    all.dedup();
    all
}

/// The default scene at `width` x `height` with every object on `effects`.
fn scene_for(effects: Effects, width: u32, height: u32) -> Scene {
    let mut scene = Scene::default_scene()
        .with_resolution(width, height)
        .unwrap();
    for o in &mut scene.objects {
        o.effects = effects;
    }
    scene
}

fn two_threads() -> SimOptions {
    SimOptions {
        outline: false,
        threads: Some(2),
        ..SimOptions::default()
    }
}

#[derive(Default, Debug)]
struct Agreement {
    /// Lanes whose halftone angle has agreeing `sin`/`cos`, and of them the largest
    /// ULP distance of a colour component, without and with gamma.
    exact_lanes: usize,
    exact_max_ulps: u32,
    /// Lanes whose angle's `sin` or `cos` differs by an ULP, and of them those off by
    /// more than the bound.
    trig_lanes: usize,
    trig_over_bound: usize,
    trig_max_abs: f32,
    /// Lanes whose 8-bit colour differs.
    bytes_differing: usize,
    lanes: usize,
}

#[test]
fn f32_emulation_of_toon_fs_matches_the_quad_twin_for_every_feature_set() {
    let emulated = emulated_toon_fragment(Precision::F32).unwrap();
    let mut rng = Rng::new(7);
    for effects in every_effects() {
        let mut scene = scene_for(effects, 256, 144);
        // Plausible variations: another light from above, and halftone angles over the
        // whole circle, one object's with agreeing `sin`/`cos`, one's without.
        scene.light_direction = Vec3::new(
            rng.range(-1.0, 1.0),
            rng.range(0.2, 1.0),
            rng.range(-1.0, 1.0),
        );
        for (i, o) in scene.objects.iter_mut().enumerate() {
            o.material.ht_pattern_angle = loop {
                let a = rng.range(-3.1, 3.1);
                if i == 2 || trig_agrees(a) == (i == 0) {
                    break a;
                }
            };
        }
        let stats = Mutex::new(Agreement::default());
        let fragment = |cx: &ToonContext<'_>, v: ToonVaryingsLanes| -> Vec4x4 {
            let want = toon_fragment(cx, v);
            let got = emulated.shade(cx, v);
            let exact =
                !effects.contains(Effects::HALFTONE) || trig_agrees(cx.material.ht_pattern_angle);
            let mut s = stats.lock().unwrap();
            for l in 0..4 {
                let (a, b) = (want.lane(l), got.lane(l));
                s.lanes += 1;
                s.bytes_differing += usize::from(encode_unorm8(a) != encode_unorm8(b));
                let worst = (0..4).map(|c| ulps(a[c], b[c])).max().unwrap_or(0);
                if exact {
                    s.exact_lanes += 1;
                    s.exact_max_ulps = s.exact_max_ulps.max(worst);
                } else {
                    s.trig_lanes += 1;
                    let d = (a - b).abs().max_element();
                    s.trig_max_abs = s.trig_max_abs.max(d);
                    s.trig_over_bound += usize::from(d > TRIG_BOUND);
                }
            }
            want
        };
        render_with(&scene, &two_threads(), &fragment).unwrap();
        let s = stats.into_inner().unwrap();
        assert!(s.lanes > 15_000, "{effects}: only {} lanes shaded", s.lanes);
        // Bit for bit but for gamma's `pow`, the last operation (≤ 1 ULP, see above).
        let allowed = u32::from(effects.contains(Effects::GAMMA));
        assert!(
            s.exact_max_ulps <= allowed,
            "{effects}: {} ULP apart where at most {allowed} is expected: {s:?}",
            s.exact_max_ulps
        );
        if effects.contains(Effects::HALFTONE) {
            assert!(
                s.trig_lanes > 1000 && s.exact_lanes > 1000,
                "{effects}: {s:?}"
            );
            // The rotation's `sin`/`cos` differ by one ULP (2^-24); through the cell
            // phase that moves a dot by a few 2^-24 of the screen, and its coverage
            // `smoothstep(dist ± w, radius)` by that over the edge width w, a pixel's
            // change of distance (~2^-9 here). That bounds colours by ~2^-12 wherever w
            // is at least a tenth of that; w shrinks to 0 where the distance's gradient
            // runs along the diagonal (`ddx - ddy` cancels), so a few lanes may exceed.
            assert!(
                s.trig_over_bound * 1000 <= s.trig_lanes,
                "{effects}: {} of {} lanes over {TRIG_BOUND}: {s:?}",
                s.trig_over_bound,
                s.trig_lanes
            );
        }
        assert!(
            s.bytes_differing * 1000 <= s.lanes,
            "{effects}: {} of {} lanes' 8-bit colours differ",
            s.bytes_differing,
            s.lanes
        );
    }
}

/// See `f32_emulation_of_toon_fs_matches_the_quad_twin_for_every_feature_set`.
const TRIG_BOUND: f32 = 1.0 / 4096.0;

/// One shading function checked at F32 against its quad twin (`quad`, per lane) and its
/// scalar form (`scalar` of one lane's arguments, run by the emulator on a quad of four
/// copies), within `tolerance(lane arguments, expected, got)`.
struct Check<'a> {
    name: &'static str,
    emulator: Emulator,
    bindings: Bindings<'a>,
}

impl<'a> Check<'a> {
    fn new(name: &'static str, module: naga::Module, bindings: Bindings<'a>) -> Self {
        let emulator = Emulator::new(&module, name, Precision::F32).unwrap();
        Check {
            name,
            emulator,
            bindings,
        }
    }

    fn emulate(&self, args: &[Value]) -> Vec<Quad> {
        self.emulator
            .run_quad(&self.bindings, args)
            .unwrap()
            .unwrap()
            .components()
    }

    /// Compares the emulation of `args` with `quad` (per component, per lane) and of
    /// each lane's splat with `scalar(lane)`.
    fn compare(
        &self,
        args: &[Value],
        quad: &[[f32; 4]],
        scalar: impl Fn(usize) -> Vec<f32>,
        within: impl Fn(f32, f32) -> bool,
    ) {
        let got = self.emulate(args);
        assert_eq!(got.len(), quad.len(), "{}", self.name);
        for (c, (g, w)) in got.iter().zip(quad).enumerate() {
            for l in 0..4 {
                assert!(
                    within(w[l], g[l] as f32),
                    "{}: component {c}, lane {l}: quad twin {} vs emulated {} for {args:?}",
                    self.name,
                    w[l],
                    g[l]
                );
            }
        }
        for l in 0..4 {
            let splat: Vec<Value> = args.iter().map(|a| lane_splat(a, l)).collect();
            let got = self.emulate(&splat);
            let want = scalar(l);
            for (c, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(
                    within(*w, g[0] as f32),
                    "{}: component {c}, lane {l}: scalar {w} vs emulated {} for {args:?}",
                    self.name,
                    g[0]
                );
            }
        }
    }
}

/// Lane `l` of `v` in all four lanes.
fn lane_splat(v: &Value, l: usize) -> Value {
    match v {
        Value::Scalar(x) => Value::Scalar([x[l]; 4]),
        Value::Vector(c) => Value::Vector(c.iter().map(|x| [x[l]; 4]).collect()),
        Value::Matrix(m) => Value::Matrix(
            m.iter()
                .map(|c| c.iter().map(|x| [x[l]; 4]).collect())
                .collect(),
        ),
        Value::Struct(m) => Value::Struct(m.iter().map(|x| lane_splat(x, l)).collect()),
    }
}

fn f32_lanes(x: F32x4) -> [f32; 4] {
    x.0
}

fn exact(a: f32, b: f32) -> bool {
    ulps(a, b) == 0
}

fn one_ulp(a: f32, b: f32) -> bool {
    ulps(a, b) <= 1
}

/// A quad of screen positions around `base`, one pixel of a `size`-pixel screen apart.
fn pixel_quad(base: Vec2, size: f32) -> Vec2x4 {
    let d = 1.0 / size;
    Vec2x4::from([
        base,
        base + Vec2::new(d, 0.0),
        base + Vec2::new(0.0, d),
        base + Vec2::new(d, d),
    ])
}

#[test]
fn every_shading_function_matches_its_cpu_forms_at_f32() {
    let mut rng = Rng::new(11);
    let mut checked = Vec::new();
    let ramp = Texture2d::from_fn(8, 1, ColorSpace::Linear, |x, _| {
        let v = [20u8, 60, 61, 128, 129, 200, 230, 255][x as usize];
        [v, 255 - v, v / 2, 255]
    })
    .unwrap();
    let nearest = Sampler::nearest_clamp();
    let none = Bindings::new();
    let ramp_bindings = Bindings::new()
        .texture_argument(0, &ramp)
        .sampler_argument(1, nearest);
    let quads = 400;

    let c = Check::new("halftone", shading::halftone::module(), none);
    for _ in 0..quads {
        let (rate, size) = (rng.range(10.0, 120.0), rng.range(0.0, 1.2));
        let uv = pixel_quad(
            Vec2::new(rng.range(0.0, 1.0), rng.range(0.0, 1.0)),
            rng.range(200.0, 2000.0),
        );
        let q = shading::halftone::quad(rate, size, uv);
        c.compare(
            &[rate.into(), size.into(), uv.into()],
            &[f32_lanes(q)],
            |l| vec![shading::halftone(rate, size, uv.lane(l))],
            exact,
        );
    }
    checked.push(c.name);

    let c = Check::new("rotate_uv", shading::rotate_uv::module(), none);
    for _ in 0..quads {
        let uv = Vec2x4 {
            x: rng.lanes(-0.2, 1.2),
            y: rng.lanes(-0.2, 1.2),
        };
        let angle = rng.range(-3.2, 3.2);
        let q = shading::rotate_uv::quad(uv, angle);
        // `c` and `s` each at most 2^-24 apart (1 ULP below 1); the result moves by
        // |p.x| + |p.y| times that, plus one ULP of each of its three roundings.
        let bound = |a: f32, b: f32| {
            let slack = 1.5 * 2f32.powi(-23) + 3.0 * f32::EPSILON * a.abs().max(1.0);
            (a - b).abs() <= slack
        };
        c.compare(
            &[uv.into(), angle.into()],
            &[f32_lanes(q.x), f32_lanes(q.y)],
            |l| shading::rotate_uv(uv.lane(l), angle).to_array().to_vec(),
            bound,
        );
    }
    checked.push(c.name);

    for (name, module, paper) in [
        (
            "softlight_channel",
            shading::softlight_channel::module(),
            false,
        ),
        (
            "softlight_channel",
            shading::paper::softlight_channel::module(),
            true,
        ),
    ] {
        let c = Check::new(name, module, none);
        for _ in 0..quads {
            let (blend, base) = (rng.lanes(0.0, 1.0), rng.lanes(0.0, 1.0));
            let (q, f): (F32x4, fn(f32, f32) -> f32) = if paper {
                (
                    shading::paper::softlight_channel::quad(blend, base),
                    shading::paper::softlight_channel,
                )
            } else {
                (
                    shading::softlight_channel::quad(blend, base),
                    shading::softlight_channel,
                )
            };
            c.compare(
                &[blend.into(), base.into()],
                &[q.0],
                |l| vec![f(blend.0[l], base.0[l])],
                exact,
            );
        }
        checked.push(if paper {
            "paper::softlight_channel"
        } else {
            name
        });
    }

    for (name, module, paper) in [
        ("softlight", shading::softlight::module(), false),
        ("softlight", shading::paper::softlight::module(), true),
    ] {
        let c = Check::new(name, module, none);
        for _ in 0..quads {
            let v3 = |rng: &mut Rng| Vec3x4 {
                x: rng.lanes(0.0, 1.0),
                y: rng.lanes(0.0, 1.0),
                z: rng.lanes(0.0, 1.0),
            };
            let (blend, base) = (v3(&mut rng), v3(&mut rng));
            let (q, f): (Vec3x4, fn(Vec3, Vec3) -> Vec3) = if paper {
                (
                    shading::paper::softlight::quad(blend, base),
                    shading::paper::softlight,
                )
            } else {
                (shading::softlight::quad(blend, base), shading::softlight)
            };
            c.compare(
                &[blend.into(), base.into()],
                &[q.x.0, q.y.0, q.z.0],
                |l| f(blend.lane(l), base.lane(l)).to_array().to_vec(),
                exact,
            );
        }
        checked.push(if paper { "paper::softlight" } else { name });
    }

    for (name, module, level) in [
        ("ramp_sample", shading::ramp_sample::module(), false),
        (
            "ramp_sample_level",
            shading::ramp_sample_level::module(),
            true,
        ),
    ] {
        let c = Check::new(name, module, ramp_bindings);
        for _ in 0..quads {
            let n = rng.lanes(-0.2, 1.2);
            type Ramp = fn(&Texture2d, &Sampler, f32) -> f32;
            let (q, f): (F32x4, Ramp) = if level {
                (
                    shading::ramp_sample_level::quad(&ramp, &nearest, n),
                    shading::ramp_sample_level,
                )
            } else {
                (
                    shading::ramp_sample::quad(&ramp, &nearest, n),
                    shading::ramp_sample,
                )
            };
            c.compare(
                &[n.into()],
                &[q.0],
                |l| vec![f(&ramp, &nearest, n.0[l])],
                exact,
            );
        }
        checked.push(name);
    }

    let c = Check::new("outline_width", shading::outline_width::module(), none);
    for _ in 0..quads {
        let t = rng.lanes(0.0, 1.0);
        let (s, lo, hi) = (
            rng.range(0.0, 0.2),
            rng.range(0.0, 0.02),
            rng.range(0.01, 0.1),
        );
        let q = shading::outline_width::quad(t, s, lo, hi);
        c.compare(
            &[t.into(), s.into(), lo.into(), hi.into()],
            &[q.0],
            |l| vec![shading::outline_width(t.0[l], s, lo, hi)],
            exact,
        );
    }
    checked.push(c.name);

    let c = Check::new("camera_fade", shading::camera_fade::module(), none);
    for _ in 0..quads {
        let d = rng.lanes(0.0, 20.0);
        let (lo, hi) = (rng.range(2.0, 8.0), rng.range(8.0, 16.0));
        let q = shading::camera_fade::quad(d, lo, hi);
        c.compare(
            &[d.into(), lo.into(), hi.into()],
            &[q.0],
            |l| vec![shading::camera_fade(d.0[l], lo, hi)],
            exact,
        );
    }
    checked.push(c.name);

    let c = Check::new("gamma_convert", shading::gamma_convert::module(), none);
    for _ in 0..quads {
        let v = Vec3x4 {
            x: rng.lanes(0.0, 1.5),
            y: rng.lanes(0.0, 1.0),
            z: rng.lanes(0.0, 0.01),
        };
        let q = shading::gamma_convert::quad(v);
        c.compare(
            &[v.into()],
            &[q.x.0, q.y.0, q.z.0],
            |l| shading::gamma_convert(v.lane(l)).to_array().to_vec(),
            one_ulp,
        );
    }
    checked.push(c.name);

    // The other anti-aliasing forms and display curves (`shading::variants`).
    use crate::shading::variants as sv;
    let mut variants_checked: Vec<&str> = Vec::new();
    type ScreenHalftone = fn(Vec4x4, f32, f32, f32) -> F32x4;
    type ScreenHalftoneScalar = fn(Vec4, f32, f32, f32) -> f32;
    // The default `screen_halftone` and the other anti-aliasing forms, all with its
    // signature.
    let forms: [(
        &'static str,
        naga::Module,
        ScreenHalftone,
        ScreenHalftoneScalar,
    ); 7] = [
        (
            "screen_halftone",
            shading::screen_halftone::module(),
            |s, a, r, d| shading::screen_halftone::quad(s, a, r, d),
            shading::screen_halftone,
        ),
        (
            "screen_halftone_step",
            sv::screen_halftone_step::module(),
            |s, a, r, d| sv::screen_halftone_step::quad(s, a, r, d),
            sv::screen_halftone_step,
        ),
        (
            "screen_halftone_fwidth",
            sv::screen_halftone_fwidth::module(),
            |s, a, r, d| sv::screen_halftone_fwidth::quad(s, a, r, d),
            sv::screen_halftone_fwidth,
        ),
        (
            "screen_halftone_difference",
            sv::screen_halftone_difference::module(),
            |s, a, r, d| sv::screen_halftone_difference::quad(s, a, r, d),
            sv::screen_halftone_difference,
        ),
        (
            "screen_halftone_gradient",
            sv::screen_halftone_gradient::module(),
            |s, a, r, d| sv::screen_halftone_gradient::quad(s, a, r, d),
            sv::screen_halftone_gradient,
        ),
        (
            "screen_halftone_4x",
            sv::screen_halftone_4x::module(),
            |s, a, r, d| sv::screen_halftone_4x::quad(s, a, r, d),
            sv::screen_halftone_4x,
        ),
        (
            "screen_halftone_16x",
            sv::screen_halftone_16x::module(),
            |s, a, r, d| sv::screen_halftone_16x::quad(s, a, r, d),
            sv::screen_halftone_16x,
        ),
    ];
    for (name, module, quad, scalar) in forms {
        let c = Check::new(name, module, none);
        for _ in 0..quads {
            // Angles where `sin` and `cos` agree: the rest is exact (the angle's own
            // ULP is `rotate_uv`'s business, checked above).
            let angle = loop {
                let a = rng.range(-3.1, 3.1);
                if trig_agrees(a) {
                    break a;
                }
            };
            let (rate, size, w) = (
                rng.range(10.0, 120.0),
                rng.range(0.0, 1.2),
                rng.range(1.0, 20.0),
            );
            let xy = pixel_quad(Vec2::new(rng.range(-w, w), rng.range(-w, w)), 1000.0 / w);
            let screen = Vec4x4 {
                x: xy.x,
                y: xy.y,
                z: F32x4::splat(0.5),
                w: F32x4::splat(w),
            };
            c.compare(
                &[screen.into(), angle.into(), rate.into(), size.into()],
                &[f32_lanes(quad(screen, angle, rate, size))],
                |l| vec![scalar(screen.lane(l), angle, rate, size)],
                exact,
            );
        }
        if name == "screen_halftone" {
            checked.push(name);
        } else {
            variants_checked.push(name);
        }
    }
    // The helpers they share with the default (`halftone_uv`, the cell distance,
    // radius, edge and gate) and the 2x2 mean are inlined into the forms above and the
    // default's, and exercised there.
    variants_checked.push("halftone_step_2x2");
    checked.extend([
        "halftone_uv",
        "halftone_cell_distance",
        "halftone_radius",
        "halftone_edge",
        "halftone_gate",
        // Inlined into `ramp_sample(_level)`, checked above.
        "ramp_coordinate",
    ]);
    for (name, module, curve, curve_quad, within) in [
        (
            "gamma_srgb",
            sv::gamma_srgb::module(),
            sv::gamma_srgb as fn(Vec3) -> Vec3,
            (|v| sv::gamma_srgb::quad(v)) as fn(Vec3x4) -> Vec3x4,
            // `pow` is 1 ULP apart (as `gamma_convert`); times 1.055 and minus 0.055,
            // each rounded: 1.055 ULP of the power, one of the product and one of the
            // result. The power and the product are at most a binade above the result
            // (the curve's pow branch starts at 0.0405, its product at 0.0955), so their
            // ULP is at most twice the result's: 1.055 * 2 + 2 + 1 < 6 ULP of it.
            (|a, b| ulps(a, b) <= 5) as fn(f32, f32) -> bool,
        ),
        (
            "gamma_sqrt",
            sv::gamma_sqrt::module(),
            sv::gamma_sqrt,
            |v| sv::gamma_sqrt::quad(v),
            exact,
        ),
    ] {
        let c = Check::new(name, module, none);
        for _ in 0..quads {
            // Both sides of the sRGB curve's linear toe (0.0031308), and negatives.
            let v = Vec3x4 {
                x: rng.lanes(-0.1, 1.5),
                y: rng.lanes(0.0, 0.01),
                z: rng.lanes(0.0, 1.0),
            };
            let q = curve_quad(v);
            c.compare(
                &[v.into()],
                &[q.x.0, q.y.0, q.z.0],
                |l| curve(v.lane(l)).to_array().to_vec(),
                within,
            );
        }
        variants_checked.push(name);
    }
    variants_checked.push("srgb_encode_channel");

    // Every shading function linked in has a case above.
    for shader in crate::ir::registered_shaders() {
        if let Some(name) = shader.path.strip_prefix("toon_core::shading::") {
            // The chapter's literal forms (`paper::`) are in no program the emulator
            // runs; `tests/tests/numerics.rs` shows where they break on each target.
            if name.starts_with("paper::") {
                continue;
            }
            let covered = match name.strip_prefix("variants::") {
                Some(variant) => variants_checked.contains(&variant),
                None => checked.contains(&name),
            };
            assert!(covered, "no emulation check for `{}`", shader.path);
        }
    }
}

#[test]
fn the_vertex_stage_emulates_bit_for_bit() {
    // Matrix products (column by column, glam's order), uniform matrices and vectors
    // at the IR's offsets (a `mat3x3` in 16-byte columns), a struct result.
    let module = crate::program::toon_module().unwrap();
    let e = Emulator::new(&module, "toon_vs", Precision::F32).unwrap();
    let scene = Scene::default_scene();
    for object in &scene.objects {
        let uniforms = scene.uniforms(object);
        let bytes = uniforms.to_bytes();
        let bindings = Bindings::new().uniform(0, 0, &bytes);
        for chunk in object.mesh.vertices.chunks_exact(4).step_by(7).take(100) {
            let v: [ToonVertex; 4] = [chunk[0], chunk[1], chunk[2], chunk[3]];
            let vec3 = |f: fn(&ToonVertex) -> Vec3| {
                Value::Vector((0..3).map(|c| v.map(|v| f64::from(f(&v)[c]))).collect())
            };
            let uv = Value::Vector((0..2).map(|c| v.map(|v| f64::from(v.uv[c]))).collect());
            let input = Value::Struct(vec![
                vec3(|v| v.position),
                vec3(|v| v.normal),
                uv,
                vec3(|v| v.smooth_normal),
            ]);
            let out = e.run_quad(&bindings, &[input]).unwrap().unwrap();
            for (l, vertex) in v.iter().enumerate() {
                let want: ToonVaryings = toon_vs(*vertex, uniforms);
                let got = out.lane_f32(l);
                let want = [
                    want.clip.to_array().as_slice(),
                    &want.world_position.to_array(),
                    &want.normal.to_array(),
                    &want.uv.to_array(),
                    &want.screen.to_array(),
                ]
                .concat();
                assert_eq!(got, want, "vertex {vertex:?}");
            }
        }
    }
}

#[test]
fn f64_and_f32_differ_by_binary32_rounding() {
    // gamma_convert: pow(c, 1/2.2) from the f32 literal 1/2.2 (rounded once at F32,
    // kept at F64) — the results differ by the final rounding (half an ULP) plus the
    // exponent's rounding (1/2.2 in f32 is off by ≤ 2^-25 relative, moving c^y by
    // |ln c| · y · 2^-25 relative).
    let module = shading::gamma_convert::module();
    let f64e = Emulator::new(&module, "gamma_convert", Precision::F64).unwrap();
    let f32e = Emulator::new(&module, "gamma_convert", Precision::F32).unwrap();
    let mut rng = Rng::new(5);
    let mut largest = 0.0f64;
    for _ in 0..500 {
        let c = Vec3x4 {
            x: rng.lanes(0.001, 1.0),
            y: rng.lanes(0.001, 1.0),
            z: rng.lanes(0.001, 1.0),
        };
        let args = [Value::from(c)];
        let a = f64e
            .run_quad(&Bindings::new(), &args)
            .unwrap()
            .unwrap()
            .components();
        let b = f32e
            .run_quad(&Bindings::new(), &args)
            .unwrap()
            .unwrap()
            .components();
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            for l in 0..4 {
                let input = f64::from([c.x, c.y, c.z][i].0[l]);
                let bound = x[l] * (2f64.powi(-24) + input.ln().abs() * 2f64.powi(-25)) + 1e-300;
                let d = (x[l] - y[l]).abs();
                assert!(
                    d <= bound,
                    "gamma of {input}: {} vs {} ({d:e} > {bound:e})",
                    x[l],
                    y[l]
                );
                assert_eq!(y[l], y[l] as f32 as f64, "F32 results are binary32");
                largest = largest.max(d / x[l]);
            }
        }
    }
    assert!(
        largest > 2f64.powi(-27),
        "F64 keeps more than binary32 ({largest:e})"
    );

    // A whole frame: F64 and F32 colours agree to a few binary32 roundings where no
    // halftone edge amplifies them, and in 8 bits on nearly every lane.
    let reference = emulated_toon_fragment(Precision::F64).unwrap();
    let single = emulated_toon_fragment(Precision::F32).unwrap();
    let scene = scene_for(Effects::ALL.without(Effects::HALFTONE), 256, 144);
    let worst = Mutex::new((0.0f64, 0usize, 0usize));
    let fragment = |cx: &ToonContext<'_>, v: ToonVaryingsLanes| {
        let a = reference.shade_f64(cx, v).unwrap();
        let b = single.shade_f64(cx, v).unwrap();
        let mut w = worst.lock().unwrap();
        for l in 0..4 {
            let la = [a[0][l], a[1][l], a[2][l], a[3][l]];
            let lb = [b[0][l], b[1][l], b[2][l], b[3][l]];
            for c in 0..4 {
                w.0 = w.0.max((la[c] - lb[c]).abs());
            }
            let bytes = |x: [f64; 4]| encode_unorm8(Vec4::from_array(x.map(|x| x as f32)));
            w.1 += usize::from(bytes(la) != bytes(lb));
            w.2 += 1;
        }
        single.shade(cx, v)
    };
    render_with(&scene, &two_threads(), &fragment).unwrap();
    let (max, bytes, lanes) = worst.into_inner().unwrap();
    // About twenty roundings stand between a texel and the colour, each ≤ 2^-24
    // relative on values ≤ 2, and pow(x, 1/2.2) shrinks relative errors: 2^-18 is
    // comfortably above their sum and far below an 8-bit step.
    assert!(max <= 2f64.powi(-18), "F64 and F32 colours {max:e} apart");
    assert!(max > 0.0, "F64 and F32 should not be identical");
    assert!(
        bytes * 200 <= lanes,
        "{bytes} of {lanes} lanes differ in 8 bits"
    );
}

fn wgsl(source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source).unwrap()
}

#[test]
fn f16_overflows_past_65504_and_rounds_to_binary16() {
    let module = wgsl(
        "fn len(v: vec3<f32>) -> f32 { return length(v); }
         fn third(x: f32) -> f32 { return 1.0 / x; }
         fn tiny(x: f32) -> f32 { return x * 0.001; }",
    );
    let run = |f: &str, p: Precision, arg: Value| {
        let e = Emulator::new(&module, f, p).unwrap();
        e.run_quad(&Bindings::new(), &[arg])
            .unwrap()
            .unwrap()
            .as_scalar()
            .unwrap()[0]
    };
    // 200² + 200² = 80000 is past binary16's largest value, 65504.
    let v = Value::from(Vec3::new(200.0, 200.0, 0.0));
    assert_eq!(run("len", Precision::F16, v.clone()), f64::INFINITY);
    assert!((run("len", Precision::F64, v.clone()) - 200.0 * 2f64.sqrt()).abs() < 1e-12);
    assert_eq!(run("len", Precision::F32, v), f64::from((80000f32).sqrt()));
    // 1/3 in binary16 is 0x3555 = 0.333251953125.
    let third = run("third", Precision::F16, Value::from(3.0));
    assert_eq!(third, half::f16::from_bits(0x3555).to_f64());
    assert_eq!(third, half::f16::from_f64(1.0 / 3.0).to_f64());
    assert_eq!(
        run("third", Precision::F32, Value::from(3.0)),
        f64::from(1.0f32 / 3.0)
    );
    assert_eq!(run("third", Precision::F64, Value::from(3.0)), 1.0 / 3.0);
    // Inputs are rounded on entry, and small results become binary16 subnormals: 0.01 *
    // 0.001 (literal rounded to binary16 too) is below 2^-14.
    let x = half::f16::from_f64(0.01).to_f64();
    let k = half::f16::from_f64(0.001).to_f64();
    let tiny = run("tiny", Precision::F16, Value::from(0.01));
    assert!(tiny < 2f64.powi(-14) && tiny > 0.0);
    assert_eq!(tiny, half::f16::from_f64(x * k).to_f64());
    assert_eq!(
        tiny % 2f64.powi(-24),
        0.0,
        "a multiple of the least subnormal"
    );
}

#[test]
fn mediump_keeps_the_halftone_phase_at_binary32_and_rounds_the_rest_to_binary16() {
    let module = toon_fs::try_module_for(Effects::ALL, Default::default()).unwrap();
    let highp = crate::ir::highp_functions(&module);
    let highp: Vec<&str> = highp.iter().map(String::as_str).collect();
    let emulator =
        |f: &str, p: Precision| Emulator::with_highp_functions(&module, f, p, &highp).unwrap();
    let mut rng = Rng::new(13);
    // The highp functions: mediump computes them exactly as F32 does (their inputs
    // here are binary32 values, as the highp varyings are), while F16 misplaces the
    // dots: at 80 cells per screen the phase needs more than 11 bits.
    let (medium, single, half_) = (
        emulator("pattern", Precision::Mediump),
        emulator("pattern", Precision::F32),
        emulator("pattern", Precision::F16),
    );
    let mut f16_off = 0;
    for _ in 0..300 {
        let w = rng.range(2.0, 10.0);
        let xy = pixel_quad(Vec2::new(rng.range(-w, w), rng.range(-w, w)), 1080.0 / w);
        let screen = Vec4x4 {
            x: xy.x,
            y: xy.y,
            z: F32x4::splat(0.5),
            w: F32x4::splat(w),
        };
        let args = [
            Value::from(screen),
            Value::from(0.785f32),
            Value::from(80.0f32),
            Value::from(rng.range(0.2, 1.0)),
        ];
        let m = medium.run_quad(&Bindings::new(), &args).unwrap().unwrap();
        let s = single.run_quad(&Bindings::new(), &args).unwrap().unwrap();
        let h = half_.run_quad(&Bindings::new(), &args).unwrap().unwrap();
        assert_eq!(m, s, "mediump keeps the halftone pattern highp");
        let (s, h) = (s.as_scalar().unwrap(), h.as_scalar().unwrap());
        f16_off += (0..4).filter(|&l| (s[l] - h[l]).abs() > 0.25).count();
    }
    assert!(
        f16_off * 50 > 300 * 4,
        "half precision should misplace the dots ({f16_off} lanes off)"
    );

    // A mediump function computes as F16 does: every operation rounded to binary16.
    for (f, args) in [
        (
            "softlight_over",
            vec![
                Value::from(Vec3::new(0.3, 0.61, 0.9)),
                Value::from(Vec3x4 {
                    x: rng.lanes(0.0, 1.0),
                    y: rng.lanes(0.0, 1.0),
                    z: rng.lanes(0.0, 1.0),
                }),
            ],
        ),
        ("display", vec![Value::from(Vec3::new(0.2, 0.5, 0.9))]),
    ] {
        let m = emulator(f, Precision::Mediump)
            .run_quad(&Bindings::new(), &args)
            .unwrap();
        let h = emulator(f, Precision::F16)
            .run_quad(&Bindings::new(), &args)
            .unwrap();
        let s = emulator(f, Precision::F32)
            .run_quad(&Bindings::new(), &args)
            .unwrap();
        assert_eq!(m, h, "{f}: mediump is binary16");
        assert_ne!(m, s, "{f}: and not binary32");
        for c in m.unwrap().components() {
            assert!(
                c.iter().all(|&x| half::f16::from_f64(x).to_f64() == x),
                "{f}: {c:?} are binary16 values"
            );
        }
    }

    // The whole stage: the highp varyings and the inline `v.normal` operations stay
    // binary32, the temporaries of `main` become binary16 (GLSL ES rules, see the
    // module documentation). So mediump differs from F32 by binary16 roundings of
    // colours (2^-11 relative), not by misplaced dots as F16 does.
    let frag = |p| emulated_toon_fragment(p).unwrap();
    let (medium, single, half_) = (
        frag(Precision::Mediump),
        frag(Precision::F32),
        frag(Precision::F16),
    );
    let scene = scene_for(Effects::ALL, 640, 360);
    let counts = Mutex::new([0usize; 3]);
    let fragment = |cx: &ToonContext<'_>, v: ToonVaryingsLanes| {
        let s = single.shade(cx, v);
        let m = medium.shade(cx, v);
        let h = half_.shade(cx, v);
        let mut n = counts.lock().unwrap();
        for l in 0..4 {
            // A colour step of 8/255 or more: a dot moved, not a rounding.
            let far = |a: Vec4, b: Vec4| (a - b).abs().max_element() > 8.0 / 255.0;
            n[0] += usize::from(far(m.lane(l), s.lane(l)));
            n[1] += usize::from(far(h.lane(l), s.lane(l)));
            n[2] += 1;
        }
        s
    };
    render_with(&scene, &two_threads(), &fragment).unwrap();
    let [medium_far, half_far, lanes] = counts.into_inner().unwrap();
    // The dots cover a few percent of this frame.
    assert!(
        half_far * 200 > lanes,
        "F16 moves dots: {half_far} of {lanes}"
    );
    assert!(
        medium_far * 20 <= half_far,
        "mediump keeps them: {medium_far} vs F16's {half_far} of {lanes}"
    );
}

#[test]
fn unsupported_constructs_are_errors_that_name_them() {
    let module = wgsl(
        "fn pick(x: i32) -> f32 {
             switch x { case 0: { return 1.0; } default: { return 2.0; } }
         }
         @group(0) @binding(0) var t: texture_2d<f32>;
         fn texel() -> vec4<f32> { return textureLoad(t, vec2<i32>(0, 0), 0); }
         fn ok(x: f32) -> f32 { return x; }",
    );
    let err = Emulator::new(&module, "pick", Precision::F32).unwrap_err();
    assert!(
        matches!(&err, EmulateError::Unsupported { function, construct } if function == "pick" && construct.contains("switch")),
        "{err}"
    );
    let err = Emulator::new(&module, "texel", Precision::F32).unwrap_err();
    assert!(
        err.to_string().contains("`texel`") && err.to_string().contains("ImageLoad"),
        "{err}"
    );
    let err = Emulator::new(&module, "absent", Precision::F32).unwrap_err();
    assert!(
        err.to_string().contains("absent") && err.to_string().contains("ok"),
        "{err}"
    );
    // Arguments and bindings that do not fit are errors too.
    let ok = Emulator::new(&module, "ok", Precision::F32).unwrap();
    assert!(matches!(
        ok.run_quad(&Bindings::new(), &[]),
        Err(EmulateError::Arguments { .. })
    ));
    assert!(ok
        .run_quad(&Bindings::new(), &[Value::from(Vec2::ONE)])
        .is_err());
    let toon = emulated_toon_fragment(Precision::F32).unwrap();
    let e = toon.emulator(Effects::ALL);
    let err = e
        .run_flat(
            &mut Scratch::new(),
            &Bindings::new(),
            &[[0.0; 4]; 16],
            &mut [[0.0; 4]; 4],
        )
        .unwrap_err();
    assert!(matches!(err, EmulateError::Binding { .. }), "{err}");
    let short = [0u8; 16];
    let texel = Texture2d::from_fn(1, 1, ColorSpace::Linear, |_, _| [0; 4]).unwrap();
    let mut bindings = Bindings::new().uniform(0, 0, &short).uniform(0, 1, &short);
    for b in 2..5 {
        bindings = bindings.texture(0, b, &texel);
    }
    let bindings =
        bindings
            .sampler(0, 6, Sampler::linear_repeat())
            .sampler(0, 7, Sampler::nearest_clamp());
    let err = e
        .run_flat(
            &mut Scratch::new(),
            &bindings,
            &[[0.0; 4]; 16],
            &mut [[0.0; 4]; 4],
        )
        .unwrap_err();
    assert!(err.to_string().contains("bytes"), "{err}");
}

/// Divergent control flow: an early return inside a loop and after it, taken by some
/// lanes only, with a `let mut` accumulated under the mask.
#[shader]
fn branchy(x: f32, n: i32) -> f32 {
    let mut acc = 0.0;
    for i in 0..6 {
        if i >= n {
            return acc + 100.0;
        }
        acc += x * (i as f32);
    }
    if x > 0.5 {
        return acc * 2.0;
    }
    acc - 1.0
}

#[test]
fn divergent_branches_loops_and_early_returns_run_masked() {
    let module = branchy::module();
    let mut rng = Rng::new(17);
    // The same body in f64, for the F64 emulation.
    let branchy64 = |x: f64, n: i32| {
        let mut acc = 0.0;
        for i in 0..6 {
            if i >= n {
                return acc + 100.0;
            }
            acc += x * f64::from(i);
        }
        if x > 0.5 {
            return acc * 2.0;
        }
        acc - 1.0
    };
    let single = Emulator::new(&module, "branchy", Precision::F32).unwrap();
    let double = Emulator::new(&module, "branchy", Precision::F64).unwrap();
    for _ in 0..200 {
        let x = rng.lanes(0.0, 1.0);
        let n = I32xN([(); 4].map(|_| (rng.next() * 9.0) as i32));
        let args = [x.into(), n.into()];
        let got = single.run_quad(&Bindings::new(), &args).unwrap().unwrap();
        let got64 = double.run_quad(&Bindings::new(), &args).unwrap().unwrap();
        let want: [f32; 4] = branchy::quad(x, n).into();
        for l in 0..4 {
            assert_eq!(want[l], branchy(x.0[l], n.0[l]));
            assert_eq!(
                got.as_scalar().unwrap()[l] as f32,
                want[l],
                "lane {l} of {x:?}, {n:?}"
            );
            assert_eq!(
                got64.as_scalar().unwrap()[l],
                branchy64(f64::from(x.0[l]), n.0[l])
            );
        }
    }
}

#[test]
fn the_emulated_fragment_stage_renders_on_two_threads() {
    let scene = Scene::default_scene().with_resolution(320, 180).unwrap();
    let options = SimOptions {
        outline: true,
        threads: Some(2),
        ..SimOptions::default()
    };
    let native = render(&scene, &options).unwrap();
    for p in [Precision::F32, Precision::F64] {
        let toon = emulated_toon_fragment(p).unwrap();
        let image = render_with(&scene, &options, &toon.as_fragment()).unwrap();
        let differing = native
            .pixels()
            .zip(image.pixels())
            .filter(|(a, b)| a != b)
            .count();
        let worst = native
            .pixels()
            .zip(image.pixels())
            .flat_map(|(a, b)| (0..4).map(move |c| a.0[c].abs_diff(b.0[c])))
            .max()
            .unwrap_or(0);
        // F32: bit for bit but pow's last ULP; F64: within a step where a colour sits on
        // an 8-bit rounding boundary.
        assert!(
            worst <= 1 && differing * 1000 <= native.len() / 4,
            "{p:?}: {differing} pixels, worst {worst}"
        );
    }
    // Uniform bytes as the GPU gets them decode to what the CPU forms read.
    assert_eq!(
        SceneUniforms::LAYOUT.size as usize,
        scene.uniforms(&scene.objects[0]).to_bytes().len()
    );
    assert_eq!(
        Material::LAYOUT.size as usize,
        Material::default().to_bytes().len()
    );
}

#[test]
fn a_variant_with_cut_down_uniform_blocks_reads_its_repacked_bytes() {
    // `program_for` cuts the blocks to the members the passes read; the host repacks
    // the full bytes (`prune::Repack`), and the emulator reads the cut layout's offsets.
    use crate::ir::prune::Repack;
    let effects = Effects::ALL
        .without(Effects::OUTLINE)
        .without(Effects::EMISSION);
    let passes = crate::program::program_for(effects, "test").unwrap();
    let cut = &passes
        .iter()
        .find(|p| p.name == crate::program::TOON_PASS)
        .unwrap()
        .module;
    let full = crate::program::toon_module_for(effects).unwrap();
    let plan = Repack::plan(&full, cut, 0, 1).expect("the material block is cut");
    let cut_emulator = Emulator::new(cut, "toon_fs", Precision::F32).unwrap();
    let whole = emulated_toon_fragment(Precision::F32).unwrap();
    let scene = scene_for(effects, 160, 90);
    let compared = Mutex::new(0usize);
    let fragment = |cx: &ToonContext<'_>, v: ToonVaryingsLanes| {
        let scene_bytes = cx.uniforms.to_bytes();
        let scene_bytes = match Repack::plan(&full, cut, 0, 0) {
            Some(p) => p.apply(&scene_bytes),
            None => scene_bytes,
        };
        let material = plan.apply(&cx.material.to_bytes());
        let b = Bindings::new()
            .uniform(0, 0, &scene_bytes)
            .uniform(0, 1, &material)
            .texture(0, 2, &cx.maps.diffuse)
            .texture(0, 3, &cx.maps.ramp)
            .sampler(0, 6, cx.linear_sampler)
            .sampler(0, 7, cx.ramp_sampler);
        let input = super::varyings_value(v);
        let got = cut_emulator
            .run_quad(&b, &[input])
            .unwrap()
            .unwrap()
            .components();
        let want = whole.shade_f64(cx, v).unwrap();
        assert_eq!(got, want.to_vec());
        *compared.lock().unwrap() += 1;
        toon_fragment(cx, v)
    };
    render_with(&scene, &two_threads(), &fragment).unwrap();
    assert!(*compared.lock().unwrap() > 500);
}
