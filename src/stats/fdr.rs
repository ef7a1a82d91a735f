//! Benjamini–Hochberg adjusted p-values, `scipy.stats.false_discovery_control(p, method='bh')`
//! (docs/statistics.md §14).

/// BH-adjusted p-values in the input order: with the m p-values sorted ascending,
/// p̃₍ᵢ₎ = min_{j ≥ i} p₍ⱼ₎·(m/j), computed as scipy does (each p times the float m/j, then the
/// running minimum from the largest down). Rejecting where p̃ ≤ q controls the false discovery
/// rate at q for independent tests.
///
/// NaN entries are missing tests: they stay NaN and are not counted in m (scipy refuses NaN, so
/// this is scipy's result on the finite values, put back in place). Fewer than two p-values are
/// returned unchanged, as scipy. Tied p-values get the same adjusted value whatever their order.
///
/// # Panics
/// When a value other than NaN lies outside [0, 1] (±inf included): it is not a p-value, and
/// scipy raises.
pub fn benjamini_hochberg(p: &[f64]) -> Vec<f64> {
    if let Some((i, v)) = p
        .iter()
        .enumerate()
        .find(|(_, v)| !v.is_nan() && !(0.0..=1.0).contains(*v))
    {
        panic!("p[{i}] = {v} is not a p-value: values must lie in [0, 1] (or be NaN)");
    }
    let mut order: Vec<usize> = (0..p.len()).filter(|&i| !p[i].is_nan()).collect();
    let m = order.len();
    if m <= 1 {
        return p.to_vec();
    }
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mf = m as f64;
    let mut adjusted: Vec<f64> = order
        .iter()
        .enumerate()
        .map(|(k, &i)| p[i] * (mf / (k + 1) as f64))
        .collect();
    for k in (0..m - 1).rev() {
        adjusted[k] = adjusted[k].min(adjusted[k + 1]);
    }
    let mut out = p.to_vec();
    for (k, &i) in order.iter().enumerate() {
        out[i] = adjusted[k];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values_and_missing_entries() {
        // scipy: false_discovery_control([0.01, 0.01, 0.04, 0, 1, 1, 0.5]) =
        // [0.023333…, 0.023333…, 0.07, 0, 1, 1, 0.7].
        let r = benjamini_hochberg(&[0.01, 0.01, 0.04, 0.0, 1.0, 1.0, 0.5]);
        let e = [
            0.01 * (7.0 / 3.0),
            0.01 * (7.0 / 3.0),
            0.04 * (7.0 / 4.0),
            0.0,
            1.0,
            1.0,
            0.5 * (7.0 / 5.0),
        ];
        assert_eq!(r, e);
        // A NaN is left out of m: the same values as without it, NaN in its place.
        let r = benjamini_hochberg(&[0.02, f64::NAN, 0.03]);
        assert_eq!((r[0], r[2]), (0.03, 0.03));
        assert!(r[1].is_nan());
        // One finite value: m = 1, returned unchanged (scipy returns a single p as it is).
        let r = benjamini_hochberg(&[f64::NAN, 0.3]);
        assert!(r[0].is_nan() && r[1] == 0.3);
        assert!(benjamini_hochberg(&[]).is_empty());
    }

    #[test]
    #[should_panic(expected = "not a p-value")]
    fn out_of_range_values_panic() {
        benjamini_hochberg(&[0.1, 1.5]);
    }
}
