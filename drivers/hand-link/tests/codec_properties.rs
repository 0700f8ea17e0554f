//! Properties of the codec over generated input: no decoder panics on any bytes, every datagram
//! round-trips, and any single flipped bit is rejected.

use proptest::prelude::*;
use rosie_hand_link::{Command, CommandDatagram, FaultFlags, Sequence, StateDatagram};

fn finite() -> impl Strategy<Value = f32> {
    prop_oneof![
        -1.0e6f32..1.0e6f32,
        Just(0.0f32),
        Just(-0.0f32),
        Just(f32::MAX),
        Just(f32::MIN_POSITIVE)
    ]
}

prop_compose! {
    fn state()(
        sequence in any::<u32>(),
        controller_time_us in any::<u64>(),
        applied in proptest::option::of(any::<u32>()),
        joints in proptest::array::uniform13(finite()),
        torques in proptest::array::uniform4(proptest::array::uniform3(finite())),
        blocked in proptest::array::uniform4(any::<bool>()),
        settled in any::<bool>(),
        faults in any::<u32>(),
    ) -> StateDatagram {
        StateDatagram {
            sequence: Sequence::new(sequence),
            controller_time_us,
            applied: applied.map(Sequence::new),
            joints,
            torques,
            blocked,
            settled,
            faults: FaultFlags::from_bits(faults),
        }
    }
}

fn command() -> impl Strategy<Value = CommandDatagram> {
    let kind = prop_oneof![
        (proptest::array::uniform13(finite()), finite()).prop_map(|(targets, force_limit)| {
            Command::Move {
                targets,
                force_limit,
            }
        }),
        Just(Command::Stop),
        Just(Command::Ping),
    ];
    (any::<u32>(), kind).prop_map(|(s, command)| CommandDatagram {
        sequence: Sequence::new(s),
        command,
    })
}

/// Bytes of exactly `size` with a valid frame (magic, version 1, `kind`, CRC) around random
/// content, so the decoders' field checks are exercised, not only the frame's.
fn framed(size: usize) -> impl Strategy<Value = Vec<u8>> {
    (proptest::collection::vec(any::<u8>(), size - 4), 0u16..6).prop_map(move |(mut v, kind)| {
        v[0..4].copy_from_slice(b"HAND");
        v[4..6].copy_from_slice(&1u16.to_le_bytes());
        v[6..8].copy_from_slice(&kind.to_le_bytes());
        let crc = crc32fast::hash(&v);
        v.extend_from_slice(&crc.to_le_bytes());
        v
    })
}

proptest! {
    #[test]
    fn decoding_arbitrary_bytes_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = StateDatagram::decode(&bytes);
        let _ = CommandDatagram::decode(&bytes);
    }

    #[test]
    fn decoding_well_framed_random_content_never_panics(
        state_bytes in framed(StateDatagram::SIZE),
        command_bytes in framed(CommandDatagram::SIZE),
    ) {
        let _ = StateDatagram::decode(&state_bytes);
        let _ = CommandDatagram::decode(&command_bytes);
    }

    #[test]
    fn state_datagrams_round_trip(s in state()) {
        prop_assert_eq!(StateDatagram::decode(&s.encode()), Ok(s));
    }

    #[test]
    fn command_datagrams_round_trip(c in command()) {
        prop_assert_eq!(CommandDatagram::decode(&c.encode()), Ok(c));
    }

    #[test]
    fn any_flipped_bit_of_a_state_is_rejected(s in state(), bit in 0..StateDatagram::SIZE * 8) {
        let mut bytes = s.encode();
        bytes[bit / 8] ^= 1 << (bit % 8);
        prop_assert!(StateDatagram::decode(&bytes).is_err());
    }

    #[test]
    fn any_flipped_bit_of_a_command_is_rejected(c in command(), bit in 0..CommandDatagram::SIZE * 8) {
        let mut bytes = c.encode();
        bytes[bit / 8] ^= 1 << (bit % 8);
        prop_assert!(CommandDatagram::decode(&bytes).is_err());
    }
}
