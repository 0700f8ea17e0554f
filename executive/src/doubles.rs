//! Test doubles: any node, picked by a path pattern, replaced by a scripted one, so a mission
//! tree can be run and tested without a robot.
//!
//! The replaced node is still validated as what it is (its kind, ports and data flow), only its
//! behaviour changes: each time it starts it runs for `delay_ms` (tree clock), writes the given
//! `outputs`, and returns the next status of `statuses` (the last one repeats). Halted while it
//! runs, it takes `halt_ms` (tree clock) to finish its halt, as an action stopping an arm would,
//! so the halt paths of a tree (a `Parallel` that completes, a `Timeout`, Ctrl-C) can be tested
//! with a cleanup that really takes time.
//!
//! ```yaml
//! doubles:
//!   - match: "**/approach"          # path pattern: `*` within a segment, `**` any segments
//!     statuses: [failure, success]  # first run fails, later runs succeed
//!     delay_ms: 200
//!     halt_ms: 50                   # a halt's cleanup takes 50 ms
//!     outputs: { reached: true }
//! ```
//!
//! A double logs (at DEBUG, target `rosie_executive::doubles`) when a run starts, when it is
//! halted and when its cleanup finished, so a test can watch a run from outside.
//!
//! Patterns are matched in time bounded by the pattern's length times the path's
//! ([`pattern_matches`]): doubles files are written by hand, but a pattern like `*a*a*a*a*c`
//! made the former backtracking matcher take seconds on one long node name.

use crate::blackboard::SlotId;
use crate::context::{PendingHalt, TickCtx};
use crate::diagnostics::{Diagnostic, Diagnostics, Location};
use crate::node::{Behavior, HaltResult, Node};
use crate::nodes::timer::Timer;
use crate::status::Status;
use crate::value::Value;
use crate::yaml::{Arena, Kind, Sources, Yaml, YamlLimits, YamlValue};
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
    /// How long the cleanup after a halt while running takes on the tree's clock (`halt_ms`):
    /// the halt is pending this long, as an async action's cleanup would be, and the runner
    /// waits for it. Zero: the halt is immediate.
    pub halt: Duration,
    /// Output ports to write when a run ends, as literals of the port's type.
    pub outputs: Vec<(String, YamlValue, Location)>,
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
            halt: Duration::ZERO,
            outputs: Vec::new(),
            location: Location {
                file: "<code>".into(),
                line: 1,
                column: 1,
            },
        }
    }

    /// Makes a halt while running take `cleanup` on the tree's clock (`halt_ms`).
    pub fn halt_time(mut self, cleanup: Duration) -> Double {
        self.halt = cleanup;
        self
    }

    /// Adds an output literal.
    pub fn output(mut self, port: &str, value: serde_json::Value) -> Double {
        let loc = self.location;
        self.outputs
            .push((port.to_string(), YamlValue::from_json(&value), loc));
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
    match rosie_yaml::read_file(path, YamlLimits::default().max_file_bytes) {
        Ok(text) => parse_doubles(&name, &text),
        Err(e) => Err(Diagnostics(vec![Diagnostic::new(
            Location {
                file: name.as_str().into(),
                line: 1,
                column: 1,
            },
            e.to_string(),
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
    let read = rosie_yaml::read(text, &arena, &YamlLimits::default()).map_err(|e| {
        Diagnostics(vec![Diagnostic::new(
            sources.at(src, e.line, e.column),
            e.message,
        )])
    })?;
    for p in read.problems {
        diags.push(Diagnostic::new(
            sources.at(src, p.line, p.column),
            p.message,
        ));
    }
    let root = read.root;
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
            halt: Duration::ZERO,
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
                "delay_ms" => match rosie_yaml::from_value::<u64>(&YamlValue::from_yaml(v)).ok() {
                    Some(ms) => d.delay = Duration::from_millis(ms),
                    None => diags.push(
                        Diagnostic::new(vloc, "`delay_ms` must be whole milliseconds")
                            .expected("a number like 200"),
                    ),
                },
                "halt_ms" => match rosie_yaml::from_value::<u64>(&YamlValue::from_yaml(v)).ok() {
                    Some(ms) => d.halt = Duration::from_millis(ms),
                    None => diags.push(
                        Diagnostic::new(vloc, "`halt_ms` must be whole milliseconds")
                            .expected("a number like 200"),
                    ),
                },
                "outputs" => match v.as_map() {
                    Some(m) => {
                        for (port, val) in m {
                            let port = port.as_str().unwrap_or_default().to_string();
                            d.outputs.push((port, YamlValue::from_yaml(val), at(val)));
                        }
                    }
                    None => diags.push(Diagnostic::new(vloc, "`outputs` must map ports to values")),
                },
                other => diags.push(
                    Diagnostic::new(at(k), format!("unknown key `{other}`"))
                        .expected("`match`, `statuses`, `delay_ms`, `halt_ms` or `outputs`")
                        .suggest(crate::diagnostics::did_you_mean(
                            other,
                            ["match", "statuses", "delay_ms", "halt_ms", "outputs"],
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
///
/// Time is bounded by the pattern's length times the path's: a table over (pattern segment, path
/// segment) for `**`, and the two-pointer wildcard match within a segment, each segment pair
/// compared once. (`globset` was considered; its `literal_separator` mode has `*` and `**`, but
/// not the `2:approach` alias, which a path segment needs whatever the pattern, so the matcher is
/// our own.)
pub fn pattern_matches(pattern: &str, path: &str) -> bool {
    if !pattern.contains('/') {
        let last = path.rsplit('/').next().unwrap_or_default();
        return segment_matches(pattern, last);
    }
    let segs: Vec<&str> = path.split('/').collect();
    // `reached[j]`: the pattern segments so far match the first `j` path segments.
    let mut reached = vec![false; segs.len() + 1];
    let mut next = reached.clone();
    reached[0] = true;
    for pat in pattern.split('/') {
        if pat == "**" {
            // Any number of segments: every prefix at or after a reached one is reached.
            let mut any = false;
            for (n, r) in next.iter_mut().zip(&reached) {
                any |= *r;
                *n = any;
            }
        } else {
            next[0] = false;
            for (j, seg) in segs.iter().enumerate() {
                next[j + 1] = reached[j] && segment_matches(pat, seg);
            }
        }
        std::mem::swap(&mut reached, &mut next);
        if !reached.contains(&true) {
            return false;
        }
    }
    reached[segs.len()]
}

/// One segment: the glob against the whole segment, or against what follows the `index:` of a
/// segment such as `2:approach`.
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

/// `*` (any bytes) and `?` (one byte) over bytes, in O(|p| * |s|): on a mismatch only the last
/// `*` seen is retried one byte further, since an earlier `*` can absorb nothing a later one
/// cannot.
fn glob(p: &[u8], s: &[u8]) -> bool {
    let (mut pi, mut si) = (0, 0);
    // After the last `*`: where the pattern resumes, and the text position it resumed against.
    let mut star: Option<(usize, usize)> = None;
    while si < s.len() {
        match p.get(pi) {
            Some(b'*') => {
                pi += 1;
                star = Some((pi, si));
            }
            Some(&c) if c == b'?' || c == s[si] => {
                pi += 1;
                si += 1;
            }
            _ => match star {
                Some((resume, from)) => {
                    pi = resume;
                    si = from + 1;
                    star = Some((resume, si));
                }
                None => return false,
            },
        }
    }
    p[pi..].iter().all(|&c| c == b'*')
}

/// The behaviour that replaces a matched node.
pub(crate) struct Scripted {
    pub statuses: Vec<Status>,
    pub delay: Duration,
    pub halt: Duration,
    pub outputs: Vec<(SlotId, Box<dyn Value>)>,
    pub runs: usize,
    pub timer: Timer,
}

impl Scripted {
    /// The behaviour of `double`, writing `outputs` (converted by the checker) after each run.
    pub(crate) fn new(double: &Double, outputs: crate::check::Outputs) -> Scripted {
        Scripted {
            statuses: double.statuses.clone(),
            delay: double.delay,
            halt: double.halt,
            outputs,
            runs: 0,
            timer: Timer::default(),
        }
    }
}

impl Behavior for Scripted {
    fn tick(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> Status {
        if !self.timer.is_armed() {
            tracing::debug!(
                "double `{}` starts run {}",
                ctx.node().path(),
                self.runs + 1
            );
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

    /// Halted while running, with a `halt_ms`: the halt is pending until that much time passed
    /// on the tree's clock, and the runner waits for it as for an async action's cleanup.
    fn halt(&mut self, ctx: &mut TickCtx<'_>, _children: &mut [Node]) -> HaltResult {
        let running = self.timer.is_armed();
        self.timer.disarm();
        let cleanup = self.halt;
        if !running || cleanup.is_zero() {
            return HaltResult::Done;
        }
        let path = ctx.node().path().to_string();
        tracing::debug!("double `{path}` halted; its cleanup takes {cleanup:?}");
        let done = ctx.clock().sleep_until(ctx.now() + cleanup);
        // Twice the cleanup: the double's own cleanup never times out.
        let bound = cleanup.saturating_mul(2);
        ctx.halts.push(PendingHalt {
            node: ctx.current,
            future: Box::pin(async move {
                done.await;
                tracing::debug!("double `{path}` finished its cleanup after {cleanup:?}");
                Ok(Status::Success)
            }),
            deadline: ctx.now() + bound,
            bound,
        });
        HaltResult::Pending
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
        assert_eq!(ok[0].halt, Duration::ZERO);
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

    #[test]
    fn parses_the_halt_time() {
        let ok = parse_doubles(
            "d.yaml",
            "doubles:\n  - match: arm\n    statuses: [running]\n    halt_ms: 300\n",
        )
        .unwrap();
        assert_eq!(ok[0].halt, Duration::from_millis(300));
        let text = parse_doubles("d.yaml", "doubles:\n  - match: arm\n    halt_ms: soon\n")
            .unwrap_err()
            .to_string();
        assert!(
            text.contains("d.yaml:3:14: `halt_ms` must be whole milliseconds"),
            "{text}"
        );
        let text = parse_doubles("d.yaml", "doubles:\n  - match: arm\n    halt: 3\n")
            .unwrap_err()
            .to_string();
        assert!(text.contains("did you mean `halt_ms`?"), "{text}");
    }

    #[test]
    fn pathological_patterns_finish() {
        let name = "a".repeat(64);
        assert!(!pattern_matches("*a*a*a*a*a*a*a*a*c", &name));
        assert!(pattern_matches("*a*a*a*a*a*a*a*a*", &name));
        let long = format!("main/{name}/{name}");
        assert!(!pattern_matches("main/*a*a*a*a*a*a*a*a*c/**", &long));
        // `**` before each of many segments, against a deep path that fails at the very end.
        let deep = vec!["a"; 200].join("/");
        let stars = vec!["**"; 100].join("/");
        assert!(!pattern_matches(&format!("{stars}/b"), &deep));
        assert!(pattern_matches(&format!("{stars}/a"), &deep));
        let mixed = vec!["**/a*a*a"; 50].join("/");
        assert!(!pattern_matches(
            &format!("{mixed}/c"),
            &vec![name.as_str(); 100].join("/")
        ));
    }

    /// The former matcher, exponential in the worst case but obviously right: the reference the
    /// linear one is compared with.
    mod reference {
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
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(4096))]

        #[test]
        fn the_linear_matcher_agrees_with_the_reference(
            pattern in "((\\*\\*|[ab1:*?]{0,4})/){0,4}[ab1:*?]{0,4}",
            path in "([ab1:]{0,4}/){0,4}[ab1:]{0,4}",
        ) {
            proptest::prop_assert_eq!(
                pattern_matches(&pattern, &path),
                reference::pattern_matches(&pattern, &path),
                "pattern `{}`, path `{}`", pattern, path
            );
        }
    }
}
