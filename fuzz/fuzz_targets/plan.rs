//! The whole pipeline on small random rasters, ROIs and settings, with the
//! stage invariants checked (`check_invariants`, plus the always-on tour
//! check). Any `Err` is fine; a panic, or an `Ok` plan that breaks an
//! output invariant, is a bug.
#![no_main]
use libfuzzer_sys::fuzz_target;
use swathplan_core::{plan, NoProgress};
use swathplan_testkit::{check_plan_output, plan_case_from_bytes};

fuzz_target!(|data: &[u8]| {
    let Some((inputs, opts)) = plan_case_from_bytes(data) else {
        return;
    };
    if let Ok(out) = plan(&inputs, &opts, &mut NoProgress) {
        if let Err(e) = check_plan_output(&out) {
            panic!("{e}");
        }
    }
});
