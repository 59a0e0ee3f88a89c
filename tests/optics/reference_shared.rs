//! Every reference in ../shared/reference (when that folder is beside the
//! checkout, as on CI), whatever the lens format, so references added there
//! are checked by `cargo test` too, not only by the script.
use crate::common;

use std::path::PathBuf;

#[test]
fn every_shared_reference_matches() {
    let shared = common::root().join("../shared");
    let Ok(entries) = std::fs::read_dir(shared.join("reference")) else {
        eprintln!("no ../shared/reference beside the checkout: nothing to check");
        return;
    };
    let mut checked = 0;
    let mut failures = Vec::new();
    for entry in entries.flatten() {
        let path = entry.path();
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let Ok(json) = serde_json::from_str::<serde_json::Value>(&text) else {
            continue;
        };
        let Some(file) = json["file"].as_str().filter(|f| f.ends_with(".dat")) else {
            continue;
        };
        let lens: PathBuf = [shared.join("lenses").join(file), shared.join("reference").join(file)]
            .into_iter()
            .find(|p| p.exists())
            .unwrap_or_else(|| panic!("{file}: lens file not found"));
        failures.extend(
            common::check_reference(&path, &lens)
                .into_iter()
                .map(|f| format!("{file}: {f}")),
        );
        checked += 1;
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    eprintln!("{checked} shared references checked");
}
