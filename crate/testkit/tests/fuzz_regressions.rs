//! Replays every saved `plan` fuzz input (fuzz/regressions/plan-*) through
//! the same decoding and checks as the fuzz target, under `cargo test`.

use swathplan_core::{plan, NoProgress};
use swathplan_testkit::{check_plan_output, plan_case_from_bytes};

#[test]
fn saved_plan_fuzz_inputs_run_clean() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz/regressions");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if !name.starts_with("plan-") {
            continue;
        }
        let data = std::fs::read(&p).unwrap();
        if let Some((inputs, opts)) = plan_case_from_bytes(&data) {
            if let Ok(out) = plan(&inputs, &opts, &mut NoProgress) {
                check_plan_output(&out).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
        }
        n += 1;
    }
    assert!(n >= 1, "no plan regressions found in {dir}");
}
