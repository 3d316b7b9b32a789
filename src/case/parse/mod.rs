//! Parsing a case: TOML text, `--set` overrides and soil presets → `Scene`, with errors that
//! name the line of the case as written (or the override that gave the key).

mod lines;
mod overrides;

use super::message::{CaseError, num};
use super::presets;
use super::scene::{MaterialType, Scene};
use super::source::CaseSource;
use lines::{line_map, line_of, line_of_path};
use overrides::{apply_override, override_path};
use toml_edit::{DocumentMut, Item, Value};

/// Turns a key path and a message into a [`CaseError`] of one case source: with the line of
/// the key in the file, or, for a key that a `--set` gave (it has no line in the file), the
/// name of the override instead (a line of the file there would be an unrelated one).
pub struct Locator<'a> {
    src: &'a CaseSource,
    set_keys: Vec<String>,
}

impl<'a> Locator<'a> {
    fn new(src: &'a CaseSource, overrides: &[String]) -> Self {
        Locator { src, set_keys: overrides.iter().map(|o| override_path(o)).collect() }
    }

    /// The error as given, at `line` if known.
    fn plain(&self, path: &str, line: Option<usize>, message: String) -> CaseError {
        CaseError { file: self.src.file.clone(), path: path.to_string(), line, message }
    }

    /// The error at `path`: at `line` if known, else at the key's line in the file, or
    /// naming the `--set` that gave the key.
    pub fn locate(&self, path: &str, line: Option<usize>, message: String) -> CaseError {
        let (found, file_line) = line_of_path(&self.src.text, path);
        let from_set = self.set_keys.iter().find(|k| {
            let under = |a: &str, b: &str| a == b || a.starts_with(&format!("{b}.")) || a.starts_with(&format!("{b}["));
            !k.is_empty() && (under(path, k) || (!found && under(k, path)))
        });
        match from_set {
            Some(k) => self.plain(path, None, format!("{message} (from --set {k})")),
            None => self.plain(path, line.or(file_line), message),
        }
    }
}

/// The most values a case file may hold (an upper bound counted before parsing, so that a
/// file of a million regions is refused at once instead of after minutes and gigabytes).
pub const MAX_ITEMS: usize = 1_000_000;

/// An upper bound on the values of a TOML text, in one pass: its table headers, arrays,
/// inline tables and separators.
fn count_items(text: &str) -> usize {
    text.bytes().filter(|b| matches!(b, b'[' | b'{' | b',' | b'=')).count()
}

/// Parses a case after applying `overrides` (`key.path=value`) and filling the presets; the
/// scene is not checked yet. The [`Locator`] places the checks' messages.
pub fn parse<'a>(src: &'a CaseSource, overrides: &[String]) -> Result<(Scene, Locator<'a>), CaseError> {
    let at = Locator::new(src, overrides);
    let items = count_items(&src.text);
    if items > MAX_ITEMS {
        return Err(at.plain(
            "",
            None,
            format!(
                "has about {items} values (tables, arrays and their entries); a case may have at most {MAX_ITEMS} \
                 (at most {} regions)",
                super::check::MAX_REGIONS
            ),
        ));
    }
    let mut doc: DocumentMut = src.text.parse().map_err(|e: toml_edit::TomlError| {
        let line = e.span().map(|s| line_of(&src.text, s.start));
        at.plain("", line, format!("not valid TOML: {}", e.message()))
    })?;
    for o in overrides {
        apply_override(&mut doc, o).map_err(|m| at.plain(o.split('=').next().unwrap_or(""), None, m))?;
    }
    let before = doc.to_string();
    resolve_presets(&mut doc).map_err(|(path, message)| at.locate(&path, None, message))?;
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
    let scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let line = inner.span().map(|s| original(line_of(&text, s.start)));
        let path = if path == "." { String::new() } else { path };
        let mut message = inner.message().to_string();
        if let Some(m) = whole_number_message(&message) {
            message = m;
        }
        if message == "wanted string or table"
            && let Some(allowed) = allowed_variants(&doc, &path)
        {
            message = format!("wanted a string: one of {allowed}");
        }
        if path.is_empty() { at.plain(&path, line, message) } else { at.locate(&path, line, message) }
    })?;
    Ok((scene, at))
}

/// serde's message for a number that a whole-number key cannot take (``invalid type: floating
/// point `1000…000.0`, expected u32``, ``invalid value: integer `-3`, expected u32``), said
/// with the number short and the key's range.
fn whole_number_message(message: &str) -> Option<String> {
    let (float, rest) = match message.strip_prefix("invalid type: floating point `") {
        Some(rest) => (true, rest),
        None => (false, message.strip_prefix("invalid value: integer `")?),
    };
    let (number, kind) = rest.split_once("`, expected ")?;
    let max = match kind {
        "u8" => u64::from(u8::MAX),
        "u16" => u64::from(u16::MAX),
        "u32" => u64::from(u32::MAX),
        "u64" | "usize" => u64::MAX,
        _ => return None,
    };
    let shown = if float { num(number.parse().ok()?) } else { number.to_string() };
    Some(format!("is {shown}; must be a whole number in [0, {max}]"))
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
