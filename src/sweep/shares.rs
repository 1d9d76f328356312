//! `shares.csv`: the phases of an ensemble. A sweep whose `[sweep]` table
//! names `ensemble` axes (perturbations of a run: the start, the step, ...)
//! groups its runs by every other axis and the quasi-static branch; each
//! group is one ensemble, and each row gives one phase's share of it:
//! `<the other axes>, branch, members, phase, count, share`. A run that
//! diverged or failed counts as the phase `diverged` / `failed`. Groups in
//! grid order, phases by name.

use super::grid::Grid;
use super::{PointResult, Status};
use crate::sink::csv::csv_field;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// An ensemble: its first position in grid order and its phases' counts.
type Group = (usize, BTreeMap<String, usize>);

/// The phase a run counts as.
fn phase(r: &PointResult) -> String {
    match (&r.status, &r.metrics) {
        (Status::Completed, Some(m)) => m.label.clone(),
        (s, _) => s.name().to_string(),
    }
}

/// The text of `shares.csv`, or `None` when the sweep names no ensemble axis.
pub fn shares_csv(grid: &Grid, results: &[PointResult]) -> Option<String> {
    let spec = &grid.spec;
    if spec.ensemble.is_empty() {
        return None;
    }
    let kept = spec.non_ensemble_axes();
    // Group key (the kept axes' values and the branch, as text) -> the
    // group's position in grid order and its phase counts.
    let mut groups: BTreeMap<Vec<String>, Group> = BTreeMap::new();
    for r in results {
        let mut key: Vec<String> = kept.iter().map(|&i| r.values[i].to_string()).collect();
        key.push(r.branch.name().to_string());
        let n = groups.len();
        let g = groups.entry(key).or_insert((n, BTreeMap::new()));
        *g.1.entry(phase(r)).or_insert(0) += 1;
    }
    let mut ordered: Vec<(&Vec<String>, &Group)> = groups.iter().collect();
    ordered.sort_by_key(|(_, (first, _))| *first);
    let mut s = String::new();
    for &i in &kept {
        s.push_str(&csv_field(&spec.axes[i].key));
        s.push(',');
    }
    s.push_str("branch,members,phase,count,share\n");
    for (key, (_, counts)) in ordered {
        let members: usize = counts.values().sum();
        for (phase, &count) in counts {
            for v in key {
                s.push_str(&csv_field(v));
                s.push(',');
            }
            let share = count as f64 / members as f64;
            let _ = writeln!(s, "{members},{},{count},{share}", csv_field(phase));
        }
    }
    Some(s)
}
