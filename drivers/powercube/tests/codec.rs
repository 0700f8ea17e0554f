//! Frames written out by hand from the protocol notes (hardware.md, "Amtec PW-070 pan-tilt"),
//! checked against the encoder and the decoder. Each BCC is worked out in the comment above it:
//! the 16-bit sum of both header bytes and the data, then low byte of `sum + (sum >> 8)`.

use rosie_powercube::frame::{Frame, FrameDecoder, FrameError};
use rosie_powercube::{Command, CubeState, MessageError, ModuleId, Param, Reply, Request};

fn id(n: u8) -> ModuleId {
    ModuleId::new(n).unwrap()
}

fn decode_one(bytes: &[u8]) -> Result<Frame, FrameError> {
    let mut d = FrameDecoder::new();
    let mut out: Vec<_> = d.feed(bytes).collect();
    assert_eq!(
        out.len(),
        1,
        "expected exactly one result from {bytes:02x?}"
    );
    out.remove(0)
}

/// SetMotion FRAMP to 0.5 rad for module 12.
/// H0 = (12 >> 3) | 4 = 0x05, H1 = ((12 & 7) << 5) + 6 = 0x86, data 0B 04 + 0.5f32 LE (00 00 00 3F).
/// sum = 0x05 + 0x86 + 0x0B + 0x04 + 0x3F = 5 + 134 + 11 + 4 + 63 = 217 = 0xD9, no carry: BCC 0xD9.
const FRAMP_HALF_12: [u8; 11] = [
    0x02, 0x05, 0x86, 0x0B, 0x04, 0x00, 0x00, 0x00, 0x3F, 0xD9, 0x03,
];

#[test]
fn framp_to_half_a_radian_for_module_12() {
    let request = Request::RampTo { position: 0.5 };
    assert_eq!(request.to_frame(id(12)).encode(), FRAMP_HALF_12);
    let frame = decode_one(&FRAMP_HALF_12).unwrap();
    assert_eq!(frame.module, id(12));
    assert_eq!(Request::from_frame(&frame).unwrap(), request);
}

/// FRAMP to -1.0 rad for module 12: -1.0f32 = 0xBF800000, LE 00 00 80 BF.
/// sum = 5 + 134 + 11 + 4 + 0x80 + 0xBF = 5 + 134 + 11 + 4 + 128 + 191 = 473 = 0x1D9;
/// 0x1D9 + (0x1D9 >> 8) = 0x1D9 + 1 = 0x1DA: BCC 0xDA (the carry step matters here).
#[test]
fn the_bcc_folds_the_carry_back_in() {
    let bytes = [
        0x02, 0x05, 0x86, 0x0B, 0x04, 0x00, 0x00, 0x80, 0xBF, 0xDA, 0x03,
    ];
    assert_eq!(
        Request::RampTo { position: -1.0 }.to_frame(id(12)).encode(),
        bytes
    );
    assert!(decode_one(&bytes).is_ok());
}

/// GetExtended ActPos (0x3C) of module 12: H0 0x05, H1 0x80 + 2 = 0x82, data 0A 3C.
/// sum = 5 + 130 + 10 + 60 = 205 = 0xCD.
#[test]
fn get_extended_actpos_for_module_12() {
    let bytes = [0x02, 0x05, 0x82, 0x0A, 0x3C, 0xCD, 0x03];
    let request = Request::GetExtended {
        param: Param::ActPos,
    };
    assert_eq!(request.to_frame(id(12)).encode(), bytes);
    assert_eq!(
        Request::from_frame(&decode_one(&bytes).unwrap()).unwrap(),
        request
    );
}

/// Module 12's answer: ActPos = 0.5 rad. A module's H0 has group 0x08: (12 >> 3) | 8 = 0x09.
/// H1 0x86, data 0A 3C 00 00 00 3F; sum = 9 + 134 + 10 + 60 + 63 = 276 = 0x114; + 1 = 0x115: BCC 0x15.
#[test]
fn a_modules_actpos_answer() {
    let bytes = [
        0x02, 0x09, 0x86, 0x0A, 0x3C, 0x00, 0x00, 0x00, 0x3F, 0x15, 0x03,
    ];
    let reply = Reply::float(Param::ActPos, 0.5);
    assert_eq!(reply.to_frame(id(12)).encode(), bytes);
    let frame = decode_one(&bytes).unwrap();
    assert_eq!(frame.module, id(12));
    let decoded = Reply::from_frame(&frame).unwrap();
    assert_eq!(decoded, reply);
    assert_eq!(decoded.as_f32(), Some(0.5));
}

/// Module 11's CubeState HOME_OK | RAMP_END = 0x00008002, LE 02 80 00 00.
/// H0 = (11 >> 3) | 8 = 0x09, H1 = (3 << 5) + 6 = 0x66; sum = 9 + 102 + 10 + 39 + 2 + 128 = 290 = 0x122;
/// + 1 = 0x123: BCC 0x23. The value's first byte, 0x02, goes out escaped as 10 82.
#[test]
fn a_modules_cubestate_answer() {
    let bytes = [
        0x02, 0x09, 0x66, 0x0A, 0x27, 0x10, 0x82, 0x80, 0x00, 0x00, 0x23, 0x03,
    ];
    assert_eq!(
        Reply::Parameter {
            param: Param::CubeState,
            raw: 0x8002
        }
        .to_frame(id(11))
        .encode(),
        bytes
    );
    let Reply::Parameter { param, raw } = Reply::from_frame(&decode_one(&bytes).unwrap()).unwrap()
    else {
        panic!("not a parameter answer");
    };
    assert_eq!(param, Param::CubeState);
    let state = CubeState(raw);
    assert!(state.arrived() && state.has(CubeState::HOME_OK) && !state.error());
    assert_eq!(state.to_string(), "0x00008002 (HOME_OK|RAMP_END)");
}

/// The ack of FRAMP from module 12: data 0B 04 64; H0 0x09, H1 0x80 + 3 = 0x83;
/// sum = 9 + 131 + 11 + 4 + 100 = 255 = 0xFF.
#[test]
fn the_framp_acknowledge() {
    let bytes = [0x02, 0x09, 0x83, 0x0B, 0x04, 0x64, 0xFF, 0x03];
    assert_eq!(Reply::RampStarted.to_frame(id(12)).encode(), bytes);
    assert_eq!(
        Reply::from_frame(&decode_one(&bytes).unwrap()).unwrap(),
        Reply::RampStarted
    );
    // An ack without the status byte is still the ack (the host library reads only the echo).
    // H1 0x82; sum = 9 + 130 + 11 + 4 = 154 = 0x9A.
    let short = [0x02, 0x09, 0x82, 0x0B, 0x04, 0x9A, 0x03];
    assert_eq!(
        Reply::from_frame(&decode_one(&short).unwrap()).unwrap(),
        Reply::RampStarted
    );
}

/// GetExtended CubeState of module 16: H0 = (16 >> 3) | 4 = 0x06, H1 = 0 + 2 = 0x02, which is
/// STX and goes out as 10 82. sum = 6 + 2 + 10 + 39 = 57 = 0x39.
#[test]
fn a_header_byte_that_needs_escaping() {
    let bytes = [0x02, 0x06, 0x10, 0x82, 0x0A, 0x27, 0x39, 0x03];
    let request = Request::GetExtended {
        param: Param::CubeState,
    };
    assert_eq!(request.to_frame(id(16)).encode(), bytes);
    let frame = decode_one(&bytes).unwrap();
    assert_eq!(frame.module, id(16));
    assert_eq!(Request::from_frame(&frame).unwrap(), request);
}

/// SetExtended TargetVel of module 12 with the value bytes 03 10 02 3F (f32 bits 0x3F021003):
/// data 08 4F 03 10 02 3F, each of 03, 10, 02 escaped as 10 83, 10 90, 10 82.
/// sum = 5 + 134 + 8 + 79 + 3 + 16 + 2 + 63 = 310 = 0x136; + 1 = 0x137: BCC 0x37.
#[test]
fn data_bytes_that_need_escaping() {
    let bytes = [
        0x02, 0x05, 0x86, 0x08, 0x4F, 0x10, 0x83, 0x10, 0x90, 0x10, 0x82, 0x3F, 0x37, 0x03,
    ];
    let request = Request::SetExtended {
        param: Param::TargetVel,
        value: f32::from_bits(0x3F02_1003),
    };
    assert_eq!(request.to_frame(id(12)).encode(), bytes);
    assert_eq!(
        Request::from_frame(&decode_one(&bytes).unwrap()).unwrap(),
        request
    );
}

/// Halt for module 11: H0 0x05, H1 0x60 + 1 = 0x61, data 02 (escaped 10 82).
/// sum = 5 + 97 + 2 = 104 = 0x68.
#[test]
fn halt_for_module_11() {
    let bytes = [0x02, 0x05, 0x61, 0x10, 0x82, 0x68, 0x03];
    assert_eq!(
        Request::Command(Command::Halt).to_frame(id(11)).encode(),
        bytes
    );
}

#[test]
fn bytes_split_anywhere_give_the_same_frame() {
    let mut d = FrameDecoder::new();
    let mut frames = Vec::new();
    for b in FRAMP_HALF_12 {
        frames.extend(d.push(b));
    }
    assert_eq!(frames.len(), 1);
    assert_eq!(
        frames[0].as_ref().unwrap(),
        &decode_one(&FRAMP_HALF_12).unwrap()
    );
}

#[test]
fn noise_before_a_frame_is_skipped() {
    let mut bytes = vec![0xFF, 0x00, 0x03, 0x10, 0x55];
    bytes.extend(FRAMP_HALF_12);
    let mut d = FrameDecoder::new();
    let out: Vec<_> = d.feed(&bytes).collect();
    assert_eq!(out.len(), 1);
    assert!(out[0].is_ok());
    assert_eq!(d.skipped(), 5);
}

/// Each corrupt frame gives its own error, and the next good frame still decodes.
#[test]
fn corrupt_frames_are_typed_errors_and_decoding_carries_on() {
    let mut bad_bcc = FRAMP_HALF_12;
    bad_bcc[9] = 0xD8;
    let bad_escape = [0x02, 0x05, 0x82, 0x10, 0x41, 0x3C, 0xCD, 0x03];
    // Twelve plain bytes before ETX: one more than the longest frame.
    let too_long = [
        0x02, 0x20, 0x21, 0x22, 0x23, 0x24, 0x25, 0x26, 0x27, 0x28, 0x29, 0x2A, 0x2B, 0x03,
    ];
    // Declares 6 data bytes, carries 2. sum 5 + 0x86 + 10 + 60 = 209 = 0xD1.
    let wrong_length = [0x02, 0x05, 0x86, 0x0A, 0x3C, 0xD1, 0x03];
    // Group bits 0x0C: neither host nor module. sum 0x0D + 0x82 + 10 + 60 = 213 = 0xD5.
    let bad_header = [0x02, 0x0D, 0x82, 0x0A, 0x3C, 0xD5, 0x03];
    let cut_off = [0x02, 0x05, 0x82, 0x0A];
    let mut stream = Vec::new();
    for part in [
        &bad_bcc[..],
        &bad_escape,
        &too_long,
        &wrong_length,
        &bad_header,
        &cut_off,
        &FRAMP_HALF_12,
    ] {
        stream.extend_from_slice(part);
    }
    let out: Vec<_> = FrameDecoder::new().feed(&stream).collect();
    assert_eq!(
        out[..6],
        [
            Err(FrameError::Checksum {
                module: 12,
                received: 0xD8,
                computed: 0xD9
            }),
            Err(FrameError::Escape {
                byte: 0x41,
                offset: 4
            }),
            Err(FrameError::TooLong { limit: 11 }),
            Err(FrameError::Length {
                declared: 6,
                actual: 2
            }),
            Err(FrameError::Header { byte: 0x0D }),
            Err(FrameError::Unterminated { received: 3 }),
        ]
    );
    assert_eq!(out.len(), 7);
    assert_eq!(
        Request::from_frame(out[6].as_ref().unwrap()).unwrap(),
        Request::RampTo { position: 0.5 }
    );
}

#[test]
fn data_that_is_not_a_known_message_is_a_typed_error() {
    assert_eq!(Request::from_payload(&[]), Err(MessageError::Empty));
    assert_eq!(
        Request::from_payload(&[0x33]),
        Err(MessageError::UnknownCommand { byte: 0x33 })
    );
    assert_eq!(
        Request::from_payload(&[0x0A, 0x99]),
        Err(MessageError::UnknownParameter {
            command: 0x0A,
            byte: 0x99
        })
    );
    assert_eq!(
        Request::from_payload(&[0x0B, 0x07, 0, 0, 0, 0]),
        Err(MessageError::UnknownMotionMode { byte: 0x07 })
    );
    assert_eq!(
        Request::from_payload(&[0x08, 0x4F, 0]),
        Err(MessageError::Length {
            command: 0x08,
            expected: 6,
            actual: 3
        })
    );
    assert_eq!(
        Reply::from_payload(&[0x0A, 0x3C, 0, 0]),
        Err(MessageError::Length {
            command: 0x0A,
            expected: 6,
            actual: 4
        })
    );
    assert!(ModuleId::new(32).is_err());
}
