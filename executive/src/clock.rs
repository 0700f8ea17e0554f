//! The clock the engine is given. Nothing in the executive reads the system time directly, so the
//! same tree runs in real time on the robot and in virtual time in the simulator, where a mission
//! runs as fast as the CPU allows and one seed gives the same run.

use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Waker};
use std::time::Duration;

/// A sleep future returned by [`Clock::sleep_until`].
pub type Sleep = Pin<Box<dyn Future<Output = ()> + Send>>;

/// A monotonic time source that can also wake a sleeper.
///
/// `now` is time since the clock's own epoch (the start of the run, usually).
pub trait Clock: Send + Sync {
    /// Current time since the clock's epoch.
    fn now(&self) -> Duration;
    /// A future that completes once `now() >= deadline`.
    fn sleep_until(&self, deadline: Duration) -> Sleep;
}

/// Real time from tokio's timer (and so tokio's paused test time, where a test asks for it).
#[derive(Debug, Clone)]
pub struct TokioClock {
    epoch: tokio::time::Instant,
}

impl TokioClock {
    /// A clock whose epoch is now.
    pub fn new() -> Self {
        TokioClock {
            epoch: tokio::time::Instant::now(),
        }
    }
}

impl Default for TokioClock {
    fn default() -> Self {
        Self::new()
    }
}

impl Clock for TokioClock {
    fn now(&self) -> Duration {
        self.epoch.elapsed()
    }

    fn sleep_until(&self, deadline: Duration) -> Sleep {
        Box::pin(tokio::time::sleep_until(self.epoch + deadline))
    }
}

/// A clock that only moves when told to: for tests and for stepping a tree by hand.
///
/// Sleepers whose deadline has passed are woken by [`ManualClock::advance`] /
/// [`ManualClock::set`].
#[derive(Debug, Clone, Default)]
pub struct ManualClock {
    inner: Arc<Mutex<ManualState>>,
}

#[derive(Debug, Default)]
struct ManualState {
    now: Duration,
    sleepers: Vec<(Duration, Waker)>,
}

impl ManualClock {
    /// A clock at time zero.
    pub fn new() -> Self {
        Self::default()
    }

    /// Moves time forward by `dt`, waking every sleeper now due.
    pub fn advance(&self, dt: Duration) {
        let now = self.now() + dt;
        self.set(now);
    }

    /// Sets the time (never backwards), waking every sleeper now due.
    pub fn set(&self, t: Duration) {
        let due: Vec<Waker> = {
            let mut s = self.inner.lock().unwrap_or_else(|e| e.into_inner());
            s.now = s.now.max(t);
            let now = s.now;
            let (due, keep): (Vec<_>, Vec<_>) = s.sleepers.drain(..).partition(|(d, _)| *d <= now);
            s.sleepers = keep;
            due.into_iter().map(|(_, w)| w).collect()
        };
        due.into_iter().for_each(Waker::wake);
    }

    /// The earliest deadline anyone is sleeping until, if any.
    pub fn next_deadline(&self) -> Option<Duration> {
        let s = self.inner.lock().unwrap_or_else(|e| e.into_inner());
        s.sleepers.iter().map(|(d, _)| *d).min()
    }
}

impl Clock for ManualClock {
    fn now(&self) -> Duration {
        self.inner.lock().unwrap_or_else(|e| e.into_inner()).now
    }

    fn sleep_until(&self, deadline: Duration) -> Sleep {
        Box::pin(ManualSleep {
            clock: self.inner.clone(),
            deadline,
        })
    }
}

struct ManualSleep {
    clock: Arc<Mutex<ManualState>>,
    deadline: Duration,
}

impl Future for ManualSleep {
    type Output = ();
    fn poll(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<()> {
        let mut s = self.clock.lock().unwrap_or_else(|e| e.into_inner());
        if s.now >= self.deadline {
            return Poll::Ready(());
        }
        let deadline = self.deadline;
        match s.sleepers.iter_mut().find(|(_, w)| w.will_wake(cx.waker())) {
            Some(entry) => entry.0 = deadline,
            None => s.sleepers.push((deadline, cx.waker().clone())),
        }
        Poll::Pending
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::task::Wake;

    struct Count(AtomicUsize);
    impl Wake for Count {
        fn wake(self: Arc<Self>) {
            self.0.fetch_add(1, Ordering::SeqCst);
        }
    }

    #[test]
    fn manual_clock_wakes_sleepers_when_due_only() {
        let clock = ManualClock::new();
        let count = Arc::new(Count(AtomicUsize::new(0)));
        let waker = Waker::from(count.clone());
        let mut cx = Context::from_waker(&waker);
        let mut sleep = clock.sleep_until(Duration::from_millis(10));
        assert!(sleep.as_mut().poll(&mut cx).is_pending());
        clock.advance(Duration::from_millis(5));
        assert_eq!(count.0.load(Ordering::SeqCst), 0);
        assert_eq!(clock.next_deadline(), Some(Duration::from_millis(10)));
        clock.advance(Duration::from_millis(5));
        assert_eq!(count.0.load(Ordering::SeqCst), 1);
        assert!(sleep.as_mut().poll(&mut cx).is_ready());
    }
}
