//! The learning-curve figure: mean score per episode per series, each with its interval drawn
//! as two thin lines of its colour (overlapping translucent bands mix into one colour), the
//! attention episodes shaded, the legend beside the plot, episodes numbered from 1.

use super::style::{
    ATTENTION, Axis, FigureError, INK, LegendEntry, Plot, Scale, Swatch, draw_err, draw_legend,
    finite, house_style, nice_ticks, series_colour, tick,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A learning-curve figure's data. Index `e` of every vector is episode `e + 1` as people
/// count (docs/conventions.md), which is what the x-axis shows.
#[derive(Debug, Clone, PartialEq)]
pub struct LearningCurves {
    pub episodes: u32,
    /// The range the measure can take: intervals are drawn clipped to it (a t interval of
    /// few runs can reach below a score of 0), and the axis leaves room above `y_max`.
    pub y_min: f64,
    pub y_max: f64,
    /// The y-axis title, e.g. "Score (40 − steps if the goal was reached, else 0)".
    pub y_label: String,
    /// What the thin lines around each mean are, e.g. "95% CI of the mean (1000 runs)".
    pub band_label: String,
    /// Whether the teacher attends in each episode; empty when the schedule is per step.
    pub attended: Vec<bool>,
    pub series: Vec<CurveSeries>,
}

/// One series: its legend text and, per episode, the mean and its interval.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveSeries {
    pub name: String,
    pub mean: Vec<f64>,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
}

/// Student's t 95% half-width of a mean of `n` values with standard deviation `sd`.
pub fn t_half_width(sd: f64, n: usize) -> f64 {
    if n < 2 {
        return 0.0;
    }
    let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).map_or(1.96, |d| d.inverse_cdf(0.975));
    t * sd / (n as f64).sqrt()
}

impl CurveSeries {
    /// A series from per-episode means and SDs over `runs` runs, with t 95% intervals.
    pub fn from_mean_sd(name: impl Into<String>, mean: &[f64], sd: &[f64], runs: usize) -> Self {
        let hw: Vec<f64> = sd.iter().map(|&s| t_half_width(s, runs)).collect();
        CurveSeries {
            name: name.into(),
            mean: mean.to_vec(),
            lower: mean.iter().zip(&hw).map(|(m, h)| m - h).collect(),
            upper: mean.iter().zip(&hw).map(|(m, h)| m + h).collect(),
        }
    }
}

/// Episode ticks: 1, then round multiples (1, 2, 5, 10, 20, 25, 50, … apart), about `max` of
/// them, up to `last`.
pub(crate) fn episode_ticks(last: u32, max: u32) -> Vec<f64> {
    let step = [1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000]
        .into_iter()
        .find(|s| last / s <= max)
        .unwrap_or_else(|| last.div_ceil(max));
    std::iter::once(1)
        .chain((step.max(2)..=last).step_by(step as usize))
        .map(f64::from)
        .collect()
}

impl LearningCurves {
    fn y_top(&self) -> f64 {
        let highest = self
            .series
            .iter()
            .flat_map(|s| &s.mean)
            .fold(self.y_max, |a, &b| a.max(b));
        // Headroom, so that no curve touches the frame.
        highest * 1.06
    }

    fn y_bottom(&self) -> f64 {
        let lowest = self
            .series
            .iter()
            .flat_map(|s| &s.mean)
            .fold(self.y_min, |a, &b| a.min(b));
        if lowest < self.y_min {
            lowest - 0.06 * (self.y_top() - lowest)
        } else {
            self.y_min
        }
    }

    /// The contiguous blocks of attended episodes, as 0-based `start..end`.
    fn attention_blocks(&self) -> Vec<(u32, u32)> {
        let mut blocks: Vec<(u32, u32)> = Vec::new();
        for (e, _) in (0u32..).zip(&self.attended).filter(|(_, a)| **a) {
            match blocks.last_mut() {
                Some((_, end)) if *end == e => *end = e + 1,
                _ => blocks.push((e, e + 1)),
            }
        }
        blocks
    }

    fn legend(&self) -> Vec<LegendEntry> {
        let mut entries: Vec<LegendEntry> = self
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| LegendEntry {
                label: s.name.clone(),
                swatch: Swatch::Line {
                    colour: series_colour(i),
                    width: 3,
                },
            })
            .collect();
        entries.push(LegendEntry {
            label: self.band_label.clone(),
            swatch: Swatch::Line {
                colour: INK,
                width: 1,
            },
        });
        if self.attended.iter().any(|&a| a) {
            entries.push(LegendEntry {
                label: "Teacher attending".into(),
                swatch: Swatch::Fill(ATTENTION),
            });
        }
        entries
    }
}

/// Width of the legend column beside the plot, in SVG units.
const LEGEND_WIDTH: u32 = 250;

impl Plot for LearningCurves {
    fn size(&self) -> (u32, u32) {
        (960, 540)
    }

    fn check(&self) -> Result<(), FigureError> {
        if self.series.is_empty() || self.episodes == 0 {
            return Err(FigureError::Invalid(
                "a learning curve needs series and episodes",
            ));
        }
        finite("y_min", self.y_min)?;
        finite("y_max", self.y_max)?;
        if self.y_min >= self.y_max {
            return Err(FigureError::Invalid("y_min must be below y_max"));
        }
        for s in &self.series {
            let n = self.episodes as usize;
            if s.mean.len() != n || s.lower.len() != n || s.upper.len() != n {
                return Err(FigureError::Invalid(
                    "every series needs one mean, lower and upper per episode",
                ));
            }
            for v in s.mean.iter().chain(&s.lower).chain(&s.upper) {
                finite(format!("a value of {}", s.name), *v)?;
            }
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: Scale,
    ) -> Result<(), FigureError> {
        let (w, _) = root.dim_in_pixel();
        let (plot_area, legend_area) = root.split_horizontally(w - s.px(LEGEND_WIDTH));
        let episodes = f64::from(self.episodes);
        let (bottom, top) = (self.y_bottom(), self.y_top());
        let x_ticks = episode_ticks(self.episodes, 10);
        let y_ticks = nice_ticks(bottom, top, 8);
        let mut chart = ChartBuilder::on(&plot_area)
            .margin_top(s.px(16))
            .margin_left(s.px(8))
            .margin_right(s.px(16))
            .margin_bottom(s.px(8))
            .x_label_area_size(s.px(52))
            .y_label_area_size(s.px(64))
            .build_cartesian_2d(
                Axis::linear(0.5..episodes + 0.5, x_ticks),
                Axis::linear(bottom..top, y_ticks),
            )
            .map_err(draw_err)?;

        for (start, end) in self.attention_blocks() {
            let (x0, x1) = (f64::from(start) + 0.5, f64::from(end) + 0.5);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, bottom), (x1, top)],
                    ATTENTION.filled(),
                )))
                .map_err(draw_err)?;
        }

        house_style(&mut chart.configure_mesh(), s)
            .x_desc("Episode")
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .disable_x_mesh()
            .draw()
            .map_err(draw_err)?;

        let at = |v: &[f64]| {
            (1u32..)
                .zip(v.iter())
                .map(|(e, y)| (f64::from(e), *y))
                .collect::<Vec<_>>()
        };
        for (i, series) in self.series.iter().enumerate() {
            let edge = series_colour(i).mix(0.7).stroke_width(s.px(1));
            for bound in [&series.lower, &series.upper] {
                let clipped: Vec<f64> = bound
                    .iter()
                    .map(|v| v.clamp(self.y_min, self.y_max))
                    .collect();
                chart
                    .draw_series(LineSeries::new(at(&clipped), edge))
                    .map_err(draw_err)?;
            }
        }
        for (i, series) in self.series.iter().enumerate() {
            chart
                .draw_series(LineSeries::new(
                    at(&series.mean),
                    series_colour(i).stroke_width(s.px(3)),
                ))
                .map_err(draw_err)?;
        }
        draw_legend(&legend_area, s, None, &self.legend(), s.i(24))
    }
}
