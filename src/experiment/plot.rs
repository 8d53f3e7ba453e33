//! `learning-curves.svg`: mean score per episode per algorithm with a 95% confidence band and
//! the attention episodes shaded — the paper's Figure 1, with its uncertainty shown.

use super::{AlgorithmSummary, ExperimentSpec};
use plotters::prelude::*;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// Colour-blind-safe series colours (Okabe–Ito).
const SERIES: [RGBColor; 5] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
];

/// Half-width of the 95% interval of a mean of `n` values with SD `sd`.
fn half_width(sd: f64, n: usize) -> f64 {
    if n < 2 {
        return 0.0;
    }
    let t = StudentsT::new(0.0, 1.0, (n - 1) as f64).map_or(1.96, |d| d.inverse_cdf(0.975));
    t * sd / (n as f64).sqrt()
}

/// Render the figure as SVG text.
pub fn render_svg(spec: &ExperimentSpec, summaries: &[AlgorithmSummary]) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let episodes = spec.base.episodes;
        let y_max = f64::from(
            spec.base
                .max_steps
                .saturating_sub(spec.base.grid.saturating_sub(1) as u32 * 2),
        )
        .max(1.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Score per episode, mean of {} runs ± 95% CI — profile {}, teacher {}",
                    spec.runs, spec.base.profile.name, spec.base.teacher
                ),
                ("sans-serif", 20),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(64)
            .build_cartesian_2d(0f64..f64::from(episodes.max(1) - 1).max(1.0), 0f64..y_max)
            .map_err(|e| e.to_string())?;

        // Shade attention episodes (a per-step schedule has none to shade).
        let shade = RGBColor(255, 236, 179).filled();
        for e in (0..episodes).filter(|&e| spec.base.attention.attends_episode(e)) {
            let x0 = (f64::from(e) - 0.5).max(0.0);
            let x1 = (f64::from(e) + 0.5).min(f64::from(episodes - 1).max(1.0));
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, 0.0), (x1, y_max)],
                    shade,
                )))
                .map_err(|e| e.to_string())?;
        }

        chart
            .configure_mesh()
            .x_desc("Episode (0-based; shaded = teacher attending)")
            .y_desc(format!(
                "Score ({} − steps if the goal was reached, else 0)",
                spec.base.max_steps
            ))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;

        for (i, s) in summaries.iter().enumerate() {
            let colour = SERIES[i % SERIES.len()];
            let band: Vec<(f64, f64)> = s
                .curve
                .iter()
                .zip(&s.curve_sd)
                .enumerate()
                .map(|(e, (m, sd))| (e as f64, (m + half_width(*sd, s.runs)).min(y_max)))
                .chain(
                    s.curve
                        .iter()
                        .zip(&s.curve_sd)
                        .enumerate()
                        .rev()
                        .map(|(e, (m, sd))| (e as f64, (m - half_width(*sd, s.runs)).max(0.0))),
                )
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(band, colour.mix(0.18))))
                .map_err(|e| e.to_string())?;
            chart
                .draw_series(LineSeries::new(
                    s.curve.iter().enumerate().map(|(e, m)| (e as f64, *m)),
                    colour.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(format!("{} (M = {:.2})", s.algorithm.title(), s.score_mean))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.3))
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::{run_all, summarise};
    use crate::profile::Profile;

    #[test]
    fn the_figure_names_its_axes_series_and_attention() {
        let spec = ExperimentSpec {
            runs: 3,
            ..ExperimentSpec::paper(Profile::paper())
        };
        let results = run_all(&spec, &|| {}).unwrap();
        let svg = render_svg(&spec, &summarise(&spec.algorithms, &results)).unwrap();
        assert!(svg.starts_with("<svg"));
        for text in [
            "Episode",
            "Score",
            "AMPS",
            "Best Action",
            "Similarity",
            "95% CI",
        ] {
            assert!(svg.contains(text), "missing {text}");
        }
        // 11 attention episodes shaded in the paper's schedule.
        assert_eq!(svg.matches("fill=\"#FFECB3\"").count(), 11);
        assert!((half_width(1.0, 15) - 2.144787 / 15f64.sqrt()).abs() < 1e-5);
    }
}
