//! Hostile input and output, run on the real binary: report folders raced by a second run or
//! made meanwhile, device nodes, FIFOs and links at output paths, full disks and closed pipes on
//! stdout, signals during a report, absurd settings under an address-space limit, and messy
//! text files.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_modalkit"));
    c.arg("--quiet");
    c
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(name)
}

fn run(args: &[&std::ffi::OsStr]) -> Output {
    bin().args(args).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).to_string()
}

/// A hammer record long enough that `report` on it takes a few seconds (written by the binary
/// itself, as WAV, into `dir`).
fn long_hammer(dir: &Path) -> PathBuf {
    let path = dir.join("long_hammer.wav");
    let out = bin()
        .args([
            "synth",
            "hammer",
            "--freq",
            "20",
            "--hits",
            "12",
            "--spacing",
        ])
        .args(["5", "--fs", "20000", "--out"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    path
}

/// Names of the entries of `dir`.
fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

/// Waits until `dir` holds an entry whose name starts with `prefix` (a report's temporary
/// folder): then the run is under way.
fn wait_for_entry(dir: &Path, prefix: &str) -> bool {
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(60) {
        if entries(dir).iter().any(|e| e.starts_with(prefix)) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    false
}

// ---------------------------------------------------------------------------------------------
// 1. report -o: a folder that appears during the run is never replaced; two runs, one wins.

#[test]
fn report_into_a_folder_made_during_the_run_leaves_it_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let input = long_hammer(tmp.path());
    let dir = tmp.path().join("rep");
    let mut child = bin()
        .arg("report")
        .arg(&input)
        .arg("-o")
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    assert!(wait_for_entry(tmp.path(), ".rep.tmp-"));
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), b"the user's notes").unwrap();
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("appeared"), "{stderr}");
    assert_eq!(
        std::fs::read(dir.join("notes.txt")).unwrap(),
        b"the user's notes"
    );
    assert_eq!(entries(&dir), ["notes.txt"]);
    // Nothing temporary is left beside it.
    assert_eq!(entries(tmp.path()), ["long_hammer.wav", "rep"]);
}

#[test]
fn two_reports_into_one_folder_exactly_one_succeeds() {
    let tmp = tempfile::tempdir().unwrap();
    let input = long_hammer(tmp.path());
    let dir = tmp.path().join("rep");
    let spawn = || {
        bin()
            .arg("report")
            .arg(&input)
            .arg("-o")
            .arg(&dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let codes = [a.status.code(), b.status.code()];
    assert!(
        codes == [Some(0), Some(2)] || codes == [Some(2), Some(0)],
        "{codes:?}: {} / {}",
        text(&a.stderr),
        text(&b.stderr)
    );
    let loser = if codes[0] == Some(2) { &a } else { &b };
    assert!(text(&loser.stdout).is_empty());
    assert!(
        text(&loser.stderr).contains("appeared") || text(&loser.stderr).contains("exists"),
        "{}",
        text(&loser.stderr)
    );
    assert!(dir.join("report.json").is_file());
    assert_eq!(entries(tmp.path()), ["long_hammer.wav", "rep"]);
}

#[test]
fn force_replaces_a_previous_report_only() {
    let tmp = tempfile::tempdir().unwrap();
    let input = data("decay_sdof.csv");
    let dir = tmp.path().join("rep");
    let report = |force: bool| {
        let mut c = bin();
        c.arg("report").arg(&input).arg("-o").arg(&dir);
        if force {
            c.arg("--force");
        }
        c.output().unwrap()
    };
    assert!(report(false).status.success());
    assert!(dir.join(".modalkit-report").is_file());
    let again = report(false);
    assert_eq!(again.status.code(), Some(2));
    assert!(report(true).status.success());
    // A folder of the user's is refused even with --force.
    let mine = tmp.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("report.json"), b"{\"mine\": true}").unwrap();
    let out = bin()
        .arg("report")
        .arg(&input)
        .arg("-o")
        .arg(&mine)
        .arg("--force")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("does not hold a previous modalkit report"));
    assert_eq!(
        std::fs::read(mine.join("report.json")).unwrap(),
        b"{\"mine\": true}"
    );
}

// ---------------------------------------------------------------------------------------------
// 2. Devices, FIFOs and links at an output path.

#[cfg(target_os = "linux")]
#[test]
fn a_full_device_gives_no_space_and_stays_a_device() {
    use std::os::unix::fs::FileTypeExt;
    let out = run(&[
        "psd".as_ref(),
        data("decay_sdof.csv").as_os_str(),
        "--out".as_ref(),
        "/dev/full".as_ref(),
        "--force".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(err.contains("No space left on device"), "{err}");
    assert!(!err.contains("internal error"), "{err}");
    let meta = std::fs::symlink_metadata("/dev/full").unwrap();
    assert!(meta.file_type().is_char_device());
}

#[cfg(unix)]
#[test]
fn a_fifo_is_written_into_and_a_link_is_never_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("spectra.csv");
    let c_path = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0);
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(&fifo).unwrap())
    };
    let out = run(&[
        "psd".as_ref(),
        data("decay_sdof.csv").as_os_str(),
        "--out".as_ref(),
        fifo.as_os_str(),
        "--force".as_ref(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let got = reader.join().unwrap();
    assert!(got.contains("frequency_hz,"), "{got}");
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );

    let target = tmp.path().join("target.csv");
    std::fs::write(&target, b"keep").unwrap();
    let link = tmp.path().join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    for plot_or_out in ["--out", "--plot"] {
        let out = run(&[
            "psd".as_ref(),
            data("decay_sdof.csv").as_os_str(),
            plot_or_out.as_ref(),
            link.as_os_str(),
            "--force".as_ref(),
        ]);
        assert_eq!(out.status.code(), Some(2));
        assert!(text(&out.stderr).contains("symbolic link"));
        assert!(
            std::fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(&target).unwrap(), b"keep");
    }
}

#[test]
fn out_dash_writes_the_csv_to_stdout_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let out = bin()
        .current_dir(tmp.path())
        .arg("psd")
        .arg(data("decay_sdof.csv"))
        .args(["--out", "-"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.lines().any(|l| l.starts_with("frequency_hz,")));
    assert!(!stdout.contains("settings   window"), "summary mixed in");
    assert!(entries(tmp.path()).is_empty(), "a file named '-' was made");
}

// ---------------------------------------------------------------------------------------------
// 4. One way to stdout: a full disk is an error, a closed pipe ends quietly.

#[cfg(target_os = "linux")]
#[test]
fn text_output_to_a_full_disk_is_an_error_for_every_command() {
    let file = data("hammer_3dof.csv");
    let f: &std::ffi::OsStr = file.as_os_str();
    let cases: Vec<Vec<&std::ffi::OsStr>> = vec![
        vec!["info".as_ref(), f],
        vec!["psd".as_ref(), f],
        vec!["autocorr".as_ref(), f],
        vec!["spectrogram".as_ref(), f],
        vec![
            "frf".as_ref(),
            f,
            "--input".as_ref(),
            "force".as_ref(),
            "--output".as_ref(),
            "acc1".as_ref(),
        ],
        vec!["check".as_ref(), f],
        vec!["info".as_ref(), f, "--json".as_ref()],
    ];
    for args in cases {
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let out = bin().args(&args).stdout(full).output().unwrap();
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("error: cannot write to stdout"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("internal error"), "{args:?}: {err}");
    }
}

#[test]
fn a_closed_pipe_ends_quietly() {
    let file = data("hammer_3dof.csv");
    for cmd in ["info", "psd", "autocorr", "frf", "check"] {
        let mut child = bin();
        child.arg(cmd).arg(&file);
        if cmd == "frf" {
            child.args(["--input", "force", "--output", "acc1"]);
        }
        let mut child = child
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{cmd}: {err}");
        assert!(!err.contains("error"), "{cmd}: {err}");
    }
}

// ---------------------------------------------------------------------------------------------
// 8. Signals during a report remove its temporary folder; a killed run's is swept.

#[cfg(unix)]
#[test]
fn sigterm_and_sigint_leave_no_temporary_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let input = long_hammer(tmp.path());
    for sig in [libc::SIGTERM, libc::SIGINT] {
        let dir = tmp.path().join("rep");
        let mut child = bin()
            .arg("report")
            .arg(&input)
            .arg("-o")
            .arg(&dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        assert!(wait_for_entry(tmp.path(), ".rep.tmp-"));
        // SAFETY: signalling our own child.
        assert_eq!(unsafe { libc::kill(child.id() as i32, sig) }, 0);
        let status = child.wait().unwrap();
        assert!(!status.success());
        assert_eq!(entries(tmp.path()), ["long_hammer.wav"], "signal {sig}");
    }
    // SIGKILL cannot be caught: the next run beside it sweeps the dead run's folder.
    let dir = tmp.path().join("rep");
    let mut child = bin()
        .arg("report")
        .arg(&input)
        .arg("-o")
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    assert!(wait_for_entry(tmp.path(), ".rep.tmp-"));
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(entries(tmp.path()).len(), 2);
    let out = bin()
        .arg("report")
        .arg(data("decay_sdof.csv"))
        .arg("-o")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(entries(tmp.path()), ["long_hammer.wav", "rep"]);
}

// ---------------------------------------------------------------------------------------------
// 10. Channel names of any length.

#[test]
fn a_channel_name_of_70000_characters_is_cut_in_tables() {
    let tmp = tempfile::tempdir().unwrap();
    let name = "a".repeat(70_000);
    let mut csv = format!("time,{name}\n");
    for i in 0..2000 {
        csv.push_str(&format!(
            "{},{}\n",
            i as f64 / 1000.0,
            (i as f64 * 0.3).sin()
        ));
    }
    let file = tmp.path().join("long_name.csv");
    std::fs::write(&file, csv).unwrap();
    for cmd in ["info", "psd", "autocorr", "spectrogram"] {
        let out = run(&[cmd.as_ref(), file.as_os_str()]);
        let (stdout, err) = (text(&out.stdout), text(&out.stderr));
        assert!(out.status.success(), "{cmd}: {err}");
        assert!(stdout.contains("aaa..."), "{cmd}: {stdout}");
        assert!(stdout.lines().all(|l| l.len() < 400), "{cmd}");
    }
    // JSON keeps the name whole.
    let out = run(&["info".as_ref(), file.as_os_str(), "--json".as_ref()]);
    assert!(text(&out.stdout).contains(&name));
}

// ---------------------------------------------------------------------------------------------
// 3. Absurd sizes are refused (error, hint, exit 2), under an address-space limit so that a
// regression fails fast instead of taking the machine's memory.

#[cfg(target_os = "linux")]
fn run_limited(args: &[&str]) -> Output {
    use std::os::unix::process::CommandExt;
    let mut c = bin();
    c.args(args);
    // SAFETY: setrlimit is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        c.pre_exec(|| {
            let limit = libc::rlimit {
                rlim_cur: 3 << 30,
                rlim_max: 3 << 30,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    c.output().unwrap()
}

#[cfg(target_os = "linux")]
#[test]
fn huge_sizes_are_refused_not_allocated() {
    let decay = data("decay_sdof.csv");
    let hammer = data("hammer_3dof.csv");
    let (d, h) = (decay.to_str().unwrap(), hammer.to_str().unwrap());
    let refused: [&[&str]; 6] = [
        &["psd", d, "--nfft", "400000000"],
        &["psd", d, "--nfft", "3200000000", "--nperseg", "100"],
        &["psd", d, "--nfft", "4000000"],
        &["spectrogram", d, "--nfft", "400000000"],
        &[
            "frf", h, "--input", "force", "--output", "acc1", "--frame", "1e9",
        ],
        &[
            "frf",
            h,
            "--input",
            "force",
            "--output",
            "acc1",
            "--nperseg",
            "3200000000",
        ],
    ];
    for args in refused {
        let out = run_limited(args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("is too large"), "{args:?}: {err}");
        assert!(err.contains("hint: "), "{args:?}: {err}");
        assert!(!err.contains("internal error"), "{args:?}: {err}");
    }
    // Sizes bounded by the record are cut to it, with a warning.
    let cut: [&[&str]; 3] = [
        &["psd", d, "--nperseg", "3200000000"],
        &["spectrogram", d, "--nperseg", "3200000000"],
        &["autocorr", d, "--max-lag", "1e15"],
    ];
    for args in cut {
        let out = run_limited(args);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(err.contains("reduced"), "{args:?}: {err}");
    }
}

// ---------------------------------------------------------------------------------------------
// 9. A failed report section is named in the summary, and --strict exits 1 for it.

#[test]
fn a_failed_section_is_named_and_strict_exits_1() {
    let tmp = tempfile::tempdir().unwrap();
    let input = data("decay_sdof.csv");
    for (strict, code) in [(false, 0), (true, 1)] {
        let dir = tmp.path().join(format!("rep-{strict}"));
        let mut c = bin();
        c.arg("report")
            .arg(&input)
            .arg("-o")
            .arg(&dir)
            .args(["--nfft", "400000000"]);
        if strict {
            c.arg("--strict");
        }
        let out = c.output().unwrap();
        let stdout = text(&out.stdout);
        assert_eq!(
            out.status.code(),
            Some(code),
            "{stdout}{}",
            text(&out.stderr)
        );
        assert!(stdout.contains("FAILED   psd of"), "{stdout}");
        assert!(stdout.contains("too large"), "{stdout}");
    }
}

/// Runs the binary with `stdin` piped in.
fn run_piped(args: &[&str], stdin: &[u8], dir: &Path) -> Output {
    use std::io::Write;
    let mut child = bin()
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    let bytes = stdin.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = input.write_all(&bytes);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    out
}

#[test]
fn json_and_report_read_from_a_pipe_with_the_sha256_of_what_came_through() {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(data("decay_sdof.csv")).unwrap();
    let from_file = run(&[
        "info".as_ref(),
        data("decay_sdof.csv").as_os_str(),
        "--json".as_ref(),
    ]);
    let file_json: serde_json::Value = serde_json::from_slice(&from_file.stdout).unwrap();
    for cmd in ["info", "psd", "check"] {
        let out = run_piped(&[cmd, "-", "--json"], &bytes, dir.path());
        assert!(out.status.success(), "{cmd}: {}", text(&out.stderr));
        let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(json["input"]["path"], "-");
        assert_eq!(
            json["input"]["sha256"], file_json["input"]["sha256"],
            "{cmd}"
        );
    }
    let out = run_piped(&["report", "-", "-o", "r"], &bytes, dir.path());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("r/report.json")).unwrap()).unwrap();
    assert_eq!(
        report["input"][0]["sha256"], file_json["input"]["sha256"],
        "{}",
        report["input"]
    );
    // The private copy of standard input is gone.
    let left: Vec<_> = std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(".modalkit-stdin-")
        })
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn report_refuses_more_channels_than_it_can_show_and_says_what_to_do() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wide.csv");
    let n = 3000;
    let mut csv = String::from("# sample_rate: 100\n");
    csv.push_str(
        &(0..n)
            .map(|i| format!("c{i}"))
            .collect::<Vec<_>>()
            .join(","),
    );
    csv.push('\n');
    for k in 0..50 {
        csv.push_str(
            &(0..n)
                .map(|i| ((i + k) % 5).to_string())
                .collect::<Vec<_>>()
                .join(","),
        );
        csv.push('\n');
    }
    std::fs::write(&path, csv).unwrap();
    let out = run(&[
        "report".as_ref(),
        path.as_os_str(),
        "-o".as_ref(),
        dir.path().join("r").as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("3000 channels") && err.contains("at most 64"),
        "{err}"
    );
    assert!(err.contains("hint:"), "{err}");
    assert!(!dir.path().join("r").exists());
}

/// A CSV long enough that the default nperseg saturates: it is now chosen from the length
/// estimated from the file size and the first rows' width (no rows held beyond the first
/// block), and is the one the whole record gives (65536, as with the rows held before). The
/// spectrum is bit-equal to the one with that nperseg given. Every pass here takes over a
/// second in a test build, yet stderr, a pipe, gets no progress line, with or without
/// `--quiet`.
#[test]
fn psd_default_nperseg_of_a_long_csv_from_its_estimated_length_and_no_progress_on_a_pipe() {
    use std::fmt::Write as _;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long.csv");
    let rows = 1_300_000usize;
    let mut csv = String::with_capacity(rows * 12);
    csv.push_str("# sample_rate: 1000\nacc [g]\n");
    let mut state = 12345u32;
    for n in 0..rows {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        let noise = f64::from(state >> 8) / f64::from(1u32 << 24) - 0.5;
        let v = (0.05 * n as f64).sin() + 0.1 * noise;
        let _ = writeln!(csv, "{v:.5}");
    }
    std::fs::write(&path, csv).unwrap();
    let p = path.as_os_str();
    let json = |extra: &[&str], quiet: bool| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_modalkit"));
        if quiet {
            c.arg("--quiet");
        }
        let out = c
            .arg("psd")
            .arg(p)
            .arg("--json")
            .args(extra)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", text(&out.stderr));
        assert_eq!(
            text(&out.stderr),
            "",
            "stderr is a pipe: nothing but warnings"
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let default = json(&[], false);
    assert_eq!(default["settings"]["nperseg"], 65536);
    assert_eq!(default["samples"], rows as u64);
    assert_eq!(default["settings"]["precision"], "f64");
    let given = json(&["--nperseg", "65536"], true);
    assert_eq!(default["psd"], given["psd"]);
    assert_eq!(default["settings"], given["settings"]);
}
