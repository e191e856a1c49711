//! Spectral estimation: Welch PSD/CSD/coherence, correlation and spectrogram, matching
//! scipy.signal for the same parameters.
