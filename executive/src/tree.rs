//! A built tree: its nodes, blackboard and observers, ticked one tick at a time.

use crate::blackboard::Blackboard;
use crate::context::{PendingHalt, TickCtx, notify_external_write};
use crate::node::Node;
use crate::observer::{Notice, Observer, Observers, Transition};
use crate::status::Status;
use crate::tree_info::{NodeId, TreeInfo};
use crate::value::{PortValue, short_type_name};
use rosie_time::{Clock, Sleep};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::task::{Poll, Wake, Waker};
use std::time::Duration;

/// Wakes the runner when any future polled by the tree can make progress.
#[derive(Debug, Default)]
pub(crate) struct TreeWake {
    pub(crate) flag: AtomicBool,
    pub(crate) notify: tokio::sync::Notify,
}

impl Wake for TreeWake {
    fn wake(self: Arc<Self>) {
        self.wake_by_ref();
    }
    fn wake_by_ref(self: &Arc<Self>) {
        self.flag.store(true, Ordering::Release);
        self.notify.notify_one();
    }
}

/// Why `Tree::set` refused a value.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SetError {
    /// The main tree has no such key.
    #[error("tree `{tree}` has no key `{key}`")]
    NoKey {
        /// Tree.
        tree: String,
        /// Key.
        key: String,
    },
    /// The key holds another type.
    #[error("key `{key}` holds {expected}, not {given}")]
    Type {
        /// Key.
        key: String,
        /// Key's type.
        expected: &'static str,
        /// Given type.
        given: &'static str,
    },
}

/// A tree ready to tick.
pub struct Tree {
    root: Node,
    info: Arc<TreeInfo>,
    bb: Blackboard,
    observers: Observers,
    clock: Arc<dyn Clock>,
    pub(crate) wake: Arc<TreeWake>,
    waker: Waker,
    halts: Vec<PendingHalt>,
    transitions: Vec<(NodeId, Status, Status)>,
    retick: bool,
    started: bool,
    ticks: u64,
}

impl std::fmt::Debug for Tree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Tree")
            .field("name", &self.info.name())
            .field("nodes", &self.info.len())
            .field("status", &self.root.status)
            .finish()
    }
}

impl Tree {
    pub(crate) fn new(root: Node, info: TreeInfo, bb: Blackboard, clock: Arc<dyn Clock>) -> Tree {
        let wake = Arc::new(TreeWake::default());
        Tree {
            root,
            info: Arc::new(info),
            bb,
            observers: Observers::default(),
            clock,
            waker: Waker::from(wake.clone()),
            wake,
            halts: Vec::new(),
            transitions: Vec::new(),
            retick: false,
            started: false,
            ticks: 0,
        }
    }

    /// The nodes' static facts.
    pub fn info(&self) -> &TreeInfo {
        &self.info
    }

    /// The root node.
    pub fn root(&self) -> &Node {
        &self.root
    }

    /// The blackboard.
    pub fn blackboard(&self) -> &Blackboard {
        &self.bb
    }

    /// The clock the tree runs on.
    pub fn clock(&self) -> &Arc<dyn Clock> {
        &self.clock
    }

    /// Root status.
    pub fn status(&self) -> Status {
        self.root.status
    }

    /// Ticks so far.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// Status of a node.
    pub fn status_of(&self, id: NodeId) -> Status {
        fn find(n: &Node, id: NodeId) -> Option<Status> {
            if n.id == id {
                return Some(n.status);
            }
            // Children ids are in pre-order: descend into the last child whose id is <= id.
            let child = n.children.iter().rev().find(|c| c.id <= id)?;
            find(child, id)
        }
        find(&self.root, id).unwrap_or(Status::Idle)
    }

    /// Attaches an observer.
    pub fn observe(&mut self, o: Box<dyn Observer>) {
        self.observers.push(o);
    }

    /// Sets a key of the main tree from outside (before or between ticks); observers see the
    /// write.
    pub fn set<T: PortValue>(&mut self, key: &str, value: T) -> Result<(), SetError> {
        let scope = self.info.name().to_string();
        let slot = self.bb.find(&scope, key).ok_or_else(|| SetError::NoKey {
            tree: scope.clone(),
            key: key.to_string(),
        })?;
        let expected = self.bb.key(slot).type_name;
        let given = short_type_name(std::any::type_name::<T>());
        if expected != given && expected != "any" {
            return Err(SetError::Type {
                key: key.to_string(),
                expected,
                given,
            });
        }
        self.bb.set_as(slot, value);
        let now = self.clock.now();
        notify_external_write(&mut self.observers, &self.info, now, &self.bb, slot);
        Ok(())
    }

    fn ctx_parts(&mut self, now: Duration) -> (TickCtx<'_>, &mut Node) {
        (
            TickCtx {
                now,
                bb: &mut self.bb,
                observers: &mut self.observers,
                info: &self.info,
                waker: &self.waker,
                clock: &self.clock,
                halts: &mut self.halts,
                transitions: &mut self.transitions,
                current: self.root.id,
                retick: false,
            },
            &mut self.root,
        )
    }

    /// One tick of the whole tree. The clock is read once. While a halted action is still
    /// cleaning up (see [`Tree::has_pending_halts`]) the tree is not ticked: settle first.
    pub fn tick(&mut self) -> Status {
        if !self.halts.is_empty() {
            return self.root.status;
        }
        if !self.started {
            self.started = true;
            self.observers.start(&self.info);
        }
        self.wake.flag.store(false, Ordering::Release);
        let now = self.clock.now();
        self.ticks += 1;
        let (mut ctx, root) = self.ctx_parts(now);
        let status = root.tick(&mut ctx);
        ctx.flush();
        let retick = ctx.retick;
        self.retick = retick;
        if status.is_completed() && self.halts.is_empty() {
            self.observers.finish(now, status);
        }
        status
    }

    /// Did the last tick ask to be followed by another at once (a loop between runs)?
    pub fn wants_retick(&self) -> bool {
        self.retick
    }

    /// Has anything woken the tree since its last tick?
    pub fn is_woken(&self) -> bool {
        self.wake.flag.load(Ordering::Acquire)
    }

    /// Is a halted action still cleaning up?
    pub fn has_pending_halts(&self) -> bool {
        !self.halts.is_empty()
    }

    /// Halts the whole tree (every running node, deepest first). Cleanups that continue
    /// asynchronously are left pending: await [`Tree::settle_halts`].
    pub fn halt(&mut self) {
        let now = self.clock.now();
        let (mut ctx, root) = self.ctx_parts(now);
        root.halt(&mut ctx);
        ctx.flush();
    }

    /// Halts the whole tree and waits for every cleanup (each within its bound).
    pub async fn halt_and_wait(&mut self) {
        self.halt();
        self.settle_halts().await;
    }

    /// Waits for every pending cleanup to finish, or to exceed its bound (then it is dropped and
    /// observers get a [`Notice::HaltTimeout`]). Each finished cleanup is reported as the node's
    /// Running -> Idle transition.
    pub async fn settle_halts(&mut self) {
        if self.halts.is_empty() {
            return;
        }
        let mut pending = std::mem::take(&mut self.halts);
        let clock = self.clock.clone();
        let mut timers: Vec<Sleep> = pending
            .iter()
            .map(|p| clock.sleep_until(p.deadline))
            .collect();
        let mut ended: Vec<(NodeId, Duration, Option<Duration>)> = Vec::new();
        std::future::poll_fn(|cx| {
            let mut i = 0;
            while i < pending.len() {
                let done = pending[i].future.as_mut().poll(cx).is_ready();
                let now = clock.now();
                let late =
                    !done && (now >= pending[i].deadline || timers[i].as_mut().poll(cx).is_ready());
                if done || late {
                    let p = pending.swap_remove(i);
                    drop(timers.swap_remove(i));
                    ended.push((p.node, now, late.then_some(p.bound)));
                } else {
                    i += 1;
                }
            }
            if pending.is_empty() {
                Poll::Ready(())
            } else {
                Poll::Pending
            }
        })
        .await;
        for (node, time, late) in ended {
            let info = self.info.node(node);
            if let Some(bound) = late {
                self.observers.notice(&Notice::HaltTimeout {
                    time,
                    node: info,
                    bound,
                });
            }
            self.observers.transition(&Transition {
                time,
                node: info,
                from: Status::Running,
                to: Status::Idle,
            });
        }
    }
}
