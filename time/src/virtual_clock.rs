//! The virtual clock: time advances only when its owner says so — the simulator, 2 ms per
//! physics step, or a test stepping a tree by hand — so a mission runs as fast as the CPU allows
//! and is identical from run to run. Sleepers registered through [`Clock::sleep_until`] are woken
//! by the advance that carries time past their deadline, in deadline order (ties in the order
//! they slept), so the wake-up order is deterministic too.

use std::collections::BTreeMap;
use std::future::Future;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Waker};
use std::time::Duration;

use crate::clock::{Clock, Sleep as BoxedSleep};

/// `t` in nanoseconds, saturating at `u64::MAX` (584 years): a deadline further off than that is
/// "never", not a wrapped-around time in the past.
fn nanos(t: Duration) -> u64 {
    u64::try_from(t.as_nanos()).unwrap_or(u64::MAX)
}

#[derive(Debug, Default)]
struct Inner {
    /// Virtual time in nanoseconds.
    now: AtomicU64,
    /// Wakers by (deadline, registration number): woken in deadline order, ties in the order
    /// they slept, so the wake-up order is deterministic.
    sleepers: Mutex<Sleepers>,
    next_id: AtomicU64,
}

/// The sleepers, whose lock is held only briefly and never across a wake.
type Sleepers = BTreeMap<(u64, u64), Waker>;

impl Inner {
    fn sleepers(&self) -> std::sync::MutexGuard<'_, Sleepers> {
        self.sleepers.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// A clock that moves only when told to. Cheap to clone; clones share the same time.
#[derive(Debug, Clone, Default)]
pub struct VirtualClock {
    inner: Arc<Inner>,
}

impl VirtualClock {
    /// A clock at time zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Move time forward to `t` (never backward) and wake every sleeper whose deadline passed.
    pub fn advance_to(&self, t: Duration) {
        self.inner.now.fetch_max(nanos(t), Ordering::SeqCst);
        let now = self.inner.now.load(Ordering::SeqCst);
        let due: Vec<Waker> = {
            let mut sleepers = self.inner.sleepers();
            let later = match now.checked_add(1) {
                Some(next) => sleepers.split_off(&(next, 0)),
                None => BTreeMap::new(),
            };
            std::mem::replace(&mut *sleepers, later)
                .into_values()
                .collect()
        };
        for w in due {
            w.wake();
        }
    }

    /// Move time forward by `dt`.
    pub fn advance(&self, dt: Duration) {
        self.advance_to(self.now().saturating_add(dt));
    }

    /// Number of futures waiting on this clock.
    pub fn sleeper_count(&self) -> usize {
        self.inner.sleepers().len()
    }

    /// The earliest deadline anyone is sleeping until, if any: where a driver that steps time
    /// by hand can jump to.
    pub fn next_deadline(&self) -> Option<Duration> {
        self.inner
            .sleepers()
            .keys()
            .next()
            .map(|&(d, _)| Duration::from_nanos(d))
    }
}

impl Clock for VirtualClock {
    fn now(&self) -> Duration {
        Duration::from_nanos(self.inner.now.load(Ordering::SeqCst))
    }

    fn sleep_until(&self, deadline: Duration) -> BoxedSleep {
        Box::pin(Sleep {
            inner: self.inner.clone(),
            deadline: nanos(deadline),
            key: None,
        })
    }
}

struct Sleep {
    inner: Arc<Inner>,
    deadline: u64,
    key: Option<(u64, u64)>,
}

impl Future for Sleep {
    type Output = ();

    fn poll(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<()> {
        if self.inner.now.load(Ordering::SeqCst) >= self.deadline {
            return Poll::Ready(());
        }
        let key = match self.key {
            Some(k) => k,
            None => {
                let id = self.inner.next_id.fetch_add(1, Ordering::SeqCst);
                (self.deadline, id)
            }
        };
        self.key = Some(key);
        let mut sleepers = self.inner.sleepers();
        // Time may have passed the deadline while we took the lock.
        if self.inner.now.load(Ordering::SeqCst) >= self.deadline {
            sleepers.remove(&key);
            return Poll::Ready(());
        }
        // A timer polled on every tick keeps its waker: cloned only when the task changed.
        match sleepers.get_mut(&key) {
            Some(w) if w.will_wake(cx.waker()) => {}
            Some(w) => *w = cx.waker().clone(),
            None => {
                sleepers.insert(key, cx.waker().clone());
            }
        }
        Poll::Pending
    }
}

impl Drop for Sleep {
    fn drop(&mut self) {
        if let Some(k) = self.key {
            self.inner.sleepers().remove(&k);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn sleepers_wake_when_virtual_time_passes_their_deadline() {
        let clock = VirtualClock::new();
        let c = clock.clone();
        let task = tokio::spawn(async move {
            c.sleep_until(Duration::from_millis(10)).await;
            c.now()
        });
        tokio::task::yield_now().await;
        assert_eq!(clock.sleeper_count(), 1);
        for _ in 0..4 {
            clock.advance(Duration::from_millis(2));
            tokio::task::yield_now().await;
        }
        assert!(
            !task.is_finished(),
            "woke at 8 ms, before its 10 ms deadline"
        );
        clock.advance(Duration::from_millis(2));
        assert_eq!(task.await.unwrap(), Duration::from_millis(10));
        assert_eq!(clock.sleeper_count(), 0);
    }

    #[tokio::test]
    async fn a_deadline_beyond_u64_nanoseconds_saturates_instead_of_wrapping() {
        let clock = VirtualClock::new();
        let c = clock.clone();
        // One second past the last u64 nanosecond: truncated to 64 bits it would be 1 s after
        // the start, and the sleeper would wake within the hour.
        let far = Duration::from_nanos(u64::MAX) + Duration::from_secs(1);
        let task = tokio::spawn(async move { c.sleep_until(far).await });
        tokio::task::yield_now().await;
        clock.advance(Duration::from_secs(3600));
        tokio::task::yield_now().await;
        assert!(!task.is_finished(), "woke 584 years early");
        // Time itself saturates: moving to the end of time neither panics nor wraps.
        clock.advance_to(Duration::MAX);
        clock.advance(Duration::from_secs(1));
        assert_eq!(clock.now(), Duration::from_nanos(u64::MAX));
        task.await.unwrap();
        assert_eq!(clock.sleeper_count(), 0);
    }

    #[tokio::test]
    async fn the_next_deadline_is_the_earliest_sleeper() {
        let clock = VirtualClock::new();
        assert_eq!(clock.next_deadline(), None);
        let (a, b) = (clock.clone(), clock.clone());
        let late = tokio::spawn(async move { a.sleep_until(Duration::from_millis(9)).await });
        let early = tokio::spawn(async move { b.sleep_until(Duration::from_millis(3)).await });
        tokio::task::yield_now().await;
        assert_eq!(clock.next_deadline(), Some(Duration::from_millis(3)));
        clock.advance_to(Duration::from_millis(3));
        early.await.unwrap();
        assert_eq!(clock.next_deadline(), Some(Duration::from_millis(9)));
        clock.advance_to(Duration::from_millis(9));
        late.await.unwrap();
        assert_eq!(clock.next_deadline(), None);
    }

    #[tokio::test]
    async fn a_past_deadline_is_ready_at_once() {
        let clock = VirtualClock::new();
        clock.advance(Duration::from_millis(4));
        clock.sleep_until(Duration::from_millis(2)).await;
    }
}
