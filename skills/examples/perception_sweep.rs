//! The clutter benchmark (issue 12) over perception settings: each setting scored on the same
//! seeded frames of every scene kind, with the camera's noise, the mount's calibration error and
//! the trial's variation on, so defaults are chosen over many frames, never on one.
//!
//! ```sh
//! cargo run --release -p rosie-skills --example perception_sweep -- [FRAMES] [FIELD=V1,V2,...]...
//! ```
//!
//! Each `FIELD=...` names a `PerceptionConfig` field and the values to try (numbers or
//! `true`/`false`); every value of every field is tried alone against the base, which is the
//! defaults changed by any `base:FIELD=V` arguments. Without fields, the base alone. `FRAMES`
//! (default 30) is the frames per scene kind; `FIRST_SEED` in the environment (default 1000,
//! the clutter benchmark's) the first scene seed tried. Printed per setting and kind: the
//! scorer's report (`tests/support/perception_score.rs`), then a line over all kinds.

#[path = "../tests/support/perception_score.rs"]
mod perception_score;

use perception_score::{Kind, Score, render, scenes};
use rosie_skills::perception::{PerceptionConfig, perceive};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1).peekable();
    let frames: usize = match args.peek().and_then(|a| a.parse().ok()) {
        Some(n) => {
            args.next();
            n
        }
        None => 30,
    };
    let mut configs: Vec<(String, PerceptionConfig)> = Vec::new();
    let mut base = serde_json::to_value(PerceptionConfig::default())?;
    let mut fields = Vec::new();
    for arg in args {
        // `base:FIELD=V` changes the base every other setting is tried against.
        if let Some(b) = arg.strip_prefix("base:") {
            let (field, v) = b.split_once('=').ok_or("expected base:FIELD=V")?;
            base[field] = serde_json::from_str(v)?;
            continue;
        }
        fields.push(arg);
    }
    let base_config: PerceptionConfig = serde_json::from_value(base.clone())?;
    configs.push(("base".into(), base_config));
    for arg in fields {
        let (field, values) = arg.split_once('=').ok_or("expected FIELD=V1,V2")?;
        for v in values.split(',') {
            let mut json = base.clone();
            let value: serde_json::Value = serde_json::from_str(v)?;
            json[field] = value;
            let config: PerceptionConfig = serde_json::from_value(json)?;
            configs.push((format!("{field}={v}"), config));
        }
    }
    let kinds = [
        Kind::Spread,
        Kind::Clutter(6),
        Kind::Clutter(12),
        Kind::Touching,
    ];
    // The seeds from `FIRST_SEED` (default 1000, the benchmark's): another range gives frames
    // the defaults were not chosen on, to check a choice against.
    let first: u64 = match std::env::var("FIRST_SEED") {
        Ok(v) => v.parse()?,
        Err(_) => 1000,
    };
    let rendered: Vec<(Kind, Vec<(u64, perception_score::Rendered)>)> = kinds
        .iter()
        .map(|k| {
            (
                *k,
                scenes(*k, first, frames)
                    .into_iter()
                    .map(|(seed, s)| (seed, render(&s, seed)))
                    .collect(),
            )
        })
        .collect();
    let debug = std::env::var_os("PERCEPTION_DEBUG").is_some();
    for (name, config) in &configs {
        let mut all = Score::default();
        for (kind, frames) in &rendered {
            let mut s = Score::default();
            for (seed, r) in frames {
                let out = perceive(&r.frame, &r.camera, config)?;
                s.frame(r, &out, *seed);
            }
            println!("[{name}] {}", s.report(&kind.name()));
            if debug {
                for n in &s.notes {
                    println!("    {n}");
                }
            }
            all.add(&s);
        }
        println!(
            "[{name}] ALL: found {} of {} ({:.1} %), merges >= 1 cm {}, touching split {} of {}\n",
            all.found,
            all.asked,
            100.0 * all.found_rate(),
            all.merges_from_1cm(),
            all.touching_split,
            all.touching_pairs
        );
    }
    Ok(())
}
