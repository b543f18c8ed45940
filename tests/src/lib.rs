//! Shared fixtures and helpers for the workspace-level integration tests.

pub mod accuracy;
pub mod compare;
pub mod contracts;
pub mod fixtures;
pub mod quads;
pub mod scenes;
pub mod user_programs;
