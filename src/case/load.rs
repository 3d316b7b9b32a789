//! Reading a case file: TOML text → `Scene`, with `--set key=value` overrides and errors
//! that name the file, the key path, the line and what is allowed.

use super::builtin;
use super::presets;
use super::scene::{
    Formulation, Lattice, MaterialSpec, MaterialType, PlateModeSpec, PlateSpec, RegionSpec, Scene, Shape,
    VelocityProfile,
};
use crate::solver::core::integrate::Scheme;
use crate::solver::core::material::SeepageLaw;
use std::fmt;
use std::path::Path;
use toml_edit::{DocumentMut, Item, TableLike, Value};

/// A problem with a case file.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseError {
    /// File name (or `built-in:NAME`).
    pub file: String,
    /// Key path, e.g. `materials.water.density` (empty when it concerns the whole file).
    pub path: String,
    /// 1-based line, when known.
    pub line: Option<usize>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for CaseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
        }
        if !self.path.is_empty() {
            write!(f, ": `{}`", self.path)?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for CaseError {}

/// A case's source text and where it came from.
#[derive(Clone, Debug)]
pub struct CaseSource {
    /// File name for messages.
    pub file: String,
    /// TOML text.
    pub text: String,
}

/// The most `[[walls]]` a case may have (particle groups are 16-bit; the plate takes one).
pub const MAX_WALLS: usize = u16::MAX as usize - 1;

/// The largest case file the loader reads (64 MB).
pub const MAX_CASE_BYTES: u64 = 64 << 20;

/// Finds a case: a path to a file, or the name of a built-in case (a directory of that
/// name, such as an earlier run's output, does not hide the built-in case).
pub fn find_case(case: &str) -> Result<CaseSource, CaseError> {
    let path = Path::new(case);
    if path.is_file() || case.ends_with(".toml") {
        let fail = |message: String| CaseError { file: case.to_string(), path: String::new(), line: None, message };
        let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read the file: {e}")))?;
        if !meta.is_file() {
            return Err(fail("is not a regular file (a device, a pipe or a directory): a case is a TOML file".into()));
        }
        if meta.len() > MAX_CASE_BYTES {
            return Err(fail(format!("is {} bytes; a case file may have at most {MAX_CASE_BYTES}", meta.len())));
        }
        // read at most the limit, whatever the file grows to meanwhile
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .and_then(|f| std::io::Read::read_to_end(&mut std::io::Read::take(f, MAX_CASE_BYTES + 1), &mut bytes))
            .map_err(|e| fail(format!("cannot read the file: {e}")))?;
        if bytes.len() as u64 > MAX_CASE_BYTES {
            return Err(fail(format!("grew beyond {MAX_CASE_BYTES} bytes while being read")));
        }
        let text = String::from_utf8(bytes).map_err(|e| fail(format!("is not UTF-8 text: {e}")))?;
        return Ok(CaseSource { file: case.to_string(), text });
    }
    match builtin::get(case) {
        Some(b) => Ok(CaseSource { file: format!("cases/{}.toml", b.name), text: b.text.to_string() }),
        None => Err(CaseError {
            file: case.to_string(),
            path: String::new(),
            line: None,
            message: format!(
                "{}; built-in cases: {}",
                if path.is_dir() {
                    "is a directory, not a case file, and no built-in case has that name"
                } else {
                    "no such file and no built-in case of that name"
                },
                builtin::all().iter().map(|b| b.name).collect::<Vec<_>>().join(", ")
            ),
        }),
    }
}

/// Parses and validates a case, after applying `overrides` (`key.path=value`).
pub fn load_scene(src: &CaseSource, overrides: &[String]) -> Result<Scene, CaseError> {
    let err = |path: &str, line: Option<usize>, message: String| CaseError {
        file: src.file.clone(),
        path: path.to_string(),
        line,
        message,
    };
    let mut doc: DocumentMut = src.text.parse().map_err(|e: toml_edit::TomlError| {
        let line = e.span().map(|s| line_of(&src.text, s.start));
        err("", line, format!("not valid TOML: {}", e.message()))
    })?;
    for o in overrides {
        apply_override(&mut doc, o).map_err(|m| err(o.split('=').next().unwrap_or(""), None, m))?;
    }
    let before = doc.to_string();
    // A key that a `--set` gave has no line in the file: the message names the override
    // instead (a line of the file there would be an unrelated one).
    let set_keys: Vec<String> = overrides.iter().map(|o| override_path(o)).collect();
    let locate = |path: &str, line: Option<usize>, message: String| -> CaseError {
        let (found, file_line) = line_of_path(&src.text, path);
        let from_set = set_keys.iter().find(|k| {
            let under = |a: &str, b: &str| a == b || a.starts_with(&format!("{b}.")) || a.starts_with(&format!("{b}["));
            !k.is_empty() && (under(path, k) || (!found && under(k, path)))
        });
        match from_set {
            Some(k) => err(path, None, format!("{message} (from --set {k})")),
            None => err(path, line.or(file_line), message),
        }
    };
    resolve_presets(&mut doc).map_err(|(path, message)| locate(&path, None, message))?;
    let text = doc.to_string();
    // Lines in messages are those of the case as written: without the lines of preset values
    // (`before` → `text`) and of keys added by `--set` (the file → `before`).
    let preset_lines = line_map(&before, &text);
    let set_lines = line_map(&src.text, &before);
    let original = |l: usize| {
        let l = preset_lines.get(l - 1).copied().unwrap_or(l);
        set_lines.get(l - 1).copied().unwrap_or(l)
    };
    let de = toml::Deserializer::new(&text);
    let mut scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let line = inner.span().map(|s| original(line_of(&text, s.start)));
        let path = if path == "." { String::new() } else { path };
        let mut message = inner.message().to_string();
        if message == "wanted string or table"
            && let Some(allowed) = allowed_variants(&doc, &path)
        {
            message = format!("wanted a string: one of {allowed}");
        }
        if path.is_empty() { err(&path, line, message) } else { locate(&path, line, message) }
    })?;
    check(&scene).map_err(|(path, message)| locate(&path, None, message))?;
    scene.file = src.file.clone();
    Ok(scene)
}

/// The key path of a `--set KEY=VALUE` as the messages spell it: `regions.0.velocity` is
/// `regions[0].velocity`.
fn override_path(spec: &str) -> String {
    let key = spec.split_once('=').map_or(spec, |(k, _)| k).trim();
    let mut out = String::new();
    for part in key.split('.') {
        if !out.is_empty() && part.parse::<usize>().is_ok() {
            out.push_str(&format!("[{part}]"));
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(part);
        }
    }
    out
}

/// The variants of the enum at `path` (serde's "wanted string or table" names none): the
/// document re-parsed with a string there that no variant has, whose error lists them.
fn allowed_variants(doc: &DocumentMut, path: &str) -> Option<String> {
    let mut probe = doc.clone();
    // serde's `walls[0].slip` is `walls.0.slip` for --set
    let key = path.replace('[', ".").replace(']', "");
    apply_override(&mut probe, &format!("{key}=\"?\"")).ok()?;
    let text = probe.to_string();
    let e = serde_path_to_error::deserialize::<_, Scene>(toml::Deserializer::new(&text)).err()?;
    if e.path().to_string() != path {
        return None;
    }
    let message = e.into_inner().message().to_string();
    // "expected one of `a`, `b`, `c`", "expected `a` or `b`", "expected `a`"
    let list = message.split_once("expected ")?.1;
    Some(list.strip_prefix("one of ").unwrap_or(list).to_string())
}

/// Reads a case by path or built-in name and loads it.
pub fn load(case: &str, overrides: &[String]) -> Result<Scene, CaseError> {
    load_scene(&find_case(case)?, overrides)
}

/// Sets `a.b.0.c=value` in the document (a number segment indexes a list of tables such as
/// `regions`). The value is read as TOML (number, boolean, array, inline table, quoted
/// string); anything else is taken as a bare string.
fn apply_override(doc: &mut DocumentMut, spec: &str) -> Result<(), String> {
    let (key, raw) = spec.split_once('=').ok_or_else(|| format!("--set `{spec}`: expected KEY=VALUE"))?;
    let value: Value = raw.trim().parse().unwrap_or_else(|_| Value::from(raw.trim()));
    let parts: Vec<&str> = key.trim().split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("--set `{spec}`: empty key segment"));
    }
    let mut table: &mut dyn TableLike = doc.as_table_mut();
    let mut k = 0;
    while k + 1 < parts.len() {
        let part = parts[k];
        let index = parts[k + 1].parse::<usize>().ok();
        if table.get(part).is_none() && index.is_none() {
            table.insert(part, Item::Table(toml_edit::Table::new()));
        }
        let here = parts[..=k].join(".");
        let item = table.get_mut(part).ok_or_else(|| format!("--set `{spec}`: there is no `{here}`"))?;
        if let Some(idx) = index {
            let arr = item
                .as_array_of_tables_mut()
                .ok_or_else(|| format!("--set `{spec}`: `{here}` is not a list of tables"))?;
            let len = arr.len();
            table = arr
                .get_mut(idx)
                .ok_or_else(|| format!("--set `{spec}`: index {idx} is out of range (`{here}` has {len} entries)"))?;
            k += 2;
        } else {
            table = item.as_table_like_mut().ok_or_else(|| format!("--set `{spec}`: `{here}` is not a table"))?;
            k += 1;
        }
    }
    if k >= parts.len() {
        return Err(format!("--set `{spec}`: cannot replace a whole table"));
    }
    table.insert(parts[k], Item::Value(value));
    Ok(())
}

/// Fills each soil or elastic material that names a `preset` with the preset's values of
/// the keys it does not set itself; E and ν only if it sets neither K nor G, and ψ at most
/// the material's own φ (ψ ≤ φ is required). A `preset` that
/// is not a string, or a material without a valid `type`, is left for serde to report.
fn resolve_presets(doc: &mut DocumentMut) -> Result<(), (String, String)> {
    let Some(materials) = doc.get_mut("materials").and_then(Item::as_table_like_mut) else {
        return Ok(());
    };
    for (name, item) in materials.iter_mut() {
        let Some(m) = item.as_table_like_mut() else { continue };
        let Some(preset) = m.get("preset").and_then(Item::as_str).map(str::to_string) else { continue };
        let path = format!("materials.{}.preset", name.get());
        let kind = match m.get("type").and_then(Item::as_str) {
            Some("soil") => MaterialType::Soil,
            Some("elastic") => MaterialType::Elastic,
            Some("fluid") => return Err((path, "applies to soil and elastic materials only".into())),
            _ => continue,
        };
        let p = presets::find(&preset).map_err(|e| (path, e.to_string()))?;
        let sets_k_or_g = m.contains_key("bulk_modulus") || m.contains_key("shear_modulus");
        let own_phi = m.get("friction_angle").and_then(|i| i.as_float().or(i.as_integer().map(|v| v as f64)));
        for (key, v) in p.values(kind) {
            let skip = m.contains_key(key) || (sets_k_or_g && (key == "young_modulus" || key == "poisson_ratio"));
            let v = if key == "dilatancy_angle" { own_phi.map_or(v, |phi| v.min(phi.max(0.0))) } else { v };
            if !skip {
                m.insert(key, Item::Value(Value::from(v)));
            }
        }
    }
    Ok(())
}

/// For each line of `after` (`before` with lines inserted or changed in place), its 1-based
/// line in `before`; an inserted line maps to the line above it.
fn line_map(before: &str, after: &str) -> Vec<usize> {
    let old: Vec<&str> = before.lines().collect();
    let new: Vec<&str> = after.lines().collect();
    let mut j = 0;
    (0..new.len())
        .map(|i| {
            // Same line, or a changed one once no insertion is left.
            if old.get(j) == Some(&new[i]) || new.len() - i <= old.len().saturating_sub(j) {
                j += 1;
            }
            j.clamp(1, old.len().max(1))
        })
        .collect()
}

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].bytes().filter(|&b| b == b'\n').count() + 1
}

/// Line of the key at a path like `regions[1].shape.min` (the deepest part found), and
/// whether the whole path is in the text.
fn line_of_path(text: &str, path: &str) -> (bool, Option<usize>) {
    let Ok(doc) = toml_edit::ImDocument::parse(text) else { return (false, None) };
    let mut table: &dyn TableLike = doc.as_table();
    let mut span = None;
    let segments: Vec<&str> = path.split('.').collect();
    let mut found = 0;
    for (k, seg) in segments.iter().enumerate() {
        let (name, index) = match seg.split_once('[') {
            Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
            None => (*seg, None),
        };
        let Some((key, item)) = table.get_key_value(name) else {
            break;
        };
        span = key.span().or(span);
        match index {
            Some(i) => {
                let Some(t) = item.as_array_of_tables().and_then(|a| a.get(i)) else {
                    // an element of a plain array: the key's line
                    found = k + usize::from(item.as_array().is_some_and(|a| i < a.len()));
                    break;
                };
                span = t.span().or(span);
                table = t;
            }
            None => match item.as_table_like() {
                Some(t) => table = t,
                None => {
                    found = k + 1;
                    break;
                }
            },
        }
        found = k + 1;
    }
    (found == segments.len(), span.map(|s| line_of(text, s.start)))
}

type Check = Result<(), (String, String)>;

/// A number for a message, to 9 significant digits (0.052, not 0.052000000000000005): plain
/// for ordinary magnitudes, in exponent form (`1e-300`, `2.5e12`) for very small or large
/// ones, which would otherwise print hundreds of digits.
pub fn num(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return format!("{v}");
    }
    let r: f64 = format!("{v:.8e}").parse().unwrap_or(v);
    if (1e-4..1e9).contains(&r.abs()) { format!("{r}") } else { format!("{r:e}") }
}

/// A list of numbers for a message, each as [`num`] writes it.
pub fn nums(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", "))
}

/// Allowed magnitudes of the material keys, `(low, high)` inclusive: far beyond any soil,
/// water or solid, but narrow enough that the time step and the pressures stay representable
/// (1e-300 or 1e300 diverged at the first step).
pub const DENSITY_RANGE: (f64, f64) = (0.1, 1e5);
/// c0 of a fluid (m/s); the micro-channel cases use 0.01.
pub const SOUND_SPEED_RANGE: (f64, f64) = (1e-4, 1e5);
/// E, K and G of a solid (Pa).
pub const MODULUS_RANGE: (f64, f64) = (1.0, 1e13);
/// Cohesion of a soil (Pa): up to strong rock.
pub const COHESION_RANGE: (f64, f64) = (0.0, 1e10);
/// Dynamic viscosity of a fluid (Pa s): water 1e-3, up to pitch.
pub const VISCOSITY_RANGE: (f64, f64) = (0.0, 1e8);
/// Grain size of a porous soil (m): clay to boulders.
pub const GRAIN_SIZE_RANGE: (f64, f64) = (1e-7, 1.0);
/// Intrinsic permeability of a porous soil (m²): clay about 1e-18, gravel 1e-7.
pub const PERMEABILITY_RANGE: (f64, f64) = (1e-22, 1e-2);
/// Artificial viscosity α and β (dimensionless; 0.01-1 usual).
pub const ARTIFICIAL_VISCOSITY_RANGE: (f64, f64) = (0.0, 100.0);
/// The particle spacing (m); the micro-channel cases use 2.5e-5.
pub const DX_RANGE: (f64, f64) = (1e-6, 1e3);
/// The longest case name (bytes): output files are `NAME_NNNN.vtu` and their temporaries.
pub const MAX_NAME_LEN: usize = 100;

fn positive(path: &str, v: f64) -> Check {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err((path.into(), format!("is {}; must be a finite number > 0", num(v))))
    }
}

fn non_negative(path: &str, v: f64) -> Check {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err((path.into(), format!("is {}; must be a finite number >= 0", num(v))))
    }
}

fn finite(path: &str, v: f64, unit: &str) -> Check {
    if v.is_finite() { Ok(()) } else { Err((path.into(), format!("is {}; must be a finite number ({unit})", num(v)))) }
}

/// A positive value within `range` (inclusive), `unit` for the message.
fn magnitude(path: &str, v: f64, (lo, hi): (f64, f64), unit: &str) -> Check {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((path.into(), format!("is {}; must be in [{}, {}] {unit}", num(v), num(lo), num(hi))))
    }
}

/// A case name makes the output files' names: a short name of letters, digits, `_`, `-` and
/// `.`, not starting with `.` or `-`.
fn check_name(name: &str) -> Check {
    let bad = name.chars().find(|c| !(c.is_alphanumeric() || matches!(c, '_' | '-' | '.')));
    let message = if name.trim().is_empty() {
        "is empty; must be a name (letters, digits, `_`, `-`, `.`)".to_string()
    } else if name.len() > MAX_NAME_LEN {
        format!("has {} bytes; must have at most {MAX_NAME_LEN} (it names the output files)", name.len())
    } else if let Some(c) = bad {
        format!("contains {c:?}; must have only letters, digits, `_`, `-` and `.` (it names the output files)")
    } else if name.starts_with(['.', '-']) {
        "must not start with `.` or `-` (it names the output files)".to_string()
    } else {
        return Ok(());
    };
    Err(("name".into(), message))
}

fn vector(path: &str, v: &[f64], dim: usize, allow_empty: bool) -> Check {
    if (allow_empty && v.is_empty()) || (v.len() == dim && v.iter().all(|x| x.is_finite())) {
        Ok(())
    } else {
        Err((
            path.into(),
            format!("has {} components {}; must be {dim} finite numbers (dimension = {dim})", v.len(), nums(v)),
        ))
    }
}

fn check_shape(path: &str, s: &Shape, dim: usize) -> Check {
    if let Shape::Polygon { points } = s {
        if dim != 2 {
            return Err((format!("{path}.type"), "\"polygon\" is for 2D cases".into()));
        }
        if points.len() < 3 || points.iter().flatten().any(|c| !c.is_finite()) {
            return Err((
                format!("{path}.points"),
                format!("has {} corners; needs at least 3 [x, y] pairs of finite numbers", points.len()),
            ));
        }
        let n = points.len();
        let area: f64 =
            (0..n).map(|k| points[k][0] * points[(k + 1) % n][1] - points[(k + 1) % n][0] * points[k][1]).sum();
        if area.abs() < 1e-12 {
            return Err((format!("{path}.points"), "enclose no area".into()));
        }
        return Ok(());
    }
    let (min, max) = s.bounds();
    let (min, max) = (&min, &max);
    vector(&format!("{path}.min"), min, dim, false)?;
    vector(&format!("{path}.max"), max, dim, false)?;
    for a in 0..dim {
        if max[a] <= min[a] {
            return Err((
                format!("{path}.max"),
                format!("must be greater than min on every axis (axis {a}: {} <= {})", num(max[a]), num(min[a])),
            ));
        }
    }
    Ok(())
}

fn in_range(path: &str, v: f64, lo: f64, hi: f64, what: &str) -> Check {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((path.into(), format!("is {}; must be {what}", num(v))))
    }
}

/// Checks one material spec, e.g. one edited in the app: `Err("PATH.key: message")`.
pub fn check_material_spec(path: &str, m: &MaterialSpec) -> Result<(), String> {
    check_material(path, m).map_err(|(key, msg)| format!("{key}: {msg}"))
}

/// Type-specific keys of a material: required ones present, ranges, and no key of another type.
fn check_material(p: &str, m: &MaterialSpec) -> Check {
    let kind = match m.kind {
        MaterialType::Fluid => "fluid",
        MaterialType::Soil => "soil",
        MaterialType::Elastic => "elastic",
    };
    let fluid_keys =
        [("sound_speed", m.sound_speed.is_some()), ("eos", m.eos.is_some()), ("viscosity", m.viscosity.is_some())];
    let solid_keys = [
        ("young_modulus", m.young_modulus.is_some()),
        ("poisson_ratio", m.poisson_ratio.is_some()),
        ("bulk_modulus", m.bulk_modulus.is_some()),
        ("shear_modulus", m.shear_modulus.is_some()),
        ("artificial_stress", m.artificial_stress.is_some()),
        ("artificial_stress_n", m.artificial_stress_n.is_some()),
        ("preset", m.preset.is_some()),
        ("hourglass", m.hourglass.is_some()),
        ("hourglass_stiffness", m.hourglass_stiffness.is_some()),
    ];
    let elastic_keys = [("formulation", m.formulation.is_some())];
    let porous_keys = [
        ("porosity", m.porosity.is_some()),
        ("grain_size", m.grain_size.is_some()),
        ("permeability", m.permeability.is_some()),
        ("seepage_law", m.seepage_law.is_some()),
    ];
    let soil_keys = [
        ("cohesion", m.cohesion.is_some()),
        ("friction_angle", m.friction_angle.is_some()),
        ("dilatancy_angle", m.dilatancy_angle.is_some()),
        ("flow_rule", m.flow_rule.is_some()),
    ];
    let foreign: Vec<&(&str, bool)> = match m.kind {
        MaterialType::Fluid => {
            solid_keys.iter().chain(soil_keys.iter()).chain(elastic_keys.iter()).chain(porous_keys.iter()).collect()
        }
        MaterialType::Soil => fluid_keys.iter().chain(elastic_keys.iter()).collect(),
        MaterialType::Elastic => fluid_keys.iter().chain(soil_keys.iter()).collect(),
    };
    if let Some((key, _)) = foreign.iter().find(|(_, set)| *set) {
        return Err((format!("{p}.{key}"), format!("does not apply to type = \"{kind}\"")));
    }
    if let Some(name) = &m.preset {
        presets::find(name).map_err(|e| (format!("{p}.preset"), e.to_string()))?;
    }
    magnitude(&format!("{p}.density"), m.density, DENSITY_RANGE, "kg/m³")?;
    non_negative(&format!("{p}.alpha"), m.alpha.unwrap_or(0.0))?;
    check_porous(p, m)?;
    non_negative(&format!("{p}.beta"), m.beta.unwrap_or(0.0))?;
    magnitude(&format!("{p}.beta"), m.beta.unwrap_or(0.0), ARTIFICIAL_VISCOSITY_RANGE, "")?;
    magnitude(&format!("{p}.alpha"), m.alpha.unwrap_or(0.0), ARTIFICIAL_VISCOSITY_RANGE, "")?;
    match m.kind {
        MaterialType::Fluid => {
            let c = m.sound_speed.ok_or_else(|| {
                (format!("{p}.sound_speed"), "is required for type = \"fluid\" (m/s, > 0)".to_string())
            })?;
            magnitude(&format!("{p}.sound_speed"), c, SOUND_SPEED_RANGE, "m/s")?;
            non_negative(&format!("{p}.viscosity"), m.viscosity.unwrap_or(0.0))?;
            magnitude(&format!("{p}.viscosity"), m.viscosity.unwrap_or(0.0), VISCOSITY_RANGE, "Pa s")?;
        }
        MaterialType::Soil | MaterialType::Elastic => {
            match (m.young_modulus, m.poisson_ratio, m.bulk_modulus, m.shear_modulus) {
                (Some(e), Some(nu), None, None) => {
                    magnitude(&format!("{p}.young_modulus"), e, MODULUS_RANGE, "Pa")?;
                    in_range(&format!("{p}.poisson_ratio"), nu, 0.0, 0.499, "in [0, 0.499]")?;
                }
                (None, None, Some(k), Some(g)) => {
                    magnitude(&format!("{p}.bulk_modulus"), k, MODULUS_RANGE, "Pa")?;
                    magnitude(&format!("{p}.shear_modulus"), g, MODULUS_RANGE, "Pa")?;
                }
                _ => {
                    return Err((
                        format!("{p}.young_modulus"),
                        "give either young_modulus and poisson_ratio, or bulk_modulus and shear_modulus".into(),
                    ));
                }
            }
            in_range(&format!("{p}.artificial_stress"), m.artificial_stress.unwrap_or(0.0), 0.0, 1.0, "in [0, 1]")?;
            in_range(
                &format!("{p}.artificial_stress_n"),
                m.artificial_stress_n.unwrap_or(2.55),
                0.5,
                10.0,
                "in [0.5, 10]",
            )?;
            in_range(&format!("{p}.hourglass"), m.hourglass.unwrap_or(0.0), 0.0, 100.0, "in [0, 100]")?;
            in_range(&format!("{p}.hourglass_stiffness"), m.hourglass_stiffness.unwrap_or(0.0), 0.0, 1.0, "in [0, 1]")?;
            if m.formulation == Some(Formulation::TotalLagrangian) && m.hourglass_stiffness.is_some() {
                return Err((
                    format!("{p}.hourglass_stiffness"),
                    "does not apply to formulation = \"total_lagrangian\" (its `hourglass` is a stiffness already)"
                        .to_string(),
                ));
            }
            if m.kind == MaterialType::Soil {
                let c = m.cohesion.ok_or_else(|| {
                    (format!("{p}.cohesion"), "is required for type = \"soil\" (Pa, >= 0)".to_string())
                })?;
                non_negative(&format!("{p}.cohesion"), c)?;
                magnitude(&format!("{p}.cohesion"), c, COHESION_RANGE, "Pa")?;
                let phi = m.friction_angle.ok_or_else(|| {
                    (format!("{p}.friction_angle"), "is required for type = \"soil\" (degrees, in [0, 89])".to_string())
                })?;
                in_range(&format!("{p}.friction_angle"), phi, 0.0, 89.0, "in [0, 89] degrees")?;
                let psi = m.dilatancy_angle.unwrap_or(0.0);
                in_range(&format!("{p}.dilatancy_angle"), psi, 0.0, phi, "in [0, friction_angle] degrees")?;
                if phi == 0.0 && c == 0.0 {
                    return Err((format!("{p}.cohesion"), "a soil with c = 0 and φ = 0 has no strength".into()));
                }
            }
        }
    }
    Ok(())
}

/// The pore structure of a soil or elastic material: porosity in (0, 1), what the seepage law
/// needs, and no seepage key without a porosity.
fn check_porous(p: &str, m: &MaterialSpec) -> Check {
    let Some(n) = m.porosity else {
        let stray = [
            ("grain_size", m.grain_size.is_some()),
            ("permeability", m.permeability.is_some()),
            ("seepage_law", m.seepage_law.is_some()),
        ];
        if let Some((key, _)) = stray.iter().find(|(_, set)| *set) {
            return Err((
                format!("{p}.{key}"),
                "applies to porous materials only: give porosity (0 < n < 1) too".into(),
            ));
        }
        return Ok(());
    };
    if !(n.is_finite() && n > 0.0 && n < 1.0) {
        return Err((format!("{p}.porosity"), format!("is {}; must be in (0, 1), exclusive", num(n))));
    }
    if m.formulation == Some(Formulation::TotalLagrangian) {
        return Err((
            format!("{p}.porosity"),
            "a total-Lagrangian body cannot be porous (use updated_lagrangian)".into(),
        ));
    }
    if let Some(d) = m.grain_size {
        positive(&format!("{p}.grain_size"), d).map_err(|(k, msg)| (k, format!("{msg} (m)")))?;
        magnitude(&format!("{p}.grain_size"), d, GRAIN_SIZE_RANGE, "m")?;
    }
    if let Some(k) = m.permeability {
        positive(&format!("{p}.permeability"), k).map_err(|(key, msg)| (key, format!("{msg} (m², intrinsic)")))?;
        magnitude(&format!("{p}.permeability"), k, PERMEABILITY_RANGE, "m², intrinsic")?;
    }
    let law = m.seepage_law.unwrap_or_default();
    let needs_d = match law {
        SeepageLaw::Darcy => {
            if m.permeability.is_none() {
                return Err((format!("{p}.permeability"), "is required with seepage_law = \"darcy\" (intrinsic permeability, m², > 0); or choose kozeny_carman, ergun or den_adel with grain_size".into()));
            }
            false
        }
        SeepageLaw::KozenyCarman => m.permeability.is_none(),
        SeepageLaw::Ergun | SeepageLaw::DenAdel => true,
    };
    if needs_d && m.grain_size.is_none() {
        return Err((
            format!("{p}.grain_size"),
            format!("is required with seepage_law = \"{}\" (m, > 0)", law_name(law)),
        ));
    }
    Ok(())
}

fn law_name(l: SeepageLaw) -> &'static str {
    match l {
        SeepageLaw::Darcy => "darcy",
        SeepageLaw::KozenyCarman => "kozeny_carman",
        SeepageLaw::Ergun => "ergun",
        SeepageLaw::DenAdel => "den_adel",
    }
}

/// Density diffusion needs a scheme that is stable for diffusion: the modified Verlet
/// scheme's central time difference amplifies it (a water column at rest, hydrostatic with
/// δ = 0.1, diverged after 2.3 s). Scenes with porous soil keep it (the seepage cases run
/// Verlet with δ = 0.1 on the pore water's intrinsic density, which the drag holds to the
/// soil, and stay stable).
fn check_diffusion_scheme(s: &Scene) -> Check {
    let sv = &s.solver;
    let porous = s.materials.values().any(|m| m.porosity.is_some());
    if sv.density_diffusion > 0.0 && sv.scheme == Scheme::Verlet && !porous {
        return Err((
            "solver.density_diffusion".into(),
            format!(
                "is {} with solver.scheme = \"verlet\", whose central time difference amplifies the \
                 diffusion term instead of damping it (the run diverges); set solver.scheme = \"leapfrog\", or density_diffusion = 0",
                num(sv.density_diffusion)
            ),
        ));
    }
    Ok(())
}

/// A scene with porous soil: water to fill its pores (one fluid, viscous), no density
/// diffusion, no geostatic start on it.
fn check_seepage(s: &Scene) -> Check {
    let region_of = |name: &String| s.regions.iter().any(|r| &r.material == name);
    let fluids: Vec<(&String, &MaterialSpec)> =
        s.materials.iter().filter(|(n, m)| m.kind == MaterialType::Fluid && region_of(n)).collect();
    let porous: Vec<&String> =
        s.materials.iter().filter(|(n, m)| m.porosity.is_some() && region_of(n)).map(|(n, _)| n).collect();
    if let Some(plate) = &s.plate
        && plate.permeable
        && (porous.is_empty() || fluids.is_empty())
    {
        return Err(("plate.permeable".into(), "applies to scenes of water and porous soil only".into()));
    }
    let Some(first) = porous.first() else { return Ok(()) };
    let key = format!("materials.{first}.porosity");
    match fluids.as_slice() {
        [] => {
            return Err((
                key,
                "a porous soil needs water in its pores: add a fluid region overlapping it, or remove porosity for dry soil".into(),
            ));
        }
        [(name, m)] => {
            if m.viscosity.unwrap_or(0.0) <= 0.0 {
                return Err((
                    format!("materials.{name}.viscosity"),
                    "the pore water of a porous soil needs a viscosity > 0 (Pa s; the drag is μ/k): 1e-3 for water"
                        .into(),
                ));
            }
        }
        _ => return Err((key, "seepage takes one fluid material as the pore water; this scene has several".into())),
    }
    if let Some(k) = s.regions.iter().position(|r| (r.geostatic || r.k0.is_some()) && porous.contains(&&r.material)) {
        return Err((
            format!("regions[{k}].geostatic"),
            "a geostatic start on porous soil is not supported (its buoyant weight depends on the water): settle it with [damping] instead".into(),
        ));
    }
    Ok(())
}

/// Semantic checks: ranges, references between sections, keys that do not apply.
fn check(s: &Scene) -> Check {
    let dim = s.dimension;
    if dim != 2 && dim != 3 {
        return Err(("dimension".into(), format!("is {dim}; must be 2 or 3")));
    }
    check_name(&s.name)?;
    let sv = &s.solver;
    magnitude("solver.dx", sv.dx, DX_RANGE, "m")?;
    if !(sv.h_factor >= 0.5 && sv.h_factor <= 3.0) {
        return Err(("solver.h_factor".into(), format!("is {}; must be in [0.5, 3]", num(sv.h_factor))));
    }
    if !(sv.cfl > 0.0 && sv.cfl <= 1.0) {
        return Err(("solver.cfl".into(), format!("is {}; must be in (0, 1]", num(sv.cfl))));
    }
    if let Some(dt) = sv.dt {
        positive("solver.dt", dt)?;
    }
    positive("solver.end_time", sv.end_time)?;
    vector("solver.gravity", &sv.gravity, dim, true)?;
    non_negative("solver.gravity_ramp", sv.gravity_ramp)?;
    if !(sv.xsph >= 0.0 && sv.xsph <= 1.0) {
        return Err(("solver.xsph".into(), format!("is {}; must be in [0, 1]", num(sv.xsph))));
    }
    if !(sv.density_diffusion >= 0.0 && sv.density_diffusion <= 1.0) {
        return Err((
            "solver.density_diffusion".into(),
            format!("is {}; must be in [0, 1]", num(sv.density_diffusion)),
        ));
    }
    check_diffusion_scheme(s)?;
    non_negative("output.interval", s.output.interval)?;
    if !s.domain.periodic.is_empty() && s.domain.periodic.len() != dim {
        return Err(("domain.periodic".into(), format!("has {} entries; must have {dim}", s.domain.periodic.len())));
    }
    if let Some(m) = &s.domain.min {
        vector("domain.min", m, dim, false)?;
    }
    if let Some(m) = &s.domain.max {
        vector("domain.max", m, dim, false)?;
    }
    if let (Some(lo), Some(hi)) = (&s.domain.min, &s.domain.max) {
        for a in 0..dim {
            if hi[a] <= lo[a] {
                return Err(("domain.max".into(), format!("must be greater than domain.min on axis {a}")));
            }
        }
    }
    let support = sv.kernel.support_factor() * sv.h_factor * sv.dx;
    for (a, &p) in s.domain.periodic.iter().enumerate() {
        if p {
            let (Some(lo), Some(hi)) = (&s.domain.min, &s.domain.max) else {
                return Err(("domain.periodic".into(), "a periodic axis needs domain.min and domain.max".into()));
            };
            if hi[a] - lo[a] < 3.0 * support {
                return Err((
                    "domain.max".into(),
                    format!(
                        "the periodic length on axis {a} is {}; must be at least three kernel supports ({})",
                        num(hi[a] - lo[a]),
                        num(3.0 * support)
                    ),
                ));
            }
        }
    }
    if s.materials.is_empty() {
        return Err(("materials".into(), "at least one material is needed".into()));
    }
    for (name, m) in &s.materials {
        let p = format!("materials.{name}");
        check_material(&p, m)?;
    }
    if s.regions.is_empty() {
        return Err(("regions".into(), "at least one region of particles is needed".into()));
    }
    for (k, r) in s.regions.iter().enumerate() {
        let p = format!("regions[{k}]");
        if !s.materials.contains_key(&r.material) {
            return Err((
                format!("{p}.material"),
                format!(
                    "`{}` is not a material of this case; materials: {}",
                    r.material,
                    s.materials.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            ));
        }
        if matches!(r.shape, Shape::Container { .. }) {
            return Err((
                format!("{p}.shape.type"),
                "a region must be a \"box\" or a \"polygon\" (\"container\" is for walls)".into(),
            ));
        }
        if matches!(r.shape, Shape::Polygon { .. }) && r.lattice == Lattice::Hexagonal {
            return Err((
                format!("{p}.lattice"),
                "\"hexagonal\" fills boxes only; a polygon takes the square lattice".into(),
            ));
        }
        check_shape(&format!("{p}.shape"), &r.shape, dim)?;
        vector(&format!("{p}.velocity"), &r.velocity, dim, true)?;
        let mk = s.materials[&r.material].kind;
        if r.hydrostatic && mk != MaterialType::Fluid {
            return Err((
                format!("{p}.hydrostatic"),
                "applies to fluid regions only (use geostatic for solids)".into(),
            ));
        }
        if (r.geostatic || r.k0.is_some()) && mk == MaterialType::Fluid {
            return Err((
                format!("{p}.{}", if r.geostatic { "geostatic" } else { "k0" }),
                "applies to soil and elastic regions only (use hydrostatic for fluids)".into(),
            ));
        }
        if let Some(k0) = r.k0 {
            in_range(&format!("{p}.k0"), k0, 0.0, 10.0, "in [0, 10]")?;
        }
        if r.lattice == Lattice::Hexagonal {
            if dim != 2 {
                return Err((
                    format!("{p}.lattice"),
                    "\"hexagonal\" is for 2D cases; 3D regions use \"square\"".into(),
                ));
            }
            let geostatic = s.regions.iter().any(|q| q.geostatic);
            let solid = |q: &&RegionSpec| s.materials.get(&q.material).is_some_and(|m| m.kind != MaterialType::Fluid);
            if geostatic && s.regions.iter().filter(solid).any(|q| q.lattice != Lattice::Hexagonal) {
                return Err((
                    format!("{p}.lattice"),
                    "a geostatic start sums the weight column by column, so it needs every solid region on the same lattice".into(),
                ));
            }
        }
        if let Some(VelocityProfile::CantileverMode { amplitude, length, clamp_x }) = &r.velocity_profile {
            non_negative(&format!("{p}.velocity_profile.amplitude"), *amplitude)?;
            positive(&format!("{p}.velocity_profile.length"), *length)?;
            finite(&format!("{p}.velocity_profile.clamp_x"), *clamp_x, "m, the x of the clamp")?;
            if mk == MaterialType::Fluid {
                return Err((format!("{p}.velocity_profile"), "cantilever_mode applies to solid regions".into()));
            }
        }
    }
    for (name, d) in [("soil", &s.damping.soil), ("water", &s.damping.water)] {
        if let Some(d) = d {
            in_range(&format!("damping.{name}.coefficient"), d.coefficient, 0.0, 10.0, "in [0, 10]")?;
            non_negative(&format!("damping.{name}.until"), d.until)?;
        }
    }
    // wall groups are 16-bit (the plate takes one more)
    if s.walls.len() > MAX_WALLS {
        return Err(("walls".into(), format!("{} walls; at most {MAX_WALLS}", s.walls.len())));
    }
    for (k, w) in s.walls.iter().enumerate() {
        let p = format!("walls[{k}]");
        check_shape(&format!("{p}.shape"), &w.shape, dim)?;
        vector(&format!("{p}.velocity"), &w.velocity, dim, true)?;
        if let Some(l) = w.layers
            && !(1..=20).contains(&l)
        {
            return Err((format!("{p}.layers"), format!("is {l}; must be in 1..=20")));
        }
    }
    if let Some(plate) = &s.plate {
        check_plate(plate, s)?;
    }
    check_total_lagrangian(s)?;
    check_seepage(s)?;
    check_kerr(s)?;
    Ok(())
}

/// `[kerr]`: a 2D case with a plate; a preset or c, k and G in range; an impact plate that
/// starts moving down.
fn check_kerr(s: &Scene) -> Check {
    let Some(spec) = &s.kerr else { return Ok(()) };
    crate::kerr::resolve(spec)?;
    if s.dimension != 2 {
        return Err(("kerr".into(), "the Kerr strip model is plane strain: 2D cases only (dimension = 2)".into()));
    }
    let Some(plate) = &s.plate else {
        return Err(("kerr".into(), "needs a [plate]: the model predicts the plate's settlement or force".into()));
    };
    if plate.mode == PlateModeSpec::Impact && plate.initial_speed.unwrap_or(0.0) < 0.0 {
        return Err((
            "plate.initial_speed".into(),
            "must be >= 0 (m/s, downward) with [kerr]: the model starts at first contact".into(),
        ));
    }
    Ok(())
}

/// A total-Lagrangian body keeps its neighbours of the start, so it may share the scene only
/// with walls: contact with other particles, a plate or periodic wrapping is not modelled.
fn check_total_lagrangian(s: &Scene) -> Check {
    let Some((name, _)) = s.materials.iter().find(|(_, m)| m.formulation == Some(Formulation::TotalLagrangian)) else {
        return Ok(());
    };
    let key = format!("materials.{name}.formulation");
    if let Some(other) = s.regions.iter().map(|r| &r.material).find(|m| *m != name) {
        return Err((
            key,
            format!(
                "\"total_lagrangian\" bodies do not touch other particles yet; region material \"{other}\" shares the scene (use \"updated_lagrangian\")"
            ),
        ));
    }
    if s.plate.is_some() {
        return Err((key, "\"total_lagrangian\" bodies cannot be loaded by a [plate] yet".into()));
    }
    if let Some(k) = s.regions.iter().position(|r| r.geostatic || r.k0.is_some()) {
        return Err((
            format!("regions[{k}].geostatic"),
            "a total-Lagrangian body's stress follows from its deformation, so it takes no prescribed start stress; settle it under gravity with [damping] soil instead".into(),
        ));
    }
    if s.domain.periodic.iter().any(|&p| p) {
        return Err((key, "\"total_lagrangian\" bodies do not wrap across periodic sides".into()));
    }
    Ok(())
}

/// The `[plate]` section: shape, mode-specific keys and their ranges.
fn check_plate(pl: &PlateSpec, s: &Scene) -> Check {
    if !matches!(pl.shape, Shape::Box { .. }) {
        return Err(("plate.shape.type".into(), "a plate must be a \"box\"".into()));
    }
    check_shape("plate.shape", &pl.shape, s.dimension)?;
    non_negative("plate.start", pl.start)?;
    if let Some(dt) = pl.log_interval {
        positive("plate.log_interval", dt)?;
    }
    let (mode, foreign) = match pl.mode {
        PlateModeSpec::Velocity => (
            "velocity",
            [
                ("mass", pl.mass.is_some()),
                ("initial_speed", pl.initial_speed.is_some()),
                ("load", pl.load.is_some()),
                ("load_ramp", pl.load_ramp.is_some()),
            ]
            .to_vec(),
        ),
        PlateModeSpec::Impact => (
            "impact",
            [
                ("speed", pl.speed.is_some()),
                ("schedule", pl.schedule.is_some()),
                ("max_settlement", pl.max_settlement.is_some()),
            ]
            .to_vec(),
        ),
    };
    if let Some((key, _)) = foreign.iter().find(|(_, set)| *set) {
        return Err((format!("plate.{key}"), format!("does not apply to mode = \"{mode}\"")));
    }
    match pl.mode {
        PlateModeSpec::Velocity => {
            match (&pl.speed, &pl.schedule) {
                (Some(v), None) => non_negative("plate.speed", *v)?,
                (None, Some(sch)) => {
                    if sch.is_empty() {
                        return Err(("plate.schedule".into(), "needs at least one [time, speed] pair".into()));
                    }
                    for (k, [t, v]) in sch.iter().enumerate() {
                        non_negative(&format!("plate.schedule[{k}]"), *t)?;
                        non_negative(&format!("plate.schedule[{k}]"), *v)?;
                        if k > 0 && *t <= sch[k - 1][0] {
                            return Err((format!("plate.schedule[{k}]"), "times must increase".into()));
                        }
                    }
                }
                (Some(_), Some(_)) => return Err(("plate.schedule".into(), "give speed or schedule, not both".into())),
                (None, None) => {
                    return Err((
                        "plate.speed".into(),
                        "is required for mode = \"velocity\" (m/s, >= 0; or a schedule)".into(),
                    ));
                }
            }
            if let Some(m) = pl.max_settlement {
                positive("plate.max_settlement", m)?;
            }
        }
        PlateModeSpec::Impact => {
            let m = pl.mass.ok_or_else(|| {
                ("plate.mass".to_string(), "is required for mode = \"impact\" (kg/m in 2D, kg in 3D, > 0)".into())
            })?;
            positive("plate.mass", m)?;
            let v = pl.initial_speed.unwrap_or(0.0);
            if !v.is_finite() {
                return Err(("plate.initial_speed".into(), format!("is {}; must be a finite speed in m/s", num(v))));
            }
            if let Some(q) = pl.load {
                non_negative("plate.load", q)?;
            }
            if let Some(r) = pl.load_ramp {
                non_negative("plate.load_ramp", r)?;
                if pl.load.is_none() {
                    return Err(("plate.load_ramp".into(), "needs a plate.load to ramp (Pa)".into()));
                }
            }
        }
    }
    Ok(())
}
