//! What a node sees while it ticks: the tick's time, its ports' values, the tree's waker, and the
//! channel to the observers.

use crate::blackboard::{Blackboard, SlotId};
use crate::error::NodeError;
use crate::observer::{Notice, Observers, TransitionBatch, Write};
use crate::ports::{AnyInput, AnyOutput, Binding, Input, Output};
use crate::status::Status;
use crate::tree_info::{NodeId, NodeInfo, TreeInfo};
use crate::value::{PortValue, Value};
use rosie_time::Clock;
use std::future::Future;
use std::pin::Pin;
use std::sync::Arc;
use std::task::Waker;
use std::time::Duration;

/// A boxed future of an async action.
pub type ActionFuture = Pin<Box<dyn Future<Output = Result<Status, NodeError>> + Send>>;

/// A halted async action whose cleanup is still running: the runner awaits it (up to
/// `deadline`) before the tree ticks again.
pub(crate) struct PendingHalt {
    pub node: NodeId,
    pub future: ActionFuture,
    pub deadline: Duration,
    pub bound: Duration,
}

/// The context of one tick.
pub struct TickCtx<'a> {
    pub(crate) now: Duration,
    pub(crate) bb: &'a mut Blackboard,
    pub(crate) observers: &'a mut Observers,
    pub(crate) info: &'a TreeInfo,
    pub(crate) waker: &'a Waker,
    pub(crate) clock: &'a Arc<dyn Clock>,
    pub(crate) halts: &'a mut Vec<PendingHalt>,
    pub(crate) transitions: &'a mut Vec<(NodeId, Status, Status)>,
    pub(crate) current: NodeId,
    pub(crate) retick: bool,
}

impl<'a> TickCtx<'a> {
    /// Time of this tick (the clock is read once per tick).
    pub fn now(&self) -> Duration {
        self.now
    }

    /// The tree's clock, for timers.
    pub fn clock(&self) -> &Arc<dyn Clock> {
        self.clock
    }

    /// The waker that ticks the tree: poll futures with it and the tree ticks when they are ready.
    pub fn waker(&self) -> &Waker {
        self.waker
    }

    /// The node being ticked.
    pub fn node(&self) -> &NodeInfo {
        self.info.node(self.current)
    }

    /// Asks the runner to tick again at once, without waiting for an event or the tick period
    /// (used by loops that finished an iteration, such as `Repeat`).
    pub fn request_tick(&mut self) {
        self.retick = true;
    }

    /// True while a halted action cleans up: a composite must return `Running` at once, start
    /// nothing and halt nothing more, so that no other child starts before the halt completes.
    pub fn yielding(&self) -> bool {
        !self.halts.is_empty()
    }

    /// Reads an input port.
    pub fn get<T: PortValue>(&self, port: &Input<T>) -> Result<T, NodeError> {
        self.get_ref(port).cloned()
    }

    /// Reads an input port without copying.
    pub fn get_ref<'s, T: PortValue>(&'s self, port: &'s Input<T>) -> Result<&'s T, NodeError> {
        match &port.binding {
            Binding::Literal(v) => v.as_any().downcast_ref::<T>().ok_or_else(|| {
                NodeError::failed(format!(
                    "literal of port `{}` has the wrong type",
                    port.name
                ))
            }),
            Binding::Slot(s) => self.bb.get_as::<T>(*s).map_err(|source| NodeError::Input {
                port: port.name.to_string(),
                source,
            }),
            Binding::Unset | Binding::Taken => Err(NodeError::Unconnected(port.name.to_string())),
        }
    }

    /// Reads an untyped input port.
    pub fn get_value<'s>(&'s self, port: &'s AnyInput) -> Result<&'s dyn Value, NodeError> {
        match &port.binding {
            Binding::Literal(v) => Ok(v.as_ref()),
            Binding::Slot(s) => self.bb.get(*s).ok_or_else(|| NodeError::Input {
                port: port.name.to_string(),
                source: crate::BlackboardError::Empty {
                    key: self.bb.key(*s).name.clone(),
                },
            }),
            Binding::Unset | Binding::Taken => Err(NodeError::Unconnected(port.name.to_string())),
        }
    }

    /// Writes an output port (a no-op when the port is not connected).
    pub fn set<T: PortValue>(&mut self, port: &Output<T>, value: T) {
        if let Some(slot) = port.slot {
            self.flush();
            self.bb.set_as(slot, value);
            self.notify(slot);
        }
    }

    /// Writes an untyped output port.
    pub fn set_value(&mut self, port: &AnyOutput, value: Box<dyn Value>) {
        if let Some(slot) = port.slot {
            self.set_slot(slot, value);
        }
    }

    pub(crate) fn set_slot(&mut self, slot: SlotId, value: Box<dyn Value>) {
        self.flush();
        self.bb.set_boxed(slot, value);
        self.notify(slot);
    }

    /// Tells the observers the current node wrote `slot`.
    fn notify(&mut self, slot: SlotId) {
        notify_write(
            self.observers,
            self.info,
            self.now,
            Some(self.current),
            self.bb,
            slot,
        );
    }

    /// Read access to the blackboard (expressions, `Switch`).
    pub fn blackboard(&self) -> &Blackboard {
        self.bb
    }

    /// Reports an error of the current node to the observers.
    pub fn report(&mut self, error: &NodeError) {
        self.flush();
        let n = Notice::NodeError {
            time: self.now,
            node: self.info.node(self.current),
            message: error.to_string(),
        };
        self.observers.notice(&n);
    }

    #[inline]
    pub(crate) fn transition(&mut self, node: NodeId, from: Status, to: Status) {
        if !self.observers.is_empty() {
            self.transitions.push((node, from, to));
        }
    }

    /// Delivers the buffered transitions, so observers see them before what follows.
    pub(crate) fn flush(&mut self) {
        flush(self.observers, self.info, self.now, self.transitions);
    }
}

pub(crate) fn flush(
    observers: &mut Observers,
    info: &TreeInfo,
    time: Duration,
    buffer: &mut Vec<(NodeId, Status, Status)>,
) {
    if buffer.is_empty() {
        return;
    }
    observers.transitions(&TransitionBatch {
        time,
        info,
        items: buffer,
    });
    buffer.clear();
}

// Written as a free function so that the value borrowed from the blackboard and the observers
// can be borrowed at the same time.
fn notify_write(
    observers: &mut Observers,
    info: &TreeInfo,
    time: Duration,
    node: Option<NodeId>,
    bb: &Blackboard,
    slot: SlotId,
) {
    if observers.is_empty() {
        return;
    }
    let Some(value) = bb.get(slot) else { return };
    let w = Write {
        time,
        node: node.map(|n| info.node(n)),
        key: bb.key(slot),
        value,
    };
    observers.write(&w);
}

pub(crate) fn notify_external_write(
    observers: &mut Observers,
    info: &TreeInfo,
    time: Duration,
    bb: &Blackboard,
    slot: SlotId,
) {
    notify_write(observers, info, time, None, bb, slot);
}
