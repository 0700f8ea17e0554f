//! `rosie log explain`: why a run failed, from its log alone. The chain from the root's failure
//! down to the leaf that caused it (at each level the child that failed last before its parent
//! did), the leaf's error, the blackboard values its ports name as they were then, its earlier
//! failures, and the touches and log lines just before.

use super::timeline::short;
use super::tree_log::{Event, TreeLog};

/// How far back "just before" reaches (s).
const BEFORE: f64 = 3.0;

/// The last time `node` went to failure at or before `at`.
fn failed_at(log: &TreeLog, node: usize, at: f64) -> Option<f64> {
    log.events
        .iter()
        .filter(|(t, e)| {
            *t <= at + 1e-9
                && matches!(e, Event::Transition { node: n, to, .. } if *n == node && to == "failure")
        })
        .map(|(t, _)| *t)
        .next_back()
}

/// The `{key}` names a node's ports refer to.
fn keys_in(ports: &str) -> Vec<&str> {
    let mut keys = Vec::new();
    let mut rest = ports;
    while let Some(a) = rest.find('{') {
        let Some(b) = rest[a..].find('}') else { break };
        let key = rest[a + 1..a + b].trim();
        if !key.is_empty() && !keys.contains(&key) {
            keys.push(key);
        }
        rest = &rest[a + b + 1..];
    }
    keys
}

/// The explanation, or why there is none to give.
pub fn explain(log: &TreeLog) -> String {
    let mut out = String::new();
    let end = log.events.last().map_or(0.0, |(t, _)| *t);
    let Some(mut at) = failed_at(log, 0, end) else {
        let outcome = log
            .outcome
            .as_deref()
            .unwrap_or("not recorded (the run did not finish)");
        out.push_str(&format!(
            "the root did not fail: its outcome is {outcome}\n"
        ));
        let failures: Vec<String> = log
            .events
            .iter()
            .filter_map(|(t, e)| match e {
                Event::Notice { path, message } => Some(format!("  {t:>9.3}s  {path}: {message}")),
                _ => None,
            })
            .collect();
        if !failures.is_empty() {
            out.push_str("failures along the way:\n");
            out.push_str(&failures.join("\n"));
            out.push('\n');
        }
        return out;
    };
    // Down the chain.
    let mut node = 0usize;
    let mut chain = vec![(node, at)];
    loop {
        // Ids are pre-order, so a child's id is greater than its parent's: the walk goes down
        // and ends, whatever parents a corrupt structure names.
        let child = log
            .nodes
            .iter()
            .enumerate()
            .filter(|(i, n)| *i > node && n.parent == Some(node))
            .filter_map(|(i, _)| failed_at(log, i, at).map(|t| (i, t)))
            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
        match child {
            Some((c, t)) => {
                node = c;
                at = t;
                chain.push((c, t));
            }
            None => break,
        }
    }
    let leaf = &log.nodes[node];
    out.push_str(&format!(
        "{} ({}) failed at {at:.3} s\n",
        leaf.path, leaf.kind
    ));
    // The leaf's own error, the last one at or before its failure.
    let error = log.events.iter().rev().find_map(|(t, e)| match e {
        Event::Notice { path, message } if *path == leaf.path && *t <= at + 1e-9 => {
            Some(message.clone())
        }
        _ => None,
    });
    match error {
        Some(m) => out.push_str(&format!("  because: {m}\n")),
        None => out.push_str(
            "  (it reported no error of its own: a condition, a decorator's limit or a halt)\n",
        ),
    }
    let earlier = log
        .events
        .iter()
        .filter(|(t, e)| {
            *t < at - 1e-9
                && matches!(e, Event::Transition { node: n, to, .. } if *n == node && to == "failure")
        })
        .count();
    if earlier > 0 {
        out.push_str(&format!(
            "  it had failed {earlier} time(s) before in this run\n"
        ));
    }
    // The values its ports name, as they were when it failed.
    let keys = keys_in(&leaf.ports);
    if !keys.is_empty() {
        out.push_str("  what it read and wrote (the blackboard then):\n");
        for key in keys {
            let value = log.events.iter().rev().find_map(|(t, e)| match e {
                Event::Write { key: k, value, .. }
                    if *t <= at + 1e-9 && k.rsplit(':').next() == Some(key) =>
                {
                    Some((*t, value))
                }
                _ => None,
            });
            match value {
                Some((t, v)) => out.push_str(&format!(
                    "    {key} = {} (written at {t:.3} s)\n",
                    short(v, 240)
                )),
                None => out.push_str(&format!("    {key}: never written before\n")),
            }
        }
    }
    // What the sensors and the skills said just before.
    let around: Vec<String> = log
        .events
        .iter()
        .filter(|(t, _)| *t >= at - BEFORE && *t <= at + 1e-9)
        .filter_map(|(t, e)| match e {
            Event::Touch => Some(format!("    {t:>9.3}s  a finger felt a touch")),
            Event::Line { level, message } if *level != "debug" => {
                Some(format!("    {t:>9.3}s  [{level}] {message}"))
            }
            _ => None,
        })
        .collect();
    if !around.is_empty() {
        out.push_str(&format!("  in the {BEFORE:.0} s before:\n"));
        out.push_str(&around.join("\n"));
        out.push('\n');
    }
    out.push_str("the chain, from the root down:\n");
    for (n, t) in &chain {
        out.push_str(&format!(
            "  {:>9.3}s  {} ({})\n",
            t, log.nodes[*n].path, log.nodes[*n].kind
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::keys_in;

    #[test]
    fn port_keys() {
        assert_eq!(
            keys_in("goal={grasp} view={ view } force=10 x={grasp}"),
            vec!["grasp", "view"]
        );
        assert!(keys_in("msec=100").is_empty());
        assert!(keys_in("broken={oops").is_empty());
    }
}
