//! Frequency response functions from hammer (impact) and shaker (random) tests.
