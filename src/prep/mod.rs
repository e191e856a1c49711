//! Preparation of samples before spectral analysis: detrending, windows and filters.
