//! The codec against byte layouts written out by hand from hardware.md's tables, and against
//! arbitrary bytes.

use proptest::prelude::*;
use rosie_fri::{
    COMMAND_SIZE, Command, CommandFlags, ControlMode, DecodeError, FriState, Header, KrlData,
    MEASUREMENT_SIZE, Measurement, Quality,
};

/// Little-endian bytes of 1.0f32, -0.5f32 and 0.25f32, written out.
const ONE: [u8; 4] = [0x00, 0x00, 0x80, 0x3f];
const MINUS_HALF: [u8; 4] = [0x00, 0x00, 0x00, 0xbf];
const QUARTER: [u8; 4] = [0x00, 0x00, 0x80, 0x3e];

fn poke(b: &mut [u8], at: usize, bytes: &[u8]) {
    b[at..at + bytes.len()].copy_from_slice(bytes);
}

/// A measurement laid out by hand: each field at hardware.md's offset.
fn hand_measurement() -> Vec<u8> {
    let mut b = vec![0u8; 916];
    // sendSeqCount 5, reflSeqCount 3, packetSize 916 = 0x0394, datagramId 0x2006.
    poke(&mut b, 0, &[0x05, 0x00, 0x03, 0x00, 0x94, 0x03, 0x06, 0x20]);
    poke(&mut b, 8, &ONE); // krl.realData[0]
    poke(&mut b, 72 + 4, &[0x02, 0x00, 0x00, 0x00]); // krl.intData[1] = 2
    poke(&mut b, 136, &[0x05, 0x00]); // boolData bits 0 and 2
    poke(&mut b, 140, &QUARTER); // intf.timestamp
    poke(&mut b, 144, &[0x02, 0x00, 0x03, 0x00]); // state CMD, quality PERFECT
    poke(&mut b, 156, &ONE); // safetyLimits
    poke(&mut b, 176, &[0x07, 0x00, 0x00, 0x00]); // stat.missCounter 7
    poke(&mut b, 180, &[0x7f, 0x00, 0x03, 0x00]); // power 0x7f, control JNT_IMP
    poke(&mut b, 216 + 4 * 6, &MINUS_HALF); // msrJntPos[6]
    poke(&mut b, 296, &QUARTER); // cmdJntPos[1]
    poke(&mut b, 324, &QUARTER); // cmdJntPosFriOffset[1]
    poke(&mut b, 444, &ONE); // msrJntTrq[0]
    poke(&mut b, 472 + 4 * 3, &MINUS_HALF); // estExtJntTrq[3]
    poke(&mut b, 524 + 4 * 41, &ONE); // jacobian[41], the last entry
    poke(&mut b, 888 + 4 * 6, &QUARTER); // gravity[6], the datagram's last field
    b
}

#[test]
fn a_hand_laid_measurement_decodes_field_by_field() {
    let m = Measurement::decode(&hand_measurement()).unwrap();
    assert_eq!(
        m.header,
        Header {
            send_seq: 5,
            refl_seq: 3,
            packet_size: 916,
            datagram_id: 0x2006
        }
    );
    assert_eq!(m.krl.real[0], 1.0);
    assert_eq!(m.krl.int[1], 2);
    assert!(m.krl.flag(0) && !m.krl.flag(1) && m.krl.flag(2));
    assert_eq!(m.intf.timestamp, 0.25);
    assert_eq!(m.intf.state, FriState::Command);
    assert_eq!(m.intf.quality, Quality::Perfect);
    assert_eq!(m.intf.safety_limits, 1.0);
    assert_eq!(m.intf.miss_counter, 7);
    assert!(m.robot.drives_on());
    assert_eq!(m.robot.control, ControlMode::JointImpedance);
    assert_eq!(m.msr_jnt_pos[6], -0.5);
    assert_eq!(m.commanded_position()[1], 0.5);
    assert_eq!(m.msr_jnt_trq[0], 1.0);
    assert_eq!(m.est_ext_jnt_trq[3], -0.5);
    assert_eq!(m.jacobian[41], 1.0);
    assert_eq!(m.gravity[6], 0.25);
    // And back to the same bytes.
    assert_eq!(m.encode().to_vec(), hand_measurement());
}

#[test]
fn a_command_encodes_to_the_hand_laid_bytes() {
    let mut krl = KrlData::default();
    krl.int[0] = 1;
    krl.set_flag(0, true);
    let mut q = [0.0f32; 7];
    q[0] = 1.0;
    q[6] = -0.5;
    let mut stiffness = [0.0f32; 7];
    stiffness[2] = 0.25;
    let damping = [1.0f32; 7];
    let c = Command::joint_impedance(
        Header {
            send_seq: 0x0102,
            refl_seq: 0xffff,
            ..Header::default()
        },
        krl,
        q,
        stiffness,
        damping,
    );
    let mut want = vec![0u8; 376];
    // sendSeqCount 0x0102, reflSeqCount 0xffff, packetSize 376 = 0x0178, datagramId 0x1005.
    poke(
        &mut want,
        0,
        &[0x02, 0x01, 0xff, 0xff, 0x78, 0x01, 0x05, 0x10],
    );
    poke(&mut want, 72, &[0x01, 0x00, 0x00, 0x00]); // krl.intData[0] = 1
    poke(&mut want, 136, &[0x01, 0x00]); // boolData bit 0
    poke(&mut want, 140, &[0x31, 0x00, 0x00, 0x00]); // JNTPOS | JNTSTIFF | JNTDAMP
    poke(&mut want, 144, &ONE); // jntPos[0]
    poke(&mut want, 144 + 24, &MINUS_HALF); // jntPos[6]
    poke(&mut want, 272 + 8, &QUARTER); // jntStiffness[2]
    for j in 0..7 {
        poke(&mut want, 300 + 4 * j, &ONE); // jntDamping[j]
    }
    assert_eq!(c.encode().to_vec(), want);
    let back = Command::decode(&want).unwrap();
    assert_eq!(
        back,
        Command {
            header: Header {
                packet_size: 376,
                datagram_id: 0x1005,
                ..c.header
            },
            ..c
        }
    );
    assert!(back.flags.has(CommandFlags::JNTPOS | CommandFlags::JNTDAMP));
    assert!(!back.flags.has(CommandFlags::CARTPOS));
}

#[test]
fn wrong_sizes_ids_and_enums_are_refused_by_name() {
    let good = hand_measurement();
    assert_eq!(
        Measurement::decode(&good[..915]),
        Err(DecodeError::Length {
            datagram: "measurement",
            found: 915,
            expected: 916
        })
    );
    let mut b = good.clone();
    b.push(0);
    assert!(matches!(
        Measurement::decode(&b),
        Err(DecodeError::Length { found: 917, .. })
    ));
    let mut b = good.clone();
    poke(&mut b, 4, &[0x78, 0x01]);
    assert!(matches!(
        Measurement::decode(&b),
        Err(DecodeError::PacketSize { field: 376, .. })
    ));
    let mut b = good.clone();
    poke(&mut b, 6, &[0x05, 0x10]);
    assert!(matches!(
        Measurement::decode(&b),
        Err(DecodeError::DatagramId { found: 0x1005, .. })
    ));
    let mut b = good.clone();
    poke(&mut b, 146, &[0x09, 0x00]);
    let e = Measurement::decode(&b).unwrap_err();
    assert_eq!(
        e,
        DecodeError::Enum {
            field: "intf.quality",
            offset: 146,
            value: 9
        }
    );
    assert!(e.to_string().contains("intf.quality at byte 146 is 9"));
    // A measurement is not a command.
    assert!(matches!(
        Command::decode(&good),
        Err(DecodeError::Length { expected: 376, .. })
    ));
    // INVALID is -1 on the wire.
    let mut b = good;
    poke(&mut b, 144, &[0xff, 0xff]);
    assert_eq!(
        Measurement::decode(&b).unwrap().intf.state,
        FriState::Invalid
    );
}

fn valid_measurement() -> impl Strategy<Value = Vec<u8>> {
    (
        proptest::collection::vec(any::<u8>(), MEASUREMENT_SIZE),
        -1i16..=2,
        -1i16..=3,
        0i16..=3,
    )
        .prop_map(|(mut b, state, quality, control)| {
            poke(&mut b, 4, &(MEASUREMENT_SIZE as u16).to_le_bytes());
            poke(&mut b, 6, &0x2006u16.to_le_bytes());
            poke(&mut b, 138, &[0, 0]); // the fill after boolData
            poke(&mut b, 144, &state.to_le_bytes());
            poke(&mut b, 146, &quality.to_le_bytes());
            poke(&mut b, 182, &control.to_le_bytes());
            b
        })
}

proptest! {
    #[test]
    fn no_bytes_panic_either_decoder(bytes in proptest::collection::vec(any::<u8>(), 0..1200)) {
        let _ = Measurement::decode(&bytes);
        let _ = Command::decode(&bytes);
    }

    #[test]
    fn a_flipped_or_cut_measurement_never_panics(
        b in valid_measurement(), at in 0usize..MEASUREMENT_SIZE, bit in 0u8..8, cut in 0usize..MEASUREMENT_SIZE,
    ) {
        let mut flipped = b.clone();
        flipped[at] ^= 1 << bit;
        let _ = Measurement::decode(&flipped);
        let _ = Measurement::decode(&b[..cut]);
    }

    #[test]
    fn every_valid_measurement_round_trips_bit_for_bit(b in valid_measurement()) {
        let m = Measurement::decode(&b).unwrap();
        prop_assert_eq!(m.encode().to_vec(), b);
    }

    #[test]
    fn every_valid_command_round_trips_bit_for_bit(mut b in proptest::collection::vec(any::<u8>(), COMMAND_SIZE)) {
        poke(&mut b, 4, &(COMMAND_SIZE as u16).to_le_bytes());
        poke(&mut b, 6, &0x1005u16.to_le_bytes());
        poke(&mut b, 138, &[0, 0]);
        let c = Command::decode(&b).unwrap();
        prop_assert_eq!(c.encode().to_vec(), b);
    }
}
