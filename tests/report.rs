//! `modalkit report`: the folder it writes, what the page contains, how it loads in a browser,
//! and how it refuses or fails without leaving anything behind.

use std::path::{Path, PathBuf};
use std::process::Command;

use modalkit::report::{Built, Input, InputFile, Settings, build, render_html};
use modalkit::{Channel, Recording, Source};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_modalkit"))
}

/// A small two-channel recording with the given channel names and units.
fn recording(names: [&str; 2], units: [&str; 2]) -> Recording {
    let fs = 512.0;
    let n = 2048;
    let a: Vec<f64> = (0..n)
        .map(|i| (2.0 * std::f64::consts::PI * 40.0 * i as f64 / fs).sin())
        .collect();
    let b: Vec<f64> = (0..n)
        .map(|i| 0.5 * ((i * 7919) % 97) as f64 / 97.0)
        .collect();
    Recording::new(
        fs,
        vec![
            Channel::new(names[0], units[0], a),
            Channel::new(names[1], units[1], b),
        ],
        Source {
            path: None,
            format: "csv".into(),
            description: String::new(),
        },
    )
    .unwrap()
}

fn built_for(rec: Recording, path: &str) -> Built {
    let input = Input {
        file: InputFile {
            path: path.into(),
            sha256: "0".repeat(64),
        },
        recording: rec,
        read_warnings: vec![],
        summary: None,
        stream: None,
    };
    build(&[input], &Settings::new(), &mut |_| {}).unwrap()
}

#[test]
fn everything_from_files_is_escaped_in_the_page() {
    let nasty = "<script>alert(1)</script>";
    let mut rec = recording(
        [nasty, "\"><img src=x onerror=alert(2)>"],
        ["<b>N</b>", "g"],
    );
    rec.metadata.push((
        "<i>key</i>".into(),
        "</style><script>alert(3)</script>".into(),
    ));
    let built = built_for(rec, "<script>alert(4)</script>.csv");
    let page = render_html(&built.report, &built.plots, &built.data_files);
    let lower = page.to_lowercase();
    assert!(!lower.contains("<script"), "a script tag got into the page");
    assert!(!lower.contains("<img"), "an img tag got into the page");
    assert!(!lower.contains("<b>n</b>") && !lower.contains("<i>key"));
    // Every '<' in the page starts a real tag (text has them escaped): none has a handler.
    for tag in lower.split('<').skip(1).filter_map(|t| t.split('>').next()) {
        let handler = tag.split_whitespace().skip(1).any(|a| a.starts_with("on"));
        assert!(!handler, "an event handler got into a tag: <{tag}>");
    }
    // ...and the names are there as text.
    assert!(page.contains("&lt;script&gt;alert(1)&lt;/script&gt;"));
    assert!(page.contains("&lt;/style&gt;&lt;script&gt;alert(3)"));
    assert!(page.contains("&lt;script&gt;alert(4)&lt;/script&gt;.csv"));
    let md = modalkit::report::render_markdown(&built.report);
    assert!(!md.to_lowercase().contains("<script"));
}

#[test]
fn page_is_self_contained() {
    let built = built_for(recording(["acc1", "acc2"], ["m/s^2", "m/s^2"]), "a.csv");
    let page = render_html(&built.report, &built.plots, &built.data_files);
    let lower = page.to_lowercase();
    for forbidden in [
        "<script", "<link", "@import", "url(", "<iframe", "<object", " src=",
    ] {
        assert!(!lower.contains(forbidden), "page contains {forbidden}");
    }
    // The only URL is the SVG namespace name, which is never fetched.
    let without_ns = lower.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
    assert!(!without_ns.contains("http:") && !without_ns.contains("https:"));
    assert!(page.contains("Content-Security-Policy"));
}

fn write_csv(path: &Path, rows: usize) {
    let mut s = String::from("time[s],acc[m/s^2]\n");
    for i in 0..rows {
        let t = i as f64 / 256.0;
        s.push_str(&format!(
            "{t},{}\n",
            (2.0 * std::f64::consts::PI * 10.0 * t).sin()
        ));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn existing_non_empty_dir_is_refused_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("a.csv");
    write_csv(&input, 1024);
    let out = tmp.path().join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let o = bin()
        .arg("report")
        .arg(&input)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("already exists and is not empty"), "{err}");
    assert!(err.contains("hint:") && err.contains("--force"), "{err}");
    // --force does not delete a folder that is not a previous report.
    let o = bin()
        .arg("report")
        .arg(&input)
        .arg("-o")
        .arg(&out)
        .arg("--force")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("does not hold a previous modalkit report")
    );
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn output_dir_holding_an_input_is_refused_even_with_force() {
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("a.csv");
    write_csv(&input, 1024);
    std::fs::write(tmp.path().join("report.json"), "{}").unwrap();
    let o = bin()
        .arg("report")
        .arg(&input)
        .arg("-o")
        .arg(tmp.path())
        .arg("--force")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds the input"));
    assert!(input.exists());
}

/// Everything in `dir` (names only), to show that nothing was left behind.
fn listing(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    v.sort();
    v
}

#[test]
fn a_failure_part_way_leaves_no_folder_behind() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("good.csv");
    write_csv(&good, 1024);
    let bad = tmp.path().join("bad.csv");
    std::fs::write(&bad, "time[s],acc\n0,1\n0.1,oops\n").unwrap();
    let before = listing(tmp.path());
    let out = tmp.path().join("rep");
    let o = bin()
        .arg("report")
        .arg(&good)
        .arg(&bad)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with("error:") && err.contains("bad.csv"),
        "{err}"
    );
    assert!(!out.exists());
    assert_eq!(listing(tmp.path()), before, "something was left behind");
}

// ---------------------------------------------------------------------------------------------
// Headless Chromium: the page loads with no console messages and no network requests, every
// plot is there and drawn, and a screenshot is taken (kept in target/tmp for a person to look).

/// The flags every run uses: no sandbox (containers), no GPU, nothing the browser itself would
/// fetch, and a resolver that sends any lookup nowhere, so even a mistake cannot leave the
/// machine (the NetLog still records the attempt).
const CHROMIUM_FLAGS: [&str; 12] = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-extensions",
    "--host-resolver-rules=MAP * ~NOTFOUND",
    "--enable-logging=stderr",
    "--v=0",
];

/// Longest a browser run may take before the test kills it.
const CHROMIUM_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(90);

fn find_chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser", "google-chrome"] {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

struct BrowserRun {
    stdout: String,
    stderr: String,
    netlog: serde_json::Value,
}

fn run_chromium(chrome: &Path, work: &Path, page: &Path, extra: &[String]) -> BrowserRun {
    static RUN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = RUN.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
    let profile = work.join(format!("profile-{k}"));
    let netlog = work.join(format!("netlog-{k}.json"));
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    let mut child = Command::new(chrome)
        .args(CHROMIUM_FLAGS)
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--log-net-log={}", netlog.display()))
        .args(extra)
        .arg(&url)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("cannot start chromium");
    // Read both pipes on threads so a chatty browser cannot block on a full pipe.
    let mut out_pipe = child.stdout.take().unwrap();
    let mut err_pipe = child.stderr.take().unwrap();
    let out_t = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out_pipe, &mut s).ok();
        s
    });
    let err_t = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err_pipe, &mut s).ok();
        s
    });
    let start = std::time::Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if start.elapsed() > CHROMIUM_TIMEOUT {
            child.kill().ok();
            child.wait().ok();
            panic!("chromium did not finish within {CHROMIUM_TIMEOUT:?} on {url}");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let stdout = out_t.join().unwrap();
    let stderr = err_t.join().unwrap();
    let text = std::fs::read_to_string(&netlog).unwrap_or_default();
    // A NetLog cut short by the browser's exit lacks its closing brackets.
    let netlog = serde_json::from_str(&text)
        .or_else(|_| serde_json::from_str(&format!("{}]}}", text.trim_end().trim_end_matches(','))))
        .unwrap_or(serde_json::Value::Null);
    BrowserRun {
        stdout,
        stderr,
        netlog,
    }
}

/// Console messages of the page (Chromium logs each as `INFO:CONSOLE`).
fn console_messages(stderr: &str) -> Vec<String> {
    stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_string)
        .collect()
}

/// URLs the page itself asked for: NetLog requests whose network isolation key is the page's
/// (`file://`), other than the file itself. The browser's own background requests have other
/// keys and are not the page's doing.
fn page_requests(netlog: &serde_json::Value) -> Vec<String> {
    let mut urls = Vec::new();
    for e in netlog["events"].as_array().into_iter().flatten() {
        let p = &e["params"];
        let (Some(url), Some(nik)) = (p["url"].as_str(), p["network_isolation_key"].as_str())
        else {
            continue;
        };
        if nik.starts_with("file://") && !url.starts_with("file:") && !url.starts_with("data:") {
            urls.push(url.to_string());
        }
    }
    urls.sort();
    urls.dedup();
    urls
}

fn netlog_events(netlog: &serde_json::Value) -> usize {
    netlog["events"].as_array().map_or(0, Vec::len)
}

/// The `<svg>...</svg>` elements of a DOM dump.
fn svgs(dom: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = dom;
    while let Some(start) = rest.find("<svg") {
        let after = &rest[start..];
        let end = after
            .find("</svg>")
            .map_or(after.len(), |e| e + "</svg>".len());
        out.push(&after[..end]);
        rest = &after[end..];
    }
    out
}

/// The SVG of the figure whose caption links `file` (each figure is its SVG, then a caption
/// naming the file).
fn plot_in_dom<'a>(dom: &str, drawn: &[&'a str], file: &str) -> &'a str {
    let at = dom
        .find(&format!("href=\"{file}\""))
        .unwrap_or_else(|| panic!("{file} is not in the page"));
    let before = dom[..at].matches("<svg").count();
    drawn[before - 1]
}

/// Points drawn in an SVG: polyline coordinates plus circles and rectangles.
fn drawn_points(svg: &str) -> usize {
    let mut n = 0;
    for part in svg.split("points=\"").skip(1) {
        n += part
            .split('"')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .count();
    }
    n + svg.matches("<circle").count() + svg.matches("<rect").count()
}

#[test]
fn report_loads_in_headless_chromium() {
    let Some(chrome) = find_chromium() else {
        eprintln!(
            "\n*** report_loads_in_headless_chromium: NO CHROMIUM ON PATH: the browser test \
             did NOT run ***\n*** install it (Debian: apt-get install -y chromium); .ci/run \
             installs it in CI ***\n"
        );
        assert!(
            std::env::var("CI").map_or(true, |v| v != "true"),
            "chromium is required in CI (CI=true) but is not installed"
        );
        return;
    };
    let work = tempfile::tempdir().unwrap();

    // First prove the harness sees what it must catch: a console error and a page request.
    let bad = work.path().join("bad.html");
    std::fs::write(
        &bad,
        "<!DOCTYPE html><html><body><script>console.error('harness-check')</script>\
         <img src=\"http://modalkit.invalid/x.png\"></body></html>",
    )
    .unwrap();
    let run = run_chromium(&chrome, work.path(), &bad, &["--dump-dom".into()]);
    assert!(
        console_messages(&run.stderr)
            .iter()
            .any(|m| m.contains("harness-check")),
        "the harness does not see console messages; stderr:\n{}",
        run.stderr
    );
    assert_eq!(
        page_requests(&run.netlog),
        vec!["http://modalkit.invalid/x.png".to_string()]
    );

    // The report of the example data, written by the real binary.
    let out = work.path().join("rep");
    let o = bin()
        .arg("report")
        .arg("-o")
        .arg(&out)
        .arg("--quiet")
        .output()
        .unwrap();
    let page = out.join("report.html");
    if !o.status.success() {
        // Until the readers land the binary cannot read data/: render the page directly.
        std::fs::create_dir_all(&out).unwrap();
        let built = built_for(recording(["acc1", "force"], ["m/s^2", "N"]), "a.csv");
        std::fs::write(
            &page,
            render_html(&built.report, &built.plots, &built.data_files),
        )
        .unwrap();
        for p in &built.plots {
            std::fs::write(out.join(&p.file_name), &p.svg).unwrap();
        }
    }
    let plot_files = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "svg")
        })
        .count();
    assert!(plot_files > 0, "the report has no plots");

    let run = run_chromium(&chrome, work.path(), &page, &["--dump-dom".into()]);
    assert!(netlog_events(&run.netlog) > 0, "no NetLog was written");
    let console = console_messages(&run.stderr);
    assert!(
        console.is_empty(),
        "console messages:\n{}",
        console.join("\n")
    );
    assert!(
        page_requests(&run.netlog).is_empty(),
        "{:?}",
        page_requests(&run.netlog)
    );
    let dom = &run.stdout;
    assert!(
        dom.contains("modalkit report"),
        "the page did not load: {dom:.300}"
    );
    let drawn = svgs(dom);
    assert_eq!(
        drawn.len(),
        plot_files,
        "every plot file must be in the page"
    );
    for (i, svg) in drawn.iter().enumerate() {
        assert!(drawn_points(svg) >= 20, "plot {i} is empty: {svg:.300}");
    }
    // The LSCF stabilization diagram and the synthesized-vs-measured FRFs are among them,
    // drawn: pole symbols over the orders, two curves per output.
    let stab = plot_in_dom(dom, &drawn, "stabilization_lscf.svg");
    assert!(stab.contains("model order"), "{stab:.300}");
    assert!(stab.matches("<circle").count() + stab.matches("<rect").count() > 50);
    let syn = plot_in_dom(dom, &drawn, "frf_synthesized.svg");
    assert!(syn.contains("synthesized") && syn.matches("<polyline").count() >= 2);

    // Without its Content-Security-Policy the page still asks for nothing (the policy would
    // otherwise hide a request from the NetLog).
    let text = std::fs::read_to_string(&page).unwrap();
    let start = text
        .find("<meta http-equiv=\"Content-Security-Policy\"")
        .unwrap();
    let end = start + text[start..].find('>').unwrap() + 1;
    let open = out.join("report-no-csp.html");
    std::fs::write(&open, format!("{}{}", &text[..start], &text[end..])).unwrap();
    let run = run_chromium(&chrome, work.path(), &open, &["--dump-dom".into()]);
    assert!(
        page_requests(&run.netlog).is_empty(),
        "{:?}",
        page_requests(&run.netlog)
    );
    assert!(console_messages(&run.stderr).is_empty());

    // The report of the real operational record (issue 19): the singular values and the SSI
    // stabilization diagram are in the page and drawn.
    let op = work.path().join("op");
    let o = bin()
        .arg("report")
        .arg(real("pyuff_operational_4ch/operational_4ch.wav"))
        .arg("-o")
        .arg(&op)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = run_chromium(
        &chrome,
        work.path(),
        &op.join("report.html"),
        &["--dump-dom".into()],
    );
    assert!(console_messages(&run.stderr).is_empty());
    assert!(page_requests(&run.netlog).is_empty());
    let dom = &run.stdout;
    let drawn = svgs(dom);
    let sv = plot_in_dom(dom, &drawn, "oma_singular_values_1.svg");
    assert!(sv.contains("s1") && drawn_points(sv) > 1000, "{sv:.300}");
    let stab = plot_in_dom(dom, &drawn, "oma_stabilization_1.svg");
    assert!(stab.contains("model order"), "{stab:.300}");
    assert!(stab.matches("<circle").count() + stab.matches("<rect").count() > 50);
    assert!(
        dom.contains("Modes FDD and SSI agree on"),
        "no agreed OMA modes in the page"
    );

    // A screenshot, kept for a person to look at.
    let shot = Path::new(env!("CARGO_TARGET_TMPDIR")).join("report-screenshot.png");
    let _ = std::fs::remove_file(&shot);
    run_chromium(
        &chrome,
        work.path(),
        &page,
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=1200,3400".into(),
            "--hide-scrollbars".into(),
        ],
    );
    let png = std::fs::read(&shot).expect("no screenshot was written");
    assert!(png.starts_with(b"\x89PNG"), "the screenshot is not a PNG");
    // A blank page compresses to a few kB; plots and tables make it far larger.
    assert!(
        png.len() > 40_000,
        "the screenshot looks blank ({} bytes)",
        png.len()
    );
}

// ---------------------------------------------------------------------------------------------
// The README's first command: `modalkit report` with no FILE, on the example data in data/.

fn json_file(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data")
}

#[test]
fn example_report_finds_the_true_modes_and_damping() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("modalkit-report");
    // Run from an unrelated folder: the example data is found beside the sources.
    let o = bin()
        .arg("report")
        .arg("-o")
        .arg(&out)
        .current_dir(tmp.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // damping_2.svg: the decay (second input) with its peaks and fitted envelope.
    for f in [
        "report.html",
        "report.json",
        "report.md",
        "frf.svg",
        "damping_2.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let report = json_file(&out.join("report.json"));
    let truth = json_file(&data_dir().join("example_truth.json"));
    // The example campaign (data/campaign, a free-free beam) beside it, with its shapes drawn:
    // its own truth is checked in tests/campaign.rs.
    let campaign = json_file(&out.join("campaign/report.json"));
    assert_eq!(campaign["command"], "campaign");
    let n_modes = campaign["modes"].as_array().unwrap().len();
    assert_eq!(
        n_modes,
        json_file(&data_dir().join("campaign/truth.json"))["modes"]
            .as_array()
            .unwrap()
            .len()
    );
    let page = std::fs::read_to_string(out.join("campaign/report.html")).unwrap();
    assert_eq!(page.matches("class=\"mode-shape\"").count(), n_modes);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("the example campaign (data/campaign)"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    // The summary's half-power column is the half-power value (not the headline again).
    let summary = String::from_utf8_lossy(&o.stdout);
    let hp = report["modes"]["modes"][0]["zeta_half_power"]
        .as_f64()
        .unwrap();
    assert!(summary.contains(&format!("{hp:.5}")), "{summary}");
    assert_eq!(report["schema_version"], 1);
    assert_eq!(report["command"], "report");
    assert_eq!(report["input"].as_array().unwrap().len(), 2);

    // Modes of the 3-DOF chain: frequencies within 0.5 %. Damping: the FRF has 0.375 Hz lines
    // (2729-sample frames), so the half-power bands (0.77, 1.30, 1.22 Hz wide) hold 2, 4 and 3
    // lines, and interpolating their edges linearly between lines widens them: the exact
    // (noise-free) FRF at the same lines and reference outputs gives +12.9 %, +5.7 % and
    // +4.2 % by the same method, the measured FRF +12.8 %, +5.6 % and +4.1 %. The SDOF fit of
    // the complex FRF is within 0.1 %. The summary's zeta is the fit where the half-power band
    // holds fewer than 3 lines (mode 1), else half-power.
    let true_modes = truth["hammer_3dof.csv"]["truth"]["modes"]
        .as_array()
        .unwrap();
    let modes = report["modes"]["modes"]
        .as_array()
        .expect("no modes in report.json");
    assert_eq!(report["modes"]["section_status"], "done");
    assert_eq!(modes.len(), true_modes.len(), "{modes:?}");
    for (m, t) in modes.iter().zip(true_modes) {
        let (f, f_true) = (
            m["frequency_hz"].as_f64().unwrap(),
            t["natural_frequency_hz"].as_f64().unwrap(),
        );
        let z_true = t["zeta"].as_f64().unwrap();
        let z = |k: &str| m[k].as_f64().unwrap();
        assert!((f - f_true).abs() < 0.005 * f_true, "f {f} vs {f_true}");
        let z_hp = z("zeta_half_power");
        assert!(
            z_hp > z_true && z_hp < 1.13 * z_true,
            "half-power zeta {z_hp} vs {z_true}"
        );
        // The headline zeta is the better-founded estimate: the fit, exact here (issue 13).
        assert!(
            (z("zeta") - z_true).abs() < 0.01 * z_true,
            "headline zeta {} vs {z_true}",
            z("zeta")
        );
        assert!(
            (z("zeta_fit") - z_true).abs() < 0.01 * z_true,
            "fit zeta {} vs {z_true}",
            z("zeta_fit")
        );
        assert!(
            (z("zeta_summary") - z_true).abs() < 0.01 * z_true,
            "summary zeta {} vs {z_true}",
            z("zeta_summary")
        );
    }
    let from: Vec<&str> = modes
        .iter()
        .map(|m| m["zeta_summary_method"].as_str().unwrap())
        .collect();
    assert_eq!(from, ["sdof-fit", "sdof-fit", "sdof-fit"]);
    assert!(
        modes[0]["zeta_summary_why"]
            .as_str()
            .unwrap()
            .contains("2 lines in its band")
    );
    // The hammer excites up to about 170 Hz, far above the highest mode (61 Hz): the FRF
    // step's hit-bandwidth warning is a note here, saying why, not a warning.
    let codes = |k: &str| -> Vec<String> {
        report[k]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["code"].as_str().unwrap().to_string())
            .collect()
    };
    assert!(!codes("warnings").contains(&"hit-bandwidth".to_string()));
    assert_eq!(codes("notes"), ["hit-bandwidth"]);
    assert!(
        report["notes"][0]["message"]
            .as_str()
            .unwrap()
            .contains("every picked mode lies below that (the highest at 61.2")
    );
    // The half-power warning of mode 1 reaches the report's list, naming the mode.
    assert!(report["warnings"].as_array().unwrap().iter().any(|w| {
        w["code"] == "half-power-few-lines" && w["message"].as_str().unwrap().starts_with("mode 1")
    }));
    // The hit log: five hits, the double hit (the third) rejected with its reason.
    let hits = report["frf"]["hits"].as_array().unwrap();
    assert_eq!(hits.len(), 5);
    let rejected: Vec<_> = hits.iter().filter(|h| h["accepted"] == false).collect();
    assert_eq!(rejected.len(), 1);
    assert_eq!(rejected[0]["reason"], "double-hit");
    let t_double = truth["hammer_3dof.csv"]["truth"]["hits"][2]["start_s"]
        .as_f64()
        .unwrap();
    assert!((rejected[0]["start_s"].as_f64().unwrap() - t_double).abs() < 0.1);
    assert_eq!(report["frf"]["averages"], 4);

    // Damping of the free decay.
    let decay = report["recordings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["path"].as_str().unwrap().ends_with("decay_sdof.csv"))
        .unwrap();
    let d = &decay["damping"];
    let sys = &truth["decay_sdof.csv"]["system"];
    assert_eq!(d["section_status"], "done", "{d}");
    let f = d["natural_frequency_hz"].as_f64().unwrap();
    let z = d["zeta"].as_f64().unwrap();
    assert!(
        (f - sys["natural_frequency_hz"].as_f64().unwrap()).abs() < 0.005 * 12.5,
        "{f}"
    );
    assert!(
        (z - sys["zeta"].as_f64().unwrap()).abs() < 0.05 * 0.012,
        "{z}"
    );

    // The multi-mode fit on the same FRFs (issue 17): the three true modes within 0.1 % in
    // frequency and 5 % in damping, no other, each beside its peak-picked twin in the
    // comparison with a sentence; the stabilization diagram and the synthesized FRFs drawn.
    let lscf = &report["lscf"];
    assert_eq!(lscf["section_status"], "done", "{lscf}");
    let fitted = lscf["modes"].as_array().unwrap();
    assert_eq!(fitted.len(), true_modes.len(), "{fitted:?}");
    for (m, t) in fitted.iter().zip(true_modes) {
        let f_true = t["natural_frequency_hz"].as_f64().unwrap();
        let z_true = t["zeta"].as_f64().unwrap();
        let f = m["frequency_hz"].as_f64().unwrap();
        let z = m["zeta"].as_f64().unwrap();
        assert!((f / f_true - 1.0).abs() < 0.001, "LSCF f {f} vs {f_true}");
        assert!((z / z_true - 1.0).abs() < 0.05, "LSCF zeta {z} vs {z_true}");
        assert_eq!(m["method"], "lscf");
    }
    let rows = lscf["comparison"].as_array().unwrap();
    assert_eq!(rows.len(), 3, "{rows:?}");
    for r in rows {
        assert!(r["lscf_frequency_hz"].is_f64() && r["peak_frequency_hz"].is_f64());
        assert!(!r["note"].as_str().unwrap().is_empty());
    }
    for f in ["stabilization_lscf.svg", "frf_synthesized.svg"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("LSCF against peak picking"));

    // data/README.md states the same true values.
    let readme = std::fs::read_to_string(data_dir().join("README.md")).unwrap();
    for t in true_modes {
        let f = format!("{:.4}", t["natural_frequency_hz"].as_f64().unwrap());
        assert!(readme.contains(&f), "data/README.md lacks {f}");
    }
    assert!(readme.contains("f_n = 12.5 Hz, zeta = 0.012"));
}

// ---------------------------------------------------------------------------------------------
// Real records.

fn real(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/real")
        .join(path)
}

#[test]
fn vtb_case1_report_shows_the_212_hz_mode_and_flags_120_hz_as_mains() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("rep");
    let o = bin()
        .arg("report")
        .arg(real("vtb_analyzer_impact/case1_time.csv"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = json_file(&out.join("report.json"));
    // chan1 (in V) is recognized as the hammer by its pulses, and the plan says so.
    let plan = report["plan"].as_array().unwrap();
    assert!(
        plan[0]["reason"]
            .as_str()
            .unwrap()
            .contains("'chan1' is the force channel")
    );
    let modes = report["modes"]["modes"].as_array().unwrap();
    let freqs: Vec<f64> = modes
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    // The published value from a circle fit on the analyser's FRF is 212.09 Hz.
    assert!(freqs.iter().any(|f| (f - 212.09).abs() < 0.5), "{freqs:?}");
    assert!(
        !freqs.iter().any(|f| (f - 120.0).abs() < 1.0),
        "120 Hz reported as a mode: {freqs:?}"
    );
    let mains = report["modes"]["mains"].as_array().unwrap();
    assert!(
        mains.iter().any(
            |l| (l["frequency_hz"].as_f64().unwrap() - 120.0).abs() < 0.5 && l["base_hz"] == 60.0
        ),
        "{mains:?}"
    );
    let findings = report["recordings"][0]["check"]["findings"]
        .as_array()
        .unwrap();
    assert!(
        findings
            .iter()
            .any(|f| f["code"] == "mains-hum" && f["message"].as_str().unwrap().contains("at 120"))
    );
    // The multi-mode fit on the same FRF finds the published 212.09 Hz within 0.1 Hz, and the
    // comparison gives every picked mode a row with a sentence: 212.1 Hz agrees, and the
    // 34 Hz peak is one no cluster of LSCF poles supports over enough orders.
    let lscf = &report["lscf"];
    assert_eq!(lscf["section_status"], "done", "{lscf}");
    let fitted: Vec<f64> = lscf["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .collect();
    assert!(
        fitted.iter().any(|f| (f - 212.0925).abs() < 0.1),
        "{fitted:?}"
    );
    let rows = lscf["comparison"].as_array().unwrap();
    for f in &freqs {
        assert!(
            rows.iter()
                .any(|r| r["peak_frequency_hz"].as_f64() == Some(*f) && r["note"].is_string()),
            "picked {f} has no comparison row: {rows:?}"
        );
    }
    let row_at = |f: f64| {
        rows.iter()
            .find(|r| {
                r["peak_frequency_hz"]
                    .as_f64()
                    .is_some_and(|p| (p - f).abs() < 1.0)
            })
            .unwrap()
    };
    assert_eq!(row_at(212.1)["agreement"], "agree");
    assert_eq!(row_at(34.05)["agreement"], "peak-only");
    // ...and the page shows both.
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        page.contains("212.1")
            && page.contains("mains-hum")
            && page.contains("Peaks on mains lines")
    );
}

#[test]
fn operational_record_gets_spectra_and_checks_and_no_frf() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("rep");
    let o = bin()
        .arg("report")
        .arg(real("pyuff_operational_4ch/operational_4ch.wav"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = json_file(&out.join("report.json"));
    assert_eq!(report["frf"]["section_status"], "not_applicable");
    assert_eq!(report["frf"]["reason"], "no force channel, so no FRF");
    assert!(
        report["plan"][0]["reason"]
            .as_str()
            .unwrap()
            .starts_with("no force channel")
    );
    let rec = &report["recordings"][0];
    for section in ["channels", "check", "psd", "spectrogram", "autocorr"] {
        assert_eq!(
            rec[section]["section_status"], "done",
            "{section}: {}",
            rec[section]
        );
    }
    assert_eq!(rec["psd"]["channels"].as_array().unwrap().len(), 4);
    // Streamed in one pass (not read into memory): the statistics and spectra cover all
    // 222 400 samples; the autocorrelation says it used the first 20 s.
    assert_eq!(rec["streamed"], true);
    assert_eq!(rec["samples"], 222_400);
    assert_eq!(rec["channels"]["samples"], 222_400);
    assert_eq!(rec["autocorr"]["excerpt"]["excerpt_s"], 20.0);
    assert_eq!(rec["autocorr"]["excerpt"]["record_duration_s"], 69.5);
    // The checks streamed over the whole record find what `modalkit check` finds on it.
    let o = bin()
        .arg("check")
        .arg(real("pyuff_operational_4ch/operational_4ch.wav"))
        .arg("--json")
        .output()
        .unwrap();
    let check: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(rec["check"]["findings"], check["findings"]);
    assert!(rec["check"].get("excerpt").is_none());
    assert!(
        report["plan"]
            .as_array()
            .unwrap()
            .iter()
            .any(|d| d["step"] == "streaming" && d["run"] == true)
    );
    // The spectrogram's rows stay bounded on long records (each row averages segments).
    let rows = rec["spectrogram"]["time_s"].as_array().unwrap().len();
    assert!(rows <= modalkit::report::SPECTROGRAM_MAX_ROWS, "{rows}");
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("no force channel, so no FRF"));
    // Operational modal analysis from the same streaming pass (issue 19): FDD and SSI agree
    // on the 182.2 Hz mode, the same SSI mode `modalkit oma --method ssi` reports (the
    // streamed correlations equal the in-memory ones), within 0.5 % of pyOMA2's.
    let oma = &rec["oma"];
    assert_eq!(oma["section_status"], "done", "{oma}");
    let modes = oma["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 1, "{modes:?}");
    let f = modes[0]["frequency_hz"].as_f64().unwrap();
    let f_fdd = modes[0]["fdd_frequency_hz"].as_f64().unwrap();
    assert!((f / f_fdd - 1.0).abs() < 0.005, "SSI {f} vs FDD {f_fdd}");
    assert!(modes[0]["mac_fdd_ssi"].as_f64().unwrap() > 0.99);
    let o = bin()
        .arg("oma")
        .arg(real("pyuff_operational_4ch/operational_4ch.wav"))
        .args(["--method", "ssi", "--json"])
        .output()
        .unwrap();
    let cmd: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let f_cmd = cmd["modes"][0]["frequency_hz"].as_f64().unwrap();
    assert!((f / f_cmd - 1.0).abs() < 1e-6, "report {f} vs oma {f_cmd}");
    let golden: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/oma_pyoma2.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let p = golden["real"]["ssi"]["frequency_hz"][0].as_f64().unwrap();
    assert!((f / p - 1.0).abs() < 0.005, "report {f} vs pyOMA2 {p}");
    for f in ["oma_singular_values_1.svg", "oma_stabilization_1.svg"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    assert!(page.contains("Modes FDD and SSI agree on"));
}

/// Names the WAV that a child run of this test binary reports on
/// (`streamed_report_memory_child`).
const MEMORY_CHILD_ENV: &str = "MODALKIT_REPORT_MEMORY_CHILD";

/// Run by `operational_report_memory_does_not_grow_with_the_record_length` in a child process
/// (ignored otherwise): the report pipeline as `modalkit report` runs it (load, build, HTML,
/// Markdown, JSON), then the process's peak resident memory (VmHWM) on stdout.
#[test]
#[ignore = "a child process of the memory test"]
fn streamed_report_memory_child() {
    let path = PathBuf::from(std::env::var(MEMORY_CHILD_ENV).expect("run by the memory test"));
    // One segment length for both record lengths: the default nperseg grows with the record
    // (up to 65536 samples, a bounded cost), which is not the growth this test looks for.
    let mut settings = Settings::new();
    settings.nperseg = Some(16384);
    let loaded =
        modalkit::report::load(&path, &modalkit::io::ReadOptions::default(), &settings).unwrap();
    assert!(loaded.stream.is_some(), "the record was read whole");
    let input = Input {
        file: InputFile {
            path: path.display().to_string(),
            sha256: "0".repeat(64),
        },
        recording: loaded.recording,
        read_warnings: loaded.read_warnings,
        summary: None,
        stream: loaded.stream,
    };
    let built = build(&[input], &settings, &mut |_| {}).unwrap();
    let page = render_html(&built.report, &built.plots, &built.data_files);
    let md = modalkit::report::render_markdown(&built.report);
    serde_json::to_writer_pretty(std::io::sink(), &built.report).unwrap();
    assert!(page.len() > 1000 && !md.is_empty());
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let hwm_kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("no VmHWM in /proc/self/status");
    // On a line of its own (the harness prints the test's name before it).
    println!(
        "\nREPORT_MEMORY {} {hwm_kb}",
        built.report.recordings[0].samples
    );
}

/// Peak resident memory (kB) of a child run of the report on `wav`, and the samples it saw.
fn report_peak_kb(wav: &Path) -> (u64, u64) {
    let o = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "streamed_report_memory_child",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(MEMORY_CHILD_ENV, wav)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let numbers: Vec<u64> = out
        .lines()
        .find_map(|l| l.strip_prefix("REPORT_MEMORY "))
        .unwrap_or_else(|| panic!("no result from the child: {out}"))
        .split_whitespace()
        .map(|w| w.parse().unwrap())
        .collect();
    (numbers[1], numbers[0])
}

#[test]
fn operational_report_memory_does_not_grow_with_the_record_length() {
    // The real operational record (4 x 222 400 float32 samples, 69.5 s) and the same record
    // eight times over (556 s), written with io::write_wav.
    let (rec, _) = modalkit::io::read(
        &real("pyuff_operational_4ch/operational_4ch.wav"),
        &modalkit::io::ReadOptions::default(),
    )
    .unwrap();
    const REPEATS: usize = 8;
    let long = Recording::new(
        rec.sample_rate_hz,
        rec.channels
            .iter()
            .map(|c| Channel::new(c.name.clone(), c.unit.clone(), c.samples.repeat(REPEATS)))
            .collect(),
        Source::default(),
    )
    .unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let (short_wav, long_wav) = (tmp.path().join("x1.wav"), tmp.path().join("x8.wav"));
    for (r, p) in [(&rec, &short_wav), (&long, &long_wav)] {
        modalkit::io::write_wav(r, p, modalkit::io::WavEncoding::Float32).unwrap();
    }
    let extra_bytes = (long.len() - rec.len()) * long.channels.len() * std::mem::size_of::<f64>();
    drop(long);
    let (short_kb, short_n) = report_peak_kb(&short_wav);
    let (long_kb, long_n) = report_peak_kb(&long_wav);
    assert_eq!((short_n, long_n), (222_400, REPEATS as u64 * 222_400));
    // Holding the long record would add its 50 MB of f64 samples; streamed, the peak grows
    // only by the spectrogram's rows filling up towards their cap (217 rows at 1x, 386 at 8x).
    let growth_kb = long_kb.saturating_sub(short_kb);
    eprintln!(
        "peak RSS: 1x {short_kb} kB, 8x {long_kb} kB (8x record as f64: {} kB)",
        extra_bytes / 1024
    );
    assert!(
        growth_kb * 1024 < extra_bytes as u64 / 8,
        "peak RSS grew from {short_kb} kB to {long_kb} kB"
    );
}

#[test]
fn long_records_are_streamed_unless_they_hold_a_force_channel() {
    // 30 s at 200 Hz: longer than the 20 s excerpt. CSV, so the streaming pass first counts
    // the rows (the header does not give the length).
    let fs = 200.0;
    let n = 6000;
    let tone = |f: f64, i: usize| (2.0 * std::f64::consts::PI * f * i as f64 / fs).sin();
    let noise = |i: usize| ((i * 7919) % 101) as f64 / 101.0 - 0.5;
    let rec = Recording::new(
        fs,
        vec![
            Channel::new(
                "acc1",
                "g",
                (0..n).map(|i| tone(12.0, i) + noise(i)).collect(),
            ),
            Channel::new(
                "acc2",
                "g",
                (0..n).map(|i| tone(31.0, i) - noise(i)).collect(),
            ),
        ],
        Source::default(),
    )
    .unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("long.csv");
    let mut bytes = Vec::new();
    modalkit::io::write_csv(&rec, &mut bytes).unwrap();
    std::fs::write(&path, bytes).unwrap();
    let settings = Settings::new();
    let opts = modalkit::io::ReadOptions::default();
    let loaded = modalkit::report::load(&path, &opts, &settings).unwrap();
    assert!(loaded.stream.is_some());
    assert_eq!(
        loaded.recording.len(),
        4000,
        "the excerpt is the first 20 s"
    );
    let input = |l: modalkit::report::Loaded| Input {
        file: InputFile {
            path: "long.csv".into(),
            sha256: "0".repeat(64),
        },
        recording: l.recording,
        read_warnings: l.read_warnings,
        summary: None,
        stream: l.stream,
    };
    let streamed = build(&[input(loaded)], &settings, &mut |_| {}).unwrap();
    // The same record in memory: statistics, PSDs, spectrogram and checks agree exactly.
    let (whole, _) = modalkit::io::read(&path, &opts).unwrap();
    let in_memory = built_for(whole, "long.csv");
    let (a, b) = (
        &streamed.report.recordings[0],
        &in_memory.report.recordings[0],
    );
    assert!(a.streamed && !b.streamed);
    assert_eq!(a.samples, n);
    let json = |v: serde_json::Result<serde_json::Value>| v.unwrap();
    for (name, x, y) in [
        (
            "psd",
            json(serde_json::to_value(a.psd.done().unwrap())),
            json(serde_json::to_value(b.psd.done().unwrap())),
        ),
        (
            "spectrogram",
            json(serde_json::to_value(a.spectrogram.done().unwrap())),
            json(serde_json::to_value(b.spectrogram.done().unwrap())),
        ),
        (
            "check",
            json(serde_json::to_value(a.check.done().unwrap())),
            json(serde_json::to_value(b.check.done().unwrap())),
        ),
    ] {
        assert_eq!(x, y, "{name}");
    }
    let (x, y) = (a.channels.done().unwrap(), b.channels.done().unwrap());
    assert_eq!(
        json(serde_json::to_value(&x.channels)),
        json(serde_json::to_value(&y.channels))
    );

    // With a force channel (unit N) the record is read whole, for the FRF.
    let mut hammer = rec.clone();
    hammer.channels[0].unit = "N".into();
    let path = tmp.path().join("hammer.csv");
    let mut bytes = Vec::new();
    modalkit::io::write_csv(&hammer, &mut bytes).unwrap();
    std::fs::write(&path, bytes).unwrap();
    let loaded = modalkit::report::load(&path, &opts, &settings).unwrap();
    assert!(loaded.stream.is_none());
    assert_eq!(loaded.recording.len(), n);
    assert!(
        loaded
            .whole_because
            .unwrap()
            .contains("'acc1' is a force channel: its unit is N")
    );
}

/// `Report::rewrite_texts` reaches every text a front end renames settings in: each `message`
/// (and `hint`) of every `warnings`, `notes` and `findings` list at any depth of report.json,
/// and each decision's `reason` and `change`. Checked against the serialized document, so a
/// section that gains a warnings list the rewrite does not visit fails here.
#[test]
fn rewrite_texts_reaches_every_warning_finding_and_decision_text() {
    use modalkit::commands::report::{ReportInput, ReportRequest, run};
    use serde_json::Value;
    let inputs = [
        "data/hammer_3dof.csv",
        "data/decay_sdof.csv",
        "data/vtb_impact_case1.csv",
    ]
    .map(|p| ReportInput::File(PathBuf::from(p)))
    .into_iter()
    .chain([ReportInput::File(PathBuf::from(
        "tests/data/real/pyuff_operational_4ch/operational_4ch.wav",
    ))])
    .collect();
    let mut built = run(
        &ReportRequest {
            inputs,
            read: Default::default(),
            settings: Settings::new(),
        },
        &mut |_| {},
    )
    .unwrap();
    built
        .report
        .rewrite_texts(&mut |t| format!("[rewritten] {t}"));
    let doc = serde_json::to_value(&built.report).unwrap();
    fn walk(v: &Value, seen: &mut usize, missed: &mut Vec<String>) {
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    let fields: &[&str] = match k.as_str() {
                        "warnings" | "notes" | "findings" => &["message", "hint"],
                        "plan" => &["reason", "change"],
                        _ => &[],
                    };
                    for item in x.as_array().into_iter().flatten() {
                        for f in fields {
                            if let Some(t) = item.get(f).and_then(Value::as_str) {
                                *seen += 1;
                                if !t.starts_with("[rewritten] ") {
                                    missed.push(format!("{k}.{f}: {t}"));
                                }
                            }
                        }
                    }
                    walk(x, seen, missed);
                }
            }
            Value::Array(a) => a.iter().for_each(|x| walk(x, seen, missed)),
            _ => {}
        }
    }
    let (mut seen, mut missed) = (0, Vec::new());
    walk(&doc, &mut seen, &mut missed);
    assert!(missed.is_empty(), "not rewritten: {missed:#?}");
    // The run has warnings in several sections, findings and a plan: the walk saw them.
    assert!(seen > 20, "only {seen} texts");
}
