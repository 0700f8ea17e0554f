//! Where a skill's heavy computation runs: perception, grasp planning, reach previews.
//!
//! A tree's tick must never wait for a computation of milliseconds: the arm's goals, the halt
//! of a running skill and the finger watch's answer all pass through the tick. So skills hand
//! such work to the robot's [`Compute`] executor and await it. On the robot that is tokio's
//! blocking pool ([`BlockingCompute`]); in the simulator the backend runs the work inline between
//! two steps and then lets its modelled cost pass in simulated time while the world keeps
//! stepping (the simulator's `Simulation::compute`), so a simulated mission is charged for
//! thinking as the robot would be, and stays deterministic.

use std::future::Future;
use std::pin::Pin;
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};

/// What a computation is, for the executor's cost model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WorkKind {
    /// One range frame to a table plane and Gaussians.
    Perception,
    /// Choosing a grasp (with its reachability previews).
    GraspPlanning,
    /// Previewing an arm motion.
    ReachQuery,
}

/// A unit of work for an executor: it stores its own result.
pub type Work = Box<dyn FnOnce() + Send + 'static>;

/// The future of a unit of work: complete once it ran (and its cost passed, in the simulator).
pub type WorkFuture = Pin<Box<dyn Future<Output = Result<(), ComputeError>> + Send + 'static>>;

/// Runs skills' computations off the tree's tick.
pub trait Compute: Send + Sync {
    /// Run `work` of `kind`; the future completes when it has run.
    fn run(&self, kind: WorkKind, work: Work) -> WorkFuture;
}

/// A computation that did not complete.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ComputeError {
    /// The work panicked or its executor was shut down before it ran.
    #[error("the {0:?} computation did not complete (it panicked or its executor shut down)")]
    Lost(WorkKind),
}

/// Runs `f` on `compute` and returns what it returned.
pub async fn compute<T: Send + 'static>(
    compute: &dyn Compute,
    kind: WorkKind,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, ComputeError> {
    let slot = Arc::new(Mutex::new(None));
    let out = slot.clone();
    compute
        .run(
            kind,
            Box::new(move || {
                let v = f();
                *out.lock().unwrap_or_else(|e| e.into_inner()) = Some(v);
            }),
        )
        .await?;
    let v = slot.lock().unwrap_or_else(|e| e.into_inner()).take();
    v.ok_or(ComputeError::Lost(kind))
}

/// The robot's executor: tokio's blocking pool, so the runtime's workers (and the tree) keep
/// going while a frame is perceived.
#[derive(Debug, Clone, Copy, Default)]
pub struct BlockingCompute;

impl Compute for BlockingCompute {
    fn run(&self, kind: WorkKind, work: Work) -> WorkFuture {
        Box::pin(async move {
            tokio::task::spawn_blocking(work)
                .await
                .map_err(|_| ComputeError::Lost(kind))
        })
    }
}

/// Runs the work at once, in the caller's poll, at no cost: for tests that need no cost model.
#[derive(Debug, Clone, Copy, Default)]
pub struct InlineCompute;

impl Compute for InlineCompute {
    fn run(&self, _kind: WorkKind, work: Work) -> WorkFuture {
        work();
        Box::pin(std::future::ready(Ok(())))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn each_executor_returns_the_work_s_result() {
        assert_eq!(
            compute(&InlineCompute, WorkKind::Perception, || 6 * 7).await,
            Ok(42)
        );
        assert_eq!(
            compute(&BlockingCompute, WorkKind::GraspPlanning, || "done").await,
            Ok("done")
        );
    }

    #[tokio::test]
    async fn a_panicking_computation_is_an_error_not_a_panic() {
        let r = compute(&BlockingCompute, WorkKind::ReachQuery, || -> u8 {
            panic!("planner bug")
        })
        .await;
        assert_eq!(r, Err(ComputeError::Lost(WorkKind::ReachQuery)));
    }
}
