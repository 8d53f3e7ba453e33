//! The pieces every screen is drawn with: the panel layout, the cleared background with the
//! too-small notice, bordered panels, bars, and text fitted at a word boundary.

use crate::tui::layout::{MIN_HEIGHT, MIN_WIDTH};
use crate::tui::theme::Theme;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Block, Paragraph, Widget};

/// The decision panel's narrowest (its table, with a short bar).
const DECISION_MIN_W: u16 = 50;
/// The arm panel's width range.
const ARM_W: (u16, u16) = (32, 44);

/// Where the panels go.
pub(crate) struct Areas {
    pub grid: Rect,
    pub decision: Rect,
    pub arm: Rect,
    pub curve: Rect,
    pub status: Rect,
}

/// The size of one grid cell on screen, `(columns, rows)`: terminal cells are about twice as
/// tall as wide, so a cell is twice as many columns as rows.
fn cell_size(n: u16, width: u16, height: u16) -> (u16, u16) {
    let rows = (height.saturating_sub(3) / n).clamp(1, 4);
    let cols = (width.saturating_sub(2) / n).clamp(2, 2 * rows);
    (cols, rows.min(cols.div_ceil(2)).max(1))
}

/// Clear the screen and lay the panels out for an `n`×`n` grid over a status bar of
/// `status_h` lines; `None` (with a notice drawn) when the terminal is too small.
///
/// Wide screens put grid, decision and arm side by side over the curve. Narrower ones (80
/// columns, or a large grid) keep grid and decision on top and put the arm beside the
/// curve, so the decision table keeps every column.
pub(crate) fn layout(
    t: &Theme,
    n: u16,
    status_h: u16,
    area: Rect,
    buf: &mut Buffer,
) -> Option<Areas> {
    if !clear(t, area, buf) {
        return None;
    }
    // The curve keeps at least four rows of plot (a two-row sparkline misleads).
    let bottom_h = (area.height / 3).clamp(8, 14);
    let [main, bottom, status] = Layout::vertical([
        Constraint::Min(12),
        Constraint::Length(bottom_h),
        Constraint::Length(status_h),
    ])
    .areas(area);
    let arm_w = (area.width * 3 / 10).clamp(ARM_W.0, ARM_W.1);
    let room_wide = area.width.saturating_sub(arm_w + DECISION_MIN_W);
    let (cw, _) = cell_size(n, room_wide.min(area.width * 2 / 5), main.height);
    let grid_w = n * cw + 2;
    if grid_w <= room_wide && room_wide >= 2 * n + 2 {
        let [grid, decision, arm] = Layout::horizontal([
            Constraint::Length(grid_w.max(24)),
            Constraint::Min(DECISION_MIN_W),
            Constraint::Length(arm_w),
        ])
        .areas(main);
        return Some(Areas {
            grid,
            decision,
            arm,
            curve: bottom,
            status,
        });
    }
    let room = area.width.saturating_sub(DECISION_MIN_W);
    let (cw, _) = cell_size(n, room.min(area.width / 2), main.height);
    let [grid, decision] = Layout::horizontal([
        Constraint::Length((n * cw + 2).clamp(24, room)),
        Constraint::Min(DECISION_MIN_W),
    ])
    .areas(main);
    let [curve, arm] =
        Layout::horizontal([Constraint::Min(30), Constraint::Length(ARM_W.0)]).areas(bottom);
    Some(Areas {
        grid,
        decision,
        arm,
        curve,
        status,
    })
}

/// Paint the theme's background over `area`; false (with the notice drawn) when it is below
/// the minimum size.
pub(crate) fn clear(t: &Theme, area: Rect, buf: &mut Buffer) -> bool {
    clear_for(t, area, buf, "Enlarge it, or q to quit.")
}

/// [`clear`], with `what_to_do` as the too-small notice's last line.
pub(crate) fn clear_for(t: &Theme, area: Rect, buf: &mut Buffer, what_to_do: &str) -> bool {
    Block::new().style(t.text).render(area, buf);
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        too_small(area, buf, t, what_to_do);
        return false;
    }
    true
}

pub(crate) fn panel<'a>(t: &Theme, title: impl Into<Line<'a>>) -> ratatui::widgets::Block<'a> {
    Block::bordered()
        .border_style(t.border)
        .title(title.into().style(t.title))
}

/// Below the minimum: what is wrong, that the session waits, and what to do, in lines short
/// enough for 40×12.
fn too_small(area: Rect, buf: &mut Buffer, t: &Theme, what_to_do: &str) {
    let w = usize::from(area.width);
    let lines = vec![
        Line::styled(fit("Terminal too small.", w), t.accent),
        Line::styled(
            fit(
                &format!(
                    "Needs {MIN_WIDTH}×{MIN_HEIGHT}, is {}×{}.",
                    area.width, area.height
                ),
                w,
            ),
            t.text,
        ),
        Line::styled(fit("Paused until it is larger.", w), t.text),
        Line::styled(fit(what_to_do, w), t.dim),
    ];
    let h = (lines.len() as u16).min(area.height);
    let y = area.y + area.height.saturating_sub(h) / 2;
    Paragraph::new(lines)
        .centered()
        .render(Rect::new(area.x, y, area.width, h), buf);
}

/// A bar of `frac` × `width` cells, in eighths.
pub(crate) fn bar(frac: f64, width: usize) -> String {
    const EIGHTHS: [char; 8] = [' ', '▏', '▎', '▍', '▌', '▋', '▊', '▉'];
    let units = (frac.clamp(0.0, 1.0) * width as f64 * 8.0).round() as usize;
    let mut s = "█".repeat(units / 8);
    if !units.is_multiple_of(8) {
        s.push(EIGHTHS[units % 8]);
    }
    s
}

/// `text` if it fits in `width` columns, else shortened at the last word boundary that
/// leaves room for "…" (mid-word only when the first word alone is too long).
pub fn fit(text: &str, width: usize) -> String {
    let len = text.chars().count();
    if len <= width {
        return text.to_owned();
    }
    if width == 0 {
        return String::new();
    }
    let keep: String = text.chars().take(width - 1).collect();
    let cut = match keep.rfind(' ') {
        Some(i) if i > 0 => keep[..i].trim_end().to_owned(),
        _ => keep,
    };
    format!("{cut}…")
}

/// A notice fitted to `width` columns without losing what to press: the instruction after
/// its last `; ` or `: ` stays whole (its closing parenthesis dropped first if need be) and
/// the words before it are shortened; a notice without one is [`fit`].
pub fn fit_notice(text: &str, width: usize) -> String {
    if text.chars().count() <= width {
        return text.to_owned();
    }
    let Some((head, sep, tail, short_tail)) = instruction(text) else {
        return fit(text, width);
    };
    for instruction in [tail, short_tail] {
        let room = width.saturating_sub(instruction.chars().count() + sep.len());
        if room >= 2 {
            return format!("{}{sep}{instruction}", fit(head, room));
        }
        if instruction.chars().count() <= width {
            return instruction.to_owned();
        }
    }
    fit(text, width)
}

/// A notice split at its instruction (what to press, after the last `; ` or `: `): the words
/// before it, the separator, the instruction, and the instruction without a closing `(…)`.
fn instruction(text: &str) -> Option<(&str, &'static str, &str, &str)> {
    let (at, sep) = ["; ", ": "]
        .iter()
        .filter_map(|sep| text.rfind(sep).map(|i| (i, *sep)))
        .max_by_key(|(i, _)| *i)?;
    let tail = &text[at + sep.len()..];
    let short_tail = match tail.rfind(" (") {
        Some(i) if tail.ends_with(')') => &tail[..i],
        _ => tail,
    };
    Some((&text[..at], sep, tail, short_tail))
}

/// The fewest columns [`fit_notice`] needs to keep the notice's instruction.
pub fn notice_floor(text: &str) -> usize {
    instruction(text).map_or(SHORT_NOTICE, |(.., short)| short.chars().count())
}

/// The room a notice without an instruction is worth showing in.
const SHORT_NOTICE: usize = 8;

/// The first of `candidates` (longest first) that fits in `width` columns, else nothing: for
/// a line of numbers that drops a label or a field rather than cut a number.
pub fn first_fitting(candidates: &[String], width: usize) -> String {
    candidates
        .iter()
        .find(|c| c.chars().count() <= width)
        .cloned()
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_notice_keeps_its_instruction_whole() {
        let n = "arm fault: the move was aborted (scripted); r recovers (the episode restarts)";
        assert_eq!(fit_notice(n, 100), n);
        assert_eq!(
            fit_notice(n, 60),
            "arm fault: the move was…; r recovers (the episode restarts)"
        );
        assert_eq!(fit_notice(n, 30), "arm fault: the…; r recovers");
        assert_eq!(fit_notice(n, 12), "r recovers");
        assert_eq!(
            fit_notice(
                "ep 3: goal reached in 14 steps; paused, space starts the next",
                40
            ),
            "ep 3:…; paused, space starts the next"
        );
        assert_eq!(fit_notice("no instruction here at all", 12), "no…");
    }

    #[test]
    fn fit_shortens_at_a_word_boundary() {
        assert_eq!(
            fit("episode over: goal reached", 30),
            "episode over: goal reached"
        );
        assert_eq!(fit("episode over: goal reached", 20), "episode over: goal…");
        assert_eq!(fit("unbreakable", 5), "unbr…");
        assert_eq!(fit("anything", 0), "");
    }
}
