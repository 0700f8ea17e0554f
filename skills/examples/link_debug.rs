#[path = "../tests/support/perception_score.rs"]
mod perception_score;
use nalgebra::Point3;
use perception_score::{Kind, render, scenes};
use rosie_skills::perception::debug_internals::{SurfaceTest, normals};
use rosie_skills::perception::{PerceptionConfig, perceive};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let kind = match a[1].as_str() { "spread" => Kind::Spread, "c6" => Kind::Clutter(6), "c12" => Kind::Clutter(12), _ => Kind::Touching };
    let seed: u64 = a[2].parse().unwrap();
    let (na, nb) = (a[3].clone(), a[4].clone());
    let (seed, scene) = scenes(kind, seed, 1).remove(0);
    let r = render(&scene, seed);
    unsafe { std::env::set_var("SEG_DUMP", "/tmp/link_regions.bin") };
    let config = PerceptionConfig::default();
    let out = perceive(&r.frame, &r.camera, &config).unwrap();
    let regions: Vec<u32> = std::fs::read("/tmp/link_regions.bin").unwrap().chunks(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let ia = r.truth.names.iter().position(|n| *n == na).unwrap() as i32;
    let ib = r.truth.names.iter().position(|n| *n == nb).unwrap() as i32;
    let (w, h) = (r.frame.width, r.frame.height);
    let base: Vec<[f32; 3]> = r.frame.points.iter().map(|p| { let q = r.camera * Point3::new(p[0] as f64, p[1] as f64, p[2] as f64); [q.x as f32, q.y as f32, q.z as f32] }).collect();
    let vp = { let t = r.camera.translation.vector; [t.x as f32, t.y as f32, t.z as f32] };
    let core: Vec<bool> = regions.iter().map(|l| *l != u32::MAX).collect();
    let nrm = normals(&base, &core, w, h, config.cluster_tolerance, vp, config.normal_radius);
    let test = SurfaceTest::new(vp, config.surface_step, config.crease_deg.to_radians());
    let _ = out;
    let mut shown = 0;
    for v in 0..h { for u in 0..w {
        let i = v * w + u;
        if regions[i] == u32::MAX || r.truth.id[i] != ia { continue; }
        for (du, dv) in [(1i32, 0i32), (-1, 0), (0, 1), (0, -1), (1, 1), (-1, -1), (1, -1), (-1, 1)] {
            let (uu, vv) = (u as i32 + du, v as i32 + dv);
            if uu < 0 || vv < 0 || uu >= w as i32 || vv >= h as i32 { continue; }
            let j = vv as usize * w + uu as usize;
            if regions[j] != regions[i] || r.truth.id[j] != ib { continue; }
            let p = base[i]; let q = base[j];
            let d = ((p[0]-q[0]).powi(2) + (p[1]-q[1]).powi(2) + (p[2]-q[2]).powi(2)).sqrt();
            let err = |k: usize| { let c = r.truth.clean[k]; ((base[k][0] as f64 - c.x).powi(2) + (base[k][1] as f64 - c.y).powi(2) + (base[k][2] as f64 - c.z).powi(2)).sqrt() };
            let ang = { let m = nrm[i]; let n = nrm[j]; (m[0]*n[0]+m[1]*n[1]+m[2]*n[2]).clamp(-1.0,1.0).acos().to_degrees() };
            println!("({u},{v})->({uu},{vv}) d {:.1} mm, err {:.1}/{:.1} mm, conf {:.2}/{:.2}, normal angle {ang:.0}, accepts {}", d*1e3, err(i)*1e3, err(j)*1e3, r.frame.confidence[i], r.frame.confidence[j], test.accepts(&base, &nrm, i, j));
            shown += 1;
        }
    }}
    println!("{shown} links");
}
