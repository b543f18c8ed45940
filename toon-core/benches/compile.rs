//! What the cross-compiler costs: building the IR from the DSL against naga parsing the
//! same program as WGSL text, and the whole route to all five targets.
//!
//! `cargo bench -p toon-core --bench compile`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use toon_core::export::{emit, Target};
use toon_core::naga;
use toon_core::program;

fn wgsl_of(module: &naga::Module) -> String {
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(module)
    .expect("valid");
    naga::back::wgsl::write_string(module, &info, naga::back::wgsl::WriterFlags::empty())
        .expect("wgsl")
}

fn build_ir() -> (naga::Module, naga::Module) {
    let mut outline = toon_core::ir::ModuleBuilder::new();
    program::outline::outline_vs::ir(&mut outline, program::effects::Effects::ALL);
    program::outline::outline_fs::ir(&mut outline);
    let mut toon = toon_core::ir::ModuleBuilder::new();
    program::toon::toon_vs::ir(&mut toon);
    program::toon::toon_fs::ir(
        &mut toon,
        program::effects::Effects::ALL,
        program::numerics::Numerics::default(),
    );
    (outline.module().clone(), toon.module().clone())
}

fn benches(c: &mut Criterion) {
    let (outline, toon) = build_ir();
    let texts = [wgsl_of(&outline), wgsl_of(&toon)];

    let mut group = c.benchmark_group("frontend");
    group.bench_function("dsl_build_ir", |b| {
        b.iter(|| {
            let mut outline = toon_core::ir::ModuleBuilder::new();
            program::outline::outline_vs::ir(&mut outline, program::effects::Effects::ALL);
            program::outline::outline_fs::ir(&mut outline);
            let mut toon = toon_core::ir::ModuleBuilder::new();
            program::toon::toon_vs::ir(&mut toon);
            program::toon::toon_fs::ir(
                &mut toon,
                program::effects::Effects::ALL,
                program::numerics::Numerics::default(),
            );
            black_box((outline, toon));
        })
    });
    group.bench_function("naga_parse_wgsl", |b| {
        b.iter(|| {
            for text in &texts {
                black_box(naga::front::wgsl::parse_str(black_box(text)).expect("parse"));
            }
        })
    });
    group.finish();

    c.bench_function("route/build_validate_emit_all_targets", |b| {
        b.iter(|| {
            let passes = program::default_program().expect("program");
            black_box(emit(&passes, &Target::all()).expect("emit"));
        })
    });
}

criterion_group!(compile, benches);
criterion_main!(compile);
