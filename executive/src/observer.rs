//! Observers: everything that happens in a tree, as it happens.
//!
//! Every status transition and every blackboard write reaches every observer, in order, with the
//! tick's timestamp (the clock is read once per tick, not once per node). The console observer
//! ships here; the mission log is another observer.

use crate::blackboard::KeyInfo;
use crate::status::Status;
use crate::tree_info::{NodeId, NodeInfo, TreeInfo};
use crate::value::Value;
use std::time::Duration;

/// A node changed status.
#[derive(Clone, Copy, Debug)]
pub struct Transition<'a> {
    /// Tick time (clock time at the start of the tick), or the completion time of a halt.
    pub time: Duration,
    /// The node.
    pub node: &'a NodeInfo,
    /// Status before.
    pub from: Status,
    /// Status after.
    pub to: Status,
}

/// The transitions of one tick (or of one halt), in the order they happened, delivered together
/// so an observer pays one call per tick rather than one per node.
#[derive(Clone, Copy, Debug)]
pub struct TransitionBatch<'a> {
    /// Tick time.
    pub time: Duration,
    pub(crate) info: &'a TreeInfo,
    pub(crate) items: &'a [(NodeId, Status, Status)],
}

impl<'a> TransitionBatch<'a> {
    /// Number of transitions.
    pub fn len(&self) -> usize {
        self.items.len()
    }
    /// None?
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
    /// The transitions, in order.
    pub fn iter(&self) -> impl Iterator<Item = Transition<'a>> + '_ {
        let (time, info) = (self.time, self.info);
        self.items.iter().map(move |&(node, from, to)| Transition {
            time,
            node: info.node(node),
            from,
            to,
        })
    }
}

/// A value was written to the blackboard.
#[derive(Clone, Copy, Debug)]
pub struct Write<'a> {
    /// Tick time.
    pub time: Duration,
    /// The node that wrote it (`None` for inputs set from outside the tree).
    pub node: Option<&'a NodeInfo>,
    /// The key.
    pub key: &'a KeyInfo,
    /// The new value.
    pub value: &'a dyn Value,
}

/// Something a person debugging the run should know that is not a status change.
#[derive(Clone, Debug)]
pub enum Notice<'a> {
    /// A node failed with an error (it reports Failure).
    NodeError {
        /// Time.
        time: Duration,
        /// The node.
        node: &'a NodeInfo,
        /// What went wrong.
        message: String,
    },
    /// A halted action's cleanup did not finish within its bound and was dropped.
    HaltTimeout {
        /// Time.
        time: Duration,
        /// The node.
        node: &'a NodeInfo,
        /// The bound that was exceeded.
        bound: Duration,
    },
}

/// Receives the tree's events. All methods have empty defaults.
pub trait Observer: Send {
    /// The tree is about to run.
    fn on_start(&mut self, _tree: &TreeInfo) {}
    /// A node changed status.
    fn on_transition(&mut self, _t: &Transition<'_>) {}
    /// The transitions of one tick, in order, before any later write or notice. The default
    /// calls [`Observer::on_transition`] for each; override it to handle the batch at once.
    fn on_transitions(&mut self, batch: &TransitionBatch<'_>) {
        for t in batch.iter() {
            self.on_transition(&t);
        }
    }
    /// A blackboard value was written.
    fn on_write(&mut self, _w: &Write<'_>) {}
    /// An error or halt timeout.
    fn on_notice(&mut self, _n: &Notice<'_>) {}
    /// The run ended with this root status.
    fn on_finish(&mut self, _time: Duration, _status: Status) {}
}

/// The observers of a tree, called in the order they were attached.
#[derive(Default)]
pub struct Observers {
    list: Vec<Box<dyn Observer>>,
}

impl Observers {
    /// Attaches one more.
    pub fn push(&mut self, o: Box<dyn Observer>) {
        self.list.push(o);
    }
    /// None attached?
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }
    pub(crate) fn transition(&mut self, t: &Transition<'_>) {
        for o in &mut self.list {
            o.on_transition(t);
        }
    }
    pub(crate) fn transitions(&mut self, b: &TransitionBatch<'_>) {
        for o in &mut self.list {
            o.on_transitions(b);
        }
    }
    pub(crate) fn write(&mut self, w: &Write<'_>) {
        for o in &mut self.list {
            o.on_write(w);
        }
    }
    pub(crate) fn notice(&mut self, n: &Notice<'_>) {
        for o in &mut self.list {
            o.on_notice(n);
        }
    }
    pub(crate) fn start(&mut self, info: &TreeInfo) {
        for o in &mut self.list {
            o.on_start(info);
        }
    }
    pub(crate) fn finish(&mut self, time: Duration, s: Status) {
        for o in &mut self.list {
            o.on_finish(time, s);
        }
    }
}

/// Logs every event through `tracing`: transitions and writes at DEBUG, notices at WARN, the
/// result at INFO. With the subscriber's level above DEBUG a transition costs one atomic load.
#[derive(Debug, Default, Clone, Copy)]
pub struct ConsoleObserver;

impl Observer for ConsoleObserver {
    fn on_start(&mut self, tree: &TreeInfo) {
        tracing::info!(nodes = tree.len(), "tree `{}` starts", tree.name());
    }
    fn on_transitions(&mut self, batch: &TransitionBatch<'_>) {
        if tracing::enabled!(tracing::Level::DEBUG) {
            for t in batch.iter() {
                self.on_transition(&t);
            }
        }
    }
    fn on_transition(&mut self, t: &Transition<'_>) {
        tracing::debug!(
            time = t.time.as_secs_f64(),
            node = t.node.id.index(),
            "{} {} -> {}",
            t.node.path(),
            t.from,
            t.to
        );
    }
    fn on_write(&mut self, w: &Write<'_>) {
        tracing::debug!(
            time = w.time.as_secs_f64(),
            "{} = {}",
            w.key.qualified(),
            w.value.to_json()
        );
    }
    fn on_notice(&mut self, n: &Notice<'_>) {
        match n {
            Notice::NodeError {
                time,
                node,
                message,
            } => tracing::warn!(
                time = time.as_secs_f64(),
                "{} failed: {message}",
                node.path()
            ),
            Notice::HaltTimeout { time, node, bound } => tracing::warn!(
                time = time.as_secs_f64(),
                "{}: cleanup after halt did not finish within {bound:?}; dropped",
                node.path()
            ),
        }
    }
    fn on_finish(&mut self, time: Duration, status: Status) {
        tracing::info!(time = time.as_secs_f64(), "tree finished: {status}");
    }
}

/// One recorded event, owned.
#[derive(Clone, Debug, PartialEq)]
pub enum Recorded {
    /// A status transition.
    Transition {
        /// Time.
        time: Duration,
        /// Node.
        node: NodeId,
        /// From.
        from: Status,
        /// To.
        to: Status,
    },
    /// A blackboard write (value as JSON).
    Write {
        /// Time.
        time: Duration,
        /// Writer.
        node: Option<NodeId>,
        /// Qualified key.
        key: String,
        /// Value.
        value: serde_json::Value,
    },
    /// A node error or halt timeout, as text.
    Notice {
        /// Time.
        time: Duration,
        /// Node.
        node: NodeId,
        /// Text.
        message: String,
    },
}

/// Keeps the most recent events in a bounded ring (all of them when `capacity` is large), so a
/// failed run can say what led up to the failure. Shared through a handle so the caller can read
/// it while the tree owns the observer.
#[derive(Clone, Debug)]
pub struct Recorder {
    inner: std::sync::Arc<std::sync::Mutex<RecorderState>>,
}

#[derive(Debug)]
struct RecorderState {
    capacity: usize,
    events: std::collections::VecDeque<Recorded>,
    record_writes: bool,
}

impl Recorder {
    /// Keeps at most `capacity` events.
    pub fn new(capacity: usize) -> Recorder {
        Recorder {
            inner: std::sync::Arc::new(std::sync::Mutex::new(RecorderState {
                capacity,
                events: std::collections::VecDeque::with_capacity(capacity.min(1 << 16)),
                record_writes: true,
            })),
        }
    }

    /// Transitions and notices only (no JSON conversion of written values).
    pub fn transitions_only(capacity: usize) -> Recorder {
        let r = Recorder::new(capacity);
        r.lock().record_writes = false;
        r
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, RecorderState> {
        self.inner.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn push(&self, e: Recorded) {
        let mut s = self.lock();
        if s.events.len() == s.capacity {
            s.events.pop_front();
        }
        if s.capacity > 0 {
            s.events.push_back(e);
        }
    }

    /// A copy of the recorded events, oldest first.
    pub fn events(&self) -> Vec<Recorded> {
        self.lock().events.iter().cloned().collect()
    }

    /// Clears the ring.
    pub fn clear(&self) {
        self.lock().events.clear();
    }

    /// The observer to attach to a tree.
    pub fn observer(&self) -> Box<dyn Observer> {
        Box::new(self.clone())
    }
}

impl Observer for Recorder {
    fn on_transition(&mut self, t: &Transition<'_>) {
        self.push(Recorded::Transition {
            time: t.time,
            node: t.node.id,
            from: t.from,
            to: t.to,
        });
    }
    fn on_write(&mut self, w: &Write<'_>) {
        if !self.lock().record_writes {
            return;
        }
        self.push(Recorded::Write {
            time: w.time,
            node: w.node.map(|n| n.id),
            key: w.key.qualified(),
            value: w.value.to_json(),
        });
    }
    fn on_notice(&mut self, n: &Notice<'_>) {
        let (time, node, message) = match n {
            Notice::NodeError {
                time,
                node,
                message,
            } => (*time, node.id, message.clone()),
            Notice::HaltTimeout { time, node, bound } => (
                *time,
                node.id,
                format!("cleanup did not finish within {bound:?}"),
            ),
        };
        self.push(Recorded::Notice {
            time,
            node,
            message,
        });
    }
}
