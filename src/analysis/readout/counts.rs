//! The train rows of a read-out design kept as spike counts, with the exact reductions of
//! [`super::reduce`] computed on the counts instead of a dense f64 design: X = [1 | C/bin_steps]
//! with one row per (train trial, bin), C the integer counts.
//!
//! * **Zero columns** (neurons silent in every train trial) are dropped: they add nothing to
//!   X·Xᵀ nor to the column space.
//! * **Repeated rows** are grouped, numbered in order of their first row, as `reduce::Reduced`
//!   groups them (equal counts ⇔ equal design rows, as count ↦ count/bin_steps is injective).
//!   The reduced design holds row g once, scaled by √(rows in g), with target √c·ȳ_g: the same
//!   XᵀX and Xᵀy, hence the same minimum-norm β and cutoff (reduce.rs says why).
//!
//! Repeated *columns* are kept: they do not change the column space but they do change X·Xᵀ,
//! whose eigenvalues are the squared singular values numpy's cutoff compares.

use faer::{Mat, MatRef};
use rayon::prelude::*;
use std::collections::HashMap;

use super::features::Binned;

/// The distinct rows and non-zero columns of a count design.
#[derive(Debug, Clone)]
pub struct CountRows<'a> {
    pub binned: &'a Binned,
    /// The train trials, in row order.
    pub trials: Vec<usize>,
    /// Neurons that spike in some train row (column 1 + n of X), in order.
    pub kept: Vec<usize>,
    /// The group of every row.
    row_group: Vec<u32>,
    /// Trial (index into `trials`) and bin of every group's first row.
    group_first: Vec<(u32, u32)>,
    /// Where the counts of neuron 0 in every group's first row are in `Binned`'s array (neuron
    /// n's are n·n_bins further).
    group_base: Vec<usize>,
    group_size: Vec<usize>,
}

/// A 64-bit multiply–xorshift hash of (neuron, count). Row hashes add these over the non-zero
/// counts, so equal rows hash equal; equal hashes are confirmed by comparing the counts.
fn mix(neuron: usize, count: u16) -> u64 {
    let x = ((neuron as u64) << 16 | u64::from(count)).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    let x = (x ^ (x >> 29)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^ (x >> 32)
}

impl<'a> CountRows<'a> {
    pub fn new(binned: &'a Binned, trials: &[usize]) -> CountRows<'a> {
        let nb = binned.n_bins;
        // Per trial (in parallel, combined in order): the row hashes and the neurons that spike.
        let per_trial: Vec<(Vec<u64>, Vec<bool>)> = trials
            .par_iter()
            .map(|&t| {
                let mut hashes = vec![0u64; nb];
                let mut spikes = vec![false; binned.neurons];
                for (n, s) in spikes.iter_mut().enumerate() {
                    for (h, &c) in hashes.iter_mut().zip(binned.counts(t, n)) {
                        if c != 0 {
                            *h = h.wrapping_add(mix(n, c));
                            *s = true;
                        }
                    }
                }
                (hashes, spikes)
            })
            .collect();
        let kept: Vec<usize> = (0..binned.neurons)
            .filter(|&n| per_trial.iter().any(|(_, s)| s[n]))
            .collect();
        let hashes: Vec<u64> = per_trial.into_iter().flat_map(|(h, _)| h).collect();
        let n = hashes.len();
        let count_at =
            |row: usize, neuron: usize| binned.counts(trials[row / nb], neuron)[row % nb];

        // Candidate first row of every row's group, confirmed neuron by neuron; a row that
        // differs from its candidate after all starts a group of its own.
        let mut first_of_hash: HashMap<u64, usize> = HashMap::new();
        let mut candidate: Vec<usize> = (0..n)
            .map(|i| *first_of_hash.entry(hashes[i]).or_insert(i))
            .collect();
        let mut repeated: Vec<usize> = (0..n).filter(|&i| candidate[i] != i).collect();
        for &neuron in &kept {
            repeated.retain(|&i| {
                let same = count_at(i, neuron) == count_at(candidate[i], neuron);
                if !same {
                    candidate[i] = i;
                }
                same
            });
        }
        let mut row_group = vec![0u32; n];
        let (mut group_first, mut group_size) = (Vec::new(), Vec::new());
        let mut group_of_first: HashMap<usize, u32> = HashMap::new();
        for i in 0..n {
            let g = *group_of_first.entry(candidate[i]).or_insert_with(|| {
                let first = candidate[i];
                group_first.push(((first / nb) as u32, (first % nb) as u32));
                group_size.push(0);
                (group_first.len() - 1) as u32
            });
            row_group[i] = g;
            group_size[g as usize] += 1;
        }
        let group_base = group_first
            .iter()
            .map(|&(t, i)| trials[t as usize] * binned.neurons * nb + i as usize)
            .collect();
        CountRows {
            binned,
            trials: trials.to_vec(),
            kept,
            row_group,
            group_first,
            group_base,
            group_size,
        }
    }

    /// Rows of X.
    pub fn rows(&self) -> usize {
        self.row_group.len()
    }

    /// Columns of X, the intercept and the zero columns included.
    pub fn columns(&self) -> usize {
        self.binned.neurons + 1
    }

    pub fn zero_columns(&self) -> usize {
        self.binned.neurons - self.kept.len()
    }

    pub fn distinct_rows(&self) -> usize {
        self.group_first.len()
    }

    pub fn group_size(&self, g: usize) -> usize {
        self.group_size[g]
    }

    /// The group of row i.
    pub fn group_of(&self, i: usize) -> usize {
        self.row_group[i] as usize
    }

    /// The counts of kept neuron number `c` (an index into `kept`) in every group's first row.
    pub fn group_counts(&self, c: usize, out: &mut [u16]) {
        self.group_counts_in(c, 0, out);
    }

    /// [`Self::group_counts`] for groups `first..first + out.len()`.
    pub fn group_counts_in(&self, c: usize, first: usize, out: &mut [u16]) {
        let offset = self.kept[c] * self.binned.n_bins;
        let all = self.binned.all_counts();
        for (o, &base) in out.iter_mut().zip(&self.group_base[first..]) {
            *o = all[base + offset];
        }
    }

    /// The count of kept neuron number `c` in the first row of group g.
    pub fn count(&self, g: usize, c: usize) -> u16 {
        let (t, i) = self.group_first[g];
        self.binned.counts(self.trials[t as usize], self.kept[c])[i as usize]
    }

    /// Row g: (Σ of the targets of the rows in g) / √(rows in g), i.e. √c·ȳ_g (as
    /// `Reduced::targets`).
    pub fn targets(&self, ys: MatRef<'_, f64>) -> Mat<f64> {
        let mut sums = Mat::<f64>::zeros(self.distinct_rows(), ys.ncols());
        for t in 0..ys.ncols() {
            for (i, &g) in self.row_group.iter().enumerate() {
                sums[(g as usize, t)] += ys[(i, t)];
            }
        }
        for t in 0..ys.ncols() {
            for (g, &c) in self.group_size.iter().enumerate() {
                sums[(g, t)] /= (c as f64).sqrt();
            }
        }
        sums
    }

    /// Fitted values of rows `first..first + count` of X from those of the groups (value /
    /// √(rows in g), as `Reduced::expand`).
    pub fn expand(&self, grouped: MatRef<'_, f64>, first: usize, count: usize) -> Mat<f64> {
        Mat::from_fn(count, grouped.ncols(), |i, t| {
            let g = self.row_group[first + i] as usize;
            grouped[(g, t)] / (self.group_size[g] as f64).sqrt()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::features::design_matrix;
    use super::super::reduce::Reduced;
    use super::*;

    /// Counts with silent neurons, a silent trial, a trial that repeats another and bins that
    /// repeat within a trial.
    pub(crate) fn structured(trials: usize, neurons: usize, nb: usize, seed: u64) -> Binned {
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        let mut counts = vec![0u16; trials * neurons * nb];
        for t in 0..trials {
            for n in 0..neurons {
                for i in 0..nb {
                    let v = next() % 40;
                    let silent = n % 7 == 3 || t == 1;
                    counts[(t * neurons + n) * nb + i] =
                        if silent || v >= 11 { 0 } else { v as u16 };
                }
            }
        }
        // Trial 2 repeats trial 0; bins 5..9 of trial 0 repeat bin 4.
        for n in 0..neurons {
            for i in 0..nb {
                counts[(2 * neurons + n) * nb + i] = counts[n * nb + i];
            }
            for i in 5..9 {
                counts[n * nb + i] = counts[n * nb + 4];
                counts[(2 * neurons + n) * nb + i] = counts[n * nb + 4];
            }
        }
        Binned::from_counts(trials, neurons, nb, 10, counts).unwrap()
    }

    #[test]
    fn the_groups_and_zero_columns_are_those_of_the_dense_reduction() {
        let b = structured(4, 30, 20, 3);
        let trials = [0, 1, 2, 3];
        let rows = CountRows::new(&b, &trials);
        let x = design_matrix(&b, &trials);
        let dense = Reduced::of(x.as_ref());
        assert_eq!(rows.distinct_rows(), dense.distinct_rows());
        assert_eq!(rows.zero_columns(), dense.zero_columns);
        // Silent trial 1: one group of 20 rows; trial 2 repeats trial 0 (rows of 16 groups).
        assert_eq!(rows.distinct_rows(), 20 - 4 + 1 + 20);
        let ys = Mat::from_fn(80, 2, |i, t| (i * (t + 3)) as f64 * 0.01);
        assert_eq!(rows.targets(ys.as_ref()), dense.targets(ys.as_ref()));
        let grouped = rows.targets(ys.as_ref());
        let mine = rows.expand(grouped.as_ref(), 20, 40);
        let theirs = dense.expand(grouped.as_ref());
        assert_eq!(mine, theirs.as_ref().subrows(20, 40).to_owned());
        for g in 0..rows.distinct_rows() {
            for c in 0..rows.kept.len() {
                let i = (0..80).find(|&i| rows.group_of(i) == g).unwrap();
                assert_eq!(b.mean(rows.count(g, c)), x[(i, 1 + rows.kept[c])]);
            }
        }
    }
}
