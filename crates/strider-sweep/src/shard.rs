//! Shards: cell `i` of a map belongs to shard `K/N` when `i mod N == K`, so each of `N`
//! machines (or Slurm array tasks) runs every `N`-th cell and the shards' costs even out
//! across the grid's axes.

use serde::{Deserialize, Serialize};

use crate::SweepError;

/// Shard `index` of `count` (written `K/N`): the cells `i` with `i mod N == K`.
/// [`Shard::WHOLE`] (`0/1`) is the whole map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Shard {
    /// `K`, from 0.
    pub index: usize,
    /// `N`, at least 1.
    pub count: usize,
}

impl Shard {
    /// The whole map, `0/1`.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// The largest shard count: beyond it a shard holds too few cells to pay for a job.
    pub const MAX_COUNT: usize = 10_000;

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, SweepError> {
        let bad = |why: &str| SweepError::BadShard {
            given: format!("{index}/{count}"),
            why: why.into(),
            max: Self::MAX_COUNT,
        };
        if count == 0 || count > Self::MAX_COUNT {
            return Err(bad("N out of range"));
        }
        if index >= count {
            return Err(bad("K must be below N"));
        }
        Ok(Shard { index, count })
    }

    /// The shard of `count` that runs `cell`.
    pub fn of_cell(cell: usize, count: usize) -> Shard {
        Shard {
            index: cell % count,
            count,
        }
    }

    /// Whether this shard runs `cell`.
    pub fn owns(&self, cell: usize) -> bool {
        cell % self.count == self.index
    }

    /// The cells of a `total`-cell map this shard runs, in index order.
    pub fn cells(&self, total: usize) -> impl Iterator<Item = usize> {
        (self.index..total).step_by(self.count)
    }

    /// How many of a `total`-cell map's cells this shard runs.
    pub fn len(&self, total: usize) -> usize {
        total.saturating_sub(self.index).div_ceil(self.count)
    }

    /// Whether the shard runs no cell of a `total`-cell map.
    pub fn is_empty(&self, total: usize) -> bool {
        self.len(total) == 0
    }

    /// Whether this is the whole map.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl std::str::FromStr for Shard {
    type Err = SweepError;

    fn from_str(s: &str) -> Result<Shard, SweepError> {
        let bad = |why: &str| SweepError::BadShard {
            given: s.to_string(),
            why: why.into(),
            max: Self::MAX_COUNT,
        };
        let (k, n) = s.split_once('/').ok_or_else(|| bad("no '/'"))?;
        let k: usize = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        let n: usize = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        Shard::new(k, n).map_err(|_| {
            bad(if n == 0 || n > Self::MAX_COUNT {
                "N out of range"
            } else {
                "K must be below N"
            })
        })
    }
}

impl TryFrom<String> for Shard {
    type Error = SweepError;
    fn try_from(s: String) -> Result<Shard, SweepError> {
        s.parse()
    }
}

impl From<Shard> for String {
    fn from(s: Shard) -> String {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_cells() {
        for total in [0, 1, 7, 100] {
            for n in 1..6 {
                let mut seen = vec![0; total];
                for k in 0..n {
                    let s = Shard::new(k, n).unwrap();
                    let cells: Vec<usize> = s.cells(total).collect();
                    assert_eq!(cells.len(), s.len(total));
                    for c in cells {
                        assert!(s.owns(c));
                        assert_eq!(Shard::of_cell(c, n), s);
                        seen[c] += 1;
                    }
                }
                assert!(seen.iter().all(|&c| c == 1), "total {total}, n {n}");
            }
        }
    }

    #[test]
    fn shards_parse_and_refuse_bad_values() {
        assert_eq!("2/4".parse::<Shard>().unwrap(), Shard::new(2, 4).unwrap());
        assert_eq!(Shard::new(3, 8).unwrap().to_string(), "3/8");
        for bad in ["4/4", "0/0", "1", "a/3", "-1/3", "0/10001"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.to_string().contains(bad), "{e}");
            assert!(e.is_bad_input());
        }
    }
}
