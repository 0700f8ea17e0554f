//! Times `perceive_cloud` on a PCD file, the way `skills/benches/pcl/pcl_pipeline` times PCL on
//! the same file, so the two can be run side by side on identical frames (BENCHMARKS.md):
//!
//! ```text
//! cargo run --release -p rosie-skills --example perceive_timing -- FRAME.pcd --runs 20 \
//!   [--set FIELD=VALUE ...]
//! ```
//!
//! The file is read once; the camera pose is its VIEWPOINT. `--set` changes a perception
//! setting from its default (a JSON value, as `perception_sweep` takes them), so one binary
//! times a stage on and off (BENCHMARKS.md's same-binary A/Bs). Prints one JSON line: the
//! median, min and max of the runs in ms, and the clusters found.

use std::path::PathBuf;
use std::time::Instant;

use rosie_skills::perception::{CloudView, PerceptionConfig, ReadOptions, perceive_cloud};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let file = PathBuf::from(
        args.first()
            .ok_or("usage: perceive_timing FRAME.pcd [--runs N] [--set FIELD=VALUE ...]")?,
    );
    let runs: usize = match args.iter().position(|a| a == "--runs") {
        Some(i) => args.get(i + 1).ok_or("--runs needs a number")?.parse()?,
        None => 20,
    };
    if runs == 0 {
        return Err("--runs must be > 0".into());
    }
    let cloud = ReadOptions::default().read(&file)?;
    let pose = cloud
        .viewpoint
        .ok_or_else(|| format!("{}: no VIEWPOINT", file.display()))?;
    let view = CloudView {
        points: &cloud.points,
        confidence: cloud.confidence.as_deref(),
        width: cloud.width,
        height: cloud.height,
    };
    let mut settings = serde_json::to_value(PerceptionConfig::default())?;
    for (k, arg) in args.iter().enumerate() {
        if arg == "--set" {
            let set = args.get(k + 1).ok_or("--set needs FIELD=VALUE")?;
            let (field, value) = set.split_once('=').ok_or("expected --set FIELD=VALUE")?;
            settings[field] = serde_json::from_str(value)?;
        }
    }
    let config: PerceptionConfig = serde_json::from_value(settings)?;
    let mut times = Vec::with_capacity(runs);
    let mut clusters = 0;
    for _ in 0..runs {
        let start = Instant::now();
        let out = perceive_cloud(view, &pose, &config)?;
        times.push(start.elapsed().as_secs_f64() * 1e3);
        clusters = out.objects.len();
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{{\"file\":{:?},\"runs\":{runs},\"median_ms\":{:.3},\"min_ms\":{:.3},\"max_ms\":{:.3},\"clusters\":{clusters}}}",
        file.display().to_string(),
        times[runs / 2],
        times[0],
        times[runs - 1]
    );
    Ok(())
}
