//! The Welch flags shared by `psd`, `spectrogram` and the Welch step of `frf`
//! (`#[command(flatten)] spectral: SpectralArgs`), mapped to the command layer's
//! [`WelchRequest`]; the defaults and the streaming live in `modalkit::commands::welch`.

use modalkit::commands::welch::WelchRequest;
use modalkit::prep::{Detrend, WindowKind};
use modalkit::spectral::{Average, Scaling};

use super::common::{one_of, parsed};

/// Welch parameters, named and defaulted as scipy.signal.welch except nperseg.
#[derive(Debug, Clone, clap::Args)]
pub struct SpectralArgs {
    /// Segment length in samples. Default: the longest power of two that still gives at least
    /// 16 averages with 50% overlap (between 256 and 65536 samples; the whole record if it is
    /// shorter than 256). Line spacing df = fs / nfft.
    #[arg(long, value_name = "N")]
    pub nperseg: Option<usize>,
    /// Overlap between segments in samples [default: nperseg/2].
    #[arg(long, value_name = "N")]
    pub noverlap: Option<usize>,
    /// FFT length (>= nperseg; longer zero-pads each segment) [default: nperseg].
    #[arg(long, value_name = "N")]
    pub nfft: Option<usize>,
    /// Window: hann, hamming, blackman, blackmanharris, flattop, tukey:ALPHA or rect.
    /// Periodic (DFT-even, as scipy) unless --symmetric.
    #[arg(long, value_name = "NAME", default_value_t = WelchRequest::default().window, value_parser = parsed::<WindowKind>)]
    pub window: WindowKind,
    /// Use the symmetric form of the window instead of the periodic one.
    #[arg(long)]
    pub symmetric: bool,
    /// Per-segment detrend.
    #[arg(long, value_name = "KIND", default_value_t = WelchRequest::default().detrend, value_parser = one_of::<Detrend>(&["constant", "linear", "none"]))]
    pub detrend: Detrend,
    /// density: unit^2/Hz (PSD); spectrum: unit^2 (a sine of amplitude A reads A^2/2).
    #[arg(long, value_name = "KIND", default_value_t = WelchRequest::default().scaling, value_parser = one_of::<Scaling>(&["density", "spectrum"]))]
    pub scaling: Scaling,
    /// Segment average: mean (Welch) or median (robust to transients; scipy's bias correction).
    #[arg(long, value_name = "KIND", default_value_t = WelchRequest::default().average, value_parser = one_of::<Average>(&["mean", "median"]))]
    pub average: Average,
}

impl SpectralArgs {
    /// The command layer's Welch request.
    pub fn request(&self) -> WelchRequest {
        WelchRequest {
            nperseg: self.nperseg,
            noverlap: self.noverlap,
            nfft: self.nfft,
            window: self.window,
            symmetric: self.symmetric,
            detrend: self.detrend,
            scaling: self.scaling,
            average: self.average,
        }
    }
}
