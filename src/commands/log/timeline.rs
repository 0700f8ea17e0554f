//! `rosie log timeline` and `rosie log tree --at`: the tree's decisions in time order, and its
//! statuses at one moment.

use super::tree_log::{Event, TreeLog};

/// A JSON value on one line, cut to `max` characters.
pub fn short(v: &serde_json::Value, max: usize) -> String {
    let s = v.to_string();
    if s.chars().count() <= max {
        s
    } else {
        let cut: String = s.chars().take(max).collect();
        format!("{cut}...")
    }
}

/// The timeline, one line per event: `time  mark  what`. Failures are marked `FAIL`, errors
/// `ERROR`; writes show the value where it changed.
pub fn render(log: &TreeLog, from: f64, to: f64, lines: bool) -> String {
    let mut out = String::new();
    let mut last_value: std::collections::HashMap<&str, &serde_json::Value> = Default::default();
    for (t, e) in &log.events {
        if *t < from || *t > to {
            continue;
        }
        let line = match e {
            Event::Transition { node, from, to } => {
                let mark = if to == "failure" { "FAIL " } else { "     " };
                format!("{mark} {}  {from} -> {to}", log.path(*node))
            }
            Event::Write { key, by, value } => {
                if last_value.get(key.as_str()) == Some(&value) {
                    continue;
                }
                last_value.insert(key, value);
                format!(
                    "      {key} = {}{}",
                    short(value, 160),
                    by.as_ref()
                        .map(|b| format!("  (by {b})"))
                        .unwrap_or_default()
                )
            }
            Event::Notice { path, message } => format!("ERROR {path}: {message}"),
            Event::Line { level, message } => {
                if !lines {
                    continue;
                }
                format!("      [{level}] {message}")
            }
            Event::Touch => "TOUCH the finger watch latched a touch".to_string(),
        };
        out.push_str(&format!("{t:>9.3}s  {line}\n"));
    }
    if let Some(o) = &log.outcome {
        out.push_str(&format!("outcome: {o}\n"));
    }
    if let Some(s) = &log.stopped {
        out.push_str(&format!("(the file stops early: {s})\n"));
    }
    out
}

/// The tree, indented, with each node's status at `at` (s).
pub fn tree_at(log: &TreeLog, at: f64) -> String {
    let statuses = log.statuses_at(at);
    let mut depth = vec![0usize; log.nodes.len()];
    let mut out = format!("at {at:.3} s:\n");
    for (i, n) in log.nodes.iter().enumerate() {
        // Pre-order ids: a parent comes before its children.
        depth[i] = n
            .parent
            .and_then(|p| depth.get(p).map(|d| d + 1))
            .unwrap_or(0);
        let name = n.path.rsplit('/').next().unwrap_or(&n.path);
        out.push_str(&format!(
            "{:indent$}{name} ({})  {}\n",
            "",
            n.kind,
            statuses[i],
            indent = 2 * depth[i]
        ));
    }
    out
}
