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
