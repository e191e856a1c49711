//! The FRF plot `modalkit frf --plot` and the report draw: |H| (log) and phase of the primary
//! estimator for every output, coherence beneath, with optional markers (the picked modes).

use super::{Axis, Panel, PlotError, Series, render};
use crate::frf::FrfResult;

/// |H| (log), phase (deg) and coherence of every output, stacked, `width` x `height` pixels.
/// DC and lines without a finite value are left out (a log axis cannot show them). `marks`
/// (frequency in Hz, label) are drawn on every panel, the labels on the magnitude panel.
///
/// ```
/// let r = modalkit::frf::FrfResult::example();
/// let svg = modalkit::plot::frf::render_frf(&r, &[(0.5, "mode 1".into())], 900, 900).unwrap();
/// assert!(svg.starts_with("<svg") && svg.contains("coherence"));
/// ```
pub fn render_frf(
    r: &FrfResult,
    marks: &[(f64, String)],
    width: u32,
    height: u32,
) -> Result<String, PlotError> {
    let est = r.settings.estimator;
    let name = est.name().to_uppercase();
    let unit = r
        .outputs
        .first()
        .map_or(String::new(), |o| o.frf_unit.clone());
    let form = r.outputs.first().map_or("", |o| {
        o.form.map_or(
            crate::frf::form::UNKNOWN_FORM,
            crate::frf::form::FrfForm::name,
        )
    });
    let f = &r.frequency_hz;
    let series = |values: &dyn Fn(usize) -> f64| -> (Vec<f64>, Vec<f64>) {
        (1..f.len())
            .filter_map(|i| {
                let v = values(i);
                v.is_finite().then_some((f[i], v))
            })
            .unzip()
    };
    let mut mag = Panel::new(
        format!("{name} magnitude ({form})"),
        Axis::linear("frequency [Hz]"),
        Axis::log(format!("|{name}| [{unit}]")),
    );
    let mut phase = Panel::new(
        format!("{name} phase"),
        Axis::linear("frequency [Hz]"),
        Axis::linear("phase [deg]").with_range(-180.0, 180.0),
    );
    let coherence_title = if r.coherence_informative() {
        format!("coherence ({} averages)", r.averages)
    } else {
        "coherence (1 average: identically 1, no information)".to_string()
    };
    let mut coh = Panel::new(
        coherence_title,
        Axis::linear("frequency [Hz]"),
        Axis::linear("coherence [1]").with_range(0.0, 1.05),
    );
    for o in &r.outputs {
        let h = o.h(est);
        let (x, y) = series(&|i| h[i].norm().max(f64::MIN_POSITIVE));
        mag = mag.with(Series::line(o.name.clone(), x, y));
        let (x, y) = series(&|i| h[i].arg().to_degrees());
        phase = phase.with(Series::line(o.name.clone(), x, y));
        let (x, y) = series(&|i| o.coherence.get(i).copied().unwrap_or(f64::NAN));
        coh = coh.with(Series::line(o.name.clone(), x, y));
    }
    if !marks.is_empty() {
        mag.markers = marks.to_vec();
        phase.markers = marks.iter().map(|(x, _)| (*x, String::new())).collect();
        coh.markers = phase.markers.clone();
    }
    render(&[mag, phase, coh], width, height)
}
