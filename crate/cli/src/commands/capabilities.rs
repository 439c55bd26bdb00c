//! `capabilities`: the core's planners, formats, orders, progress stages and
//! defaults ([`swathplan_core::capabilities`]), plus the flag of each
//! setting, as JSON for plugins or as text for people.

use crate::args::{flag, CapabilitiesArgs};
use crate::commands::json;
use crate::failure::Failure;
use serde::Serialize;
use std::collections::BTreeMap;
use swathplan_core::capabilities::{capabilities, Capabilities};
use swathplan_core::config::Setting;

/// The core's capabilities and, per setting id, the flag that sets it.
#[derive(Serialize)]
struct CliCapabilities {
    #[serde(flatten)]
    core: Capabilities,
    flags: BTreeMap<&'static str, &'static str>,
}

pub fn run_capabilities(a: &CapabilitiesArgs) -> Result<(), Failure> {
    let c = CliCapabilities {
        core: capabilities(),
        flags: Setting::ALL.iter().map(|&s| (s.id(), flag(s))).collect(),
    };
    if a.json {
        println!("{}", json(&c)?);
        return Ok(());
    }
    let core = &c.core;
    let mut t = format!("swathplan {}\n\nplanners (--planner):\n", core.version);
    for p in &core.planners {
        t += &format!(
            "  {:<9} {}\n            {}\n",
            p.name, p.label, p.description
        );
    }
    let names = |v: &[&str]| v.join(", ");
    let formats: Vec<String> = core
        .formats
        .iter()
        .map(|f| format!("{} ({})", f.name, f.file))
        .collect();
    t += &format!("\nexport formats (--format): {}\n", formats.join(", "));
    t += &format!("S-44 orders (--order): {}\n", names(&core.orders));
    t += &format!("progress stages: {}\n\ndefaults:\n", names(&core.stages));
    let defaults =
        serde_json::to_value(&core.defaults).map_err(|e| Failure::internal(e.to_string()))?;
    if let Some(map) = defaults.as_object() {
        for (k, v) in map {
            let by = Setting::ALL
                .iter()
                .find(|s| s.id() == k)
                .map(|&s| format!(" ({})", flag(s)))
                .unwrap_or_default();
            t += &format!("  {k} = {v}{by}\n");
        }
    }
    print!("{t}");
    Ok(())
}
