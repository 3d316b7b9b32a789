//! `--set KEY=VALUE` overrides applied to the TOML document.

use toml_edit::{DocumentMut, Item, TableLike, Value};

/// The key path of a `--set KEY=VALUE` as the messages spell it: `regions.0.velocity` is
/// `regions[0].velocity`.
pub fn override_path(spec: &str) -> String {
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

/// Sets `a.b.0.c=value` in the document (a number segment indexes a list of tables such as
/// `regions`). The value is read as TOML (number, boolean, array, inline table, quoted
/// string); anything else is taken as a bare string.
pub fn apply_override(doc: &mut DocumentMut, spec: &str) -> Result<(), String> {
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
        // `regions.-1.x`, `regions.1e3.x`: an index that is no whole number >= 0
        let next = parts[k + 1];
        if index.is_none() && table.get(part).is_some_and(Item::is_array_of_tables) && next.parse::<f64>().is_ok() {
            return Err(format!(
                "--set `{spec}`: `{next}` is not an index of `{here}` (a whole number from 0, counting its entries)"
            ));
        }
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
