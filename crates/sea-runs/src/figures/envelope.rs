//! Downsampling of a curve for drawing, one sample at a time, in bounded memory: at most
//! about `max_points` points whatever the length, keeping the minimum and the maximum of
//! each bucket of consecutive samples so that short spikes stay visible.

/// The points of one curve, reduced as its samples arrive.
///
/// With the number of samples `planned` known in advance, the result is exactly that of
/// [`downsample`] over all of them: every point when there are at most
/// `max(max_points, 4)`; otherwise the first and the last sample and, per bucket of
/// consecutive samples in between (`(max − 2) / 2` buckets of equal share), its minimum and
/// maximum in the order they occur. Non-finite values are left out; a bucket of only
/// non-finite values gives one point with `y = NaN`, which breaks the drawn line there.
/// Fewer samples than planned (a run that stopped early) give the buckets filled so far
/// and the last sample.
#[derive(Clone, Debug)]
pub struct Envelope {
    planned: usize,
    keep_all: bool,
    buckets: usize,
    received: usize,
    /// The bucket being filled, its end (exclusive sample index), its first sample's x,
    /// and the lowest and highest finite samples (index, x, y) so far.
    bucket: usize,
    bucket_end: usize,
    bucket_first_x: Option<f64>,
    low: Option<(usize, f64, f64)>,
    high: Option<(usize, f64, f64)>,
    last: Option<(f64, f64)>,
    points: Vec<(f64, f64)>,
}

/// A sample as drawn: non-finite ones break the line.
fn point(x: f64, y: f64) -> (f64, f64) {
    if x.is_finite() && y.is_finite() {
        (x, y)
    } else {
        (x, f64::NAN)
    }
}

impl Envelope {
    /// For a curve of `planned` samples, reduced to about `max_points` points.
    pub fn new(planned: usize, max_points: usize) -> Self {
        let max = max_points.max(4);
        let keep_all = planned <= max;
        let buckets = (max - 2) / 2;
        let mut envelope = Self {
            planned,
            keep_all,
            buckets,
            received: 0,
            bucket: 0,
            bucket_end: 0,
            bucket_first_x: None,
            low: None,
            high: None,
            last: None,
            points: Vec::with_capacity(if keep_all { planned } else { 2 * buckets + 2 }),
        };
        envelope.bucket_end = envelope.end_of(0);
        envelope
    }

    /// Exclusive end of bucket `b` (samples 1 ..= planned − 2 are shared out).
    fn end_of(&self, b: usize) -> usize {
        let inner = self.planned.saturating_sub(2);
        1 + (b + 1) * inner / self.buckets.max(1)
    }

    /// Emits the bucket being filled (if it received samples) and moves to the next.
    fn close_bucket(&mut self) {
        match (self.low, self.high) {
            (Some(l), Some(h)) if l.0 == h.0 => self.points.push((l.1, l.2)),
            (Some(l), Some(h)) => {
                let (a, b) = if l.0 < h.0 { (l, h) } else { (h, l) };
                self.points.push((a.1, a.2));
                self.points.push((b.1, b.2));
            }
            _ => {
                if let Some(x) = self.bucket_first_x {
                    self.points.push((x, f64::NAN));
                }
            }
        }
        self.low = None;
        self.high = None;
        self.bucket_first_x = None;
        self.bucket += 1;
        self.bucket_end = self.end_of(self.bucket);
    }

    /// Takes the next sample.
    pub fn push(&mut self, x: f64, y: f64) {
        let i = self.received;
        self.received += 1;
        self.last = Some((x, y));
        if self.keep_all || i == 0 {
            self.points.push(point(x, y));
            return;
        }
        if i + 1 >= self.planned {
            // The last planned sample (or beyond the plan): kept for `finish`.
            return;
        }
        while i >= self.bucket_end && self.bucket < self.buckets {
            self.close_bucket();
        }
        if self.bucket_first_x.is_none() {
            self.bucket_first_x = Some(x);
        }
        if x.is_finite() && y.is_finite() {
            if self.low.is_none_or(|l| y < l.2) {
                self.low = Some((i, x, y));
            }
            if self.high.is_none_or(|h| y > h.2) {
                self.high = Some((i, x, y));
            }
        }
    }

    /// The points, in order.
    pub fn finish(mut self) -> Vec<(f64, f64)> {
        if !self.keep_all && self.received >= 2 {
            if self.bucket_first_x.is_some() {
                self.close_bucket();
            }
            if let Some((x, y)) = self.last {
                self.points.push(point(x, y));
            }
        }
        self.points
    }
}

/// At most about `max_points` points of `(x, y)` ([`Envelope`] over all of them).
///
/// # Panics
/// If `x` and `y` have different lengths.
pub fn downsample(x: &[f64], y: &[f64], max_points: usize) -> Vec<(f64, f64)> {
    assert_eq!(x.len(), y.len(), "downsample: x and y lengths");
    let mut envelope = Envelope::new(x.len(), max_points);
    for (&a, &b) in x.iter().zip(y) {
        envelope.push(a, b);
    }
    envelope.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The buckets' minima and maxima by a direct slice computation (the reference the
    /// streaming envelope must reproduce): first point, per bucket min and max in order,
    /// last point.
    fn reference(x: &[f64], y: &[f64], max_points: usize) -> Vec<(f64, f64)> {
        let n = x.len();
        let max = max_points.max(4);
        if n <= max {
            return (0..n).map(|i| point(x[i], y[i])).collect();
        }
        let buckets = (max - 2) / 2;
        let mut out = vec![point(x[0], y[0])];
        for b in 0..buckets {
            let (start, end) = (1 + b * (n - 2) / buckets, 1 + (b + 1) * (n - 2) / buckets);
            let finite: Vec<usize> = (start..end)
                .filter(|&i| x[i].is_finite() && y[i].is_finite())
                .collect();
            if finite.is_empty() {
                if start < end {
                    out.push((x[start], f64::NAN));
                }
                continue;
            }
            let lo = *finite
                .iter()
                .min_by(|&&a, &&b| y[a].total_cmp(&y[b]).then(a.cmp(&b)))
                .unwrap();
            let hi = *finite
                .iter()
                .max_by(|&&a, &&b| y[a].total_cmp(&y[b]).then(b.cmp(&a)))
                .unwrap();
            for i in if lo == hi {
                vec![lo]
            } else {
                vec![lo.min(hi), lo.max(hi)]
            } {
                out.push((x[i], y[i]));
            }
        }
        out.push(point(x[n - 1], y[n - 1]));
        out
    }

    fn same(a: &[(f64, f64)], b: &[(f64, f64)]) -> bool {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(p, q)| p.0 == q.0 && (p.1 == q.1 || (p.1.is_nan() && q.1.is_nan())))
    }

    /// For lengths around the bucket boundaries and signals with spikes, plateaus (equal
    /// values: the first minimum and maximum are kept) and NaN runs, the streamed envelope
    /// equals the direct computation; short curves are kept whole.
    #[test]
    fn the_envelope_is_the_bucket_minima_and_maxima() {
        for n in [0, 1, 2, 3, 4, 10, 11, 39, 40, 41, 97, 1000, 4001, 12345] {
            let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
            let y: Vec<f64> = (0..n)
                .map(|i| match i % 37 {
                    5 => 40.0,
                    6..=9 => f64::NAN,
                    k if k > 30 => 1.0,
                    k => (k as f64 * 0.7).sin(),
                })
                .collect();
            for max in [4, 10, 40, 4000] {
                let got = downsample(&x, &y, max);
                assert!(same(&got, &reference(&x, &y, max)), "n = {n}, max = {max}");
                assert!(got.len() <= max.max(4) + 2, "n = {n}: {} points", got.len());
            }
        }
    }

    /// A curve that stops early keeps the buckets filled so far and its last sample.
    #[test]
    fn an_early_stop_keeps_what_arrived() {
        let mut e = Envelope::new(1000, 10);
        for i in 0..500 {
            e.push(i as f64, (i % 7) as f64);
        }
        let points = e.finish();
        assert_eq!(points.first(), Some(&(0.0, 0.0)));
        assert_eq!(points.last(), Some(&(499.0, (499 % 7) as f64)));
        assert!(points.len() <= 10, "{}", points.len());
    }
}
