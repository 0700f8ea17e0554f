use rosie_drivers::frames::FrameId;
use rosie_sim::{Scene, Simulation};
use rosie_skills::ArmReachability;
use rosie_skills::grasp::{AnyPose, GraspPlanner};
use rosie_skills::motion::Preview;
use rosie_skills::perception::{PerceptionConfig, perceive};
fn main() {
    let seed: u64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let count = 8 + (seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 61) % 5;
    let scene = Scene::from_yaml(
        &format!("generate: {{ count: {count}, seed: {seed}, clutter: true }}\n"),
        "c",
    )
    .unwrap();
    let sim = Simulation::new(&scene, seed);
    let mut w = sim.world();
    for b in &w.bodies {
        println!("truth {} at {:.3?}", b.name, b.centre_of_mass.as_slice());
    }
    let frame = w.capture();
    let cam = w
        .believed_frames()
        .frame_in(FrameId::Camera, FrameId::RobotBase)
        .unwrap();
    let (believed, q, hand) = (w.believed.clone(), w.arm_state().q, w.hand_state().joints);
    drop(w);
    let seen = perceive(&frame, &cam, &PerceptionConfig::default()).unwrap();
    let table_z = seen.plane.plane.z_at(0.6, 0.0);
    let objs: Vec<_> = seen.objects.iter().map(|g| g.resting_on(table_z)).collect();
    for (k, o) in objs.iter().enumerate() {
        println!(
            "seen #{k} {:.3?} sd {:.3?}",
            o.mean.as_slice(),
            o.covariance.diagonal().map(f64::sqrt).as_slice()
        );
    }
    for k in 0..objs.len() {
        let target = &objs[k];
        let others: Vec<_> = objs
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != k)
            .map(|(_, o)| o.clone())
            .collect();
        let reach = ArmReachability::new(&believed)
            .unwrap()
            .with_seed(q)
            .with_hand(hand)
            .with_scene(table_z, target, &others)
            .unwrap();
        let plan = GraspPlanner::default().plan(target, &others, &[], table_z, &reach);
        match plan {
            Ok(p) => println!("#{k}: ok {} candidates", p.candidates.len()),
            Err(e) => {
                let any = GraspPlanner::default()
                    .plan(target, &others, &[], table_z, &AnyPose)
                    .unwrap();
                let mut why = std::collections::BTreeMap::new();
                for c in any.candidates.iter().take(20) {
                    let (a, g) = reach.previews(&c.palm_in_robot_base).unwrap();
                    let s = match (&a, &g) {
                        (Preview::Unreachable { why, .. }, _) => format!("approach {why:?}"),
                        (_, Some(Preview::Unreachable { why, .. })) => format!("grasp {why:?}"),
                        _ => "ok".into(),
                    };
                    *why.entry(s).or_insert(0) += 1;
                }
                println!("#{k}: {e}: {why:?}");
            }
        }
    }
}
