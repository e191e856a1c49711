//! Any bytes as a `.lvm` file: the LabVIEW Measurement reader (with and without a fallback
//! sample rate) and the path every command takes return a recording or an error, never panic,
//! and every error message stays short.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modalkit::io::{self, ReadOptions, lvm};

fuzz_target!(|data: &[u8]| {
    for fs in [None, Some(1000.0)] {
        match lvm::parse(data, "fuzz.lvm", fs) {
            Ok((rec, _)) => assert!(rec.sample_rate_hz.is_finite() && rec.sample_rate_hz > 0.0),
            Err(e) => assert!(e.to_string().len() < 2000, "message of {} bytes", e.to_string().len()),
        }
    }
    match io::read_bytes(data.to_vec(), "fuzz.lvm", &ReadOptions::default()) {
        Ok((rec, _)) => assert!(rec.sample_rate_hz.is_finite() && rec.sample_rate_hz > 0.0),
        Err(e) => assert!(e.to_string().len() < 2000, "message of {} bytes", e.to_string().len()),
    }
});
