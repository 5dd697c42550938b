//! No code: this crate only holds its dependencies' features (see its `Cargo.toml`).
