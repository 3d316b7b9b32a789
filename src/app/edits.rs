//! What the lecturer edits: the scene as changed in the panels, where it came from, the
//! edits that wait for a reset, the material edits the solver refused, the soil presets and
//! the solver threads; and the check an edited scene passes before it is rebuilt.

use crate::case::Scene;
use crate::case::load::{CaseSource, load_scene};
use crate::case::presets::{Preset, presets};
use crate::case::scene::MaterialSpec;
use std::collections::BTreeMap;

/// The parameters panel's state.
pub(super) struct Edits {
    /// The scene as edited in the panels.
    pub scene: Scene,
    /// Where the scene came from (file or `cases/NAME.toml`).
    pub source: String,
    /// An edit waits for a reset (geometry, resolution, kernel, density).
    pub reset_pending: bool,
    /// Per material name: why the last edit was not applied.
    pub material_errors: BTreeMap<String, String>,
    /// Per material name: the spec last sent to the solver (a refused edit reverts to it).
    pub applied_specs: BTreeMap<String, MaterialSpec>,
    /// Solver threads asked for.
    pub threads: usize,
    /// The soil presets (empty if the embedded file were broken; the message says so).
    pub presets: Vec<Preset>,
}

impl Edits {
    /// The edits of `scene`, none made yet; the message says why the presets are missing.
    pub fn new(scene: Scene, source: String, threads: usize) -> (Self, Option<String>) {
        let (presets, preset_error) = match presets() {
            Ok(p) => (p, None),
            Err(e) => (Vec::new(), Some(e.to_string())),
        };
        let applied_specs = scene.materials.clone();
        let edits = Edits {
            scene,
            source,
            reset_pending: false,
            material_errors: BTreeMap::new(),
            applied_specs,
            threads,
            presets,
        };
        (edits, preset_error)
    }

    /// The edited scene, checked, to rebuild from; the edits then count as applied.
    pub fn checked(&mut self) -> Result<Scene, String> {
        let scene = checked_scene(&self.scene)?;
        self.reset_pending = false;
        self.material_errors.clear();
        self.applied_specs = self.scene.materials.clone();
        Ok(scene)
    }
}

/// Validates an edited scene with every check of the case loader (via its TOML text), so
/// that a bad value is reported with its key path instead of failing in the build.
pub fn checked_scene(scene: &Scene) -> Result<Scene, String> {
    let text = toml::to_string(scene).map_err(|e| format!("cannot write the scene as TOML: {e}"))?;
    let src = CaseSource { file: format!("(edited) {}", scene.name), text };
    let mut checked = load_scene(&src, &[]).map_err(|e| e.to_string())?;
    // still the case file it came from (for the builder's messages)
    checked.file = scene.file.clone();
    crate::case::build::check_spacing(&checked)?;
    Ok(checked)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::{builtin, load};

    #[test]
    fn every_built_in_case_survives_the_edit_check_unchanged() {
        for b in builtin::all() {
            let scene = load(b.name, &[]).unwrap();
            let checked = checked_scene(&scene).unwrap_or_else(|e| panic!("{}: {e}", b.name));
            assert_eq!(checked, scene, "{}", b.name);
        }
    }

    #[test]
    fn an_edited_value_out_of_range_is_named() {
        let mut scene = load("column_collapse", &[]).unwrap();
        scene.materials.get_mut("bars").unwrap().friction_angle = Some(95.0);
        let e = checked_scene(&scene).unwrap_err();
        assert!(e.contains("materials.bars.friction_angle") && e.contains("[0, 89]"), "{e}");
        let mut scene = load("column_collapse", &[]).unwrap();
        scene.solver.dx = 0.003;
        let e = checked_scene(&scene).unwrap_err();
        assert!(e.contains("whole multiples of dx"), "{e}");
    }
}
