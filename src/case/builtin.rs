//! The case files of `cases/`, compiled into the binary so that `tanah run NAME` works from
//! any folder.

/// A built-in case.
#[derive(Clone, Copy, Debug)]
pub struct Builtin {
    /// Name (the file stem).
    pub name: &'static str,
    /// The TOML text.
    pub text: &'static str,
}

macro_rules! cases {
    ($($name:literal),* $(,)?) => {
        &[$(Builtin { name: $name, text: include_str!(concat!("../../cases/", $name, ".toml")) }),*]
    };
}

static ALL: &[Builtin] = cases![
    "dam_break",
    "dam_break_3d",
    "hydrostatic",
    "tank_fill",
    "poiseuille",
    "couette",
    "oscillating_plate",
    "geostatic",
    "column_collapse",
    "column_collapse_3d",
    "cohesive_block",
    "vertical_cut",
    "slope",
    "footing_prandtl",
    "footing_frictional",
    "plate_load",
    "impact",
    "impact_kerr",
    "footing_3d",
    "darcy_column",
    "submerged_column",
    "terzaghi",
    "seepage_embankment",
    "stage_rise",
    "flood_steady",
    "embankment",
    "embankment_quick",
    "embankment_flood_quick",
    "rapid_drawdown",
];

/// Every built-in case.
pub fn all() -> &'static [Builtin] {
    ALL
}

/// The built-in case of that name.
pub fn get(name: &str) -> Option<&'static Builtin> {
    ALL.iter().find(|b| b.name == name)
}

/// The `description` line of a built-in case.
pub fn description(b: &Builtin) -> String {
    b.text
        .lines()
        .find_map(|l| l.strip_prefix("description = "))
        .map(|d| d.trim().trim_matches('"').to_string())
        .unwrap_or_default()
}
