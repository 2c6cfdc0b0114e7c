//! Feature unification of the sea workspace's builds: no code (see Cargo.toml).
