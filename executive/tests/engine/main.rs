//! Behaviour of the engine as users rely on it: every built-in node, halts, the blackboard,
//! validation errors, test doubles and observers.

mod blackboard;
mod composites;
mod corpus;
mod decorators;
mod doubles;
mod fuzz_inputs;
mod halts;
mod harness;
mod limits;
mod loader_fuzz;
mod recording;
mod resources;
mod text_fuzz;
mod validation;
