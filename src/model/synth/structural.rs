//! Structural test records: free decays, hammer tests and random (shaker) tests on an
//! [`Mdof`] (use [`Mdof::from_sdof`] for one degree of freedom).

use std::f64::consts::PI;

use nalgebra::DVector;
use num_complex::Complex64;
use serde::Serialize;

use super::signals::{NOISE_STREAM, band_lines, inverse_real};
use super::{
    Acquisition, ResponseKind, Rng, Synthesized, TrueHit, Truth, check_dofs, check_rate, recording,
    true_modes,
};
use crate::Channel;
use crate::model::Sdof;
use crate::model::statespace::{Foh, ModalFoh};
use crate::model::{DampingModel, Mdof, Modes};
use crate::model::{ModelError, positive};

/// Auto hit spacing lets the slowest-decaying mode fall to 1/1000 of its amplitude (60 dB)
/// before the next hit, so hits do not overlap measurably.
const AUTO_SPACING_DECAY_RATIO: f64 = 1000.0;

/// Default internal oversampling of hammer synthesis during the pulses: the half-sine is
/// piecewise linear on a grid 256x finer than fs, so the force impulse (and the response) is low
/// by about (pi / (256 x samples per pulse))^2 / 12, 3e-6 for a pulse of two samples. Between
/// pulses the force is zero and one exact step per sample suffices, so this costs little.
pub const DEFAULT_OVERSAMPLE: usize = 256;

/// Most hits in one synthesized record (far more than any test averages; bounds memory).
const MAX_HITS: usize = 10_000;

/// Largest accepted oversampling factor (cost grows linearly with it).
const MAX_OVERSAMPLE: usize = 4096;

/// Time-domain engine: modal oscillators (undamped or proportional damping) or the full state
/// space (general viscous damping), both discretized exactly for a piecewise-linear force.
enum Engine {
    Modal {
        osc: Vec<ModalFoh>,
        osc_coarse: Vec<ModalFoh>,
        omega2: Vec<f64>,
        c: Vec<f64>,
        /// P[input, r]
        b: Vec<f64>,
        /// P[output, r] per output
        p_out: Vec<Vec<f64>>,
        state: Vec<[f64; 2]>,
    },
    Full {
        foh: Foh,
        foh_coarse: Foh,
        /// Rows n+out of A and entries n+out of B: the acceleration of each output.
        acc_rows: Vec<(Vec<f64>, f64)>,
        outputs: Vec<usize>,
        n: usize,
        state: DVector<f64>,
    },
}

pub(super) fn is_modal(modes: &Modes) -> bool {
    matches!(
        modes.zeta_method,
        DampingModel::Undamped | DampingModel::Proportional
    )
}

/// The system a record is synthesized on: its modes, where the force enters and which DOFs
/// (0-based) are recorded.
struct Plant<'a> {
    system: &'a Mdof,
    modes: &'a Modes,
    input: usize,
    outputs: &'a [usize],
}

/// The initial displacement (m) and velocity (m/s) of every DOF.
struct Start<'a> {
    x0: &'a [f64],
    v0: &'a [f64],
}

/// The output samples: what is recorded, at what rate (Hz), how many, and the fine steps per
/// sample interval where the force is resolved.
struct Grid {
    kind: ResponseKind,
    fs: f64,
    n_out: usize,
    oversample: usize,
}

impl Engine {
    /// The engine for `plant` with fine step `dt` (s), coarse step `oversample` dt, from
    /// `start`.
    fn new(
        plant: &Plant<'_>,
        dt: f64,
        oversample: usize,
        start: &Start<'_>,
    ) -> Result<Engine, ModelError> {
        let Plant {
            system,
            modes,
            input,
            outputs,
        } = *plant;
        let Start { x0, v0 } = *start;
        let coarse = dt * oversample as f64;
        let n = system.dofs();
        if is_modal(modes) {
            let p = &modes.mass_normalized;
            let (q0, qd0) = modes.modal_initial_conditions(system, x0, v0)?;
            let omega2: Vec<f64> = modes.eigenvalues.clone();
            let c: Vec<f64> = (0..n).map(|r| modes.modal_c(r)).collect();
            Ok(Engine::Modal {
                osc: (0..n)
                    .map(|r| ModalFoh::new(omega2[r].sqrt(), c[r], dt))
                    .collect::<Result<_, _>>()?,
                osc_coarse: (0..n)
                    .map(|r| ModalFoh::new(omega2[r].sqrt(), c[r], coarse))
                    .collect::<Result<_, _>>()?,
                b: (0..n).map(|r| p[(input, r)]).collect(),
                p_out: outputs
                    .iter()
                    .map(|&o| (0..n).map(|r| p[(o, r)]).collect())
                    .collect(),
                state: q0.iter().zip(&qd0).map(|(&q, &qd)| [q, qd]).collect(),
                omega2,
                c,
            })
        } else {
            let a = system.state_matrix()?;
            let bvec = system.mass_solve_unit(input)?;
            let mut b = DVector::zeros(2 * n);
            b.rows_mut(n, n).copy_from(&bvec);
            let foh = Foh::new(&a, &b, dt)?;
            let foh_coarse = Foh::new(&a, &b, coarse)?;
            let mut state = DVector::zeros(2 * n);
            for i in 0..n {
                state[i] = x0[i];
                state[n + i] = v0[i];
            }
            Ok(Engine::Full {
                acc_rows: outputs
                    .iter()
                    .map(|&o| (a.row(n + o).iter().copied().collect(), b[n + o]))
                    .collect(),
                outputs: outputs.to_vec(),
                foh,
                foh_coarse,
                n,
                state,
            })
        }
    }

    /// Writes the outputs of the current state under input force `u` into `out`.
    fn outputs(&self, kind: ResponseKind, u: f64, out: &mut [f64]) {
        match self {
            Engine::Modal {
                omega2,
                c,
                b,
                p_out,
                state,
                ..
            } => {
                for (o, coeffs) in out.iter_mut().zip(p_out) {
                    let mut sum = 0.0;
                    for r in 0..state.len() {
                        let [q, qd] = state[r];
                        let v = match kind {
                            ResponseKind::Displacement => q,
                            ResponseKind::Velocity => qd,
                            ResponseKind::Acceleration => b[r] * u - c[r] * qd - omega2[r] * q,
                        };
                        sum += coeffs[r] * v;
                    }
                    *o = sum;
                }
            }
            Engine::Full {
                acc_rows,
                outputs,
                n,
                state,
                ..
            } => {
                for (k, o) in out.iter_mut().enumerate() {
                    *o = match kind {
                        ResponseKind::Displacement => state[outputs[k]],
                        ResponseKind::Velocity => state[n + outputs[k]],
                        ResponseKind::Acceleration => {
                            let (row, bk) = &acc_rows[k];
                            row.iter()
                                .zip(state.iter())
                                .map(|(a, s)| a * s)
                                .sum::<f64>()
                                + bk * u
                        }
                    };
                }
            }
        }
    }

    /// Advances one fine step (or one coarse step, `coarse`) with the force going linearly
    /// from u0 to u1.
    fn step(&mut self, u0: f64, u1: f64, coarse: bool) {
        match self {
            Engine::Modal {
                osc,
                osc_coarse,
                b,
                state,
                ..
            } => {
                let osc = if coarse { osc_coarse } else { osc };
                for r in 0..state.len() {
                    state[r] = osc[r].step(state[r], b[r] * u0, b[r] * u1);
                }
            }
            Engine::Full {
                foh,
                foh_coarse,
                state,
                ..
            } => {
                let d = if coarse { foh_coarse } else { foh };
                let next = &d.phi * &*state + &d.gamma1 * u0 + &d.gamma2 * (u1 - u0);
                *state = next;
            }
        }
    }
}

/// Runs the engine over `n_out` output samples at `fs`, with the force given at fine step j
/// (of `oversample` per output interval) by `force(j)`. Output intervals where `fine(i)` is
/// false are taken in one step with the force linear between the interval's ends (exact when
/// the force is zero or linear there, e.g. between hammer hits). Returns one vector per output.
fn run(
    plant: &Plant<'_>,
    grid: &Grid,
    start: &Start<'_>,
    force: impl Fn(usize) -> f64,
    fine: impl Fn(usize) -> bool,
) -> Result<Vec<Vec<f64>>, ModelError> {
    let Grid {
        kind,
        fs,
        n_out,
        oversample,
    } = *grid;
    let outputs = plant.outputs;
    let dt = 1.0 / (fs * oversample as f64);
    let mut engine = Engine::new(plant, dt, oversample, start)?;
    let mut out = vec![Vec::with_capacity(n_out); outputs.len()];
    let mut now = vec![0.0; outputs.len()];
    let mut u_prev = force(0);
    for i in 0..n_out {
        engine.outputs(kind, u_prev, &mut now);
        for (o, v) in out.iter_mut().zip(&now) {
            o.push(*v);
        }
        if i + 1 == n_out {
            break;
        }
        if oversample > 1 && fine(i) {
            for j in 0..oversample {
                let u_next = force(i * oversample + j + 1);
                engine.step(u_prev, u_next, false);
                u_prev = u_next;
            }
        } else {
            let u_next = force((i + 1) * oversample);
            engine.step(u_prev, u_next, true);
            u_prev = u_next;
        }
    }
    Ok(out)
}

fn response_channels(kind: ResponseKind, dofs: &[usize], data: Vec<Vec<f64>>) -> Vec<Channel> {
    dofs.iter()
        .zip(data)
        .map(|(&d, x)| Channel::new(format!("{}{}", kind.prefix(), d + 1), kind.unit(), x))
        .collect()
}

/// What a synthesized free decay records: the response quantity, the sample rate and the
/// record length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DecayRecord {
    /// Displacement, velocity or acceleration.
    pub kind: ResponseKind,
    /// Sample rate, Hz.
    pub fs: f64,
    /// Record length, s.
    pub duration_s: f64,
}

/// Free decay of an SDOF from x0 (m), v0 (m/s): one channel `disp1`/`vel1`/`acc1`, exact
/// closed form at the sample instants.
///
/// ```
/// use modalkit::model::{Sdof, synth::{ResponseKind, Acquisition, DecayRecord, sdof_decay}};
/// let s = Sdof::from_natural_frequency(5.0, 0.02, 1.0).unwrap();
/// let record = DecayRecord { kind: ResponseKind::Displacement, fs: 100.0, duration_s: 2.0 };
/// let rec = sdof_decay(&s, 0.01, 0.0, &record, &Acquisition::default(), 1).unwrap();
/// assert_eq!(rec.recording.channels[0].samples[0], 0.01);
/// assert!((rec.truth.modes[0].zeta.unwrap() - 0.02).abs() < 1e-12);
/// ```
pub fn sdof_decay(
    system: &Sdof,
    x0: f64,
    v0: f64,
    record: &DecayRecord,
    acquisition: &Acquisition,
    seed: u64,
) -> Result<Synthesized, ModelError> {
    let DecayRecord {
        kind,
        fs,
        duration_s,
    } = *record;
    let n = check_rate(fs, duration_s)?;
    crate::model::finite("initial displacement", x0)?;
    crate::model::finite("initial velocity", v0)?;
    acquisition.check("response")?;
    let mut x: Vec<f64> = (0..n)
        .map(|i| {
            let m = system.free_response(x0, v0, i as f64 / fs);
            match kind {
                ResponseKind::Displacement => m.displacement,
                ResponseKind::Velocity => m.velocity,
                ResponseKind::Acceleration => m.acceleration,
            }
        })
        .collect();
    let mut rng = Rng::new(seed ^ NOISE_STREAM);
    acquisition.apply(&mut x, &mut rng);
    let mdof = Mdof::from_sdof(system);
    let truth = Truth {
        modes: true_modes(&mdof.modes()?),
        response_dofs: vec![1],
        response_kind: Some(kind),
        method: format!(
            "closed-form free response ({})",
            system.damping_case().as_str()
        ),
        ..Truth::default()
    };
    let rec = recording(
        fs,
        response_channels(kind, &[0], vec![x]),
        format!(
            "SDOF free decay: f_n {} Hz, zeta {}, x0 {x0} m, v0 {v0} m/s",
            system.natural_frequency_hz(),
            system.zeta()
        ),
        vec![("seed".into(), seed.to_string())],
    )?;
    Ok(Synthesized {
        recording: rec,
        truth,
    })
}

/// Free decay of an MDOF system from x0, v0 (one entry per DOF) at the chosen DOFs (0-based).
/// Exact: per-mode (or full state) transition matrices e^(A / fs).
pub fn mdof_decay(
    system: &Mdof,
    x0: &[f64],
    v0: &[f64],
    dofs: &[usize],
    record: &DecayRecord,
    acquisition: &Acquisition,
    seed: u64,
) -> Result<Synthesized, ModelError> {
    let DecayRecord {
        kind,
        fs,
        duration_s,
    } = *record;
    let n = check_rate(fs, duration_s)?;
    check_dofs(system, dofs)?;
    acquisition.check("response")?;
    let modes = system.modes()?;
    let plant = Plant {
        system,
        modes: &modes,
        input: 0,
        outputs: dofs,
    };
    let grid = Grid {
        kind,
        fs,
        n_out: n,
        oversample: 1,
    };
    let mut data = run(&plant, &grid, &Start { x0, v0 }, |_| 0.0, |_| false)?;
    let mut rng = Rng::new(seed ^ NOISE_STREAM);
    for ch in &mut data {
        acquisition.apply(ch, &mut rng);
    }
    let truth = Truth {
        modes: true_modes(&modes),
        response_dofs: dofs.iter().map(|d| d + 1).collect(),
        response_kind: Some(kind),
        method: method_text(&modes, 1),
        ..Truth::default()
    };
    let rec = recording(
        fs,
        response_channels(kind, dofs, data),
        format!("{}-DOF free decay", system.dofs()),
        vec![("seed".into(), seed.to_string())],
    )?;
    Ok(Synthesized {
        recording: rec,
        truth,
    })
}

fn method_text(modes: &Modes, oversample: usize) -> String {
    let engine = if is_modal(modes) {
        "per-mode exact transition matrices"
    } else {
        "full state-space exact transition matrix (non-proportional damping)"
    };
    format!(
        "{engine}, force piecewise linear (first-order hold) on a grid {oversample}x finer than fs"
    )
}

/// Response at `outputs` (0-based DOFs) to a sampled force on `input`, from rest: the force is
/// taken as piecewise linear between its samples (first-order hold), for which the result is
/// exact (Duhamel's integral of the interpolated force, evaluated by exact transition
/// matrices). One vector per output, as long as `force`.
///
/// ```
/// use modalkit::model::{Mdof, synth::{ResponseKind, forced_response}};
/// // A unit step (after the first sample) on k = 4 N/m settles at 0.25 m.
/// let sys = Mdof::parse("1", "4", Some("2")).unwrap();
/// let mut f = vec![1.0; 2000];
/// f[0] = 0.0;
/// let x = forced_response(&sys, 0, &f, 100.0, &[0], ResponseKind::Displacement).unwrap();
/// assert!((x[0][1999] - 0.25).abs() < 1e-6);
/// ```
pub fn forced_response(
    system: &Mdof,
    input: usize,
    force: &[f64],
    fs: f64,
    outputs: &[usize],
    kind: ResponseKind,
) -> Result<Vec<Vec<f64>>, ModelError> {
    positive("sample rate", fs)?;
    system.check_dof(input)?;
    check_dofs(system, outputs)?;
    if force.is_empty() {
        return Err(ModelError::BadSettings("empty force record".into()));
    }
    if let Some(i) = force.iter().position(|v| !v.is_finite()) {
        return Err(ModelError::BadSettings(format!(
            "force sample {i} is not a finite number"
        )));
    }
    let modes = system.modes()?;
    let zeros = vec![0.0; system.dofs()];
    let plant = Plant {
        system,
        modes: &modes,
        input,
        outputs,
    };
    let grid = Grid {
        kind,
        fs,
        n_out: force.len(),
        oversample: 1,
    };
    let start = Start {
        x0: &zeros,
        v0: &zeros,
    };
    run(
        &plant,
        &grid,
        &start,
        |j| force.get(j).copied().unwrap_or(0.0),
        |_| false,
    )
}

/// A second, accidental impact on one hit (textbook Ex 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DoubleHit {
    /// 0-based index of the hit that bounces.
    pub hit: usize,
    /// Delay of the second impact after the first one starts, s.
    pub delay_s: f64,
    /// Peak of the second impact relative to the first.
    pub ratio: f64,
}

/// `HIT:DELAY_S:RATIO`, the hit counted from 1 (what [`FromStr`](std::str::FromStr) reads).
impl std::fmt::Display for DoubleHit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}:{}", self.hit + 1, self.delay_s, self.ratio)
    }
}

/// `HIT:DELAY_S:RATIO`: hit number HIT (from 1) bounces DELAY_S seconds after it starts, at
/// RATIO times its peak.
///
/// ```
/// use modalkit::model::synth::DoubleHit;
/// let d: DoubleHit = "3:0.004:0.5".parse().unwrap();
/// assert_eq!(d, DoubleHit { hit: 2, delay_s: 0.004, ratio: 0.5 });
/// assert_eq!(d.to_string(), "3:0.004:0.5");
/// assert!("0:0.004:0.5".parse::<DoubleHit>().is_err());
/// ```
impl std::str::FromStr for DoubleHit {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let p: Vec<f64> = text
            .split(':')
            .filter_map(|v| v.trim().parse().ok())
            .collect();
        match p.as_slice() {
            [h, d, r] if *h >= 1.0 && h.fract() == 0.0 && text.split(':').count() == 3 => {
                Ok(DoubleHit {
                    hit: *h as usize - 1,
                    delay_s: *d,
                    ratio: *r,
                })
            }
            _ => Err(format!(
                "'{text}' is not HIT:DELAY_S:RATIO (e.g. 3:0.004:0.5: hit 3 bounces after 4 ms \
                 at half force)"
            )),
        }
    }
}

/// A roving-response hammer test: half-sine force pulses on one DOF, responses at others.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HammerTest {
    /// Sample rate, Hz.
    pub fs: f64,
    /// 0-based DOF that is hit.
    pub excitation_dof: usize,
    /// 0-based DOFs with a response sensor.
    pub response_dofs: Vec<usize>,
    /// What the response sensors measure.
    pub response_kind: ResponseKind,
    /// Number of hits in the one continuous record.
    pub hits: usize,
    /// Nominal peak force, N.
    pub peak_force_n: f64,
    /// Each hit's peak is nominal x (1 + variation x U(-1, 1)).
    pub amplitude_variation: f64,
    /// Half-sine pulse duration, s (a hard tip gives a short pulse and a wide band).
    pub pulse_duration_s: f64,
    /// Time from one hit to the next, s; `None`: long enough for the slowest mode to decay 60 dB.
    pub spacing_s: Option<f64>,
    /// Each gap is spacing x (1 + jitter x U(0, 1)).
    pub spacing_jitter: f64,
    /// Quiet time before the first hit, s.
    pub pre_trigger_s: f64,
    /// A second, accidental impact after some hits (none by default).
    pub double_hit: Option<DoubleHit>,
    /// Force channel acquisition (noise in N, range for overload clipping, bits).
    pub force: Acquisition,
    /// Response channels' acquisition (in the response unit).
    pub response: Acquisition,
    /// Internal oversampling factor.
    pub oversample: usize,
    /// Seed of the noise and the hit timing.
    pub seed: u64,
}

impl Default for HammerTest {
    fn default() -> Self {
        HammerTest {
            fs: 2048.0,
            excitation_dof: 0,
            response_dofs: vec![0],
            response_kind: ResponseKind::Acceleration,
            hits: 5,
            peak_force_n: 100.0,
            amplitude_variation: 0.2,
            pulse_duration_s: 0.002,
            spacing_s: None,
            spacing_jitter: 0.2,
            pre_trigger_s: 0.05,
            double_hit: None,
            force: Acquisition::default(),
            response: Acquisition::default(),
            oversample: DEFAULT_OVERSAMPLE,
            seed: 0,
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Pulse {
    start: f64,
    peak: f64,
}

/// Synthesizes a hammer test: channel `force` (N) then one channel per response DOF
/// (`acc2` [m/s^2], ...), in one continuous record with all hits. The true hits (start, peak,
/// double hit, clipping) and modes are returned in [`Truth`].
///
/// ```
/// use modalkit::model::{spring_mass_chain, synth::{hammer, HammerTest}};
/// let sys = spring_mass_chain(&[1.0, 1.0, 1.0], &[1e4, 1e4, 1e4], None).unwrap()
///     .with_modal_damping(&[0.02]).unwrap();
/// let test = HammerTest { hits: 2, response_dofs: vec![0, 2], ..HammerTest::default() };
/// let s = hammer(&sys, &test).unwrap();
/// assert_eq!(s.recording.channels.len(), 3);
/// assert_eq!(s.truth.hits.len(), 2);
/// ```
pub fn hammer(system: &Mdof, test: &HammerTest) -> Result<Synthesized, ModelError> {
    let fs = positive("sample rate", test.fs)?;
    system.check_dof(test.excitation_dof)?;
    check_dofs(system, &test.response_dofs)?;
    positive("peak force", test.peak_force_n)?;
    let tp = positive("pulse duration", test.pulse_duration_s)?;
    crate::model::non_negative("pre-trigger time", test.pre_trigger_s)?;
    crate::model::non_negative("spacing jitter", test.spacing_jitter)?;
    let variation = crate::model::non_negative("amplitude variation", test.amplitude_variation)?;
    if variation >= 1.0 {
        return Err(ModelError::BadSettings(format!(
            "amplitude variation must be below 1 (peaks would reach zero), got {variation}"
        )));
    }
    if test.hits == 0 || test.hits > MAX_HITS {
        return Err(ModelError::BadSettings(format!(
            "the number of hits must be 1..={MAX_HITS}, got {}",
            test.hits
        )));
    }
    if test.oversample == 0 || test.oversample > MAX_OVERSAMPLE {
        return Err(ModelError::BadSettings(format!(
            "oversample must be 1..={MAX_OVERSAMPLE}, got {}",
            test.oversample
        )));
    }
    test.force.check("force")?;
    test.response.check("response")?;
    let modes = system.modes()?;
    let spacing = match test.spacing_s {
        Some(s) => positive("hit spacing", s)?,
        None => auto_spacing(&modes)? + tp,
    };
    if spacing <= tp {
        return Err(ModelError::BadSettings(format!(
            "hit spacing {spacing} s must exceed the pulse duration {tp} s"
        )));
    }
    let mut rng = Rng::new(test.seed);
    let mut pulses = Vec::new();
    let mut hits = Vec::new();
    let mut t = test.pre_trigger_s;
    for i in 0..test.hits {
        let peak = test.peak_force_n * (1.0 + variation * (2.0 * rng.uniform() - 1.0));
        pulses.push(Pulse { start: t, peak });
        let mut double_hit_start_s = None;
        if let Some(d) = test.double_hit.filter(|d| d.hit == i) {
            let delay = positive("double-hit delay", d.delay_s)?;
            let ratio = positive("double-hit ratio", d.ratio)?;
            pulses.push(Pulse {
                start: t + delay,
                peak: peak * ratio,
            });
            double_hit_start_s = Some(t + delay);
        }
        hits.push(TrueHit {
            start_s: t,
            peak_force_n: peak,
            double_hit_start_s,
            force_clipped: false,
        });
        let gap = spacing * (1.0 + test.spacing_jitter * rng.uniform());
        if i + 1 < test.hits {
            t += gap;
        } else {
            t += spacing;
        }
    }
    if let Some(d) = test.double_hit
        && d.hit >= test.hits
    {
        return Err(ModelError::BadSettings(format!(
            "double hit on hit {} but there are only {} hits (numbered from 0)",
            d.hit, test.hits
        )));
    }
    pulses.sort_by(|a, b| a.start.total_cmp(&b.start));
    let n = check_rate(fs, t)?;
    let fine_fs = fs * test.oversample as f64;
    let force_at = |time: f64| -> f64 {
        pulses
            .iter()
            .take_while(|p| p.start <= time)
            .filter(|p| time < p.start + tp)
            .map(|p| p.peak * (PI * (time - p.start) / tp).sin())
            .sum()
    };
    let zeros = vec![0.0; system.dofs()];
    let plant = Plant {
        system,
        modes: &modes,
        input: test.excitation_dof,
        outputs: &test.response_dofs,
    };
    let grid = Grid {
        kind: test.response_kind,
        fs,
        n_out: n,
        oversample: test.oversample,
    };
    let start = Start {
        x0: &zeros,
        v0: &zeros,
    };
    let mut data = run(
        &plant,
        &grid,
        &start,
        |j| force_at(j as f64 / fine_fs),
        |i| {
            let (t0, t1) = (i as f64 / fs, (i + 1) as f64 / fs);
            pulses.iter().any(|p| p.start < t1 && p.start + tp > t0)
        },
    )?;
    let mut force: Vec<f64> = (0..n).map(|i| force_at(i as f64 / fs)).collect();
    if let Some(range) = test.force.range {
        for h in &mut hits {
            let i0 = (h.start_s * fs).floor() as usize;
            let end = h.double_hit_start_s.unwrap_or(h.start_s) + tp;
            let i1 = ((end * fs).ceil() as usize).min(n);
            h.force_clipped = force
                .get(i0..i1)
                .is_some_and(|s| s.iter().any(|v| v.abs() > range));
        }
    }
    let mut noise = Rng::new(test.seed ^ NOISE_STREAM);
    test.force.apply(&mut force, &mut noise);
    for ch in &mut data {
        test.response.apply(ch, &mut noise);
    }
    let mut channels = vec![Channel::new("force", "N", force)];
    channels.extend(response_channels(
        test.response_kind,
        &test.response_dofs,
        data,
    ));
    let truth = Truth {
        modes: true_modes(&modes),
        excitation_dof: Some(test.excitation_dof + 1),
        response_dofs: test.response_dofs.iter().map(|d| d + 1).collect(),
        response_kind: Some(test.response_kind),
        hits,
        method: method_text(&modes, test.oversample),
        ..Truth::default()
    };
    let rec = recording(
        fs,
        channels,
        format!(
            "hammer test on a {}-DOF model: {} hits of {} N nominal, half-sine {} s, at DOF {}",
            system.dofs(),
            test.hits,
            test.peak_force_n,
            tp,
            test.excitation_dof + 1
        ),
        vec![
            ("seed".into(), test.seed.to_string()),
            (
                "excitation_dof".into(),
                (test.excitation_dof + 1).to_string(),
            ),
        ],
    )?;
    Ok(Synthesized {
        recording: rec,
        truth,
    })
}

/// Time for the slowest-decaying elastic mode to fall by [`AUTO_SPACING_DECAY_RATIO`].
fn auto_spacing(modes: &Modes) -> Result<f64, ModelError> {
    let slowest = (0..modes.len())
        .filter(|&r| !modes.rigid_body[r])
        .filter_map(|r| modes.zeta[r].map(|z| z * modes.natural_frequency_rad_s[r]))
        .fold(f64::INFINITY, f64::min);
    if !(slowest.is_finite() && slowest > 0.0) {
        return Err(ModelError::BadSettings(
            "the model has an undamped mode, so responses never decay: give the hit spacing".into(),
        ));
    }
    Ok(AUTO_SPACING_DECAY_RATIO.ln() / slowest)
}

/// A random (shaker) test: band-limited Gaussian force on one DOF, responses at others.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RandomTest {
    /// Sample rate, Hz.
    pub fs: f64,
    /// Record length, s.
    pub duration_s: f64,
    /// 0-based DOF the shaker drives.
    pub excitation_dof: usize,
    /// 0-based response DOFs.
    pub response_dofs: Vec<usize>,
    /// Displacement, velocity or acceleration.
    pub response_kind: ResponseKind,
    /// Expected RMS of the force, N.
    pub force_rms_n: f64,
    /// Excitation band [f_lo, f_hi], Hz (f_hi <= fs/2).
    pub band_hz: [f64; 2],
    /// Force channel acquisition (noise in N, range, bits).
    pub force: Acquisition,
    /// Response channels' acquisition (in the response unit).
    pub response: Acquisition,
    /// Seed of the force and the noise.
    pub seed: u64,
}

impl Default for RandomTest {
    fn default() -> Self {
        RandomTest {
            fs: 2048.0,
            duration_s: 60.0,
            excitation_dof: 0,
            response_dofs: vec![0],
            response_kind: ResponseKind::Acceleration,
            force_rms_n: 10.0,
            band_hz: [0.0, 1024.0],
            force: Acquisition::default(),
            response: Acquisition::default(),
            seed: 0,
        }
    }
}

/// Synthesizes a random test: channel `force` (N) and one channel per response DOF. The
/// response is computed line by line in the frequency domain (exact periodic steady state), so
/// its PSD is |H|^2 times the force PSD.
///
/// ```
/// use modalkit::model::{Mdof, synth::{random, RandomTest}};
/// let sys = Mdof::parse("1", "1e4", Some("4")).unwrap();
/// let s = random(&sys, &RandomTest { duration_s: 2.0, band_hz: [5.0, 200.0], ..RandomTest::default() }).unwrap();
/// assert_eq!(s.recording.len(), 4096);
/// assert!(s.truth.force_psd_n2_per_hz.unwrap() > 0.0);
/// ```
pub fn random(system: &Mdof, test: &RandomTest) -> Result<Synthesized, ModelError> {
    let n = check_rate(test.fs, test.duration_s)?;
    system.check_dof(test.excitation_dof)?;
    check_dofs(system, &test.response_dofs)?;
    test.force.check("force")?;
    test.response.check("response")?;
    let modes = system.modes()?;
    let mut rng = Rng::new(test.seed);
    let (lines, k_lo, k_hi) = band_lines(
        n,
        test.fs,
        test.band_hz[0],
        test.band_hz[1],
        test.force_rms_n,
        &mut rng,
    )?;
    let df = test.fs / n as f64;
    let mut data = Vec::with_capacity(test.response_dofs.len());
    let form = test.response_kind.frf_form();
    for &o in &test.response_dofs {
        let mut x = vec![Complex64::new(0.0, 0.0); lines.len()];
        for k in k_lo..=k_hi {
            let w = 2.0 * PI * k as f64 * df;
            let h = receptance(system, &modes, o, test.excitation_dof, w)?;
            x[k] = form.from_receptance(h, w) * lines[k];
        }
        data.push(inverse_real(n, &x)?);
    }
    let mut force = inverse_real(n, &lines)?;
    let mut noise = Rng::new(test.seed ^ NOISE_STREAM);
    test.force.apply(&mut force, &mut noise);
    for ch in &mut data {
        test.response.apply(ch, &mut noise);
    }
    let count = (k_hi - k_lo + 1) as f64;
    let mut channels = vec![Channel::new("force", "N", force)];
    channels.extend(response_channels(
        test.response_kind,
        &test.response_dofs,
        data,
    ));
    let truth = Truth {
        modes: true_modes(&modes),
        excitation_dof: Some(test.excitation_dof + 1),
        response_dofs: test.response_dofs.iter().map(|d| d + 1).collect(),
        response_kind: Some(test.response_kind),
        force_psd_n2_per_hz: Some(test.force_rms_n.powi(2) / (count * df)),
        band_hz: Some([k_lo as f64 * df, k_hi as f64 * df]),
        method: "frequency domain: periodic random force, each line times H(j w) (exact \
                 periodic steady state)"
            .into(),
        ..Truth::default()
    };
    let rec = recording(
        test.fs,
        channels,
        format!(
            "random test on a {}-DOF model: {} N rms in {}..{} Hz at DOF {}",
            system.dofs(),
            test.force_rms_n,
            test.band_hz[0],
            test.band_hz[1],
            test.excitation_dof + 1
        ),
        vec![
            ("seed".into(), test.seed.to_string()),
            (
                "excitation_dof".into(),
                (test.excitation_dof + 1).to_string(),
            ),
        ],
    )?;
    Ok(Synthesized {
        recording: rec,
        truth,
    })
}

/// Receptance H_oi(j w): modal sum for undamped/proportional systems, LU solve otherwise.
fn receptance(
    system: &Mdof,
    modes: &Modes,
    output: usize,
    input: usize,
    w: f64,
) -> Result<Complex64, ModelError> {
    if !is_modal(modes) {
        return system.frf(w, output, input, crate::model::FrfForm::Receptance);
    }
    let p = &modes.mass_normalized;
    let mut h = Complex64::new(0.0, 0.0);
    for r in 0..modes.len() {
        let den = Complex64::new(modes.eigenvalues[r] - w * w, modes.modal_c(r) * w);
        if den.norm() == 0.0 {
            return Err(ModelError::Singular { omega_rad_s: w });
        }
        h += p[(output, r)] * p[(input, r)] / den;
    }
    Ok(h)
}
