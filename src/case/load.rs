//! Loading a case: find it (a file or a built-in case), parse it, check it. Errors name the
//! file, the key path, the line and what is allowed.

use super::check;
use super::parse;
use super::scene::Scene;

pub use super::check::{MAX_WALLS, check_material_spec};
pub use super::message::CaseError;
pub use super::source::{CaseSource, MAX_CASE_BYTES, find_case};

/// Parses and checks a case, after applying `overrides` (`key.path=value`).
pub fn load_scene(src: &CaseSource, overrides: &[String]) -> Result<Scene, CaseError> {
    let (mut scene, at) = parse::parse(src, overrides)?;
    let kerr = check::check(&scene).map_err(|(path, message)| at.locate(&path, None, message))?;
    if let Some(spec) = &mut scene.kerr {
        spec.resolved = kerr;
    }
    scene.file = src.file.clone();
    Ok(scene)
}

/// Reads a case by path or built-in name and loads it.
pub fn load(case: impl AsRef<std::ffi::OsStr>, overrides: &[String]) -> Result<Scene, CaseError> {
    load_scene(&find_case(case)?, overrides)
}
