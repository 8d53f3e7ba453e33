//! The forest plot: one row per variant, its difference against a reference (AMPS, say) as a
//! point with its confidence interval, a line at no difference, and the numbers printed in a
//! column beside the plot so a reader need not read them off the axis. Optionally a panel of
//! the absolute scores the differences are taken between, row beside row, so that a reader
//! sees whether +0.2 is on a score of 2 or of 24. Where a linear axis would hide a small
//! difference beside large ones the axis is symmetric-log, and its title says so.

use super::curves::t_half_width;
use super::interaction::Cell;
use super::style::{
    Axis, FigureError, INK, MARKERS, Marker, Plot, Scale, Scaling, draw_err, draw_marker, finite,
    house_style, nice_ticks, number, series_colour, text_width,
};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A forest plot's data, rows drawn top to bottom in this order.
#[derive(Debug, Clone, PartialEq)]
pub struct ForestPlot {
    /// The x-axis title, e.g. "Difference in mean score per run against AMPS (95% CI)".
    pub x_label: String,
    pub rows: Vec<Difference>,
    /// The two scores of each row, drawn in a panel left of the differences; `None` draws the
    /// differences alone (when the absolute scores are another figure).
    pub scores: Option<Scores>,
}

/// Per row of a forest plot, the means its difference is taken between.
#[derive(Debug, Clone, PartialEq)]
pub struct Scores {
    /// The panel's x-axis title, e.g. "Mean score per run (95% t CI)".
    pub x_label: String,
    /// The reference's name, for the panel's key: it is drawn as a ring, the row's own
    /// algorithm with the row's marker.
    pub reference: String,
    /// One per row, in the rows' order: `[the row's algorithm, the reference]`.
    pub rows: Vec<[Cell; 2]>,
}

/// One row: `diff` with its interval `lower..upper`.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    pub name: String,
    pub diff: f64,
    pub lower: f64,
    pub upper: f64,
    /// The series the row belongs to (the compared algorithm, say): rows of one series share
    /// a colour and a marker, rows of different series differ in both.
    pub series: usize,
}

impl Difference {
    /// The mean of `variant[i] − reference[i]` over paired runs (run `i` of both has the same
    /// seed), with its Student's t 95% interval. `None` if the lengths differ or are below two.
    pub fn paired(name: impl Into<String>, reference: &[f64], variant: &[f64]) -> Option<Self> {
        if reference.len() != variant.len() || reference.len() < 2 {
            return None;
        }
        let d: Vec<f64> = variant.iter().zip(reference).map(|(v, r)| v - r).collect();
        let (mean, sd) = crate::experiment::mean_sd(&d);
        let hw = t_half_width(sd, d.len());
        Some(Difference {
            name: name.into(),
            diff: mean,
            lower: mean - hw,
            upper: mean + hw,
            series: 0,
        })
    }
}

/// Height of one row, and the space above and below the rows, in SVG units.
const ROW: u32 = 40;
const FRAME: u32 = 100;
/// The least widths of the printed-numbers column and of the plot between names and numbers,
/// and the width of the scores' panel.
const NUMBERS_WIDTH: u32 = 190;
const PLOT_WIDTH: u32 = 420;
const SCORES_WIDTH: u32 = 320;
const NUMBERS_TITLE: &str = "Difference [95% CI]";
/// Space above the rows (for the columns' titles and the key) and below them (for the axis).
const TOP: u32 = 36;
const BOTTOM: u32 = 8;
const X_LABELS: u32 = 52;

type RowChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;

impl ForestPlot {
    /// The differences' axis, its scaling chosen by [`Scaling::for_intervals`].
    fn x_axis(&self) -> Axis {
        let scaling = Scaling::for_intervals(self.rows.iter().map(|r| (r.lower, r.upper)));
        let (lo, hi) = self.rows.iter().fold((0.0f64, 0.0f64), |(lo, hi), r| {
            (lo.min(r.lower), hi.max(r.upper))
        });
        let range = scaling.padded(lo, hi);
        Axis {
            ticks: scaling.ticks(&range, 8),
            range,
            scaling,
        }
    }

    /// The scores' axis: linear, from 0 unless a bound is below it, with headroom on top.
    fn scores_axis(scores: &Scores) -> Axis {
        let cells = scores.rows.iter().flatten();
        let (lo, hi) = cells.fold((0.0f64, 0.0f64), |(lo, hi), c| {
            (lo.min(c.lower), hi.max(c.upper))
        });
        let pad = 0.06 * (hi - lo).max(1e-9);
        let lo = if lo < 0.0 { lo - pad } else { 0.0 };
        Axis::linear(lo..hi + pad, nice_ticks(lo, hi + pad, 6))
    }

    /// Width of the row names' column: the longest name at 14 units, plus a gap; the canvas
    /// widens with it, so that no name is cut and the plot keeps its width.
    fn names_width(&self) -> u32 {
        let longest = self.rows.iter().map(|r| text_width(&r.name, 14)).max();
        (longest.unwrap_or(0) + 24).max(80)
    }

    /// Each row's printed numbers, one decimal finer than a linear axis's tick step, at least
    /// two, and as fine as a symmetric-log axis's linear width, so that small differences are
    /// not printed as `0.03 [−0.00, 0.07]`.
    fn numbers(&self) -> Vec<String> {
        let axis = self.x_axis();
        let ticks = nice_ticks(axis.range.start, axis.range.end, 8);
        let step = ticks
            .get(1)
            .zip(ticks.first())
            .map_or(axis.range.end - axis.range.start, |(b, a)| b - a);
        let finest = match axis.scaling {
            Scaling::SymLog { linear } => linear.min(step),
            Scaling::Linear => step,
        };
        let decimals = (1.0 - finest.log10().floor()).max(2.0) as usize;
        let n = |v: f64| number(v, decimals);
        self.rows
            .iter()
            .map(|r| format!("{} [{}, {}]", n(r.diff), n(r.lower), n(r.upper)))
            .collect()
    }

    /// The differences' axis title, with what its scale is.
    fn x_desc(&self) -> String {
        match self.x_axis().scaling.note() {
            Some([a, b]) => format!("{}; {a} {b}", self.x_label),
            None => self.x_label.clone(),
        }
    }

    /// Width of the differences' plot: [`PLOT_WIDTH`], or its axis title's width if wider.
    fn plot_width(&self) -> u32 {
        PLOT_WIDTH.max(text_width(&self.x_desc(), 15) + 40)
    }

    /// Width of the numbers' column: its widest line, plus a gap.
    fn numbers_width(&self) -> u32 {
        let widest = self.numbers().iter().map(|t| text_width(t, 14)).max();
        (widest.unwrap_or(0).max(text_width(NUMBERS_TITLE, 14)) + 16).max(NUMBERS_WIDTH)
    }

    /// A chart of the rows along `x` in `area`: the row names on its left if `names`, else a
    /// bare axis line; every chart of the figure has the same margins, so rows line up.
    fn row_chart<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        s: Scale,
        x: Axis,
        x_desc: &str,
        names: bool,
    ) -> Result<RowChart<'a, DB>, FigureError> {
        let n = self.rows.len();
        let scaling = x.scaling;
        let mut chart = ChartBuilder::on(area)
            .margin_top(s.px(TOP))
            .margin_left(s.px(8))
            .margin_right(s.px(16))
            .margin_bottom(s.px(BOTTOM))
            .x_label_area_size(s.px(X_LABELS))
            .y_label_area_size(s.px(if names { self.names_width() } else { 8 }))
            .build_cartesian_2d(
                x,
                // Row i at height n − 1 − i: the first row on top.
                Axis::linear(-0.5..n as f64 - 0.5, (0..n).map(|i| i as f64).collect()),
            )
            .map_err(draw_err)?;
        let name_of = |y: &f64| {
            let i = n - 1 - y.round() as usize;
            match self.rows.get(i) {
                Some(r) if names => r.name.clone(),
                _ => String::new(),
            }
        };
        house_style(&mut chart.configure_mesh(), s)
            .x_desc(x_desc)
            .x_label_formatter(&|v| scaling.label(*v))
            .y_label_formatter(&name_of)
            .disable_y_mesh()
            .draw()
            .map_err(draw_err)?;
        Ok(chart)
    }
}

/// An interval `lower..upper` at height `y` with end caps `cap` rows high, and its point.
#[allow(clippy::too_many_arguments)]
fn draw_interval<DB: DrawingBackend>(
    chart: &mut RowChart<'_, DB>,
    s: Scale,
    (point, lower, upper): (f64, f64, f64),
    y: f64,
    cap: f64,
    colour: RGBColor,
    marker: Marker,
    r: i32,
) -> Result<(), FigureError> {
    let stroke = colour.stroke_width(s.px(2));
    for segment in [
        [(lower, y), (upper, y)],
        [(lower, y - cap), (lower, y + cap)],
        [(upper, y - cap), (upper, y + cap)],
    ] {
        chart
            .draw_series(std::iter::once(PathElement::new(segment, stroke)))
            .map_err(draw_err)?;
    }
    draw_marker(chart.plotting_area(), marker, (point, y), r, colour)
}

impl Plot for ForestPlot {
    fn size(&self) -> (u32, u32) {
        let scores = if self.scores.is_some() {
            SCORES_WIDTH
        } else {
            0
        };
        (
            (self.names_width() + scores + self.plot_width() + self.numbers_width()).max(860),
            FRAME + ROW * self.rows.len().max(1) as u32,
        )
    }

    fn check(&self) -> Result<(), FigureError> {
        if self.rows.is_empty() {
            return Err(FigureError::Invalid("a forest plot needs at least one row"));
        }
        for r in &self.rows {
            for v in [r.diff, r.lower, r.upper] {
                finite(format!("the difference of {}", r.name), v)?;
            }
        }
        if let Some(scores) = &self.scores {
            if scores.rows.len() != self.rows.len() {
                return Err(FigureError::Invalid(
                    "a forest plot's scores need one pair per row",
                ));
            }
            for (r, pair) in self.rows.iter().zip(&scores.rows) {
                for v in pair.iter().flat_map(|c| [c.mean, c.lower, c.upper]) {
                    finite(format!("a score of {}", r.name), v)?;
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
        let (plots, numbers) = root.split_horizontally(w - s.px(self.numbers_width()));
        let n = self.rows.len();
        let row_y = |i: usize| (n - 1 - i) as f64;
        let rows_top = s.i(TOP as i32);

        let differences_area = match &self.scores {
            None => plots,
            Some(scores) => {
                let (left, right) =
                    plots.split_horizontally(s.px(self.names_width() + SCORES_WIDTH));
                let axis = Self::scores_axis(scores);
                let mut chart = self.row_chart(&left, s, axis, &scores.x_label, true)?;
                for (i, (r, [own, reference])) in self.rows.iter().zip(&scores.rows).enumerate() {
                    // The row's algorithm above the reference, a sixth of a row apart.
                    let colour = series_colour(r.series);
                    let marker = MARKERS[r.series % MARKERS.len()];
                    for (c, dy, colour, marker) in [
                        (own, 0.16, colour, marker),
                        (reference, -0.16, INK, Marker::Ring),
                    ] {
                        let at = (c.mean, c.lower, c.upper);
                        draw_interval(
                            &mut chart,
                            s,
                            at,
                            row_y(i) + dy,
                            0.07,
                            colour,
                            marker,
                            s.i(5),
                        )?;
                    }
                }
                // The key, above the panel: what the ring is; the filled marker is the row's.
                let x = s.i(self.names_width() as i32 + 16);
                draw_marker(&left, Marker::Ring, (x, rows_top - s.i(16)), s.i(5), INK)?;
                left.draw(&Text::new(
                    format!("{}; filled: the compared algorithm", scores.reference),
                    (x + s.i(12), rows_top - s.i(16)),
                    s.text(14).pos(Pos::new(HPos::Left, VPos::Center)),
                ))
                .map_err(draw_err)?;
                right
            }
        };

        let names = self.scores.is_none();
        let mut chart =
            self.row_chart(&differences_area, s, self.x_axis(), &self.x_desc(), names)?;
        // No difference.
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, -0.5), (0.0, n as f64 - 0.5)],
                s.px(6),
                s.px(4),
                INK.stroke_width(s.px(1)),
            ))
            .map_err(draw_err)?;
        for (i, r) in self.rows.iter().enumerate() {
            let colour = series_colour(r.series);
            let marker = MARKERS[r.series % MARKERS.len()];
            let at = (r.diff, r.lower, r.upper);
            draw_interval(&mut chart, s, at, row_y(i), 0.12, colour, marker, s.i(6))?;
        }

        // The numbers column, each line level with its row.
        let (_, plot_h) = differences_area.dim_in_pixel();
        let rows_h = plot_h as i32 - rows_top - s.i((BOTTOM + X_LABELS) as i32);
        let row_h = rows_h as f64 / n as f64;
        let left = s.i(8);
        let style = s.text(14).pos(Pos::new(HPos::Left, VPos::Center));
        numbers
            .draw(&Text::new(
                NUMBERS_TITLE,
                (left, rows_top - s.i(16)),
                style.clone(),
            ))
            .map_err(draw_err)?;
        for (i, text) in self.numbers().into_iter().enumerate() {
            let y = rows_top + (row_h * (i as f64 + 0.5)).round() as i32;
            numbers
                .draw(&Text::new(text, (left, y), style.clone()))
                .map_err(draw_err)?;
        }
        Ok(())
    }
}
