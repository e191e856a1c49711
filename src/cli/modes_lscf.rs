//! `modalkit modes --method lscf`: the multi-mode fit (library: `modal::fit`) on the FRFs
//! `modes` loaded; this file only maps options and prints.

use anyhow::Context;
use serde_json::{Value, json};

use modalkit::Warning;
use modalkit::modal::fit::{FitConfig, FitResult, fit_outputs};
use modalkit::modal::{ClusterConfig, StabilizationConfig};
use modalkit::plot::stabilization::{Background, render_stabilization};

use super::common::{
    Ctx, HintExt, Outcome, describe_input, json_document, print_json, print_warnings, write_atomic,
};
use super::modes::{Args, Loaded};

/// Parses `LO:HI` (both numbers).
fn range<T: std::str::FromStr>(text: &str, what: &str) -> anyhow::Result<(T, T)> {
    let parsed = text
        .split_once(':')
        .and_then(|(a, b)| Some((a.trim().parse().ok()?, b.trim().parse().ok()?)));
    parsed
        .ok_or_else(|| anyhow::anyhow!("{what} '{text}' is not LO:HI"))
        .hint(format!(
            "write {what} as two numbers with a colon, e.g. 2:60"
        ))
}

pub fn run(args: &Args, _ctx: &Ctx, loaded: Loaded) -> anyhow::Result<Outcome> {
    let o = &args.opts;
    let orders: (usize, usize) = match &o.orders {
        Some(t) => range(t, "--orders")?,
        None => modalkit::modal::fit::DEFAULT_ORDERS,
    };
    let band: Option<(f64, f64)> = match &o.band {
        Some(t) => Some(range(t, "--band")?),
        None => match (o.fmin, o.fmax) {
            (None, None) => None,
            (lo, hi) => Some((lo.unwrap_or(0.0), hi.unwrap_or(f64::INFINITY))),
        },
    };
    let config = FitConfig {
        band_hz: band,
        orders,
        stabilization: StabilizationConfig {
            freq_tol: o.freq_tol,
            zeta_tol: o.zeta_tol,
            mac_tol: o.mac_tol,
            ..Default::default()
        },
        cluster: ClusterConfig::default(),
        select_hz: o.select.clone(),
        ..Default::default()
    };
    let result = fit_outputs(&loaded.frequency_hz, &loaded.outputs, &config)
        .map_err(anyhow::Error::from)
        .hint("check --band (it must hold enough lines) and --orders (1 <= LO <= HI <= 400)")?;
    let mut warnings = loaded.warnings.clone();
    if result.modes.is_empty() {
        warnings.push(Warning::new(
            "no-modes",
            "no cluster of poles stayed stable over enough orders: widen --band or raise --orders",
        ));
    }
    super::modes::write_modes_uff(
        args,
        &result
            .modes
            .iter()
            .map(|m| modalkit::io::uff::write::OutputMode {
                frequency_hz: m.frequency_hz,
                zeta: m.zeta,
                shape: m
                    .shape
                    .iter()
                    .map(|c| (c.output.clone(), c.value))
                    .collect(),
                complex_shape: Some(m.complex_shape.clone()),
            })
            .collect::<Vec<_>>(),
    )?;
    if let Some(path) = &o.stabilization {
        let sum: Vec<f64> = (0..loaded.frequency_hz.len())
            .map(|k| loaded.outputs.iter().map(|out| out.values[k].norm()).sum())
            .collect();
        let selected: Vec<f64> = result.modes.iter().map(|m| m.frequency_hz).collect();
        let svg = render_stabilization(
            &result.stabilization,
            Some(Background {
                label: "sum |H|",
                frequency_hz: &loaded.frequency_hz,
                values: &sum,
            }),
            &selected,
            1000,
            600,
        )
        .context("cannot draw the stabilization diagram")?;
        write_atomic(path, args.force, &args.files, svg.as_bytes())?;
    }
    if args.json {
        let inputs: Vec<Value> = args
            .files
            .iter()
            .map(|p| describe_input(p).and_then(|d| Ok(serde_json::to_value(d)?)))
            .collect::<anyhow::Result<_>>()?;
        let mut settings = serde_json::to_value(&config)?;
        if let Value::Object(s) = &mut settings {
            s.insert("method".into(), json!("lscf"));
            s.insert("source".into(), json!(loaded.kind));
            s.insert("frf".into(), loaded.frf_settings.clone());
        }
        let doc = json_document(
            "modes",
            Value::Array(inputs),
            settings,
            &warnings,
            body(&result, &loaded, o.poles),
        );
        print_json(&doc)?;
    } else {
        print_table(&result);
        print_warnings(&warnings);
    }
    Ok(Outcome::Done)
}

fn finite(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

fn body(result: &FitResult, loaded: &Loaded, all_poles: bool) -> Value {
    let modes: Vec<Value> = result
        .modes
        .iter()
        .map(|m| {
            json!({
                "frequency_hz": m.frequency_hz,
                "zeta": m.zeta,
                "frequency_spread_hz": m.frequency_spread_hz,
                "zeta_spread": m.zeta_spread,
                "method": "lscf",
                "shape": m.shape.iter().zip(&m.complex_shape).map(|(c, z)| json!({
                    "output": c.output, "value": c.value, "complex": {"re": z.re, "im": z.im},
                })).collect::<Vec<_>>(),
                "mpc": m.mpc,
                "mpd": m.mpd_deg,
                "cluster_size": m.cluster_size,
                "modal_mass": m.modal_mass,
            })
        })
        .collect();
    let candidates: Vec<Value> = result
        .rejected
        .iter()
        .map(|r| json!({"frequency_hz": r.frequency_hz, "zeta": r.zeta, "cluster_size": r.cluster_size, "reason": r.reason}))
        .collect();
    let fit_error: Vec<Value> = loaded
        .outputs
        .iter()
        .zip(&result.fit_error_percent)
        .map(|(o, e)| json!({"output": o.name, "percent": finite(*e)}))
        .collect();
    let mac: Vec<Vec<Value>> = result
        .mac
        .iter()
        .map(|row| row.iter().map(|&v| finite(v)).collect())
        .collect();
    let mut body = json!({
        "modes": modes,
        "candidates": candidates,
        "mac": mac,
        "fit_error": fit_error,
        "stabilization": {
            "orders": result.stabilization.orders,
            "dropped": result.stabilization.dropped,
            "settings": result.stabilization.settings,
        },
        "outputs": loaded.outputs.iter().map(|o| o.name.clone()).collect::<Vec<_>>(),
        "averages": loaded.averages,
    });
    if all_poles && let Value::Object(b) = &mut body {
        b.insert(
            "poles".into(),
            serde_json::to_value(&result.stabilization.poles).unwrap_or(Value::Null),
        );
    }
    body
}

fn print_table(result: &FitResult) {
    println!(
        "{} mode(s) by LSCF, orders {}..{} (step {})",
        result.modes.len(),
        result.settings.orders.0,
        result.settings.orders.1,
        result.settings.order_step
    );
    println!("  #  f_n [Hz]     +-      zeta [%]   +-     poles   MPC    MPD [deg]");
    for (i, m) in result.modes.iter().enumerate() {
        println!(
            "{:>3}  {:>10.4} {:>8.4}  {:>8.4} {:>7.4}  {:>5}  {:>6.3}  {:>6.2}",
            i + 1,
            m.frequency_hz,
            m.frequency_spread_hz,
            100.0 * m.zeta,
            100.0 * m.zeta_spread,
            m.cluster_size,
            m.mpc,
            m.mpd_deg
        );
    }
    for r in &result.rejected {
        println!("  not a mode: {:.4} Hz ({})", r.frequency_hz, r.reason);
    }
}
