//! The account `rosie run` prints when a mission ends: for each kind of action the tree ran, how
//! often it ran, how often it failed and why (the first distinct reasons), and the outcome, so a
//! person sees at a glance that the first approach touched the cup and the second grasp held,
//! without reading the log. The skills' own log lines say what was seen and chosen as it
//! happened.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use rosie_executive::{Category, Notice, Observer, Status, Transition};

/// Distinct failure reasons kept per kind.
const REASONS: usize = 3;

/// Counts per kind of action.
#[derive(Debug, Default, Clone)]
struct KindCount {
    runs: usize,
    failed: usize,
    reasons: Vec<String>,
}

#[derive(Debug, Default)]
struct State {
    /// In the order each kind first ran.
    order: Vec<&'static str>,
    kinds: BTreeMap<&'static str, KindCount>,
    outcome: Option<(Duration, Status)>,
}

/// The observer half, attached to the tree, and the handle that prints.
#[derive(Clone, Default)]
pub struct Account {
    state: Arc<Mutex<State>>,
}

impl Account {
    /// The observer to attach.
    pub fn observer(&self) -> Box<dyn Observer> {
        Box::new(self.clone())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The account as text, one line per kind of action.
    pub fn render(&self) -> String {
        let s = self.lock();
        let mut out = String::new();
        for kind in &s.order {
            let c = &s.kinds[kind];
            let _ = write!(out, "  {kind:<20} {} run(s)", c.runs);
            if c.failed > 0 {
                let _ = write!(out, ", {} failed", c.failed);
            }
            out.push('\n');
            for r in &c.reasons {
                let _ = writeln!(out, "      - {r}");
            }
        }
        if let Some((t, status)) = s.outcome {
            let _ = writeln!(
                out,
                "  outcome: {status} after {:.1} s of robot time",
                t.as_secs_f64()
            );
        }
        out
    }
}

impl Observer for Account {
    fn on_transition(&mut self, t: &Transition<'_>) {
        if t.node.category != Category::Action {
            return;
        }
        let mut s = self.lock();
        if !s.kinds.contains_key(t.node.kind) {
            s.order.push(t.node.kind);
        }
        let c = s.kinds.entry(t.node.kind).or_default();
        // A run starts when an action leaves Idle (Running, or done within the tick).
        if t.from == Status::Idle && t.to != Status::Idle {
            c.runs += 1;
        }
        if t.to == Status::Failure {
            c.failed += 1;
        }
    }

    fn on_notice(&mut self, n: &Notice<'_>) {
        let (node, message) = match n {
            Notice::NodeError { node, message, .. } => (*node, message.clone()),
            Notice::HaltTimeout { node, bound, .. } => (
                *node,
                format!("its cleanup took longer than {:.1} s", bound.as_secs_f64()),
            ),
        };
        if node.category != Category::Action {
            return;
        }
        let mut s = self.lock();
        if !s.kinds.contains_key(node.kind) {
            s.order.push(node.kind);
        }
        let c = s.kinds.entry(node.kind).or_default();
        if c.reasons.len() < REASONS && !c.reasons.contains(&message) {
            c.reasons.push(message);
        }
    }

    fn on_finish(&mut self, time: Duration, status: Status) {
        self.lock().outcome = Some((time, status));
    }
}
