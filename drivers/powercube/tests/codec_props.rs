//! Properties of the codec over arbitrary input: the decoder never panics and never yields a
//! frame that does not re-encode to itself; every request and reply round-trips through bytes;
//! escaping never leaves a bare STX or ETX inside a frame.

use proptest::prelude::*;
use rosie_powercube::frame::{ETX, Frame, FrameDecoder, STX};
use rosie_powercube::{Command, ModuleId, Param, Reply, Request};

fn module() -> impl Strategy<Value = ModuleId> {
    (0u8..=31).prop_map(|n| ModuleId::new(n).unwrap())
}

fn param() -> impl Strategy<Value = Param> {
    proptest::sample::select(Param::ALL.to_vec())
}

fn command() -> impl Strategy<Value = Command> {
    prop_oneof![
        Just(Command::Reset),
        Just(Command::Home),
        Just(Command::Halt)
    ]
}

/// Any f32 bit pattern, NaNs included.
fn any_f32() -> impl Strategy<Value = f32> {
    any::<u32>().prop_map(f32::from_bits)
}

fn request() -> impl Strategy<Value = Request> {
    prop_oneof![
        command().prop_map(Request::Command),
        (param(), any_f32()).prop_map(|(param, value)| Request::SetExtended { param, value }),
        param().prop_map(|param| Request::GetExtended { param }),
        any_f32().prop_map(|position| Request::RampTo { position }),
    ]
}

fn reply() -> impl Strategy<Value = Reply> {
    prop_oneof![
        command().prop_map(Reply::CommandDone),
        param().prop_map(Reply::ParameterSet),
        (param(), any::<u32>()).prop_map(|(param, raw)| Reply::Parameter { param, raw }),
        Just(Reply::RampStarted),
    ]
}

fn decode_all(bytes: &[u8]) -> Vec<Frame> {
    FrameDecoder::new()
        .feed(bytes)
        .filter_map(Result::ok)
        .collect()
}

fn assert_framed(bytes: &[u8]) {
    assert_eq!(bytes.first(), Some(&STX));
    assert_eq!(bytes.last(), Some(&ETX));
    let inner = &bytes[1..bytes.len() - 1];
    assert!(
        !inner.iter().any(|&b| b == STX || b == ETX),
        "bare STX/ETX inside {bytes:02x?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn no_input_makes_the_decoder_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let mut d = FrameDecoder::new();
        for frame in d.feed(&bytes).filter_map(Result::ok) {
            // Whatever it accepts is a well-formed frame: it encodes back to bytes that decode to it.
            prop_assert_eq!(decode_all(&frame.encode()), vec![frame]);
            let _ = Request::from_frame(&frame);
            let _ = Reply::from_frame(&frame);
        }
    }

    #[test]
    fn frames_survive_noise_and_any_chunking(
        requests in proptest::collection::vec((module(), request()), 1..8),
        noise in proptest::collection::vec(any::<u8>().prop_filter("not STX", |b| *b != STX), 0..20),
        cuts in proptest::collection::vec(1usize..16, 0..40),
    ) {
        let mut stream = noise.clone();
        for (m, r) in &requests {
            stream.extend(r.to_frame(*m).encode());
        }
        let mut d = FrameDecoder::new();
        let mut got = Vec::new();
        let mut rest = &stream[..];
        for cut in cuts {
            let (chunk, tail) = rest.split_at(cut.min(rest.len()));
            got.extend(d.feed(chunk).filter_map(Result::ok));
            rest = tail;
        }
        got.extend(d.feed(rest).filter_map(Result::ok));
        let want: Vec<Frame> = requests.iter().map(|(m, r)| r.to_frame(*m)).collect();
        // Noise without STX may still hold an ETX or escape; frames start at their own STX.
        prop_assert_eq!(got, want);
    }

    #[test]
    fn every_request_round_trips(m in module(), r in request()) {
        let bytes = r.to_frame(m).encode();
        assert_framed(&bytes);
        let frames = decode_all(&bytes);
        prop_assert_eq!(frames.len(), 1);
        prop_assert_eq!(frames[0].module, m);
        let back = Request::from_frame(&frames[0]).unwrap();
        // Compared as bytes, so NaN payloads count as equal when their bits are.
        prop_assert_eq!(back.to_payload(), r.to_payload());
        prop_assert!(Reply::from_frame(&frames[0]).is_err(), "a request decoded as a reply");
    }

    #[test]
    fn every_reply_round_trips(m in module(), r in reply()) {
        let bytes = r.to_frame(m).encode();
        assert_framed(&bytes);
        let frames = decode_all(&bytes);
        prop_assert_eq!(frames.len(), 1);
        prop_assert_eq!(frames[0].module, m);
        prop_assert_eq!(Reply::from_frame(&frames[0]).unwrap(), r);
    }

    #[test]
    fn escaping_never_leaves_a_bare_control_byte(m in module(), data in proptest::collection::vec(any::<u8>(), 0..=8)) {
        let frame = Frame {
            direction: rosie_powercube::frame::Direction::ToModule,
            module: m,
            payload: rosie_powercube::frame::Payload::new(&data).unwrap(),
        };
        let bytes = frame.encode();
        assert_framed(&bytes);
        prop_assert_eq!(decode_all(&bytes), vec![frame]);
    }

    #[test]
    fn a_flipped_byte_is_an_error_or_a_frame_not_a_panic(
        m in module(), r in request(), at in any::<prop::sample::Index>(), flip in 1u8..=255,
    ) {
        let mut bytes = r.to_frame(m).encode();
        let i = at.index(bytes.len());
        bytes[i] ^= flip;
        let results: Vec<_> = FrameDecoder::new().feed(&bytes).collect();
        prop_assert!(results.len() <= 2);
    }
}
