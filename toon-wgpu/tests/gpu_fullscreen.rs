//! Full-screen draws of naga modules on the GPU, checked pixel by pixel against the
//! same arithmetic done in Rust.
//!
//! The modules are parsed from WGSL here so that these tests pin the GPU side on its
//! own; what reaches wgpu is the naga IR either way.
//!
//! Every test gets its device from `test_gpu()`: without an adapter the tests return
//! early, unless `TOON_REQUIRE_GPU=1`, in which case they fail.

use toon_core::naga;
use toon_wgpu::gpu::{test_gpu, Binding, DepthTest, DrawDesc, GpuError, Indices, VertexBuffer};

/// How far a stored 8-bit value may be from the exact one, in units of the value
/// (0..=1). Vulkan converts a float to an 8-bit unorm by returning either of the two
/// nearest codes (rounding to nearest is only recommended), so a stored code can be up
/// to, but not including, one code (1/255) away. The shader arithmetic here (a
/// division, a multiply-add, 8-bit texels to float) adds a few ULP, about 1e-6; 1e-5
/// covers it.
const TOLERANCE: f32 = 1.0 / 255.0 + 1e-5;

const FULLSCREEN: &str = r#"
struct Params {
    size: vec2<f32>,
    gain: f32,
    bias: f32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var tex: texture_2d<f32>;
@group(0) @binding(2) var samp: sampler;

// Vertices (-1,-1), (3,-1), (-1,3): one counter-clockwise triangle covering the target.
@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    let x = f32((index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(index & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

@fragment
fn fs_pattern(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = position.xy / params.size;
    // Reaches a quarter past both edges, so clamp-to-edge addressing is exercised.
    let st = uv * 1.5 - vec2<f32>(0.25);
    let texel = textureSample(tex, samp, st);
    return vec4<f32>(
        uv.x,
        clamp(position.y * params.gain + params.bias, 0.0, 1.0),
        texel.r,
        texel.g * uv.y,
    );
}

@fragment
fn fs_texel(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return textureSample(tex, samp, vec2<f32>(0.5));
}
"#;

/// 70 pixels make a row of 280 bytes, which a read-back must pad to 512. Both sides
/// are even, so no pixel centre falls on the texel boundary at st = 0.5 (it is at least
/// 1.5/70 texel away, far more than a sampler's sub-texel precision).
const WIDTH: u32 = 70;
const HEIGHT: u32 = 8;
const GAIN: f32 = 0.15;
const BIAS: f32 = -0.1;

/// The 2x2 texture, rows top to bottom: texel [row][column].
const TEXELS: [[[u8; 4]; 2]; 2] = [
    [[200, 40, 0, 255], [20, 220, 0, 255]],
    [[90, 130, 0, 255], [250, 10, 0, 255]],
];

fn parse(source: &str) -> naga::Module {
    naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)))
}

fn texture_2x2() -> Binding {
    Binding::Texture {
        width: 2,
        height: 2,
        rgba8: TEXELS.iter().flatten().flatten().copied().collect(),
        srgb: false,
    }
}

fn nearest_clamp() -> Binding {
    Binding::Sampler {
        filter: wgpu::FilterMode::Nearest,
        address: wgpu::AddressMode::ClampToEdge,
    }
}

/// What `fs_pattern` computes for the pixel at column `x`, row `y`, whose centre the
/// rasterizer hands over as position.xy = (x + 0.5, y + 0.5).
fn expected_pattern(x: u32, y: u32) -> [f32; 4] {
    let position = [x as f32 + 0.5, y as f32 + 0.5];
    let uv = [position[0] / WIDTH as f32, position[1] / HEIGHT as f32];
    // Nearest filtering with clamp-to-edge: the texel containing st, clamped to the
    // texture.
    let texel_index = |s: f32| ((s * 1.5 - 0.25) * 2.0).floor().clamp(0.0, 1.0) as usize;
    let texel = TEXELS[texel_index(uv[1])][texel_index(uv[0])].map(|c| c as f32 / 255.0);
    [
        uv[0],
        (position[1] * GAIN + BIAS).clamp(0.0, 1.0),
        texel[0],
        texel[1] * uv[1],
    ]
}

/// The largest difference between stored and expected values, in units of the value,
/// and the pixel where it occurs.
fn worst_error(
    image: &image::RgbaImage,
    expected: impl Fn(u32, u32) -> [f32; 4],
) -> (f32, (u32, u32)) {
    let mut worst = (0.0f32, (0, 0));
    for (x, y, pixel) in image.enumerate_pixels() {
        let want = expected(x, y);
        for (channel, &got) in pixel.0.iter().enumerate() {
            let error = (got as f32 / 255.0 - want[channel]).abs();
            if error > worst.0 {
                worst = (error, (x, y));
            }
        }
    }
    worst
}

#[test]
fn fullscreen_pixels_match_position_uniform_and_nearest_clamped_texture() {
    let Some(gpu) = test_gpu() else { return };
    let info = gpu.adapter_info();
    eprintln!(
        "adapter: {} ({:?}, {:?}, driver {} {})",
        info.name, info.backend, info.device_type, info.driver, info.driver_info
    );

    let module = parse(FULLSCREEN);
    let uniform = [WIDTH as f32, HEIGHT as f32, GAIN, BIAS];
    let desc = DrawDesc::new(&module, "vs_fullscreen", "fs_pattern", WIDTH, HEIGHT)
        .bind(
            0,
            0,
            Binding::Uniform(bytemuck::cast_slice(&uniform).to_vec()),
        )
        .bind(0, 1, texture_2x2())
        .bind(0, 2, nearest_clamp());
    let output = gpu.draw(&desc).expect("the full-screen draw succeeds");

    assert_eq!(output.image.dimensions(), (WIDTH, HEIGHT));
    let (error, at) = worst_error(&output.image, expected_pattern);
    eprintln!(
        "worst error {:.3} codes at {at:?}; submit to read-back {:?}",
        error * 255.0,
        output.elapsed
    );
    assert!(
        error <= TOLERANCE,
        "pixel {at:?} is {:?}, expected {:?} (error {} codes)",
        output.image.get_pixel(at.0, at.1).0,
        expected_pattern(at.0, at.1).map(|v| v * 255.0),
        error * 255.0
    );
    assert!(output.elapsed > std::time::Duration::ZERO);
}

/// The sRGB transfer function (IEC 61966-2-1), linear to encoded.
fn srgb_encode(linear: f32) -> f32 {
    if linear <= 0.0031308 {
        linear * 12.92
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// The sRGB transfer function, encoded to linear.
fn srgb_decode(encoded: f32) -> f32 {
    if encoded <= 0.04045 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

#[test]
fn srgb_texture_decodes_and_srgb_target_encodes() {
    let Some(gpu) = test_gpu() else { return };
    let module = parse(FULLSCREEN);
    let texel = [128u8, 64, 200, 77];
    let draw = |format| {
        let desc = DrawDesc {
            format,
            ..DrawDesc::new(&module, "vs_fullscreen", "fs_texel", 4, 4)
        }
        .bind(
            0,
            1,
            Binding::Texture {
                width: 1,
                height: 1,
                rgba8: texel.to_vec(),
                srgb: true,
            },
        )
        .bind(0, 2, nearest_clamp());
        gpu.draw(&desc).expect("the sRGB draw succeeds").image
    };

    // Sampling decodes the colour channels to linear; alpha is stored linearly.
    let linear = texel.map(|c| c as f32 / 255.0);
    let decoded = [
        srgb_decode(linear[0]),
        srgb_decode(linear[1]),
        srgb_decode(linear[2]),
        linear[3],
    ];
    let (error, at) = worst_error(&draw(wgpu::TextureFormat::Rgba8Unorm), |_, _| decoded);
    assert!(
        error <= TOLERANCE,
        "decoded error {} codes at {at:?}",
        error * 255.0
    );

    // Writing to an sRGB target encodes again: the round trip gives back the texel.
    let round_trip = [
        srgb_encode(decoded[0]),
        srgb_encode(decoded[1]),
        srgb_encode(decoded[2]),
        linear[3],
    ];
    let (error, at) = worst_error(&draw(wgpu::TextureFormat::Rgba8UnormSrgb), |_, _| {
        round_trip
    });
    assert!(
        error <= TOLERANCE,
        "round-trip error {} codes at {at:?}",
        error * 255.0
    );
}

const LAYERS: &str = r#"
struct VertexOutput {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
}

// One full-screen triangle per instance, at the instance's depth and colour.
@vertex
fn vs_layer(
    @builtin(vertex_index) index: u32,
    @location(0) depth: f32,
    @location(1) color: vec4<f32>,
) -> VertexOutput {
    let x = f32((index << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(index & 2u) * 2.0 - 1.0;
    return VertexOutput(vec4<f32>(x, y, depth, 1.0), color);
}

@fragment
fn fs_layer(input: VertexOutput) -> @location(0) vec4<f32> {
    return input.color;
}
"#;

const RED: [u8; 4] = [255, 0, 0, 255];
const GREEN: [u8; 4] = [0, 255, 0, 255];

/// Draws a red layer at depth 0.3, then a green one at depth 0.6, as two instances of
/// an indexed full-screen triangle, and returns the colour of the (uniform) result.
fn draw_layers(depth: Option<DepthTest>) -> Option<[u8; 4]> {
    let gpu = test_gpu()?;
    let module = parse(LAYERS);
    // Per instance: depth, then RGBA.
    let instances: [[f32; 5]; 2] = [[0.3, 1.0, 0.0, 0.0, 1.0], [0.6, 0.0, 1.0, 0.0, 1.0]];
    let attributes = wgpu::vertex_attr_array![0 => Float32, 1 => Float32x4];
    let desc = DrawDesc {
        vertex_buffers: vec![VertexBuffer {
            layout: wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<[f32; 5]>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &attributes,
            },
            data: bytemuck::cast_slice(&instances),
        }],
        indices: Some(Indices::U16(&[0, 1, 2])),
        instance_count: 2,
        depth,
        ..DrawDesc::new(&module, "vs_layer", "fs_layer", 8, 8)
    };
    let image = gpu.draw(&desc).expect("the layered draw succeeds").image;
    let first = image.get_pixel(0, 0).0;
    assert!(
        image.pixels().all(|p| p.0 == first),
        "every pixel is covered by both layers"
    );
    Some(first)
}

#[test]
fn without_depth_the_later_layer_wins() {
    if let Some(color) = draw_layers(None) {
        assert_eq!(color, GREEN);
    }
}

#[test]
fn depth_test_less_with_write_keeps_the_nearer_layer() {
    if let Some(color) = draw_layers(Some(DepthTest::default())) {
        assert_eq!(color, RED);
    }
}

#[test]
fn depth_test_without_write_lets_every_layer_that_passes_the_clear_depth_through() {
    let test = DepthTest {
        write: false,
        ..DepthTest::default()
    };
    if let Some(color) = draw_layers(Some(test)) {
        assert_eq!(color, GREEN);
    }
}

#[test]
fn depth_compare_function_and_clear_value_are_honoured() {
    let test = DepthTest {
        write: true,
        compare: wgpu::CompareFunction::Greater,
        clear: 0.0,
    };
    if let Some(color) = draw_layers(Some(test)) {
        assert_eq!(color, GREEN);
    }
}

#[test]
fn culling_the_front_face_of_the_fullscreen_triangle_leaves_the_clear_colour() {
    let Some(gpu) = test_gpu() else { return };
    let module = parse(FULLSCREEN);
    let desc = DrawDesc {
        cull_mode: Some(wgpu::Face::Front),
        clear_color: wgpu::Color::BLUE,
        ..DrawDesc::new(&module, "vs_fullscreen", "fs_texel", 4, 4)
    }
    .bind(0, 1, texture_2x2())
    .bind(0, 2, nearest_clamp());
    let image = gpu.draw(&desc).expect("the culled draw succeeds").image;
    assert!(image.pixels().all(|p| p.0 == [0, 0, 255, 255]));
}

#[test]
fn a_resource_in_a_later_group_leaves_the_groups_before_it_empty() {
    let Some(gpu) = test_gpu() else { return };
    let module = parse(&format!(
        "{}\n{}",
        FULLSCREEN,
        r#"
        @group(2) @binding(3) var<uniform> solid: vec4<f32>;
        @fragment
        fn fs_solid() -> @location(0) vec4<f32> {
            return solid;
        }
        "#
    ));
    let color = [0.25f32, 0.5, 0.75, 1.0];
    let desc = DrawDesc::new(&module, "vs_fullscreen", "fs_solid", 4, 4).bind(
        2,
        3,
        Binding::Uniform(bytemuck::cast_slice(&color).to_vec()),
    );
    let image = gpu
        .draw(&desc)
        .expect("the draw with only group 2 succeeds")
        .image;
    let (error, at) = worst_error(&image, |_, _| color);
    assert!(
        error <= TOLERANCE,
        "error {} codes at {at:?}",
        error * 255.0
    );
}

#[test]
fn a_binding_the_module_uses_but_was_not_given_is_an_error() {
    let Some(gpu) = test_gpu() else { return };
    let module = parse(FULLSCREEN);
    let desc = DrawDesc::new(&module, "vs_fullscreen", "fs_pattern", 4, 4)
        .bind(0, 1, texture_2x2())
        .bind(0, 2, nearest_clamp());
    let err = gpu.draw(&desc).unwrap_err();
    assert!(
        matches!(&err, GpuError::MissingBinding { group: 0, binding: 0, name, .. } if name == "params"),
        "{err}"
    );
}

#[test]
fn a_pipeline_wgpu_rejects_is_an_error_not_a_panic() {
    let Some(gpu) = test_gpu() else { return };
    let module = parse(LAYERS);
    // vs_layer reads two vertex attributes, but no vertex buffer supplies them.
    let desc = DrawDesc::new(&module, "vs_layer", "fs_layer", 4, 4);
    let err = gpu.draw(&desc).unwrap_err();
    assert!(matches!(err, GpuError::Wgpu { .. }), "{err}");
}

#[test]
fn an_unknown_entry_point_is_an_error_listing_the_module_entry_points() {
    let Some(gpu) = test_gpu() else { return };
    let module = parse(LAYERS);
    let desc = DrawDesc::new(&module, "vs_layer", "fs_missing", 4, 4);
    let err = gpu.draw(&desc).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("fs_missing") && text.contains("fs_layer (Fragment)"),
        "{text}"
    );
}
