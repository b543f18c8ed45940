//! `const` tables indexed in shader code, as ordered dithering and lookup tables are
//! written: `TABLE[i]` with an `i32` or `u32` index (or Rust's `i as usize`), in every
//! form: the function itself, its `quad` and `pair` twins, and its IR on the GPU through
//! `toon_wgpu::eval`. An index past either end reads the last element in every form
//! (WGSL leaves it to the implementation; toon clamps on every target). Table values are
//! exact in f32 and only compared or added to exact values, so the forms agree bit for
//! bit.
//!
//! The GPU side uses `toon_wgpu::test_gpu()`; with `TOON_REQUIRE_GPU=1` a missing
//! adapter fails the test instead of skipping it.

use toon_core::dsl::*;
use toon_wgpu::eval::Evaluator;

mod common;

/// The 4x4 Bayer matrix, thresholds in sixteenths.
const BAYER: [f32; 16] = [
    0.0, 8.0, 2.0, 10.0, 12.0, 4.0, 14.0, 6.0, 3.0, 11.0, 1.0, 9.0, 15.0, 7.0, 13.0, 5.0,
];

/// A palette of colours.
const PALETTE: [Vec3; 3] = [
    Vec3::new(1.0, 0.0, 0.0),
    Vec3::new(0.0, 0.5, 0.0),
    Vec3::new(0.0, 0.0, 0.25),
];

/// Ordered dithering of `v` at pixel `(x, y)`.
#[shader]
pub fn dither(x: i32, y: i32, v: f32) -> f32 {
    let threshold = (BAYER[(((y & 3) * 4) + (x & 3)) as usize] + 0.5) / 16.0;
    step(threshold, v)
}

/// A palette entry by an unclamped index, plus a constant entry.
#[shader]
pub fn palette(i: i32, _y: i32, _v: f32) -> Vec3 {
    PALETTE[i] + PALETTE[2]
}

/// A table read with a `u32` index.
#[shader]
pub fn bayer_u(i: u32) -> f32 {
    BAYER[i]
}

fn inputs() -> Vec<(i32, i32, f32)> {
    let mut out = Vec::new();
    for y in -4i32..12 {
        for x in -4i32..12 {
            out.push((x, y, ((x * 7 + y * 3).rem_euclid(17)) as f32 / 16.0));
        }
    }
    out.extend([
        (i32::MIN, 0, 0.5),
        (i32::MAX, -1, 0.25),
        (3, 1000, 1.0),
        (-1, -1, 0.0),
    ]);
    while !out.len().is_multiple_of(8) {
        out.push((0, 0, 0.0));
    }
    out
}

macro_rules! every_cpu_form {
    ($f:ident) => {{
        let inputs = inputs();
        for chunk in inputs.chunks_exact(8) {
            let scalar: Vec<_> = chunk.iter().map(|&(x, y, v)| $f(x, y, v)).collect();
            let xs: [i32; 8] = core::array::from_fn(|i| chunk[i].0);
            let ys: [i32; 8] = core::array::from_fn(|i| chunk[i].1);
            let vs: [f32; 8] = core::array::from_fn(|i| chunk[i].2);
            let pair: [_; 8] = $f::pair(
                Lanes::<i32, 8>::from(xs),
                Lanes::<i32, 8>::from(ys),
                Lanes::<f32, 8>::from(vs),
            )
            .into();
            assert_eq!(
                pair.to_vec(),
                scalar,
                "{}::pair on {chunk:?}",
                stringify!($f)
            );
            let quad: [_; 4] = $f::quad(
                Lanes::<i32>::from([xs[0], xs[1], xs[2], xs[3]]),
                Lanes::<i32>::from([ys[0], ys[1], ys[2], ys[3]]),
                Lanes::<f32>::from([vs[0], vs[1], vs[2], vs[3]]),
            )
            .into();
            assert_eq!(quad.to_vec(), scalar[..4], "{}::quad", stringify!($f));
        }
    }};
}

#[test]
fn tables_read_the_same_entries_in_every_cpu_form() {
    assert_eq!(dither(0, 0, 0.05), 1.0, "threshold 0.5/16");
    assert_eq!(dither(1, 0, 0.5), 0.0, "threshold 8.5/16");
    assert_eq!(palette(1, 0, 0.0), Vec3::new(0.0, 0.5, 0.25));
    assert_eq!(
        palette(7, 0, 0.0),
        PALETTE[2] + PALETTE[2],
        "past the end: the last"
    );
    assert_eq!(palette(-1, 0, 0.0), PALETTE[2] + PALETTE[2], "-1: the last");
    assert_eq!(bayer_u(u32::MAX), 5.0);
    every_cpu_form!(dither);
    every_cpu_form!(palette);
}

#[test]
fn the_gpu_reads_the_same_entries() {
    let Some(gpu) = toon_wgpu::test_gpu() else {
        return;
    };
    let eval = Evaluator::new(gpu);
    let inputs = inputs();
    let dithered: Vec<f32> = eval.run(dither::ir, &inputs).expect("runs");
    let colours: Vec<Vec3> = eval.run(palette::ir, &inputs).expect("runs");
    for ((&(x, y, v), d), c) in inputs.iter().zip(dithered).zip(colours) {
        assert_eq!(d, dither(x, y, v), "dither({x}, {y}, {v})");
        assert_eq!(c, palette(x, y, v), "palette({x})");
    }
    let indices: Vec<(u32,)> = vec![(0,), (5,), (15,), (16,), (1000,), (u32::MAX,)];
    let read: Vec<f32> = eval.run(bayer_u::ir, &indices).expect("runs");
    for (&(i,), r) in indices.iter().zip(read) {
        assert_eq!(r, bayer_u(i), "bayer_u({i})");
    }
}

#[shader]
pub fn past_the_end() -> f32 {
    BAYER[16]
}

#[test]
fn a_constant_index_past_the_end_is_an_error_at_its_line() {
    let err = past_the_end::try_module()
        .expect_err("index 16 of 16")
        .to_string();
    assert!(
        err.contains("index 16 is outside this array of 16"),
        "{err}"
    );
    assert!(err.contains("tables.rs"), "{err}");
}

#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct DitherVaryings {
    #[builtin(position)]
    pub clip: Vec4,
    #[location(0)]
    pub shade: f32,
}

#[shader(vertex)]
pub fn dither_vs(#[location(0)] position: Vec3) -> DitherVaryings {
    DitherVaryings {
        clip: position.extend(1.0),
        shade: position.x * 0.5 + 0.5,
    }
}

#[shader(fragment)]
pub fn dither_fs(v: DitherVaryings) -> Vec4 {
    let x = v.clip.x as i32;
    let y = v.clip.y as i32;
    let on = dither(x, y, v.shade);
    vec4(on, on, on, 1.0) * PALETTE[(x & 1) as usize].extend(1.0)
}

#[test]
fn every_target_takes_a_table() {
    let mut mb = toon_core::ir::ModuleBuilder::new();
    dither_vs::ir(&mut mb);
    dither_fs::ir(&mut mb);
    let module = mb.finish().expect("the module validates");
    let pass = toon_core::export::PassModule {
        name: "dither".into(),
        module,
        variant: "tables".into(),
        source_functions: vec!["dither".into()],
        ..Default::default()
    };
    // glslang on every GLSL option set, spirv-val, WGSL parsed back, HLSL and MSL.
    let glsl_dirs = common::check_every_target("tables", &[pass]);
    let glsl = std::fs::read_to_string(glsl_dirs[0].join("dither.frag")).expect("written");
    assert!(
        glsl.contains("float[16]"),
        "the table is a GLSL array:\n{glsl}"
    );
}
