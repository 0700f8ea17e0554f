//! The results in the paper's form: object, size, successes / trials, beside the published
//! column, with each rate's 95 % interval and the commonest failure reason.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::protocol::{TABLE1, wilson};
use super::trial::TrialRecord;

/// The table for `records` (any subset of the protocol: rows without trials are left out).
pub fn render(records: &[TrialRecord]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<22} {:>10}  {:>9}  {:>9}  {:>6}  {:>13}  commonest failure",
        "object", "size (cm)", "published", "measured", "rate", "95 % interval"
    );
    let (mut k_all, mut n_all) = (0u32, 0u32);
    for row in TABLE1 {
        let mine: Vec<&TrialRecord> = records.iter().filter(|r| r.object == row.object).collect();
        if mine.is_empty() {
            continue;
        }
        let n = u32::try_from(mine.len()).unwrap_or(u32::MAX);
        let k = u32::try_from(mine.iter().filter(|r| r.success).count()).unwrap_or(u32::MAX);
        k_all += k;
        n_all += n;
        let (lo, hi) = wilson(k, n);
        let [w, h, d] = row.size_cm;
        let _ = writeln!(
            out,
            "{:<22} {:>10}  {:>9}  {:>9}  {:>5.0}%  {:>5.0}-{:<5.0}%  {}",
            row.object,
            format!("{w}x{h}x{d}"),
            format!("{}/{}", row.successes, row.trials),
            format!("{k}/{n}"),
            100.0 * f64::from(k) / f64::from(n),
            100.0 * lo,
            100.0 * hi,
            commonest(&mine)
        );
    }
    let (lo, hi) = wilson(k_all, n_all);
    let checks: Vec<_> = records.iter().flat_map(|r| r.lift_checks.iter()).collect();
    let count = |said: bool, truth: bool| {
        checks
            .iter()
            .filter(|c| c.said_held == said && c.held == truth)
            .count()
    };
    let _ = writeln!(
        out,
        "lift checks against the truth: holds seen as holds {}/{}, drops seen as drops {}/{}",
        count(true, true),
        count(true, true) + count(false, true),
        count(false, false),
        count(false, false) + count(true, false)
    );
    let _ = write!(
        out,
        "{:<22} {:>10}  {:>9}  {:>9}  {:>5.0}%  {:>5.0}-{:<5.0}%",
        "total",
        "",
        "48/59",
        format!("{k_all}/{n_all}"),
        100.0 * f64::from(k_all) / f64::from(n_all.max(1)),
        100.0 * lo,
        100.0 * hi
    );
    out
}

/// The commonest failure reason of these trials, shortened to its node and first clause, with
/// its count; empty when none failed.
fn commonest(records: &[&TrialRecord]) -> String {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for r in records.iter().filter(|r| !r.success) {
        let reason = r.reason.as_deref().unwrap_or("no reason recorded");
        let short: String = reason
            .split([':', '('])
            .take(2)
            .collect::<Vec<_>>()
            .join(":");
        *counts.entry(short.trim().to_string()).or_default() += 1;
    }
    counts
        .into_iter()
        .max_by_key(|(_, c)| *c)
        .map(|(r, c)| format!("{c}x {r}"))
        .unwrap_or_default()
}
