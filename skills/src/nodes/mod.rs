//! The robot skills as behaviour-tree nodes: the seed system's high-level controller, step by
//! step, as reusable leaves a mission tree sequences.
//!
//! | node | the seed's step |
//! |---|---|
//! | `ClearView` | (1) the arm and hand out of the camera's view |
//! | `LookAt`, `Perceive` | (2) the table plane and one Gaussian per object |
//! | `SelectTarget` | which object, the others as obstacles |
//! | `PlanGrasp` | (3) approach and grasp poses from the grasp optimiser |
//! | `Approach` | (4) the vector field, finger torques watched in the arm's cycle |
//! | `Retreat`, `AddContactObstacle` | (4) "deals with collisions": back off, the contact an obstacle |
//! | `Pinch` | (5) the three-finger pinch |
//! | `LiftCheck` | (6) lift and evaluate the grasp |
//! | `Drop` | (7) drop at the asked place |
//! | `ExcludeTarget`, `TableIsClear` | clearing a table: pass over what cannot be grasped yet; done when a look finds nothing |
//!
//! Each node gets the [`Robot`](crate::Robot) from the build: the driver handles, the believed
//! robot model, the clock and the compute executor — never the simulator's world. Every node
//! that moves something halts cleanly: the arm is told to hold (within one of its cycles), a
//! finger or head move that is dropped stops its device (the driver traits' promise).

mod add_contact;
mod approach;
mod arm_legs;
mod clear_view;
mod drop;
mod exclude_target;
mod lift_check;
mod look_at;
mod perceive;
mod pinch;
mod plan_grasp;
mod ports;
mod retreat;
mod select_target;
mod values;

pub use add_contact::MAX_CONTACTS;
pub use clear_view::VIEW_CLEAR_POSTURE;
pub use lift_check::{AT_TARGET, CONFIRM, InHand, LOADED, in_hand};
pub use values::{GraspChoice, PinchRecord, TableView, Touch};

use rosie_executive::{DuplicateKind, Registry};

/// Registers every skill node in `registry`.
pub fn register(registry: &mut Registry) -> Result<(), DuplicateKind> {
    for kind in [
        clear_view::kind(),
        look_at::kind(),
        perceive::kind(),
        select_target::kind(),
        plan_grasp::kind(),
        approach::kind(),
        retreat::kind(),
        add_contact::kind(),
        pinch::kind(),
        lift_check::kind(),
        drop::kind(),
        exclude_target::exclude_kind(),
        exclude_target::clear_kind(),
    ] {
        registry.register(kind)?;
    }
    Ok(())
}
