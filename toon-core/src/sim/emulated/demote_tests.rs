//! The f16 demotion (`ir::demote_f16`) against the emulator: what the demoted module
//! computes at its declared widths is what F16 emulation of the original computes.

use naga::valid::Capabilities;
use naga::{Handle, Module, Scalar, Type, TypeInner};

use super::emulated_toon_fragment;
use crate::emulate::{Bindings, Emulator, Precision, Value};
use crate::ir::demote_f16::{demote_f16, DemoteError, CAPABILITIES};
use crate::program::effects::Effects;
use crate::program::toon::{toon_fs, ToonVaryingsLanes};
use crate::scene::Scene;
use crate::sim::{render_with, toon_fragment, SimOptions, ToonContext};
use std::sync::Mutex;

fn wgsl_of(module: &Module, capabilities: Capabilities) -> String {
    let info = validate(module, capabilities).expect("valid");
    naga::back::wgsl::write_string(module, &info, naga::back::wgsl::WriterFlags::empty())
        .expect("wgsl")
}

#[test]
fn demoted_toon_fs_validates_with_f16_and_round_trips_through_wgsl_and_spirv() {
    for effects in [Effects::ALL, Effects::ALL.without(Effects::HALFTONE)] {
        let module = toon_fs::try_module_for(effects, Default::default()).unwrap();
        let demoted = demote_f16(&module, "toon_fs").unwrap();
        assert_eq!(demoted.function, "toon_fs");
        // It really is f16: without the capability it does not validate.
        assert!(validate(&demoted.module, Capabilities::default()).is_err());
        let text = wgsl_of(&demoted.module, CAPABILITIES);
        assert!(text.starts_with("enable f16;"), "{text}");
        assert!(text.contains("vec3<f16>") && text.contains("h)"), "{text}");
        // The interface is f32 still.
        assert!(text.contains("-> @location(0) vec4<f32>"), "{text}");
        let reparsed = naga::front::wgsl::parse_str(&text).unwrap();
        validate(&reparsed, CAPABILITIES).unwrap();
        // SPIR-V: the writer declares Float16 (and, unless told not to, 16-bit stage
        // IO, which naga's SPIR-V reader refuses; the interface is f32 anyway).
        let info = validate(&demoted.module, CAPABILITIES).unwrap();
        let options = naga::back::spv::Options {
            use_storage_input_output_16: false,
            ..Default::default()
        };
        let words = naga::back::spv::write_vec(&demoted.module, &info, &options, None).unwrap();
        const OP_CAPABILITY: u32 = 2 << 16 | 17;
        const FLOAT16: u32 = 9;
        assert!(
            words.windows(2).any(|w| w == [OP_CAPABILITY, FLOAT16]),
            "OpCapability Float16"
        );
        let back =
            naga::front::spv::parse_u8_slice(&bytes_of(&words), &Default::default()).unwrap();
        validate(&back, CAPABILITIES).unwrap();
        assert!(back
            .types
            .iter()
            .any(|(_, t)| t.inner == TypeInner::Scalar(Scalar::F16)));
    }
}

fn bytes_of(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}

#[test]
fn a_demoted_function_computes_what_f16_emulation_of_the_original_does() {
    let module = crate::shading::softlight::module();
    let demoted = demote_f16(&module, "softlight").unwrap();
    assert_eq!(demoted.function, "softlight_f16");
    // The callee's f16 copy, beside the original (which `softlight` still calls).
    let copy = demoted
        .module
        .functions
        .iter()
        .find(|(_, f)| f.name.as_deref() == Some("saturate_stable_vec3_f16"))
        .map(|(_, f)| f)
        .expect("an f16 copy of saturate_stable_vec3");
    let f16 = |ty: Handle<Type>| {
        matches!(
            demoted.module.types[ty].inner,
            TypeInner::Vector {
                scalar: Scalar::F16,
                ..
            }
        )
    };
    assert!(copy.arguments.iter().all(|a| f16(a.ty)) && f16(copy.result.as_ref().unwrap().ty));
    assert!(demoted
        .module
        .functions
        .iter()
        .any(|(_, f)| f.name.as_deref() == Some("saturate_stable_vec3")));
    let text = wgsl_of(&demoted.module, CAPABILITIES);
    assert!(
        text.contains("fn softlight_f16_(blend_1: vec3<f32>, base_1: vec3<f32>) -> vec3<f32>"),
        "{text}"
    );
    let original = Emulator::new(&module, "softlight", Precision::F16).unwrap();
    let rewritten = Emulator::new(&demoted.module, &demoted.function, Precision::F32).unwrap();
    let mut state = 1u32;
    let mut next = || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        f64::from(state >> 8) / f64::from(1u32 << 24)
    };
    for _ in 0..500 {
        let v = |next: &mut dyn FnMut() -> f64| {
            Value::Vector((0..3).map(|_| [next(), next(), next(), next()]).collect())
        };
        let args = [v(&mut next), v(&mut next)];
        let a = original.run_quad(&Bindings::new(), &args).unwrap();
        let b = rewritten.run_quad(&Bindings::new(), &args).unwrap();
        assert_eq!(a, b);
    }
}

#[test]
fn the_demoted_toon_fs_matches_f16_emulation_of_the_original() {
    // Emulated at F32 (every value at its declared width), the demoted module does
    // in f16 IR what the emulator's F16 does to the original: the same roundings
    // at the same places, up to a derivative's difference taken in f32 and then
    // rounded (not rounded once from the exact difference) — which no lane of this
    // frame hits.
    let scene = Scene::default_scene().with_resolution(256, 144).unwrap();
    let half = emulated_toon_fragment(Precision::F16).unwrap();
    let single = emulated_toon_fragment(Precision::F32).unwrap();
    let module = toon_fs::try_module_for(Effects::ALL, Default::default()).unwrap();
    let demoted = demote_f16(&module, "toon_fs").unwrap();
    let rewritten = Emulator::new(&demoted.module, "toon_fs", Precision::F32).unwrap();
    let counts = Mutex::new([0usize; 3]);
    let fragment = |cx: &ToonContext<'_>, v: ToonVaryingsLanes| {
        let blocks = super::UniformBytes::of(cx);
        let b = blocks.bindings(cx);
        let input = super::varyings_value(v);
        let got = rewritten
            .run_quad(&b, &[input])
            .unwrap()
            .unwrap()
            .components();
        let want = half.shade_f64(cx, v).unwrap();
        let f32s = single.shade_f64(cx, v).unwrap();
        let mut c = counts.lock().unwrap();
        for l in 0..4 {
            c[0] += usize::from((0..4).any(|k| want[k][l] != got[k][l]));
            c[1] += usize::from((0..4).any(|k| f32s[k][l] != got[k][l]));
            c[2] += 1;
        }
        toon_fragment(cx, v)
    };
    let options = SimOptions {
        outline: false,
        threads: Some(2),
        ..SimOptions::default()
    };
    render_with(&scene, &options, &fragment).unwrap();
    let [from_f16, from_f32, lanes] = counts.into_inner().unwrap();
    assert!(lanes > 10_000);
    assert_eq!(
        from_f16, 0,
        "lanes where the demoted module and F16 emulation differ"
    );
    assert!(
        from_f32 * 2 > lanes,
        "the demoted module computes in f16: {from_f32} of {lanes} lanes differ from f32"
    );
}

#[test]
fn what_cannot_be_demoted_is_an_error() {
    let module = naga::front::wgsl::parse_str(
        "struct Pair { a: f32, b: f32 }
         fn pair(x: f32) -> Pair { return Pair(x, x); }
         fn bits(x: u32) -> f32 { return bitcast<f32>(x); }
         fn fine(x: f32) -> f32 { return x * 0.5; }",
    )
    .unwrap();
    let err = demote_f16(&module, "pair").unwrap_err();
    assert!(
        matches!(&err, DemoteError::Unsupported { function, .. } if function == "pair"),
        "{err}"
    );
    let err = demote_f16(&module, "bits").unwrap_err();
    assert!(err.to_string().contains("bitcast"), "{err}");
    assert!(matches!(
        demote_f16(&module, "absent"),
        Err(DemoteError::NotFound { .. })
    ));
    let fine = demote_f16(&module, "fine").unwrap();
    assert_eq!(fine.function, "fine_f16");
    let e = Emulator::new(&fine.module, "fine_f16", Precision::F32).unwrap();
    let out = e
        .run_quad(&Bindings::new(), &[Value::from(1.0f32 / 3.0)])
        .unwrap()
        .unwrap();
    // 1/3 rounded to f16 on the way in, halved in f16, exact back in f32.
    assert_eq!(
        out.as_scalar().unwrap()[0],
        half::f16::from_f64(1.0 / 3.0).to_f64() / 2.0
    );
}

fn validate(
    module: &Module,
    capabilities: Capabilities,
) -> Result<naga::valid::ModuleInfo, String> {
    crate::ir::validate(module, capabilities).map_err(|e| crate::ir::describe_validation_error(&e))
}
