//! The elastic net's design and the test-trial predictions straight from the counts, for wide
//! designs: no dense f64 design is built, and every number is the one the dense path computes.
//!
//! * [`elastic_net_design`]: the non-zeros of `design_matrix(binned, trials)` as byte codes of
//!   the table count ↦ count/bin_steps (the dense entry exactly; the intercept is the code
//!   bin_steps, whose value is 1.0), for `stats::regression::elastic_net_sparse_many`.
//! * [`predict`]: `lstsq::apply(design_matrix(binned, &[trial]), β)` without the matrix. The dense
//!   sum runs over every column in order; this one skips the terms that are ±0 (a zero count or a
//!   zero coefficient). Adding ±0 to a running sum changes at most the sign of a zero sum, and
//!   two sums that differ only in the sign of a zero stay equal after every further addition
//!   (x + ±0 = x for x ≠ 0, and t + ±0 = t), so the skipping sum equals the dense one unless it
//!   ends at ±0; such a row is summed again over every column. With a non-finite coefficient
//!   0·β is not ±0, so every row is summed over every column then.

use anyhow::{bail, Result};

use super::features::Binned;
use crate::stats::regression::SparseDesign;

/// The design of `trials` (rows t·n_bins + i, column 0 the intercept, 1 + n neuron n) as a coded
/// sparse design. Errors for bins of more than 255 steps (the codes are bytes).
pub fn elastic_net_design(binned: &Binned, trials: &[usize]) -> Result<SparseDesign> {
    let bs = binned.bin_steps;
    if bs > 255 {
        bail!("read-out: a wide elastic-net design needs bins of at most 255 steps, got {bs}");
    }
    let table: Vec<f64> = (0..=bs as u16).map(|c| binned.mean(c)).collect();
    let nb = binned.n_bins;
    SparseDesign::from_codes(trials.len() * nb, binned.neurons + 1, &table, |k, codes| {
        if k == 0 {
            codes.fill(bs as u8);
            return;
        }
        for (t, &trial) in trials.iter().enumerate() {
            for (c, &v) in codes[t * nb..(t + 1) * nb]
                .iter_mut()
                .zip(binned.counts(trial, k - 1))
            {
                *c = v as u8;
            }
        }
    })
}

/// Row i of `design_matrix(binned, &[trial])` times β, summed over every column in order (the
/// dense `apply`, entry by entry).
fn full_row(binned: &Binned, trial: usize, beta: &[f64], i: usize) -> f64 {
    beta.iter()
        .enumerate()
        .map(|(j, b)| {
            let x = if j == 0 {
                1.0
            } else {
                binned.mean(binned.counts(trial, j - 1)[i])
            };
            x * b
        })
        .sum()
}

/// The predictions X_test·β of the test trial for each coefficient vector, equal bit for bit to
/// `apply(design_matrix(binned, &[trial]), β)` (module docs).
pub fn predict(binned: &Binned, trial: usize, betas: &[&[f64]]) -> Vec<Vec<f64>> {
    let nb = binned.n_bins;
    betas
        .iter()
        .map(|beta| {
            if !beta.iter().all(|b| b.is_finite()) {
                return (0..nb).map(|i| full_row(binned, trial, beta, i)).collect();
            }
            // The same start as `Iterator::sum`, then the intercept term.
            let start: f64 = std::iter::empty::<f64>().sum();
            let mut acc = vec![start + 1.0 * beta[0]; nb];
            for (n, &b) in beta[1..].iter().enumerate() {
                if b == 0.0 {
                    continue;
                }
                for (a, &c) in acc.iter_mut().zip(binned.counts(trial, n)) {
                    if c != 0 {
                        *a += binned.mean(c) * b;
                    }
                }
            }
            for (i, a) in acc.iter_mut().enumerate() {
                if *a == 0.0 {
                    *a = full_row(binned, trial, beta, i);
                }
            }
            acc
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::features::design_matrix;
    use super::super::lstsq::apply;
    use super::*;

    fn binned(seed: u64) -> Binned {
        let (trials, neurons, nb) = (3, 41, 13);
        let mut s = seed | 1;
        let counts = (0..trials * neurons * nb)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                ((s >> 30) % 25).saturating_sub(14) as u16
            })
            .collect();
        Binned::from_counts(trials, neurons, nb, 10, counts).unwrap()
    }

    #[test]
    fn the_coded_design_is_the_dense_design() {
        let b = binned(5);
        let trials = [2, 0];
        let design = elastic_net_design(&b, &trials).unwrap();
        assert_eq!(design.to_dense(), design_matrix(&b, &trials));
    }

    /// Predictions equal the dense `apply` bit for bit, also where the sum is a signed zero or
    /// cancels to zero, and with non-finite coefficients.
    #[test]
    fn predictions_are_the_dense_products_bit_for_bit() {
        let b = binned(9);
        let x = design_matrix(&b, &[1]);
        let p = x.ncols();
        let mut betas: Vec<Vec<f64>> = (0..4)
            .map(|s| {
                (0..p)
                    .map(|j| match (j + s) % 5 {
                        0 => 0.0,
                        1 => -0.0,
                        2 => 0.3 - 0.01 * j as f64,
                        3 => -1e-3 * j as f64,
                        _ => 7.0 / (j + 1) as f64,
                    })
                    .collect()
            })
            .collect();
        betas.push(vec![-0.0; p]); // every term −0: the dense sum is −0 or +0 as Sum starts
        betas.push(vec![0.0; p]);
        let mut cancel = vec![0.0; p];
        cancel[0] = -0.5; // intercept −0.5 and a neuron's 0.5·(count/10)·10 → exact zeros
        cancel[1] = 5.0;
        betas.push(cancel);
        let mut inf = vec![0.0; p];
        inf[3] = f64::INFINITY;
        betas.push(inf);
        let refs: Vec<&[f64]> = betas.iter().map(|v| v.as_slice()).collect();
        let mine = predict(&b, 1, &refs);
        for (beta, got) in betas.iter().zip(&mine) {
            let want = apply(x.as_ref(), beta);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(got), bits(&want), "β starting {:?}", &beta[..3]);
        }
    }
}
