//! The figures `amps-lab reproduce --out DIR` writes, built from the reproduction's data.

use super::{AlgorithmRow, EPISODE_TUKEY, Reproduction};
use crate::experiment::ExperimentSpec;
use crate::experiment::plot::{
    Cell, CurveSeries, Difference, Figure, FigureError, ForestPlot, Interaction, LearningCurves,
    Trace, best_score,
};
use crate::experiment::sweep::paired;
use crate::profile::ProfileName;
use crate::stats::Comparison;

/// The file stems written, each as `.svg` and `.png`, in the order they are written: the
/// paper's raw data, then one learning-curve figure per profile, then the two comparisons.
pub const FIGURE_STEMS: [&str; 5] = [
    "paper-data-learning-curves",
    "paper-profile-learning-curves",
    "seed-code-profile-learning-curves",
    "per-run-means",
    "differences-against-amps",
];

fn curves(rows: &[AlgorithmRow], attended: Vec<bool>, max_steps: u32, grid: u16) -> LearningCurves {
    let runs = rows.first().map_or(0, |r| r.runs);
    LearningCurves {
        episodes: rows.first().map_or(0, |r| r.curve.len()) as u32,
        y_min: 0.0,
        y_max: best_score(max_steps, grid),
        y_label: format!("Score ({max_steps} − steps if the goal was reached, else 0)"),
        band_label: format!("Thin lines: 95% CI ({runs} runs)"),
        attended,
        series: rows
            .iter()
            .map(|r| {
                CurveSeries::from_mean_sd(
                    format!("{} (M = {:.2})", r.algorithm, r.per_run_mean),
                    &r.curve,
                    &r.curve_sd,
                    r.runs,
                )
            })
            .collect(),
    }
}

fn difference(name: String, series: usize, c: &Comparison) -> Difference {
    Difference {
        name,
        diff: c.diff,
        lower: c.lower,
        upper: c.upper,
        series,
    }
}

impl Reproduction {
    /// The figures' data, named by [`FIGURE_STEMS`].
    fn plots(&self) -> (Vec<LearningCurves>, Interaction, ForestPlot) {
        // The paper's raw data under the schedule the paper states.
        let paper_spec = ExperimentSpec::paper(ProfileName::Paper.profile());
        let paper_attended = (0..paper_spec.base.episodes)
            .map(|e| paper_spec.base.profile.attention.attends_episode(e))
            .collect();
        let mut learning = vec![curves(
            &self.paper.rows,
            paper_attended,
            paper_spec.base.max_steps,
            paper_spec.base.grid,
        )];
        learning.extend(
            self.simulations
                .iter()
                .map(|s| curves(&s.rows, s.attended.clone(), s.max_steps, s.grid)),
        );

        let trace = |level: String, rows: &[AlgorithmRow]| Trace {
            level,
            cells: rows
                .iter()
                .map(|r| Cell::from_values(&r.per_run_scores))
                .collect(),
        };
        let mut traces = vec![trace("Paper's data (15 runs)".into(), &self.paper.rows)];
        traces.extend(
            self.simulations
                .iter()
                .map(|s| trace(format!("{} profile ({} runs)", s.profile, s.runs), &s.rows)),
        );
        let interaction = Interaction {
            x_factor: "Algorithm".into(),
            x_levels: self
                .paper
                .rows
                .iter()
                .map(|r| r.algorithm.clone())
                .collect(),
            trace_factor: "Source".into(),
            y_label: "Mean score per run".into(),
            interval_label: "95% CI of the mean".into(),
            traces,
            zero_line: false,
            // Algorithms are categories: points side by side, not a path.
            joined: false,
        };

        let mut rows = Vec::new();
        for (i, reference) in EPISODE_TUKEY.iter().take(2).enumerate() {
            let pair = format!("{} − {}", reference.b, reference.a);
            rows.push(Difference {
                name: format!("{pair}: paper, R (episode values)"),
                diff: reference.diff,
                lower: reference.lower,
                upper: reference.upper,
                series: i,
            });
            rows.push(difference(
                format!("{pair}: paper's data, per run"),
                i,
                &self.paper.per_run_analysis.tukey[i],
            ));
            // A simulation's runs are paired (run r of each algorithm shares its random
            // streams): the paired interval the sweeps use, not Tukey's unpaired one.
            for s in &self.simulations {
                let d = paired(&s.rows[i + 1].per_run_scores, &s.rows[0].per_run_scores);
                rows.push(Difference {
                    name: format!("{pair}: {} profile, paired runs", s.profile),
                    diff: d.diff,
                    lower: d.lower,
                    upper: d.upper,
                    series: i,
                });
            }
        }
        let forest = ForestPlot {
            x_label: "Difference in mean score per run against AMPS (95% CI: Tukey on the \
                      paper's data, paired t on the simulations)"
                .into(),
            rows,
            // The absolute scores are `per-run-means`, beside it.
            scores: None,
        };
        (learning, interaction, forest)
    }

    /// Every figure, with its file stem.
    pub fn figures(&self) -> Result<Vec<(&'static str, Figure)>, FigureError> {
        let (learning, interaction, forest) = self.plots();
        let mut figures = Vec::new();
        for c in &learning {
            figures.push(c.render()?);
        }
        figures.push(interaction.render()?);
        figures.push(forest.render()?);
        Ok(FIGURE_STEMS.into_iter().zip(figures).collect())
    }
}
