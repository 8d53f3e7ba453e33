//! The interaction plot for two factors: the levels of one along the x-axis, one trace per
//! level of the other, each cell's mean with its interval. Traces differ in colour and marker
//! and are set slightly apart so that their intervals do not hide one another.

use super::curves::t_half_width;
use super::style::{
    Axis, FigureError, INK, LegendEntry, MARKERS, Plot, Scale, Scaling, Swatch, draw_err,
    draw_legend, draw_marker, finite, house_style, nice_ticks, series_colour,
};
use plotters::coord::Shift;
use plotters::prelude::*;

/// An interaction plot's data.
#[derive(Debug, Clone, PartialEq)]
pub struct Interaction {
    /// The x-axis factor's name and its levels, left to right.
    pub x_factor: String,
    pub x_levels: Vec<String>,
    /// The traced factor's name (the legend's title).
    pub trace_factor: String,
    pub y_label: String,
    /// What the error bars are, e.g. "95% CI of the mean".
    pub interval_label: String,
    /// One per level of the traced factor, each with one cell per x level.
    pub traces: Vec<Trace>,
    /// A dashed line at 0, in range: where a plot of differences shows none.
    pub zero_line: bool,
    /// Whether each trace's points are joined by a line: for levels read as a trend (a
    /// factorial's levels), not for unordered categories such as algorithms, where a line
    /// would suggest a path between them.
    pub joined: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    pub level: String,
    pub cells: Vec<Cell>,
}

/// One cell's mean and interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    pub mean: f64,
    pub lower: f64,
    pub upper: f64,
}

impl Cell {
    /// The mean of `values` with its Student's t 95% interval (none for a single value).
    pub fn from_values(values: &[f64]) -> Self {
        let (mean, sd) = crate::experiment::mean_sd(values);
        let hw = t_half_width(sd, values.len());
        Cell {
            mean,
            lower: mean - hw,
            upper: mean + hw,
        }
    }
}

const LEGEND_WIDTH: u32 = 230;

impl Interaction {
    /// The y-axis: for a plot of differences symmetric-log where a linear axis would hide a
    /// small difference's interval beside large ones ([`Scaling::for_intervals`]), 0 always in
    /// range; for scores linear, from 0 unless the data are far from it, with headroom on top.
    fn y_axis(&self) -> Axis {
        if self.zero_line {
            let cells = self.traces.iter().flat_map(|t| &t.cells);
            let scaling = Scaling::for_intervals(cells.map(|c| (c.lower, c.upper)));
            let (lo, hi) = self.bounds();
            let range = scaling.padded(lo, hi);
            return Axis {
                ticks: scaling.ticks(&range, 8),
                range,
                scaling,
            };
        }
        let (lo, hi) = self.bounds();
        let lo = if lo >= 0.0 && lo < 0.5 * hi { 0.0 } else { lo };
        let pad = 0.06 * (hi - lo).max(1e-9);
        let (lo, hi) = (if lo == 0.0 { 0.0 } else { lo - pad }, hi + pad);
        Axis::linear(lo..hi, nice_ticks(lo, hi, 8))
    }

    /// The lowest lower and highest upper bound of the cells.
    fn bounds(&self) -> (f64, f64) {
        let cells = self.traces.iter().flat_map(|t| &t.cells);
        cells.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
            (lo.min(c.lower), hi.max(c.upper))
        })
    }

    /// Horizontal offset of trace `t`, so that traces' intervals stand apart.
    fn dodge(&self, t: usize) -> f64 {
        let k = self.traces.len() as f64;
        let width = 0.18f64.min(0.06 * k);
        if k < 2.0 {
            0.0
        } else {
            -width / 2.0 + width * t as f64 / (k - 1.0)
        }
    }
}

impl Plot for Interaction {
    fn size(&self) -> (u32, u32) {
        (860, 500)
    }

    fn check(&self) -> Result<(), FigureError> {
        if self.traces.is_empty() || self.x_levels.is_empty() {
            return Err(FigureError::Invalid(
                "an interaction plot needs levels and traces",
            ));
        }
        for t in &self.traces {
            if t.cells.len() != self.x_levels.len() {
                return Err(FigureError::Invalid(
                    "every trace needs one cell per x level",
                ));
            }
            for c in &t.cells {
                for v in [c.mean, c.lower, c.upper] {
                    finite(format!("a cell of {}", t.level), v)?;
                }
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
        let k = self.x_levels.len();
        let y_axis = self.y_axis();
        let scaling = y_axis.scaling;
        let mut chart = ChartBuilder::on(&plot_area)
            .margin_top(s.px(16))
            .margin_left(s.px(8))
            .margin_right(s.px(16))
            .margin_bottom(s.px(8))
            .x_label_area_size(s.px(52))
            .y_label_area_size(s.px(64))
            .build_cartesian_2d(
                Axis::linear(-0.5..k as f64 - 0.5, (0..k).map(|i| i as f64).collect()),
                y_axis,
            )
            .map_err(draw_err)?;
        let level = |x: &f64| {
            self.x_levels
                .get(x.round() as usize)
                .cloned()
                .unwrap_or_default()
        };
        house_style(&mut chart.configure_mesh(), s)
            .x_desc(self.x_factor.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&level)
            .y_label_formatter(&|v| scaling.label(*v))
            .disable_x_mesh()
            .draw()
            .map_err(draw_err)?;

        if self.zero_line {
            chart
                .draw_series(DashedLineSeries::new(
                    [(-0.5, 0.0), (k as f64 - 0.5, 0.0)],
                    s.px(6),
                    s.px(4),
                    INK.stroke_width(s.px(1)),
                ))
                .map_err(draw_err)?;
        }
        let cap = 0.04;
        for (t, trace) in self.traces.iter().enumerate() {
            let colour = series_colour(t);
            let dx = self.dodge(t);
            let points: Vec<(f64, f64)> = (0..k)
                .map(|i| (i as f64 + dx, trace.cells[i].mean))
                .collect();
            if self.joined {
                chart
                    .draw_series(LineSeries::new(
                        points.clone(),
                        colour.stroke_width(s.px(2)),
                    ))
                    .map_err(draw_err)?;
            }
            for (i, c) in trace.cells.iter().enumerate() {
                let x = i as f64 + dx;
                for segment in [
                    [(x, c.lower), (x, c.upper)],
                    [(x - cap, c.lower), (x + cap, c.lower)],
                    [(x - cap, c.upper), (x + cap, c.upper)],
                ] {
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            segment,
                            colour.stroke_width(s.px(1)),
                        )))
                        .map_err(draw_err)?;
                }
            }
            let marker = MARKERS[t % MARKERS.len()];
            for &p in &points {
                draw_marker(chart.plotting_area(), marker, p, s.i(5), colour)?;
            }
        }

        let mut entries: Vec<LegendEntry> = self
            .traces
            .iter()
            .enumerate()
            .map(|(t, trace)| LegendEntry {
                label: trace.level.clone(),
                swatch: Swatch::Marked {
                    colour: series_colour(t),
                    marker: MARKERS[t % MARKERS.len()],
                    line: self.joined,
                },
            })
            .collect();
        entries.push(LegendEntry {
            label: self.interval_label.clone(),
            swatch: Swatch::Line {
                colour: INK,
                width: 1,
            },
        });
        // The scale, below the key, as the y-axis title has no room for it.
        if let Some([scale, linear]) = scaling.note() {
            for label in [format!("y: {scale}"), linear] {
                entries.push(LegendEntry {
                    label,
                    swatch: Swatch::Text,
                });
            }
        }
        draw_legend(&legend_area, s, Some(&self.trace_factor), &entries, s.i(24))
    }
}
