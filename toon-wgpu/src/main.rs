//! `toon`: the command-line tool, with toon's own program registered. Everything is in
//! the library's `cli`, which a crate's own `toon` bin calls with its programs.

fn main() -> std::process::ExitCode {
    toon_wgpu::cli::main(toon_wgpu::cli::toon_programs())
}
