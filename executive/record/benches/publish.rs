//! The cost of one publish on the real-time side (`Channel::log` of a 500 Hz arm sample), with
//! the writer thread draining beside it.

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use rosie_record::{Json, Recorder, RecorderConfig, Schema};
use serde::Serialize;

#[derive(Clone, Copy, Serialize)]
struct Sample {
    q: [f64; 7],
    q_command: [f64; 7],
    torque_external: [f64; 7],
    commanding: bool,
}

fn publish(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("rosie-bench-publish-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let rec = Recorder::create(&dir.join("b.mcap"), RecorderConfig::default()).expect("recorder");
    let ch = rec
        .channel_with_capacity::<Json<Sample>>(
            "/arm/state",
            Schema::json("rosie.ArmState", &serde_json::json!({"type": "object"})),
            8192,
        )
        .expect("channel");
    let s = Sample {
        q: [0.1; 7],
        q_command: [0.2; 7],
        torque_external: [0.3; 7],
        commanding: true,
    };
    // Timed in blocks of 4096 publishes, each into a queue the writer has emptied (untimed in
    // between): a queue that is not full, as it is on the robot.
    c.bench_function("publish an arm sample", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut k = 0u64;
            while k < iters {
                while ch.queued() > 0 {
                    std::thread::yield_now();
                }
                let block = (iters - k).min(4096);
                let t0 = std::time::Instant::now();
                for _ in 0..block {
                    k += 1;
                    ch.log(Duration::from_micros(2000 * k), s);
                }
                total += t0.elapsed();
            }
            total
        })
    });
    assert_eq!(ch.dropped(), 0, "the bench filled the queue");
    drop(rec);
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, publish);
criterion_main!(benches);
