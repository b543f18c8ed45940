//! The programs the running `toon` knows: the ones its bin registered with
//! [`super::main`]. Scene files name them (`[object.program] name = ".."`), and `emit`
//! and `variants` take one with `--program NAME`. Set once at start-up, before any
//! command runs, so every command reads the same library without passing it along.

use std::sync::OnceLock;

use anyhow::bail;
use toon_core::declare::{Library, Program};

static LIBRARY: OnceLock<Library> = OnceLock::new();

/// Registers the programs for this run; a second call keeps the first library.
pub(super) fn set(library: Library) {
    let _ = LIBRARY.set(library);
}

/// The registered programs (none before [`super::main`] registers them).
pub fn get() -> &'static Library {
    LIBRARY.get_or_init(Library::new)
}

/// The program `name`, or an error listing the registered ones.
pub fn program(name: &str) -> anyhow::Result<&'static Program> {
    let library = get();
    match library.get(name) {
        Some(program) => Ok(program),
        None if library.names().is_empty() => bail!(
            "this `toon` has no program `{name}`: it knows no programs but toon's own; a \
             crate's own `toon` bin registers its programs (README, \"Your own program\")"
        ),
        None => bail!(
            "this `toon` has no program `{name}`; its programs are: {}",
            library.names().join(", ")
        ),
    }
}
