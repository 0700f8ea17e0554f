//! Helpers shared by the perception tests.

pub mod perception_score;
