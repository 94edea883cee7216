//! One-dimensional signal tools: Gaussian smoothing, peaks with prominence, non-maximum
//! suppression and sub-sample peak positions.

/// Gaussian smoothing with standard deviation `sigma` samples (kernel cut at 3 sigma; borders
/// renormalise the kernel, so a constant signal stays constant). `sigma < 0.3` copies.
pub fn gaussian(signal: &[f64], sigma: f64) -> Vec<f64> {
    if sigma < 0.3 || signal.len() < 2 {
        return signal.to_vec();
    }
    let radius = (3.0 * sigma).ceil() as usize;
    let kernel: Vec<f64> = (0..=radius)
        .map(|d| (-0.5 * (d as f64 / sigma).powi(2)).exp())
        .collect();
    let n = signal.len();
    (0..n)
        .map(|i| {
            let (lo, hi) = (i.saturating_sub(radius), (i + radius).min(n - 1));
            let (mut s, mut w) = (0.0, 0.0);
            for (j, &v) in signal.iter().enumerate().take(hi + 1).skip(lo) {
                let k = kernel[i.abs_diff(j)];
                s += k * v;
                w += k;
            }
            s / w
        })
        .collect()
}

/// A peak of a profile.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// Sample index of the maximum.
    pub index: usize,
    /// Position with sub-sample refinement (parabola through the maximum and its neighbours).
    pub position: f64,
    pub height: f64,
    /// Height above the higher of the two lowest points within `window` samples either side.
    pub prominence: f64,
}

/// Local maxima of `signal` (plateaus count once, at their middle), excluding the first and last
/// sample, with their prominence measured within `window` samples.
pub fn peaks(signal: &[f64], window: usize) -> Vec<Peak> {
    let n = signal.len();
    let mut out = Vec::new();
    let mut i = 1;
    while i + 1 < n {
        if signal[i] > signal[i - 1] {
            let mut j = i;
            while j + 1 < n && signal[j + 1] == signal[i] {
                j += 1;
            }
            if j + 1 < n && signal[j + 1] < signal[i] {
                let index = (i + j) / 2;
                out.push(make_peak(signal, index, window));
            }
            i = j + 1;
        } else {
            i += 1;
        }
    }
    out
}

fn make_peak(signal: &[f64], index: usize, window: usize) -> Peak {
    let n = signal.len();
    let lo = index.saturating_sub(window);
    let hi = (index + window).min(n - 1);
    let min_left = signal[lo..=index]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let min_right = signal[index..=hi]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let height = signal[index];
    let (a, b, c) = (signal[index - 1], height, signal[index + 1]);
    let denom = a - 2.0 * b + c;
    let offset = if denom < 0.0 {
        (0.5 * (a - c) / denom).clamp(-0.5, 0.5)
    } else {
        0.0
    };
    Peak {
        index,
        position: index as f64 + offset,
        height,
        prominence: height - min_left.max(min_right),
    }
}

/// Greedy non-maximum suppression: strongest first (by `score`), dropping any peak closer than
/// `min_spacing` to one kept. Returns the kept peaks sorted by position.
pub fn suppress(mut peaks: Vec<Peak>, min_spacing: f64, score: impl Fn(&Peak) -> f64) -> Vec<Peak> {
    peaks.sort_by(|a, b| score(b).total_cmp(&score(a)).then(a.index.cmp(&b.index)));
    let mut kept: Vec<Peak> = Vec::new();
    for p in peaks {
        if kept
            .iter()
            .all(|k| (k.position - p.position).abs() >= min_spacing)
        {
            kept.push(p);
        }
    }
    kept.sort_by(|a, b| a.position.total_cmp(&b.position));
    kept
}
