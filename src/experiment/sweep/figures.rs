//! The sweep's figures, drawn from the same comparisons and rows as its tables: per part a
//! forest plot of every variant's difference against the reference, and per factorial part
//! of two or more factors one interaction plot per compared algorithm.

use super::compare::scores;
use super::{Cell, Comparison, Design, Mode, Part, RunRow, stem_of};
use crate::experiment::plot::{
    self, Difference, Figure, FigureError, ForestPlot, Interaction, Trace,
};
use crate::learner::Algorithm;
use crate::profile::value_text;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// Every figure with its file stem, part by part: `PART-forest`, then
/// `PART-interaction-ALGORITHM` for each algorithm compared with the reference. The parts
/// are drawn in parallel on the current rayon pool (drawing costs about as much as a small
/// sweep's runs), in an order that does not depend on it.
pub fn figures(
    design: &Design,
    cells: &[Cell],
    rows: &[&[RunRow]],
    comparisons: &[Comparison],
) -> Result<Vec<(String, Figure)>, FigureError> {
    let per_part = design
        .parts
        .par_iter()
        .map(|part| {
            let in_part: Vec<usize> = (0..cells.len())
                .filter(|&i| cells[i].part == part.name)
                .collect();
            let mut out = Vec::new();
            if let Some(f) = forest(part, design.reference, cells, rows, &in_part, comparisons) {
                out.push((format!("{}-forest", part.stem()), f.render()?));
            }
            for &a in design.algorithms.iter().filter(|&&a| a != design.reference) {
                for (suffix, i) in interactions(part, a, design.reference, cells, rows, &in_part) {
                    out.push((
                        format!("{}-interaction-{}{suffix}", part.stem(), a.as_str()),
                        i.render()?,
                    ));
                }
            }
            Ok(out)
        })
        .collect::<Result<Vec<_>, FigureError>>()?;
    Ok(per_part.into_iter().flatten().collect())
}

/// `-FIELD-LEVEL`: one fixed level's part of an interaction plot's file stem.
fn level_suffix(field: &str, level: &str) -> String {
    format!("-{}", stem_of(&format!("{field}-{level}"), "level"))
}

/// The longest file stem (ASCII) a part's figures can have, known from the design before
/// anything runs: `PART-forest`, or for a factorial part of two or more factors
/// `PART-interaction-ALGORITHM` and the longest level suffix of each factor after the second.
pub(super) fn longest_stem(part: &Part) -> usize {
    let stem = part.stem().len();
    if part.mode != Mode::Factorial || part.factors.len() < 2 {
        return stem + "-forest".len();
    }
    let algorithm = Algorithm::ALL.iter().map(|a| a.as_str().len()).max();
    let levels: usize = part
        .factors
        .iter()
        .skip(2)
        .map(|f| {
            f.levels
                .iter()
                .map(|l| level_suffix(&f.field, &value_text(l)).len())
                .max()
                .unwrap_or(0)
        })
        .sum();
    (stem + "-forest".len()).max(stem + "-interaction-".len() + algorithm.unwrap_or(0) + levels)
}

/// One row per comparison of the part, in the table's order, named without the part's
/// prefix (the file names the part), beside the two mean scores it is taken between, each with
/// its own t interval; `None` if no comparison has an interval (one run).
fn forest(
    part: &Part,
    reference: Algorithm,
    cells: &[Cell],
    rows: &[&[RunRow]],
    in_part: &[usize],
    comparisons: &[Comparison],
) -> Option<ForestPlot> {
    let prefix = format!("{}: ", part.name);
    let compared: Vec<Algorithm> = Algorithm::ALL
        .into_iter()
        .filter(|&a| a != reference)
        .collect();
    let variants: BTreeMap<&str, usize> = in_part
        .iter()
        .map(|&i| (cells[i].variant.as_str(), i))
        .collect();
    let shown: Vec<(&Comparison, usize)> = comparisons
        .iter()
        .filter(|c| c.lower.is_finite() && c.upper.is_finite())
        .filter_map(|c| Some((c, *variants.get(c.variant.as_str())?)))
        .collect();
    let score = |cell: usize, a: Algorithm| plot::Cell::from_values(&scores(rows[cell], a));
    let scores = plot::Scores {
        x_label: "Mean score per run (95% t CI of each)".into(),
        reference: reference.title().into(),
        rows: shown
            .iter()
            .map(|&(c, cell)| [score(cell, c.algorithm), score(cell, reference)])
            .collect(),
    };
    let rows: Vec<Difference> = shown
        .iter()
        .map(|&(c, _)| Difference {
            name: format!(
                "{} · {}",
                c.variant.strip_prefix(&prefix).unwrap_or(&c.variant),
                c.algorithm.title()
            ),
            diff: c.diff,
            lower: c.lower,
            upper: c.upper,
            // The reference is left out of the compared algorithms' series.
            series: compared.iter().position(|&a| a == c.algorithm).unwrap_or(0),
        })
        .collect();
    (!rows.is_empty()).then(|| ForestPlot {
        x_label: format!(
            "Mean score per run, algorithm − {} (paired, 95% t CI)",
            reference.title()
        ),
        rows,
        scores: Some(scores),
    })
}

/// The paired difference `a − reference` over the first factor's levels, one trace per level
/// of the second: the difference, not the scores, because the sweep asks how the advantage
/// over the reference depends on the factors, and the paired interval is far narrower than
/// either score's. With more factors, one figure per combination of the others' levels (file
/// stem suffix `-FIELD-LEVEL…`), never the runs of different cells pooled into one point.
/// Nothing unless the part is factorial in two or more factors and every cell runs `a`.
fn interactions(
    part: &Part,
    a: Algorithm,
    reference: Algorithm,
    cells: &[Cell],
    rows: &[&[RunRow]],
    in_part: &[usize],
) -> Vec<(String, Interaction)> {
    let [first, second, rest @ ..] = part.factors.as_slice() else {
        return Vec::new();
    };
    if part.mode != Mode::Factorial
        || in_part
            .iter()
            .any(|&i| !cells[i].spec.algorithms.contains(&a))
    {
        return Vec::new();
    }
    // The part's cell j has level (j / stride) % levels of a factor, its stride the product of
    // the later factors' level counts: the last factor varies fastest.
    let level = |j: usize, f: usize| -> usize {
        let stride: usize = part.factors[f + 1..]
            .iter()
            .map(|f| f.levels.len())
            .product();
        (j / stride) % part.factors[f].levels.len()
    };
    let (nx, nt) = (first.levels.len(), second.levels.len());
    let others: usize = rest.iter().map(|f| f.levels.len()).product();
    let mut out = Vec::new();
    for combination in 0..others {
        // The cells of this combination of the other factors' levels, in the part's order.
        let of_combination: Vec<(usize, usize)> = in_part
            .iter()
            .enumerate()
            .filter(|&(j, _)| j % others == combination)
            .map(|(j, &c)| (j, c))
            .collect();
        let mut diffs = vec![vec![Vec::new(); nx]; nt];
        for &(j, c) in &of_combination {
            let d = scores(rows[c], a)
                .into_iter()
                .zip(scores(rows[c], reference))
                .map(|(s, r)| s - r);
            diffs[level(j, 1)][level(j, 0)].extend(d);
        }
        if diffs.iter().flatten().any(Vec::is_empty) {
            return Vec::new();
        }
        let fixed: Vec<(String, String)> =
            of_combination.first().map_or_else(Vec::new, |&(j, _)| {
                rest.iter()
                    .enumerate()
                    .map(|(k, f)| (f.field.clone(), value_text(&f.levels[level(j, k + 2)])))
                    .collect()
            });
        let suffix: String = fixed.iter().map(|(f, l)| level_suffix(f, l)).collect();
        let x_factor = if fixed.is_empty() {
            first.field.clone()
        } else {
            let at: Vec<String> = fixed.iter().map(|(f, l)| format!("{f}={l}")).collect();
            format!("{} (at {})", first.field, at.join(", "))
        };
        out.push((
            suffix,
            Interaction {
                x_factor,
                x_levels: first.levels.iter().map(value_text).collect(),
                trace_factor: second.field.clone(),
                y_label: format!("{} − {}, mean score per run", a.title(), reference.title()),
                interval_label: "95% t CI (paired runs)".into(),
                zero_line: true,
                // Numbers (a boost, a decay) are ordered, and a line shows the trend between
                // them; named readings are categories, drawn side by side, not as a path.
                joined: first.levels.iter().all(|l| l.is_integer() || l.is_float()),
                traces: second
                    .levels
                    .iter()
                    .zip(&diffs)
                    .map(|(level, cells)| Trace {
                        level: value_text(level),
                        cells: cells.iter().map(|d| plot::Cell::from_values(d)).collect(),
                    })
                    .collect(),
            },
        ));
    }
    out
}
