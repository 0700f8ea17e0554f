//! Test helpers: a kinematic head that ramps at the commanded speed on the run's clock, and a
//! "simulator" thread that advances a virtual clock faster than real time.

#![allow(dead_code)]

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use rosie_drivers::{DriverError, DriverFuture, PanTilt, PanTiltLimits, PanTiltState};
use rosie_time::{Clock, VirtualClock};

#[derive(Debug, Clone, Copy)]
struct Motion {
    from: [f64; 2],
    to: [f64; 2],
    speed: f64,
    t0: Duration,
}

impl Motion {
    fn at(&self, t: Duration) -> [f64; 2] {
        let travelled = self.speed * t.saturating_sub(self.t0).as_secs_f64();
        let axis = |from: f64, to: f64| {
            let d = to - from;
            if travelled < d.abs() {
                from + d.signum() * travelled
            } else {
                to
            }
        };
        [
            axis(self.from[0], self.to[0]),
            axis(self.from[1], self.to[1]),
        ]
    }
}

/// Both axes move straight to the target at `speed` (no ramps), positions a function of the
/// clock's time, so a reading is exact and repeatable.
pub struct KinematicHead {
    clock: Arc<dyn Clock>,
    limits: PanTiltLimits,
    motion: Mutex<Motion>,
    pub commands: AtomicU64,
    pub stops: AtomicU64,
}

impl KinematicHead {
    pub fn new(clock: Arc<dyn Clock>, limits: PanTiltLimits) -> Arc<Self> {
        let t0 = clock.now();
        Arc::new(KinematicHead {
            clock,
            limits,
            motion: Mutex::new(Motion {
                from: [0.0; 2],
                to: [0.0; 2],
                speed: 1.0,
                t0,
            }),
            commands: AtomicU64::new(0),
            stops: AtomicU64::new(0),
        })
    }
}

impl PanTilt for KinematicHead {
    fn limits(&self) -> &PanTiltLimits {
        &self.limits
    }

    fn state(&self) -> Result<PanTiltState, DriverError> {
        let now = self.clock.now();
        let m = *self.motion.lock().unwrap();
        let p = m.at(now);
        Ok(PanTiltState {
            stamp: now,
            pan: p[0],
            tilt: p[1],
            moving: p != m.to,
        })
    }

    fn command(&self, pan: f64, tilt: f64, speed: f64) -> Result<(), DriverError> {
        self.limits.check(pan, tilt, speed)?;
        let now = self.clock.now();
        let mut m = self.motion.lock().unwrap();
        *m = Motion {
            from: m.at(now),
            to: [pan, tilt],
            speed,
            t0: now,
        };
        self.commands.fetch_add(1, Ordering::SeqCst);
        Ok(())
    }

    fn move_to(&self, pan: f64, tilt: f64, speed: f64) -> DriverFuture<'_, PanTiltState> {
        Box::pin(async move {
            self.command(pan, tilt, speed)?;
            loop {
                let s = self.state()?;
                if !s.moving {
                    return Ok(s);
                }
                self.clock
                    .sleep_until(s.stamp + Duration::from_millis(10))
                    .await;
            }
        })
    }

    fn stop(&self) -> Result<(), DriverError> {
        let now = self.clock.now();
        let mut m = self.motion.lock().unwrap();
        let here = m.at(now);
        *m = Motion {
            from: here,
            to: here,
            speed: m.speed,
            t0: now,
        };
        self.stops.fetch_add(1, Ordering::SeqCst);
        Ok(())
    }
}

/// Advances a virtual clock by `step` every millisecond of wall time until dropped: at most
/// `step / 1 ms` times real time, and slower when the machine is loaded.
pub struct Sim {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Sim {
    pub fn start(clock: VirtualClock, step: Duration) -> Sim {
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            while !s.load(Ordering::SeqCst) {
                std::thread::sleep(Duration::from_millis(1));
                clock.advance(step);
            }
        });
        Sim {
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for Sim {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// Polls `cond` every 2 ms of wall time for up to 10 s (generous: a loaded CI machine).
pub fn eventually(what: &str, mut cond: impl FnMut() -> bool) {
    for _ in 0..5000 {
        if cond() {
            return;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    panic!("gave up waiting for {what}");
}
