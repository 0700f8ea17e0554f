use rosie_executive::*;
use rosie_sim::{Scene, Simulation};
use rosie_skills::{
    ArmMotion, Robot,
    compute::InlineCompute,
    motion::{MotionConfig, motion_loop},
};
use rosie_time::Clock;
use std::sync::Arc;
use std::time::Duration;

struct Obs(Simulation, String);
impl Observer for Obs {
    fn on_transition(&mut self, t: &Transition<'_>) {
        if (t.node.kind == "Pinch" || t.node.kind == "Approach")
            && (t.to == Status::Running || t.from == Status::Running)
        {
            let w = self.0.world();
            let b = w.body(&self.1).unwrap();
            let model = &w.believed;
            let q = w.arm_state().q;
            let hj = w.hand_state().joints;
            let ft = model.frame_tree(&q, &hj, 0.0, 0.0);
            let tip = |f| {
                ft.in_world(rosie_drivers::frames::FrameId::Fingertip(f))
                    .unwrap()
                    .translation
                    .vector
            };
            println!(
                "{} {:?}->{:?} t={:.2} obj com {:.3?} tilt {:.2} | thumb {:.3?} fore {:.3?} middle {:.3?} blocked {:?}",
                t.node.kind,
                t.from,
                t.to,
                t.time.as_secs_f64(),
                b.centre_of_mass.as_slice(),
                b.tilt(),
                tip(rosie_drivers::Finger::Thumb).as_slice(),
                tip(rosie_drivers::Finger::Fore).as_slice(),
                tip(rosie_drivers::Finger::Middle).as_slice(),
                w.hand_state().blocked
            );
        }
    }
    fn on_notice(&mut self, n: &Notice<'_>) {
        if let Notice::NodeError { node, message, .. } = n {
            println!("  ! {}: {}", node.kind, message);
        }
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let (obj, x, y, yaw, seed): (&str, f64, f64, f64, u64) = (
        &a[1],
        a[2].parse().unwrap(),
        a[3].parse().unwrap(),
        a[4].parse().unwrap(),
        a[5].parse().unwrap(),
    );
    let scene = Scene::from_yaml(
        &format!("objects:\n  - {{ from: {obj}, position: [{x}, {y}], yaw_deg: {yaw} }}\n"),
        "d",
    )
    .unwrap();
    let sim = Simulation::new(&scene, seed);
    let model = sim.world().believed.clone();
    let (handle, driver) = motion_loop(model.arm.clone(), MotionConfig::for_robot(&model)).unwrap();
    let _l = sim.run_arm_cycle(driver);
    let robot = Arc::new(Robot {
        arm: ArmMotion::new(handle),
        hand: Arc::new(sim.hand()),
        pan_tilt: Arc::new(sim.pan_tilt()),
        camera: Arc::new(sim.camera()),
        model,
        clock: Arc::new(sim.clock()),
        compute: Arc::new(InlineCompute),
    });
    let mut reg = Registry::with_builtins();
    rosie_skills::register(&mut reg).unwrap();
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(async {
        let clock: Arc<dyn Clock> = robot.clock.clone();
        let mut opts = BuildOptions::new(clock);
        opts.inputs = vec![(
            "hold_s".into(),
            yaml::YamlValue::from_json(&serde_json::json!(10.0)),
        )];
        opts.resource(robot.clone());
        let mut tree = load(
            &reg,
            std::path::Path::new("trees/pick_and_place.yaml"),
            opts,
        )
        .unwrap();
        tree.observe(Box::new(Obs(sim.clone(), obj.to_string())));
        let ro = RunOptions {
            max_tick_period: Duration::from_millis(100),
            max_ticks: None,
        };
        let out = sim
            .drive(
                rosie_executive::run(&mut tree, &ro, std::future::pending::<()>()),
                Duration::from_secs(240),
            )
            .await;
        println!("{out:?}");
    });
}
