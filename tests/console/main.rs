//! The terminal console: key handling, the event loop, screens, replay, themes, sizes, and the real binary in tmux.
//!
//! One test binary per area, so the suite links the crate a few times, not once per file.
#![cfg(all(feature = "tui", feature = "cli"))]

mod credit;
mod episode_end;
mod event_loop;
mod keys;
mod participant;
mod readme;
mod replay;
mod resume;
mod screen;
mod sizes;
mod study;
mod support;
mod theme;
mod tmux;
