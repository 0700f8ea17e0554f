#[path = "../tests/support/perception_score.rs"]
mod perception_score;
use perception_score::{Kind, render, scenes};
use rosie_skills::perception::{PerceptionConfig, perceive};

fn colour(k: u32) -> [u8; 3] {
    if k == u32::MAX { return [0, 0, 0]; }
    if k == u32::MAX - 1 { return [90, 90, 90]; }
    if k == u32::MAX - 2 { return [40, 40, 40]; }
    let h = (k as u64 + 7).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    [(h >> 16) as u8 | 0x40, (h >> 32) as u8 | 0x40, (h >> 48) as u8 | 0x40]
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let kind = match a[1].as_str() { "spread" => Kind::Spread, "c6" => Kind::Clutter(6), "c12" => Kind::Clutter(12), _ => Kind::Touching };
    let seed: u64 = a[2].parse().unwrap();
    let (seed, scene) = scenes(kind, seed, 1).remove(0);
    let r = render(&scene, seed);
    unsafe { std::env::set_var("SEG_DUMP", "/tmp/seg_regions.bin") };
    let config: PerceptionConfig = match a.get(3) { Some(j) => serde_json::from_str(j).unwrap(), None => PerceptionConfig::default() };
    let out = perceive(&r.frame, &r.camera, &config).unwrap();
    let regions: Vec<u32> = std::fs::read("/tmp/seg_regions.bin").unwrap().chunks(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let (w, h) = (r.frame.width, r.frame.height);
    let s = 4;
    let panels = 3;
    let mut img = vec![0u8; w * s * panels * h * s * 3];
    let amp_max = r.frame.amplitude.iter().cloned().fold(0.0f32, f32::max);
    for v in 0..h { for u in 0..w {
        let i = v * w + u;
        let t = r.truth.id[i];
        let c0 = if t >= 0 { colour(t as u32 + 1000) } else { let a = (r.frame.amplitude[i] / amp_max).sqrt(); [(a * 200.0) as u8; 3] };
        let c1 = colour(out.labels[i]);
        let a = (r.frame.amplitude[i] / amp_max).sqrt();
        let _ = a;
        let c2 = colour(regions[i]);
        for (p, c) in [c0, c1, c2].iter().enumerate() {
            for dy in 0..s { for dx in 0..s {
                let x = p * w * s + u * s + dx; let y = v * s + dy;
                let o = (y * w * s * panels + x) * 3;
                img[o..o + 3].copy_from_slice(c);
            }}
        }
    }}
    let path = format!("/tmp/seg_{}_{}.png", a[1], seed);
    let f = std::fs::File::create(&path).unwrap();
    let mut e = png::Encoder::new(std::io::BufWriter::new(f), (w * s * panels) as u32, (h * s) as u32);
    e.set_color(png::ColorType::Rgb);
    e.write_header().unwrap().write_image_data(&img).unwrap();
    for (k, n) in r.truth.names.iter().enumerate() {
        let mut hs = Vec::new();
        let mut labs = std::collections::BTreeMap::new();
        for i in 0..r.frame.points.len() {
            if r.truth.id[i] == k as i32 && r.frame.points[i][2].is_finite() {
                let p = r.frame.points[i];
                let q = r.camera * nalgebra::Point3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                hs.push(out.plane.plane.normal.dot(&q.coords) + out.plane.plane.offset);
                *labs.entry(out.labels[i]).or_insert(0) += 1;
            }
        }
        hs.sort_by(f64::total_cmp);
        let q = |f: f64| if hs.is_empty() { f64::NAN } else { hs[((hs.len() - 1) as f64 * f) as usize] };
        eprintln!("{k}: {n}: {} px, height p10 {:.3} p50 {:.3} p90 {:.3}; labels {labs:?}", hs.len(), q(0.1), q(0.5), q(0.9));
    }
    eprintln!("plane {:?}", out.plane);
    println!("{path}");
}
