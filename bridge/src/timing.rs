//! Real-time statistics with a fixed memory footprint: a duration histogram
//! for tick lateness, period jitter and latency.
//!
//! A control loop that runs for hours cannot keep every sample, and must not
//! allocate while it runs: [`DurationHistogram`] takes its memory once, in
//! [`DurationHistogram::new`], and [`DurationHistogram::record`] is a few
//! arithmetic operations. Quantiles are exact to one bin (the upper edge of
//! the bin the quantile falls in); the maximum is exact.

/// A histogram of durations with uniform bins from 0 to a range, an overflow
/// count beyond it, and the exact maximum.
///
/// ```
/// use bridge::timing::DurationHistogram;
/// let mut h = DurationHistogram::new(1e-6, 0.01);
/// for us in 1..=100 {
///     h.record(us as f64 * 1e-6);
/// }
/// assert_eq!(h.count(), 100);
/// assert!((h.quantile(0.5) - 50e-6).abs() <= 1e-6);
/// assert!((h.quantile(0.99) - 99e-6).abs() <= 1e-6);
/// assert!((h.max() - 100e-6).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct DurationHistogram {
    /// Counts per bin, samples.
    bins: Box<[u64]>,
    /// Width of a bin, s.
    resolution_s: f64,
    /// Samples beyond the last bin, samples.
    overflow: u64,
    /// Samples recorded, samples.
    count: u64,
    /// Largest sample, s.
    max_s: f64,
    /// Sum of the samples, s.
    sum_s: f64,
}

impl DurationHistogram {
    /// An empty histogram with bins `resolution_s` wide (s, > 0) up to
    /// `range_s` (s); longer samples are counted in an overflow bin. The
    /// only allocation: `range_s / resolution_s` counters.
    ///
    /// # Panics
    /// When the resolution is not positive or the range is not above it
    /// (a programming error, not an input).
    pub fn new(resolution_s: f64, range_s: f64) -> Self {
        assert!(
            resolution_s > 0.0 && range_s > resolution_s,
            "histogram resolution {resolution_s} s and range {range_s} s"
        );
        let n = (range_s / resolution_s).ceil() as usize;
        Self {
            bins: vec![0; n].into_boxed_slice(),
            resolution_s,
            overflow: 0,
            count: 0,
            max_s: 0.0,
            sum_s: 0.0,
        }
    }

    /// Records one duration, s (negative and NaN count as 0).
    #[inline]
    pub fn record(&mut self, d_s: f64) {
        let d = if d_s > 0.0 { d_s } else { 0.0 };
        let i = (d / self.resolution_s) as usize;
        match self.bins.get_mut(i) {
            Some(b) => *b += 1,
            None => self.overflow += 1,
        }
        self.count += 1;
        self.sum_s += d;
        if d > self.max_s {
            self.max_s = d;
        }
    }

    /// Samples recorded.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The largest sample, s (0 when empty).
    pub fn max(&self) -> f64 {
        self.max_s
    }

    /// The mean, s (0 when empty).
    pub fn mean(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.sum_s / self.count as f64
        }
    }

    /// Samples beyond the histogram's range.
    pub fn overflow(&self) -> u64 {
        self.overflow
    }

    /// The `p` quantile (0 ≤ p ≤ 1), s: the upper edge of the bin holding
    /// the sample of rank `⌈p·n⌉`, never above the maximum; the maximum when
    /// that sample is in the overflow; 0 when empty.
    pub fn quantile(&self, p: f64) -> f64 {
        if self.count == 0 {
            return 0.0;
        }
        let rank = ((p.clamp(0.0, 1.0) * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0u64;
        for (i, &b) in self.bins.iter().enumerate() {
            seen += b;
            if seen >= rank {
                return ((i + 1) as f64 * self.resolution_s).min(self.max_s);
            }
        }
        self.max_s
    }

    /// Forgets every sample (keeps the memory).
    pub fn clear(&mut self) {
        self.bins.iter_mut().for_each(|b| *b = 0);
        self.overflow = 0;
        self.count = 0;
        self.max_s = 0.0;
        self.sum_s = 0.0;
    }
}

/// Median, p99 and maximum of a histogram, s (the order the reports use).
pub fn summary(h: &DurationHistogram) -> [f64; 3] {
    [h.quantile(0.5), h.quantile(0.99), h.max()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_match_a_sorted_sample_to_one_bin() {
        // A skewed sample: mostly small, a long tail, some overflow.
        let mut v: Vec<f64> = (0..10_000)
            .map(|k| {
                let u = ((k * 7919) % 10_000) as f64 / 10_000.0;
                1e-5 * (1.0 / (1.0 - 0.999 * u)).ln()
            })
            .collect();
        v.push(0.5);
        let mut h = DurationHistogram::new(1e-6, 1e-3);
        for &x in &v {
            h.record(x);
        }
        v.sort_by(f64::total_cmp);
        for p in [0.1, 0.5, 0.9, 0.99] {
            let rank = (p * v.len() as f64).ceil() as usize;
            let exact = v[rank - 1];
            let q = h.quantile(p);
            assert!(q >= exact && q - exact <= 1e-6, "p {p}: {q} vs {exact}");
        }
        assert_eq!(h.max(), 0.5);
        assert_eq!(h.quantile(1.0), 0.5);
        assert_eq!(
            h.overflow(),
            v.iter().filter(|&&x| x >= 1e-3).count() as u64
        );
    }

    #[test]
    fn empty_and_bad_samples() {
        let mut h = DurationHistogram::new(1e-6, 1e-3);
        assert_eq!(h.quantile(0.5), 0.0);
        h.record(f64::NAN);
        h.record(-1.0);
        assert_eq!(h.count(), 2);
        assert_eq!(h.max(), 0.0);
        assert_eq!(h.quantile(0.99), 0.0);
        h.clear();
        assert_eq!(h.count(), 0);
    }
}
