//! The convention every library text follows: a setting is named in backticks
//! (`` `nperseg` ``), and each front end shows it its own way (the CLI as `--nperseg`, Python
//! as the keyword). These functions do the showing.

use serde_json::Value;

/// `text` with each backticked word that `rename` knows replaced by what it gives (written
/// as given, without the backticks); other backticked words are kept as they are.
///
/// ```
/// use modalkit::text::rename_settings;
/// let flag = |name: &str| (name == "nperseg").then(|| "--nperseg".to_string());
/// assert_eq!(
///     rename_settings("give `nperseg` (not `f32`)", flag),
///     "give --nperseg (not `f32`)"
/// );
/// ```
pub fn rename_settings(text: &str, rename: impl Fn(&str) -> Option<String>) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(open) = rest.find('`') {
        let Some(len) = rest[open + 1..].find('`') else {
            break;
        };
        out.push_str(&rest[..open]);
        match rename(&rest[open + 1..open + 1 + len]) {
            Some(shown) => out.push_str(&shown),
            None => out.push_str(&rest[open..open + len + 2]),
        }
        rest = &rest[open + len + 2..];
    }
    out.push_str(rest);
    out
}

/// Keys of a JSON document whose entries hold texts that name settings: warnings (`message`),
/// check findings (also `hint`) and the report's plan (`reason`, `change`).
pub const TEXT_KEYS: [&str; 4] = ["warnings", "notes", "findings", "plan"];

/// Fields of those entries that are texts.
const TEXT_FIELDS: [&str; 4] = ["message", "hint", "reason", "change"];

/// Rewrites, at any depth of a command's JSON document, every text that names settings (the
/// messages and hints of `warnings`, `notes` and `findings`, the reasons and changes of the
/// report's `plan`) through `rewrite`.
///
/// ```
/// use modalkit::text::rewrite_document_texts;
/// let mut doc = serde_json::json!({
///     "warnings": [{"code": "x", "message": "set `fs`"}],
///     "sections": {"psd": {"warnings": [{"code": "y", "message": "`nfft` < `nperseg`"}]}},
/// });
/// rewrite_document_texts(&mut doc, &|t| t.replace('`', "'"));
/// assert_eq!(doc["sections"]["psd"]["warnings"][0]["message"], "'nfft' < 'nperseg'");
/// assert_eq!(doc["warnings"][0]["code"], "x");
/// ```
pub fn rewrite_document_texts(doc: &mut Value, rewrite: &dyn Fn(&str) -> String) {
    match doc {
        Value::Object(map) => {
            for (key, v) in map.iter_mut() {
                if TEXT_KEYS.contains(&key.as_str()) {
                    rewrite_entry_texts(v, rewrite);
                }
                rewrite_document_texts(v, rewrite);
            }
        }
        Value::Array(items) => items
            .iter_mut()
            .for_each(|v| rewrite_document_texts(v, rewrite)),
        _ => {}
    }
}

/// Rewrites the texts of one list of entries held under a [`TEXT_KEYS`] key (the `message`,
/// `hint`, `reason` and `change` of each), for a front end that walks the document itself.
pub fn rewrite_entry_texts(entries: &mut Value, rewrite: &dyn Fn(&str) -> String) {
    if let Value::Array(items) = entries {
        for item in items.iter_mut() {
            for f in TEXT_FIELDS {
                if let Some(Value::String(t)) = item.get_mut(f) {
                    *t = rewrite(t);
                }
            }
        }
    }
}
