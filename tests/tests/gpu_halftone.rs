//! The first end-to-end proof: a full-screen `halftone` drawn by wgpu on the GPU from
//! the naga module the DSL builds (`ShaderSource::Naga`), against the quad twin of the
//! same functions on the CPU, pixel by pixel.

use toon_core::dsl::*;
use toon_core::shading::{halftone, rotate_uv};
use toon_wgpu::gpu::{test_gpu, Binding, DrawDesc};

#[derive(Uniform, Clone, Copy, Debug, PartialEq)]
pub struct HalftoneParams {
    pub resolution: Vec2,
    pub repeat_rate: f32,
    pub angle: f32,
    pub dot_scale: f32,
}

/// A triangle covering the screen, from the vertex index alone.
#[shader(vertex)]
pub fn fullscreen_vs(#[builtin(vertex_index)] index: u32) -> Vec4 {
    let x = if index == 1 { 3.0 } else { -1.0 };
    let y = if index == 2 { 3.0 } else { -1.0 };
    vec4(x, y, 0.0, 1.0)
}

/// The halftone pattern over the screen, dots growing from left to right.
#[shader(fragment)]
pub fn halftone_fs(
    #[builtin(position)] frag: Vec4,
    #[uniform(binding = 0)] params: HalftoneParams,
) -> Vec4 {
    let uv = frag.xy() / params.resolution;
    let dot_size = uv.x * params.dot_scale;
    let h = halftone(params.repeat_rate, dot_size, rotate_uv(uv, params.angle));
    vec4(h, h, h, 1.0)
}

/// What an `Rgba8Unorm` target stores for a shader output (round to nearest).
fn unorm8(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

#[test]
fn full_screen_halftone_on_the_gpu_matches_the_cpu_quad_twin() {
    let Some(gpu) = test_gpu() else { return };
    let (width, height) = (256u32, 192u32);
    let params = HalftoneParams {
        resolution: Vec2::new(width as f32, height as f32),
        repeat_rate: 12.0,
        angle: 0.4,
        dot_scale: 1.0,
    };
    let mut mb = toon_core::ir::ModuleBuilder::new();
    fullscreen_vs::ir(&mut mb);
    halftone_fs::ir(&mut mb);
    let module = mb
        .finish()
        .expect("the full-screen halftone module validates");
    let desc = DrawDesc::new(&module, "fullscreen_vs", "halftone_fs", width, height).bind(
        0,
        0,
        Binding::Uniform(params.to_bytes()),
    );
    let gpu_image = gpu.draw(&desc).expect("draw").image;

    // The CPU: one quad twin call per 2x2 block, lanes at the four pixel centres in the
    // GPU's lane order (upper-left, upper-right, lower-left, lower-right).
    let mut histogram = [0usize; 256];
    let mut worst = (0u8, 0u32, 0u32);
    for qy in (0..height).step_by(2) {
        for qx in (0..width).step_by(2) {
            let centres = [(0, 0), (1, 0), (0, 1), (1, 1)].map(|(dx, dy)| {
                Vec4::new((qx + dx) as f32 + 0.5, (qy + dy) as f32 + 0.5, 0.5, 1.0)
            });
            let out: [Vec4; 4] = halftone_fs::quad(Lanes::<Vec4>::from(centres), params).into();
            for (lane, (dx, dy)) in [(0, 0), (1, 0), (0, 1), (1, 1)].into_iter().enumerate() {
                let (x, y) = (qx + dx, qy + dy);
                let gpu_value = gpu_image.get_pixel(x, y).0[0];
                let diff = gpu_value.abs_diff(unorm8(out[lane].x));
                histogram[diff as usize] += 1;
                if diff > worst.0 {
                    worst = (diff, x, y);
                }
            }
        }
    }
    let total = (width * height) as f64;
    let within_1 = (histogram[0] + histogram[1]) as f64 / total;
    let over_32: usize = histogram[33..].iter().sum();
    println!(
        "halftone {width}x{height} on {}: {:.4}% of pixels within 1/255, {} pixel(s) off by more than 32/255, worst {}/255 at ({}, {})",
        gpu.adapter_info().name,
        within_1 * 100.0,
        over_32,
        worst.0,
        worst.1,
        worst.2
    );
    // Tolerances: 1/255 is the 8-bit quantisation step (a value near a rounding
    // boundary may land on either side after ULP-level differences in `/`, `%` and
    // `length`, which the WGSL/Vulkan bounds allow: 2.5 ULP and a few ULP). Where the
    // chapter's width `length(ddx(dist) - ddy(dist))` is exactly 0 (constant regions,
    // the 45° diagonal through dot centres) `smoothstep(d, d, r)` is a hard step, so a
    // pixel whose radius equals its distance within those ULPs may flip entirely: those
    // are allowed for at most 0.1% of the pixels.
    assert!(
        within_1 >= 0.999,
        "only {:.4}% within 1/255",
        within_1 * 100.0
    );
    assert!(
        (over_32 as f64) <= total * 0.001,
        "{over_32} pixels off by more than 32/255"
    );
    // The pattern is really there: both dots and gaps.
    let lit = gpu_image.pixels().filter(|p| p.0[0] > 200).count() as f64 / total;
    assert!(
        (0.05..0.95).contains(&lit),
        "dots cover {:.1}% of the screen",
        lit * 100.0
    );
}
