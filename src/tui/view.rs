//! The screen, drawn from [`App`] alone: no mutation, no clock, so every frame is a snapshot
//! of state. The panels take plain views of what they draw, so the replay screen
//! (`replay_view.rs`) draws a recorded step with the same widgets.

use super::app::{App, speed_label};
use super::keys::{self, Console, Intent, KEYS};
use super::theme::Theme;
use crate::arm::{ArmState, ArmStatus, RoutineStep};
use crate::driver::Phase;
use crate::learner::{BoostSource, Decision, Learner, Rule};
use crate::session::{EpisodeSummary, SessionConfig};
use crate::task::{Action, Cell, Grid};
use ratatui::Frame;
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Line as CanvasLine, Points};
use ratatui::widgets::{Block, Clear, Paragraph, Widget};

/// The smallest terminal the console lays out in.
pub const MIN_WIDTH: u16 = 80;
pub const MIN_HEIGHT: u16 = 24;

/// Draw the whole screen.
pub fn draw(frame: &mut Frame, app: &App) {
    frame.render_widget(app, frame.area());
}

/// Where the panels go.
pub(crate) struct Areas {
    pub grid: Rect,
    pub decision: Rect,
    pub arm: Rect,
    pub curve: Rect,
    pub status: Rect,
}

/// Clear the screen and lay the panels out for an `n`×`n` grid over a status bar of
/// `status_h` lines; `None` (with a notice drawn) when the terminal is too small.
pub(crate) fn layout(
    t: &Theme,
    n: u16,
    status_h: u16,
    area: Rect,
    buf: &mut Buffer,
) -> Option<Areas> {
    Block::new().style(t.text).render(area, buf);
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        too_small(area, buf, t);
        return None;
    }
    let [main, curve, status] = Layout::vertical([
        Constraint::Min(12),
        Constraint::Length((area.height / 4).clamp(6, 12)),
        Constraint::Length(status_h),
    ])
    .areas(area);
    let grid_w = (n * 4 + 2).min(main.width / 3).max(12);
    let arm_w = (main.width * 3 / 10).clamp(30, 44);
    let [grid, decision, arm] = Layout::horizontal([
        Constraint::Length(grid_w),
        Constraint::Min(40),
        Constraint::Length(arm_w),
    ])
    .areas(main);
    Some(Areas {
        grid,
        decision,
        arm,
        curve,
        status,
    })
}

impl Widget for &App {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let t = &self.theme;
        let e = self.driver();
        let s = e.session();
        let Some(a) = layout(t, s.grid().size, 2, area, buf) else {
            return;
        };
        let grid = GridView {
            grid: s.grid(),
            cup: s.cell(),
            trail: e.trail(),
            overlay: self.overlay.then(|| s.learner()),
        };
        grid_panel(t, &grid, a.grid, buf);
        let decision = shown_decision(self).map(|(d, moving)| DecisionView {
            decision: d,
            when: if moving { "executing" } else { "taken" },
            details: learner_lines(t, s.learner(), d),
        });
        // Before the first step: say what the arm is doing, or how to start.
        let (first, then) = match e.phase() {
            Phase::Moving { step, .. } => (
                format!("No step yet: the arm is {}.", routine_name(step)),
                "The learner starts once the cup is gripped.",
            ),
            _ if self.paused => (
                "No step yet.".to_owned(),
                "Press space to run, or . to take one step.",
            ),
            _ => ("No step yet.".to_owned(), "Running: step 1 is on its way."),
        };
        decision_panel(t, decision, &[&first, then], a.decision, buf);
        let state = e.arm_state();
        let arm = ArmView {
            kind: e.arm_kind().as_str(),
            state: state.as_ref(),
            phase: e.phase(),
        };
        arm_panel(t, &arm, a.arm, buf);
        let curve = CurveView {
            config: s.config(),
            grid: s.grid(),
            summaries: s.summaries(),
            running: (!s.is_finished()).then(|| s.attending()),
        };
        curve_panel(t, &curve, a.curve, buf);
        let notice: Vec<Span> = self
            .notice()
            .map(|n| Span::styled(format!(" {n} "), t.notice))
            .into_iter()
            .collect();
        status_bar(
            t,
            vec![status_line(self)],
            notice,
            &hints(self),
            a.status,
            buf,
        );
        if self.help {
            help_overlay(
                t,
                self.mode.into(),
                &format!(" Keys · {} · ? closes ", self.mode.name()),
                " A label given while attention is off turns attention on.",
                area,
                buf,
            );
        }
    }
}

pub(crate) fn panel<'a>(t: &Theme, title: impl Into<Line<'a>>) -> Block<'a> {
    Block::bordered()
        .border_style(t.border)
        .title(title.into().style(t.title))
}

fn too_small(area: Rect, buf: &mut Buffer, t: &Theme) {
    let lines = vec![
        Line::styled("The terminal is too small.", t.accent),
        Line::styled(
            format!(
                "amps-lab needs at least {MIN_WIDTH}×{MIN_HEIGHT}; this one is {}×{}.",
                area.width, area.height
            ),
            t.text,
        ),
        Line::styled("Enlarge the window, or press q to quit.", t.dim),
    ];
    let h = (lines.len() as u16).min(area.height);
    let y = area.y + area.height.saturating_sub(h) / 2;
    Paragraph::new(lines)
        .centered()
        .render(Rect::new(area.x, y, area.width, h), buf);
}

/// The decision the probability panel shows: the step in progress, else the last one taken.
fn shown_decision(app: &App) -> Option<(&Decision, bool)> {
    let e = app.driver();
    e.session()
        .pending()
        .map(|d| (d, true))
        .or_else(|| e.last_outcome().map(|o| (&o.decision, false)))
}

/// What the grid panel draws.
pub(crate) struct GridView<'a> {
    pub grid: Grid,
    pub cup: Cell,
    /// The episode's cells so far.
    pub trail: &'a [Cell],
    /// The learner whose per-cell overlay (greedy action, δ, A_good) to draw, if any.
    pub overlay: Option<&'a Learner>,
}

pub(crate) fn grid_panel(t: &Theme, v: &GridView, area: Rect, buf: &mut Buffer) {
    let g = v.grid;
    let title = if v.overlay.is_some() {
        " Grid · overlay "
    } else {
        " Grid "
    };
    let block = panel(t, title);
    let inner = block.inner(area);
    block.render(area, buf);
    let n = g.size;
    let cw = (inner.width / n).clamp(1, 4);
    let ch = (inner.height / n).clamp(1, 2);
    let cols = (inner.width / cw).min(n);
    let rows = (inner.height / ch).min(n);
    let (trail, cup) = (v.trail, v.cup);
    for r in 0..rows {
        for c in 0..cols {
            let cell = Cell::new(r, c);
            let x = inner.x + c * cw;
            let y = inner.y + r * ch;
            let (sym, style) = if cell == cup {
                ("●", t.cup)
            } else if cell == g.goal() {
                ("◎", t.goal)
            } else if cell == g.start() {
                ("S", t.start)
            } else if trail.contains(&cell) {
                ("•", t.trail)
            } else {
                ("·", t.dim)
            };
            let sx = x + (cw.saturating_sub(1)) / 2;
            buf.set_string(sx, y, sym, style);
            let Some(learner) = v.overlay else {
                continue;
            };
            let memory = learner.memory();
            let q = learner.q_row(cell);
            let trained = g.available(cell).iter().any(|a| q[a.index()] != 0.0);
            let good = memory.good(cell);
            let arrow = learner.greedy(cell).filter(|_| trained);
            let delta: i64 = Action::ALL.iter().map(|&a| memory.delta(cell, a)).sum();
            let delta_style = match delta.signum() {
                1 => t.good,
                -1 => t.bad,
                _ => t.dim,
            };
            if ch >= 2 {
                if let Some(a) = arrow {
                    let st = if good.contains(a) { t.good } else { t.accent };
                    buf.set_string(x, y + 1, a.arrow().to_string(), st);
                }
                if delta != 0 && cw >= 3 {
                    // Two characters at most, so neighbouring cells stay apart.
                    let txt = match delta {
                        -9..=9 => format!("{delta:+}"),
                        10.. => "++".into(),
                        _ => "--".into(),
                    };
                    buf.set_string(x + 1, y + 1, txt, delta_style);
                }
            } else if let Some(a) = arrow
                && sx + 1 < x + cw
            {
                let st = if good.contains(a) { t.good } else { t.accent };
                buf.set_string(sx + 1, y, a.arrow().to_string(), st);
            }
            if !good.is_empty() && cw >= 4 {
                buf.set_string(x + cw - 1, y, "✓", t.good);
            }
        }
    }
    let legend_y = inner.y + rows * ch;
    if legend_y < inner.y + inner.height {
        let mut spans = vec![
            Span::styled("● ", t.cup),
            Span::styled("cup ", t.dim),
            Span::styled("◎ ", t.goal),
            Span::styled("goal ", t.dim),
            Span::styled("• ", t.trail),
            Span::styled("trail", t.dim),
        ];
        if n > rows.min(cols) {
            spans = vec![Span::styled(
                format!("showing {cols}×{rows} of {n}×{n}"),
                t.dim,
            )];
        }
        Paragraph::new(Line::from(spans)).render(Rect::new(inner.x, legend_y, inner.width, 1), buf);
    }
}

fn bar(frac: f64, width: usize) -> String {
    const EIGHTHS: [char; 8] = [' ', '▏', '▎', '▍', '▌', '▋', '▊', '▉'];
    let units = (frac.clamp(0.0, 1.0) * width as f64 * 8.0).round() as usize;
    let mut s = "█".repeat(units / 8);
    if !units.is_multiple_of(8) {
        s.push(EIGHTHS[units % 8]);
    }
    s
}

/// What the decision panel draws: a decision's probability breakdown, then lines about it
/// from whoever shows it (the live learner's Q row and δ, or a recorded step's outcome).
pub(crate) struct DecisionView<'a> {
    pub decision: &'a Decision,
    /// `executing`, `taken`, …
    pub when: &'a str,
    pub details: Vec<Line<'a>>,
}

/// The decision panel; `empty` is what it says when there is no decision.
pub(crate) fn decision_panel(
    t: &Theme,
    v: Option<DecisionView>,
    empty: &[&str],
    area: Rect,
    buf: &mut Buffer,
) {
    let Some(DecisionView {
        decision: d,
        when,
        details,
    }) = v
    else {
        let block = panel(t, " Decision ");
        Paragraph::new(
            empty
                .iter()
                .map(|l| Line::styled(*l, t.dim))
                .collect::<Vec<_>>(),
        )
        .block(block)
        .render(area, buf);
        return;
    };
    let title = Line::from(vec![Span::raw(format!(
        " Decision · ep {} step {} at {} · {when} ",
        d.episode + 1,
        d.step + 1,
        d.cell
    ))]);
    let block = panel(t, title);
    let inner = block.inner(area);
    block.render(area, buf);
    let bar_w = usize::from(inner.width.saturating_sub(43));
    let mut lines = vec![Line::styled(
        format!(
            "  {:<7}{:>6}{:>6} {:<6}{:>7}{:>6}",
            "action", "Pr_q", "Pr_c", "AMPS", "boost", "final"
        ),
        t.dim,
    )];
    // Formed from the decision's inputs: once per frame, not once per row.
    let (pr_q, pr_c, final_probs) = (d.pr_q(), d.pr_c(), d.final_probs());
    for a in Action::ALL {
        let i = a.index();
        let chosen = a == d.chosen;
        let mark = if chosen {
            Span::styled("▶ ", t.accent)
        } else {
            Span::raw("  ")
        };
        let name = Span::styled(
            format!("{} {:<5}", a.arrow(), a.name()),
            if chosen { t.accent } else { t.text },
        );
        if !d.available.contains(a) {
            lines.push(Line::from(vec![
                mark,
                name,
                Span::styled("  off the grid", t.dim),
            ]));
            continue;
        }
        let pr_c = pr_c.map_or_else(|| "—".to_string(), |p| format!("{:.3}", p[i]));
        let (amps, amps_style) = if d.masked.contains(a) {
            ("masked", t.bad)
        } else if d.rule == Rule::Plain {
            ("—", t.dim)
        } else {
            ("kept", t.good)
        };
        let (boost, boost_style) = match d.boost {
            Some(b) if b.action == a => (
                format!("×{:.2}{}", b.factor, if b.effective { "" } else { "*" }),
                t.boost,
            ),
            _ => ("—".to_string(), t.dim),
        };
        let p = final_probs[i];
        lines.push(Line::from(vec![
            mark,
            name,
            Span::styled(format!("{:>6.3}", pr_q[i]), t.text),
            Span::styled(format!("{pr_c:>6}"), t.text),
            Span::styled(format!(" {amps:<6}"), amps_style),
            Span::styled(format!("{boost:>7}"), boost_style),
            Span::styled(format!("{p:>6.3} "), if chosen { t.accent } else { t.text }),
            Span::styled(bar(p, bar_w), if chosen { t.bar_chosen } else { t.bar }),
        ]));
    }
    let rule = match d.rule {
        Rule::Plain => "plain: no attention rule",
        Rule::Explore => "explore: avoid actions judged here",
        Rule::Exploit => "exploit: keep to actions judged good",
        Rule::GoodOnly => "unattended: keep to actions judged good",
    };
    lines.push(Line::raw(""));
    lines.push(Line::from(vec![
        Span::styled("rule  ", t.dim),
        Span::styled(rule, t.text),
    ]));
    lines.push(Line::from(vec![
        Span::styled("τ     ", t.dim),
        Span::styled(format!("{:.4}", d.tau), t.text),
        Span::styled("   attending ", t.dim),
        if d.attending {
            Span::styled(" yes ", t.attention_on)
        } else {
            Span::styled(" no ", t.attention_off)
        },
    ]));
    if let Some(b) = d.boost {
        let src = match b.source {
            BoostSource::BestAction => "Best Action",
            BoostSource::Similarity => "Similarity",
        };
        let mut txt = format!(
            "{src} boosts {} ×{} (support {})",
            b.action, b.factor, b.support
        );
        if let Some(c) = b.from_cell {
            txt.push_str(&format!(" from {c}"));
        }
        if !b.effective {
            txt.push_str(" — * masked, no effect");
        }
        lines.push(Line::from(vec![
            Span::styled("boost ", t.dim),
            Span::styled(txt, t.boost),
        ]));
    }
    lines.extend(details);
    Paragraph::new(lines).render(inner, buf);
}

/// The live learner's Q row and feedback balance δ at the decision's cell.
fn learner_lines<'a>(t: &Theme, learner: &Learner, d: &Decision) -> Vec<Line<'a>> {
    let q = learner.q_row(d.cell);
    let memory = learner.memory();
    let mut qline = vec![Span::styled("Q     ", t.dim)];
    let mut dline = vec![Span::styled("δ     ", t.dim)];
    for a in d.available.iter() {
        qline.push(Span::styled(
            format!("{} {:>7.3}  ", a.arrow(), q[a.index()]),
            t.text,
        ));
        let delta = memory.delta(d.cell, a);
        dline.push(Span::styled(
            format!("{} {:>+7}  ", a.arrow(), delta),
            match delta.signum() {
                1 => t.good,
                -1 => t.bad,
                _ => t.dim,
            },
        ));
    }
    vec![Line::from(qline), Line::from(dline)]
}

/// What a routine step is, in a word or two.
fn routine_name(step: &RoutineStep) -> String {
    match step {
        RoutineStep::Home => "going home".into(),
        RoutineStep::Grip { cell } => format!("gripping at {cell}"),
        RoutineStep::Push { from, action } => format!("pushing {action} from {from}"),
        RoutineStep::CarryBack { to, .. } => format!("carrying back to {to}"),
        RoutineStep::Release { cell } => format!("releasing at {cell}"),
    }
}

/// The connection state as the arm panel names it.
fn connection(kind: &str, status: &ArmStatus, phase: &Phase) -> String {
    match status {
        ArmStatus::Faulted { reason } => format!("faulted: {reason}"),
        ArmStatus::Disconnected { reason } => format!("disconnected: {reason}"),
        ArmStatus::Moving => match phase {
            Phase::Moving { fraction, .. } => format!("moving {:.0}%", fraction * 100.0),
            _ => "moving".into(),
        },
        ArmStatus::Idle if kind == "sim" => "simulated".into(),
        ArmStatus::Idle => "connected".into(),
    }
}

/// Side view of the arm: each point of the kinematic chain (base, six joints, flange, tool)
/// as `(reach, height)` in metres, in the vertical plane joint 1 turns to.
pub fn side_view(joints_deg: &[f64; 6]) -> [(f64, f64); 9] {
    let q = joints_deg.map(f64::to_radians);
    let (s, c) = q[0].sin_cos();
    crate::arm::kinematics::chain_points(&q).map(|p| (p.x * c + p.y * s, p.z))
}

fn colour(s: Style) -> Color {
    s.fg.unwrap_or(Color::Reset)
}

/// What the arm panel draws.
pub(crate) struct ArmView<'a> {
    /// `none`, `sim`, `kortex`.
    pub kind: &'a str,
    pub state: Option<&'a ArmState>,
    /// What the driver is doing with the arm (a replay shows a recorded state: `Ready`).
    pub phase: &'a Phase,
}

pub(crate) fn arm_panel(t: &Theme, v: &ArmView, area: Rect, buf: &mut Buffer) {
    let kind = v.kind;
    let Some(state) = v.state else {
        let lines = if kind == "none" {
            ["No arm: the learner", "steps on its own."]
        } else {
            ["No arm state", "recorded for this step."]
        };
        Paragraph::new(lines.map(|l| Line::styled(l, t.dim)).to_vec())
            .block(panel(t, " Arm "))
            .render(area, buf);
        return;
    };
    let conn = connection(kind, &state.status, v.phase);
    let conn_style = match state.status {
        ArmStatus::Faulted { .. } | ArmStatus::Disconnected { .. } => t.fault,
        ArmStatus::Moving => t.accent,
        ArmStatus::Idle => t.good,
    };
    let block = panel(
        t,
        Line::from(vec![
            Span::raw(format!(" Arm · {kind} · ")),
            Span::styled(conn, conn_style),
            Span::raw(" "),
        ]),
    );
    let inner = block.inner(area);
    block.render(area, buf);
    let [text, view] = Layout::vertical([Constraint::Length(6), Constraint::Min(0)]).areas(inner);
    let j = state.joints_deg;
    let mut lines = Vec::new();
    for row in 0..3 {
        let mut spans = Vec::new();
        for col in 0..2 {
            let i = row + col * 3;
            spans.push(Span::styled(format!("J{} ", i + 1), t.dim));
            spans.push(Span::styled(format!("{:>7.1}°   ", j[i]), t.text));
        }
        lines.push(Line::from(spans));
    }
    let closed = state.gripper.clamp(0.0, 1.0);
    lines.push(Line::from(vec![
        Span::styled("grip ", t.dim),
        Span::styled(bar(closed, 8), t.arm_joint),
        Span::styled(
            format!(
                " {:.0}% {}",
                closed * 100.0,
                if closed > 0.05 { "closed" } else { "open" }
            ),
            t.text,
        ),
    ]));
    lines.push(Line::from(vec![
        Span::styled("tool ", t.dim),
        Span::styled(
            format!(
                "x {:.3} y {:.3} z {:.3} m",
                state.tool.x, state.tool.y, state.tool.z
            ),
            t.text,
        ),
    ]));
    lines.push(match v.phase {
        Phase::Moving { step, .. } => Line::styled(routine_name(step), t.accent),
        Phase::Faulted { fault } => Line::styled(format!("{fault} · r recovers"), t.fault),
        Phase::Waiting { reason } => Line::styled(reason.clone(), t.fault),
        Phase::Ready | Phase::Finished => Line::styled("holding", t.dim),
    });
    Paragraph::new(lines).render(text, buf);
    if view.height >= 3 {
        arm_drawing(state, t, view, buf);
    }
}

fn arm_drawing(state: &ArmState, t: &Theme, area: Rect, buf: &mut Buffer) {
    let pts = side_view(&state.joints_deg);
    let link = colour(t.arm_link);
    let joint = colour(t.arm_joint);
    let table = colour(t.arm_table);
    let tool_reach = state.tool.x.hypot(state.tool.y);
    Canvas::default()
        .marker(Marker::Braille)
        .x_bounds([-0.25, 0.95])
        .y_bounds([-0.05, 1.05])
        .paint(|ctx| {
            ctx.draw(&CanvasLine::new(-0.2, 0.0, 0.9, 0.0, table));
            for w in pts.windows(2) {
                ctx.draw(&CanvasLine::new(w[0].0, w[0].1, w[1].0, w[1].1, link));
            }
            ctx.layer();
            ctx.draw(&Points::new(&pts[1..7], joint));
            ctx.print(
                tool_reach,
                state.tool.z.max(0.0),
                Span::styled("◆", t.arm_joint),
            );
        })
        .render(area, buf);
}

/// What the learning curve draws.
pub(crate) struct CurveView<'a> {
    pub config: &'a SessionConfig,
    pub grid: Grid,
    /// The episodes finished so far.
    pub summaries: &'a [EpisodeSummary],
    /// While an episode runs: whether the teacher attends (the cursor's shading).
    pub running: Option<bool>,
}

pub(crate) fn curve_panel(t: &Theme, v: &CurveView, area: Rect, buf: &mut Buffer) {
    let cfg = v.config;
    let best = cfg.max_steps.saturating_sub(v.grid.shortest_path()).max(1);
    let sums = v.summaries;
    let reached = sums.iter().filter(|e| e.reached).count();
    let title = Line::from(vec![
        Span::raw(format!(
            " Learning curve · score per episode (best {best}) · "
        )),
        Span::styled(" attended ", t.curve_attended),
        Span::raw(" "),
    ]);
    let block = panel(t, title);
    let inner = block.inner(area);
    block.render(area, buf);
    if inner.height < 2 || inner.width < 8 {
        return;
    }
    let [plot, info] = Layout::vertical([Constraint::Min(1), Constraint::Length(1)]).areas(inner);
    let axis_w = 4;
    let cols = plot.width.saturating_sub(axis_w);
    let colw = (cols / u16::try_from(cfg.episodes).unwrap_or(u16::MAX).max(1)).clamp(1, 3);
    let visible = usize::from(cols / colw);
    let skip = (sums.len() + 1).saturating_sub(visible);
    buf.set_string(plot.x, plot.y, format!("{best:>3}"), t.dim);
    buf.set_string(plot.x, plot.y + plot.height - 1, format!("{:>3}", 0), t.dim);
    let h = f64::from(plot.height);
    for (k, e) in sums.iter().enumerate().skip(skip) {
        let x = plot.x + axis_w + (k - skip) as u16 * colw;
        let units = (f64::from(e.score) / f64::from(best) * h * 8.0).round() as u16;
        for row in 0..plot.height {
            let y = plot.y + plot.height - 1 - row;
            let filled = units.saturating_sub(row * 8).min(8);
            let ch = match filled {
                0 => " ",
                1 => "▁",
                2 => "▂",
                3 => "▃",
                4 => "▄",
                5 => "▅",
                6 => "▆",
                7 => "▇",
                _ => "█",
            };
            let ch = if row == 0 && !e.reached { "×" } else { ch };
            let style = if !e.reached && row == 0 {
                t.bad
            } else {
                t.curve
            };
            let style = if e.attended {
                style.patch(t.curve_attended)
            } else {
                style
            };
            for dx in 0..colw {
                buf.set_string(x + dx, y, ch, style);
            }
        }
    }
    if let Some(attending) = v.running {
        let k = sums.len() - skip;
        let x = plot.x + axis_w + k as u16 * colw;
        if x < plot.x + plot.width {
            let style = if attending {
                t.accent.patch(t.curve_attended)
            } else {
                t.accent
            };
            buf.set_string(x, plot.y + plot.height - 1, "▏", style);
        }
    }
    let last = sums.last().map_or_else(
        || "no episode finished yet".to_string(),
        |e| {
            format!(
                "last: ep {} score {} in {} steps{}",
                e.episode + 1,
                e.score,
                e.steps,
                if e.reached { "" } else { " (timed out)" }
            )
        },
    );
    let tail = &sums[sums.len().saturating_sub(10)..];
    let mean = if tail.is_empty() {
        String::new()
    } else {
        let m = tail.iter().map(|e| f64::from(e.score)).sum::<f64>() / tail.len() as f64;
        format!(" · mean of last {}: {m:.1}", tail.len())
    };
    Paragraph::new(Line::styled(
        format!("{last}{mean} · goal reached {reached}/{}", sums.len()),
        t.dim,
    ))
    .render(info, buf);
}

/// The intents worth a hint in the current state.
fn hints(app: &App) -> Vec<Intent> {
    let mut v = vec![Intent::ToggleAttention];
    if app.teaching() {
        v.extend([Intent::LabelGood, Intent::LabelBad]);
    }
    match app.driver().phase() {
        Phase::Faulted { .. } | Phase::Waiting { .. } => v.push(Intent::Recover),
        Phase::Moving { .. } => v.push(Intent::StopArm),
        _ => {}
    }
    v.extend([
        Intent::TogglePause,
        Intent::StepOnce,
        Intent::Slower,
        Intent::Faster,
    ]);
    if app.teaching() {
        v.push(Intent::ToggleOracleAssist);
    }
    v.extend([Intent::ToggleOverlay, Intent::ToggleHelp, Intent::Quit]);
    v
}

/// The live console's first status line.
fn status_line(app: &App) -> Vec<Span<'static>> {
    let t = &app.theme;
    let e = app.driver();
    let s = e.session();
    let cfg = s.config();
    let sep = || Span::styled(" │ ", t.status);
    let episode = if s.is_finished() {
        format!("ep {0}/{0} done", cfg.episodes)
    } else {
        format!(
            "ep {}/{} step {}/{}",
            s.episode() + 1,
            cfg.episodes,
            s.step_in_episode(),
            cfg.max_steps
        )
    };
    let run = match e.phase() {
        Phase::Finished => Span::styled(" FINISHED ", t.accent),
        Phase::Faulted { .. } => Span::styled(" FAULT ", t.fault),
        Phase::Waiting { .. } => Span::styled(" WAITING FOR THE ARM ", t.fault),
        _ if app.paused => Span::styled("❚❚ paused", t.status),
        _ => Span::styled("▶ running", t.status),
    };
    let mut spans = vec![
        Span::styled(format!(" {} ", app.mode.name()), t.accent.patch(t.status)),
        sep(),
        Span::styled(cfg.profile.name.clone(), t.status),
        sep(),
        Span::styled(cfg.algorithm.title(), t.status),
        sep(),
        Span::styled(episode, t.status),
        sep(),
        Span::styled(format!("τ {:.3}", s.tau()), t.status),
        Span::styled(" ", t.status),
        attention_badge(t, s.attending()),
        Span::styled(" ", t.status),
        Span::styled(format!("labels {}", s.labels_given()), t.status),
        sep(),
        Span::styled(format!("speed {}", speed_label(app.speed())), t.status),
        sep(),
        run,
    ];
    if app.oracle_assist() {
        spans.push(sep());
        spans.push(Span::styled("oracle labels", t.status));
    }
    spans.push(sep());
    spans.push(match app.recording() {
        Some(r) => match r.error {
            Some(e) => Span::styled(format!("recording stopped: {e}"), t.fault),
            None => {
                let name = r.path.file_name().map_or_else(
                    || r.path.display().to_string(),
                    |n| n.to_string_lossy().into_owned(),
                );
                // Recordings are named by their timestamp first; that part identifies them.
                let short: String = name.chars().take(20).collect();
                let more = if short.len() < name.len() { "…" } else { "" };
                Span::styled(format!("● rec {short}{more}"), t.status)
            }
        },
        None => Span::styled("not recording", t.status),
    });
    spans
}

/// The ATTENTION ON/OFF badge: impossible to miss.
pub(crate) fn attention_badge(t: &Theme, on: bool) -> Span<'static> {
    if on {
        Span::styled(" ATTENTION ON ", t.attention_on)
    } else {
        Span::styled(" ATTENTION OFF ", t.attention_off)
    }
}

/// The status bar: the status `lines`, then a line of notices and the hints of `hints` from
/// the key table.
pub(crate) fn status_bar(
    t: &Theme,
    lines: Vec<Vec<Span>>,
    notices: Vec<Span>,
    hints: &[Intent],
    area: Rect,
    buf: &mut Buffer,
) {
    let n = lines.len() as u16;
    let [top, l2] = Layout::vertical([Constraint::Length(n), Constraint::Length(1)]).areas(area);
    Paragraph::new(lines.into_iter().map(Line::from).collect::<Vec<_>>())
        .style(t.status)
        .render(top, buf);
    let mut spans = notices;
    if !spans.is_empty() {
        spans.push(Span::styled("│", t.dim));
    }
    for &intent in hints {
        let b = keys::binding(intent);
        spans.push(Span::styled(format!(" {}", keys::short_key(b)), t.key));
        spans.push(Span::styled(format!(" {}", b.hint), t.dim));
    }
    Paragraph::new(Line::from(spans)).render(l2, buf);
}

/// The help overlay: every binding of `console`, from the key table itself.
pub(crate) fn help_overlay(
    t: &Theme,
    console: Console,
    title: &str,
    footnote: &str,
    area: Rect,
    buf: &mut Buffer,
) {
    let rows: Vec<_> = KEYS.iter().filter(|b| console.has(b.scope)).collect();
    let label_w = rows
        .iter()
        .map(|b| b.label.chars().count())
        .max()
        .unwrap_or(4)
        + 2;
    let mut lines: Vec<Line> = rows
        .iter()
        .map(|b| {
            Line::from(vec![
                Span::styled(format!(" {:<label_w$}", b.label), t.key),
                Span::styled(b.help, t.text),
            ])
        })
        .collect();
    lines.push(Line::raw(""));
    lines.push(Line::styled(footnote, t.dim));
    let w = (lines.iter().map(Line::width).max().unwrap_or(40) as u16 + 4).min(area.width);
    let h = (lines.len() as u16 + 2).min(area.height);
    let popup = Rect::new(
        area.x + (area.width - w) / 2,
        area.y + (area.height - h) / 2,
        w,
        h,
    );
    Clear.render(popup, buf);
    Paragraph::new(lines)
        .style(t.text)
        .block(panel(t, title).style(t.text))
        .render(popup, buf);
}
