//! Test doubles from a YAML file: a mission tree runs without its real skills.

use crate::harness::*;
use rosie_executive::*;

#[tokio::test(start_paused = true)]
async fn doubles_script_statuses_delays_and_outputs() {
    let w = World::new();
    let doubles = parse_doubles(
        "d.yaml",
        "doubles:\n  - match: \"**/grasp\"\n    statuses: [failure, success]\n    delay_ms: 100\n  - match: \"**/measure\"\n    outputs: { out: 21 }\n",
    )
    .unwrap();
    let yaml = main_tree(
        "Sequence:\n  - RetryUntilSuccessful:\n      num_attempts: 3\n      child: { Work: { id: real, ms: 99999, name: grasp } }\n  - Double: { value: 1, out: \"{m}\", name: measure }\n  - Double: { value: \"{m}\", out: \"{twice}\" }",
    );
    let mut tree = w.try_tree(&yaml, tokio_clock(), &doubles).unwrap();
    let start = tokio::time::Instant::now();
    assert_eq!(
        run_to_end(&mut tree).await,
        RunOutcome::Finished(Status::Success)
    );
    assert_eq!(
        start.elapsed().as_millis(),
        200,
        "two scripted runs of 100 ms"
    );
    assert!(
        w.log.events().is_empty(),
        "the real node never ran: {:?}",
        w.log.events()
    );
    let bb = tree.blackboard();
    assert_eq!(
        bb.get_as::<f64>(bb.find("main", "twice").unwrap()),
        Ok(&42.0)
    );
    assert!(tree.info().find("main/Sequence/measure").unwrap().double);
}

#[test]
fn a_double_that_matches_nothing_is_an_error() {
    let w = World::new();
    let doubles = [Double::new(
        "**/aproach",
        &[Status::Success],
        Default::default(),
    )];
    let err = w
        .try_tree(
            &main_tree("Count: { id: a, name: approach }"),
            tokio_clock(),
            &doubles,
        )
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("double `**/aproach` matches no node; did you mean `approach`?"),
        "{err}"
    );
}
