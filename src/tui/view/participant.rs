//! The participant view (`teach --participant`), for user studies: what a lay teacher needs
//! and nothing of the learner's internals — the grid, the arm, attention, and the good/bad
//! keys as buttons that can also be clicked.

use super::arm::{ArmView, arm_panel};
use super::grid::{grid_panel, live_grid};
use super::now::{now_items, run_state};
use super::parts::panel;
use super::status::{Item, attention_badge, status_bar};
use crate::tui::app::App;
use crate::tui::layout::regions;
use crate::tui::pacing::speed_label;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::Line;
use ratatui::widgets::{Paragraph, Widget};

/// Draw the participant view (the caller has cleared the screen and checked its size).
pub(crate) fn draw(app: &App, area: Rect, buf: &mut Buffer) {
    let t = &app.theme;
    let e = app.driver();
    let s = e.session();
    let r = regions(area);
    grid_panel(t, &live_grid(app, false), r.grid, buf);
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
    let episode = format!(
        "episode {} of {}",
        (s.episode() + 1).min(cfg.episodes),
        cfg.episodes
    );
    let place = Item::text(
        0,
        match &app.study_robot {
            Some(name) => format!("{name} · {episode}"),
            None => episode,
        },
        t.status,
    );
    // In a study only the label keys are the participant's.
    let keys: &[Item] = if app.study_robot.is_some() {
        &[
            Item::text(0, "+ good", t.dim),
            Item::text(0, "- bad", t.dim),
            Item::text(1, "u undo", t.dim),
        ]
    } else {
        &[
            Item::text(0, "a attention", t.dim),
            Item::text(0, "+ good", t.dim),
            Item::text(0, "- bad", t.dim),
            Item::text(1, "u undo", t.dim),
            Item::text(1, "space pause", t.dim),
            Item::text(2, "< > speed", t.dim),
            Item::text(0, "? help", t.dim),
            Item::text(0, "q quit", t.dim),
        ]
    };
    let mut now = vec![place, Item::new(0, vec![run_state(app, t.status)])];
    if app.study_robot.is_none() {
        now.push(Item::text(
            0,
            format!("speed {}", speed_label(app.speed())),
            t.status,
        ));
    }
    now.extend(now_items(app));
    status_bar(t, &[], &now, app.notice(), keys, r.status, buf);
}
