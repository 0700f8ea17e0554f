//! The remote against the simulated controller on loopback, with a test arm behind the peer
//! that checks every command it is given as the KRC does (position against the limits,
//! velocity and acceleration against the last accepted command over the fixed cycle, at a
//! safety factor of 1) and refuses everything after a violation until recovered.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use rosie_drivers::arm_loop::Pacing;
use rosie_drivers::{Arm, ArmLimits, ArmState, DriverError, JointCommand, JointVector, Lwr4};
use rosie_fri::peer::{PeerConfig, PeerControl, PeerFaults};
use rosie_fri::{ControllerPeer, FriArm, FriConfig, FriState, Quality};
use rosie_time::{Clock, VirtualClock};

/// What the test arm saw.
#[derive(Debug, Default)]
struct Seen {
    violations: Vec<String>,
    accepted: u64,
}

/// An arm that follows its command exactly and checks it as the controller would.
struct CheckingArm {
    model: Lwr4,
    q: JointVector,
    command: JointVector,
    last_v: JointVector,
    fault: bool,
    seen: Arc<Mutex<Seen>>,
}

impl Arm for CheckingArm {
    fn pacing(&self) -> Pacing {
        Pacing::Timer(Duration::from_millis(2))
    }
    fn model(&self) -> &Lwr4 {
        &self.model
    }
    fn read(&mut self) -> Result<ArmState, DriverError> {
        Ok(ArmState {
            stamp: Duration::ZERO,
            q: self.q,
            q_commanded: self.command,
            torque_measured: JointVector::zeros(),
            torque_external: JointVector::zeros(),
            commanding: !self.fault,
        })
    }
    fn write(&mut self, c: &JointCommand) -> Result<(), DriverError> {
        if self.fault {
            return Err(DriverError::Faulted {
                device: "arm",
                reason: "limits".into(),
            });
        }
        let lim = ArmLimits::lwr4();
        if let Some(j) = lim.position_violation(&c.q) {
            self.seen
                .lock()
                .unwrap()
                .violations
                .push(format!("joint {j}: q {}", c.q[j]));
            self.fault = true;
            return Err(DriverError::Faulted {
                device: "arm",
                reason: "position".into(),
            });
        }
        let v = (c.q - self.command) / 0.002;
        let a = (v - self.last_v) / 0.002;
        for j in 0..7 {
            if v[j].abs() > lim.velocity[j] || a[j].abs() > lim.acceleration[j] {
                self.seen
                    .lock()
                    .unwrap()
                    .violations
                    .push(format!("joint {j}: v {} a {}", v[j], a[j]));
                self.fault = true;
                self.last_v = JointVector::zeros();
                return Err(DriverError::Faulted {
                    device: "arm",
                    reason: "limits".into(),
                });
            }
        }
        self.command = c.q;
        self.last_v = v;
        self.seen.lock().unwrap().accepted += 1;
        Ok(())
    }
    fn recover(&mut self) -> Result<(), DriverError> {
        self.fault = false;
        Ok(())
    }
    fn stop(&mut self) -> Result<(), DriverError> {
        self.command = self.q;
        self.last_v = JointVector::zeros();
        Ok(())
    }
}

struct Rig {
    arm: FriArm,
    control: PeerControl,
    seen: Arc<Mutex<Seen>>,
    run: Arc<AtomicBool>,
    peer: Option<JoinHandle<()>>,
}

impl Drop for Rig {
    fn drop(&mut self) {
        // The remote leaves command mode while the controller still runs.
        let _ = self.arm.stop();
        self.run.store(false, Ordering::Relaxed);
        if let Some(p) = self.peer.take() {
            let _ = p.join();
        }
    }
}

fn rig(faults: PeerFaults, config: FriConfig) -> Rig {
    rig_with(faults, config, 1.0).unwrap()
}

fn rig_with(
    faults: PeerFaults,
    config: FriConfig,
    safety_limits: f32,
) -> Result<Rig, rosie_fri::FriError> {
    let socket = FriArm::bind(&FriConfig {
        bind: SocketAddr::from(([127, 0, 0, 1], 0)),
        ..FriConfig::default()
    })
    .unwrap();
    let remote = socket.local_addr().unwrap();
    let mut peer_config = PeerConfig::lock_step(remote);
    peer_config.faults = faults;
    // A remote that stopped answering must not hold the test for the default 10 s.
    peer_config.pacing = rosie_fri::peer::PeerPacing::LockStep(Duration::from_millis(500));
    peer_config.safety_limits = safety_limits;
    let mut peer = ControllerPeer::new(peer_config).unwrap();
    let control = peer.control();
    let seen = Arc::new(Mutex::new(Seen::default()));
    let mut arm = CheckingArm {
        model: Lwr4::default(),
        q: JointVector::repeat(0.3),
        command: JointVector::repeat(0.3),
        last_v: JointVector::zeros(),
        fault: false,
        seen: seen.clone(),
    };
    let run = Arc::new(AtomicBool::new(true));
    let going = run.clone();
    let thread = std::thread::spawn(move || {
        while going.load(Ordering::Relaxed) {
            peer.cycle(&mut arm);
            arm.q = arm.command;
        }
    });
    let clock: Arc<dyn Clock> = Arc::new(VirtualClock::new());
    let config = FriConfig {
        silence_timeout: Duration::from_secs(2),
        ..config
    };
    let stopper = run.clone();
    let arm = FriArm::connect_on(socket, config, Lwr4::default(), clock).inspect_err(|_| {
        stopper.store(false, Ordering::Relaxed);
    })?;
    Ok(Rig {
        arm,
        control,
        seen,
        run,
        peer: Some(thread),
    })
}

/// One cycle of a smooth trajectory: every joint swings by 0.3 rad at 0.5 Hz (up to 0.94 rad/s,
/// 2.96 rad/s² — within every joint's limits).
fn trajectory(k: u64) -> JointVector {
    let t = k as f64 * 0.002;
    let w = std::f64::consts::TAU * 0.5;
    JointVector::repeat(0.3 + 0.3 * (w * t).sin() * (1.0 - (-t * 4.0).exp()))
}

/// Runs `cycles` of the trajectory; the first error, if any, with its cycle.
fn follow(rig: &mut Rig, from: u64, cycles: u64) -> Result<(), (u64, DriverError)> {
    for k in from..from + cycles {
        let s = rig.arm.read().map_err(|e| (k, e))?;
        let q = if s.commanding {
            trajectory(k)
        } else {
            s.q_commanded
        };
        rig.arm.write(&JointCommand::soft(q)).map_err(|e| (k, e))?;
    }
    Ok(())
}

#[test]
fn the_handshake_enters_and_leaves_command_mode() {
    let mut rig = rig(PeerFaults::default(), FriConfig::default());
    assert_eq!(rig.control.state(), FriState::Command);
    follow(&mut rig, 0, 500).unwrap();
    assert!(rig.seen.lock().unwrap().accepted >= 499);
    rig.arm.stop().unwrap();
    assert_eq!(rig.control.state(), FriState::Monitor);
    let report = rig.control.report();
    assert_eq!((report.entered, report.left), (1, 1));
    // Every measurement answered, within its cycle, by the loop or by the handshake.
    assert_eq!(report.missed, 0, "{report:?}");
    assert!(rig.seen.lock().unwrap().violations.is_empty());
}

#[test]
fn five_percent_loss_each_way_is_ridden_through_within_the_limits() {
    // Entering command mode needs a PERFECT link: the loss begins once the arm is commanded.
    let mut rig = rig(
        PeerFaults {
            seed: 7,
            ..PeerFaults::default()
        },
        FriConfig::default(),
    );
    rig.control.set_loss(Some(0.05));
    follow(&mut rig, 0, 5000).unwrap();
    let link = rig.arm.link().report();
    let peer = rig.control.report();
    assert!(link.lost > 100 && link.answers_lost > 100, "{link:?}");
    assert!(link.shaped > 0, "{link:?}");
    assert_eq!(rig.control.state(), FriState::Command);
    assert!(peer.missed > 300, "{peer:?}");
    assert!(
        rig.seen.lock().unwrap().violations.is_empty(),
        "{:?}",
        rig.seen.lock().unwrap()
    );
}

#[test]
fn twenty_losses_in_a_row_stop_the_arm_and_say_why() {
    let mut rig = rig(PeerFaults::default(), FriConfig::default());
    follow(&mut rig, 0, 300).unwrap();
    rig.control.lose_next(20);
    let (_, e) = follow(&mut rig, 300, 200).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, DriverError::Faulted { .. }), "{e:?}");
    assert!(
        text.contains("20 FRI measurement datagrams lost in a row"),
        "{text}"
    );
    // The remote brakes and leaves command mode, answering every measurement meanwhile.
    for _ in 0..400 {
        let s = rig.arm.read().unwrap();
        assert!(!s.commanding);
        rig.arm
            .write(&JointCommand::soft(s.q_commanded))
            .unwrap_or(());
    }
    assert_eq!(rig.control.state(), FriState::Monitor);
    assert!(rig.seen.lock().unwrap().violations.is_empty());
    assert_eq!(rig.arm.link().report().longest_loss, 20);
    // The operator's acknowledge brings command mode back once the link is clean.
    rig.arm.recover().unwrap();
    assert_eq!(rig.control.state(), FriState::Command);
}

#[test]
fn an_unacceptable_quality_leaves_command_mode_and_bars_reentry() {
    let mut rig = rig(
        PeerFaults::default(),
        FriConfig {
            handshake_timeout: Duration::from_millis(400),
            ..FriConfig::default()
        },
    );
    follow(&mut rig, 0, 300).unwrap();
    rig.control.force_quality(Some(Quality::Bad));
    follow(&mut rig, 300, 100).unwrap();
    assert_eq!(rig.control.state(), FriState::Command, "BAD still commands");
    rig.control.force_quality(Some(Quality::Unacceptable));
    let (_, e) = follow(&mut rig, 400, 100).unwrap_err();
    assert!(
        e.to_string().contains("quality fell to UNACCEPTABLE"),
        "{e}"
    );
    for _ in 0..400 {
        let _ = rig.arm.read().unwrap();
    }
    assert_eq!(rig.control.state(), FriState::Monitor);
    // Entering needs PERFECT.
    rig.control.force_quality(Some(Quality::Ok));
    let e = rig.arm.recover().unwrap_err();
    assert!(e.to_string().contains("did not enter command mode"), "{e}");
    rig.control.force_quality(None);
    rig.arm.recover().unwrap();
    assert_eq!(rig.control.state(), FriState::Command);
    assert!(rig.seen.lock().unwrap().violations.is_empty());
}

#[test]
fn a_jump_is_refused_before_it_is_sent_and_the_arm_brakes() {
    let mut rig = rig(PeerFaults::default(), FriConfig::default());
    follow(&mut rig, 0, 300).unwrap();
    let s = rig.arm.read().unwrap();
    let e = rig
        .arm
        .write(&JointCommand::soft(s.q + JointVector::repeat(0.3)))
        .unwrap_err();
    assert!(
        matches!(e, DriverError::LimitViolation { what, .. } if what.starts_with("jump")),
        "{e:?}"
    );
    for _ in 0..400 {
        let _ = rig.arm.read();
    }
    assert_eq!(rig.control.state(), FriState::Monitor);
    assert!(rig.seen.lock().unwrap().violations.is_empty());
}

#[test]
fn reordered_and_delayed_measurements_are_dropped_and_ridden_through() {
    let faults = PeerFaults {
        reorder: 0.05,
        delay: 0.05,
        seed: 3,
        ..PeerFaults::default()
    };
    let mut rig = rig(faults, FriConfig::default());
    follow(&mut rig, 0, 3000).unwrap();
    let link = rig.arm.link().report();
    // Every held-back measurement came after a newer one and was dropped, never answered.
    assert!(link.out_of_order > 50, "{link:?}");
    assert_eq!(link.out_of_order, link.lost, "{link:?}");
    assert_eq!(rig.control.state(), FriState::Command);
    assert!(rig.seen.lock().unwrap().violations.is_empty());
}

#[test]
fn answers_that_never_arrive_stop_the_arm_and_the_brake_ends() {
    let mut rig = rig(PeerFaults::default(), FriConfig::default());
    follow(&mut rig, 0, 300).unwrap();
    rig.control.drop_answers(true);
    let (_, e) = follow(&mut rig, 300, 100).unwrap_err();
    assert!(
        e.to_string()
            .contains("FRI answers in a row did not reach the controller"),
        "{e}"
    );
    // Braking from a velocity the controller never saw change still ends, in bounded cycles.
    for _ in 0..700 {
        let s = rig.arm.read().unwrap();
        assert!(!s.commanding);
    }
    rig.control.drop_answers(false);
    for _ in 0..50 {
        let _ = rig.arm.read().unwrap();
    }
    assert_eq!(rig.control.state(), FriState::Monitor);
}

#[test]
fn a_restarted_controller_counter_stops_the_arm() {
    let mut rig = rig(PeerFaults::default(), FriConfig::default());
    follow(&mut rig, 0, 300).unwrap();
    rig.control.restart_counter();
    let (_, e) = follow(&mut rig, 300, 50).unwrap_err();
    assert!(e.to_string().contains("counter started again"), "{e}");
    assert!(rig.seen.lock().unwrap().violations.is_empty());
}

#[test]
fn a_flood_of_foreign_datagrams_does_not_hide_a_silent_controller() {
    let mut rig = rig(PeerFaults::default(), FriConfig::default());
    follow(&mut rig, 0, 100).unwrap();
    let target = rig.arm.local_addr().unwrap();
    let flooding = Arc::new(AtomicBool::new(true));
    let flood = {
        let flooding = flooding.clone();
        std::thread::spawn(move || {
            let s = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
            while flooding.load(Ordering::Relaxed) {
                let _ = s.send_to(&[0x55; 916], target);
                std::thread::sleep(Duration::from_micros(200));
            }
        })
    };
    rig.control.set_silent(true);
    let (_, e) = follow(&mut rig, 100, 10).unwrap_err();
    flooding.store(false, Ordering::Relaxed);
    flood.join().unwrap();
    let text = e.to_string();
    assert!(matches!(e, DriverError::ConnectionLost { .. }), "{e:?}");
    assert!(
        text.contains("no usable FRI measurement for 2000 ms"),
        "{text}"
    );
    assert!(text.contains("not the controller"), "{text}");
}

#[test]
fn implausible_values_are_refused_and_a_reduced_safety_factor_bars_command_mode() {
    let short = FriConfig {
        handshake_timeout: Duration::from_millis(300),
        ..FriConfig::default()
    };
    let e = rig_with(PeerFaults::default(), short.clone(), f32::NAN)
        .err()
        .expect("refused");
    assert!(
        e.to_string().contains("safetyLimits NaN is outside (0, 1]"),
        "{e}"
    );
    let e = rig_with(PeerFaults::default(), short, 0.5)
        .err()
        .expect("refused");
    assert!(e.to_string().contains("safetyLimits 0.500"), "{e}");
    // Down to the share of the limits the motion controller plans with, the arm is commanded.
    let mut rig = rig_with(PeerFaults::default(), FriConfig::default(), 0.9).expect("enters");
    follow(&mut rig, 0, 500).unwrap();
    assert_eq!(rig.control.state(), FriState::Command);
}

#[test]
fn a_silent_controller_is_a_lost_link() {
    let mut rig = rig(PeerFaults::default(), FriConfig::default());
    follow(&mut rig, 0, 100).unwrap();
    rig.control.set_silent(true);
    let (_, e) = follow(&mut rig, 100, 10).unwrap_err();
    assert!(matches!(e, DriverError::ConnectionLost { .. }), "{e:?}");
    assert!(
        e.to_string()
            .contains("no FRI measurement datagram for 2000 ms"),
        "{e}"
    );
}
