//! Prints the default program's passes as WGSL: `cargo run -p toon-core --example print_wgsl`.

fn main() {
    for pass in [
        toon_core::program::outline_module(),
        toon_core::program::toon_module(),
    ] {
        match pass {
            Ok(module) => {
                let info = toon_core::naga::valid::Validator::new(
                    toon_core::naga::valid::ValidationFlags::all(),
                    toon_core::naga::valid::Capabilities::default(),
                )
                .validate(&module)
                .expect("validated by finish()");
                let text = toon_core::naga::back::wgsl::write_string(
                    &module,
                    &info,
                    toon_core::naga::back::wgsl::WriterFlags::empty(),
                )
                .expect("WGSL");
                println!("{text}");
            }
            Err(e) => eprintln!("{e}"),
        }
    }
}
