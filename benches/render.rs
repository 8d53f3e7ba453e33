//! The console's costs: drawing one full 160×48 frame, and autoplay at top speed while the
//! screen is redrawn at 30 fps.

use amps_lab::driver::Driver;
use amps_lab::learner::Algorithm;
use amps_lab::profile::Profile;
use amps_lab::session::{Session, SessionConfig};
use amps_lab::tui::app::{App, AppOptions, Mode};
use amps_lab::tui::theme::Theme;
use amps_lab::tui::view;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use std::hint::black_box;
use std::time::{Duration, Instant};

fn app(episodes: u32) -> App {
    let mut cfg = SessionConfig::new(Profile::paper(), Algorithm::Similarity);
    cfg.episodes = episodes;
    App::new(
        Mode::Autoplay,
        Driver::new(Session::new(cfg).unwrap(), None, None),
        AppOptions {
            speed: f64::INFINITY,
            paused: false,
            theme: Theme::default_theme(),
        },
    )
}

fn render(c: &mut Criterion) {
    let mut a = app(50);
    // Twenty episodes in: a curve, feedback everywhere, the overlay on.
    while a.driver().session().summaries().len() < 20 {
        a.tick(Duration::ZERO);
    }
    a.paused = true;
    a.overlay = true;
    let mut term = Terminal::new(TestBackend::new(160, 48)).unwrap();
    c.bench_function("render 160x48 frame", |b| {
        b.iter(|| {
            term.draw(|f| view::draw(f, black_box(&a))).unwrap();
        });
    });
}

/// The event loop's work at top speed: steps between frames, a draw every 1/30 s.
fn autoplay(c: &mut Criterion) {
    const EPISODES: u32 = 40_000;
    let steps = {
        let mut a = app(EPISODES);
        while !a.driver().session().is_finished() {
            a.tick(Duration::ZERO);
        }
        a.driver().session().steps_taken()
    };
    let frame = Duration::from_nanos(33_333_333);
    let mut group = c.benchmark_group("autoplay");
    group.throughput(Throughput::Elements(steps));
    group.sample_size(10);
    group.bench_function("max speed, 30 fps redraw, 160x48", |b| {
        b.iter(|| {
            let mut a = app(EPISODES);
            let mut term = Terminal::new(TestBackend::new(160, 48)).unwrap();
            let mut next_draw = Instant::now();
            while !a.driver().session().is_finished() {
                if Instant::now() >= next_draw {
                    term.draw(|f| view::draw(f, &a)).unwrap();
                    next_draw += frame;
                }
                a.tick(Duration::ZERO);
            }
            black_box(a.driver().session().steps_taken())
        });
    });
    group.finish();
}

criterion_group!(benches, render, autoplay);
criterion_main!(benches);
