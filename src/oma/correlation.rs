//! Output correlations for SSI-cov fed block by block, in memory independent of the record's
//! length: the same unbiased, mean-removed R_k = E[y(t + k) y_ref(t)^T] as
//! [`super::ssi::correlations`] computes on a record in memory.
//!
//! The record is cut into stretches of `B` reference samples; stretch s contributes
//! sum_t y(t + k) r(t) for its own t and every lag k < L, which needs the outputs over
//! `B + L - 1` samples. Both are zero-padded to one FFT length `B + L - 1`, so the circular
//! correlation has no wrap at lags below L, and the products Y_a conj(R_b) of all stretches
//! are summed in the frequency domain: one inverse FFT per channel pair at the end.
//!
//! The mean is not known until the end; the sums are taken about a provisional offset (each
//! channel's first sample) and corrected exactly afterwards with the channel sums and the first
//! and last L samples:
//! sum_t (y(t+k) - m_y)(r(t) - m_r) = S_k - m_r A_k - m_y B_k + (N - k) m_y m_r, with
//! A_k = sum_{t <= N-1-k} y(t + k) and B_k = sum_{t <= N-1-k} r(t).

use num_complex::Complex64;
use realfft::{RealFftPlanner, RealToComplex};
use std::sync::Arc;

use super::OmaError;

/// FFT length of one stretch: long against the largest lag (little padding waste), short
/// enough that the per-stretch buffers stay small.
pub const STRETCH_FFT: usize = 8192;

/// The streaming estimator of R_0 .. R_{lags-1}.
pub struct CorrelationStream {
    lags: usize,
    refs: Vec<usize>,
    nfft: usize,
    /// Reference samples per stretch: `nfft - lags + 1`.
    stretch: usize,
    fft: Arc<dyn RealToComplex<f64>>,
    /// Per channel: the offset subtracted, the samples not yet consumed.
    offset: Vec<Option<f64>>,
    pending: Vec<Vec<f64>>,
    /// Per channel: sum of the offset samples, the first and the last `lags` of them.
    sums: Vec<f64>,
    head: Vec<Vec<f64>>,
    tail: Vec<Vec<f64>>,
    /// `acc[a * r + b]`: sum over stretches of Y_a conj(R_b).
    acc: Vec<Vec<Complex64>>,
    samples: u64,
    input: Vec<f64>,
    ys: Vec<Vec<Complex64>>,
    rs: Vec<Vec<Complex64>>,
}

impl CorrelationStream {
    /// An estimator for `channels` outputs, the reference channels `refs` (0-based) and lags
    /// 0 .. `lags - 1`.
    ///
    /// ```
    /// use modalkit::oma::correlation::CorrelationStream;
    /// use modalkit::oma::ssi::correlations;
    /// let x: Vec<f64> = (0..20_000).map(|n| ((n * 7919) % 1013) as f64 - 500.0).collect();
    /// let y: Vec<f64> = (0..20_000).map(|n| (0.01 * n as f64).sin() + 3.0).collect();
    /// let mut s = CorrelationStream::new(2, &[0, 1], 10).unwrap();
    /// for (a, b) in x.chunks(777).zip(y.chunks(777)) {
    ///     s.push(&[a, b]).unwrap();
    /// }
    /// let streamed = s.finish().unwrap();
    /// let whole = correlations(&[&x[..], &y[..]], &[0, 1], 10).unwrap();
    /// for (p, q) in streamed.iter().flatten().zip(whole.iter().flatten()) {
    ///     assert!((p - q).abs() <= 1e-9 * q.abs().max(1.0));
    /// }
    /// ```
    pub fn new(channels: usize, refs: &[usize], lags: usize) -> Result<Self, OmaError> {
        if channels == 0 {
            return Err(OmaError::NoChannels);
        }
        if refs.is_empty() || refs.iter().any(|&r| r >= channels) {
            return Err(OmaError::BadSetting {
                name: "references",
                reason: format!("need references among the {channels} channels"),
            });
        }
        if lags == 0 || lags > STRETCH_FFT / 4 {
            return Err(OmaError::BadSetting {
                name: "block_rows",
                reason: format!(
                    "correlations up to lag {lags} need 1 <= lags <= {}",
                    STRETCH_FFT / 4
                ),
            });
        }
        let nfft = STRETCH_FFT;
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nfft);
        let bins = nfft / 2 + 1;
        let r = refs.len();
        Ok(CorrelationStream {
            lags,
            refs: refs.to_vec(),
            nfft,
            stretch: nfft - lags + 1,
            input: fft.make_input_vec(),
            fft,
            offset: vec![None; channels],
            pending: vec![Vec::new(); channels],
            sums: vec![0.0; channels],
            head: vec![Vec::new(); channels],
            tail: vec![Vec::new(); channels],
            acc: vec![vec![Complex64::new(0.0, 0.0); bins]; channels * r],
            samples: 0,
            ys: vec![vec![Complex64::new(0.0, 0.0); bins]; channels],
            rs: vec![vec![Complex64::new(0.0, 0.0); bins]; r],
        })
    }

    /// Samples pushed so far (per channel).
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Pushes the next block of every channel (equally long blocks).
    pub fn push<S: AsRef<[f64]>>(&mut self, blocks: &[S]) -> Result<(), OmaError> {
        if blocks.len() != self.pending.len() {
            return Err(OmaError::BadSetting {
                name: "channels",
                reason: format!(
                    "{} blocks for {} channels",
                    blocks.len(),
                    self.pending.len()
                ),
            });
        }
        let n = blocks[0].as_ref().len();
        for (c, b) in blocks.iter().enumerate() {
            let b = b.as_ref();
            if b.len() != n {
                return Err(OmaError::LengthMismatch {
                    name: format!("{}", c + 1),
                    got: b.len(),
                    expected: n,
                });
            }
            if let Some(index) = b.iter().position(|v| !v.is_finite()) {
                return Err(OmaError::NotFinite {
                    name: format!("{}", c + 1),
                    index: self.samples as usize + index,
                });
            }
            let off = *self.offset[c].get_or_insert(b.first().copied().unwrap_or(0.0));
            let start = self.pending[c].len();
            self.pending[c].extend(b.iter().map(|v| v - off));
            let added = &self.pending[c][start..];
            self.sums[c] += added.iter().sum::<f64>();
            let want = self.lags - self.head[c].len().min(self.lags);
            let take = want.min(added.len());
            self.head[c].extend_from_slice(&added[..take]);
        }
        self.samples += n as u64;
        let need = self.stretch + self.lags - 1;
        while self.pending[0].len() >= need {
            self.process(self.stretch);
            for p in &mut self.pending {
                p.drain(..self.stretch);
            }
        }
        Ok(())
    }

    /// Adds one stretch: references over the first `len` pending samples, outputs over as
    /// many as are pending up to `len + lags - 1`.
    fn process(&mut self, len: usize) {
        let span = (len + self.lags - 1).min(self.pending[0].len());
        for c in 0..self.pending.len() {
            self.input[..span].copy_from_slice(&self.pending[c][..span]);
            self.input[span..].iter_mut().for_each(|v| *v = 0.0);
            // Planned length and buffers match: the transform cannot fail.
            let _ = self.fft.process(&mut self.input, &mut self.ys[c]);
        }
        for (bi, &b) in self.refs.iter().enumerate() {
            self.input[..len].copy_from_slice(&self.pending[b][..len]);
            self.input[len..].iter_mut().for_each(|v| *v = 0.0);
            let _ = self.fft.process(&mut self.input, &mut self.rs[bi]);
        }
        let r = self.refs.len();
        for (a, y) in self.ys.iter().enumerate() {
            for (bi, rb) in self.rs.iter().enumerate() {
                for ((acc, ya), rv) in self.acc[a * r + bi].iter_mut().zip(y).zip(rb) {
                    *acc += ya * rv.conj();
                }
            }
        }
    }

    /// The correlations `[k][a * r + b]` = E[y_a(t + k) y_ref_b(t)], as
    /// [`super::ssi::correlations`] returns them.
    pub fn finish(mut self) -> Result<Vec<Vec<f64>>, OmaError> {
        let n = self.samples as usize;
        if n <= self.lags {
            return Err(OmaError::TooShort(format!(
                "{n} samples for correlations up to lag {}",
                self.lags
            )));
        }
        // The last `lags` samples of each channel are still pending (the loop leaves at least
        // `lags - 1`; fewer only when the whole record is shorter than a stretch).
        for c in 0..self.pending.len() {
            let p = &self.pending[c];
            self.tail[c] = p[p.len().saturating_sub(self.lags)..].to_vec();
        }
        let left = self.pending[0].len();
        if left > 0 {
            self.process(left);
        }
        let r = self.refs.len();
        let inverse = RealFftPlanner::<f64>::new().plan_fft_inverse(self.nfft);
        let mut back = inverse.make_output_vec();
        let mut out = vec![vec![0.0; self.pending.len() * r]; self.lags];
        let means: Vec<f64> = self.sums.iter().map(|s| s / n as f64).collect();
        for a in 0..self.pending.len() {
            for (bi, &b) in self.refs.iter().enumerate() {
                let mut prod = std::mem::take(&mut self.acc[a * r + bi]);
                prod[0].im = 0.0;
                if let Some(last) = prod.last_mut() {
                    last.im = 0.0;
                }
                inverse
                    .process(&mut prod, &mut back)
                    .map_err(|e| OmaError::Numerical(format!("inverse FFT failed: {e}")))?;
                let (ma, mb) = (means[a], means[b]);
                let mut a_k = self.sums[a];
                let mut b_k = self.sums[b];
                let tail_b = &self.tail[b];
                for (k, row) in out.iter_mut().enumerate() {
                    if k > 0 {
                        // A_k drops y_a(k - 1); B_k drops r(N - k).
                        a_k -= self.head[a][k - 1];
                        b_k -= tail_b[tail_b.len() - k];
                    }
                    let s = back[k] / self.nfft as f64;
                    let m = (n - k) as f64;
                    row[a * r + bi] = (s - mb * a_k - ma * b_k + m * ma * mb) / m;
                }
            }
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streamed_correlations_equal_the_whole_records_in_any_blocking() {
        let n = 50_003;
        let x: Vec<f64> = (0..n)
            .map(|i| (0.031 * i as f64).sin() - 0.3 + (((i * 7919) % 97) as f64 - 48.0) / 500.0)
            .collect();
        let y: Vec<f64> = (0..n)
            .map(|i| 0.8 * (0.031 * i as f64 + 0.4).sin() + 0.13 + (((i * 31) % 89) as f64) / 900.0)
            .collect();
        let z: Vec<f64> = (0..n).map(|i| ((i * 13) % 17) as f64 * 0.01).collect();
        let whole =
            super::super::ssi::correlations(&[&x[..], &y[..], &z[..]], &[2, 0], 80).unwrap();
        for block in [1, 999, 8192, 20_000, n] {
            let mut s = CorrelationStream::new(3, &[2, 0], 80).unwrap();
            let mut start = 0;
            while start < n {
                let end = (start + block).min(n);
                s.push(&[&x[start..end], &y[start..end], &z[start..end]])
                    .unwrap();
                start = end;
            }
            assert_eq!(s.samples(), n as u64);
            let got = s.finish().unwrap();
            for (k, (g, w)) in got.iter().zip(&whole).enumerate() {
                for (p, q) in g.iter().zip(w) {
                    assert!((p - q).abs() < 1e-10, "block {block}, lag {k}: {p} vs {q}");
                }
            }
        }
        // A record shorter than one stretch.
        let mut s = CorrelationStream::new(1, &[0], 5).unwrap();
        s.push(&[&x[..300]]).unwrap();
        let got = s.finish().unwrap();
        let want = super::super::ssi::correlations(&[&x[..300]], &[0], 5).unwrap();
        for (g, w) in got.iter().zip(&want) {
            assert!((g[0] - w[0]).abs() < 1e-12);
        }
    }
}
