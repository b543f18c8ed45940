//! The uniform contracts (`#[range]` on the members of `Material` and `SceneUniforms`):
//! whatever a material holds, NaN, ±inf, 0, negative and huge values included, the bytes
//! a host uploads lie in the declared ranges, and the frame the program draws from them
//! is finite and in [0, 1] on the CPU simulator and agrees with the GPU's, whose shaders
//! leave out the guards those ranges satisfy. (`tests/gles_host.rs` sends the same values
//! through the GLES host, which keeps them in range from `interface.json`.)

use toon_core::export::interface::MemberContract;
use toon_core::ir::{ShaderStruct, ShaderType, UniformBlock};
use toon_core::program::effects::Effects;
use toon_core::program::interface::{Material, SceneUniforms};
use toon_core::sim::{self, SimOptions};
use toon_tests::compare::Agreement;
use toon_tests::contracts::{hard_scenes, with_member, HARD};
use toon_wgpu::gpu::test_gpu;
use toon_wgpu::render::{GpuRenderer, RenderOptions};

/// The f32 words of a block's bytes.
fn words(bytes: &[u8]) -> Vec<f32> {
    bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect()
}

#[test]
fn every_member_declares_a_range_and_to_bytes_keeps_it() {
    let layouts: Vec<_> = Material::MEMBERS.iter().map(|m| m.layout).collect();
    for (i, member) in Material::MEMBERS.iter().enumerate() {
        let range = member
            .range
            .unwrap_or_else(|| panic!("Material::{} declares no range", member.name));
        let offset = toon_core::ir::member_offset(&layouts, i) as usize;
        for x in HARD {
            let bytes = with_member(Material::default(), member.name, x).to_bytes();
            let component = words(&bytes[offset..offset + member.layout.size as usize]);
            // What interface.json tells a host that writes its own bytes.
            let contract = MemberContract {
                min: range.lo,
                max: range.hi,
                nan: range.if_nan,
                wrap: range.wrap,
            };
            for c in component {
                assert!(
                    c >= range.lo && c <= range.hi,
                    "{} = {x} uploads {c}, outside [{}, {}]",
                    member.name,
                    range.lo,
                    range.hi
                );
                assert_eq!(
                    c.to_bits(),
                    contract.keep(x).to_bits(),
                    "{} = {x}",
                    member.name
                );
            }
        }
    }
    for member in SceneUniforms::MEMBERS {
        assert!(member.range.is_some(), "SceneUniforms::{}", member.name);
    }
    assert_eq!(
        Material::default().to_bytes().len(),
        Material::LAYOUT.size as usize
    );
}

#[test]
fn hard_member_values_draw_a_finite_frame_that_the_gpu_agrees_with() {
    let gpu = test_gpu();
    let renderer = gpu.as_ref().map(|g| GpuRenderer::new(g).expect("renderer"));
    let mut failures = Vec::new();
    // Each hard scene as it is (the chapter's program), then with the options beyond
    // the chapter on every object, so that their members' hard values reach the code
    // that reads them: object-anchored dots with every outline option, and round dots
    // with the world-unit outline's, by turns.
    let with_options = hard_scenes()
        .enumerate()
        .map(|(i, (member, x, mut scene))| {
            let options = if i % 2 == 0 {
                Effects::OBJECT | Effects::PIXELS | Effects::DEPTH_OFFSET | Effects::THIN_FADE
            } else {
                Effects::ROUND | Effects::DEPTH_OFFSET | Effects::THIN_FADE
            };
            for object in &mut scene.objects {
                object.effects = (object.effects | options).normalized();
            }
            (member, x, scene)
        });
    for (member, x, scene) in hard_scenes().chain(with_options) {
        let linear = sim::render_linear_with(&scene, &SimOptions::default(), &sim::toon_fragment)
            .expect("the simulator draws the scene");
        let bad = linear
            .iter()
            .flat_map(|c| c.to_array())
            .filter(|c| !(0.0..=1.0).contains(c))
            .count();
        if bad > 0 {
            failures.push(format!(
                "{member} = {x} ({}): {bad} channels of the CPU frame are NaN or outside [0, 1]",
                scene.objects[0].effects
            ));
        }
        if let Some(renderer) = &renderer {
            let cpu = sim::render(&scene, &SimOptions::default()).expect("cpu");
            let frame = renderer
                .render(&scene, &RenderOptions { outline: true })
                .expect("gpu");
            let agreement = Agreement::of(&cpu, &frame.image);
            // The renderer's tolerances and their sources: toon_tests::compare.
            if !agreement.passes() {
                failures.push(format!(
                    "{member} = {x} ({}): GPU against CPU {agreement}",
                    scene.objects[0].effects
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
