//! The figures a paper uses: what each must show (axis titles, one legend entry per series,
//! integer episode ticks counted from 1, the attention entry, no title), a PNG that decodes
//! with text drawn in it, and the data each figure refuses.

use amps_lab::experiment::plot::{
    Cell, CurveSeries, Difference, FigureError, ForestPlot, Interaction, LearningCurves, PNG_SCALE,
    Scores, Trace, learning_curves,
};
use amps_lab::experiment::{ExperimentSpec, run_all, summarise};
use amps_lab::profile::Profile;

/// The text of every `<text>` element, in order.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

fn count(texts: &[String], wanted: &str) -> usize {
    texts.iter().filter(|t| t.as_str() == wanted).count()
}

/// Three series over the paper's 50 episodes, attended in episodes 1–5 and 21–26 (1-based).
fn curves() -> LearningCurves {
    let series = |name: &str, level: f64| CurveSeries {
        name: name.into(),
        mean: (0..50).map(|e| level + f64::from(e) * 0.1).collect(),
        lower: (0..50).map(|e| level - 1.0 + f64::from(e) * 0.1).collect(),
        upper: (0..50).map(|e| level + 1.0 + f64::from(e) * 0.1).collect(),
    };
    LearningCurves {
        episodes: 50,
        y_min: 0.0,
        y_max: 28.0,
        y_label: "Score (40 − steps if the goal was reached, else 0)".into(),
        band_label: "Thin lines: 95% CI (15 runs)".into(),
        attended: (0..50).map(|e| e < 5 || (20..26).contains(&e)).collect(),
        series: vec![
            series("AMPS", 1.0),
            series("Best Action", 10.0),
            series("Similarity", 8.0),
        ],
    }
}

#[test]
fn the_learning_curve_names_its_axes_series_and_attention_once_each() {
    let figure = curves().render().unwrap();
    let t = texts(&figure.svg);
    for label in [
        "Episode",
        "Score (40 − steps if the goal was reached, else 0)",
        "AMPS",
        "Best Action",
        "Similarity",
        "Thin lines: 95% CI (15 runs)",
        "Teacher attending",
    ] {
        assert_eq!(count(&t, label), 1, "{label:?} once in {t:?}");
    }
    // No title (the caption is the paper's): two axis titles, five legend entries, 11 + 6 ticks.
    assert_eq!(t.len(), 2 + 5 + 11 + 6, "{t:?}");
}

#[test]
fn episode_ticks_are_integers_counted_from_one() {
    let t = texts(&curves().render().unwrap().svg);
    let mut ticks: Vec<f64> = t.iter().filter_map(|s| s.parse().ok()).collect();
    ticks.sort_by(f64::total_cmp);
    // x: episode 1, then every fifth up to 50; y: every 5 from 0 below the top, which is
    // above the best score (28) for headroom.
    let mut want = vec![
        1.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0,
    ];
    want.extend([0.0, 5.0, 10.0, 15.0, 20.0, 25.0]);
    want.sort_by(f64::total_cmp);
    assert_eq!(ticks, want, "{t:?}");
    assert!(
        t.iter().all(|s| !s.ends_with(".0")),
        "no tick prints as 5.0: {t:?}"
    );
}

#[test]
fn attention_is_shaded_once_per_block_and_has_a_legend_swatch() {
    let svg = curves().render().unwrap().svg;
    // Two blocks (episodes 1–5 and 21–26) and the legend's swatch.
    assert_eq!(svg.matches(r##"fill="#FFECB3""##).count(), 3);
    let mut never = curves();
    never.attended = vec![false; 50];
    let svg = never.render().unwrap().svg;
    assert_eq!(svg.matches(r##"fill="#FFECB3""##).count(), 0);
    assert_eq!(count(&texts(&svg), "Teacher attending"), 0);
}

/// Pixels darker than light grey in the rectangle `x0..x1 × y0..y1` of an RGB image.
fn dark_pixels(rgb: &[u8], width: u32, (x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> usize {
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let i = ((y * width + x) * 3) as usize;
            if rgb[i..i + 3].iter().all(|&c| c < 120) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn the_png_decodes_at_twice_the_svg_size_with_text_drawn_in_it() {
    let figure = curves().render().unwrap();
    assert_eq!(&figure.png[..8], b"\x89PNG\r\n\x1a\n");
    let decoder = png::Decoder::new(std::io::Cursor::new(&figure.png));
    let mut reader = decoder.read_info().unwrap();
    let mut rgb = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgb).unwrap();
    assert_eq!(
        (info.width, info.height),
        (960 * PNG_SCALE, 540 * PNG_SCALE)
    );
    assert_eq!(info.color_type, png::ColorType::Rgb);
    // The legend's text column (right of its swatches) holds nothing but text: dark glyph
    // pixels there mean the bundled font drew.
    let legend_text = (
        960 * PNG_SCALE - 250 * PNG_SCALE + 40 * PNG_SCALE,
        960 * PNG_SCALE,
    );
    let text_pixels = dark_pixels(&rgb, info.width, legend_text, (0, 200 * PNG_SCALE));
    assert!(
        text_pixels > 2000,
        "{text_pixels} text pixels in the legend"
    );
    // Below the legend the column is blank.
    assert_eq!(
        dark_pixels(
            &rgb,
            info.width,
            legend_text,
            (300 * PNG_SCALE, 540 * PNG_SCALE)
        ),
        0
    );
}

#[test]
fn equal_data_draw_equal_bytes() {
    assert_eq!(curves().render().unwrap(), curves().render().unwrap());
}

/// R's Tukey HSD on the paper's episode values (its R script's output).
fn forest() -> ForestPlot {
    let row = |name: &str, diff, lower, upper| Difference {
        name: name.into(),
        diff,
        lower,
        upper,
        series: 0,
    };
    ForestPlot {
        x_label: "Difference in mean score against AMPS (Tukey 95% CI)".into(),
        rows: vec![
            row("Best Action − AMPS", 9.037333, 5.810095, 12.264572),
            row("Similarity − AMPS", 6.456, 3.228761, 9.683238),
            row("Similarity − Best Action", -2.581333, -5.808572, 0.6459055),
        ],
        scores: None,
    }
}

#[test]
fn the_forest_plot_names_each_row_and_prints_its_interval() {
    let figure = forest().render().unwrap();
    let t = texts(&figure.svg);
    for label in [
        "Difference in mean score against AMPS (Tukey 95% CI)",
        "Best Action − AMPS",
        "Similarity − AMPS",
        "Similarity − Best Action",
        "Difference [95% CI]",
        "9.04 [5.81, 12.26]",
        "6.46 [3.23, 9.68]",
        // A true minus sign, as typeset.
        "−2.58 [−5.81, 0.65]",
    ] {
        assert_eq!(count(&t, label), 1, "{label:?} once in {t:?}");
    }
    // The line of no difference is dashed, and 0 is a tick.
    assert!(figure.svg.contains("<polyline") || figure.svg.contains("<line"));
    assert_eq!(count(&t, "0"), 1, "{t:?}");
    assert!(
        t.iter().any(|s| s == "−5"),
        "negative ticks with a minus sign: {t:?}"
    );
    assert_eq!(&figure.png[1..4], b"PNG");
}

#[test]
fn a_paired_difference_has_the_t_interval_of_its_differences() {
    // Differences 1, 2, 1, 2: mean 1.5, SD 0.57735, t(0.975, 3) = 3.182446 (SciPy
    // t.ppf(0.975, 3)), half-width 3.182446 · 0.57735 / 2 = 0.918693.
    let d = Difference::paired("B − A", &[1.0, 2.0, 3.0, 4.0], &[2.0, 4.0, 4.0, 6.0]).unwrap();
    assert!((d.diff - 1.5).abs() < 1e-12);
    assert!((d.upper - 1.5 - 0.918693).abs() < 1e-6, "{d:?}");
    assert!((1.5 - d.lower - 0.918693).abs() < 1e-6, "{d:?}");
    assert!(Difference::paired("x", &[1.0, 2.0], &[1.0]).is_none());
    assert!(Difference::paired("x", &[1.0], &[1.0]).is_none());
}

/// A sweep's rows: two algorithms, differences of +0.14 and −17, with their scores.
fn sweep_forest() -> ForestPlot {
    let row = |name: &str, series, diff: f64, hw: f64| Difference {
        name: name.into(),
        diff,
        lower: diff - hw,
        upper: diff + hw,
        series,
    };
    let cell = |mean: f64| Cell {
        mean,
        lower: mean - 0.8,
        upper: mean + 0.8,
    };
    ForestPlot {
        x_label: "Mean score per run, algorithm − AMPS (paired, 95% t CI)".into(),
        rows: vec![
            row("good-only · Best Action", 0, 0.14, 0.17),
            row("good-only · Similarity", 1, 0.15, 0.14),
            row("boost-only · Best Action", 0, -17.02, 1.16),
            row("boost-only · Similarity", 1, -16.93, 1.76),
        ],
        scores: Some(Scores {
            x_label: "Mean score per run (95% t CI of each)".into(),
            reference: "AMPS".into(),
            rows: vec![
                [cell(25.4), cell(25.3)],
                [cell(25.4), cell(25.3)],
                [cell(6.6), cell(23.6)],
                [cell(6.7), cell(23.6)],
            ],
        }),
    }
}

/// A difference of 0.14 beside one of −17 can be told from 0: the axis is symmetric-log (its
/// title says so) with ticks below 1 and at 10, where a linear axis would tick every 5.
#[test]
fn a_forest_of_small_and_large_differences_shows_both() {
    let figure = sweep_forest().render().unwrap();
    let t = texts(&figure.svg);
    assert_eq!(
        count(
            &t,
            "Mean score per run, algorithm − AMPS (paired, 95% t CI); symmetric log axis, \
             linear within ±0.1"
        ),
        1,
        "{t:?}"
    );
    // (The scores' panel has its own 0, 5, 10, …)
    for tick in ["−10", "−1"] {
        assert_eq!(count(&t, tick), 1, "tick {tick:?} in {t:?}");
    }
    assert!(t.iter().any(|s| s == "0.2" || s == "0.1"), "{t:?}");
    // The printed numbers keep the small difference's sign readable.
    assert_eq!(count(&t, "0.14 [−0.03, 0.31]"), 1, "{t:?}");
    // The Tukey forest of differences alike stays linear.
    let tukey = texts(&forest().render().unwrap().svg);
    assert!(!tukey.iter().any(|s| s.contains("symmetric")), "{tukey:?}");
}

/// Rows of different algorithms differ in colour and marker, in both panels; the reference's
/// scores are rings, named in the panel's key.
#[test]
fn a_forest_tells_algorithms_apart_and_shows_their_scores_beside() {
    let svg = sweep_forest().render().unwrap().svg;
    let t = texts(&svg);
    for label in [
        "Mean score per run (95% t CI of each)",
        "AMPS; filled: the compared algorithm",
        "good-only · Best Action",
        "boost-only · Similarity",
    ] {
        assert_eq!(count(&t, label), 1, "{label:?} once in {t:?}");
    }
    // Scores' ticks, linear from 0.
    for tick in ["0", "5", "10", "15", "20", "25"] {
        assert!(count(&t, tick) >= 1, "score tick {tick:?} in {t:?}");
    }
    // Best Action: blue circles (two rows, two panels); Similarity: orange triangles.
    assert_eq!(svg.matches("<circle").count(), 4 + 5);
    assert_eq!(svg.matches(r##"fill="#0072B2""##).count(), 4);
    assert_eq!(
        svg.matches(r##"<polygon opacity="1" fill="#D55E00""##)
            .count(),
        4
    );
    // The reference: a ring per row and one in the key.
    assert_eq!(svg.matches(r##"fill="none" stroke="#282828""##).count(), 5);
    let mut ragged = sweep_forest();
    ragged.scores.as_mut().unwrap().rows.pop();
    assert!(matches!(ragged.render(), Err(FigureError::Invalid(_))));
}

fn interaction() -> Interaction {
    let cell = |mean: f64| Cell {
        mean,
        lower: mean - 0.5,
        upper: mean + 0.5,
    };
    Interaction {
        x_factor: "Attention".into(),
        x_levels: vec!["Never".into(), "Paper schedule".into(), "Always".into()],
        trace_factor: "Algorithm".into(),
        y_label: "Mean score per run".into(),
        interval_label: "95% CI of the mean".into(),
        traces: vec![
            Trace {
                level: "AMPS".into(),
                cells: vec![cell(1.0), cell(1.6), cell(20.0)],
            },
            Trace {
                level: "Best Action".into(),
                cells: vec![cell(1.0), cell(10.6), cell(22.0)],
            },
        ],
        zero_line: false,
        joined: true,
    }
}

/// `stroke="COLOUR" stroke-width="2"`: a trace line (or its legend swatch) of series colour
/// `COLOUR`; interval bars are 1 wide.
fn trace_lines(svg: &str, colour: &str) -> usize {
    svg.matches(&format!(r#"stroke="{colour}" stroke-width="2""#))
        .count()
}

/// Categories (algorithms) are not joined: the same plot unjoined draws no trace line and no
/// line in the legend's swatches (the marker alone), and keeps every marker and interval.
#[test]
fn unjoined_interaction_points_draw_no_trace_lines() {
    let joined = interaction().render().unwrap().svg;
    let unjoined = Interaction {
        joined: false,
        ..interaction()
    }
    .render()
    .unwrap()
    .svg;
    for colour in ["#0072B2", "#D55E00"] {
        // The trace and its legend swatch.
        assert_eq!(trace_lines(&joined, colour), 2, "{colour}");
        assert_eq!(trace_lines(&unjoined, colour), 0, "{colour}");
        // Three cells' interval bars (a bar and two caps each) either way.
        let bars = |svg: &str| {
            svg.matches(&format!(r#"stroke="{colour}" stroke-width="1""#))
                .count()
        };
        assert_eq!(bars(&joined), 9, "{colour}");
        assert_eq!(bars(&unjoined), 9, "{colour}");
    }
    // Three markers and the legend's for each trace: circles for the first, triangles next.
    for svg in [&joined, &unjoined] {
        assert_eq!(svg.matches("<circle").count(), 4);
        assert_eq!(svg.matches("<polygon").count(), 4);
    }
}

/// Differences of 0.1 beside differences of −15: the y-axis turns symmetric-log, says so in
/// the legend, and ticks both a small and a large value; differences alike stay linear.
#[test]
fn small_differences_beside_large_ones_get_a_symmetric_log_axis() {
    let cell = |mean: f64, hw: f64| Cell {
        mean,
        lower: mean - hw,
        upper: mean + hw,
    };
    let mixed = Interaction {
        zero_line: true,
        traces: vec![
            Trace {
                level: "AMPS".into(),
                cells: vec![cell(0.1, 0.15), cell(-15.0, 1.0), cell(-7.0, 0.6)],
            },
            Trace {
                level: "Best Action".into(),
                cells: vec![cell(0.05, 0.2), cell(-16.0, 1.2), cell(-6.0, 0.8)],
            },
        ],
        ..interaction()
    };
    let t = texts(&mixed.render().unwrap().svg);
    for label in [
        "y: symmetric log axis,",
        "linear within ±0.1",
        "0",
        "−10",
        "−1",
    ] {
        assert_eq!(count(&t, label), 1, "{label:?} once in {t:?}");
    }
    assert!(
        t.iter().any(|s| s == "0.2" || s == "0.1"),
        "a tick below 1: {t:?}"
    );
    let alike = texts(&interaction().render().unwrap().svg);
    assert!(!alike.iter().any(|s| s.contains("symmetric")), "{alike:?}");
}

#[test]
fn the_interaction_plot_names_both_factors_every_level_and_trace() {
    let t = texts(&interaction().render().unwrap().svg);
    for label in [
        "Attention",
        "Never",
        "Paper schedule",
        "Always",
        "Algorithm",
        "AMPS",
        "Best Action",
        "Mean score per run",
        "95% CI of the mean",
    ] {
        assert_eq!(count(&t, label), 1, "{label:?} once in {t:?}");
    }
}

#[test]
fn a_cell_has_the_t_interval_of_its_values() {
    // 1, 2, 3: mean 2, SD 1, t(0.975, 2) = 4.302653 (SciPy), half-width 4.302653 / √3.
    let c = Cell::from_values(&[1.0, 2.0, 3.0]);
    assert!((c.mean - 2.0).abs() < 1e-12);
    assert!((c.upper - 2.0 - 2.484138).abs() < 1e-6, "{c:?}");
    let one = Cell::from_values(&[4.0]);
    assert_eq!((one.lower, one.mean, one.upper), (4.0, 4.0, 4.0));
}

#[test]
fn figures_refuse_data_they_cannot_draw() {
    let mut empty = curves();
    empty.series.clear();
    assert!(matches!(empty.render(), Err(FigureError::Invalid(_))));
    let mut short = curves();
    short.series[1].upper.pop();
    assert!(matches!(short.render(), Err(FigureError::Invalid(_))));
    let mut nan = curves();
    nan.series[0].mean[3] = f64::NAN;
    let e = nan.render().unwrap_err();
    assert!(matches!(e, FigureError::NotFinite { .. }), "{e}");
    assert!(e.to_string().contains("AMPS"), "{e}");
    let mut flat = curves();
    flat.y_min = 28.0;
    assert!(flat.render().is_err());

    let mut no_rows = forest();
    no_rows.rows.clear();
    assert!(matches!(no_rows.render(), Err(FigureError::Invalid(_))));
    let mut infinite = forest();
    infinite.rows[2].upper = f64::INFINITY;
    assert!(matches!(
        infinite.render(),
        Err(FigureError::NotFinite { .. })
    ));

    let mut ragged = interaction();
    ragged.traces[0].cells.pop();
    assert!(matches!(ragged.render(), Err(FigureError::Invalid(_))));
}

#[test]
fn the_written_files_are_the_rendered_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let figure = forest().render().unwrap();
    let [svg, png] = figure.write(dir.path(), "forest").unwrap();
    assert_eq!(std::fs::read_to_string(&svg).unwrap(), figure.svg);
    assert_eq!(std::fs::read(&png).unwrap(), figure.png);
    let missing = dir.path().join("no-such-folder");
    let e = figure.write(&missing, "forest").unwrap_err();
    assert!(e.to_string().contains("no-such-folder"), "{e}");
}

#[test]
fn the_experiment_figure_is_drawn_from_its_summaries() {
    let spec = ExperimentSpec {
        runs: 3,
        ..ExperimentSpec::paper(Profile::paper())
    };
    let results = run_all(&spec, &|| {}).unwrap();
    let figure = learning_curves(&spec, &summarise(&spec.algorithms, &results))
        .render()
        .unwrap();
    let t = texts(&figure.svg);
    assert!(t.iter().any(|s| s.starts_with("AMPS (M = ")), "{t:?}");
    assert_eq!(count(&t, "95% CI of the mean (3 runs)"), 1, "{t:?}");
    assert_eq!(count(&t, "Teacher attending"), 1);
    assert_eq!(count(&t, "Episode"), 1);
    assert!(figure.png.starts_with(b"\x89PNG\r\n\x1a\n"));
}
