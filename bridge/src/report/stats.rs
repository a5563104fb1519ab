//! Streaming statistics with memory that does not grow with the flight:
//! RMS, Pearson's r, peaks, fixed-size histograms for percentiles, and a
//! bounded-lag cross-correlation for the delay (`docs/design.md` §6).

/// `x ≤ limit`; false when either is NaN (a NaN is never within a bound).
pub(crate) fn at_most(x: f64, limit: f64) -> bool {
    x <= limit
}

/// `a < b`; false when either is NaN (a NaN error is never better).
pub(crate) fn below(a: f64, b: f64) -> bool {
    a < b
}

/// Root mean square, accumulated in arrival order (the same sum, bit for
/// bit, as a fold over the whole series).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Rms {
    sum_sq: f64,
    n: usize,
}

impl Rms {
    pub(crate) fn push(&mut self, x: f64) {
        self.sum_sq += x * x;
        self.n += 1;
    }

    /// The RMS (unit of the samples); NaN when empty.
    pub(crate) fn value(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            (self.sum_sq / self.n as f64).sqrt()
        }
    }
}

/// Pearson's r in one pass, on samples shifted by the first pair (so a
/// constant series has exactly zero spread).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Pearson {
    origin: Option<(f64, f64)>,
    n: usize,
    sa: f64,
    sb: f64,
    saa: f64,
    sbb: f64,
    sab: f64,
}

impl Pearson {
    pub(crate) fn push(&mut self, a: f64, b: f64) {
        let (a0, b0) = *self.origin.get_or_insert((a, b));
        let (x, y) = (a - a0, b - b0);
        self.n += 1;
        self.sa += x;
        self.sb += y;
        self.saa += x * x;
        self.sbb += y * y;
        self.sab += x * y;
    }

    /// r (dimensionless); `None` when a series is constant (standard
    /// deviation below `1e-12·(1 + |mean|)`) or has fewer than 2 samples.
    pub(crate) fn value(&self) -> Option<f64> {
        let (a0, b0) = self.origin?;
        if self.n < 2 {
            return None;
        }
        let n = self.n as f64;
        let (ma, mb) = (self.sa / n, self.sb / n);
        let caa = (self.saa / n - ma * ma).max(0.0);
        let cbb = (self.sbb / n - mb * mb).max(0.0);
        let cab = self.sab / n - ma * mb;
        if !(caa.sqrt() > 1e-12 * (1.0 + (ma + a0).abs())
            && cbb.sqrt() > 1e-12 * (1.0 + (mb + b0).abs()))
        {
            return None;
        }
        Some((cab / (caa * cbb).sqrt()).clamp(-1.0, 1.0))
    }
}

/// Relative width of a histogram bucket above the exact range.
const LOG_STEP: f64 = 0.01;

/// A fixed-size histogram of non-negative values for nearest-rank
/// percentiles: buckets of width `unit` up to `unit·exact_buckets`, 1 %
/// wide above. Each bucket keeps its count and its largest value; the
/// percentile is the largest value in the bucket holding the rank, so it is
/// a value that was pushed, exact when values are multiples of `unit` below
/// the exact range and at most one bucket above the true one otherwise.
#[derive(Debug, Clone)]
pub(crate) struct Histogram {
    unit: f64,
    exact: Vec<u64>,
    log: Vec<u64>,
    /// Largest value per bucket, exact buckets then log buckets.
    top: Vec<f64>,
    n: u64,
    max: f64,
}

impl Histogram {
    /// `exact_buckets` exact buckets of width `unit`, then enough 1 % buckets
    /// to reach `top` (larger values go in the last).
    pub(crate) fn new(unit: f64, exact_buckets: usize, top: f64) -> Self {
        let lo = unit * exact_buckets as f64;
        let log = ((top / lo).ln() / LOG_STEP.ln_1p()).ceil().max(1.0) as usize + 1;
        Self {
            unit,
            exact: vec![0; exact_buckets],
            log: vec![0; log],
            top: vec![0.0; exact_buckets + log],
            n: 0,
            max: 0.0,
        }
    }

    fn lo(&self) -> f64 {
        self.unit * self.exact.len() as f64
    }

    pub(crate) fn push(&mut self, v: f64) {
        let v = if v.is_nan() {
            f64::INFINITY
        } else {
            v.max(0.0)
        };
        self.n += 1;
        self.max = self.max.max(v);
        let i = (v / self.unit).floor();
        if i < self.exact.len() as f64 {
            self.exact[i as usize] += 1;
            self.top[i as usize] = self.top[i as usize].max(v);
        } else {
            let j = ((v / self.lo()).ln() / LOG_STEP.ln_1p()).floor();
            let last = self.log.len() - 1;
            let j = if j.is_finite() {
                (j.max(0.0) as usize).min(last)
            } else {
                last
            };
            self.log[j] += 1;
            let t = &mut self.top[self.exact.len() + j];
            *t = t.max(v);
        }
    }

    /// Nearest-rank percentile `q` in (0, 1]; 0 when empty.
    pub(crate) fn percentile(&self, q: f64) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        let rank = ((q * self.n as f64).ceil() as u64).clamp(1, self.n);
        let mut seen = 0;
        for (c, top) in self.exact.iter().chain(&self.log).zip(&self.top) {
            seen += c;
            if seen >= rank {
                return *top;
            }
        }
        self.max
    }

    /// The largest value pushed (0 when empty).
    pub(crate) fn max(&self) -> f64 {
        self.max
    }
}

/// The delay between a reference `d` and a delivered `o` by bounded-lag
/// cross-correlation, accumulated sample by sample: for every lag `L` in
/// `−lags..=lags` the sums `Σ d_k·o_(k+L)`, `Σ d_k²`, `Σ o_(k+L)²` over the
/// overlap, each added in the order of `k`, so the result is bit for bit
/// that of the whole-series computation; memory `O(lags)`.
#[derive(Debug, Clone)]
pub(crate) struct Delay {
    lags: usize,
    n: usize,
    /// The last `lags + 1` samples of `d` and `o` (ring by index).
    d: Vec<f64>,
    o: Vec<f64>,
    /// The last `lags + 1` prefix sums of `d²` and `o²` (ring by index).
    pre_d: Vec<f64>,
    pre_o: Vec<f64>,
    /// For lag `L ≥ 0`: `Σ d_(j−L)·o_j` and `Σ_(j≥L) o_j²`.
    cross_pos: Vec<f64>,
    tail_o: Vec<f64>,
    /// For lag `−M`, `M ≥ 1` (index `M`): `Σ d_j·o_(j−M)` and `Σ_(j≥M) d_j²`.
    cross_neg: Vec<f64>,
    tail_d: Vec<f64>,
    rms_d: Rms,
    rms_o: Rms,
}

impl Delay {
    /// Lags up to `lags` samples either way.
    pub(crate) fn new(lags: usize) -> Self {
        let m = lags + 1;
        Self {
            lags,
            n: 0,
            d: vec![0.0; m],
            o: vec![0.0; m],
            pre_d: vec![0.0; m],
            pre_o: vec![0.0; m],
            cross_pos: vec![0.0; m],
            tail_o: vec![0.0; m],
            cross_neg: vec![0.0; m],
            tail_d: vec![0.0; m],
            rms_d: Rms::default(),
            rms_o: Rms::default(),
        }
    }

    pub(crate) fn push(&mut self, d: f64, o: f64) {
        let m = self.lags + 1;
        let j = self.n;
        let slot = j % m;
        self.d[slot] = d;
        self.o[slot] = o;
        let prev = |v: &[f64]| if j == 0 { 0.0 } else { v[(j - 1) % m] };
        let pd = prev(&self.pre_d) + d * d;
        let po = prev(&self.pre_o) + o * o;
        self.pre_d[slot] = pd;
        self.pre_o[slot] = po;
        for l in 0..=self.lags.min(j) {
            let s = (j - l) % m;
            self.cross_pos[l] += self.d[s] * o;
            self.tail_o[l] += o * o;
            if l >= 1 {
                self.cross_neg[l] += d * self.o[s];
                self.tail_d[l] += d * d;
            }
        }
        self.rms_d.push(d);
        self.rms_o.push(o);
        self.n += 1;
    }

    /// The lag (s, at `period` s per sample) maximising the normalised
    /// cross-correlation within `min(lags, n/2)`, and the peak; `None` when
    /// `d`'s RMS is below `min_rms` or `o` delivers nothing (RMS ≤ 1e-12).
    /// Ties go to the smallest `|L|` (searched 0, 1, −1, 2, −2, …).
    pub(crate) fn value(&self, period: f64, min_rms: f64) -> (Option<f64>, Option<f64>) {
        let n = self.n;
        if n < 2 || !at_most(min_rms, self.rms_d.value()) || !below(1e-12, self.rms_o.value()) {
            return (None, None);
        }
        let m = self.lags + 1;
        let max_lag = self.lags.min(n / 2);
        let mut best: Option<(i64, f64)> = None;
        for step in 0..=2 * max_lag {
            let (lag, sdo, sdd, soo) = if step % 2 == 1 {
                let l = step.div_ceil(2);
                (
                    l as i64,
                    self.cross_pos[l],
                    self.pre_d[(n - 1 - l) % m],
                    self.tail_o[l],
                )
            } else {
                let l = step / 2;
                if l == 0 {
                    (
                        0,
                        self.cross_pos[0],
                        self.pre_d[(n - 1) % m],
                        self.tail_o[0],
                    )
                } else {
                    (
                        -(l as i64),
                        self.cross_neg[l],
                        self.tail_d[l],
                        self.pre_o[(n - 1 - l) % m],
                    )
                }
            };
            if sdd > 0.0 && soo > 0.0 {
                let r = sdo / (sdd * soo).sqrt();
                if best.is_none_or(|(_, b)| r > b) {
                    best = Some((lag, r));
                }
            }
        }
        match best {
            Some((lag, r)) => (Some(lag as f64 * period), Some(r)),
            None => (None, None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The whole-series computation the streaming delay must reproduce.
    fn delay_batch(d: &[f64], o: &[f64], lags: usize) -> Option<(i64, f64)> {
        let n = d.len();
        let max_lag = lags.min(n / 2) as i64;
        let mut best: Option<(i64, f64)> = None;
        for step in 0..=2 * max_lag {
            let lag = if step % 2 == 1 {
                (step + 1) / 2
            } else {
                -(step / 2)
            };
            let (k0, k1) = if lag >= 0 {
                (0, n as i64 - lag)
            } else {
                (-lag, n as i64)
            };
            let (mut sdo, mut sdd, mut soo) = (0.0, 0.0, 0.0);
            for k in k0..k1 {
                let a = d[k as usize];
                let b = o[(k + lag) as usize];
                sdo += a * b;
                sdd += a * a;
                soo += b * b;
            }
            if sdd > 0.0 && soo > 0.0 {
                let r = sdo / (sdd * soo).sqrt();
                if best.is_none_or(|(_, b)| r > b) {
                    best = Some((lag, r));
                }
            }
        }
        best
    }

    #[test]
    fn streaming_delay_equals_the_batch_computation_bit_for_bit() {
        for (n, shift) in [(40usize, 3i64), (1000, 7), (1000, -5), (7, 1)] {
            let d: Vec<f64> = (0..n as i64)
                .map(|k| (0.05 * k as f64).sin() + 0.1 * ((k * 7919) % 13) as f64)
                .collect();
            let o: Vec<f64> = (0..n as i64)
                .map(|k| 0.6 * (0.05 * (k - shift) as f64).sin())
                .collect();
            let mut s = Delay::new(50);
            for k in 0..n {
                s.push(d[k], o[k]);
            }
            let (lag, peak) = s.value(1.0, 0.0);
            let want = delay_batch(&d, &o, 50).unwrap();
            assert_eq!(lag, Some(want.0 as f64), "n {n}");
            assert_eq!(peak.map(f64::to_bits), Some(want.1.to_bits()), "n {n}");
        }
    }

    #[test]
    fn delay_recovers_a_shift() {
        let mut s = Delay::new(50);
        for k in 0..2000 {
            let t = k as f64 * 0.01;
            s.push((2.0 * t).sin(), (2.0 * (t - 0.12)).sin());
        }
        let (lag, peak) = s.value(0.01, 0.01);
        assert!((lag.unwrap() - 0.12).abs() < 1e-9);
        assert!(peak.unwrap() > 0.999);
        let mut z = Delay::new(5);
        for _ in 0..10 {
            z.push(1.0, 0.0);
        }
        assert_eq!(z.value(0.01, 0.01), (None, None));
    }

    #[test]
    fn rms_and_pearson() {
        let mut r = Rms::default();
        assert!(r.value().is_nan());
        for x in [3.0, -4.0] {
            r.push(x);
        }
        assert_eq!(r.value(), (12.5f64).sqrt());
        let mut p = Pearson::default();
        for k in 0..100 {
            let x = k as f64;
            p.push(x, 1000.0 - 2.0 * x);
        }
        assert!((p.value().unwrap() + 1.0).abs() < 1e-12);
        let mut c = Pearson::default();
        for k in 0..100 {
            c.push(k as f64, 9.81);
        }
        assert_eq!(c.value(), None);
        // Against the two-pass formula on a noisy pair.
        let a: Vec<f64> = (0..500)
            .map(|k| ((k * 37) % 101) as f64 * 0.01 + 5.0)
            .collect();
        let b: Vec<f64> = (0..500)
            .map(|k| a[k] * 0.3 + ((k * 11) % 7) as f64)
            .collect();
        let mut s = Pearson::default();
        for k in 0..500 {
            s.push(a[k], b[k]);
        }
        let (ma, mb) = (a.iter().sum::<f64>() / 500.0, b.iter().sum::<f64>() / 500.0);
        let num: f64 = a.iter().zip(&b).map(|(x, y)| (x - ma) * (y - mb)).sum();
        let da: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
        let db: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
        assert!((s.value().unwrap() - num / (da * db).sqrt()).abs() < 1e-12);
    }

    #[test]
    fn histogram_percentiles() {
        let mut h = Histogram::new(1.0, 1000, 1e9);
        for v in 1..=100 {
            h.push(v as f64);
        }
        assert_eq!(
            (h.percentile(0.5), h.percentile(0.99), h.max()),
            (50.0, 99.0, 100.0)
        );
        assert_eq!(Histogram::new(1.0, 10, 1e3).percentile(0.5), 0.0);
        // Above the exact range: within 1 % above the true value.
        let mut h = Histogram::new(1.0, 10, 1e6);
        for v in 1..=1000 {
            h.push(1000.0 + v as f64);
        }
        let p = h.percentile(0.5);
        assert!((1500.0..=1500.0 * 1.01).contains(&p), "{p}");
        assert_eq!(p, p.round(), "a value that was pushed");
        assert_eq!(h.percentile(1.0), 2000.0);
    }
}
