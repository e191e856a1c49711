//! Apparent frequency of a sampled tone (aliasing) and a plain explanation of it.
//!
//! Sampling at `fs` cannot tell a tone at `f` from one at `f + k fs` (any whole number `k`), nor
//! from one at `k fs - f`: between two samples they all advance by the same fraction of a cycle,
//! up to whole cycles that the samples cannot see. The tone therefore appears at
//! `f_a = |f - fs * round(f / fs)|`, always between 0 and the Nyquist frequency `f_N = fs / 2`.
//!
//! Sampling exactly at twice a tone's frequency is not enough (textbook erratum 30: Shannon's
//! theorem needs `fs > 2 f` strictly; at `fs = 2 f` every sample can be zero), so a tone at or
//! above `f_N` is flagged as aliased.

use serde::Serialize;

use super::SamplingError;

/// Relative tolerance for "exactly at" a Nyquist or sample-rate multiple: frequencies typed in
/// decimal (0.15 Hz at 0.3 S/s) do not land exactly on binary fractions.
pub const EXACT_RELATIVE_TOLERANCE: f64 = 1e-12;

/// Rule of thumb for time-domain work (peak picking, log decrement): at least this many samples
/// per cycle of the highest frequency of interest (textbook section 7.3.2).
pub const SAMPLES_PER_CYCLE_TIME_DOMAIN: f64 = 10.0;

/// What sampling at `sample_rate_hz` does to a tone at `frequency_hz`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alias {
    /// The tone's true frequency.
    pub frequency_hz: f64,
    /// The sample rate.
    pub sample_rate_hz: f64,
    /// `fs / 2`.
    pub nyquist_hz: f64,
    /// Apparent frequency after sampling, `|f - fs * round(f / fs)|`, in `0..=fs/2`.
    pub alias_hz: f64,
    /// True when `f >= fs / 2`: the samples do not identify the tone (exactly `fs / 2` included).
    pub aliased: bool,
    /// True when `f` is exactly the Nyquist frequency (within [`EXACT_RELATIVE_TOLERANCE`]):
    /// the samples' amplitude depends on the phase and can be zero.
    pub at_nyquist: bool,
    /// Nyquist zone, 1-based: zone k holds `(k - 1) fs/2 <= f < k fs/2`. Zone 1 is the band that
    /// is sampled faithfully.
    pub zone: u64,
    /// True in even zones: the tone is mirrored (a rising `f` gives a falling alias, and the
    /// phase is reversed).
    pub inverted: bool,
    /// The multiple of fs nearest to `f`, `round(f / fs)`.
    pub nearest_multiple: u64,
    /// `fs / f` (infinite for DC).
    pub samples_per_cycle: f64,
    /// The smallest sample rate that does not alias this tone is anything above this: `2 f`.
    pub min_sample_rate_hz: f64,
    /// Sample rate for time-domain work, [`SAMPLES_PER_CYCLE_TIME_DOMAIN`] samples per cycle.
    pub time_domain_sample_rate_hz: f64,
}

/// The apparent frequency of a tone at `frequency_hz` sampled at `sample_rate_hz`.
///
/// ```
/// use modalkit::sampling::alias;
/// let a = alias(3.0, 5.0).unwrap(); // textbook figure 7.10
/// assert_eq!(a.alias_hz, 2.0);
/// assert!(a.aliased && a.inverted);
/// assert_eq!(alias(7.0, 5.0).unwrap().alias_hz, 2.0);
/// assert!(alias(2.5, 5.0).unwrap().aliased); // exactly fs/2 is not enough
/// assert!(!alias(2.0, 5.0).unwrap().aliased);
/// ```
pub fn alias(frequency_hz: f64, sample_rate_hz: f64) -> Result<Alias, SamplingError> {
    if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
        return Err(SamplingError::BadSampleRate(sample_rate_hz));
    }
    if !(frequency_hz.is_finite() && frequency_hz >= 0.0) {
        return Err(SamplingError::BadFrequency(frequency_hz));
    }
    let fs = sample_rate_hz;
    let f = frequency_hz;
    let nyquist = fs / 2.0;
    let cycles_per_sample = f / fs;
    let multiple = cycles_per_sample.round();
    let tol = EXACT_RELATIVE_TOLERANCE * fs;
    let mut alias_hz = (f - multiple * fs).abs();
    // Snap values that are meant to be exact (DC alias of a multiple of fs, or fs/2).
    if alias_hz < tol {
        alias_hz = 0.0;
    }
    if (alias_hz - nyquist).abs() < tol {
        alias_hz = nyquist;
    }
    let at_nyquist = (f - nyquist).abs() < tol;
    let aliased = f >= nyquist - tol;
    // Zone from the half-cycles per sample; a value a rounding error below a boundary counts as
    // on it, so 2.5 Hz at 5 S/s is the start of zone 2.
    let half_cycles = f / nyquist;
    let zone = ((half_cycles + EXACT_RELATIVE_TOLERANCE).floor() as u64).saturating_add(1);
    Ok(Alias {
        frequency_hz: f,
        sample_rate_hz: fs,
        nyquist_hz: nyquist,
        alias_hz,
        aliased,
        at_nyquist,
        zone,
        inverted: zone.is_multiple_of(2),
        nearest_multiple: multiple as u64,
        samples_per_cycle: if f > 0.0 { fs / f } else { f64::INFINITY },
        min_sample_rate_hz: 2.0 * f,
        time_domain_sample_rate_hz: SAMPLES_PER_CYCLE_TIME_DOMAIN * f,
    })
}

/// Formats a number the way the explanations do: up to 6 significant digits, no trailing
/// zeros.
///
/// ```
/// assert_eq!(modalkit::sampling::num(2.50), "2.5");
/// ```
pub fn num(x: f64) -> String {
    sig(x, 6)
}

/// Formats a number with up to `digits` significant digits, no trailing zeros.
///
/// ```
/// assert_eq!(modalkit::sampling::sig(1.37997, 3), "1.38");
/// ```
pub fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let decimals = (digits as i32 - 1 - x.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A share (0..1) as a percentage for prose: 3 significant digits, "under 0.01%" for less.
pub(crate) fn percent(share: f64) -> String {
    if share < 1e-4 {
        "under 0.01%".into()
    } else {
        format!("{}%", sig(100.0 * share, 3))
    }
}

impl Alias {
    /// One paragraph, in plain words, of why the tone appears where it does.
    ///
    /// ```
    /// let text = modalkit::sampling::alias(3.0, 5.0).unwrap().explanation();
    /// assert!(text.contains("appears at 2 Hz"));
    /// ```
    pub fn explanation(&self) -> String {
        let f = num(self.frequency_hz);
        let fs = num(self.sample_rate_hz);
        let f_n = num(self.nyquist_hz);
        let fa = num(self.alias_hz);
        let c = self.frequency_hz / self.sample_rate_hz;
        let residual = c - self.nearest_multiple as f64;
        let head = format!(
            "Sampled at {fs} S/s, the Nyquist frequency is fs/2 = {f_n} Hz; only tones below it \
             are recorded faithfully."
        );
        let faster = format!(
            "To record {f} Hz, sample faster than 2 x {f} = {} S/s (strictly more: at exactly \
             twice the frequency the samples can all be zero), and for time-domain work such as \
             log decrement use at least {} samples per cycle ({} S/s); or remove everything \
             above the Nyquist frequency with an analogue anti-alias filter before the \
             converter. No processing after sampling can undo aliasing.",
            num(self.min_sample_rate_hz),
            num(SAMPLES_PER_CYCLE_TIME_DOMAIN),
            num(self.time_domain_sample_rate_hz),
        );
        if self.frequency_hz == 0.0 {
            return format!(
                "{head} A constant (0 Hz, DC) is the same at every sample, so it is never \
                 aliased."
            );
        }
        if !self.aliased {
            let spc = num(self.samples_per_cycle);
            let time_note = if self.samples_per_cycle < SAMPLES_PER_CYCLE_TIME_DOMAIN {
                format!(
                    " It is sampled {spc} times per cycle: enough for spectra, but fewer than \
                     the {} per cycle wanted for time-domain work such as log decrement \
                     (sample at {} S/s or more for that).",
                    num(SAMPLES_PER_CYCLE_TIME_DOMAIN),
                    num(self.time_domain_sample_rate_hz)
                )
            } else {
                format!(" It is sampled {spc} times per cycle.")
            };
            return format!(
                "{head} {f} Hz is below it (Nyquist zone 1), so it appears at its true \
                 frequency, {f} Hz: between two samples it advances {} of a cycle, less than \
                 half a cycle, and no slower tone fits the same samples.{time_note}",
                num(c)
            );
        }
        if self.at_nyquist {
            return format!(
                "{head} {f} Hz is exactly at the Nyquist frequency: it advances exactly half a \
                 cycle between samples, so every sample lands at the same two points of the \
                 wave. What the samples show depends on the phase: for a sine starting at zero, \
                 every sample is zero and the tone is invisible. The samples cannot measure its \
                 amplitude, so it counts as aliased. {faster}"
            );
        }
        let n = self.nearest_multiple;
        let whole = format!("{n} whole cycle{}", if n == 1 { "" } else { "s" });
        let how = if self.alias_hz == 0.0 {
            format!(
                "{f} Hz is a whole multiple ({n} x {fs}) of the sample rate: it advances exactly \
                 {whole} between samples, so every sample catches the wave at the same point and \
                 it appears as a constant, 0 Hz (DC)."
            )
        } else {
            let r = num(residual.abs());
            let (moves, tone) = if residual < 0.0 {
                (
                    format!(
                        "advancing {whole} and going back {r} of a cycle ({} = {n} - {r})",
                        num(c)
                    ),
                    format!(
                        "going back {r} of a cycle each sample is what a tone at {fa} Hz ({r} x {fs}) does, with its phase reversed (mirrored)"
                    ),
                )
            } else {
                (
                    format!(
                        "advancing {whole} and then {r} of a cycle ({} = {n} + {r})",
                        num(c)
                    ),
                    format!(
                        "advancing {r} of a cycle each sample is what a tone at {fa} Hz ({r} x {fs}) does"
                    ),
                )
            };
            format!(
                "{f} Hz is above it (Nyquist zone {}): between two samples it advances {} \
                 cycles, which the samples cannot tell from {moves}, because whole cycles \
                 between samples leave no trace. And {tone}. So the samples fit a tone at {fa} Hz \
                 exactly (|{f} - {n} x {fs}| = {fa} Hz), and {f} Hz appears at {fa} Hz in every \
                 analysis of these samples.",
                self.zone,
                num(c),
            )
        };
        format!("{head} {how} {faster}")
    }
}

/// The apparent frequency as a function of the true one: the folding diagram's curve, sampled at
/// `points` frequencies from 0 to `max_hz`, plus the exact corners at multiples of `fs/2`.
///
/// ```
/// let (f, fa) = modalkit::sampling::folding_curve(5.0, 10.0, 3);
/// assert!(f.contains(&2.5) && f.contains(&5.0));
/// assert_eq!(fa[f.iter().position(|&x| x == 5.0).unwrap()], 0.0);
/// ```
pub fn folding_curve(sample_rate_hz: f64, max_hz: f64, points: usize) -> (Vec<f64>, Vec<f64>) {
    let nyquist = sample_rate_hz / 2.0;
    let mut f: Vec<f64> = (0..points.max(2))
        .map(|i| max_hz * i as f64 / (points.max(2) - 1) as f64)
        .collect();
    if nyquist > 0.0 && nyquist.is_finite() {
        let corners = (max_hz / nyquist).floor() as usize;
        f.extend((1..=corners).map(|k| k as f64 * nyquist));
    }
    f.sort_by(f64::total_cmp);
    f.dedup();
    let fa = f
        .iter()
        .map(|&x| alias(x, sample_rate_hz).map_or(f64::NAN, |a| a.alias_hz))
        .collect();
    (f, fa)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zones_and_mirroring() {
        let a = alias(7.0, 5.0).unwrap();
        assert_eq!((a.zone, a.inverted, a.nearest_multiple), (3, false, 1));
        let a = alias(8.0, 5.0).unwrap();
        assert_eq!((a.zone, a.inverted, a.alias_hz), (4, true, 2.0));
        let a = alias(2.5, 5.0).unwrap();
        assert!(a.at_nyquist && a.aliased && a.zone == 2);
        assert_eq!(a.alias_hz, 2.5);
    }

    #[test]
    fn decimal_inputs_land_on_exact_boundaries() {
        let a = alias(0.15, 0.3).unwrap();
        assert!(a.at_nyquist && a.aliased);
        let a = alias(0.3, 0.1).unwrap();
        assert_eq!(a.alias_hz, 0.0);
    }

    #[test]
    fn rejects_bad_numbers() {
        assert!(alias(1.0, 0.0).is_err());
        assert!(alias(-1.0, 5.0).is_err());
        assert!(alias(f64::NAN, 5.0).is_err());
    }

    #[test]
    fn explanations_name_the_alias() {
        let t = alias(7.0, 5.0).unwrap().explanation();
        assert!(t.contains("appears at 2 Hz"), "{t}");
        assert!(t.contains("|7 - 1 x 5| = 2 Hz"), "{t}");
        let t = alias(10.0, 5.0).unwrap().explanation();
        assert!(t.contains("0 Hz (DC)"), "{t}");
        let t = alias(2.5, 5.0).unwrap().explanation();
        assert!(t.contains("every sample is zero"), "{t}");
        let t = alias(1.0, 5.0).unwrap().explanation();
        assert!(t.contains("true frequency, 1 Hz"), "{t}");
        assert!(t.contains("fewer than the 10 per cycle"), "{t}");
    }

    #[test]
    fn num_formats_plainly() {
        assert_eq!(num(2.0), "2");
        assert_eq!(num(0.4), "0.4");
        assert_eq!(num(1280.0), "1280");
        assert_eq!(num(0.000152587890625), "0.000152588");
    }
}
