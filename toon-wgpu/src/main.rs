//! `toon`: the command-line tool. Each subcommand lives in the library's `cli/`; this
//! file only parses the command line and reports errors, with every cause, on stderr.

use std::process::ExitCode;

use clap::Parser;
use toon_wgpu::cli;

fn main() -> ExitCode {
    give_mesa_a_runtime_dir();
    match cli::Cli::parse().run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            for cause in err.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}

/// Points `XDG_RUNTIME_DIR` at a private empty folder where it is unset or not a folder.
///
/// Mesa's Vulkan device-select layer looks for a display server when it loads, and where
/// the variable is missing (a container, CI, an ssh session) it prints `error:
/// XDG_RUNTIME_DIR is invalid or not set in the environment.` before a run that then
/// works. toon draws offscreen and never needs a display: in an empty folder the layer
/// finds none and says nothing. A folder the user set is left alone.
fn give_mesa_a_runtime_dir() {
    const VAR: &str = "XDG_RUNTIME_DIR";
    if std::env::var_os(VAR).is_some_and(|dir| std::path::Path::new(&dir).is_dir()) {
        return;
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "user".to_owned());
    let dir = std::env::temp_dir().join(format!("toon-runtime-{user}"));
    let mut builder = std::fs::DirBuilder::new();
    builder.recursive(true);
    #[cfg(unix)]
    std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o700);
    // Without the folder the layer prints its line and the run goes on as before.
    if builder.create(&dir).is_ok() {
        // Sound: this runs first in `main`, before any thread exists that could read
        // the environment at the same time.
        std::env::set_var(VAR, &dir);
    }
}
