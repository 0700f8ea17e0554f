//! Test doubles: any node, picked by a path pattern, replaced by a scripted one, so a mission
//! tree can be run and tested without a robot.
//!
//! The replaced node is still validated as what it is (its kind, ports and data flow), only its
//! behaviour changes: each time it starts it runs for `delay_ms` (tree clock), writes the given
//! `outputs`, and returns the next status of `statuses` (the last one repeats).
//!
//! ```yaml
//! doubles:
//!   - match: "**/approach"          # path pattern: `*` within a segment, `**` any segments
//!     statuses: [failure, success]  # first run fails, later runs succeed
//!     delay_ms: 200
//!     outputs: { reached: true }
//! ```

use crate::blackboard::SlotId;
use crate::context::TickCtx;
use crate::diagnostics::{Diagnostic, Diagnostics, Location};
use crate::node::{Behavior, HaltResult, Node};
use crate::nodes::timer::Timer;
use crate::status::Status;
use crate::value::Value;
use crate::yaml::reader::{Arena, Kind, Yaml, read};
use crate::yaml::{Sources, node_to_json};
use std::path::Path;
use std::time::Duration;

/// One scripted replacement.
#[derive(Debug, Clone)]
pub struct Double {
    /// Path pattern (`**/approach`, `main/*/grasp`).
    pub pattern: String,
    /// Status of each run, in order; the last repeats. Empty: always Success.
    pub statuses: Vec<Status>,
    /// How long each run takes on the tree's clock.
    pub delay: Duration,
    /// Output ports to write when a run ends, as literals of the port's type.
    pub outputs: Vec<(String, serde_json::Value, Location)>,
    /// Where the double is written.
    pub location: Location,
}

impl Double {
    /// A double from code.
    pub fn new(pattern: &str, statuses: &[Status], delay: Duration) -> Double {
        Double {
            pattern: pattern.to_string(),
            statuses: statuses.to_vec(),
            delay,
            outputs: Vec::new(),
            location: Location {
                file: "<code>".into(),
                line: 1,
                column: 1,
            },
        }
    }

    /// Adds an output literal.
    pub fn output(mut self, port: &str, value: serde_json::Value) -> Double {
        let loc = self.location;
        self.outputs.push((port.to_string(), value, loc));
        self
    }

    /// Does the pattern match a node path?
    pub fn matches(&self, path: &str) -> bool {
        pattern_matches(&self.pattern, path)
    }
}

/// Reads a doubles file.
pub fn load_doubles(path: &Path) -> Result<Vec<Double>, Diagnostics> {
    let name = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => parse_doubles(&name, &text),
        Err(e) => Err(Diagnostics(vec![Diagnostic::new(
            Location {
                file: name.as_str().into(),
                line: 1,
                column: 1,
            },
            format!("cannot read `{name}`: {e}"),
        )])),
    }
}

/// Parses doubles YAML.
pub fn parse_doubles(name: &str, text: &str) -> Result<Vec<Double>, Diagnostics> {
    let mut sources = Sources::default();
    let src = sources.add(name);
    let mut diags = Diagnostics::default();
    let at = |y: &Yaml<'_>| sources.at(src, y.line, y.column);
    let arena = Arena::for_text(text.len());
    let root = read(text, &arena).map_err(|e| {
        Diagnostics(vec![Diagnostic::new(
            sources.at(src, e.line, e.column),
            format!("YAML syntax error: {}", e.message),
        )])
    })?;
    let Some(list) = root.get("doubles").and_then(Yaml::as_seq) else {
        return Err(Diagnostics(vec![
            Diagnostic::new(at(&root), "no `doubles:` list")
                .expected("`doubles: [ { match: \"**/node\", statuses: [success] } ]`"),
        ]));
    };
    let mut out = Vec::new();
    for item in list {
        let loc = at(item);
        let Some(map) = item.as_map() else {
            diags.push(
                Diagnostic::new(loc, "a double is a mapping").expected("`match:` and `statuses:`"),
            );
            continue;
        };
        let mut d = Double {
            pattern: String::new(),
            statuses: Vec::new(),
            delay: Duration::ZERO,
            outputs: Vec::new(),
            location: loc,
        };
        for (k, v) in map {
            let vloc = at(v);
            match k.as_str().unwrap_or_default() {
                "match" => match v.as_str() {
                    Some(s) => d.pattern = s.to_string(),
                    None => diags.push(Diagnostic::new(vloc, "`match` must be a path pattern")),
                },
                "statuses" => {
                    let items: Vec<&Yaml<'_>> = match &v.kind {
                        Kind::Seq(s) => s.iter().collect(),
                        _ => vec![v],
                    };
                    for s in items {
                        let sloc = at(s);
                        match s.as_str().and_then(Status::parse) {
                            Some(st) if st != Status::Idle => d.statuses.push(st),
                            _ => diags.push(
                                Diagnostic::new(sloc, "not a status")
                                    .expected("success, failure, running or skipped"),
                            ),
                        }
                    }
                }
                "delay_ms" => match v.as_str().and_then(|s| s.parse::<u64>().ok()) {
                    Some(ms) => d.delay = Duration::from_millis(ms),
                    None => diags.push(
                        Diagnostic::new(vloc, "`delay_ms` must be whole milliseconds")
                            .expected("a number like 200"),
                    ),
                },
                "outputs" => match v.as_map() {
                    Some(m) => {
                        for (port, val) in m {
                            let port = port.as_str().unwrap_or_default().to_string();
                            d.outputs.push((port, node_to_json(val), at(val)));
                        }
                    }
                    None => diags.push(Diagnostic::new(vloc, "`outputs` must map ports to values")),
                },
                other => diags.push(
                    Diagnostic::new(at(k), format!("unknown key `{other}`"))
                        .expected("`match`, `statuses`, `delay_ms` or `outputs`")
                        .suggest(crate::diagnostics::did_you_mean(
                            other,
                            ["match", "statuses", "delay_ms", "outputs"],
                        )),
                ),
            }
        }
        if d.pattern.is_empty() {
            diags.push(Diagnostic::new(loc, "double without `match`").expected("a path pattern"));
        }
        out.push(d);
    }
    if diags.is_empty() {
        Ok(out)
    } else {
        Err(diags)
    }
}

/// Glob over path segments: `*` and `?` within a segment, `**` for any number of segments. A
/// segment `2:approach` also matches the pattern `approach`. A pattern without `/` matches the
/// last segment anywhere.
pub fn pattern_matches(pattern: &str, path: &str) -> bool {
    let segs: Vec<&str> = path.split('/').collect();
    if !pattern.contains('/') {
        return segs.last().is_some_and(|s| segment_matches(pattern, s));
    }
    let pats: Vec<&str> = pattern.split('/').collect();
    match_from(&pats, &segs)
}

fn match_from(pats: &[&str], segs: &[&str]) -> bool {
    match pats.split_first() {
        None => segs.is_empty(),
        Some((&"**", rest)) => (0..=segs.len()).any(|i| match_from(rest, &segs[i..])),
        Some((p, rest)) => match segs.split_first() {
            Some((s, srest)) => segment_matches(p, s) && match_from(rest, srest),
            None => false,
        },
    }
}

fn segment_matches(pattern: &str, segment: &str) -> bool {
    if glob(pattern.as_bytes(), segment.as_bytes()) {
        return true;
    }
    match segment.split_once(':') {
        Some((idx, rest)) if idx.bytes().all(|b| b.is_ascii_digit()) => {
            glob(pattern.as_bytes(), rest.as_bytes())
        }
        _ => false,
    }
}

fn glob(p: &[u8], s: &[u8]) -> bool {
    match (p.first(), s.first()) {
        (None, None) => true,
        (Some(b'*'), _) => glob(&p[1..], s) || (!s.is_empty() && glob(p, &s[1..])),
        (Some(b'?'), Some(_)) => glob(&p[1..], &s[1..]),
        (Some(a), Some(b)) if a == b => glob(&p[1..], &s[1..]),
        _ => false,
    }
}

/// The behaviour that replaces a matched node.
pub(crate) struct Scripted {
    pub statuses: Vec<Status>,
    pub delay: Duration,
    pub outputs: Vec<(SlotId, Box<dyn Value>)>,
    pub runs: usize,
    pub timer: Timer,
}

impl Behavior for Scripted {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> Status {
        if !self.timer.is_armed() {
            self.timer.arm(ctx, self.delay);
        }
        if !self.timer.expired(ctx) {
            return Status::Running;
        }
        self.timer.disarm();
        let status = match self.statuses.as_slice() {
            [] => Status::Success,
            s => s[self.runs.min(s.len() - 1)],
        };
        if status == Status::Running {
            // A scripted Running holds the node running for one more delay.
            self.runs += 1;
            self.timer
                .arm(ctx, self.delay.max(Duration::from_millis(1)));
            return Status::Running;
        }
        self.runs += 1;
        for (slot, v) in &self.outputs {
            ctx.set_slot(*slot, v.clone_box());
        }
        status
    }

    fn halt(&mut self, _ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> HaltResult {
        self.timer.disarm();
        HaltResult::Done
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_patterns() {
        let p = "main/Sequence/2:Fallback/0:approach";
        assert!(pattern_matches("**/approach", p));
        assert!(pattern_matches("approach", p));
        assert!(pattern_matches("main/*/Fallback/*", p));
        assert!(pattern_matches("main/**", p));
        assert!(pattern_matches("**/2:Fallback/**", p));
        assert!(!pattern_matches("**/Fallback", p));
        assert!(!pattern_matches("main/approach", p));
        assert!(pattern_matches("ap*ch", p));
    }

    #[test]
    fn parses_doubles_and_reports_every_mistake() {
        let ok = parse_doubles(
            "d.yaml",
            "doubles:\n  - match: \"**/approach\"\n    statuses: [failure, success]\n    delay_ms: 20\n",
        )
        .unwrap();
        assert_eq!(ok[0].statuses, vec![Status::Failure, Status::Success]);
        assert_eq!(ok[0].delay, Duration::from_millis(20));
        let err = parse_doubles(
            "d.yaml",
            "doubles:\n  - match: x\n    statuses: [sucess]\n    delay: 3\n",
        )
        .unwrap_err();
        let text = err.to_string();
        assert!(text.contains("d.yaml:3:16: not a status"), "{text}");
        assert!(text.contains("d.yaml:4:5: unknown key `delay`"), "{text}");
        assert!(text.contains("did you mean `delay_ms`?"), "{text}");
    }
}
