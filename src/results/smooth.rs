//! Centred moving averages of a curve, optionally in segments that are never averaged across
//! (a goal move, a task switch): the four-rooms figures and the report's smoothed curves.

/// Centered moving average with half-width `half` (window shrinks at the ends); `half = 0` copies.
pub fn moving_average(values: &[f64], half: usize) -> Vec<f64> {
    (0..values.len())
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half + 1).min(values.len());
            values[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
        })
        .collect()
}

/// [`moving_average`] applied separately to the segments between `breaks` (episode indices
/// where a new segment starts, e.g. the goal move), so no average mixes the two sides.
pub fn moving_average_segments(values: &[f64], half: usize, breaks: &[usize]) -> Vec<f64> {
    let mut cuts: Vec<usize> = breaks.iter().copied().filter(|&b| b > 0 && b < values.len()).collect();
    cuts.sort_unstable();
    cuts.dedup();
    let mut out = Vec::with_capacity(values.len());
    let mut start = 0;
    for end in cuts.into_iter().chain(std::iter::once(values.len())) {
        out.extend(moving_average(&values[start..end], half));
        start = end;
    }
    out
}
