//! Damping identification from free-decay records and spectral peaks.
