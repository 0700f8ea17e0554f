//! The results in the paper's form: object, size, successes / trials, beside the published
//! column, with each rate's 95 % interval and the commonest failure reason.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use super::protocol::{TABLE1, wilson};
use super::trial::TrialRecord;

/// The tables for `records`: Table I's rows, and the clutter and transport summaries, for
/// whichever the records hold.
pub fn render(records: &[TrialRecord]) -> String {
    let (table1, rest): (Vec<TrialRecord>, Vec<TrialRecord>) = records
        .iter()
        .cloned()
        .partition(|r| r.object != "clutter" && r.object != "transport");
    let mut out = String::new();
    if !table1.is_empty() {
        out.push_str(&render_table1(&table1));
    }
    let clutter: Vec<&TrialRecord> = rest.iter().filter(|r| r.object == "clutter").collect();
    if !clutter.is_empty() {
        let present: u32 = clutter.iter().map(|r| r.present).sum();
        let removed: u32 = clutter.iter().map(|r| r.removed).sum();
        let cleared = u32::try_from(clutter.iter().filter(|r| r.success).count()).unwrap_or(0);
        let n = u32::try_from(clutter.len()).unwrap_or(0);
        let (lo, hi) = wilson(removed, present);
        let (clo, chi) = wilson(cleared, n);
        let _ = writeln!(
            out,
            "clutter: {removed}/{present} objects removed ({:.0} %, 95 % interval {:.0}-{:.0} % if objects were independent), {cleared}/{n} tables cleared ({:.0}-{:.0} %)",
            100.0 * f64::from(removed) / f64::from(present.max(1)),
            100.0 * lo,
            100.0 * hi,
            100.0 * clo,
            100.0 * chi
        );
        let _ = writeln!(out, "  commonest failure: {}", commonest(&clutter));
    }
    let transport: Vec<&TrialRecord> = rest.iter().filter(|r| r.object == "transport").collect();
    if !transport.is_empty() {
        let n = u32::try_from(transport.len()).unwrap_or(0);
        let ok = u32::try_from(transport.iter().filter(|r| r.success).count()).unwrap_or(0);
        let clean =
            u32::try_from(transport.iter().filter(|r| r.collisions == 0).count()).unwrap_or(0);
        let (lo, hi) = wilson(ok, n);
        let _ = writeln!(
            out,
            "transport: {ok}/{n} placed without a collision ({:.0} %, 95 % interval {:.0}-{:.0} %); {clean}/{n} without any collision",
            100.0 * f64::from(ok) / f64::from(n.max(1)),
            100.0 * lo,
            100.0 * hi
        );
        let _ = writeln!(out, "  commonest failure: {}", commonest(&transport));
    }
    out.trim_end().to_string()
}

/// Table I in the paper's form.
fn render_table1(records: &[TrialRecord]) -> String {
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
    out.push('\n');
    out
}

/// A failure reason without its numbers, to count alike ones together:
/// `Pinch: Pinch: the fingers closed on nothing (...)` -> `Pinch: the fingers closed on nothing`
/// (the node, and its message up to the first parenthesis or comma, each number a `#`).
fn shorten(reason: &str) -> String {
    let (node, message) = match reason.split_once(": ") {
        Some((node, message)) => (
            Some(node),
            message
                .strip_prefix(node)
                .and_then(|m| m.strip_prefix(": "))
                .unwrap_or(message),
        ),
        None => (None, reason),
    };
    let message = message.split(['(', ',']).next().unwrap_or_default();
    let words: Vec<&str> = message
        .split_whitespace()
        .map(|w| {
            if w.chars().any(|c| c.is_ascii_digit()) {
                "#"
            } else {
                w
            }
        })
        .collect();
    match node {
        Some(node) => format!("{node}: {}", words.join(" ")),
        None => words.join(" "),
    }
}

/// The commonest failure reason of these trials, shortened to its node and first clause, with
/// its count; empty when none failed.
fn commonest(records: &[&TrialRecord]) -> String {
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for r in records.iter().filter(|r| !r.success) {
        let reason = r.reason.as_deref().unwrap_or("no reason recorded");
        let short = shorten(reason);
        *counts.entry(short).or_default() += 1;
    }
    counts
        .into_iter()
        .max_by_key(|(_, c)| *c)
        .map(|(r, c)| format!("{c}x {r}"))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reasons_are_counted_without_their_numbers() {
        assert_eq!(
            shorten("Pinch: Pinch: the fingers closed on nothing (stopped on something: none)"),
            "Pinch: the fingers closed on nothing"
        );
        assert_eq!(
            shorten(
                "Approach: Approach to the grasp pose: the thumb finger touched something at (0.1, 0.2, 0.8) m"
            ),
            "Approach: Approach to the grasp pose: the thumb finger touched something at"
        );
        assert_eq!(shorten("held 3.2 s, under the protocol's 10 s"), "held # s");
    }
}
