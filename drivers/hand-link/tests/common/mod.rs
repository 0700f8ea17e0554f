//! Test doubles shared by the loopback tests: a hand whose fingers move toward their targets at a
//! fixed rate, a thread that steps it, and a minimal executor (to show the backend's futures
//! need no tokio).

#![allow(dead_code)]

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::task::Poll;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rosie_drivers::{
    DriverError, DriverFuture, Finger, Hand, HandCommand, HandJoints, HandLimits, HandState,
};
use rosie_time::Clock;

/// Joint speed of the fake fingers (rad/s).
pub const SPEED: f64 = 2.0;
/// How close a joint must be to its target to count as there (rad).
pub const AT_TARGET: f64 = 1e-4;

/// What the fake hand has been asked to do, for the tests to check.
#[derive(Debug, Clone, PartialEq)]
pub enum Call {
    Command(HandCommand),
    Stop,
}

struct Inner {
    joints: HandJoints,
    target: HandJoints,
    calls: Vec<Call>,
    offline: bool,
    /// A finger whose proximal joint cannot pass this angle (an object in the way).
    obstacle: Option<(Finger, f64)>,
    blocked: [bool; 4],
}

/// A hand that moves every joint toward its target at [`SPEED`] when stepped.
pub struct FakeHand {
    inner: Mutex<Inner>,
    limits: HandLimits,
    clock: Arc<dyn Clock>,
}

impl FakeHand {
    pub fn new(clock: Arc<dyn Clock>) -> Arc<Self> {
        let start = HandJoints::pinch_open();
        Arc::new(Self {
            inner: Mutex::new(Inner {
                joints: start,
                target: start,
                calls: Vec::new(),
                offline: false,
                obstacle: None,
                blocked: [false; 4],
            }),
            limits: HandLimits::default(),
            clock,
        })
    }

    fn inner(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap()
    }

    /// Move every joint toward its target by at most `SPEED * dt`.
    pub fn step(&self, dt: f64) {
        let mut g = self.inner();
        let max = SPEED * dt;
        let toward = |q: &mut f64, t: f64| *q += (t - *q).clamp(-max, max);
        let target = g.target;
        let obstacle = g.obstacle;
        toward(&mut g.joints.thumb_base, target.thumb_base);
        for f in Finger::ALL {
            let t = *target.finger(f);
            let j = g.joints.finger_mut(f);
            toward(&mut j.abduction, t.abduction);
            toward(&mut j.proximal, t.proximal);
            toward(&mut j.middle, t.middle);
            let mut blocked = false;
            if let Some((of, stop)) = obstacle
                && of == f
                && j.proximal >= stop
                && t.proximal > stop
            {
                j.proximal = stop;
                blocked = true;
            }
            g.blocked[f.index()] = blocked;
        }
    }

    /// Step from a thread of its own, by the wall time elapsed, until the returned guard drops.
    pub fn spawn_stepper(self: &Arc<Self>) -> Stepper {
        let stop = Arc::new(AtomicBool::new(false));
        let (hand, flag) = (Arc::clone(self), Arc::clone(&stop));
        let thread = std::thread::spawn(move || {
            let mut last = Instant::now();
            while !flag.load(Ordering::SeqCst) {
                std::thread::sleep(Duration::from_millis(1));
                let now = Instant::now();
                hand.step((now - last).as_secs_f64());
                last = now;
            }
        });
        Stepper {
            stop,
            thread: Some(thread),
        }
    }

    pub fn calls(&self) -> Vec<Call> {
        self.inner().calls.clone()
    }

    pub fn stops(&self) -> usize {
        self.calls().iter().filter(|c| **c == Call::Stop).count()
    }

    pub fn joints(&self) -> HandJoints {
        self.inner().joints
    }

    pub fn target(&self) -> HandJoints {
        self.inner().target
    }

    pub fn set_offline(&self, offline: bool) {
        self.inner().offline = offline;
    }

    pub fn set_obstacle(&self, finger: Finger, proximal: f64) {
        self.inner().obstacle = Some((finger, proximal));
    }

    fn online(&self) -> Result<MutexGuard<'_, Inner>, DriverError> {
        let g = self.inner();
        if g.offline {
            return Err(DriverError::ConnectionLost {
                device: "hand",
                reason: "fake hand set offline".into(),
            });
        }
        Ok(g)
    }
}

fn settled(g: &Inner) -> bool {
    let near = |a: f64, b: f64| (a - b).abs() < AT_TARGET;
    near(g.joints.thumb_base, g.target.thumb_base)
        && Finger::ALL.iter().all(|&f| {
            let (q, t) = (g.joints.finger(f).as_array(), g.target.finger(f).as_array());
            g.blocked[f.index()] || q.iter().zip(t).all(|(a, b)| near(*a, b))
        })
}

impl Hand for FakeHand {
    fn limits(&self) -> &HandLimits {
        &self.limits
    }

    fn state(&self) -> Result<HandState, DriverError> {
        let g = self.online()?;
        Ok(HandState {
            stamp: self.clock.now(),
            joints: g.joints,
            torques: [
                [0.01, 0.02, 0.03],
                [0.1, 0.2, 0.3],
                [0.0; 3],
                [-0.5, 0.0, 0.5],
            ],
            blocked: g.blocked,
            settled: settled(&g),
        })
    }

    fn command(&self, command: &HandCommand) -> Result<(), DriverError> {
        command.validate(&self.limits)?;
        let mut g = self.online()?;
        g.target = self.limits.clamp(&command.target);
        g.blocked = [false; 4];
        g.calls.push(Call::Command(command.clone()));
        Ok(())
    }

    /// Not used through the peer; commands, then waits (wall time, re-polling itself) for the
    /// stepper to settle the fingers.
    fn move_to(&self, command: HandCommand, timeout: Duration) -> DriverFuture<'_, HandState> {
        Box::pin(async move {
            self.command(&command)?;
            let deadline = Instant::now() + timeout;
            std::future::poll_fn(|cx| {
                let state = match self.state() {
                    Ok(s) => s,
                    Err(e) => return Poll::Ready(Err(e)),
                };
                if state.settled {
                    Poll::Ready(Ok(state))
                } else if Instant::now() >= deadline {
                    Poll::Ready(Err(DriverError::Timeout {
                        device: "hand",
                        what: "the fake fingers to settle",
                        after: timeout,
                    }))
                } else {
                    cx.waker().wake_by_ref();
                    Poll::Pending
                }
            })
            .await
        })
    }

    fn stop(&self) -> Result<(), DriverError> {
        let mut g = self.online()?;
        g.target = g.joints;
        g.calls.push(Call::Stop);
        Ok(())
    }
}

/// Stops the stepper thread when dropped.
pub struct Stepper {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Drop for Stepper {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            t.join().unwrap();
        }
    }
}

/// Run `f` to completion on this thread, parking between polls: no tokio.
pub use pollster::block_on;

/// Wait (wall time, generously) until `ready` holds; panics with `what` if it never does.
pub fn eventually(what: &str, mut ready: impl FnMut() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(20);
    while !ready() {
        assert!(Instant::now() < deadline, "never happened: {what}");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// True when every joint of `a` is within `tol` rad of `b`'s.
pub fn joints_near(a: &HandJoints, b: &HandJoints, tol: f64) -> bool {
    a.to_array()
        .iter()
        .zip(b.to_array())
        .all(|(x, y)| (x - y).abs() <= tol)
}
