//! The backend against the simulated modules over a real pseudo-terminal pair: the whole serial
//! path, byte for byte, with a kinematic head behind the peer, on a virtual run clock.

mod common;

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use common::{KinematicHead, Sim, eventually};
use rosie_drivers::{DriverError, PanTilt, PanTiltLimits};
use rosie_powercube::{
    AxisSign, CubeState, ModulePeer, OpenError, PeerConfig, PowerCubeConfig, PowerCubePanTilt,
};
use rosie_time::{Clock, VirtualClock};

struct Rig {
    clock: VirtualClock,
    head: Arc<KinematicHead>,
    peer: ModulePeer,
}

fn rig_with(limits: PanTiltLimits, peer_config: PeerConfig) -> Rig {
    let clock = VirtualClock::new();
    let head = KinematicHead::new(Arc::new(clock.clone()), limits);
    let peer = ModulePeer::spawn(head.clone(), peer_config).expect("peer");
    Rig { clock, head, peer }
}

fn rig() -> Rig {
    rig_with(PanTiltLimits::default(), PeerConfig::default())
}

/// The robot's configuration with wall-time limits generous enough for a loaded CI machine (a
/// starved peer thread must not look like a dead module).
fn config() -> PowerCubeConfig {
    PowerCubeConfig {
        answer_timeout: Duration::from_secs(1),
        stale_limit: Duration::from_secs(2),
        ..PowerCubeConfig::default()
    }
}

fn open(rig: &Rig, config: PowerCubeConfig) -> Result<PowerCubePanTilt, OpenError> {
    PowerCubePanTilt::open_serial(
        rig.peer.path().to_str().unwrap(),
        config,
        Arc::new(rig.clock.clone()),
    )
}

#[tokio::test]
async fn move_to_arrives_and_state_follows() {
    let rig = rig();
    let pt = open(&rig, config()).expect("open");
    let _sim = Sim::start(rig.clock.clone(), Duration::from_millis(2));
    let start = rig.clock.now();
    let arrived = pt.move_to(0.5, -0.3, 1.0).await.expect("move_to");
    assert!((arrived.pan - 0.5).abs() < 1e-5, "pan {}", arrived.pan);
    assert!((arrived.tilt + 0.3).abs() < 1e-5, "tilt {}", arrived.tilt);
    assert!(!arrived.moving);
    // Stamped on the run's clock: the head needs 0.5 s of run time at 1 rad/s.
    assert!(
        arrived.stamp >= start + Duration::from_millis(500),
        "stamp {:?}",
        arrived.stamp
    );
    let now = pt.state().expect("state");
    assert!((now.pan - 0.5).abs() < 1e-5 && (now.tilt + 0.3).abs() < 1e-5);
    // The peer relayed one command per FRAMP, at the commanded speed.
    assert_eq!(rig.head.commands.load(Ordering::SeqCst), 2);
}

#[tokio::test]
async fn state_follows_the_head_during_a_move() {
    let rig = rig();
    let pt = open(&rig, config()).expect("open");
    pt.command(1.0, 0.0, 0.5).expect("command");
    let _sim = Sim::start(rig.clock.clone(), Duration::from_millis(2));
    let mut seen = Vec::new();
    eventually("the pan reading to pass 0.5 rad", || {
        let s = pt.state().expect("state");
        seen.push(s);
        s.pan > 0.5
    });
    assert!(
        seen.iter().any(|s| s.moving && s.pan > 0.0 && s.pan < 1.0),
        "no reading mid-move"
    );
    assert!(
        seen.windows(2)
            .all(|w| w[1].pan >= w[0].pan && w[1].stamp >= w[0].stamp)
    );
}

#[tokio::test]
async fn limits_are_refused_before_anything_is_sent() {
    let rig = rig();
    let pt = open(&rig, config()).expect("open");
    let before = rig.peer.stats();
    let err = pt.move_to(2.0, 0.0, 1.0).await.unwrap_err();
    assert!(
        matches!(
            err,
            DriverError::LimitViolation {
                joint: 0,
                what: "position",
                ..
            }
        ),
        "{err}"
    );
    let err = pt.move_to(0.0, -1.5, 1.0).await.unwrap_err();
    assert!(
        matches!(err, DriverError::LimitViolation { joint: 1, .. }),
        "{err}"
    );
    let err = pt.command(0.0, 0.0, 0.0).unwrap_err();
    assert!(matches!(err, DriverError::InvalidCommand { .. }), "{err}");
    let err = pt.command(f64::NAN, 0.0, 1.0).unwrap_err();
    assert!(
        matches!(err, DriverError::LimitViolation { joint: 0, .. }),
        "{err}"
    );
    // Polls went on (reads), but no command and no halt reached the modules.
    let after = rig.peer.stats();
    assert_eq!(after.commands, before.commands);
    assert_eq!(after.halts, before.halts);
    assert_eq!(rig.head.commands.load(Ordering::SeqCst), 0);
}

#[tokio::test]
async fn stop_halts_both_modules_where_they_are() {
    let rig = rig();
    let pt = open(&rig, config()).expect("open");
    pt.command(1.2, 0.8, 0.3).expect("command");
    let sim = Sim::start(rig.clock.clone(), Duration::from_millis(2));
    eventually("the head to be moving", || {
        pt.state().map(|s| s.moving && s.pan > 0.1).unwrap_or(false)
    });
    pt.stop().expect("stop");
    drop(sim);
    assert_eq!(rig.peer.stats().halts, 2);
    assert!(rig.head.stops.load(Ordering::SeqCst) >= 1);
    let held = rig.head.state().unwrap();
    assert!(!held.moving);
    rig.clock.advance(Duration::from_secs(2));
    let later = rig.head.state().unwrap();
    assert_eq!((later.pan, later.tilt), (held.pan, held.tilt));
    eventually("the backend to report the halt", || {
        pt.state()
            .map(|s| !s.moving && (s.pan - held.pan).abs() < 1e-5)
            .unwrap_or(false)
    });
    // Halted modules ignore motion until reset (the peer, as the real ones): the next move
    // resets them first and gets there.
    let _sim = Sim::start(rig.clock.clone(), Duration::from_millis(2));
    let arrived = pt
        .move_to(0.2, 0.3, 0.5)
        .await
        .expect("a move after the halt");
    assert!(
        (arrived.pan - 0.2).abs() < 1e-3 && (arrived.tilt - 0.3).abs() < 1e-3,
        "{arrived:?}"
    );
}

#[tokio::test]
async fn a_dropped_move_to_halts_the_head() {
    let rig = rig();
    let pt = open(&rig, config()).expect("open");
    let _sim = Sim::start(rig.clock.clone(), Duration::from_millis(2));
    {
        let mut fut = pt.move_to(1.2, 0.0, 0.2);
        // Poll it until the head has been commanded, then drop it mid-move.
        let commanded = tokio::time::timeout(Duration::from_secs(10), async {
            loop {
                tokio::select! {
                    r = &mut fut => panic!("move_to ended early: {r:?}"),
                    _ = tokio::time::sleep(Duration::from_millis(2)) => {}
                }
                if rig.head.commands.load(Ordering::SeqCst) >= 2 {
                    break;
                }
            }
        })
        .await;
        assert!(commanded.is_ok(), "the head was never commanded");
    }
    eventually("both modules to be halted", || rig.peer.stats().halts >= 2);
    assert!(rig.head.stops.load(Ordering::SeqCst) >= 1);
    assert!(!rig.head.state().unwrap().moving);
}

#[tokio::test]
async fn modules_that_go_silent_before_a_move_time_out_naming_the_module() {
    let rig = rig();
    let config = config();
    let pt = open(&rig, config.clone()).expect("open");
    rig.peer.set_silent(true);
    let start = rig.clock.now();
    let err = pt.move_to(0.3, 0.0, 1.0).await.unwrap_err();
    match err {
        DriverError::Timeout {
            device: "pan-tilt",
            what,
            after,
        } => {
            assert_eq!(what, "an answer from the pan module");
            assert_eq!(after, config.answer_timeout);
        }
        other => panic!("expected a timeout, got {other}"),
    }
    // The answer timeout is wall time: the run's clock never moved, yet move_to returned.
    assert_eq!(rig.clock.now(), start);
    // Nothing reached the head.
    assert_eq!(rig.head.commands.load(Ordering::SeqCst), 0);
}

#[tokio::test]
async fn modules_that_go_silent_mid_move_fail_the_move_within_its_timeout() {
    let rig = rig();
    let config = config();
    let pt = open(&rig, config.clone()).expect("open");
    let _sim = Sim::start(rig.clock.clone(), Duration::from_millis(2));
    let start = rig.clock.now();
    // 1.2 rad at 0.1 rad/s: 12 s, plus 0.05 s of ramps, plus the 1 s margin. The simulator runs
    // at most twice real time, so the 2 s (wall) stale limit is at most ~4 s of run time.
    let timeout = Duration::from_millis(13_050);
    let mut fut = pt.move_to(1.2, 0.0, 0.1);
    let result = tokio::time::timeout(Duration::from_secs(60), async {
        loop {
            tokio::select! {
                r = &mut fut => return r,
                _ = tokio::time::sleep(Duration::from_millis(2)) => {}
            }
            if rig.head.commands.load(Ordering::SeqCst) >= 2 {
                rig.peer.set_silent(true);
            }
        }
    })
    .await
    .expect("move_to never returned");
    let ended = rig.clock.now();
    match result {
        Err(DriverError::Timeout {
            device: "pan-tilt",
            what,
            ..
        }) => {
            assert!(
                what.contains("pan module") || what.contains("tilt module"),
                "{what}"
            );
        }
        other => panic!("expected a timeout naming a module, got {other:?}"),
    }
    assert!(
        ended < start + timeout,
        "failed only after {:?}",
        ended - start
    );
    assert!(
        rig.head.state().unwrap().moving,
        "the head should still be mid-move"
    );
}

#[tokio::test]
async fn a_module_error_is_a_fault() {
    // The head itself refuses speeds above 0.5 rad/s; the backend allows 2 rad/s, so the peer's
    // relayed command fails and the modules report ERROR.
    let limits = PanTiltLimits {
        max_speed: 0.5,
        ..PanTiltLimits::default()
    };
    let rig = rig_with(limits, PeerConfig::default());
    let pt = open(&rig, config()).expect("open");
    let _sim = Sim::start(rig.clock.clone(), Duration::from_millis(2));
    let err = pt.move_to(0.3, 0.0, 1.0).await.unwrap_err();
    assert!(
        matches!(&err, DriverError::Faulted { device: "pan-tilt", reason } if reason.contains("ERROR")),
        "{err}"
    );
    assert!(matches!(pt.state(), Err(DriverError::Faulted { .. })));
    // Opening again Resets the modules, which clears the error.
    drop(pt);
    let pt = open(&rig, config()).expect("reopen");
    pt.state().expect("no fault after Reset");
}

#[test]
fn open_refuses_a_range_beyond_the_modules() {
    let peer_config = PeerConfig {
        pan_range: Some((-1.0, 1.0)),
        ..PeerConfig::default()
    };
    let rig = rig_with(PanTiltLimits::default(), peer_config);
    match open(&rig, config()) {
        Err(OpenError::RangeExceeded {
            axis: "pan",
            module: 12,
            module_max,
            ..
        }) => {
            assert_eq!(module_max, 1.0);
        }
        other => panic!("expected RangeExceeded, got {other:?}"),
    }
}

#[test]
fn open_on_a_dead_bus_fails_at_once() {
    let rig = rig();
    rig.peer.set_silent(true);
    match open(&rig, config()) {
        Err(OpenError::Device(DriverError::Timeout { what, .. })) => {
            assert_eq!(what, "an answer from the pan module");
        }
        other => panic!("expected a timeout, got {other:?}"),
    }
}

#[tokio::test]
async fn sign_and_offset_map_head_to_module_angles() {
    let mut config = config();
    config.tilt.sign = AxisSign::Negative;
    config.tilt.offset = 0.2;
    config.pan.offset = -0.1;
    let peer_config = PeerConfig {
        pan: config.pan,
        tilt: config.tilt,
        ..PeerConfig::default()
    };
    let rig = rig_with(PanTiltLimits::default(), peer_config);
    let pt = open(&rig, config).expect("open");
    let _sim = Sim::start(rig.clock.clone(), Duration::from_millis(2));
    let s = pt.move_to(0.4, 0.3, 1.0).await.expect("move_to");
    assert!((s.pan - 0.4).abs() < 1e-5 && (s.tilt - 0.3).abs() < 1e-5);
    let head = rig.head.state().unwrap();
    assert!((head.pan - 0.4).abs() < 1e-5 && (head.tilt - 0.3).abs() < 1e-5);
    let [pan, tilt] = pt.probe().expect("probe");
    let (pan, tilt) = (pan.expect("pan"), tilt.expect("tilt"));
    assert!(
        (pan.position - 0.3).abs() < 1e-5,
        "pan module at {}",
        pan.position
    );
    assert!(
        (tilt.position - (-0.1)).abs() < 1e-5,
        "tilt module at {}",
        tilt.position
    );
}

#[test]
fn probe_reports_state_position_and_range() {
    let rig = rig();
    let pt = open(&rig, config()).expect("open");
    let [pan, tilt] = pt.probe().expect("probe");
    let pan = pan.expect("pan");
    assert_eq!(pan.module.get(), 12);
    assert!(pan.state.has(CubeState::RAMP_END) && !pan.state.error());
    assert!((pan.range.0 + 1.57).abs() < 1e-6 && (pan.range.1 - 1.57).abs() < 1e-6);
    let tilt = tilt.expect("tilt");
    assert_eq!(tilt.module.get(), 11);
    assert!((tilt.range.1 - 1.3).abs() < 1e-6);
    // Homed at open: the modules came up without HOME_OK.
    assert!(pan.state.has(CubeState::HOME_OK), "{pan}");
    assert!(
        pan.to_string()
            .starts_with("module 12: state 0x00008002 (HOME_OK|RAMP_END)"),
        "{pan}"
    );
}

#[test]
fn the_peer_publishes_its_port_as_a_symlink() {
    let link = std::env::temp_dir().join(format!("powercube-peer-test-{}", std::process::id()));
    let peer_config = PeerConfig {
        symlink: Some(link.clone()),
        ..PeerConfig::default()
    };
    let rig = rig_with(PanTiltLimits::default(), peer_config);
    assert_eq!(rig.peer.path(), link);
    assert_eq!(std::fs::read_link(&link).unwrap(), rig.peer.slave_path());
    let pt = open(&rig, config()).expect("open through the symlink");
    pt.state().expect("state");
    drop(pt);
    drop(rig);
    assert!(
        std::fs::symlink_metadata(&link).is_err(),
        "symlink left behind"
    );
}
