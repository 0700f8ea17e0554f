//! How long a publish takes on the real-time side: the time of each `Channel::log` of a 500 Hz
//! arm sample (three 7-vectors and a flag) while the writer thread drains and writes the file
//! beside it. Prints the distribution; BENCHMARKS.md quotes it.
//!
//! `cargo run --release -p rosie-record --example tap_latency`

use std::time::{Duration, Instant};

use rosie_record::{Json, Recorder, RecorderConfig, Schema};
use serde::Serialize;

#[derive(Clone, Copy, Serialize)]
struct Sample {
    q: [f64; 7],
    q_command: [f64; 7],
    torque_external: [f64; 7],
    commanding: bool,
}

fn main() {
    let dir = std::env::temp_dir().join(format!("rosie-tap-latency-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("tap.mcap");
    let rec = Recorder::create(&path, RecorderConfig::default()).expect("recorder");
    let ch = rec
        .channel_with_capacity::<Json<Sample>>(
            "/arm/state",
            Schema::json("rosie.ArmState", &serde_json::json!({"type": "object"})),
            8192,
        )
        .expect("channel");
    let n = 200_000usize;
    let mut took = Vec::with_capacity(n);
    let mut s = Sample {
        q: [0.1; 7],
        q_command: [0.2; 7],
        torque_external: [0.3; 7],
        commanding: true,
    };
    for k in 0..n {
        s.q[0] = k as f64;
        let t0 = Instant::now();
        ch.log(Duration::from_micros(2000 * k as u64), s);
        took.push(t0.elapsed());
        // 50 µs apart: forty times the arm's rate, so the writer is busy the whole time.
        let until = t0 + Duration::from_micros(50);
        while Instant::now() < until {
            std::hint::spin_loop();
        }
    }
    let dropped = ch.dropped();
    let done = rec.finish().expect("finish");
    took.sort();
    let at = |p: f64| took[((n as f64 - 1.0) * p) as usize];
    println!(
        "{n} publishes: median {:?}, 99 % {:?}, 99.99 % {:?}, max {:?}; {} written, {dropped} dropped",
        at(0.5),
        at(0.99),
        at(0.9999),
        took[n - 1],
        done.messages
    );
    let _ = std::fs::remove_dir_all(&dir);
}
