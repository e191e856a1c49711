//! Any bytes as a `.csv` file: the reader returns a recording or an error, never panics, and
//! every error message stays short.
#![no_main]

use libfuzzer_sys::fuzz_target;
use modalkit::io::{self, ReadOptions};

fuzz_target!(|data: &[u8]| {
    let opts = ReadOptions::default();
    match io::read_bytes(data.to_vec(), "fuzz.csv", &opts) {
        Ok((rec, _)) => {
            let _ = io::summarize(io::open_bytes(data.to_vec(), "fuzz.csv", &opts).unwrap().as_mut());
            assert!(rec.sample_rate_hz.is_finite() && rec.sample_rate_hz > 0.0);
        }
        Err(e) => assert!(e.to_string().len() < 2000, "message of {} bytes", e.to_string().len()),
    }
});
