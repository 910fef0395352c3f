//! The criterion benchmarks of skinbot live in `core.rs` (`cargo bench -p skinbot-bench`);
//! this library is empty: a package needs a target besides its benchmarks.
