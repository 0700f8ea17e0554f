//! The two datagrams byte by byte, written out by hand from PROTOCOL.md (not produced by the
//! encoder), and each rejection reason on a hand-damaged copy.

use rosie_hand_link::{CodecError, Command, CommandDatagram, FaultFlags, Sequence, StateDatagram};

/// The CRC-32 of `body` appended little-endian, as the protocol closes every datagram.
fn sealed(body: &[u8]) -> Vec<u8> {
    let mut v = body.to_vec();
    v.extend_from_slice(&crc32fast::hash(body).to_le_bytes());
    v
}

/// A state datagram, every field chosen so its bytes are easy to read.
fn state_body() -> Vec<u8> {
    [
        &b"HAND"[..],                                      // 0: magic
        &[0x01, 0x00],                                     // 4: version 1
        &[0x01, 0x00],                                     // 6: kind 1 = state
        &[0x04, 0x03, 0x02, 0x01],                         // 8: sequence 0x01020304
        &[0x40, 0x42, 0x0F, 0x00, 0x00, 0x00, 0x00, 0x00], // 12: controller time 1_000_000 us
        &[0x0D, 0x0C, 0x0B, 0x0A],                         // 20: applied command 0x0A0B0C0D
        // 24: joints, f32 LE: thumb base 1.5, then (abd, prox, mid) per finger
        &[0x00, 0x00, 0xC0, 0x3F], // thumb base 1.5
        &[0x00, 0x00, 0x00, 0x00], // thumb abduction 0
        &[0x00, 0x00, 0x00, 0x3F], // thumb proximal 0.5
        &[0x00, 0x00, 0x00, 0x3E], // thumb middle 0.125
        &[0x00, 0x00, 0x80, 0xBE], // fore abduction -0.25
        &[0x00, 0x00, 0x80, 0x3F], // fore proximal 1.0
        &[0x00, 0x00, 0x00, 0x3E], // fore middle 0.125
        &[0x00, 0x00, 0x00, 0x00], // middle abduction 0
        &[0x00, 0x00, 0x80, 0x3F], // middle proximal 1.0
        &[0x00, 0x00, 0x00, 0x3E], // middle middle 0.125
        &[0x00, 0x00, 0x80, 0x3E], // ring abduction 0.25
        &[0x00, 0x00, 0x00, 0x00], // ring proximal 0
        &[0x00, 0x00, 0x00, 0x3E], // ring middle 0.125
        // 76: torques (Nm), f32 LE, per finger (abd, prox, mid)
        &[
            0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x80, 0xBE,
        ], // thumb 0, 0.5, -0.25
        &[
            0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3E, 0x00, 0x00, 0x00, 0x00,
        ], // fore 0, 0.25, 0
        &[
            0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x00,
        ], // middle 0, 1, 0
        &[
            0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        ], // ring 0, 0, 0
        &[0x02],                   // 124: blocked bits: fore (bit 1)
        &[0x03],                   // 125: status: settled (bit 0) | applied valid (bit 1)
        &[0x00, 0x00],             // 126: reserved
        &[0x04, 0x00, 0x00, 0x00], // 128: faults: over-temperature (bit 2)
    ]
    .concat()
}

fn state_expected() -> StateDatagram {
    StateDatagram {
        sequence: Sequence::new(0x0102_0304),
        controller_time_us: 1_000_000,
        applied: Some(Sequence::new(0x0A0B_0C0D)),
        joints: [
            1.5, 0.0, 0.5, 0.125, -0.25, 1.0, 0.125, 0.0, 1.0, 0.125, 0.25, 0.0, 0.125,
        ],
        torques: [
            [0.0, 0.5, -0.25],
            [0.0, 0.25, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0],
        ],
        blocked: [false, true, false, false],
        settled: true,
        faults: FaultFlags::OVER_TEMPERATURE,
    }
}

fn move_body() -> Vec<u8> {
    [
        &b"HAND"[..],              // magic
        &[0x01, 0x00],             // version 1
        &[0x02, 0x00],             // kind 2 = move
        &[0x07, 0x00, 0x00, 0x00], // sequence 7
        // 12: targets, f32 LE
        &[0x00, 0x00, 0xC0, 0x3F], // thumb base 1.5
        &[0x00, 0x00, 0x00, 0x00], // thumb abduction 0
        &[0x00, 0x00, 0x80, 0x3F], // thumb proximal 1.0
        &[0x00, 0x00, 0x00, 0x3E], // thumb middle 0.125
        &[0x00, 0x00, 0x00, 0x00], // fore abduction 0
        &[0x00, 0x00, 0x80, 0x3F], // fore proximal 1.0
        &[0x00, 0x00, 0x00, 0x3E], // fore middle 0.125
        &[0x00, 0x00, 0x00, 0x00], // middle abduction 0
        &[0x00, 0x00, 0x80, 0x3F], // middle proximal 1.0
        &[0x00, 0x00, 0x00, 0x3E], // middle middle 0.125
        &[0x00, 0x00, 0x00, 0x00], // ring abduction 0
        &[0x00, 0x00, 0x80, 0xBE], // ring proximal -0.25
        &[0x00, 0x00, 0x00, 0x3E], // ring middle 0.125
        &[0x00, 0x00, 0x20, 0x41], // 64: force limit 10.0 N
    ]
    .concat()
}

fn move_expected() -> CommandDatagram {
    CommandDatagram {
        sequence: Sequence::new(7),
        command: Command::Move {
            targets: [
                1.5, 0.0, 1.0, 0.125, 0.0, 1.0, 0.125, 0.0, 1.0, 0.125, 0.0, -0.25, 0.125,
            ],
            force_limit: 10.0,
        },
    }
}

#[test]
fn state_datagram_matches_the_hand_written_layout() {
    let bytes = sealed(&state_body());
    assert_eq!(bytes.len(), 136);
    assert_eq!(StateDatagram::decode(&bytes), Ok(state_expected()));
    assert_eq!(state_expected().encode().as_slice(), bytes.as_slice());
}

#[test]
fn a_state_before_any_command_has_the_applied_flag_clear_and_a_zero_field() {
    let mut body = state_body();
    body[20..24].copy_from_slice(&[0, 0, 0, 0]);
    body[125] = 0x01; // settled only
    let mut expected = state_expected();
    expected.applied = None;
    let bytes = sealed(&body);
    assert_eq!(StateDatagram::decode(&bytes), Ok(expected.clone()));
    assert_eq!(expected.encode().as_slice(), bytes.as_slice());
}

#[test]
fn move_datagram_matches_the_hand_written_layout() {
    let bytes = sealed(&move_body());
    assert_eq!(bytes.len(), 72);
    assert_eq!(CommandDatagram::decode(&bytes), Ok(move_expected()));
    assert_eq!(move_expected().encode().as_slice(), bytes.as_slice());
}

#[test]
fn stop_and_ping_datagrams_match_the_hand_written_layout() {
    for (kind, command) in [(0x03u8, Command::Stop), (0x04, Command::Ping)] {
        let mut body = [
            &b"HAND"[..],
            &[0x01, 0x00],
            &[kind, 0x00],
            &[0xFF, 0xFF, 0xFF, 0xFF], // sequence u32::MAX
        ]
        .concat();
        body.extend_from_slice(&[0u8; 56]);
        let bytes = sealed(&body);
        let expected = CommandDatagram {
            sequence: Sequence::new(u32::MAX),
            command,
        };
        assert_eq!(CommandDatagram::decode(&bytes), Ok(expected.clone()));
        assert_eq!(expected.encode().as_slice(), bytes.as_slice());
    }
}

#[test]
fn wrong_sizes_are_rejected_with_both_sizes() {
    let bytes = sealed(&state_body());
    assert_eq!(
        StateDatagram::decode(&bytes[..135]),
        Err(CodecError::WrongSize {
            datagram: "state",
            expected: 136,
            actual: 135
        })
    );
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(matches!(
        StateDatagram::decode(&longer),
        Err(CodecError::WrongSize { actual: 137, .. })
    ));
    // A state datagram offered as a command: the size alone tells them apart.
    assert!(matches!(
        CommandDatagram::decode(&bytes),
        Err(CodecError::WrongSize {
            datagram: "command",
            expected: 72,
            actual: 136
        })
    ));
    assert!(matches!(
        StateDatagram::decode(&[]),
        Err(CodecError::WrongSize { actual: 0, .. })
    ));
}

#[test]
fn foreign_magic_and_other_versions_are_named() {
    let mut bytes = sealed(&state_body());
    bytes[0..4].copy_from_slice(b"FRI!");
    assert_eq!(
        StateDatagram::decode(&bytes),
        Err(CodecError::BadMagic {
            found: *b"FRI!",
            expected: *b"HAND"
        })
    );
    let mut body = state_body();
    body[4] = 0x02;
    assert_eq!(
        StateDatagram::decode(&sealed(&body)),
        Err(CodecError::UnsupportedVersion {
            found: 2,
            supported: 1
        })
    );
}

#[test]
fn a_corrupted_byte_fails_the_crc() {
    let mut bytes = sealed(&state_body());
    let stored = u32::from_le_bytes(bytes[132..136].try_into().unwrap());
    bytes[30] ^= 0x10;
    let computed = crc32fast::hash(&bytes[..132]);
    assert_eq!(
        StateDatagram::decode(&bytes),
        Err(CodecError::CrcMismatch {
            offset: 132,
            stored,
            computed
        })
    );
}

#[test]
fn a_command_kind_in_a_state_sized_datagram_is_an_unexpected_kind() {
    let mut body = state_body();
    body[6] = 0x02;
    assert_eq!(
        StateDatagram::decode(&sealed(&body)),
        Err(CodecError::UnexpectedKind {
            datagram: "state",
            found: 2
        })
    );
    let mut cmd = move_body();
    cmd[6] = 0x01; // state kind in a command
    assert_eq!(
        CommandDatagram::decode(&sealed(&cmd)),
        Err(CodecError::UnexpectedKind {
            datagram: "command",
            found: 1
        })
    );
    cmd[6] = 0x09;
    assert!(matches!(
        CommandDatagram::decode(&sealed(&cmd)),
        Err(CodecError::UnexpectedKind { found: 9, .. })
    ));
}

#[test]
fn non_finite_values_are_rejected_with_field_index_and_offset() {
    let mut body = state_body();
    // Joint 5 (fore proximal) at 24 + 5 * 4 = 44 becomes a quiet NaN.
    body[44..48].copy_from_slice(&[0x00, 0x00, 0xC0, 0x7F]);
    assert_eq!(
        StateDatagram::decode(&sealed(&body)),
        Err(CodecError::NonFinite {
            field: "joint position",
            index: 5,
            offset: 44,
            bits: 0x7FC0_0000
        })
    );
    let mut body = state_body();
    // Torque 4 (fore proximal) at 76 + 4 * 4 = 92 becomes +infinity.
    body[92..96].copy_from_slice(&[0x00, 0x00, 0x80, 0x7F]);
    assert!(matches!(
        StateDatagram::decode(&sealed(&body)),
        Err(CodecError::NonFinite {
            field: "joint torque",
            index: 4,
            offset: 92,
            ..
        })
    ));
    let mut cmd = move_body();
    cmd[64..68].copy_from_slice(&[0x00, 0x00, 0x80, 0xFF]); // force limit -infinity
    assert!(matches!(
        CommandDatagram::decode(&sealed(&cmd)),
        Err(CodecError::NonFinite {
            field: "force limit",
            offset: 64,
            ..
        })
    ));
}

#[test]
fn reserved_bits_and_bytes_must_be_zero() {
    let cases: [(usize, u8, &str); 3] = [
        (124, 0x12, "blocked bits"), // bit 4: no fifth finger
        (125, 0x07, "status bits"),  // bit 2 undefined
        (127, 0x01, "reserved"),
    ];
    for (offset, value, field) in &cases {
        let mut body = state_body();
        body[*offset] = *value;
        match StateDatagram::decode(&sealed(&body)) {
            Err(CodecError::ReservedBits {
                field: f,
                offset: o,
                ..
            }) => {
                assert_eq!((f, o), (*field, *offset));
            }
            other => panic!("byte {offset} = {value:#x}: {other:?}"),
        }
    }
    // The applied flag clear but the field non-zero.
    let mut body = state_body();
    body[125] = 0x01;
    assert!(matches!(
        StateDatagram::decode(&sealed(&body)),
        Err(CodecError::ReservedBits {
            field: "applied command (none applied)",
            offset: 20,
            value: 0x0A0B_0C0D
        })
    ));
    // A stop with a payload.
    let mut stop = [&b"HAND"[..], &[1, 0], &[3, 0], &[1, 0, 0, 0]].concat();
    stop.extend_from_slice(&[0u8; 56]);
    stop[40] = 0xAA;
    assert!(matches!(
        CommandDatagram::decode(&sealed(&stop)),
        Err(CodecError::ReservedBits {
            field: "stop payload",
            offset: 40,
            value: 0xAA
        })
    ));
}
