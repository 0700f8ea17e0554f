use rosie_drivers::frames::FrameId;
use rosie_sim::{Scene, Simulation};
use rosie_skills::perception::{PerceptionConfig, perceive};
fn main() {
    for o in rosie_sim::library::names() {
        let mut along = vec![];
        let mut perp = vec![];
        let mut sds = vec![];
        for k in 0..6u64 {
            let x = 0.52 + 0.04 * (k % 3) as f64;
            let y = -0.2 + 0.08 * k as f64 / 1.0 * 0.5;
            let yaw = 47.0 * k as f64;
            let scene = Scene::from_yaml(
                &format!("objects:\n  - {{ from: {o}, position: [{x}, {y}], yaw_deg: {yaw} }}\n"),
                "b",
            )
            .unwrap();
            let sim = Simulation::new(&scene, 100 + k);
            let mut w = sim.world();
            let frame = w.capture();
            let cam = w
                .believed_frames()
                .frame_in(FrameId::Camera, FrameId::RobotBase)
                .unwrap();
            let truth = w.body(o).unwrap().centre_of_mass;
            drop(w);
            let Ok(seen) = perceive(&frame, &cam, &PerceptionConfig::default()) else {
                continue;
            };
            let Some(g) = seen.objects.iter().max_by_key(|g| g.count) else {
                continue;
            };
            let d = g.mean - truth;
            let view = (truth - cam.translation.vector).xy().normalize();
            along.push(d.xy().dot(&view));
            perp.push(d.x * -view.y + d.y * view.x);
            let sd_perp = {
                let p = nalgebra::Vector3::new(-view.y, view.x, 0.0);
                (p.transpose() * g.covariance * p)[0].sqrt()
            };
            let sd_al = {
                let p = nalgebra::Vector3::new(view.x, view.y, 0.0);
                (p.transpose() * g.covariance * p)[0].sqrt()
            };
            sds.push((sd_al, sd_perp));
        }
        let m = |v: &Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
        println!(
            "{o:22} along-view bias {:+.1} mm, across {:+.1} mm; sd along {:.1} across {:.1} mm",
            m(&along) * 1e3,
            m(&perp) * 1e3,
            m(&sds.iter().map(|s| s.0).collect()) * 1e3,
            m(&sds.iter().map(|s| s.1).collect()) * 1e3
        );
    }
}
