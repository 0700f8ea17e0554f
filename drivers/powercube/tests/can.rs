//! The SocketCAN transport on a `vcan0` interface, when the machine has one (create it with
//! `ip link add dev vcan0 type vcan && ip link set up vcan0`); skipped with a note otherwise.

#![cfg(feature = "socketcan")]

use std::time::Duration;

use rosie_powercube::{CanTransport, ModuleId, Param, Reply, Request, Transport};
use socketcan::{CanFrame, CanSocket, EmbeddedFrame, Frame, Socket, StandardId};

const IFACE: &str = "vcan0";

#[test]
fn requests_and_replies_use_the_protocols_identifiers() {
    let (mut transport, module_side) = match (CanTransport::open(IFACE), CanSocket::open(IFACE)) {
        (Ok(t), Ok(s)) => (t, s),
        (Err(e), _) => {
            eprintln!("note: skipping the SocketCAN test, no {IFACE}: {e}");
            return;
        }
        (_, Err(e)) => {
            eprintln!("note: skipping the SocketCAN test, no {IFACE}: {e}");
            return;
        }
    };
    let m12 = ModuleId::new(12).unwrap();
    transport
        .send(
            m12,
            &Request::GetExtended {
                param: Param::ActPos,
            },
        )
        .unwrap();
    let frame = module_side
        .read_frame_timeout(Duration::from_secs(5))
        .unwrap();
    // GetExtended goes to 0x0C0 + 12 = 0x0CC with data 0A 3C.
    assert_eq!(frame.raw_id(), 0x0CC);
    assert_eq!(frame.data(), [0x0A, 0x3C]);
    transport
        .send(m12, &Request::RampTo { position: 0.5 })
        .unwrap();
    let frame = module_side
        .read_frame_timeout(Duration::from_secs(5))
        .unwrap();
    // Everything else to 0x0E0 + 12 = 0x0EC: 0B 04 + 0.5f32 LE.
    assert_eq!(frame.raw_id(), 0x0EC);
    assert_eq!(frame.data(), [0x0B, 0x04, 0x00, 0x00, 0x00, 0x3F]);
    // The module answers on 0x0A0 + 12 = 0x0AC.
    let answer = CanFrame::new(
        StandardId::new(0x0AC).unwrap(),
        &[0x0A, 0x3C, 0x00, 0x00, 0x00, 0x3F],
    )
    .unwrap();
    module_side.write_frame(&answer).unwrap();
    let got = transport.receive(Duration::from_secs(5)).unwrap();
    assert_eq!(got, Some((m12, Reply::float(Param::ActPos, 0.5))));
    // Nothing else: a bounded wait returns None.
    assert_eq!(transport.receive(Duration::from_millis(50)).unwrap(), None);
}
