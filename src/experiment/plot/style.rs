//! What every figure shares: the bundled font, the colours, the canvas and its scale, integer
//! ticks, a legend drawn beside the data (never on it), and the SVG and PNG outputs.

use plotters::chart::MeshStyle;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::{CoordTranslate, Shift};
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The family every figure asks for. The SVG names it, so a viewer uses its own sans-serif;
/// text is measured and the PNG is drawn with DejaVu Sans, which the `dejavu` crate bundles
/// (Bitstream Vera licence: free to embed and ship), so a machine without fonts draws text.
pub(crate) const FAMILY: &str = "sans-serif";

/// Colour-blind-safe series colours (Okabe–Ito), darkest first so that three series stay
/// apart in greyscale too.
pub(crate) const SERIES: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// The shade behind the episodes in which the teacher attends.
pub(crate) const ATTENTION: RGBColor = RGBColor(255, 236, 179);
/// Grid lines: visible enough to read a value off, faint enough not to compete with data.
pub(crate) const GRID: RGBColor = RGBColor(225, 225, 225);
pub(crate) const INK: RGBColor = RGBColor(40, 40, 40);

/// The colour of series `i`.
pub(crate) fn series_colour(i: usize) -> RGBColor {
    SERIES[i % SERIES.len()]
}

/// How many PNG pixels one SVG unit becomes: the PNG is drawn twice as fine, for print.
pub const PNG_SCALE: u32 = 2;

/// One figure in both formats.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub svg: String,
    /// An 8-bit RGB PNG, [`PNG_SCALE`] times the SVG's size.
    pub png: Vec<u8>,
}

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Data of the wrong shape: nothing to draw, lengths that disagree, an empty range.
    #[error("cannot draw: {0}")]
    Invalid(&'static str),
    #[error("{what} is not a finite number ({value})")]
    NotFinite { what: String, value: f64 },
    #[error("the bundled font could not be loaded")]
    Font,
    #[error("drawing failed: {0}")]
    Draw(String),
    #[error("PNG encoding failed: {0}")]
    Png(#[from] png::EncodingError),
    #[error("cannot write {}: {error}", path.display())]
    Write {
        path: PathBuf,
        error: std::io::Error,
    },
}

/// Turn any plotters error into ours.
pub(crate) fn draw_err(e: impl std::fmt::Display) -> FigureError {
    FigureError::Draw(e.to_string())
}

pub(crate) fn finite(what: impl Into<String>, value: f64) -> Result<f64, FigureError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(FigureError::NotFinite {
            what: what.into(),
            value,
        })
    }
}

fn register_bundled_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular()).is_ok());
    if ok { Ok(()) } else { Err(FigureError::Font) }
}

/// The width of `text` at `size` SVG units in the bundled font, so that room made for it
/// (a label column) fits the text rather than a guess at it. Without the font (which fails
/// the drawing anyway) the guess: 0.6 `size` a character.
pub(crate) fn text_width(text: &str, size: u32) -> u32 {
    let guess = || (0.6 * f64::from(size) * text.chars().count() as f64).ceil() as u32;
    match register_bundled_font() {
        Ok(()) => Scale(1)
            .text(size)
            .font
            .box_size(text)
            .map_or_else(|_| guess(), |(w, _)| w),
        Err(_) => guess(),
    }
}

/// Sizes in SVG units, multiplied by the output's scale.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scale(pub u32);

impl Scale {
    pub(crate) fn px(self, v: u32) -> u32 {
        v * self.0
    }
    pub(crate) fn i(self, v: i32) -> i32 {
        v * self.0 as i32
    }
    /// Text at `size` SVG units.
    pub(crate) fn text(self, size: u32) -> TextStyle<'static> {
        (FAMILY, f64::from(self.px(size))).into_font().color(&INK)
    }
}

/// A figure's drawing, written once for any backend.
pub(crate) trait Plot {
    /// The canvas in SVG units.
    fn size(&self) -> (u32, u32);
    /// Check the data before anything is drawn.
    fn check(&self) -> Result<(), FigureError>;
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        s: Scale,
    ) -> Result<(), FigureError>;
}

/// Draw `plot` as SVG (at its size) and as PNG (at its size × [`PNG_SCALE`]).
pub(crate) fn render(plot: &impl Plot) -> Result<Figure, FigureError> {
    let svg = render_svg(plot)?;
    let (w, h) = (plot.size().0 * PNG_SCALE, plot.size().1 * PNG_SCALE);
    let mut rgb = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        plot.draw(&root, Scale(PNG_SCALE))?;
        root.present().map_err(draw_err)?;
    }
    Ok(Figure {
        svg,
        png: encode_png(&rgb, w, h)?,
    })
}

/// The SVG of `plot`, checked first.
fn render_svg(plot: &impl Plot) -> Result<String, FigureError> {
    plot.check()?;
    register_bundled_font()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, plot.size()).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        plot.draw(&root, Scale(1))?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, FigureError> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    // fdeflate's PNG-tuned mode: a figure's flat colours compress nearly as well as with the
    // default level, in a fraction of the time.
    encoder.set_compression(png::Compression::Fast);
    // 96 SVG units per inch, so the PNG prints at the SVG's size.
    let per_metre = (96.0 * f64::from(PNG_SCALE) / 0.0254).round() as u32;
    encoder.set_pixel_dims(Some(png::PixelDimensions {
        xppu: per_metre,
        yppu: per_metre,
        unit: png::Unit::Meter,
    }));
    let mut writer = encoder.write_header()?;
    writer.write_image_data(rgb)?;
    writer.finish()?;
    Ok(out)
}

impl Figure {
    /// Write `STEM.svg` and `STEM.png` into `dir` (which must exist); returns both paths.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<[PathBuf; 2], FigureError> {
        let write = |ext: &str, bytes: &[u8]| {
            let path = dir.join(format!("{stem}.{ext}"));
            std::fs::write(&path, bytes).map_err(|error| FigureError::Write {
                path: path.clone(),
                error,
            })?;
            Ok::<_, FigureError>(path)
        };
        Ok([write("svg", self.svg.as_bytes())?, write("png", &self.png)?])
    }
}

/// An axis whose ticks are chosen here, not by plotters (whose choice prints `5.0` and can put
/// a tick between two episodes), linear or symmetric-log.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    pub range: Range<f64>,
    pub ticks: Vec<f64>,
    pub scaling: Scaling,
}

impl Axis {
    pub(crate) fn linear(range: Range<f64>, ticks: Vec<f64>) -> Self {
        Axis {
            range,
            ticks,
            scaling: Scaling::Linear,
        }
    }
}

impl Ranged for Axis {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn map(&self, v: &f64, (from, to): (i32, i32)) -> i32 {
        let f = |v: f64| self.scaling.forward(v);
        let (start, end) = (f(self.range.start), f(self.range.end));
        let share = (f(*v) - start) / (end - start);
        (f64::from(from) + share * f64::from(to - from)).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        // Plotters asks for light lines with a larger hint; ours are the same points.
        if hint.max_num_points() == 0 {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.range.clone()
    }
}

/// How values are placed along an axis of differences.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Scaling {
    Linear,
    /// Symmetric log: `sign(v) · ln(1 + |v| / linear)`, nearly linear within ±`linear` and
    /// logarithmic beyond, so that a difference of 0.2 beside one of −17 is still seen to
    /// differ from 0.
    SymLog {
        linear: f64,
    },
}

/// The share of the axis below which an interval cannot be told apart from a point (or its
/// side of 0 be read) on a linear axis: about 10 pixels of a 420-unit plot, twice drawn.
const VISIBLE_SHARE: f64 = 0.03;

impl Scaling {
    /// The scaling for intervals `(lower, upper)` on an axis that shows 0: linear when the
    /// narrowest interval of nonzero width takes at least [`VISIBLE_SHARE`] of the span, else
    /// symmetric log, linear within the largest 1, 2 or 5 × 10^k at most half that interval.
    pub(crate) fn for_intervals(intervals: impl IntoIterator<Item = (f64, f64)>) -> Self {
        let (mut lo, mut hi, mut narrowest) = (0.0f64, 0.0f64, f64::INFINITY);
        for (a, b) in intervals {
            lo = lo.min(a);
            hi = hi.max(b);
            if b > a {
                narrowest = narrowest.min(b - a);
            }
        }
        if !narrowest.is_finite() || narrowest >= VISIBLE_SHARE * (hi - lo) {
            return Scaling::Linear;
        }
        let half = narrowest / 2.0;
        let power = 10f64.powi(half.log10().floor() as i32);
        let multiple = [5.0, 2.0, 1.0]
            .into_iter()
            .find(|m| m * power <= half)
            .unwrap_or(1.0);
        Scaling::SymLog {
            linear: multiple * power,
        }
    }

    pub(crate) fn forward(self, v: f64) -> f64 {
        match self {
            Scaling::Linear => v,
            Scaling::SymLog { linear } => v.signum() * (v.abs() / linear).ln_1p(),
        }
    }

    fn inverse(self, t: f64) -> f64 {
        match self {
            Scaling::Linear => t,
            Scaling::SymLog { linear } => t.signum() * linear * t.abs().exp_m1(),
        }
    }

    /// The axis range for data in `lo..hi`: 0 within it, 6% of the span (as drawn) added at
    /// both ends, so that 0 and the outermost caps stand apart from the frame.
    pub(crate) fn padded(self, lo: f64, hi: f64) -> Range<f64> {
        let (a, b) = (self.forward(lo.min(0.0)), self.forward(hi.max(0.0)));
        let pad = 0.06 * (b - a).max(1e-9);
        self.inverse(a - pad)..self.inverse(b + pad)
    }

    /// Round ticks in `range`: for a linear axis [`nice_ticks`]; for a symmetric-log one 0 and
    /// ±1, 2, 5 × 10^k from the linear width up, taken 0 first, then powers of ten from the
    /// largest, then fives, then twos, each kept only if it is at least a twelfth of the axis
    /// (as drawn) from every tick kept, so that labels never crowd.
    pub(crate) fn ticks(self, range: &Range<f64>, max: usize) -> Vec<f64> {
        let Scaling::SymLog { linear } = self else {
            return nice_ticks(range.start, range.end, max);
        };
        let first = linear.log10().round() as i32;
        let last = range.start.abs().max(range.end.abs()).log10().ceil() as i32;
        let gap = (self.forward(range.end) - self.forward(range.start)) / 12.0;
        let mut kept = vec![0.0];
        for m in [1.0, 5.0, 2.0] {
            for e in (first..=last).rev() {
                // m / 10^−e is the double nearest the decimal, so it prints as written.
                let v = if e < 0 {
                    m / 10f64.powi(-e)
                } else {
                    m * 10f64.powi(e)
                };
                for v in [v, -v] {
                    let inside = v >= range.start && v <= range.end && v.abs() >= linear;
                    let apart = kept
                        .iter()
                        .all(|&k| (self.forward(k) - self.forward(v)).abs() >= gap);
                    if inside && apart {
                        kept.push(v);
                    }
                }
            }
        }
        kept.sort_by(f64::total_cmp);
        kept
    }

    /// A tick's label: as [`tick`] on a linear axis, every digit of the round value on a
    /// symmetric-log one (0.05, not 0.05 rounded to 0.1).
    pub(crate) fn label(self, v: f64) -> String {
        minus(&match self {
            Scaling::Linear => tick(v),
            Scaling::SymLog { .. } => format!("{v}"),
        })
    }

    /// What a reader must be told of the scale: nothing for a linear axis, for a
    /// symmetric-log one that it is and where it is linear (two lines).
    pub(crate) fn note(self) -> Option<[String; 2]> {
        match self {
            Scaling::Linear => None,
            Scaling::SymLog { linear } => Some([
                "symmetric log axis,".into(),
                format!("linear within ±{linear}"),
            ]),
        }
    }
}

/// The mesh every figure shares: its text sizes, faint grid lines at the ticks only, a thin
/// dark axis and short tick marks.
pub(crate) fn house_style<'m, 'a, 'b, X, Y, DB>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    s: Scale,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
    DB: DrawingBackend,
{
    mesh.label_style(s.text(14))
        .axis_desc_style(s.text(15))
        .bold_line_style(GRID.stroke_width(s.px(1)))
        .light_line_style(TRANSPARENT)
        .axis_style(INK.stroke_width(s.px(1)))
        .set_all_tick_mark_size(s.px(5))
}

/// A tick label: integers without a decimal point, other values with as few digits as show them.
pub(crate) fn tick(v: f64) -> String {
    let rounded = v.round();
    if (v - rounded).abs() < 1e-9 {
        format!("{}", rounded as i64)
    } else {
        let s = format!("{v:.2}");
        s.trim_end_matches('0').to_string()
    }
}

/// Round tick values (1, 2, 2.5 or 5 times a power of ten apart), at most about `max` of
/// them, covering `lo..=hi`.
pub(crate) fn nice_ticks(lo: f64, hi: f64, max: usize) -> Vec<f64> {
    let span = (hi - lo).max(1e-9);
    let raw = span / max.max(1) as f64;
    let exponent = raw.log10().floor() as i32;
    let power = 10f64.powi(exponent);
    let multiple = [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .find(|&m| m * power >= raw)
        .unwrap_or(10.0);
    let step = multiple * power;
    // k · multiple / 10^−e is exact where k · multiple · 10^e is not (0.6, not 0.6).
    let value = |k: i64| {
        if exponent < 0 {
            k as f64 * multiple / 10f64.powi(-exponent)
        } else {
            k as f64 * step
        }
    };
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(value).collect()
}

/// A number in a label at `decimals` places, with a true minus sign, unsigned if it rounds
/// to zero (`0.00`, not `−0.00`).
pub(crate) fn number(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.bytes().all(|b| matches!(b, b'-' | b'0' | b'.')) {
        s.trim_start_matches('-').to_string()
    } else {
        minus(&s)
    }
}

/// Typographic minus for negative numbers in labels.
pub(crate) fn minus(s: &str) -> String {
    s.replace('-', "−")
}

/// What stands beside a legend entry's text.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Swatch {
    /// A line of the colour and width (SVG units).
    Line { colour: RGBColor, width: u32 },
    /// A marker, on a line if the traces it stands for are drawn as lines, alone if the
    /// points are categories drawn unjoined (a line there would show what the plot lacks).
    Marked {
        colour: RGBColor,
        marker: Marker,
        line: bool,
    },
    /// A filled block, for a shaded region.
    Fill(RGBColor),
    /// Nothing: a line of text, such as what the axis's scale is.
    Text,
}

#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub label: String,
    pub swatch: Swatch,
}

/// Marker shapes, so traces stay apart without colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Marker {
    Circle,
    Triangle,
    Square,
    Diamond,
    /// A hollow circle, for the reference beside the series' filled markers.
    Ring,
}

pub(crate) const MARKERS: [Marker; 4] = [
    Marker::Circle,
    Marker::Triangle,
    Marker::Square,
    Marker::Diamond,
];

/// Draw a marker centred at `at` (in `area`'s coordinates), `r` pixels from centre to edge.
pub(crate) fn draw_marker<DB: DrawingBackend, CT: CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    marker: Marker,
    at: CT::From,
    r: i32,
    colour: RGBColor,
) -> Result<(), FigureError> {
    let fill = colour.filled();
    let centre = EmptyElement::at(at);
    match marker {
        Marker::Circle => area.draw(&(centre + Circle::new((0, 0), r, fill))),
        Marker::Square => area.draw(&(centre + Rectangle::new([(-r, -r), (r, r)], fill))),
        Marker::Triangle => {
            area.draw(&(centre + Polygon::new(vec![(0, -r - 1), (-r - 1, r), (r + 1, r)], fill)))
        }
        Marker::Diamond => area.draw(
            &(centre + Polygon::new(vec![(0, -r - 1), (r + 1, 0), (0, r + 1), (-r - 1, 0)], fill)),
        ),
        Marker::Ring => area
            .draw(&(centre + Circle::new((0, 0), r, colour.stroke_width((r / 3).max(1) as u32)))),
    }
    .map_err(draw_err)
}

/// Draw a legend in `area` (beside the plot), optionally under a title, one entry a line.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: Scale,
    title: Option<&str>,
    entries: &[LegendEntry],
    top: i32,
) -> Result<(), FigureError> {
    let line_height = s.i(24);
    let text_x = s.i(36);
    let mut y = top;
    if let Some(title) = title {
        area.draw(&Text::new(title.to_string(), (s.i(4), y), s.text(14)))
            .map_err(draw_err)?;
        y += line_height;
    }
    for entry in entries {
        let mid = y + s.i(8);
        let (x0, x1) = (s.i(4), s.i(28));
        match entry.swatch {
            Swatch::Line { colour, width } => area.draw(&PathElement::new(
                vec![(x0, mid), (x1, mid)],
                colour.stroke_width(s.px(width)),
            )),
            Swatch::Marked {
                colour,
                marker,
                line,
            } => {
                if line {
                    area.draw(&PathElement::new(
                        vec![(x0, mid), (x1, mid)],
                        colour.stroke_width(s.px(2)),
                    ))
                    .map_err(draw_err)?;
                }
                draw_marker(area, marker, ((x0 + x1) / 2, mid), s.i(4), colour)?;
                Ok(())
            }
            Swatch::Fill(colour) => area.draw(&Rectangle::new(
                [(x0, mid - s.i(7)), (x1, mid + s.i(7))],
                colour.filled(),
            )),
            Swatch::Text => Ok(()),
        }
        .map_err(draw_err)?;
        area.draw(&Text::new(entry.label.clone(), (text_x, y), s.text(14)))
            .map_err(draw_err)?;
        y += line_height;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_print_integers_without_a_decimal_point() {
        assert_eq!(tick(5.0), "5");
        assert_eq!(tick(-10.0), "-10");
        assert_eq!(tick(2.5), "2.5");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(number(-2.581333, 2), "−2.58");
        assert_eq!(number(-0.0004, 3), "0.000");
    }

    #[test]
    fn nice_ticks_are_round_and_cover_the_range() {
        assert_eq!(nice_ticks(0.0, 29.7, 8), [0.0, 5.0, 10.0, 15.0, 20.0, 25.0]);
        assert_eq!(
            nice_ticks(-6.1, 13.0, 8),
            [-5.0, -2.5, 0.0, 2.5, 5.0, 7.5, 10.0, 12.5]
        );
        assert_eq!(nice_ticks(0.0, 1.0, 5), [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
    }

    #[test]
    fn a_small_interval_beside_large_ones_gets_a_symmetric_log_axis() {
        // 0.14 [−0.03, 0.31] beside −17 [−18.2, −15.9]: 1.7% of the span, so log beyond ±0.1.
        let mixed = [(-0.03, 0.31), (-18.18, -15.86)];
        let scaling = Scaling::for_intervals(mixed);
        assert_eq!(scaling, Scaling::SymLog { linear: 0.1 });
        // Comparable intervals stay linear, as do intervals of no width (nothing to see).
        assert_eq!(
            Scaling::for_intervals([(5.8, 12.3), (-5.8, 0.6)]),
            Scaling::Linear
        );
        assert_eq!(
            Scaling::for_intervals([(0.0, 0.0), (-9.0, -9.0)]),
            Scaling::Linear
        );
        // The small interval takes a visible share of the axis as drawn.
        let range = scaling.padded(-18.18, 0.31);
        let f = |v: f64| scaling.forward(v);
        let share = (f(0.31) - f(-0.03)) / (f(range.end) - f(range.start));
        assert!(share > 0.05, "{share}");
        assert!(range.start < -18.18 && range.end > 0.31, "{range:?}");
    }

    #[test]
    fn symmetric_log_ticks_are_round_apart_and_include_zero() {
        let scaling = Scaling::SymLog { linear: 0.1 };
        let range = scaling.padded(-18.18, 3.26);
        let ticks = scaling.ticks(&range, 8);
        assert_eq!(ticks, [-10.0, -1.0, -0.2, 0.0, 0.2, 1.0, 5.0]);
        let labels: Vec<String> = ticks.iter().map(|&v| scaling.label(v)).collect();
        assert_eq!(labels, ["−10", "−1", "−0.2", "0", "0.2", "1", "5"]);
        let fine = Scaling::SymLog { linear: 0.005 };
        let labels: Vec<String> = fine
            .ticks(&fine.padded(-0.04, 0.18), 8)
            .iter()
            .map(|&v| fine.label(v))
            .collect();
        assert!(labels.contains(&"0.01".to_string()), "{labels:?}");
        assert!(labels.contains(&"0.1".to_string()), "{labels:?}");
    }
}
