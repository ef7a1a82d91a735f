//! `scipy.signal.savgol_filter(x, window_length, polyorder)` with deriv = 0, delta = 1 and
//! mode = 'interp' (docs/statistics.md §5), for any window length (odd or even) and polyorder < window.

use faer::Mat;

/// Pseudo-inverse of the window's Vandermonde matrix V[k][p] = t_k^p, t_k = k − (W − 1)/2
/// (centred abscissae keep V well conditioned). Row p maps a window of samples to the p-th
/// coefficient of its least-squares polynomial in t. Returned as (polyorder + 1) × W.
fn centred_pinv(window: usize, polyorder: usize) -> anyhow::Result<Mat<f64>> {
    let centre = (window as f64 - 1.0) / 2.0;
    let v = Mat::<f64>::from_fn(window, polyorder + 1, |k, p| {
        (k as f64 - centre).powi(p as i32)
    });
    // V has full column rank (distinct abscissae, polyorder < W): pinv = V_svd·diag(1/s)·Uᵀ.
    let (u, s, vs) = super::linalg::thin_svd(v.as_ref())?;
    Ok(Mat::<f64>::from_fn(polyorder + 1, window, |p, k| {
        (0..s.len()).map(|c| vs[(p, c)] * u[(k, c)] / s[c]).sum()
    }))
}

/// Values at window positions `positions` of the least-squares polynomial through a window:
/// returns one weight row per position (len(positions) × W).
fn evaluation_rows(
    pinv: &Mat<f64>,
    window: usize,
    positions: std::ops::Range<usize>,
) -> Vec<Vec<f64>> {
    let centre = (window as f64 - 1.0) / 2.0;
    positions
        .map(|pos| {
            let t = pos as f64 - centre;
            (0..window)
                .map(|k| {
                    (0..pinv.nrows())
                        .map(|p| t.powi(p as i32) * pinv[(p, k)])
                        .sum()
                })
                .collect()
        })
        .collect()
}

fn dot(w: &[f64], x: &[f64]) -> f64 {
    w.iter().zip(x).map(|(a, b)| a * b).sum()
}

/// Savitzky–Golay smoothing with scipy's 'interp' edges.
///
/// Interior: `y[i] = Σ_k c_k x[i + k − ⌊(W−1)/2⌋]`, c = the least-squares weights giving the
/// fitted polynomial's value at the window centre (for an even W the centre lies between two
/// samples, exactly as scipy's convolution places it). Edges: one polynomial fitted to the first
/// W samples gives y[0 .. W/2], one fitted to the last W samples gives y[n − W/2 ..].
/// Errors (as scipy raises): polyorder ≥ window_length, window_length = 0, or window_length > len(x).
pub fn savgol_filter(
    x: &[f64],
    window_length: usize,
    polyorder: usize,
) -> anyhow::Result<Vec<f64>> {
    if window_length == 0 {
        anyhow::bail!("savgol window_length must be positive");
    }
    if polyorder >= window_length {
        anyhow::bail!(
            "savgol polyorder ({polyorder}) must be less than window_length ({window_length})"
        );
    }
    let n = x.len();
    if window_length > n {
        anyhow::bail!(
            "savgol mode 'interp' needs window_length ({window_length}) ≤ the length of x ({n})"
        );
    }
    let pinv = centred_pinv(window_length, polyorder)?;
    let half = window_length / 2;
    let offset = (window_length - 1) / 2;
    // The fitted polynomial's value at the window centre (t = 0) is its constant coefficient.
    let centre_weights: Vec<f64> = (0..window_length).map(|k| pinv[(0, k)]).collect();
    let mut y = vec![0.0; n];
    for i in half..n - half {
        y[i] = dot(&centre_weights, &x[i - offset..i - offset + window_length]);
    }
    for (i, w) in evaluation_rows(&pinv, window_length, 0..half)
        .iter()
        .enumerate()
    {
        y[i] = dot(w, &x[..window_length]);
    }
    let tail = &x[n - window_length..];
    for (r, w) in evaluation_rows(&pinv, window_length, window_length - half..window_length)
        .iter()
        .enumerate()
    {
        y[n - half + r] = dot(w, tail);
    }
    Ok(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_one_interior_is_moving_average_and_lines_are_preserved() {
        let x: Vec<f64> = (0..40).map(|i| ((i * 7919) % 31) as f64).collect();
        let y = savgol_filter(&x, 21, 1).unwrap();
        for i in 10..30 {
            let avg = x[i - 10..=i + 10].iter().sum::<f64>() / 21.0;
            assert!((y[i] - avg).abs() < 1e-12);
        }
        // A polynomial of degree ≤ polyorder passes through unchanged, edges included (odd W).
        // For even W scipy's interior output is the fitted value at the window centre i + 1/2
        // (the convolution puts sample i at offset (W−1)/2 rounded down), edges stay exact.
        for (w, p) in [(9, 3), (5, 1), (8, 2), (4, 1)] {
            let poly = |t: f64| 0.5 + 0.1 * t - 0.003 * t * t * (p as f64 - 1.0);
            let x: Vec<f64> = (0..30).map(|i| poly(i as f64)).collect();
            let y = savgol_filter(&x, w, p).unwrap();
            for (i, b) in y.iter().enumerate() {
                let interior = i >= w / 2 && i < 30 - w / 2;
                let shift = if w % 2 == 0 && interior { 0.5 } else { 0.0 };
                assert!(
                    (poly(i as f64 + shift) - b).abs() < 1e-12,
                    "window {w}, order {p}, i {i}"
                );
            }
        }
    }

    #[test]
    fn invalid_arguments_are_errors() {
        assert!(savgol_filter(&[1.0; 5], 7, 1).is_err());
        assert!(savgol_filter(&[1.0; 9], 5, 5).is_err());
        assert!(savgol_filter(&[1.0; 9], 0, 0).is_err());
    }
}
