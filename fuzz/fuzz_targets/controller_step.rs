//! The controller step (BLF-fuzzy and SMC, f32 and f64), its configuration at a fuzzed
//! sample period, and the guarded model functions from raw bytes, checked by the same
//! property as the crate's proptests (`skinbot_core::property`): every result is a fault or
//! finite numbers, and a faulted step leaves the state untouched. Any panic is a crash.
#![no_main]

use libfuzzer_sys::fuzz_target;
use skinbot_core::property;

fuzz_target!(|data: &[u8]| {
    let (v, steps) = property::decode(data);
    if let Err(broken) = property::check_both(&v, steps) {
        panic!("{broken} (input {v:?}, {steps} steps)");
    }
});
