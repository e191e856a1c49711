//! Recognising files that are neither CSV text nor WAV from their first bytes, so that a FLAC
//! renamed `.wav` or a UTF-16 export is named for what it is instead of "binary data".

/// What a file that modalkit does not read looks like it is, with what to do about it.
pub(crate) struct Other {
    pub what: &'static str,
    pub hint: &'static str,
}

/// The format of `head` (the first bytes of a file) when it is one modalkit recognises but
/// does not read; `None` for anything else.
pub(crate) fn other_format(head: &[u8]) -> Option<Other> {
    let audio_hint = "convert it to a PCM WAV (e.g. `sox in.flac out.wav` or `ffmpeg -i in out.wav`) or export CSV";
    let found = |what, hint| Some(Other { what, hint });
    // Before MP3: a UTF-16 byte-order mark FF FE looks like an MPEG frame sync.
    if is_utf16(head) {
        return found(
            "UTF-16 text",
            "save it as UTF-8 (in Excel: Save As > CSV UTF-8; or `iconv -f UTF-16 -t UTF-8 in.csv > out.csv`)",
        );
    }
    if head.starts_with(b"fLaC") {
        return found("a FLAC audio file", audio_hint);
    }
    if head.starts_with(b"OggS") {
        return found("an Ogg audio file (Vorbis/Opus/FLAC in Ogg)", audio_hint);
    }
    if head.starts_with(b"ID3") || (head.len() >= 2 && head[0] == 0xFF && head[1] & 0xE0 == 0xE0) {
        return found(
            "an MP3 audio file (lossy: not a measurement format)",
            audio_hint,
        );
    }
    // Sony Wave64: the chunk ids are GUIDs, the first one 'riff' followed by 2E 91 CF 11.
    if head.len() >= 8 && &head[0..4] == b"riff" && head[4..8] == [0x2E, 0x91, 0xCF, 0x11] {
        return found("a Sony Wave64 (W64) file", audio_hint);
    }
    if head.len() >= 12 && &head[0..4] == b"FORM" && matches!(&head[8..12], b"AIFF" | b"AIFC") {
        return found("an AIFF audio file", audio_hint);
    }
    if head.starts_with(b"PK\x03\x04") {
        return found(
            "a ZIP archive (an Excel .xlsx workbook is one)",
            "export the sheet as CSV (File > Save As > CSV UTF-8), or unpack the archive",
        );
    }
    if head.starts_with(&[0x1F, 0x8B]) {
        return found(
            "a gzip-compressed file",
            "decompress it first (gunzip), or pipe it: `gunzip -c FILE | modalkit info -`",
        );
    }
    if head.starts_with(b"MATLAB 5.0 MAT-file") || head.starts_with(b"\x89HDF\r\n\x1a\n") {
        return found(
            "a MATLAB/HDF5 data file",
            "export the channels from MATLAB with writematrix (CSV) or audiowrite (WAV)",
        );
    }
    if head.starts_with(b"TDSm") {
        return found(
            "a LabVIEW TDMS file",
            "export it as CSV or LabVIEW .lvm text (e.g. with NI's TDMS Excel importer or npTDMS)",
        );
    }
    None
}

/// UTF-16 text: a byte-order mark, or ASCII text with a zero byte in every other place.
fn is_utf16(head: &[u8]) -> bool {
    if head.starts_with(&[0xFF, 0xFE]) || head.starts_with(&[0xFE, 0xFF]) {
        return true;
    }
    let sample = &head[..head.len().min(512) & !1];
    if sample.len() < 8 {
        return false;
    }
    let pairs = sample.chunks_exact(2);
    let n = pairs.len();
    let le = pairs
        .clone()
        .filter(|p| p[1] == 0 && p[0].is_ascii() && p[0] != 0)
        .count();
    let be = pairs
        .filter(|p| p[0] == 0 && p[1].is_ascii() && p[1] != 0)
        .count();
    le * 10 >= n * 9 || be * 10 >= n * 9
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_what_it_sees() {
        assert!(
            other_format(b"fLaC\0\0\0\x22")
                .unwrap()
                .what
                .contains("FLAC")
        );
        assert!(other_format(b"ID3\x04\0\0").unwrap().what.contains("MP3"));
        let w64 = [b'r', b'i', b'f', b'f', 0x2E, 0x91, 0xCF, 0x11, 0xA5, 0xD6];
        assert!(other_format(&w64).unwrap().what.contains("W64"));
        let utf16: Vec<u8> = "time,acc\n0,1\n"
            .encode_utf16()
            .flat_map(u16::to_le_bytes)
            .collect();
        assert!(other_format(&utf16).unwrap().what.contains("UTF-16"));
        let bom: Vec<u8> = [0xFF, 0xFE].into_iter().chain(utf16).collect();
        assert!(other_format(&bom).unwrap().what.contains("UTF-16"));
        assert!(other_format(b"time,acc\n0,1\n").is_none());
        assert!(other_format(b"RIFF\0\0\0\0WAVE").is_none());
    }
}
