//! The backend against the simulated peer (or a hand-driven raw socket playing the controller)
//! on loopback, with a fake hand behind the peer.

mod common;

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use common::{Call, FakeHand, block_on, eventually, joints_near};
use rosie_drivers::{DriverError, Finger, FingerJoints, Hand, HandCommand, HandJoints};
use rosie_hand_link::{
    Command, CommandDatagram, DEFAULT_PUBLISH_RATE_HZ, FaultFlags, HandPeer, PeerConfig,
    ProbeError, Sequence, StateDatagram, UdpHand, UdpHandConfig, probe,
};
use rosie_time::{Clock, TokioClock, VirtualClock};

/// Generous for a loaded machine: only the silence tests rely on staleness.
const STALENESS: Duration = Duration::from_secs(3);
/// A move_to timeout no correct run comes near (run clock).
const LONG: Duration = Duration::from_secs(60);

fn loopback() -> SocketAddr {
    "127.0.0.1:0".parse().unwrap()
}

fn config_for(controller: SocketAddr) -> UdpHandConfig {
    UdpHandConfig {
        bind: loopback(),
        staleness: STALENESS,
        ..UdpHandConfig::new(controller)
    }
}

/// A pinch, within the limits, with a 10 N grasp force.
fn pinch() -> HandCommand {
    HandCommand {
        target: HandJoints::pinch_closed(),
        force_limit: 10.0,
    }
}

/// A peer with `device` behind it, publishing at 500 Hz, and a hand talking to it.
fn pair(device: &Arc<FakeHand>, config: PeerConfig, clock: Arc<dyn Clock>) -> (UdpHand, HandPeer) {
    let peer = HandPeer::bind(device.clone(), config).unwrap();
    peer.start_publisher(DEFAULT_PUBLISH_RATE_HZ).unwrap();
    let hand = UdpHand::open(config_for(peer.local_addr().unwrap()), clock).unwrap();
    (hand, peer)
}

/// The next datagram on `socket` that is not a ping.
fn next_non_ping(socket: &UdpSocket) -> CommandDatagram {
    socket
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    let mut buf = [0u8; 256];
    loop {
        let (n, _) = socket.recv_from(&mut buf).expect("a command datagram");
        let d = CommandDatagram::decode(&buf[..n]).expect("a valid command datagram");
        if d.command != Command::Ping {
            return d;
        }
    }
}

#[tokio::test]
async fn move_to_settles_on_a_reading_that_reflects_it_and_state_follows() {
    let clock: Arc<dyn Clock> = Arc::new(TokioClock::new());
    let device = FakeHand::new(clock.clone());
    let _stepper = device.spawn_stepper();
    let (hand, peer) = pair(&device, PeerConfig::new(loopback()), clock.clone());

    let done = hand.move_to(pinch(), LONG).await.unwrap();
    assert!(done.settled);
    let target = HandJoints::pinch_closed();
    assert!(
        joints_near(&done.joints, &target, 1e-3),
        "settled at {:?}, not at the target",
        done.joints
    );
    assert!(done.stamp <= clock.now());
    // The device got the command, through f32, exactly once (re-sends are duplicates).
    let moves: Vec<_> = device
        .calls()
        .into_iter()
        .filter_map(|c| match c {
            Call::Command(c) => Some(c),
            Call::Stop => None,
        })
        .collect();
    assert_eq!(moves.len(), 1);
    assert!(joints_near(&moves[0].target, &target, 1e-6));
    assert_eq!(moves[0].force_limit, 10.0);
    assert!(peer.applied().is_some());

    // The state follows the device.
    let open = HandCommand {
        target: HandJoints::pinch_open(),
        force_limit: 5.0,
    };
    hand.command(&open).unwrap();
    eventually("the hand's state reaches the open pre-shape", || {
        hand.state()
            .is_ok_and(|s| s.settled && joints_near(&s.joints, &HandJoints::pinch_open(), 1e-3))
    });
    let s = hand.state().unwrap();
    assert!((s.torques[3][0] + 0.5).abs() < 1e-6, "torques come through");

    // A settled move keeps its target: no stop was sent. An explicit one arrives alone.
    hand.stop().unwrap();
    eventually("the stop reaches the device", || device.stops() >= 1);
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(device.stops(), 1);
}

#[tokio::test]
async fn a_blocked_finger_settles_the_move_and_shows_in_the_reading() {
    let clock: Arc<dyn Clock> = Arc::new(TokioClock::new());
    let device = FakeHand::new(clock.clone());
    device.set_obstacle(Finger::Fore, 0.4);
    let _stepper = device.spawn_stepper();
    let (hand, _peer) = pair(&device, PeerConfig::new(loopback()), clock);

    let done = hand.move_to(pinch(), LONG).await.unwrap();
    assert!(done.settled);
    assert_eq!(done.blocked, [false, true, false, false]);
    assert!((done.joints.finger(Finger::Fore).proximal - 0.4).abs() < 1e-5);
}

#[test]
fn in_virtual_time_under_any_executor_as_a_simulator_runs_it() {
    let clock = VirtualClock::new();
    let run_clock: Arc<dyn Clock> = Arc::new(clock.clone());
    let device = FakeHand::new(run_clock.clone());
    let peer = HandPeer::bind(device.clone(), PeerConfig::new(loopback())).unwrap();
    let hand = UdpHand::open(config_for(peer.local_addr().unwrap()), run_clock).unwrap();

    // The simulator's step: 2 ms of virtual time, the fingers, one reading.
    let running = Arc::new(AtomicBool::new(true));
    let sim = {
        let (clock, device, running) = (clock.clone(), device.clone(), running.clone());
        std::thread::spawn(move || {
            while running.load(Ordering::SeqCst) {
                clock.advance(Duration::from_millis(2));
                device.step(0.002);
                peer.publish().unwrap();
                std::thread::sleep(Duration::from_micros(300));
            }
            peer
        })
    };
    let done = block_on(hand.move_to(pinch(), LONG));
    running.store(false, Ordering::SeqCst);
    let peer = sim.join().unwrap();
    let done = done.unwrap();
    assert!(done.settled);
    assert!(joints_near(&done.joints, &HandJoints::pinch_closed(), 1e-3));
    // Stamped on the virtual clock at reception: at least the ~0.55 s the fingers need.
    assert!(
        done.stamp >= Duration::from_millis(500),
        "stamp {:?}",
        done.stamp
    );
    assert!(done.stamp <= clock.now());
    assert!(peer.stats().states_sent > 0);
}

#[test]
fn an_invalid_command_is_refused_before_anything_is_sent() {
    let controller = UdpSocket::bind(loopback()).unwrap();
    let hand = UdpHand::open(
        config_for(controller.local_addr().unwrap()),
        Arc::new(VirtualClock::new()),
    )
    .unwrap();
    let mut nan = pinch();
    nan.target.fingers[2] = FingerJoints::new(0.0, f64::NAN, 0.1);
    assert!(matches!(
        hand.command(&nan),
        Err(DriverError::InvalidCommand { .. })
    ));
    let mut too_strong = pinch();
    too_strong.force_limit = 31.0;
    assert!(matches!(
        hand.command(&too_strong),
        Err(DriverError::InvalidCommand { .. })
    ));
    let mut huge = pinch();
    huge.target.thumb_base = 1e300; // finite, but not as an f32
    assert!(matches!(
        hand.command(&huge),
        Err(DriverError::InvalidCommand { .. })
    ));
    // The first command that reaches the controller is the valid one (loopback keeps order).
    let valid = HandCommand {
        target: HandJoints::pinch_open(),
        force_limit: 2.5,
    };
    hand.command(&valid).unwrap();
    let first = next_non_ping(&controller);
    match first.command {
        Command::Move {
            targets,
            force_limit,
        } => {
            assert_eq!(force_limit, 2.5);
            let want = HandJoints::pinch_open().to_array();
            assert!(
                targets
                    .iter()
                    .zip(want)
                    .all(|(a, b)| (f64::from(*a) - b).abs() < 1e-6)
            );
        }
        other => panic!("expected the valid move, got {other:?}"),
    }
}

#[test]
fn an_unacknowledged_command_is_re_sent_with_its_sequence_until_acknowledged() {
    let controller = UdpSocket::bind(loopback()).unwrap();
    let hand = UdpHand::open(
        config_for(controller.local_addr().unwrap()),
        Arc::new(VirtualClock::new()),
    )
    .unwrap();
    hand.command(&pinch()).unwrap();
    let first = next_non_ping(&controller);
    let again = next_non_ping(&controller);
    assert_eq!(again, first, "the same command, same number, sent again");
    // Counted just after the send returns, so possibly after the test read the datagram.
    eventually("the re-send is counted", || hand.link_stats().resent >= 1);

    // Acknowledge it; then a stop is the next command and is numbered after it.
    let ack = StateDatagram {
        sequence: Sequence::new(1),
        controller_time_us: 0,
        applied: Some(first.sequence),
        joints: HandJoints::pinch_open().to_array().map(|v| v as f32),
        torques: [[0.0; 3]; 4],
        blocked: [false; 4],
        settled: false,
        faults: FaultFlags::NONE,
    };
    controller
        .send_to(&ack.encode(), hand.local_addr().unwrap())
        .unwrap();
    eventually("the acknowledgement is read", || hand.state().is_ok());
    hand.stop().unwrap();
    let stop = loop {
        let d = next_non_ping(&controller);
        if d.command == Command::Stop {
            break d;
        }
        assert_eq!(
            d, first,
            "only re-sends of the move may come before the stop"
        );
    };
    assert!(stop.sequence.is_after(first.sequence));
}

#[test]
fn corrupt_stale_and_foreign_datagrams_are_ignored_and_counted() {
    let controller = UdpSocket::bind(loopback()).unwrap();
    let stranger = UdpSocket::bind(loopback()).unwrap();
    let hand = UdpHand::open(
        config_for(controller.local_addr().unwrap()),
        Arc::new(VirtualClock::new()),
    )
    .unwrap();
    let to = hand.local_addr().unwrap();
    let reading = |sequence: u32, thumb_base: f32| StateDatagram {
        sequence: Sequence::new(sequence),
        controller_time_us: u64::from(sequence),
        applied: None,
        joints: [thumb_base; 13],
        torques: [[0.0; 3]; 4],
        blocked: [false; 4],
        settled: true,
        faults: FaultFlags::NONE,
    };
    controller.send_to(b"garbage", to).unwrap();
    controller.send_to(&reading(10, 0.5).encode(), to).unwrap();
    controller.send_to(&reading(9, 0.25).encode(), to).unwrap(); // late
    controller.send_to(&reading(10, 0.25).encode(), to).unwrap(); // duplicate
    stranger.send_to(&reading(11, 0.125).encode(), to).unwrap(); // not the controller
    eventually("all five datagrams are judged", || {
        let s = hand.link_stats();
        s.received + s.corrupt + s.stale + s.foreign == 5
    });
    let stats = hand.link_stats();
    assert_eq!(
        (stats.received, stats.corrupt, stats.stale, stats.foreign),
        (1, 1, 2, 1)
    );
    assert!(matches!(
        stats.last_rejection,
        Some(rosie_hand_link::CodecError::WrongSize { actual: 7, .. })
    ));
    assert_eq!(hand.state().unwrap().joints.thumb_base, 0.5);

    // Far behind the last sequence: the controller restarted; its readings are taken.
    controller
        .send_to(&reading(10u32.wrapping_sub(5000), 0.75).encode(), to)
        .unwrap();
    eventually("the restarted controller's reading is taken", || {
        hand.state().is_ok_and(|s| s.joints.thumb_base == 0.75)
    });
    assert_eq!(hand.link_stats().controller_restarts, 1);
}

#[tokio::test]
async fn a_silent_peer_makes_state_and_move_to_fail_with_a_lost_connection() {
    let clock: Arc<dyn Clock> = Arc::new(TokioClock::new());
    let device = FakeHand::new(clock.clone());
    let _stepper = device.spawn_stepper();
    let peer = HandPeer::bind(device.clone(), PeerConfig::new(loopback())).unwrap();
    peer.start_publisher(DEFAULT_PUBLISH_RATE_HZ).unwrap();
    let config = UdpHandConfig {
        staleness: Duration::from_millis(300),
        ..config_for(peer.local_addr().unwrap())
    };
    let hand = UdpHand::open(config, clock).unwrap();
    eventually("readings arrive", || hand.state().is_ok());

    peer.set_silent(true);
    eventually("state() fails once readings stop", || hand.state().is_err());
    match hand.state() {
        Err(DriverError::ConnectionLost { device, reason }) => {
            assert_eq!(device, "hand");
            assert!(reason.contains("no state datagram"), "{reason}");
        }
        other => panic!("expected a lost connection, got {other:?}"),
    }
    let err = hand.move_to(pinch(), LONG).await.unwrap_err();
    assert!(
        matches!(err, DriverError::ConnectionLost { .. }),
        "move_to: {err}"
    );
    assert!(peer.stats().silenced > 0);
}

#[tokio::test]
async fn no_controller_at_all_is_a_timeout_waiting_for_the_first_reading() {
    let nobody = UdpSocket::bind(loopback()).unwrap();
    let config = UdpHandConfig {
        staleness: Duration::from_millis(200),
        ..config_for(nobody.local_addr().unwrap())
    };
    let hand = UdpHand::open(config, Arc::new(TokioClock::new())).unwrap();
    assert!(matches!(hand.state(), Err(DriverError::Timeout { .. })));
    match hand.move_to(pinch(), LONG).await {
        Err(DriverError::Timeout { what, .. }) => {
            assert!(what.contains("first state datagram"), "{what}")
        }
        other => panic!("expected a timeout, got {other:?}"),
    }
}

#[tokio::test]
async fn a_dropped_move_to_stops_the_fingers() {
    let clock: Arc<dyn Clock> = Arc::new(TokioClock::new());
    let device = FakeHand::new(clock.clone());
    let _stepper = device.spawn_stepper();
    let (hand, _peer) = pair(&device, PeerConfig::new(loopback()), clock);

    {
        let moving = hand.move_to(pinch(), LONG);
        let device = device.clone();
        let move_arrived = async move {
            while device.calls().is_empty() {
                tokio::time::sleep(Duration::from_millis(1)).await;
            }
        };
        tokio::select! {
            r = moving => panic!("the move finished before the test dropped it: {r:?}"),
            () = move_arrived => {}
        }
    } // the move_to future is dropped here, mid-move
    eventually("the device is stopped", || device.stops() == 1);
    let calls = device.calls();
    assert!(matches!(calls.as_slice(), [Call::Command(_), Call::Stop]));
}

#[tokio::test]
async fn a_move_that_times_out_stops_the_fingers() {
    let clock: Arc<dyn Clock> = Arc::new(TokioClock::new());
    let device = FakeHand::new(clock.clone());
    // No stepper: the fingers never move, so the move cannot settle.
    let (hand, _peer) = pair(&device, PeerConfig::new(loopback()), clock);
    match hand.move_to(pinch(), Duration::from_secs(3)).await {
        Err(DriverError::Timeout { what, .. }) => assert_eq!(what, "the fingers to settle"),
        other => panic!("expected a timeout, got {other:?}"),
    }
    eventually("the device is stopped", || device.stops() == 1);
}

#[tokio::test]
async fn controller_faults_fail_state_with_their_names() {
    let clock: Arc<dyn Clock> = Arc::new(TokioClock::new());
    let device = FakeHand::new(clock.clone());
    let (hand, peer) = pair(&device, PeerConfig::new(loopback()), clock);
    eventually("readings arrive", || hand.state().is_ok());

    peer.set_faults(FaultFlags::OVER_TEMPERATURE);
    eventually("the fault shows", || hand.state().is_err());
    match hand.state() {
        Err(DriverError::Faulted { reason, .. }) => {
            assert!(reason.contains("over-temperature"), "{reason}")
        }
        other => panic!("expected a fault, got {other:?}"),
    }
    peer.set_faults(FaultFlags::NONE);
    eventually("the fault clears", || hand.state().is_ok());

    // The hand behind the controller goes offline: the controller says so.
    device.set_offline(true);
    eventually(
        "the offline hand shows",
        || matches!(hand.state(), Err(DriverError::Faulted { reason, .. }) if reason.contains("hand offline")),
    );
    let err = hand.move_to(pinch(), LONG).await.unwrap_err();
    assert!(matches!(err, DriverError::Faulted { .. }), "{err}");
}

#[tokio::test]
async fn a_lossy_link_still_settles_the_move() {
    let clock: Arc<dyn Clock> = Arc::new(TokioClock::new());
    let device = FakeHand::new(clock.clone());
    let _stepper = device.spawn_stepper();
    let lossy = PeerConfig {
        drop_fraction: 0.3,
        seed: 7,
        ..PeerConfig::new(loopback())
    };
    let (hand, peer) = pair(&device, lossy, clock);
    let done = hand.move_to(pinch(), LONG).await.unwrap();
    assert!(done.settled);
    assert!(joints_near(&done.joints, &HandJoints::pinch_closed(), 1e-3));
    assert!(peer.stats().dropped > 0);
}

#[test]
fn probe_reports_the_controller_and_a_ping_round_trip() {
    let clock: Arc<dyn Clock> = Arc::new(VirtualClock::new());
    let device = FakeHand::new(clock.clone());
    let peer = HandPeer::bind(device.clone(), PeerConfig::new(loopback())).unwrap();
    peer.start_publisher(DEFAULT_PUBLISH_RATE_HZ).unwrap();
    let config = config_for(peer.local_addr().unwrap());
    let report = probe(&config, Duration::from_secs(20)).unwrap();
    assert!(report.round_trip.is_some());
    assert!(report.state.faults.is_empty());
    assert_eq!(
        report.state.joints,
        HandJoints::pinch_open().to_array().map(|v| v as f32)
    );
    let text = report.to_string();
    assert!(
        text.contains("ping round trip") && text.contains("thumb"),
        "{text}"
    );
    assert!(device.calls().is_empty(), "a probe moves nothing");

    let nobody = UdpSocket::bind(loopback()).unwrap();
    let err = probe(
        &config_for(nobody.local_addr().unwrap()),
        Duration::from_millis(200),
    )
    .unwrap_err();
    assert!(matches!(err, ProbeError::NoReading { .. }), "{err}");
}

#[test]
fn dropping_the_peer_stops_its_threads_and_frees_the_device() {
    let device = FakeHand::new(Arc::new(VirtualClock::new()));
    let peer = HandPeer::bind(device.clone(), PeerConfig::new(loopback())).unwrap();
    peer.start_publisher(DEFAULT_PUBLISH_RATE_HZ).unwrap();
    let addr = peer.local_addr().unwrap();
    assert_eq!(Arc::strong_count(&device), 2);
    drop(peer);
    // Both threads held the peer's state; it (and the device handle) is gone once they ended.
    assert_eq!(Arc::strong_count(&device), 1);
    UdpSocket::bind(addr).expect("the peer's port is free again");
}
