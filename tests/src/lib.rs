//! Shared fixtures for the workspace-level integration tests.

pub mod fixtures;
