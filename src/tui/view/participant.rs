//! The participant view (`teach --participant`), for user studies: what a lay teacher needs
//! and nothing of the learner's internals — the grid, the arm, attention, and the good/bad
//! keys as buttons that can also be clicked.

use super::live::now_items;
use super::{
    ArmView, GridView, Item, MIN_HEIGHT, MIN_WIDTH, arm_panel, attention_badge, grid_panel, panel,
    status_bar,
};
use crate::tui::app::App;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Flex, Layout, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Widget};

/// The lines under the panels: attention and the buttons, then the now line and the hints.
const BOTTOM_H: u16 = 5;

/// A clickable button of the participant view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Button {
    Good,
    Bad,
}

/// Where the panels and the two buttons go on a screen of `area`.
struct Regions {
    grid: Rect,
    arm: Rect,
    badge: Rect,
    good: Rect,
    bad: Rect,
    status: Rect,
}

fn regions(area: Rect) -> Regions {
    let [main, controls, status] = Layout::vertical([
        Constraint::Min(10),
        Constraint::Length(3),
        Constraint::Length(BOTTOM_H - 3),
    ])
    .areas(area);
    let [grid, arm] =
        Layout::horizontal([Constraint::Percentage(60), Constraint::Percentage(40)]).areas(main);
    let [badge, good, bad] = Layout::horizontal([
        Constraint::Length(18),
        Constraint::Length(16),
        Constraint::Length(16),
    ])
    .flex(Flex::Center)
    .spacing(2)
    .areas(controls);
    Regions {
        grid,
        arm,
        badge,
        good,
        bad,
        status,
    }
}

/// The button at column `x`, row `y` of a screen of `width`×`height`, if any.
pub fn button_at(width: u16, height: u16, x: u16, y: u16) -> Option<Button> {
    if width < MIN_WIDTH || height < MIN_HEIGHT {
        return None;
    }
    let r = regions(Rect::new(0, 0, width, height));
    let inside = |b: Rect| x >= b.x && x < b.right() && y >= b.y && y < b.bottom();
    if inside(r.good) {
        Some(Button::Good)
    } else if inside(r.bad) {
        Some(Button::Bad)
    } else {
        None
    }
}

/// Draw the participant view (the caller has cleared the screen and checked its size).
pub(crate) fn draw(app: &App, area: Rect, buf: &mut Buffer) {
    let t = &app.theme;
    let e = app.driver();
    let s = e.session();
    let r = regions(area);
    grid_panel(
        t,
        &GridView {
            grid: s.grid(),
            cup: s.cell(),
            trail: e.trail(),
            overlay: None,
        },
        r.grid,
        buf,
    );
    let state = e.arm_state();
    arm_panel(
        t,
        &ArmView {
            kind: e.arm_kind(),
            state: state.as_ref(),
            phase: e.phase(),
        },
        r.arm,
        buf,
    );
    Paragraph::new(Line::from(attention_badge(t, s.attending())))
        .centered()
        .block(panel(t, ""))
        .render(r.badge, buf);
    for (rect, label, style) in [(r.good, "+  good", t.good), (r.bad, "-  bad", t.bad)] {
        Paragraph::new(Line::styled(label, style))
            .centered()
            .block(panel(t, "").border_style(style))
            .render(rect, buf);
    }
    let cfg = s.config();
    let place = Item::text(
        0,
        format!(
            "episode {} of {}",
            (s.episode() + 1).min(cfg.episodes),
            cfg.episodes
        ),
        t.status,
    );
    let keys = [
        Item::text(0, "a attention", t.dim),
        Item::text(0, "+ good", t.dim),
        Item::text(0, "- bad", t.dim),
        Item::text(1, "u undo", t.dim),
        Item::text(0, "? help", t.dim),
        Item::text(0, "q quit", t.dim),
    ];
    let mut now = vec![place];
    now.extend(now_items(app));
    status_bar(t, &[], &now, app.notice(), &keys, r.status, buf);
}
