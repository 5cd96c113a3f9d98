//! `deposit check`, `deposit scenes` and `deposit observables`: what a scene
//! would do, which scenes there are, and what every output number means.

use std::path::{Path, PathBuf};

use anyhow::Result;

use super::{emit, load};
use crate::scene::{apply_overrides, describe, load_scene};

/// `deposit check [SCENE]`: the scene's report, or the scene itself with
/// every default filled in (`--print-scene`).
pub fn check(path: Option<PathBuf>, set: &[String], print_scene: bool) -> Result<()> {
    let mut loaded = load(path.as_ref())?;
    apply_overrides(&mut loaded, set)?;
    match print_scene {
        true => emit(&(crate::scene::to_ron_full(&loaded.scene) + "\n")),
        false => emit(&crate::studies::check::report(&loaded)?),
    }
    Ok(())
}

/// `deposit scenes`: the built-in scene and every scene under ./scenes.
pub fn scenes() -> Result<()> {
    let mut out = format!(
        "{:<32} {}\n",
        "(built-in, `deposit run`)",
        describe(&load_scene(None)?.scene)
    );
    for (path, loaded) in crate::scene::load::scenes_under(Path::new("scenes")) {
        let line = match loaded {
            Ok(loaded) => describe(&loaded.scene),
            Err(e) => format!("invalid: {e}"),
        };
        out.push_str(&format!("{:<32} {line}\n", path.display()));
    }
    emit(&out);
    Ok(())
}
