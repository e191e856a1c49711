//! The JSON envelope every command's document shares.

use serde::Serialize;

use super::{CommandError, InputFile};
use crate::Warning;

/// Version of the JSON documents' layout (every command's and `report.json`); bump when a
/// field changes meaning.
pub const SCHEMA_VERSION: u32 = 1;

/// The inputs of a document: one file (an object), several (an array), or none (`[]`, e.g.
/// `model` and `alias`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Inputs {
    /// One input file: `"input": {path, sha256}`.
    One(InputFile),
    /// Several input files (or none): `"input": [{path, sha256}, ...]`.
    Many(Vec<InputFile>),
}

impl Inputs {
    /// No input file.
    pub fn none() -> Self {
        Inputs::Many(Vec::new())
    }
}

/// A command's JSON document: the shared fields, then the command's own (`body`, flattened:
/// it must serialize as a map).
#[derive(Debug, Serialize, schemars::JsonSchema)]
pub struct Envelope<'a, S: Serialize, B: Serialize> {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The command's name (`psd`, `model sdof`, ...).
    pub command: &'a str,
    /// [`crate::VERSION`].
    pub modalkit_version: &'a str,
    /// Path and sha256 of each input file.
    pub input: &'a Inputs,
    /// Every setting actually used, defaults resolved.
    pub settings: &'a S,
    /// Warnings with stable codes.
    pub warnings: &'a [Warning],
    /// The command's own fields.
    #[serde(flatten)]
    pub body: &'a B,
}

impl<'a, S: Serialize, B: Serialize> Envelope<'a, S, B> {
    /// An envelope for `command` at this version of modalkit.
    pub fn new(
        command: &'a str,
        input: &'a Inputs,
        settings: &'a S,
        warnings: &'a [Warning],
        body: &'a B,
    ) -> Self {
        Envelope {
            schema_version: SCHEMA_VERSION,
            command,
            modalkit_version: crate::VERSION,
            input,
            settings,
            warnings,
            body,
        }
    }

    /// The document as a JSON value (keys sorted, as every document prints them).
    pub fn to_value(&self) -> Result<serde_json::Value, CommandError> {
        Ok(serde_json::to_value(self)?)
    }
}

/// The JSON Schema of a document type as it is **written** (serde's serialize side: a field
/// skipped when empty is optional, an `Option` always written is required, as null or a value).
///
/// ```
/// let schema = modalkit::commands::output_schema::<modalkit::Warning>();
/// assert_eq!(schema.get("required").unwrap(), &serde_json::json!(["code", "message"]));
/// ```
pub fn output_schema<T: schemars::JsonSchema + ?Sized>() -> schemars::Schema {
    schemars::generate::SchemaSettings::default()
        .for_serialize()
        .into_generator()
        .into_root_schema_for::<T>()
}

/// The large arrays of numbers of one document, written straight to the output by
/// [`ArraySlots::write_pretty`] instead of being built into a `serde_json::Value` tree: in
/// the document each stands as a short placeholder string ([`ArraySlots::slot`]). The bytes
/// are those of `serde_json::to_writer_pretty` on the full tree (keys sorted, numbers as
/// serde_json writes them, non-finite as `null`).
///
/// ```
/// use modalkit::commands::ArraySlots;
/// let x = [1.5, 2.0, f64::NAN];
/// let slots = ArraySlots::new();
/// let doc = serde_json::json!({ "b": slots.slot(&x), "a": [] });
/// let mut out = Vec::new();
/// slots.write_pretty(&doc, &mut out).unwrap();
/// let full = serde_json::json!({ "b": x, "a": [] });
/// assert_eq!(out, serde_json::to_vec_pretty(&full).unwrap());
/// ```
pub struct ArraySlots<'a> {
    /// Random per document, so no string from a file (a channel name) can pass for a slot.
    nonce: u64,
    arrays: std::cell::RefCell<Vec<&'a [f64]>>,
}

impl Default for ArraySlots<'_> {
    fn default() -> Self {
        Self::new()
    }
}

impl<'a> ArraySlots<'a> {
    /// No arrays yet.
    pub fn new() -> Self {
        use std::hash::{BuildHasher, RandomState};
        ArraySlots {
            nonce: RandomState::new().hash_one(0x6d6b_u16),
            arrays: Default::default(),
        }
    }

    /// The placeholder of `values` in the document.
    pub fn slot(&self, values: &'a [f64]) -> serde_json::Value {
        let mut arrays = self.arrays.borrow_mut();
        arrays.push(values);
        serde_json::Value::String(format!("\u{1}{:016x}:{}", self.nonce, arrays.len() - 1))
    }

    /// The slot number of a placeholder string.
    fn index(&self, text: &str) -> Option<usize> {
        let rest = text.strip_prefix('\u{1}')?;
        let (nonce, k) = rest.split_once(':')?;
        (u64::from_str_radix(nonce, 16).ok()? == self.nonce)
            .then(|| k.parse().ok())
            .flatten()
            .filter(|&k| k < self.arrays.borrow().len())
    }

    /// Writes `doc` as pretty JSON with every placeholder replaced by its array.
    pub fn write_pretty(
        &self,
        doc: &serde_json::Value,
        out: &mut dyn std::io::Write,
    ) -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(doc)?;
        let arrays = self.arrays.borrow();
        // serde_json writes the control character U+0001 as this escape.
        let mark = format!("\"\\u0001{:016x}:", self.nonce);
        let mut places = Vec::new();
        let mut from = 0;
        while let Some(at) = text[from..].find(&mark) {
            let start = from + at;
            let digits = start + mark.len();
            let end = text[digits..].find('"').map_or(text.len(), |e| digits + e);
            match text[digits..end].parse::<usize>() {
                Ok(k) if k < arrays.len() => places.push((start, end + 1, k)),
                _ => break,
            }
            from = end + 1;
        }
        if places.len() != arrays.len() {
            // Cannot happen with the random nonce; if it did, the full tree is still right.
            drop(arrays);
            let mut full = doc.clone();
            self.fill(&mut full);
            return serde_json::to_writer_pretty(out, &full).map_err(Into::into);
        }
        let mut buf = Vec::new();
        let mut last = 0;
        for (start, end, k) in places {
            out.write_all(&text.as_bytes()[last..start])?;
            let line = text[..start].rfind('\n').map_or(0, |i| i + 1);
            let indent = text[line..start].len() - text[line..start].trim_start().len();
            buf.clear();
            write_numbers(&mut buf, arrays[k], indent)?;
            out.write_all(&buf)?;
            last = end;
        }
        out.write_all(&text.as_bytes()[last..])
    }

    /// Replaces every placeholder in `v` by its array (the tree, for the fallback).
    fn fill(&self, v: &mut serde_json::Value) {
        use serde_json::Value;
        match v {
            Value::String(s) => {
                if let Some(k) = self.index(s) {
                    *v = serde_json::json!(self.arrays.borrow()[k]);
                }
            }
            Value::Array(a) => a.iter_mut().for_each(|x| self.fill(x)),
            Value::Object(o) => o.values_mut().for_each(|x| self.fill(x)),
            _ => {}
        }
    }
}

/// An array of numbers as serde_json's pretty printer writes it at `indent` spaces: `[]`, or
/// one number a line two spaces further in.
fn write_numbers(out: &mut Vec<u8>, values: &[f64], indent: usize) -> std::io::Result<()> {
    if values.is_empty() {
        out.extend_from_slice(b"[]");
        return Ok(());
    }
    out.push(b'[');
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            out.push(b',');
        }
        out.push(b'\n');
        out.resize(out.len() + indent + 2, b' ');
        serde_json::to_writer(&mut *out, v)?;
    }
    out.push(b'\n');
    out.resize(out.len() + indent, b' ');
    out.push(b']');
    Ok(())
}
