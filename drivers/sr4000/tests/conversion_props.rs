//! Properties of the frame conversion on arbitrary input: it never panics, it gives either a
//! frame of exactly the right size or a typed error, and on well-sized input every pixel obeys
//! the documented rules (dropped exactly when it has no return, kept points turned into the
//! optical frame, confidence scaled into 0..1).

use std::time::Duration;

use proptest::prelude::*;
use rosie_sr4000::axes::{optical_to_sr, sr_to_optical};
use rosie_sr4000::{Address, FrameError, MAX_SIDE, RawFrame, convert_frame};

/// Buffers for a `width x height` frame whose lengths are each either right or off.
#[derive(Debug, Clone)]
struct Buffers {
    width: usize,
    height: usize,
    distance: Vec<u16>,
    amplitude: Vec<u16>,
    confidence: Vec<u16>,
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
}

impl Buffers {
    fn raw(&self) -> RawFrame<'_> {
        RawFrame {
            width: self.width,
            height: self.height,
            distance: &self.distance,
            amplitude: &self.amplitude,
            confidence: &self.confidence,
            x: &self.x,
            y: &self.y,
            z: &self.z,
        }
    }
}

/// A distance that is often one of the two special values.
fn distance() -> impl Strategy<Value = u16> {
    prop_oneof![Just(0u16), Just(0xFFFF), any::<u16>()]
}

/// A coordinate that is often plain and sometimes NaN, infinite or non-positive.
fn coordinate() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -6.0f32..6.0,
        1 => proptest::num::f32::ANY,
        1 => Just(0.0f32),
    ]
}

/// A length: usually the right one, sometimes off by a little or a lot.
fn length(n: usize) -> impl Strategy<Value = usize> {
    prop_oneof![
        6 => Just(n),
        1 => 0..n + 3,
    ]
}

fn buffers() -> impl Strategy<Value = Buffers> {
    (0usize..24, 0usize..24)
        .prop_flat_map(|(w, h)| {
            let n = w * h;
            (
                Just((w, h)),
                (length(n), length(n), length(n)),
                (length(n), length(n), length(n)),
            )
        })
        .prop_flat_map(|((w, h), (ld, la, lc), (lx, ly, lz))| {
            (
                Just((w, h)),
                proptest::collection::vec(distance(), ld),
                proptest::collection::vec(any::<u16>(), la),
                proptest::collection::vec(any::<u16>(), lc),
                proptest::collection::vec(coordinate(), lx),
                proptest::collection::vec(coordinate(), ly),
                proptest::collection::vec(coordinate(), lz),
            )
        })
        .prop_map(
            |((width, height), distance, amplitude, confidence, x, y, z)| Buffers {
                width,
                height,
                distance,
                amplitude,
                confidence,
                x,
                y,
                z,
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn arbitrary_buffers_give_a_right_sized_frame_or_a_typed_error(
        b in buffers(),
        min_confidence in 0.0f32..=1.0,
    ) {
        let n = b.width * b.height;
        let lengths = [
            b.distance.len(), b.amplitude.len(), b.confidence.len(),
            b.x.len(), b.y.len(), b.z.len(),
        ];
        match convert_frame(&b.raw(), min_confidence, Duration::from_millis(3)) {
            Ok(frame) => {
                prop_assert!(n > 0);
                prop_assert!(lengths.iter().all(|&l| l == n));
                prop_assert_eq!((frame.width, frame.height), (b.width, b.height));
                prop_assert_eq!(frame.points.len(), n);
                prop_assert_eq!(frame.amplitude.len(), n);
                prop_assert_eq!(frame.confidence.len(), n);
                prop_assert_eq!(frame.stamp, Duration::from_millis(3));
                for i in 0..n {
                    let (d, a, c) = (b.distance[i], b.amplitude[i], b.confidence[i]);
                    let (x, y, z) = (b.x[i], b.y[i], b.z[i]);
                    let conf = f32::from(c) / 65535.0;
                    let has_return = d != 0 && d != 0xFFFF && conf >= min_confidence
                        && x.is_finite() && y.is_finite() && z.is_finite() && z > 0.0;
                    if has_return {
                        prop_assert_eq!(frame.points[i], [-x, -y, z]);
                        prop_assert_eq!(frame.amplitude[i], f32::from(a));
                        prop_assert_eq!(frame.confidence[i], conf);
                        prop_assert!((0.0..=1.0).contains(&frame.confidence[i]));
                    } else {
                        prop_assert!(frame.points[i].iter().all(|v| v.is_nan()));
                        prop_assert_eq!(frame.amplitude[i], 0.0);
                        prop_assert_eq!(frame.confidence[i], 0.0);
                    }
                }
            }
            Err(FrameError::Size { .. }) => prop_assert_eq!(n, 0),
            Err(FrameError::Length { expected, actual, .. }) => {
                prop_assert_eq!(expected, n);
                prop_assert_ne!(actual, n);
                prop_assert!(lengths.contains(&actual));
            }
            Err(other) => prop_assert!(false, "unexpected error {}", other),
        }
    }

    #[test]
    fn huge_sizes_are_refused_without_allocating(
        width in 0usize..=usize::MAX,
        height in 0usize..=usize::MAX,
        len in 0usize..8,
    ) {
        let d = vec![1u16; len];
        let c = vec![1.0f32; len];
        let raw = RawFrame {
            width, height,
            distance: &d, amplitude: &d, confidence: &d,
            x: &c, y: &c, z: &c,
        };
        let result = convert_frame(&raw, 0.0, Duration::ZERO);
        if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
            prop_assert!(matches!(result, Err(FrameError::Size { .. })), "{:?}", result.err());
        } else {
            // Within the limits: right-sized buffers convert, others are a length error.
            prop_assert_eq!(result.is_ok(), width * height == len);
        }
    }

    #[test]
    fn the_axis_mapping_round_trips(p in proptest::array::uniform3(-100.0f32..100.0)) {
        prop_assert_eq!(optical_to_sr(sr_to_optical(p)), p);
        prop_assert_eq!(sr_to_optical(optical_to_sr(p)), p);
    }

    #[test]
    fn any_address_text_parses_or_is_a_typed_error(s in "\\PC{0,40}") {
        if let Ok(address) = s.parse::<Address>() {
            // What parses prints as something that parses back to the same address.
            prop_assert_eq!(address.to_string().parse::<Address>().ok(), Some(address));
        }
    }

    #[test]
    fn usb_serials_round_trip(serial in any::<u32>()) {
        let address = Address::Usb(serial);
        prop_assert_eq!(address.to_string().parse::<Address>().ok(), Some(address));
    }
}
