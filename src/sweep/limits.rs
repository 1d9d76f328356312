//! Limits of a sweep's command line: the worker threads asked for, and a
//! shard that holds none of the grid.

/// The most worker threads a sweep starts: 4 per core, at most 256 (a
/// point is CPU-bound; more threads only take memory and, past the
/// system's limit, fail to start).
pub fn max_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (4 * cores).min(256)
}

/// `--threads N` capped at [`max_threads`]; `warn` is told when it is.
/// 0 (one per core) passes unchanged.
pub fn cap_threads(n: usize, warn: impl FnOnce(String)) -> usize {
    let max = max_threads();
    if n > max {
        warn(format!(
            "--threads {n} capped at {max} (4 per core, at most 256)"
        ));
        max
    } else {
        n
    }
}

/// The warning for a shard that holds no point of the grid (more shards
/// than chains), if it holds none.
pub fn empty_shard(shard: super::grid::Shard, chains: usize, points: usize) -> Option<String> {
    (shard.count > 1 && shard.index > chains).then(|| {
        format!(
            "shard {}/{} holds no points: the grid's {points} points form {chains} chains, dealt round-robin to {} shards, so shards {}..{} are empty",
            shard.index, shard.count, shard.count, chains + 1, shard.count
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::grid::Shard;

    #[test]
    fn threads_are_capped_with_a_message() {
        let mut said = None;
        let n = cap_threads(100_000, |m| said = Some(m));
        assert_eq!(n, max_threads());
        assert!((4..=256).contains(&n));
        assert!(said.unwrap().contains("--threads 100000 capped"));
        assert_eq!(cap_threads(0, |_| panic!("no warning for 0")), 0);
        assert_eq!(cap_threads(2, |_| panic!("no warning for 2")), 2);
    }

    #[test]
    fn an_empty_shard_is_named() {
        let s = Shard::parse("25/30").unwrap();
        let w = empty_shard(s, 24, 24).unwrap();
        assert!(
            w.contains("shard 25/30 holds no points") && w.contains("24 chains"),
            "{w}"
        );
        assert_eq!(empty_shard(Shard::parse("24/30").unwrap(), 24, 24), None);
        assert_eq!(empty_shard(Shard::ALL, 0, 0), None);
    }
}
