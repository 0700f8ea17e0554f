//! A recording read back with the `mcap` crate's own reader (not ours): every channel, every
//! message in order, the schemas Foxglove's, the drops counted, a cut file recovered.

use std::collections::BTreeMap;
use std::time::Duration;

use rosie_record::messages::Log;
use rosie_record::{Json, Protobuf, Recorder, RecorderConfig, Schema, read_summary, recover};
use serde::Serialize;

#[derive(Serialize)]
struct Joints {
    position: [f64; 7],
}

fn joints_schema() -> Schema {
    Schema::json(
        "test.Joints",
        &serde_json::json!({
            "type": "object",
            "properties": { "position": { "type": "array", "items": { "type": "number" } } }
        }),
    )
}

fn config() -> RecorderConfig {
    RecorderConfig {
        epoch_since_1970: Duration::from_secs(1_700_000_000),
        ..Default::default()
    }
}

#[test]
fn every_message_of_every_channel_comes_back_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let rec = Recorder::create(&path, config()).unwrap();
    // A queue long enough for the whole burst: the publisher below runs far faster than 500 Hz.
    let joints = rec
        .channel_with_capacity::<Json<Joints>>("/arm/joints", joints_schema(), 8192)
        .unwrap();
    let log = rec
        .channel::<Protobuf<Log>>("/log", Protobuf::<Log>::schema())
        .unwrap();
    let _silent = rec
        .channel::<Json<Joints>>("/arm/silent", joints_schema())
        .unwrap();
    rec.attach(
        "tree.yaml",
        "application/yaml",
        Duration::ZERO,
        b"root: x".to_vec(),
    );
    rec.metadata(
        "rosie.run",
        BTreeMap::from([("seed".to_string(), "7".to_string())]),
    );
    // Two publishers at once, as the arm's cycle and the tree are.
    std::thread::scope(|s| {
        s.spawn(|| {
            for k in 0..5000u32 {
                joints.log(
                    Duration::from_millis(2 * u64::from(k)),
                    Joints {
                        position: [f64::from(k); 7],
                    },
                );
            }
        });
        s.spawn(|| {
            for k in 0..300u32 {
                log.log(
                    Duration::from_millis(u64::from(k)),
                    Log {
                        message: format!("line {k}"),
                        level: 2,
                        ..Default::default()
                    },
                );
            }
        });
    });
    let done = rec.finish().unwrap();
    assert_eq!(done.messages, 5300, "{:?}", done.dropped);
    assert!(done.dropped.is_empty());

    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    assert_eq!(topics.len(), 3, "{topics:?}");
    assert!(topics.contains(&"/arm/silent"));
    let mut seen: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        seen.entry(m.channel.topic.clone())
            .or_default()
            .push(m.log_time);
        match m.channel.topic.as_str() {
            "/arm/joints" => {
                let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
                assert_eq!(v["position"].as_array().unwrap().len(), 7);
                assert_eq!(m.channel.message_encoding, "json");
                assert_eq!(m.channel.schema.as_ref().unwrap().encoding, "jsonschema");
            }
            "/log" => {
                let schema = m.channel.schema.as_ref().unwrap();
                assert_eq!(schema.name, "foxglove.Log");
                assert_eq!(schema.encoding, "protobuf");
                let decoded = <Log as foxglove::Decode>::decode(&m.data[..]).unwrap();
                assert!(decoded.message.starts_with("line "));
            }
            other => panic!("unexpected topic {other}"),
        }
    }
    let j = &seen["/arm/joints"];
    assert_eq!(j.len(), 5000);
    assert_eq!(j[0], 1_700_000_000_000_000_000);
    assert!(j.windows(2).all(|w| w[0] < w[1]), "per-channel order kept");
    assert_eq!(seen["/log"].len(), 300);

    let info = read_summary(&path).unwrap();
    let counts: BTreeMap<&str, u64> = info
        .channels
        .iter()
        .map(|c| (c.topic.as_str(), c.messages))
        .collect();
    assert_eq!(counts["/arm/joints"], 5000);
    assert_eq!(counts["/arm/silent"], 0);
    assert_eq!(info.attachments[0].0, "tree.yaml");
    assert_eq!(info.metadata["rosie.run"]["seed"], "7");
    assert_eq!(info.metadata["rosie.recording"]["dropped"], "0");
    assert_eq!(
        info.metadata["rosie.recording"]["published /arm/joints"],
        "5000"
    );
}

#[test]
fn a_full_queue_drops_and_counts_never_blocks() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    // A queue of 8 and a writer that sleeps 200 ms between drains: most of a burst is dropped.
    let rec = Recorder::create(
        &path,
        RecorderConfig {
            queue_capacity: 8,
            poll: Duration::from_millis(200),
            ..config()
        },
    )
    .unwrap();
    let joints = rec
        .channel::<Json<Joints>>("/arm/joints", joints_schema())
        .unwrap();
    // Let the writer go to sleep on an empty queue first.
    std::thread::sleep(Duration::from_millis(50));
    for k in 0..1000u32 {
        joints.log(
            Duration::from_millis(u64::from(k)),
            Joints { position: [0.0; 7] },
        );
    }
    let dropped = joints.dropped();
    assert!(dropped > 0);
    let done = rec.finish().unwrap();
    assert_eq!(done.dropped, vec![("/arm/joints".to_string(), dropped)]);
    assert_eq!(done.messages + dropped, 1000);
    let info = read_summary(&path).unwrap();
    assert_eq!(
        info.metadata["rosie.recording"]["dropped"],
        dropped.to_string()
    );
    assert_eq!(info.channels[0].messages, 1000 - dropped);
}

#[test]
fn a_cut_file_is_recovered_up_to_its_last_closed_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let rec = Recorder::create(
        &path,
        RecorderConfig {
            flush_every: Duration::from_millis(1),
            ..config()
        },
    )
    .unwrap();
    let joints = rec
        .channel::<Json<Joints>>("/arm/joints", joints_schema())
        .unwrap();
    for k in 0..2000u32 {
        joints.log(
            Duration::from_millis(u64::from(k)),
            Joints {
                position: [f64::from(k); 7],
            },
        );
        if k % 100 == 0 {
            std::thread::sleep(Duration::from_millis(3));
        }
    }
    rec.finish().unwrap();
    let whole = std::fs::read(&path).unwrap();
    // Cut at 70 %: the summary, the indexes and the tail of the data are gone.
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &whole[..whole.len() * 7 / 10]).unwrap();
    assert!(matches!(
        read_summary(&cut),
        Err(rosie_record::RecordError::NoSummary { .. })
    ));
    let fixed = dir.path().join("fixed.mcap");
    let r = recover(&cut, &fixed).unwrap();
    assert!(r.stopped.is_some());
    assert!(r.messages > 500 && r.messages < 2000, "{r:?}");
    let info = read_summary(&fixed).unwrap();
    assert_eq!(info.channels[0].messages, r.messages);
    // Every recovered message is one of the first, in order.
    let bytes = std::fs::read(&fixed).unwrap();
    let times: Vec<u64> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap().log_time)
        .collect();
    assert_eq!(times.len() as u64, r.messages);
    assert!(times.windows(2).all(|w| w[1] == w[0] + 1_000_000));
    // Recovering a whole file keeps everything.
    let again = dir.path().join("again.mcap");
    let r = recover(&path, &again).unwrap();
    assert_eq!(r.messages, 2000);
    assert!(r.stopped.is_none(), "{r:?}");
    // Garbage is an error or an empty recovery, never a panic.
    let junk = dir.path().join("junk.mcap");
    std::fs::write(&junk, b"\x89MCAP0\r\nnot really").unwrap();
    let out = dir.path().join("junk-fixed.mcap");
    let r = recover(&junk, &out).unwrap();
    assert_eq!(r.messages, 0);
    assert!(r.stopped.is_some());
}

#[test]
fn an_existing_file_is_never_overwritten() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    std::fs::write(&path, b"keep me").unwrap();
    assert!(Recorder::create(&path, config()).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), b"keep me");
}
