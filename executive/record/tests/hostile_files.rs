//! A corrupt recording is an error, never a panic, an abort or a huge allocation: `rosie log info`
//! and `rosie log recover` read whatever file a user points them at.

use std::time::Duration;

use proptest::prelude::*;
use rosie_record::{
    Json, Recorder, RecorderConfig, Schema, read_attachment, read_messages, read_summary, recover,
};

/// A small real recording to mutate.
fn sample() -> Vec<u8> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s.mcap");
    let rec = Recorder::create(
        &path,
        RecorderConfig {
            flush_every: Duration::ZERO,
            ..Default::default()
        },
    )
    .unwrap();
    let ch = rec
        .channel::<Json<u32>>(
            "/n",
            Schema::json("n", &serde_json::json!({"type": "integer"})),
        )
        .unwrap();
    rec.attach("a.txt", "text/plain", Duration::ZERO, b"hello".to_vec());
    for k in 0..200 {
        ch.log(Duration::from_millis(k), k as u32);
        if k % 50 == 0 {
            std::thread::sleep(Duration::from_millis(2));
        }
    }
    rec.finish().unwrap();
    std::fs::read(&path).unwrap()
}

fn read_both(bytes: &[u8]) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.mcap");
    std::fs::write(&path, bytes).unwrap();
    let _ = read_summary(&path);
    let _ = read_messages(&path, &|_| true);
    let _ = read_attachment(&path, "a.txt");
    let _ = recover(&path, &dir.path().join("y.mcap"));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn flipped_bytes(flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..16)) {
        let mut bytes = sample_cached().to_vec();
        for (at, value) in flips {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        read_both(&bytes);
    }

    #[test]
    fn cut_anywhere(at in any::<prop::sample::Index>()) {
        let bytes = sample_cached();
        read_both(&bytes[..at.index(bytes.len())]);
    }

    #[test]
    fn garbage(bytes in proptest::collection::vec(any::<u8>(), 0..4096)) {
        let mut with_magic = b"\x89MCAP0\r\n".to_vec();
        with_magic.extend_from_slice(&bytes);
        read_both(&with_magic);
        read_both(&bytes);
    }
}

fn sample_cached() -> &'static [u8] {
    static SAMPLE: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    SAMPLE.get_or_init(sample)
}

#[test]
fn huge_length_fields_are_refused_without_allocating() {
    // A record claiming 2^62 bytes right after the magic, then the same in a chunk header.
    let mut bytes = b"\x89MCAP0\r\n".to_vec();
    bytes.push(0x06); // chunk
    bytes.extend_from_slice(&(1u64 << 62).to_le_bytes());
    bytes.extend_from_slice(&[0u8; 64]);
    read_both(&bytes);
    let mut bytes = b"\x89MCAP0\r\n".to_vec();
    bytes.push(0x06);
    bytes.extend_from_slice(&64u64.to_le_bytes());
    bytes.extend_from_slice(&0u64.to_le_bytes()); // start
    bytes.extend_from_slice(&0u64.to_le_bytes()); // end
    bytes.extend_from_slice(&(1u64 << 62).to_le_bytes()); // uncompressed size
    bytes.extend_from_slice(&[0u8; 40]);
    read_both(&bytes);
}
