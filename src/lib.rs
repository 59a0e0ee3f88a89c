//! lensbench: a physical camera-lens model (Kolb, Mitchell and Hanrahan's
//! realistic camera) with first-order and real-ray analyses.
//!
//! Layers, each using only those below it (ARCHITECTURE.md): [`optics`]
//! (pure math); [`render`] and [`report`] beside each other; [`io`] (files
//! at the edge); `app` (the viewer, with the `app` cargo feature, on by
//! default). The binary's CLI sits on top.

#[cfg(feature = "app")]
pub mod app;
pub mod io;
pub mod optics;
pub mod render;
pub mod report;

#[cfg(test)]
mod layers {
    //! The layering as a test: every `crate::` path a module's non-test
    //! code names must be its own layer or one below it.

    /// Layer rank by top-level module; same rank means side by side (and
    /// neither may use the other).
    fn rank(module: &str) -> Option<u32> {
        Some(match module {
            "optics" => 0,
            "render" | "report" => 1,
            "io" => 2,
            "app" => 3,
            _ => return None,
        })
    }

    fn sources(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                sources(&path, out);
            } else if path.extension().is_some_and(|e| e == "rs") {
                out.push(path);
            }
        }
    }

    /// The `crate::x` modules `code` names.
    fn uses(code: &str) -> Vec<String> {
        code.match_indices("crate::")
            .map(|(i, m)| {
                code[i + m.len()..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect()
            })
            .collect()
    }

    #[test]
    fn no_module_uses_a_layer_above_or_beside_it() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut files = Vec::new();
        sources(&root, &mut files);
        let mut checked = 0;
        let mut broken = Vec::new();
        for file in files {
            let relative = file.strip_prefix(&root).unwrap();
            let Some(own) = relative.iter().next().and_then(|m| m.to_str()) else {
                continue;
            };
            let Some(own_rank) = rank(own.trim_end_matches(".rs")) else {
                continue;
            };
            let text = std::fs::read_to_string(&file).unwrap();
            // Test modules come last in a file and may use anything.
            let code = text.split("#[cfg(test)]").next().unwrap_or("");
            for used in uses(code) {
                let Some(used_rank) = rank(&used) else { continue };
                checked += 1;
                if used != own.trim_end_matches(".rs") && used_rank >= own_rank {
                    broken.push(format!("{}: uses crate::{used}", relative.display()));
                }
            }
        }
        assert!(checked > 100, "the test found the imports ({checked})");
        assert!(broken.is_empty(), "layering broken:\n{}", broken.join("\n"));
    }
}
