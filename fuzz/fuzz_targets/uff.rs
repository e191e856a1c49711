//! Any bytes as a `.uff` file: the dataset parser and the recording built from it return a
//! value or an error, never panic, and every error message stays short.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modalkit::io::{self, ReadOptions, uff};

fuzz_target!(|data: &[u8]| {
    for skip_bad_datasets in [false, true] {
        let opts = uff::ParseOptions {
            skip_bad_datasets,
            ..Default::default()
        };
        if let Err(e) = uff::parse(data, "fuzz.uff", &opts) {
            assert!(e.to_string().len() < 2000, "message of {} bytes", e.to_string().len());
        }
    }
    match io::read_bytes(data.to_vec(), "fuzz.uff", &ReadOptions::default()) {
        Ok((rec, _)) => assert!(rec.sample_rate_hz.is_finite() && rec.sample_rate_hz > 0.0),
        Err(e) => assert!(e.to_string().len() < 2000, "message of {} bytes", e.to_string().len()),
    }
});
