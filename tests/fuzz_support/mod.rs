//! Support of `tests/fuzz_readers.rs`: seeded mutations and the fuzz loop.
pub mod harness;
pub mod mutate;
