//! A hand-written program for the export tests: WGSL that exercises every interface
//! feature the manifest describes (several vertex attributes including an integer one, a
//! uniform block with scalar, vector and matrix members, two textures sharing one
//! sampler, a texture read in the vertex stage, a flat varying, a block read by both
//! stages), with the operations whose lowering differs per target (float `%`,
//! `smoothstep`, `dpdx`/`dpdy`). naga parses it into the same `PassModule`s the program
//! builder produces.

use toon_core::export::PassModule;
use toon_core::naga;

/// The main pass: flat shading, a halftone dot grid and emission, in the shape of the
/// toon pass of the technique.
pub const TOON_WGSL: &str = r#"
struct Material {
    model_view_proj: mat4x4<f32>,
    light_dir: vec3<f32>,
    repeat_rate: f32,
    ht_color: vec4<f32>,
    screen_size: vec2<f32>,
    ht_scale: f32,
    emission_intensity: f32,
}

@group(0) @binding(0) var<uniform> material: Material;
@group(0) @binding(1) var diffuse_map: texture_2d<f32>;
@group(0) @binding(2) var emission_map: texture_2d<f32>;
@group(0) @binding(3) var linear_sampler: sampler;

struct VertexInput {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tangent: vec4<f32>,
    @location(4) material_id: u32,
}

struct Varyings {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) screen: vec4<f32>,
    @location(3) @interpolate(flat) material_id: u32,
}

@vertex
fn toon_vertex(input: VertexInput) -> Varyings {
    var out: Varyings;
    let clip = material.model_view_proj * vec4<f32>(input.position, 1.0);
    out.clip_position = clip;
    out.uv = input.uv;
    out.normal = input.normal + input.tangent.xyz * 0.0;
    out.screen = clip;
    out.material_id = input.material_id;
    return out;
}

fn halftone(repeat_rate: f32, dot_size: f32, uv: vec2<f32>) -> f32 {
    let size = 1.0 / repeat_rate;
    let cell = vec2<f32>(size, size);
    let center = cell * 0.5;
    let local = abs(uv) % cell;
    let dist = length(local - center);
    let radius = center.x * dot_size;
    let t = length(dpdx(dist) - dpdy(dist));
    return smoothstep(dist - t, dist + t, radius);
}

@fragment
fn toon_fragment(input: Varyings) -> @location(0) vec4<f32> {
    let n_dot_l = saturate(dot(normalize(input.normal), normalize(material.light_dir)));
    let screen_uv = input.screen.xy / input.screen.w * material.screen_size;
    let ht = halftone(material.repeat_rate, (1.0 - n_dot_l) * material.ht_scale, screen_uv);
    let diffuse = textureSample(diffuse_map, linear_sampler, input.uv).rgb;
    let emission = textureSample(emission_map, linear_sampler, input.uv).rgb;
    let lit = mix(vec3<f32>(n_dot_l * 0.5), material.ht_color.rgb, ht);
    let id_tint = f32(input.material_id % 2u);
    let color = lit * diffuse + diffuse * emission * material.emission_intensity + vec3<f32>(id_tint * 0.0);
    return vec4<f32>(color, 1.0);
}
"#;

/// The outline pass: the hull pushed out along averaged normals by a thickness read from
/// a texture in the vertex stage, and one flat colour. Its uniform block is read by both
/// stages, so the GLSL files name that block once per stage.
pub const OUTLINE_WGSL: &str = r#"
struct Outline {
    model_view_proj: mat4x4<f32>,
    color: vec4<f32>,
    scale: f32,
    min_offset: f32,
    max_offset: f32,
}

@group(0) @binding(0) var<uniform> outline: Outline;
@group(0) @binding(1) var thickness_map: texture_2d<f32>;
@group(0) @binding(2) var thickness_sampler: sampler;

struct OutlineInput {
    @location(0) position: vec3<f32>,
    @location(1) averaged_normal: vec4<f32>,
    @location(2) uv: vec2<f32>,
}

struct OutlineVaryings {
    @builtin(position) clip_position: vec4<f32>,
    @location(0) @interpolate(perspective, centroid) depth: f32,
}

@vertex
fn outline_vertex(input: OutlineInput) -> OutlineVaryings {
    let thickness = textureSampleLevel(thickness_map, thickness_sampler, input.uv, 0.0).r;
    let push = clamp(thickness * outline.scale, outline.min_offset, outline.max_offset);
    let position = input.position + input.averaged_normal.xyz * push;
    var out: OutlineVaryings;
    out.clip_position = outline.model_view_proj * vec4<f32>(position, 1.0);
    out.depth = out.clip_position.z;
    return out;
}

@fragment
fn outline_fragment(input: OutlineVaryings) -> @location(0) vec4<f32> {
    return vec4<f32>(outline.color.rgb, outline.color.a + input.depth * 0.0);
}
"#;

/// Both fixture passes, in the order the program lists them (outline first, as drawn).
pub fn fixture_passes() -> Vec<PassModule> {
    vec![
        pass(
            "outline",
            OUTLINE_WGSL,
            &["fixtures::outline_vertex", "fixtures::outline_fragment"],
        ),
        pass(
            "toon",
            TOON_WGSL,
            &[
                "fixtures::toon_vertex",
                "fixtures::halftone",
                "fixtures::toon_fragment",
            ],
        ),
    ]
}

fn pass(name: &str, source: &str, functions: &[&str]) -> PassModule {
    let module = naga::front::wgsl::parse_str(source).unwrap_or_else(|e| {
        panic!(
            "fixture `{name}` does not parse:\n{}",
            e.emit_to_string(source)
        )
    });
    PassModule {
        name: name.to_owned(),
        module,
        variant: "default".to_owned(),
        source_functions: functions.iter().map(|f| (*f).to_owned()).collect(),
        ..Default::default()
    }
}
