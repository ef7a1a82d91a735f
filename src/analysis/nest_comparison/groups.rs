//! The Fig. 3B group rates: per-neuron rates averaged over non-overlapping square groups of the E
//! grid, ordered row-major (group index = (side / g)·(r div g) + (c div g); 6·(r div 10) + (c div
//! 10) in the paper), then normalised to sum 1 (docs/model.md §8).

use anyhow::{ensure, Result};

/// Mean of `neuron_rates` (E ids 60·r + c on a `side`² grid) over each `group`×`group` block.
pub fn group_means(neuron_rates: &[f64], side: usize, group: usize) -> Result<Vec<f64>> {
    ensure!(
        neuron_rates.len() == side * side,
        "group rates: {} neuron rates for a {side}x{side} grid",
        neuron_rates.len()
    );
    ensure!(
        group >= 1 && side.is_multiple_of(group),
        "group rates: group size {group} must divide the grid side {side}"
    );
    let per_side = side / group;
    let mut sums = vec![0.0; per_side * per_side];
    // Row-major accumulation: every group sums its neurons in id order, whatever the thread count.
    for (id, &rate) in neuron_rates.iter().enumerate() {
        let (r, c) = (id / side, id % side);
        sums[per_side * (r / group) + c / group] += rate;
    }
    let size = (group * group) as f64;
    Ok(sums.iter().map(|s| s / size).collect())
}

/// `x / sum(x)`; all NaN if the sum is 0 (a silent simulation has no distribution to compare).
pub fn normalised(x: &[f64]) -> Vec<f64> {
    let total: f64 = x.iter().sum();
    x.iter()
        .map(|v| if total == 0.0 { f64::NAN } else { v / total })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_are_row_major_blocks() {
        // 4x4 grid, 2x2 groups: neuron rate = its id, so group means are known by hand.
        let rates: Vec<f64> = (0..16).map(|i| i as f64).collect();
        let g = group_means(&rates, 4, 2).unwrap();
        // Group 0 = ids 0, 1, 4, 5; group 1 = 2, 3, 6, 7; group 2 = 8, 9, 12, 13; group 3 = 10, 11, 14, 15.
        assert_eq!(g, vec![2.5, 4.5, 10.5, 12.5]);
        let n = normalised(&g);
        assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert_eq!(n[0], 2.5 / 30.0);
        assert!(normalised(&[0.0, 0.0]).iter().all(|v| v.is_nan()));
    }

    #[test]
    fn paper_grid_has_36_groups_indexed_6r_plus_c() {
        // One active neuron at (r, c) = (37, 52) lands in group 6·3 + 5 = 23 only.
        let mut rates = vec![0.0; 3600];
        rates[60 * 37 + 52] = 1.0;
        let g = group_means(&rates, 60, 10).unwrap();
        assert_eq!(g.len(), 36);
        assert_eq!(g.iter().position(|&v| v > 0.0), Some(23));
        assert_eq!(g[23], 0.01);
        assert!(group_means(&rates, 60, 7).is_err());
        assert!(group_means(&rates[..100], 60, 10).is_err());
    }
}
