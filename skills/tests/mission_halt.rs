//! A mission halted during the approach (what Ctrl-C does to `rosie run`): the tree halts the
//! running `Approach`, which tells the arm to hold; from the next cycle the commanded motion only
//! brakes, and is still within a fraction of a second; the tree waits for that cleanup before it
//! reports itself stopped.
//!
//! In-process, on the simulator, with the skills registered as `rosie` registers them, so the
//! test can watch the arm's commands cycle by cycle.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use rosie_executive::{
    BuildOptions, Observer, Registry, RunOptions, RunOutcome, Status, Transition, load,
};
use rosie_sim::{Scene, Simulation};
use rosie_skills::compute::InlineCompute;
use rosie_skills::motion::{MotionConfig, MotionStatus, motion_loop};
use rosie_skills::{ArmMotion, Robot};
use rosie_time::Clock;

/// Raises its flag when an `Approach` starts.
struct ApproachStarts(Arc<AtomicBool>);

impl Observer for ApproachStarts {
    fn on_transition(&mut self, t: &Transition<'_>) {
        if t.node.kind == "Approach" && t.to == Status::Running {
            self.0.store(true, Ordering::SeqCst);
        }
    }
}

#[test]
fn halting_during_the_approach_holds_the_arm_and_waits_for_it() {
    let scene = Scene::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../sim/scenes/cup.yaml"
    )))
    .expect("scene");
    let sim = Simulation::new(&scene, 1);
    let model = sim.world().believed.clone();
    let (handle, driver) =
        motion_loop(model.arm.clone(), MotionConfig::for_robot(&model)).expect("controller");
    let _arm_loop = sim.run_arm_cycle(driver);
    let robot = Arc::new(Robot {
        arm: ArmMotion::new(handle),
        hand: Arc::new(sim.hand()),
        pan_tilt: Arc::new(sim.pan_tilt()),
        camera: Arc::new(sim.camera()),
        model,
        clock: Arc::new(sim.clock()),
        compute: Arc::new(InlineCompute),
        log: None,
    });
    let mut registry = Registry::with_builtins();
    rosie_skills::register(&mut registry).expect("distinct names");
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime");
    let started = Arc::new(AtomicBool::new(false));
    let (outcome, halted_at) = runtime.block_on(async {
        let clock: Arc<dyn Clock> = robot.clock.clone();
        let mut opts = BuildOptions::new(clock);
        opts.resource(robot.clone());
        let tree_file = concat!(env!("CARGO_MANIFEST_DIR"), "/../trees/pick_and_place.yaml");
        let mut tree = load(&registry, std::path::Path::new(tree_file), opts).expect("tree");
        tree.observe(Box::new(ApproachStarts(started.clone())));
        let stop = {
            let (started, clock) = (started.clone(), sim.clock());
            async move {
                // 1.5 s into the approach: the arm is moving toward the object.
                while !started.load(Ordering::SeqCst) {
                    clock
                        .sleep_until(clock.now() + Duration::from_millis(10))
                        .await;
                }
                clock
                    .sleep_until(clock.now() + Duration::from_millis(1500))
                    .await;
            }
        };
        let run_opts = RunOptions {
            max_tick_period: Duration::from_millis(100),
            max_ticks: None,
        };
        let halted_at = std::cell::Cell::new(Duration::ZERO);
        let stop = async {
            stop.await;
            halted_at.set(sim.clock().now());
        };
        let out = sim
            .drive(
                rosie_executive::run(&mut tree, &run_opts, stop),
                Duration::from_secs(120),
            )
            .await;
        (out, halted_at.get())
    });
    assert_eq!(outcome, Some(RunOutcome::Stopped));
    assert!(started.load(Ordering::SeqCst), "the approach never started");
    // The tree returned once the approach's cleanup ran, which told the arm to hold: the very
    // next cycle follows the hold.
    let after_halt = sim.clock().now().saturating_sub(halted_at);
    assert!(
        after_halt < Duration::from_millis(50),
        "cleanup took {after_halt:?}"
    );
    let speed = |sim: &Simulation| {
        let before = sim.world().arm_state().q_commanded;
        sim.step();
        (sim.world().arm_state().q_commanded - before).amax() / 0.002
    };
    let mut last = speed(&sim);
    let p = robot.arm.handle().progress();
    assert_eq!(
        p.status,
        MotionStatus::Idle,
        "one cycle after the halt: {p:?}"
    );
    // From there the commanded joints only slow down, and are still within half a second.
    let mut peak = last;
    for _ in 0..250 {
        let v = speed(&sim);
        assert!(
            v <= last + 1e-3,
            "the commanded motion sped up after the halt: {last} -> {v} rad/s"
        );
        peak = peak.max(v);
        last = v;
    }
    assert!(
        last < 1e-3,
        "still moving {last} rad/s half a second after the halt (peak {peak})"
    );
}
