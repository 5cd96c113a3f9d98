//! Scene files: the RON description of one run (MODEL.md's parameters with
//! units in the field names), their loading, defaults and validation.
//!
//! * [`schema`]: the types, with every default in one place;
//! * [`load`]: parsing, the built-in scene, located errors;
//! * `validate`: one validator per section;
//! * [`overrides`]: `--set` and `--without`;
//! * [`derived`]: the numbers the setup and `deposit check` derive from a scene;
//! * [`lab_forms`] (with `lab_words`): a drop, its particles and its step
//!   given as a lab describes them, resolved into numbers at load;
//! * [`ValidScene`] (`valid`): the one validated scene, its derived numbers
//!   computed once; the only scene anything runs.
//!
//! Every error names the file, the field, the line and column where known, and
//! what would be valid; nothing here panics on bad input.

mod constraints;
pub mod derived;
mod error;
pub mod lab_forms;
mod lab_words;
pub mod load;
pub mod overrides;
pub mod schema;
pub mod step_limits;
pub mod text;
mod valid;

pub use constraints::{MAX_DRYING_TIME_S, MAX_REPEATS};
pub use derived::Derived;
pub(crate) use load::ron_options;
pub use load::{
    DEFAULT_SCENE, DEFAULT_SCENE_NAME, SceneError, describe, describe_columns, load_scene,
    parse_scene, to_ron, to_ron_full,
};
pub use overrides::{apply_overrides, disable};
pub use schema::*;
pub use valid::ValidScene;
