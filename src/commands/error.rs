//! The error every command returns.

use thiserror::Error;

use crate::RecordingError;
use crate::io::IoError;
use crate::sampling::SamplingError;
use crate::spectral::SpectralError;

/// Why a command could not run. Settings are named as in the request, in backticks
/// (`` `nperseg` ``), in messages and hints; a front end may replace them by its own names
/// (the CLI's flags).
#[derive(Debug, Error)]
pub enum CommandError {
    /// A setting's value cannot be used: "`setting` message".
    #[error("`{setting}` {message}")]
    Setting {
        /// The request's name for the setting.
        setting: &'static str,
        /// What is wrong with its value.
        message: String,
        /// What to do instead.
        hint: String,
    },
    /// A channel selector names no channel of the file.
    #[error("{source} (in '{path}')")]
    Channels {
        /// The file.
        path: String,
        /// What the selector did not match.
        source: RecordingError,
    },
    /// The input data cannot be analysed as asked (too short, not finite, ...).
    #[error("{message}")]
    Data {
        /// What is wrong.
        message: String,
        /// What to do, if anything helps.
        hint: Option<String>,
    },
    /// The damping analysis could not identify the decay.
    #[error("{context}")]
    Damping {
        /// Which channel of which record.
        context: String,
        /// Why.
        #[source]
        source: crate::damping::DampingError,
        /// What to do, if anything helps.
        hint: Option<String>,
    },
    /// The FRF estimate failed.
    #[error("{source}")]
    Frf {
        /// Why.
        source: crate::frf::FrfError,
        /// What to do, if anything helps.
        hint: Option<String>,
    },
    /// A modal step (peak picking, the LSCF fit) failed.
    #[error("{context}")]
    Modal {
        /// Which step.
        context: String,
        /// Why.
        #[source]
        source: crate::modal::ModalError,
        /// What to do, if anything helps.
        hint: Option<String>,
    },
    /// Reading an input failed.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The spectral engine refused its input.
    #[error(transparent)]
    Spectral(#[from] SpectralError),
    /// The sampling checks refused their input.
    #[error(transparent)]
    Sampling(#[from] SamplingError),
    /// Hashing an input file failed after it was read.
    #[error("cannot read '{path}'")]
    Hash {
        /// The file.
        path: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Writing an output (a file, a report folder) failed or was refused.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// The JSON document could not be built (a bug: every output serializes).
    #[error("cannot build the JSON document")]
    Json(#[from] serde_json::Error),
}

/// The hint for a channel selector that matched nothing, or several channels.
const CHANNELS_HINT: &str = "name channels as the file does or by number, from 1; where \
                             several channels share a name, add the unit ('acc [g]') or use \
                             the number";

impl CommandError {
    /// What the user can do about it, when there is something.
    pub fn hint(&self) -> Option<String> {
        match self {
            CommandError::Setting { hint, .. } => Some(hint.clone()),
            CommandError::Channels { .. } => Some(CHANNELS_HINT.to_string()),
            CommandError::Data { hint, .. } | CommandError::Damping { hint, .. } => hint.clone(),
            CommandError::Frf { hint: Some(h), .. } | CommandError::Modal { hint: Some(h), .. } => {
                Some(h.clone())
            }
            CommandError::Frf {
                source: crate::frf::FrfError::Spectral(SpectralError::TooLarge(t)),
                ..
            } => Some(t.hint()),
            CommandError::Io(e) => e.hint(),
            CommandError::Output(e) => e.hint().map(str::to_string),
            CommandError::Spectral(SpectralError::TooLarge(t)) => Some(t.hint()),
            _ => None,
        }
    }

    /// The hint of any error a command's caller may hold: a [`CommandError`]'s, or a size
    /// refused by the limits ([`TooLarge`](crate::limits::TooLarge)) however it was wrapped.
    /// Front ends ask it of each cause in turn.
    pub fn hint_of(err: &(dyn std::error::Error + 'static)) -> Option<String> {
        use crate::frf::FrfError;
        let too_large = err
            .downcast_ref::<crate::limits::TooLarge>()
            .or(match err.downcast_ref::<SpectralError>() {
                Some(SpectralError::TooLarge(t)) => Some(t),
                _ => None,
            })
            .or(match err.downcast_ref::<FrfError>() {
                Some(FrfError::Spectral(SpectralError::TooLarge(t))) => Some(t),
                _ => None,
            });
        match too_large {
            Some(t) => Some(t.hint()),
            None => err
                .downcast_ref::<CommandError>()
                .and_then(CommandError::hint),
        }
    }

    /// A setting error.
    pub fn setting(
        setting: &'static str,
        message: impl Into<String>,
        hint: impl Into<String>,
    ) -> Self {
        CommandError::Setting {
            setting,
            message: message.into(),
            hint: hint.into(),
        }
    }
}
