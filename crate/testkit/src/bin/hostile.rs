//! `swathplan-hostile <dir>`: writes the hostile-input catalogue (files and
//! `manifest.json`) into `<dir>` for the CLI, wasm and QGIS suites.

fn main() {
    let Some(dir) = std::env::args_os().nth(1) else {
        eprintln!("usage: swathplan-hostile <dir>");
        std::process::exit(2);
    };
    match swathplan_testkit::write_catalogue(std::path::Path::new(&dir)) {
        Ok(cases) => println!("{} cases in {}", cases.len(), dir.to_string_lossy()),
        Err(e) => {
            eprintln!("error: {}: {e}", dir.to_string_lossy());
            std::process::exit(2);
        }
    }
}
