//! The Welch flags of `oma`, until it flattens [`WelchRequest`] (the flags themselves) as `psd`
//! and `spectrogram` do.

use modalkit::commands::welch::WelchRequest;

#[derive(Debug, Clone, clap::Args)]
pub struct SpectralArgs {
    #[command(flatten)]
    welch: WelchRequest,
}

impl SpectralArgs {
    /// The command layer's Welch request.
    pub fn request(&self) -> WelchRequest {
        self.welch.clone()
    }
}
