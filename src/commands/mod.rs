//! The command layer: one module per command, under every front end (the CLI, `modalkit
//! report`, the Python bindings).
//!
//! A command is a function from a typed **request** to a typed **output**:
//!
//! - the request holds the inputs (paths and [`ReadOptions`](crate::io::ReadOptions)),
//!   channel selectors and settings as numbers and enums (never command-line flag strings);
//!   `None` means "the default", and each default is defined once, in the command's module;
//! - the output holds the result, the settings actually used (defaults resolved), the warnings
//!   with their stable codes, and the inputs with their sha256 ([`InputFile`]);
//! - `output.to_json()` is the command's JSON document: the serde serialization of the output
//!   inside one [`Envelope`] (`schema_version`, `command`, `modalkit_version`, `input`,
//!   `settings`, `warnings`, then the command's own fields). Serialization errors are errors.
//!
//! Streaming, threads and hashing live here ([`input`], [`welch`]); the front ends only
//! translate: the CLI maps its arguments to a request, calls `run`, and prints the output (a
//! text table, the JSON document, files). A front end never decides anything about the
//! analysis.
//!
//! Errors are [`CommandError`]s. An error about a setting names the setting as the request
//! does, in backticks (`` `nperseg` ``), and so does a hint; the CLI turns those names into its
//! flags (`--nperseg`).
//!
//! # Adding a command
//!
//! Follow [`psd`] (streamed, one input), [`info`] or [`check`]:
//!
//! 1. `src/commands/<name>.rs` with `pub struct <Name>Request` (derive `Debug, Clone`; a
//!    `Default` where every field has one), `pub struct <Name>Settings` (derive `Serialize`:
//!    exactly the JSON `settings` object, with resolved values), `pub struct <Name>Output`
//!    (result, settings, warnings, input) and `pub fn run(req: &<Name>Request) ->
//!    Result<<Name>Output, CommandError>`.
//! 2. Open inputs with [`input::open`] (one read gives the samples and the sha256), or
//!    [`welch::stream_through`] for a Welch analysis streamed block by block.
//! 3. Warning codes the command itself emits: `pub const` strings at the top of its module.
//! 4. `impl <Name>Output { pub fn to_json(&self) -> Result<serde_json::Value, CommandError> }`
//!    through [`Envelope`], with a borrowed view struct (`#[derive(Serialize)] struct Body<'a>`)
//!    for the command's own fields, so large arrays are not copied twice.
//! 5. The settings struct is also the command's flags: with the `cli` feature it derives
//!    `clap::Args` (`#[cfg_attr(feature = "cli", derive(clap::Args))]`, an `arg(..)` per
//!    field, parsers from [`flags`], defaults read from its `Default`); its field docs are the
//!    `--help`, naming other settings in backticks (shown as flags). See
//!    [`modes::ModesParams`].
//! 6. In `src/cli/<name>.rs`: the inputs and output files as flags, the settings flattened,
//!    `run` and print. A message naming a setting shows its flag (read from the derives).
//! 7. Add the command's cases to `tests/snapshots.rs` (`UPDATE_SNAPSHOTS=<case>` creates them).

pub mod alias;
pub mod autocorr;
pub mod campaign;
pub mod check;
pub mod codes;
pub mod convert;
pub mod damping;
mod envelope;
mod error;
#[cfg(feature = "cli")]
pub mod flags;
pub mod frf;
pub mod info;
pub mod input;
pub mod model;
pub mod modes;
pub mod oma;
pub mod psd;
pub mod report;
pub mod spectrogram;
pub mod synth;
pub mod welch;

pub use envelope::{ArraySlots, Envelope, Inputs, SCHEMA_VERSION, output_schema};
pub use error::CommandError;
pub use input::InputFile;
