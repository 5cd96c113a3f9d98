//! Command-line changes to a loaded scene: `--without EFFECT` and
//! `--set path.to.field=value`, validated exactly like a file.

use serde_json::Value;

use super::load::{LoadedScene, SceneError, ron_options};
use super::schema::{Effect, Scene};
use super::validate::validate;

/// Applies `--without` to a scene: the effect is switched off.
pub fn disable(scene: &mut Scene, effect: Effect) {
    match effect {
        Effect::Diffusion => scene.effects.diffusion = false,
        Effect::Advection => scene.effects.advection = false,
        Effect::Capillary => scene.effects.capillary_attraction = false,
    }
}

/// Applies `--set path.to.field=value` overrides (the value in RON syntax; a
/// bare word that is not RON is taken as a string, so `diffusion.step=Planar`
/// works) and validates the result exactly like a file.
pub fn apply_overrides(loaded: &mut LoadedScene, overrides: &[String]) -> Result<(), SceneError> {
    if overrides.is_empty() {
        return Ok(());
    }
    let origin = format!("{} (with --set)", loaded.origin);
    let fail = |field: Option<&str>, message: String| SceneError {
        file: origin.clone(),
        field: field.map(str::to_string),
        location: None,
        message,
    };
    let mut tree = serde_json::to_value(&loaded.scene).map_err(|e| fail(None, e.to_string()))?;
    for item in overrides {
        let Some((path, text)) = item.split_once('=') else {
            return Err(fail(
                None,
                format!("--set {item}: expected path.to.field=value"),
            ));
        };
        let path = path.trim();
        set_path(&mut tree, path, override_value(text.trim()))
            .map_err(|message| fail(Some(path), message))?;
        // Check the key at once, so that a typo names itself.
        serde_json::from_value::<Scene>(tree.clone())
            .map_err(|e| fail(Some(path), format!("--set {item}: {e}")))?;
    }
    let scene: Scene = serde_json::from_value(tree).map_err(|e| fail(None, e.to_string()))?;
    validate(&scene, &origin, loaded.source())?;
    loaded.scene = scene;
    Ok(())
}

/// The value of one override: an enum variant or name given as a bare word
/// (`Planar`) is a string to serde; anything else is read as RON.
fn override_value(text: &str) -> Value {
    let bare_word = text.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !matches!(text, "true" | "false");
    if bare_word {
        Value::String(text.to_string())
    } else {
        ron_options()
            .from_str(text)
            .unwrap_or_else(|_| Value::String(text.to_string()))
    }
}

/// Sets the dotted `path` in the scene's JSON tree to `value`, creating an
/// absent optional section on the way; errors name what is valid.
fn set_path(tree: &mut Value, path: &str, value: Value) -> Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    let mut node = tree;
    for (k, part) in parts.iter().enumerate() {
        if node.is_null() {
            *node = Value::Object(Default::default());
        }
        let Some(object) = node.as_object_mut() else {
            return Err(format!("`{}` is not a section", parts[..k].join(".")));
        };
        if k + 1 == parts.len() {
            object.insert(part.to_string(), value);
            return Ok(());
        }
        if !object.contains_key(*part) {
            let valid: Vec<&str> = object.keys().map(|s| s.as_str()).collect();
            return Err(format!(
                "no section `{part}`; valid here: {}",
                valid.join(", ")
            ));
        }
        node = object.get_mut(*part).expect("checked above");
    }
    Ok(())
}
