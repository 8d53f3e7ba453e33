//! A study participant's screens (`study run`): the instructions, the block about to start,
//! the participant view with the distractor task over the grid, the questionnaire, the
//! ranking and the thank-you; "paused" over any of them while the experimenter holds the
//! study. Nothing here names a condition's algorithm or the learner's internals, and nothing
//! shows the experimenter's keys.

use super::participant;
use super::parts::{clear_for, panel};
use crate::study::distractor::Shown;
use crate::study::neutral_name;
use crate::tui::layout::regions;
use crate::tui::study::{Block, Stage, StudyConsole};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Widget, Wrap};

/// The widest a card of text is drawn.
const CARD_W: u16 = 76;

/// Draw the participant's screen of the study.
pub(crate) fn draw(s: &StudyConsole, area: Rect, buf: &mut Buffer) {
    let t = &s.theme;
    if !clear_for(t, area, buf, "Enlarge it to go on.") {
        return;
    }
    let p = s.protocol();
    match &s.stage {
        Stage::Welcome if s.folder().resumed() => card(
            t,
            " Welcome back ",
            vec![
                Line::raw("Welcome back. We go on where you stopped."),
                Line::raw(""),
                hint(t, "Press Enter to go on."),
            ],
            area,
            buf,
        ),
        Stage::Welcome => {
            let mut lines: Vec<Line> = p
                .instructions
                .trim()
                .lines()
                .map(|l| Line::raw(l.to_owned()))
                .collect();
            lines.push(Line::raw(""));
            lines.push(Line::raw(
                "Keys: + a good move, - a bad move, u takes back your last press.",
            ));
            if p.distractor.is_some() {
                lines.push(Line::raw(
                    "When a number appears, add it to the number before it (0 for the first), type the sum and press Enter.",
                ));
            }
            lines.push(Line::raw(""));
            lines.push(hint(t, "Press Enter to begin."));
            card(t, " Welcome ", lines, area, buf);
        }
        Stage::Ready(Block::Practice) => card(
            t,
            " Practice ",
            vec![
                Line::raw(
                    "First, a practice robot, to learn the keys. It is not part of the study.",
                ),
                Line::raw(""),
                hint(t, "Press Enter to start."),
            ],
            area,
            buf,
        ),
        Stage::Ready(Block::Condition(position)) => {
            let name = neutral_name(*position);
            let mut lines = Vec::new();
            if *position > 0 {
                lines.push(Line::raw(format!(
                    "{} is done. Take a break if you like.",
                    neutral_name(position - 1)
                )));
                lines.push(Line::raw(""));
            }
            lines.push(Line::raw(format!("Next: {name}, a new robot to teach.")));
            lines.push(Line::raw(""));
            lines.push(hint(t, "Press Enter when you are ready."));
            let title = if *position > 0 { " Break " } else { " Ready " };
            card(t, title, lines, area, buf);
        }
        Stage::Teaching(teaching) => {
            participant::draw(&teaching.app, area, buf);
            if let Some(task) = teaching.task {
                task_box(t, task, &teaching.typed, regions(area).grid, buf);
            }
        }
        Stage::Questions {
            position,
            item,
            choice,
            ..
        } => {
            let q = &p.questions[*item];
            // The choice in brackets, so that it shows without colour too.
            let w = if q.points > 9 { 2 } else { 1 };
            let scale: Vec<Span> = (1..=q.points)
                .map(|v| {
                    if Some(v) == *choice {
                        Span::styled(
                            format!("[{v:>w$}]"),
                            t.accent.add_modifier(Modifier::REVERSED),
                        )
                    } else {
                        Span::styled(format!(" {v:>w$} "), t.text)
                    }
                })
                .collect();
            let anchors = match (&q.low, &q.high) {
                (Some(low), Some(high)) => format!("1 = {low} … {} = {high}", q.points),
                (Some(low), None) => format!("1 = {low}"),
                (None, Some(high)) => format!("{} = {high}", q.points),
                (None, None) => String::new(),
            };
            let keys = if q.points <= 9 {
                format!("Type 1–{} or use ← →, then Enter.", q.points)
            } else {
                "Use ← → to choose, then Enter.".to_owned()
            };
            let mut lines = vec![
                Line::raw(format!("About {}:", neutral_name(*position))),
                Line::raw(""),
                Line::styled(q.text.trim().to_owned(), t.title),
                Line::raw(""),
                Line::from(scale),
                Line::styled(anchors, t.dim),
                Line::raw(""),
                hint(t, &keys),
            ];
            if *item > 0 {
                lines.push(hint(t, "Backspace goes back to the question before."));
            }
            let title = format!(" Question {} of {} ", item + 1, p.questions.len());
            card(t, &title, lines, area, buf);
        }
        Stage::Ranking { picked } => {
            let n = s.folder().order().len();
            let mut lines = vec![
                Line::raw("Which robot did you like best? Press its letter, then the next best."),
                Line::raw(""),
            ];
            for (rank, &position) in picked.iter().enumerate() {
                lines.push(Line::styled(
                    format!("{}. {}", rank + 1, neutral_name(position)),
                    t.accent,
                ));
            }
            let left: Vec<String> = (0..n)
                .filter(|p| !picked.contains(p))
                .map(neutral_name)
                .collect();
            if picked.len() + 1 >= n {
                lines.push(Line::styled(
                    format!("{}. {}", n, left.join(", ")),
                    t.accent,
                ));
                lines.push(Line::raw(""));
                lines.push(hint(
                    t,
                    "Press Enter if this is right; Backspace changes it.",
                ));
            } else {
                lines.push(Line::raw(""));
                lines.push(Line::raw(format!("Still to rank: {}", left.join(", "))));
                if !picked.is_empty() {
                    lines.push(hint(t, "Backspace takes back the last one."));
                }
            }
            card(t, " Your favourite ", lines, area, buf);
        }
        Stage::Thanks => card(
            t,
            " Thank you ",
            vec![
                Line::raw("Thank you! That was all."),
                Line::raw("Please tell the experimenter that you have finished."),
            ],
            area,
            buf,
        ),
    }
    if s.held {
        let w = 44.min(area.width);
        let r = Rect::new(
            area.x + (area.width - w) / 2,
            area.y + area.height / 2 - 2,
            w,
            4,
        );
        Clear.render(r, buf);
        Paragraph::new(vec![
            Line::styled("❚❚ paused", t.accent),
            Line::raw("The experimenter will go on shortly."),
        ])
        .centered()
        .block(panel(t, "").style(t.text))
        .render(r, buf);
    }
}

fn hint<'a>(t: &Theme, text: &str) -> Line<'a> {
    Line::styled(text.to_owned(), t.dim)
}

/// Text in a bordered card in the middle of the screen, wrapped to its width.
fn card(t: &Theme, title: &str, lines: Vec<Line>, area: Rect, buf: &mut Buffer) {
    let w = CARD_W.min(area.width.saturating_sub(4));
    let inner_w = usize::from(w.saturating_sub(4)).max(1);
    let rows: u16 = lines
        .iter()
        .map(|l| (l.width().max(1).div_ceil(inner_w)) as u16)
        .sum();
    let h = (rows + 4).min(area.height);
    let r = Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    );
    Paragraph::new(lines)
        .wrap(Wrap { trim: false })
        .block(
            panel(t, title.to_owned())
                .style(t.text)
                .padding(ratatui::widgets::Padding::uniform(1)),
        )
        .render(r, buf);
}

/// The distractor task over the grid: the robot cannot be watched while it is answered.
fn task_box(t: &Theme, task: Shown, typed: &str, grid: Rect, buf: &mut Buffer) {
    Clear.render(grid, buf);
    let lines = vec![
        Line::raw(""),
        Line::styled(
            format!("{}", task.number),
            t.accent.add_modifier(Modifier::BOLD),
        ),
        Line::raw(""),
        Line::raw("Add it to the number before it (0 for the first)."),
        Line::raw("Type the sum, then Enter:"),
        Line::raw(""),
        Line::styled(format!("▸ {typed}_"), t.title),
    ];
    Paragraph::new(lines)
        .centered()
        .wrap(Wrap { trim: true })
        .block(panel(t, " A number ").style(t.text))
        .render(grid, buf);
}
