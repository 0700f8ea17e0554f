//! The tree's channels in a mission log hold exactly what the observers saw: the structure, every
//! transition in order, every write, the notices and the outcome, read back with the `mcap`
//! crate's reader.

use super::harness::*;
use rosie_executive::tree_recording::{NOTICES, OUTCOME, STRUCTURE, TRANSITIONS, WRITES};
use rosie_executive::*;
use rosie_record::{Recorder as MissionRecorder, RecorderConfig};

#[tokio::test(start_paused = true)]
async fn the_file_holds_the_observers_sequence() {
    let w = World::new();
    let yaml = main_tree(
        r#"Sequence:
  children:
    - SetBlackboard: { value: "3", output_key: "{n}" }
    - RetryUntilSuccessful:
        num_attempts: 3
        child:
          Sequence:
            - Sleep: { msec: 50 }
            - AlwaysFailure
    - Sleep: { msec: 20 }"#,
    );
    let mut tree = w.tree(&yaml, tokio_clock());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.mcap");
    let rec = MissionRecorder::create(&path, RecorderConfig::default()).unwrap();
    tree.observe(Box::new(tree_recording::TreeRecording::new(&rec).unwrap()));
    let seen = record(&mut tree);
    let outcome = run_to_end(&mut tree).await;
    assert_eq!(outcome, RunOutcome::Finished(Status::Failure));
    rec.finish().unwrap();

    let expected = transitions(&tree, &seen);
    let bytes = std::fs::read(&path).unwrap();
    let mut got = Vec::new();
    let mut writes = 0;
    let mut structure = None;
    let mut outcome = None;
    let mut notices = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        match m.channel.topic.as_str() {
            TRANSITIONS => got.push(format!(
                "{} {}->{}",
                v["path"].as_str().unwrap(),
                v["from"].as_str().unwrap(),
                v["to"].as_str().unwrap()
            )),
            WRITES => writes += 1,
            STRUCTURE => structure = Some(v),
            OUTCOME => outcome = Some(v),
            NOTICES => notices += 1,
            other => panic!("{other}"),
        }
    }
    assert!(!expected.is_empty());
    assert_eq!(got, expected);
    let expected_writes = seen
        .events()
        .iter()
        .filter(|e| matches!(e, Recorded::Write { .. }))
        .count();
    assert_eq!(writes, expected_writes);
    let expected_notices = seen
        .events()
        .iter()
        .filter(|e| matches!(e, Recorded::Notice { .. }))
        .count();
    assert_eq!(notices, expected_notices);
    let structure = structure.expect("the structure");
    assert_eq!(
        structure["nodes"].as_array().unwrap().len(),
        tree.info().nodes().len()
    );
    assert_eq!(outcome.expect("the outcome")["status"], "failure");
}
