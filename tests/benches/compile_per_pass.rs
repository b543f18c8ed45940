//! The compile route of one pass (IR from the DSL, validation, all five targets and the
//! manifest), for toon's passes and for the passes of the two user programs of
//! `toon_tests::user_programs`, in one run so the figures compare.
//!
//! `cargo bench -p toon-tests --bench compile_per_pass` (`scripts/bench-compile` prints
//! the medians).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use toon_core::declare::Program;
use toon_core::export::{emit, Target};
use toon_core::program::{declaration, effects::Effects, numerics::Numerics};
use toon_tests::user_programs::{anime, gooch};

fn benches(c: &mut Criterion) {
    let programs: [Program; 3] = [
        declaration(Effects::ALL, Numerics::default()),
        gooch::program(),
        anime::program(),
    ];
    let mut group = c.benchmark_group("route_per_pass");
    for program in &programs {
        for (pass, order) in program.passes().iter().zip(0..) {
            group.bench_function(format!("{}/{}", program.name(), pass.name()), |b| {
                b.iter(|| {
                    let built = pass.build("default", order).expect("the pass builds");
                    black_box(emit(&[built], &Target::all()).expect("the pass emits"));
                })
            });
        }
    }
    group.finish();
}

criterion_group!(compile_per_pass, benches);
criterion_main!(compile_per_pass);
