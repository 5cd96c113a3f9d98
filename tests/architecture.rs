//! The layering of the crate (see `src/lib.rs`): each top-level module uses
//! only the modules of earlier layers, so there is no cycle between them. The
//! test reads the sources (outside their `#[cfg(test)]` parts and doc comments).

use std::path::Path;

/// The layers, in order: a module may use only those before it.
const LAYERS: [&str; 9] = [
    "model", "engine", "scene", "systems", "analysis", "io", "sim", "studies", "cli",
];

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The `crate::<module>` paths used by the code of one file.
fn used_modules(text: &str) -> Vec<String> {
    let code = text.split("#[cfg(test)]").next().unwrap_or("");
    code.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .flat_map(|l| l.match_indices("crate::").map(move |(i, _)| &l[i + 7..]))
        .map(|rest| {
            rest.chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect()
        })
        .collect()
}

#[test]
fn every_module_uses_only_earlier_layers() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (layer, name) in LAYERS.iter().enumerate() {
        let dir = if *name == "systems" {
            root.join("systems")
        } else {
            root.join("src").join(name)
        };
        let mut files = Vec::new();
        sources(&dir, &mut files);
        assert!(!files.is_empty(), "no sources for {name}");
        for file in files {
            let text = std::fs::read_to_string(&file).unwrap();
            for used in used_modules(&text) {
                let Some(position) = LAYERS.iter().position(|l| *l == used) else {
                    continue;
                };
                assert!(
                    position <= layer,
                    "{} (layer {name}) uses crate::{used}, a later layer",
                    file.display()
                );
            }
        }
    }
}
