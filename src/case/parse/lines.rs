//! Lines for messages: the line of a byte offset or a key path, and the lines of the case as
//! written when presets and overrides have changed the text.

use toml_edit::TableLike;

/// For each line of `after` (`before` with lines inserted or changed in place), its 1-based
/// line in `before`; an inserted line maps to the line above it.
pub fn line_map(before: &str, after: &str) -> Vec<usize> {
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
pub fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].bytes().filter(|&b| b == b'\n').count() + 1
}

/// Line of the key at a path like `regions[1].shape.min` (the deepest part found), and
/// whether the whole path is in the text.
pub fn line_of_path(text: &str, path: &str) -> (bool, Option<usize>) {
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
