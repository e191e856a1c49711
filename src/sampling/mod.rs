//! Sampling and aliasing: apparent frequencies, quantization, and the quality checks every
//! command runs on its input.
