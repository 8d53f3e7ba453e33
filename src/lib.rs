//! amps-lab: attention-aware policy shaping (AMPS, Best Action, Similarity) for teaching a
//! Kinova Gen3 to push a cup on a grid.
//!
//! The learning core (task, learner, teachers, the session step loop) has no terminal types;
//! the terminal UI lives behind the `tui` feature.

pub mod arm;
pub mod cli;
pub mod kortex;
pub mod task;
