//! Shared fixtures and helpers for the workspace-level integration tests.

pub mod accuracy;
pub mod compare;
pub mod contracts;
pub mod fixtures;
pub mod quads;
pub mod scenes;
// The user crate's own programs, compiled here from the same file, so the workspace's
// tests hold them to what the crate outside it builds.
#[path = "../fixtures/user-crate/src/programs.rs"]
pub mod user_programs;
