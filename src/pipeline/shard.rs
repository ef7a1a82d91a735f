//! `--shard I/N`: a deterministic partition of a sweep's chains.
//!
//! A sweep's units — one per (seed, point), each holding the chains of every network — are
//! ordered seed-major and cut into N contiguous runs of nearly equal length. A shard computes
//! everything its units need, so it never waits on another shard; units of one seed (which share
//! that seed's random network and, for axes the network stage does not read, its connectivity)
//! mostly land in the same shard. Where a seed straddles two shards, both may compute a shared
//! stage; the cache keeps the first commit. The union of all shards is exactly the local run.

use std::ops::Range;

use anyhow::{bail, Result};

/// A shard `index` of `count` (0-based), as in `--shard 3/8`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub fn parse(s: &str) -> Result<Shard> {
        let Some((i, n)) = s.split_once('/') else {
            bail!("--shard expects I/N (e.g. 0/4, the first of four shards), got `{s}`");
        };
        let (Ok(index), Ok(count)) = (i.trim().parse::<usize>(), n.trim().parse::<usize>()) else {
            bail!("--shard expects two whole numbers I/N, got `{s}`");
        };
        if count == 0 || index >= count {
            bail!("--shard {s}: I must be in 0..N and N at least 1 (Slurm array ids start at 0)");
        }
        Ok(Shard { index, count })
    }

    /// The units of this shard among `units`.
    pub fn range(self, units: usize) -> Range<usize> {
        (units * self.index / self.count)..(units * (self.index + 1) / self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_every_unit_once_in_order() {
        for units in [0, 1, 7, 40] {
            for count in 1..=9 {
                let mut covered = Vec::new();
                for index in 0..count {
                    covered.extend(Shard { index, count }.range(units));
                }
                assert_eq!(
                    covered,
                    (0..units).collect::<Vec<_>>(),
                    "{units} units, {count} shards"
                );
            }
        }
    }

    #[test]
    fn bad_shards_are_named() {
        assert!(Shard::parse("3/3").is_err());
        assert!(Shard::parse("1").is_err());
        assert!(Shard::parse("a/2").is_err());
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
    }
}
