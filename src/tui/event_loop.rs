//! The one event loop every console runs, the [`Screen`] it runs, and the [`EventSource`] its
//! events *and its clock* come from (bandwhich's `OsInputOutput` pattern: all I/O through one
//! value). The real terminal reads the monotonic clock; a script advances virtual time, so a
//! test runs the real loop and gets the same frames on any machine at any load.

use super::app::App;
use super::keys::{self, Console, Press};
use super::replay::Replay;
use super::study::StudyConsole;
use crossterm::event::{self, Event, KeyEventKind, MouseButton, MouseEventKind};
use ratatui::Terminal;
use ratatui::backend::Backend;
use ratatui::buffer::Buffer;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// One frame at 30 fps.
pub const FRAME: Duration = Duration::from_nanos(33_333_333);

/// The share of a frame that top-speed steps may take before the screen is drawn again.
const WORK_SHARE: f64 = 0.6;

/// What waiting for a terminal event gave.
#[derive(Debug)]
pub enum Polled {
    Event(Event),
    /// Nothing within the timeout.
    Timeout,
    /// The source has ended: the terminal went away, or a script ran out.
    Closed,
}

/// Where the event loop's events and time come from and where its frames go, so a test can
/// run the real loop with a script: events in, frames out, time advanced by the script.
pub trait EventSource {
    /// The loop's clock: the time since the source began. Only this clock paces the loop.
    fn now(&self) -> Duration;
    /// The next event, waiting at most `timeout` (of this source's clock).
    fn next(&mut self, timeout: Duration) -> std::io::Result<Polled>;
    /// The loop did one more tick of work within a frame (top speed). The terminal's clock
    /// measures the work itself; a virtual clock charges a fixed cost for it, so top speed
    /// is bounded per frame there too.
    fn worked(&mut self) {}
    /// A frame was drawn (after every key, and once per tick).
    fn frame(&mut self, _screen: &Buffer) {}
}

/// The real terminal's events, read on their own thread: crossterm's reader can spin without
/// returning on a terminal that hung up, and the loop must still see the stop flag, finalise
/// the session and exit. The thread ends with the process. Its clock is the monotonic clock.
pub(super) struct TerminalEvents {
    events: mpsc::Receiver<std::io::Result<Event>>,
    started: Instant,
}

impl TerminalEvents {
    pub(super) fn spawn() -> TerminalEvents {
        let (tx, rx) = mpsc::sync_channel(64);
        std::thread::Builder::new()
            .name("terminal-input".into())
            .spawn(move || {
                loop {
                    let ev = event::read();
                    let failed = ev.is_err();
                    if tx.send(ev).is_err() || failed {
                        break;
                    }
                }
            })
            .expect("spawning the terminal input thread");
        TerminalEvents {
            events: rx,
            started: Instant::now(),
        }
    }
}

impl EventSource for TerminalEvents {
    fn now(&self) -> Duration {
        self.started.elapsed()
    }
    fn next(&mut self, timeout: Duration) -> std::io::Result<Polled> {
        match self.events.recv_timeout(timeout) {
            Ok(Ok(ev)) => Ok(Polled::Event(ev)),
            Ok(Err(e)) => Err(e),
            Err(mpsc::RecvTimeoutError::Timeout) => Ok(Polled::Timeout),
            Err(mpsc::RecvTimeoutError::Disconnected) => Ok(Polled::Closed),
        }
    }
}

/// Why the event loop stopped early.
#[derive(Debug, thiserror::Error)]
pub enum LoopError {
    #[error("the terminal stopped answering: {0}")]
    Terminal(#[from] std::io::Error),
    #[error("the terminal went away")]
    Closed,
}

/// What the event loop runs: a console's state, fed presses, sizes, clicks and time (no
/// terminal type: the loop translates at the edge), drawn as a pure function.
pub trait Screen {
    /// The console keys are read in.
    fn console(&self) -> Console;
    fn press(&mut self, press: Press);
    /// The terminal's size, at the start and whenever it changes.
    fn resize(&mut self, _width: u16, _height: u16) {}
    /// A left click.
    fn click(&mut self, _x: u16, _y: u16) {}
    /// Whether clicks are wanted (mouse capture is on only then).
    fn wants_mouse(&self) -> bool {
        false
    }
    fn should_quit(&self) -> bool;
    /// Let `elapsed` time pass.
    fn tick(&mut self, elapsed: Duration);
    /// Whether one more tick within this frame would do more work (top speed).
    fn wants_more(&self) -> bool;
    fn draw(&self, frame: &mut ratatui::Frame);
}

/// A live console as the loop runs it, logging each episode as it ends.
#[derive(Debug)]
pub struct Live<'a> {
    app: &'a mut App,
    episodes_logged: usize,
}

impl<'a> Live<'a> {
    pub fn new(app: &'a mut App) -> Live<'a> {
        Live {
            // A resumed session's earlier episodes were logged when they ran.
            episodes_logged: app.driver().session().summaries().len(),
            app,
        }
    }
}

impl Screen for Live<'_> {
    fn console(&self) -> Console {
        self.app.console()
    }
    fn press(&mut self, press: Press) {
        self.app.press(press);
    }
    fn resize(&mut self, width: u16, height: u16) {
        self.app.resize(width, height);
    }
    fn click(&mut self, x: u16, y: u16) {
        self.app.click(x, y);
    }
    fn wants_mouse(&self) -> bool {
        self.app.participant
    }
    fn should_quit(&self) -> bool {
        self.app.should_quit()
    }
    fn tick(&mut self, elapsed: Duration) {
        self.app.tick(elapsed);
        let sums = self.app.driver().session().summaries();
        for e in &sums[self.episodes_logged..] {
            // Numbered as the screen numbers them, from 1.
            tracing::info!(
                episode = e.episode + 1,
                score = e.score,
                steps = e.steps,
                reached = e.reached,
                attended = e.attended,
                labels = e.labels,
                "episode end"
            );
        }
        self.episodes_logged = sums.len();
    }
    fn wants_more(&self) -> bool {
        self.app.wants_more()
    }
    fn draw(&self, frame: &mut ratatui::Frame) {
        super::view::draw(frame, self.app);
    }
}

impl Screen for StudyConsole {
    fn console(&self) -> Console {
        Console::Study
    }
    fn press(&mut self, press: Press) {
        StudyConsole::press(self, press);
    }
    fn resize(&mut self, width: u16, height: u16) {
        StudyConsole::resize(self, width, height);
    }
    fn click(&mut self, x: u16, y: u16) {
        StudyConsole::click(self, x, y);
    }
    fn wants_mouse(&self) -> bool {
        true
    }
    fn should_quit(&self) -> bool {
        StudyConsole::should_quit(self)
    }
    fn tick(&mut self, elapsed: Duration) {
        StudyConsole::tick(self, elapsed);
    }
    fn wants_more(&self) -> bool {
        StudyConsole::wants_more(self)
    }
    fn draw(&self, frame: &mut ratatui::Frame) {
        super::view::draw_study(frame, self);
    }
}

impl Screen for Replay {
    fn console(&self) -> Console {
        Console::Replay
    }
    fn press(&mut self, press: Press) {
        Replay::press(self, press);
    }
    fn should_quit(&self) -> bool {
        Replay::should_quit(self)
    }
    fn tick(&mut self, elapsed: Duration) {
        Replay::tick(self, elapsed);
    }
    fn wants_more(&self) -> bool {
        false
    }
    fn draw(&self, frame: &mut ratatui::Frame) {
        frame.render_widget(self, frame.area());
    }
}

/// Run a console's event loop on `terminal` with events and time from `events` until it
/// quits, `stop` is raised, or the events end: draw, wait for a key or the next tick, update.
/// A key is answered in the frame drawn right after it; steps never hold up a frame: at top
/// speed a tick takes steps for most of a frame, then the screen is drawn again. Every time
/// read comes from `events`. The terminal itself is not set up or restored: a test passes a
/// `TestBackend` and a script, and a [`Live`] console or a [`Replay`].
pub fn run<B: Backend>(
    terminal: &mut Terminal<B>,
    screen: &mut impl Screen,
    events: &mut impl EventSource,
    stop: &AtomicBool,
) -> Result<(), LoopError>
where
    B::Error: Send + Sync + 'static,
{
    let size = terminal.size().map_err(std::io::Error::other)?;
    screen.resize(size.width, size.height);
    let mut last_tick = events.now();
    let mut next_tick = last_tick + FRAME;
    loop {
        let frame = terminal
            .draw(|f| screen.draw(f))
            .map_err(std::io::Error::other)?;
        events.frame(frame.buffer);
        loop {
            let timeout = next_tick.saturating_sub(events.now());
            let answered = match events.next(timeout)? {
                Polled::Event(Event::Key(key)) if key.kind != KeyEventKind::Release => {
                    screen.press(keys::press_for(key, screen.console()));
                    true
                }
                Polled::Event(Event::Resize(w, h)) => {
                    screen.resize(w, h);
                    true
                }
                Polled::Event(Event::Mouse(m))
                    if m.kind == MouseEventKind::Down(MouseButton::Left) =>
                {
                    screen.click(m.column, m.row);
                    true
                }
                Polled::Event(_) | Polled::Timeout => false,
                Polled::Closed => return Err(LoopError::Closed),
            };
            if stop.load(Ordering::Relaxed) || screen.should_quit() {
                return Ok(());
            }
            if answered || events.now() >= next_tick {
                break;
            }
        }
        let now = events.now();
        if now >= next_tick {
            screen.tick(now - last_tick);
            let work_until = now + FRAME.mul_f64(WORK_SHARE);
            while screen.wants_more() && events.now() < work_until {
                screen.tick(Duration::ZERO);
                events.worked();
            }
            last_tick = now;
            next_tick = (next_tick + FRAME).max(events.now());
        }
    }
}
