//! The replay screen, drawn from [`Replay`] alone with the live console's panels: the grid,
//! the decision breakdown, the arm and the learning curve as they were at the step shown, and
//! a status bar that names the file and where in it the replay is.

use super::app::speed_label;
use super::keys::{Console, Intent};
use super::replay::Replay;
use super::theme::Theme;
use super::view::{
    ArmView, CurveView, DecisionView, GridView, arm_panel, attention_badge, curve_panel,
    decision_panel, grid_panel, help_overlay, layout, status_bar,
};
use crate::driver::Phase;
use crate::feedback::LabelValue;
use crate::record::index::ReplayFrame;
use crate::session::{Applied, Input};
use crate::teacher::LabelSource;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::Widget;

impl Widget for &Replay {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let t = &self.theme;
        let g = self.grid();
        let Some(a) = layout(t, g.size, 3, area, buf) else {
            return;
        };
        let header = &self.index().header;
        let frame = self.frame();
        let start = [g.start()];
        grid_panel(
            t,
            &GridView {
                grid: g,
                cup: frame.map_or(g.start(), |f| f.outcome.next),
                trail: frame.map_or(&start[..], |f| &f.trail[..]),
                overlay: None,
            },
            a.grid,
            buf,
        );
        decision_panel(
            t,
            frame.map(|f| DecisionView {
                decision: &f.outcome.decision,
                when: "taken",
                details: outcome_lines(t, f),
            }),
            &["The file has no steps."],
            a.decision,
            buf,
        );
        arm_panel(
            t,
            &ArmView {
                kind: header.arm.kind.as_str(),
                state: frame.and_then(|f| f.arm.as_ref()),
                phase: &Phase::Ready,
            },
            a.arm,
            buf,
        );
        let finished = self.finished_so_far();
        let running = frame
            .filter(|_| finished.len() < self.episodes())
            .map(|f| f.outcome.decision.attending);
        curve_panel(
            t,
            &CurveView {
                config: &header.config,
                grid: g,
                summaries: finished,
                running,
            },
            a.curve,
            buf,
        );
        status_bar(
            t,
            vec![file_line(self), position_line(self)],
            notices(self),
            &HINTS,
            a.status,
            buf,
        );
        if self.help {
            help_overlay(
                t,
                Console::Replay,
                " Keys · replay · ? closes ",
                " Replay only reads the file; g 12 Enter shows episode 12.",
                area,
                buf,
            );
        }
    }
}

/// The hints the replay's status bar always shows.
const HINTS: [Intent; 12] = [
    Intent::TogglePause,
    Intent::StepOnce,
    Intent::StepBack,
    Intent::PreviousEpisode,
    Intent::NextEpisode,
    Intent::GoToEpisode,
    Intent::FirstStep,
    Intent::LastStep,
    Intent::Slower,
    Intent::Faster,
    Intent::ToggleHelp,
    Intent::Quit,
];

fn sep(t: &Theme) -> Span<'static> {
    Span::styled(" │ ", t.status)
}

/// File names longer than this are cut (recordings are named by their timestamp first, and
/// the header's fields follow on the same line).
const NAME_CHARS: usize = 28;

/// What the file is: its name, the header's mode, profile, algorithm and seed, and how the
/// recording ended (or that it did not).
fn file_line(r: &Replay) -> Vec<Span<'static>> {
    let t = &r.theme;
    let idx = r.index();
    let h = &idx.header;
    let full = idx.path.file_name().map_or_else(
        || idx.path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let mut name: String = full.chars().take(NAME_CHARS).collect();
    if name.len() < full.len() {
        name.push('…');
    }
    let mut spans = vec![
        Span::styled(" REPLAY ", t.accent.patch(t.status)),
        sep(t),
        Span::styled(name, t.status),
        sep(t),
        Span::styled(
            format!(
                "{} · {} · {} · seed {}",
                h.mode,
                h.config.profile.name,
                h.config.algorithm.title(),
                h.config.seed,
            ),
            t.status,
        ),
        sep(t),
    ];
    spans.push(match (idx.truncated, idx.end) {
        (Some(line), end) => Span::styled(
            format!(
                " TRUNCATED at line {line}{} ",
                if end.is_none() { ", no end line" } else { "" }
            ),
            t.fault,
        ),
        (None, None) => Span::styled(" INCOMPLETE: no end line ", t.fault),
        (None, Some(end)) => {
            Span::styled(format!("ended: {:?}", end.reason).to_lowercase(), t.status)
        }
    });
    spans
}

/// Where the replay is: step k of N, the episode, τ, attention, labels, speed, play state.
fn position_line(r: &Replay) -> Vec<Span<'static>> {
    let t = &r.theme;
    let cfg = &r.index().header.config;
    let Some(f) = r.frame() else {
        return vec![Span::styled(" no steps recorded", t.status)];
    };
    let d = &f.outcome.decision;
    let play = if r.playing {
        "▶ playing"
    } else if r.step + 1 == r.steps() {
        "■ at the end"
    } else {
        "❚❚ paused"
    };
    vec![
        Span::styled(format!(" step {}/{}", r.step + 1, r.steps()), t.status),
        sep(t),
        Span::styled(
            format!(
                "ep {}/{} step {}/{}",
                r.episode() + 1,
                r.episodes(),
                d.step + 1,
                cfg.max_steps
            ),
            t.status,
        ),
        sep(t),
        Span::styled(format!("τ {:.3}", d.tau), t.status),
        Span::styled(" ", t.status),
        attention_badge(t, d.attending),
        Span::styled(" ", t.status),
        Span::styled(format!("labels {}", f.labels_given), t.status),
        sep(t),
        Span::styled(format!("speed {}", speed_label(r.speed())), t.status),
        sep(t),
        Span::styled(play, t.status),
    ]
}

/// The "go to" prompt while it is open, else the latest notice.
fn notices(r: &Replay) -> Vec<Span<'static>> {
    let t = &r.theme;
    if let Some(digits) = &r.goto {
        return vec![Span::styled(
            format!(
                " go to episode (1-{}): {digits}▏ Enter jumps, Esc cancels ",
                r.episodes()
            ),
            t.notice,
        )];
    }
    r.notice()
        .map(|n| Span::styled(format!(" {n} "), t.notice))
        .into_iter()
        .collect()
}

/// What the recorded step did, below its probability breakdown.
fn outcome_lines<'a>(t: &Theme, f: &ReplayFrame) -> Vec<Line<'a>> {
    let o = &f.outcome;
    let mut lines = vec![Line::from(vec![
        Span::styled("moved ", t.dim),
        Span::styled(
            format!(
                "{} to {}  reward {:+.2}  Q {:.3} → {:.3}",
                o.decision.chosen.arrow(),
                o.next,
                o.reward,
                o.q_before,
                o.q_after
            ),
            t.text,
        ),
    ])];
    let mut labels = vec![Span::styled("label ", t.dim)];
    if o.labels.is_empty() {
        labels.push(Span::styled("none from the teacher", t.dim));
    }
    for v in o.labels.iter() {
        labels.push(label_span(t, v));
    }
    if let Some(src) = o.label_source {
        labels.push(Span::styled(format!(" ({})", source_name(src)), t.dim));
    }
    if let Some(e) = &o.episode_end {
        labels.push(Span::styled(
            if e.reached {
                format!("   episode over: goal reached, score {}", e.score)
            } else {
                format!("   episode over: timed out after {} steps", e.steps)
            },
            if e.reached { t.good } else { t.bad },
        ));
    }
    lines.push(Line::from(labels));
    if !f.inputs_before.is_empty() {
        let mut spans = vec![Span::styled("input ", t.dim)];
        for (i, a) in f.inputs_before.iter().enumerate() {
            if i > 0 {
                spans.push(Span::styled(" · ", t.dim));
            }
            spans.extend(input_spans(t, a));
        }
        lines.push(Line::from(spans));
    }
    lines
}

fn label_span(t: &Theme, v: LabelValue) -> Span<'static> {
    match v {
        LabelValue::Good => Span::styled("good ", t.good),
        LabelValue::Bad => Span::styled("bad ", t.bad),
        LabelValue::Seen => Span::styled("seen ", t.dim),
    }
}

fn source_name(s: LabelSource) -> &'static str {
    match s {
        LabelSource::Oracle => "oracle",
        LabelSource::NoisyOracle => "noisy oracle",
        LabelSource::SeedRule => "seed rule",
        LabelSource::Key => "key",
    }
}

/// An operator input applied before the step.
fn input_spans(t: &Theme, a: &Applied) -> Vec<Span<'static>> {
    match a.input {
        Input::Label { value, source } => {
            let mut v = vec![label_span(t, value)];
            let target = a
                .target
                .map(|s| format!("on step {} ", s.index + 1))
                .unwrap_or_default();
            v.push(Span::styled(
                format!("{target}({})", source_name(source)),
                t.text,
            ));
            v
        }
        Input::Attention { on } => vec![Span::styled(
            format!("attention {}", if on { "on" } else { "off" }),
            t.text,
        )],
        Input::RestartEpisode => vec![Span::styled("episode restarted", t.text)],
        Input::Teacher { teacher } => {
            vec![Span::styled(format!("teacher: {teacher}"), t.text)]
        }
    }
}
