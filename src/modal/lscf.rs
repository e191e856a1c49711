//! Poly-reference least-squares complex frequency-domain estimator (LSCF / PolyMAX) with the
//! reduced normal equations.
//!
//! Model (right matrix fraction, z-domain basis): for output o, the row of FRFs over the l
//! references is H_o(w) = B_o(z) A(z)^-1 with z = exp(-i w dt), dt = 1 / (2 f_top),
//! A(z) = sum_{i=0..n} z^i alpha_i (l x l), B_o(z) = sum z^i beta_oi (1 x l). The linearized
//! error E_o = B_o(z) - H_o A(z), summed in squares over the lines of the band and their
//! negative-frequency mirrors (so every coefficient is real), gives per output
//!
//!   R_o = Re sum w X0^H X0,  S_o = Re sum w X0^H X_o,  T_o = Re sum w X_o^H X_o
//!
//! with X0 = [1, z, .., z^n] and X_o = -X0 (x) H_o. Eliminating the numerators leaves
//! M alpha = 0 with M = sum_o (T_o - S_o^T R_o^-1 S_o); alpha_n = I fixes the scale. R, S and T
//! are Toeplitz in the z powers and the order-n matrices are leading blocks of the top order's,
//! so one Cholesky factor L_o of R_o and X_o = L_o^-1 S_o serve every order: M_n is T_n minus
//! the Gram of the first n+1 rows of the X_o, accumulated row by row as the order rises.
//! Poles are the roots of det A(z) (eigenvalues of the block companion matrix):
//! lambda = -ln(z) / dt; participation factors are the left null vectors of A(z_r).
//!
//! Cost (orders up to n on N_o outputs and N_f lines): on a grid of whole multiples of the line
//! spacing the Toeplitz sequences are DFTs (one FFT per sequence instead of N_f (n+1) terms);
//! the X_o and the Gram updates are matrix products; with one reference the poles of each order
//! are the roots of a scalar polynomial, found by the Aberth iteration from the previous
//! order's roots ([`super::roots`]) in O(n^2) instead of the companion matrix's O(n^3)
//! (which stays the fallback, and the method for several references).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, OnceLock};

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

use super::ModalError;
use super::pole::{OrderPoles, Pole};

/// Highest model order accepted (the normal matrices grow as (order x references)^2).
pub const MAX_ORDER: usize = 400;

/// The FRFs an LSCF fit runs on: one row per (output, reference) pair, row `o * references + b`.
#[derive(Debug, Clone, Copy)]
pub struct FrfRows<'a> {
    /// Frequency lines, Hz, increasing.
    pub frequency_hz: &'a [f64],
    /// FRF values, `outputs * references` rows of one value per line.
    pub rows: &'a [Vec<Complex64>],
    /// References (inputs) per output: rows are `o * references + b`.
    pub references: usize,
    /// Optional weight per output and line (coherence, or 1 / variance of the FRF);
    /// one row per output. `None`: unit weights.
    pub weights: Option<&'a [Vec<f64>]>,
}

/// LSCF settings.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct LscfConfig {
    /// Lines used, Hz (inclusive); `None`: every line.
    pub band_hz: Option<(f64, f64)>,
    /// Model orders analysed (each gives up to order x references poles).
    pub orders: Vec<usize>,
}

/// Poles at every analysed order.
#[derive(Debug, Clone, PartialEq, Serialize, schemars::JsonSchema)]
pub struct LscfResult {
    /// The poles of each order.
    pub orders: Vec<OrderPoles>,
    /// Sampling time of the z-domain basis, 1 / (2 f_top), s.
    pub sampling_time_s: f64,
    /// Lines in the band.
    pub lines: usize,
    /// Band actually used (first and last line), Hz.
    pub band_hz: (f64, f64),
    /// Relative ridge added to the basis Gram matrix R where it was numerically singular
    /// (0: none).
    pub basis_regularization: f64,
}

/// Runs LSCF on `frf` at every order of `config.orders`.
///
/// ```
/// use modalkit::modal::lscf::{lscf, FrfRows, LscfConfig};
/// use num_complex::Complex64;
/// let f: Vec<f64> = (0..=400).map(|k| k as f64 * 0.25).collect();
/// let pole = |fn_hz: f64, z: f64| {
///     let wn = 2.0 * std::f64::consts::PI * fn_hz;
///     Complex64::new(-z * wn, wn * (1.0 - z * z).sqrt())
/// };
/// let p = pole(30.0, 0.02);
/// let h: Vec<Complex64> = f
///     .iter()
///     .map(|&f| {
///         let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
///         Complex64::new(0.0, -1.0) / (s - p) + Complex64::new(0.0, 1.0) / (s - p.conj())
///     })
///     .collect();
/// let rows = [h];
/// let frf = FrfRows { frequency_hz: &f, rows: &rows, references: 1, weights: None };
/// let res = lscf(&frf, &LscfConfig { band_hz: None, orders: vec![16] }).unwrap();
/// let best = res.orders[0].poles.iter().find(|q| (q.frequency_hz - 30.0).abs() < 0.01).unwrap();
/// assert!((best.zeta - 0.02).abs() < 1e-6);
/// ```
pub fn lscf(frf: &FrfRows<'_>, config: &LscfConfig) -> Result<LscfResult, ModalError> {
    lscf_with_threads(frf, config, crate::frf::parallel::thread_count(None, 2))
}

/// Below this many multiply-adds in the line sums (lines x outputs x lags) one thread does
/// everything: a second thread costs tens of microseconds to start.
const THREADED_WORK: usize = 200_000;

/// [`lscf`] on at most `threads` threads (1: all on the calling thread; more than 2 are not
/// used). The line sums and the per-output products are split by whole jobs, and the orders
/// run as a pipeline: one thread solves an order's normal equations while the other finds the
/// previous order's roots (see `Plan` in the source). Every number comes from the same
/// operations in the same order however the work is split, so the poles are bit-identical for
/// any `threads`.
///
/// ```
/// use modalkit::modal::lscf::{lscf_with_threads, FrfRows, LscfConfig};
/// use num_complex::Complex64;
/// let f: Vec<f64> = (0..=2000).map(|k| k as f64 * 0.25).collect();
/// // Two modes (120 and 310 Hz) at four points, with a small ripple as measured FRFs have.
/// let rows: Vec<Vec<Complex64>> = (1..=4)
///     .map(|o| {
///         f.iter()
///             .enumerate()
///             .map(|(k, &f)| {
///                 let w = 2.0 * std::f64::consts::PI * f;
///                 let mode = |fr: f64, a: f64| {
///                     let wr = 2.0 * std::f64::consts::PI * fr;
///                     Complex64::new(a, 0.0) / Complex64::new(wr * wr - w * w, 0.04 * wr * w)
///                 };
///                 (mode(120.0, 1.0) + mode(310.0, o as f64))
///                     * (1.0 + 1e-3 * ((k * 7 + o) as f64).sin())
///             })
///             .collect()
///     })
///     .collect();
/// let frf = FrfRows { frequency_hz: &f, rows: &rows, references: 1, weights: None };
/// let config = LscfConfig { band_hz: None, orders: (2..=30).step_by(2).collect() };
/// let one = lscf_with_threads(&frf, &config, 1).unwrap();
/// let two = lscf_with_threads(&frf, &config, 2).unwrap();
/// assert_eq!(one, two);
/// ```
pub fn lscf_with_threads(
    frf: &FrfRows<'_>,
    config: &LscfConfig,
    threads: usize,
) -> Result<LscfResult, ModalError> {
    let l = frf.references;
    if l == 0 || frf.rows.is_empty() || !frf.rows.len().is_multiple_of(l) {
        return Err(ModalError::BadSetting {
            name: "references",
            reason: format!(
                "{} FRF rows cannot be split over {l} references",
                frf.rows.len()
            ),
        });
    }
    let n_out = frf.rows.len() / l;
    let nf = frf.frequency_hz.len();
    for (i, r) in frf.rows.iter().enumerate() {
        if r.len() != nf {
            return Err(ModalError::BadOutput {
                output: format!("row {i}"),
                reason: format!("{} values for {nf} lines", r.len()),
            });
        }
    }
    if let Some(w) = frf.weights
        && (w.len() != n_out || w.iter().any(|r| r.len() != nf))
    {
        return Err(ModalError::BadSetting {
            name: "weights",
            reason: format!("need {n_out} rows of {nf} weights"),
        });
    }
    let (lo, hi) = config.band_hz.unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
    let lines: Vec<usize> = (0..nf)
        .filter(|&k| frf.frequency_hz[k] >= lo && frf.frequency_hz[k] <= hi)
        .collect();
    let mut orders = config.orders.clone();
    orders.sort_unstable();
    orders.dedup();
    let n = *orders.last().ok_or(ModalError::BadSetting {
        name: "orders",
        reason: "no model order given".into(),
    })?;
    if orders[0] == 0 || n > MAX_ORDER {
        return Err(ModalError::BadSetting {
            name: "orders",
            reason: format!("orders must lie in 1..={MAX_ORDER}"),
        });
    }
    if lines.len() < 2 || lines.len() * n_out < n + 1 {
        return Err(ModalError::BadGrid(format!(
            "{} lines in the band for order {n}: too few",
            lines.len()
        )));
    }
    let f_top = frf.frequency_hz[*lines.last().expect("lines")];
    let f_first = frf.frequency_hz[lines[0]];
    if f_top.is_nan() || f_top <= 0.0 {
        return Err(ModalError::BadGrid(
            "the band's top line must be above 0 Hz".into(),
        ));
    }
    let dt = 1.0 / (2.0 * f_top);
    // Scale the data to unit rms: the poles do not change and the normal matrices stay well
    // scaled.
    let rms = (frf
        .rows
        .iter()
        .flat_map(|r| lines.iter().map(move |&k| r[k].norm_sqr()))
        .sum::<f64>()
        / (lines.len() * frf.rows.len()) as f64)
        .sqrt();
    let scale = if rms > 0.0 { 1.0 / rms } else { 1.0 };

    let n1 = n + 1;
    let two = threads >= 2 && lines.len() * frf.rows.len() * n1 >= THREADED_WORK;
    let plan = Plan::new(frf, &lines, n, scale, f_top, &orders, dt);
    if two {
        std::thread::scope(|scope| {
            // Without a second thread (the system refuses one) this thread does it all.
            let helper = std::thread::Builder::new()
                .name("lscf".into())
                .spawn_scoped(scope, || plan.work());
            plan.work();
            if let Ok(helper) = helper
                && let Err(panic) = helper.join()
            {
                std::panic::resume_unwind(panic);
            }
        });
    } else {
        plan.work();
    }
    let (out, regularization) = plan.finish()?;
    Ok(LscfResult {
        orders: out,
        sampling_time_s: dt,
        lines: lines.len(),
        band_hz: (f_first, f_top),
        basis_regularization: regularization,
    })
}

/// The work of one LSCF run, as jobs and chains of steps that either of (up to) two threads
/// takes as it comes free:
/// 1. the line sums: one DFT per Toeplitz sequence (or one job for the direct sums);
/// 2. per output, X_o = L^-1 S_o;
/// 3. per order, in order, two chains: `solve` (the Gram growth and the normal equations,
///    giving the denominator coefficients) and `find` (their roots, each order started from
///    the previous order's), so one thread can solve order n + 1 while the other finds the
///    roots of order n.
///
/// Every number is computed by the same code, with the same operands in the same order,
/// whichever thread takes the step: the result does not depend on the number of threads or on
/// their timing. A thread that starts late (a loaded machine) finds less or nothing left to
/// do; nothing waits for a thread that has not started.
struct Plan<'a> {
    frf: &'a FrfRows<'a>,
    lines: &'a [usize],
    orders: &'a [usize],
    n: usize,
    scale: f64,
    f_top: f64,
    dt: f64,
    grid: Option<Grid>,
    sum_jobs: Stage<SumsPart>,
    sums: OnceLock<LineSums>,
    shared_factor: OnceLock<Result<Factor, ModalError>>,
    /// X_o and the ridge of its factor; `Err(None)`: the shared factor failed.
    x_jobs: Stage<Result<Factor, Option<ModalError>>>,
    t_mat: OnceLock<DMatrix<f64>>,
    solve: Mutex<Solver>,
    alphas: Vec<OnceLock<Result<DMatrix<f64>, ModalError>>>,
    find: Mutex<Finder>,
    /// Orders whose coefficients can exist: all, or up to the first singular one.
    stop_at: AtomicUsize,
    /// Orders whose poles are found.
    found: AtomicUsize,
    /// A thread panicked: the other stops waiting.
    failed: AtomicBool,
}

/// A matrix and the ridge its basis factor needed: L^-1 with it, or X_o = L^-1 S_o.
type Factor = (DMatrix<f64>, f64);

/// The DFT form of the line sums: lines at whole multiples `idx` of the spacing, the top one
/// at `k_top`; their multiplicity in the two-sided sum.
struct Grid {
    k_top: usize,
    idx: Vec<usize>,
    mult: Vec<f64>,
    fft: std::sync::Arc<dyn rustfft::Fft<f64>>,
}

enum SumsPart {
    /// One Toeplitz sequence (in the layout of [`LineSums`]).
    Seq(Vec<f64>),
    /// All of them, summed line by line.
    All(LineSums),
}

/// Jobs `0..slots.len()` taken in turn by whichever thread asks; results by job.
struct Stage<R> {
    next: AtomicUsize,
    done: AtomicUsize,
    slots: Vec<OnceLock<R>>,
}

impl<R> Stage<R> {
    fn new(jobs: usize) -> Self {
        Stage {
            next: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            slots: (0..jobs).map(|_| OnceLock::new()).collect(),
        }
    }

    /// Runs jobs until none is left, then waits until every job (the other thread's too) is
    /// done.
    fn run(&self, failed: &AtomicBool, mut job: impl FnMut(usize) -> R) {
        loop {
            let j = self.next.fetch_add(1, Ordering::Relaxed);
            if j >= self.slots.len() {
                break;
            }
            let _ = self.slots[j].set(job(j));
            self.done.fetch_add(1, Ordering::Release);
        }
        let mut spins = 0;
        while self.done.load(Ordering::Acquire) < self.slots.len() {
            pause(&mut spins, failed);
        }
    }

    fn get(&self, j: usize) -> &R {
        self.slots[j].get().expect("the stage is complete")
    }
}

/// The Gram matrix of the X_o rows taken so far, and the buffer of the order's normal matrix.
struct Solver {
    gram: DMatrix<f64>,
    rows_done: usize,
    m_buf: DMatrix<f64>,
    next: usize,
}

/// The previous order's roots and the poles found so far.
struct Finder {
    roots: Vec<Complex64>,
    next: usize,
    out: Vec<OrderPoles>,
}

/// Waits a little: spins first, then gives the core away.
fn pause(spins: &mut u32, failed: &AtomicBool) {
    assert!(
        !failed.load(Ordering::Relaxed),
        "the other LSCF thread panicked"
    );
    if *spins < 200 {
        *spins += 1;
        std::hint::spin_loop();
    } else {
        std::thread::yield_now();
    }
}

/// The lock if it is free (`None` while the other thread holds it).
fn try_take<T>(m: &Mutex<T>) -> Option<std::sync::MutexGuard<'_, T>> {
    match m.try_lock() {
        Ok(g) => Some(g),
        Err(std::sync::TryLockError::WouldBlock) => None,
        Err(std::sync::TryLockError::Poisoned(_)) => panic!("the other LSCF thread panicked"),
    }
}

/// Sets the flag when its thread unwinds.
struct PanicFlag<'a>(&'a AtomicBool);

impl Drop for PanicFlag<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.store(true, Ordering::Relaxed);
        }
    }
}

impl<'a> Plan<'a> {
    fn new(
        frf: &'a FrfRows<'a>,
        lines: &'a [usize],
        n: usize,
        scale: f64,
        f_top: f64,
        orders: &'a [usize],
        dt: f64,
    ) -> Self {
        let l = frf.references;
        let n_out = frf.rows.len() / l;
        let nl = (n + 1) * l;
        let grid = grid_positions(frf.frequency_hz, lines, n).map(|(k_top, idx)| {
            // Line multiplicity in the two-sided sum: 0 Hz and the top line are their own
            // mirrors.
            let mult = idx
                .iter()
                .map(|&i| if i == 0 || i == k_top { 1.0 } else { 2.0 })
                .collect();
            let fft = rustfft::FftPlanner::<f64>::new().plan_fft_forward(2 * k_top);
            Grid {
                k_top,
                idx,
                mult,
                fft,
            }
        });
        let n_r = if frf.weights.is_none() { 1 } else { n_out };
        let sum_jobs = if grid.is_some() {
            n_r + n_out * l + l * l
        } else {
            1
        };
        Plan {
            frf,
            lines,
            orders,
            n,
            scale,
            f_top,
            dt,
            grid,
            sum_jobs: Stage::new(sum_jobs),
            sums: OnceLock::new(),
            shared_factor: OnceLock::new(),
            x_jobs: Stage::new(n_out),
            t_mat: OnceLock::new(),
            solve: Mutex::new(Solver {
                gram: DMatrix::zeros(nl, nl),
                rows_done: 0,
                m_buf: DMatrix::zeros(nl, nl),
                next: 0,
            }),
            alphas: orders.iter().map(|_| OnceLock::new()).collect(),
            find: Mutex::new(Finder {
                roots: Vec::new(),
                next: 0,
                out: Vec::with_capacity(orders.len()),
            }),
            stop_at: AtomicUsize::new(orders.len()),
            found: AtomicUsize::new(0),
            failed: AtomicBool::new(false),
        }
    }

    /// Takes jobs and steps until everything is done (see [`Plan`]).
    fn work(&self) {
        let _flag = PanicFlag(&self.failed);
        let mut fft_bufs = None;
        self.sum_jobs
            .run(&self.failed, |j| self.sum_job(j, &mut fft_bufs));
        drop(fft_bufs);
        let sums = self.sums.get_or_init(|| self.assemble());
        self.x_jobs.run(&self.failed, |o| self.x_job(o, sums));
        let x_mats: Option<Vec<&DMatrix<f64>>> = (0..self.x_jobs.slots.len())
            .map(|o| self.x_jobs.get(o).as_ref().ok().map(|x| &x.0))
            .collect();
        let Some(x_mats) = x_mats else {
            return;
        };
        let t_mat = self.t_mat.get_or_init(|| self.t_matrix(sums));
        let l = self.frf.references;
        let mut spins = 0;
        loop {
            let stop = self.stop_at.load(Ordering::Acquire);
            if self.found.load(Ordering::Acquire) >= stop {
                return;
            }
            let mut progressed = false;
            if let Some(mut f) = try_take(&self.find) {
                let i = f.next;
                if i < stop
                    && let Some(Ok(alpha)) = self.alphas[i].get()
                {
                    let poles = alpha_poles(alpha, self.orders[i], l, self.dt, &mut f.roots);
                    f.out.push(OrderPoles {
                        order: self.orders[i],
                        poles,
                    });
                    f.next = i + 1;
                    self.found.store(i + 1, Ordering::Release);
                    progressed = true;
                }
            }
            if !progressed && let Some(mut s) = try_take(&self.solve) {
                let i = s.next;
                // Read again under the lock: only this chain lowers it.
                if i < self.stop_at.load(Ordering::Acquire) {
                    let alpha = s.step(self.orders[i], l, &x_mats, t_mat);
                    if alpha.is_err() {
                        self.stop_at.store(i, Ordering::Release);
                    }
                    let _ = self.alphas[i].set(alpha);
                    s.next = i + 1;
                    progressed = true;
                }
            }
            if progressed {
                spins = 0;
            } else {
                pause(&mut spins, &self.failed);
            }
        }
    }

    /// The poles of every order and the largest ridge, or the first error in the order of the
    /// sequential algorithm (the shared factor, the outputs' factors, the orders).
    fn finish(self) -> Result<(Vec<OrderPoles>, f64), ModalError> {
        if let Some(Err(e)) = self.shared_factor.into_inner() {
            return Err(e);
        }
        let mut regularization: f64 = 0.0;
        for slot in self.x_jobs.slots {
            match slot.into_inner().expect("the stage is complete") {
                Ok((_, ridge)) => regularization = regularization.max(ridge),
                Err(Some(e)) => return Err(e),
                Err(None) => unreachable!("a shared factor's failure is returned above"),
            }
        }
        for alpha in self.alphas {
            if let Some(Err(e)) = alpha.into_inner() {
                return Err(e);
            }
        }
        let out = self
            .find
            .into_inner()
            .expect("both threads have finished")
            .out;
        Ok((out, regularization))
    }

    /// Job `j` of the line sums: R (per output, or one shared), then S per (output,
    /// reference), then T per reference pair; each one DFT of the values placed at the lines'
    /// positions, giving the sums with z^m (at m) and with conj(z)^m (at len - m).
    fn sum_job(&self, j: usize, bufs: &mut Option<(Vec<Complex64>, Vec<Complex64>)>) -> SumsPart {
        let (frf, lines, n, scale) = (self.frf, self.lines, self.n, self.scale);
        let Some(g) = &self.grid else {
            return SumsPart::All(direct_sums(frf, lines, n, scale, self.f_top));
        };
        let l = frf.references;
        let n_out = frf.rows.len() / l;
        let n_r = if frf.weights.is_none() { 1 } else { n_out };
        let weight = |o: usize, k: usize| frf.weights.map_or(1.0, |w| w[o][k]);
        let len = 2 * g.k_top;
        let (buf, scratch) = bufs.get_or_insert_with(|| {
            let zero = Complex64::new(0.0, 0.0);
            (vec![zero; len], vec![zero; g.fft.get_inplace_scratch_len()])
        });
        let mut dft = |fill: &dyn Fn(usize) -> Complex64| {
            buf.iter_mut().for_each(|v| *v = Complex64::new(0.0, 0.0));
            for (j, &i) in g.idx.iter().enumerate() {
                buf[i] = fill(j);
            }
            g.fft.process_with_scratch(buf, scratch);
        };
        let mult = &g.mult;
        if j < n_r {
            let o = j;
            dft(&|j| Complex64::new(mult[j] * weight(o, lines[j]), 0.0));
            return SumsPart::Seq((0..=n).map(|m| buf[m % len].re).collect());
        }
        let width = 2 * n + 1;
        let mut seq = vec![0.0; width];
        let sign = if j < n_r + n_out * l {
            let (o, b) = ((j - n_r) / l, (j - n_r) % l);
            let row = &frf.rows[o * l + b];
            dft(&|j| row[lines[j]] * (scale * mult[j] * weight(o, lines[j])));
            -1.0
        } else {
            let (a, b) = ((j - n_r - n_out * l) / l, (j - n_r - n_out * l) % l);
            dft(&|j| {
                let k = lines[j];
                (0..n_out)
                    .map(|o| {
                        frf.rows[o * l + a][k].conj()
                            * frf.rows[o * l + b][k]
                            * (scale * scale * mult[j] * weight(o, k))
                    })
                    .sum()
            });
            1.0
        };
        for m in 0..=n {
            seq[n + m] = sign * buf[m % len].re;
            seq[n - m] = sign * buf[(len - m % len) % len].re;
        }
        SumsPart::Seq(seq)
    }

    /// The line sums from the finished jobs.
    fn assemble(&self) -> LineSums {
        let seq = |j: usize| match self.sum_jobs.get(j) {
            SumsPart::Seq(s) => s,
            SumsPart::All(_) => unreachable!("one sequence per job on a grid"),
        };
        if self.grid.is_none() {
            let SumsPart::All(all) = self.sum_jobs.get(0) else {
                unreachable!("one job without a grid")
            };
            return all.clone();
        }
        let l = self.frf.references;
        let n_out = self.frf.rows.len() / l;
        let n_r = if self.frf.weights.is_none() { 1 } else { n_out };
        LineSums {
            r: (0..n_r).map(|j| seq(j).clone()).collect(),
            s: (0..n_out)
                .map(|o| {
                    (0..l)
                        .flat_map(|b| seq(n_r + o * l + b).iter().copied())
                        .collect()
                })
                .collect(),
            t: (0..l * l)
                .flat_map(|p| seq(n_r + n_out * l + p).iter().copied())
                .collect(),
        }
    }

    /// X_o = L^-1 S_o through the explicit inverse of the Cholesky factor L of R (one for all
    /// outputs without weights), so that the products run as matrix multiplications.
    fn x_job(&self, o: usize, sums: &LineSums) -> Result<Factor, Option<ModalError>> {
        let (n, l) = (self.n, self.frf.references);
        let (n1, width) = (n + 1, 2 * n + 1);
        let own;
        let (inv, ridge) = if sums.r.len() == 1 {
            match self
                .shared_factor
                .get_or_init(|| basis_factor_inverse(&sums.r[0], n, self.lines.len()))
            {
                Ok(f) => f,
                Err(_) => return Err(None),
            }
        } else {
            own = basis_factor_inverse(&sums.r[o], n, self.lines.len()).map_err(Some)?;
            &own
        };
        let s = &sums.s[o];
        let mut s_mat = DMatrix::<f64>::zeros(n1, n1 * l);
        for q in 0..n1 {
            for b in 0..l {
                let seq = &s[b * width + q..b * width + q + n1];
                // Column q l + b holds s at lags q - p for p = 0..n: the sequence reversed.
                for (p, v) in s_mat.column_mut(q * l + b).iter_mut().enumerate() {
                    *v = seq[n - p];
                }
            }
        }
        Ok((inv * s_mat, *ridge))
    }

    /// T summed over outputs, as the block Toeplitz matrix of the top order.
    fn t_matrix(&self, sums: &LineSums) -> DMatrix<f64> {
        let (n, l) = (self.n, self.frf.references);
        let (n1, width) = (n + 1, 2 * n + 1);
        let t = &sums.t;
        let mut t_mat = DMatrix::<f64>::zeros(n1 * l, n1 * l);
        for q in 0..n1 {
            for b in 0..l {
                let mut col = t_mat.column_mut(q * l + b);
                for p in 0..n1 {
                    for a in 0..l {
                        col[p * l + a] = t[(a * l + b) * width + (n + q) - p];
                    }
                }
            }
        }
        t_mat
    }
}

impl Solver {
    /// The denominator coefficients of `order`: the Gram of the first rows of the X_o, grown
    /// by a product of the new rows, subtracted from T, and the normal equations solved.
    fn step(
        &mut self,
        order: usize,
        l: usize,
        x_mats: &[&DMatrix<f64>],
        t_mat: &DMatrix<f64>,
    ) -> Result<DMatrix<f64>, ModalError> {
        let n_out = x_mats.len();
        let nl = t_mat.nrows();
        let new_rows = order + 1 - self.rows_done;
        if new_rows > 0 {
            // Y^T with the new rows of every X_o as its columns.
            let mut y_t = DMatrix::<f64>::zeros(nl, new_rows * n_out);
            for (o, x) in x_mats.iter().enumerate() {
                for r in 0..new_rows {
                    y_t.column_mut(r * n_out + o)
                        .tr_copy_from(&x.row(self.rows_done + r));
                }
            }
            self.gram.gemm(1.0, &y_t, &y_t.transpose(), 1.0);
            self.rows_done = order + 1;
        }
        let size = (order + 1) * l;
        let mut m = self.m_buf.view_mut((0, 0), (size, size));
        m.copy_from(&t_mat.view((0, 0), (size, size)));
        m -= self.gram.view((0, 0), (size, size));
        order_alpha(&self.m_buf, order, l)
    }
}

/// The Toeplitz sequences of the normal matrices: `r[o]` (lags 0..=n; a single entry when
/// every output shares it), `s[o]` (reference b's lags -n..=n at `b * (2n+1) + n + m`) and `t`
/// (summed over outputs; pair (a, b) at `(a * l + b) * (2n+1)`).
#[derive(Clone)]
struct LineSums {
    r: Vec<Vec<f64>>,
    s: Vec<Vec<f64>>,
    t: Vec<f64>,
}

/// The sums over the lines of the band and their mirrors, the z powers accumulated line by
/// line (off a grid of whole multiples of the spacing, where no DFT gives them).
fn direct_sums(frf: &FrfRows<'_>, lines: &[usize], n: usize, scale: f64, f_top: f64) -> LineSums {
    let l = frf.references;
    let n_out = frf.rows.len() / l;
    let width = 2 * n + 1;
    let shared_r = frf.weights.is_none();
    let weight = |o: usize, k: usize| frf.weights.map_or(1.0, |w| w[o][k]);
    let dt = 1.0 / (2.0 * f_top);
    let n1 = n + 1;
    let mut t = vec![0.0; l * l * width];
    let mut r = Vec::new();
    let mut s = Vec::with_capacity(n_out);
    let mut zpow = vec![Complex64::new(0.0, 0.0); n1];
    let multiplicity = |k: usize| {
        let f = frf.frequency_hz[k];
        if f == 0.0 || f == f_top { 1.0 } else { 2.0 }
    };
    for o in 0..n_out {
        let mut r_seq = vec![0.0; n1];
        let mut s_seq = vec![0.0; l * width];
        for &k in lines {
            let theta = 2.0 * std::f64::consts::PI * frf.frequency_hz[k] * dt;
            let z = Complex64::new(theta.cos(), -theta.sin());
            zpow[0] = Complex64::new(1.0, 0.0);
            for m in 1..n1 {
                zpow[m] = zpow[m - 1] * z;
            }
            let w = multiplicity(k) * weight(o, k);
            if r.is_empty() || !shared_r {
                for m in 0..n1 {
                    r_seq[m] += w * zpow[m].re;
                }
            }
            for b in 0..l {
                let h = frf.rows[o * l + b][k] * scale * w;
                let sb = &mut s_seq[b * width..(b + 1) * width];
                for m in 0..n1 {
                    // Re(h z^m) and Re(h z^-m) = Re(h conj(z^m)).
                    let (a, c) = (h.re * zpow[m].re, h.im * zpow[m].im);
                    sb[n + m] -= a - c;
                    if m > 0 {
                        sb[n - m] -= a + c;
                    }
                }
                for a_ref in 0..l {
                    let g = frf.rows[o * l + a_ref][k].conj() * scale * h;
                    let tb = &mut t[(a_ref * l + b) * width..(a_ref * l + b + 1) * width];
                    for m in 0..n1 {
                        let (x, y) = (g.re * zpow[m].re, g.im * zpow[m].im);
                        tb[n + m] += x - y;
                        if m > 0 {
                            tb[n - m] += x + y;
                        }
                    }
                }
            }
        }
        if r.is_empty() || !shared_r {
            r.push(r_seq);
        }
        s.push(s_seq);
    }
    LineSums { r, s, t }
}

/// Longest DFT the line sums use (complex values): 32 MiB of buffer.
const MAX_DFT_LEN: usize = 1 << 21;

/// When every line of the band sits at a whole multiple of the first spacing, the top line's
/// multiple K and each line's multiple; `None` on an irregular grid, or when the DFT of length
/// 2K would cost more than summing the `n + 1` powers directly (a narrow band far from 0 Hz).
fn grid_positions(freq: &[f64], lines: &[usize], n: usize) -> Option<(usize, Vec<usize>)> {
    let f_top = freq[*lines.last()?];
    let df = freq[lines[1]] - freq[lines[0]];
    // NaN fails every comparison, so the checks are written to pass only on good values.
    let k_top = (f_top / df).round();
    let usable = df > 0.0 && k_top >= 1.0 && 2.0 * k_top <= MAX_DFT_LEN as f64;
    if !usable {
        return None;
    }
    let len = 2.0 * k_top;
    if len * len.log2() > 4.0 * (lines.len() * (n + 1)) as f64 {
        return None;
    }
    let k_top = k_top as usize;
    let mut idx = Vec::with_capacity(lines.len());
    for &k in lines {
        // The phase error of z^m from the rounding is pi m (x - i) / K: below 1.3e-10 rad for
        // m <= 400 (a float grid k * df is off by about 1e-16 K).
        let x = freq[k] / f_top * k_top as f64;
        let i = x.round();
        if (x - i).abs() > 1e-13 * k_top as f64 || i < 0.0 {
            return None;
        }
        let i = i as usize;
        if idx.last().is_some_and(|&prev| i <= prev) {
            return None;
        }
        idx.push(i);
    }
    Some((k_top, idx))
}

/// Inverse of the Cholesky factor of the Toeplitz basis Gram matrix with first row `r`, and
/// the relative ridge that made it factorable (0: none).
fn basis_factor_inverse(
    r: &[f64],
    n: usize,
    lines: usize,
) -> Result<(DMatrix<f64>, f64), ModalError> {
    let n1 = n + 1;
    let r_mat = DMatrix::from_fn(n1, n1, |p, q| r[p.abs_diff(q)]);
    // On a narrow band (far from 0 Hz) the z powers are nearly dependent at high orders and
    // R is numerically singular: a ridge of relative size 1e-14, 1e-13, .. makes it
    // factorable without moving the well-determined poles.
    let mut chol = r_mat.clone().cholesky();
    let mut ridge = 1e-14;
    let mut used: f64 = 0.0;
    while chol.is_none() && ridge < 1e-6 {
        let mut reg = r_mat.clone();
        for d in 0..n1 {
            reg[(d, d)] += ridge * r[0];
        }
        chol = reg.cholesky();
        used = used.max(ridge);
        ridge *= 10.0;
    }
    let chol = chol.ok_or_else(|| {
        ModalError::BadGrid(format!(
            "the {lines}-line band cannot support order {n} (singular basis)"
        ))
    })?;
    let inv = chol
        .l()
        .solve_lower_triangular(&DMatrix::identity(n1, n1))
        .expect("Cholesky factor is invertible");
    Ok((inv, used))
}

/// The denominator coefficients of one order (alpha_0..alpha_{n-1} stacked, alpha_n = I) from
/// the leading ((order+1) l square) block of the reduced normal matrix `m`.
fn order_alpha(m: &DMatrix<f64>, order: usize, l: usize) -> Result<DMatrix<f64>, ModalError> {
    let k = order * l;
    let a = m.view((0, 0), (k, k)).into_owned();
    let rhs = -m.view((0, k), (k, l)).into_owned();
    solve_normal(a, &rhs)
        .ok_or_else(|| ModalError::BadGrid(format!("singular normal equations at order {order}")))
}

/// Poles of one order from its denominator coefficients. With one reference the poles are the
/// roots of a scalar polynomial, found from `roots` (the previous order's roots, replaced by
/// this order's).
fn alpha_poles(
    alpha: &DMatrix<f64>,
    order: usize,
    l: usize,
    dt: f64,
    roots: &mut Vec<Complex64>,
) -> Vec<Pole> {
    let k = order * l;
    let found = if l == 1 {
        super::roots::monic_roots(alpha.as_slice(), roots)
    } else {
        None
    };
    let eig: Vec<Complex64> = match found {
        Some(z) => {
            *roots = z;
            // The iteration leaves a real root with an imaginary part at rounding level.
            roots
                .iter()
                .map(|z| {
                    if z.im.abs() <= 1e-10 * z.norm() {
                        Complex64::new(z.re, 0.0)
                    } else {
                        *z
                    }
                })
                .collect()
        }
        None => {
            let z = companion_eigenvalues(alpha, order, l);
            if l == 1 {
                roots.clone_from(&z);
            }
            z
        }
    };
    let mut poles = Vec::with_capacity(k / 2 + 1);
    for z in eig {
        if z.norm() == 0.0 || !z.re.is_finite() || !z.im.is_finite() {
            continue;
        }
        let lambda = -z.ln() / dt;
        if lambda.im <= 0.0 {
            continue;
        }
        let vector = (l > 1).then(|| participation(alpha, order, l, z));
        poles.push(Pole::from_lambda(lambda, vector));
    }
    poles.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    poles
}

/// Solves the order's normal equations `a x = rhs` (`a` symmetric positive semi-definite):
/// Cholesky, or LU where `a` is singular to rounding (past the number of modes the data hold).
fn solve_normal(a: DMatrix<f64>, rhs: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    match a.clone().cholesky() {
        Some(c) => Some(c.solve(rhs)),
        None => a.lu().solve(rhs),
    }
}

/// Eigenvalues of the block companion matrix of A(z) = sum z^i alpha_i + z^n I.
fn companion_eigenvalues(alpha: &DMatrix<f64>, order: usize, l: usize) -> Vec<Complex64> {
    let k = order * l;
    // z v = C v with v = [u; z u; ..; z^(n-1) u].
    let mut c = DMatrix::<f64>::zeros(k, k);
    for i in 0..k.saturating_sub(l) {
        c[(i, i + l)] = 1.0;
    }
    for i in 0..order {
        for r in 0..l {
            for s in 0..l {
                // Last block row: -alpha_i^T acting on the stacked u (alpha_i multiplies u).
                c[(k - l + r, i * l + s)] = -alpha[(i * l + r, s)];
            }
        }
    }
    c.complex_eigenvalues().iter().copied().collect()
}

/// Left null vector of A(z) = sum z^i alpha_i (alpha_n = I): the participation factors.
fn participation(alpha: &DMatrix<f64>, order: usize, l: usize, z: Complex64) -> Vec<Complex64> {
    let mut a = DMatrix::<Complex64>::zeros(l, l);
    let mut zi = Complex64::new(1.0, 0.0);
    for i in 0..=order {
        for r in 0..l {
            for s in 0..l {
                let v = if i == order {
                    if r == s { 1.0 } else { 0.0 }
                } else {
                    alpha[(i * l + r, s)]
                };
                a[(r, s)] += zi * v;
            }
        }
        zi *= z;
    }
    // w^T A = 0  <=>  A^T w = 0: the right singular vector of A^T for its smallest value.
    let svd = a.transpose().svd(false, true);
    let v_t = svd.v_t.expect("asked for V");
    let (imin, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))
        .expect("l >= 1");
    let row = v_t.row(imin);
    let w: DVector<Complex64> = row.adjoint();
    w.iter().copied().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Receptance rows of six modes at `outputs` points and `refs` references (force points
    /// 0..refs), lines 0, 0.5, .., 999.5 Hz, with a small deterministic ripple so that no
    /// order is exact.
    fn frfs(outputs: usize, refs: usize) -> (Vec<f64>, Vec<Vec<Complex64>>) {
        let f: Vec<f64> = (0..2000).map(|k| k as f64 * 0.5).collect();
        let phi = |i: usize, r: usize| (((i + 1) * (r + 1)) as f64 * 0.37).sin();
        let rows = (0..outputs * refs)
            .map(|row| {
                let (o, b) = (row / refs, row % refs);
                f.iter()
                    .enumerate()
                    .map(|(k, &fk)| {
                        let w = 2.0 * std::f64::consts::PI * fk;
                        let h: Complex64 = (0..6)
                            .map(|r| {
                                let wr = 2.0 * std::f64::consts::PI * (80.0 + 140.0 * r as f64);
                                let z = 0.01 + 0.004 * r as f64;
                                Complex64::new(phi(o, r) * phi(b, r), 0.0)
                                    / Complex64::new(wr * wr - w * w, 2.0 * z * wr * w)
                            })
                            .sum();
                        h * (1.0 + 1e-3 * ((k * 7 + row * 3) as f64).sin())
                    })
                    .collect()
            })
            .collect();
        (f, rows)
    }

    fn bits(res: &LscfResult) -> Vec<(usize, Vec<[u64; 4]>)> {
        res.orders
            .iter()
            .map(|o| {
                let poles = o
                    .poles
                    .iter()
                    .map(|p| {
                        let v = p.vector.as_ref().map_or(0, |v| {
                            v.iter().fold(0u64, |h, c| {
                                h.rotate_left(7) ^ c.re.to_bits() ^ c.im.to_bits()
                            })
                        });
                        [
                            p.lambda.re.to_bits(),
                            p.lambda.im.to_bits(),
                            p.zeta.to_bits(),
                            v,
                        ]
                    })
                    .collect();
                (o.order, poles)
            })
            .collect()
    }

    #[test]
    fn two_threads_give_bit_identical_poles() {
        let orders: Vec<usize> = (2..=40).step_by(2).collect();
        let weights: Vec<Vec<f64>> = (0..8)
            .map(|o| {
                (0..2000)
                    .map(|k| 0.5 + 0.5 * ((k + o) as f64 * 0.01).cos().abs())
                    .collect()
            })
            .collect();
        for (outputs, refs, weighted) in [(8, 1, false), (8, 1, true), (4, 2, false)] {
            let (f, rows) = frfs(outputs, refs);
            let frf = FrfRows {
                frequency_hz: &f,
                rows: &rows,
                references: refs,
                weights: weighted.then_some(&weights[..outputs]),
            };
            let config = LscfConfig {
                band_hz: Some((20.0, 900.0)),
                orders: orders.clone(),
            };
            // Enough work for the second thread to be used.
            let n_rows = outputs * refs;
            assert!(1761 * n_rows * 41 >= THREADED_WORK);
            let one = lscf_with_threads(&frf, &config, 1).expect("one thread");
            let two = lscf_with_threads(&frf, &config, 2).expect("two threads");
            assert_eq!(one.orders.len(), orders.len());
            assert!(one.orders.iter().all(|o| !o.poles.is_empty()));
            assert_eq!(
                bits(&one),
                bits(&two),
                "{outputs} x {refs}, weighted {weighted}"
            );
        }
    }
}
