//! Figures a paper can use, each from plain data and each as SVG and PNG: learning curves
//! ([`LearningCurves`], the paper's Figure 1 with its uncertainty), a forest plot of each
//! variant's difference against a reference ([`ForestPlot`]), and an interaction plot for two
//! factors ([`Interaction`]). No figure has a title: that belongs in the paper's caption.
//!
//! The PNG is drawn with the DejaVu Sans font compiled into the program, so it has text on a
//! machine with no fonts installed.

mod curves;
mod forest;
mod interaction;
mod style;

pub use curves::{CurveSeries, LearningCurves, t_half_width};
pub use forest::{Difference, ForestPlot, Scores};
pub use interaction::{Cell, Interaction, Trace};
pub use style::{Figure, FigureError, PNG_SCALE};

use super::{AlgorithmSummary, ExperimentSpec};

impl LearningCurves {
    /// Draw the figure as SVG and PNG.
    pub fn render(&self) -> Result<Figure, FigureError> {
        style::render(self)
    }
}

impl ForestPlot {
    /// Draw the figure as SVG and PNG.
    pub fn render(&self) -> Result<Figure, FigureError> {
        style::render(self)
    }
}

impl Interaction {
    /// Draw the figure as SVG and PNG.
    pub fn render(&self) -> Result<Figure, FigureError> {
        style::render(self)
    }
}

/// The highest score an episode can have: `max_steps` less the fewest steps to the goal
/// (`2 (grid − 1)` from the far corner).
pub fn best_score(max_steps: u32, grid: u16) -> f64 {
    f64::from(max_steps.saturating_sub(u32::from(grid.saturating_sub(1)) * 2)).max(1.0)
}

/// The learning-curve data of an experiment's summaries.
pub fn learning_curves(spec: &ExperimentSpec, summaries: &[AlgorithmSummary]) -> LearningCurves {
    LearningCurves {
        episodes: spec.base.episodes,
        y_min: 0.0,
        y_max: best_score(spec.base.max_steps, spec.base.grid),
        y_label: format!(
            "Score ({} − steps if the goal was reached, else 0)",
            spec.base.max_steps
        ),
        band_label: format!("95% CI of the mean ({} runs)", spec.runs),
        attended: (0..spec.base.episodes)
            .map(|e| spec.base.profile.attention.attends_episode(e))
            .collect(),
        series: summaries
            .iter()
            .map(|s| {
                CurveSeries::from_mean_sd(
                    format!("{} (M = {:.2})", s.algorithm.title(), s.score_mean),
                    &s.curve,
                    &s.curve_sd,
                    s.runs,
                )
            })
            .collect(),
    }
}
