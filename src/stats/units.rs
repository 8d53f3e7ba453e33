//! From rows measured on units (runs) to the analyses: one value per unit by averaging
//! (`stats --per`), and every pair of groups compared unit by unit (`stats --paired-by`), with
//! Holm's correction across the family of pairs.

use super::bootstrap::Bootstrap;
use super::moments::{Moments, mean, moments};
use super::paired::{PairedComparison, SizeShared, holm, paired_drawn};
use super::{Group, GroupSummary, MAX_PAIRWISE_GROUPS, StatsError, UnitGroup};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::HashMap;

/// Each unit's values replaced by their mean: the unit, not the row, becomes the observation,
/// so that rows measured on the same run (its episodes) are not counted as independent.
pub fn per_unit_means(groups: &[UnitGroup]) -> Vec<UnitGroup> {
    groups
        .iter()
        .map(|g| UnitGroup {
            name: g.name.clone(),
            units: g
                .units
                .iter()
                .map(|(unit, values)| (unit.clone(), vec![mean(values)]))
                .collect(),
        })
        .collect()
}

impl UnitGroup {
    /// The group's values in file order of their units, for the unpaired analyses.
    pub fn to_group(&self) -> Group {
        let values = self.units.iter().flat_map(|(_, v)| v.iter().copied());
        Group::new(self.name.clone(), values.collect())
    }
}

/// Every pair of groups compared on the units they share.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairedAnalysis {
    /// The column naming the units.
    pub unit: String,
    /// Each group over its units (`n` is the number of units).
    pub groups: Vec<GroupSummary>,
    /// Pairs `(a, b)` with `a` first in the input; the differences are `b − a`.
    pub pairs: Vec<PairedRow>,
}

/// One pair's comparison with its family-wise adjusted p-values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairedRow {
    pub a: String,
    pub b: String,
    #[serde(flatten)]
    pub comparison: PairedComparison,
    /// Holm-adjusted `t_p` across the pairs.
    pub t_p_holm: f64,
    /// Holm-adjusted `wilcoxon_p` across the pairs that have one.
    pub wilcoxon_p_holm: Option<f64>,
}

/// Pairs whose bootstrap means are taken together (the resample table, 800 KB at 9,999
/// resamples of 20 units, read once for them).
const PAIRS_PER_BLOCK: usize = 16;

/// Pairs every two groups by unit (named by the `unit` column) and compares them. Every group
/// must have one value per unit (see [`per_unit_means`]) and the same units as the others; at
/// most [`MAX_PAIRWISE_GROUPS`] groups. Time is linear in the number of pairs (each a bootstrap
/// on resamples drawn once for all), the pairs computed in parallel; the result does not
/// depend on the number of threads.
pub fn analyze_paired(
    groups: &[UnitGroup],
    unit: &str,
    bootstrap: &Bootstrap,
) -> Result<PairedAnalysis, StatsError> {
    if groups.len() < 2 {
        return Err(StatsError::TooFewGroups {
            found: groups.len(),
        });
    }
    if groups.len() > MAX_PAIRWISE_GROUPS {
        return Err(StatsError::TooManyGroupsToPair {
            found: groups.len(),
            max: MAX_PAIRWISE_GROUPS,
        });
    }
    let values: Vec<Vec<f64>> = groups
        .iter()
        .map(|g| {
            g.units
                .iter()
                .map(|(name, values)| match values.as_slice() {
                    [value] => Ok(*value),
                    _ => Err(StatsError::RepeatedUnit {
                        group: g.name.clone(),
                        column: unit.to_owned(),
                        unit: name.clone(),
                        count: values.len(),
                    }),
                })
                .collect()
        })
        .collect::<Result<_, _>>()?;
    // Every group's units as positions in the first group's: the same units everywhere,
    // checked against the first both ways.
    let first = &groups[0];
    let position: HashMap<&str, usize> = first
        .units
        .iter()
        .enumerate()
        .map(|(i, (name, _))| (name.as_str(), i))
        .collect();
    let mut positions: Vec<Vec<usize>> = Vec::with_capacity(groups.len());
    for g in groups {
        let unmatched = |to: &UnitGroup, from: &UnitGroup, name: &str| StatsError::UnmatchedUnit {
            group: to.name.clone(),
            other: from.name.clone(),
            column: unit.to_owned(),
            unit: name.to_owned(),
        };
        let own: Vec<Option<usize>> = g
            .units
            .iter()
            .map(|(name, _)| position.get(name.as_str()).copied())
            .collect();
        let mut seen = vec![false; first.units.len()];
        own.iter().flatten().for_each(|&i| seen[i] = true);
        if let Some(missing) = seen.iter().position(|s| !s) {
            return Err(unmatched(g, first, &first.units[missing].0));
        }
        if let Some(extra) = own.iter().position(Option::is_none) {
            return Err(unmatched(first, g, &g.units[extra].0));
        }
        positions.push(own.into_iter().flatten().collect());
    }
    // Each group's values in the first group's unit order.
    let aligned: Vec<Vec<f64>> = values
        .iter()
        .zip(&positions)
        .map(|(own, at)| {
            let mut row = vec![0.0; own.len()];
            at.iter().zip(own).for_each(|(&i, &v)| row[i] = v);
            row
        })
        .collect();
    // One draw of the resample indices (and one critical t, one exact null distribution) for
    // every pair, the pairs in parallel (in order).
    let shared = SizeShared::new(first.units.len(), bootstrap);
    let pairs: Vec<(usize, usize)> = (0..groups.len())
        .flat_map(|i| (i + 1..groups.len()).map(move |j| (i, j)))
        .collect();
    // In blocks of pairs, so that the resample table is read once per block.
    let rows = pairs
        .par_chunks(PAIRS_PER_BLOCK)
        .flat_map_iter(|block| {
            // In `a`'s own unit order, as each pair was always read.
            let ys: Vec<Vec<f64>> = block
                .iter()
                .map(|&(i, j)| positions[i].iter().map(|&u| aligned[j][u]).collect())
                .collect();
            let inputs: Vec<(&[f64], &[f64])> = block
                .iter()
                .zip(&ys)
                .map(|(&(i, _), y)| (values[i].as_slice(), y.as_slice()))
                .collect();
            let sums = shared.resampled_sums(&inputs);
            let rows: Vec<_> = block
                .iter()
                .zip(inputs.iter().zip(sums))
                .map(|(&(i, j), (&(a, b), sums))| {
                    paired_drawn(a, b, &shared, Some(sums))
                        .map(|comparison| {
                            (groups[i].name.clone(), groups[j].name.clone(), comparison)
                        })
                        .map_err(|e| StatsError::Pair {
                            a: groups[i].name.clone(),
                            b: groups[j].name.clone(),
                            error: Box::new(e),
                        })
                })
                .collect();
            rows
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let t_holm = holm(&rows.iter().map(|r| r.2.t_p).collect::<Vec<_>>());
    let wilcoxon: Vec<f64> = rows.iter().filter_map(|r| r.2.wilcoxon_p).collect();
    let mut wilcoxon_holm = holm(&wilcoxon).into_iter();
    let pairs = rows
        .into_iter()
        .zip(t_holm)
        .map(|((a, b, comparison), t_p_holm)| PairedRow {
            wilcoxon_p_holm: comparison.wilcoxon_p.and_then(|_| wilcoxon_holm.next()),
            a,
            b,
            comparison,
            t_p_holm,
        })
        .collect();
    let groups = groups
        .iter()
        .map(|g| {
            let values: Vec<f64> = g.units.iter().map(|(_, v)| v[0]).collect();
            let Moments { mean, sd, .. } = moments(&values);
            GroupSummary {
                name: g.name.clone(),
                n: values.len(),
                mean,
                sd,
            }
        })
        .collect();
    Ok(PairedAnalysis {
        unit: unit.to_owned(),
        groups,
        pairs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn group(name: &str, units: &[(&str, &[f64])]) -> UnitGroup {
        UnitGroup {
            name: name.to_owned(),
            units: units
                .iter()
                .map(|(u, v)| ((*u).to_owned(), v.to_vec()))
                .collect(),
        }
    }

    #[test]
    fn per_unit_means_average_each_unit() {
        let g = group("a", &[("r0", &[1.0, 2.0, 6.0]), ("r1", &[4.0])]);
        let means = per_unit_means(&[g]);
        assert_eq!(
            means[0].units,
            [("r0".to_owned(), vec![3.0]), ("r1".to_owned(), vec![4.0])]
        );
        assert_eq!(means[0].to_group().values, [3.0, 4.0]);
    }

    /// Units are matched by name, not by position, and every pair gets Holm's adjustment.
    #[test]
    fn pairs_are_matched_by_unit_and_adjusted_as_a_family() {
        let a = group(
            "a",
            &[
                ("r0", &[1.0]),
                ("r1", &[2.0]),
                ("r2", &[4.0]),
                ("r3", &[3.0]),
            ],
        );
        let b = group(
            "b",
            &[
                ("r3", &[4.5]),
                ("r2", &[5.0]),
                ("r1", &[3.2]),
                ("r0", &[2.1]),
            ],
        );
        let c = group(
            "c",
            &[
                ("r0", &[0.0]),
                ("r1", &[2.5]),
                ("r2", &[1.0]),
                ("r3", &[3.0]),
            ],
        );
        let spec = Bootstrap {
            resamples: 100,
            seed: 0,
        };
        let analysis = analyze_paired(&[a, b, c], "run", &spec).unwrap();
        let first = &analysis.pairs[0];
        assert_eq!((first.a.as_str(), first.b.as_str()), ("a", "b"));
        // b − a by run: 1.1, 1.2, 1.0, 1.5.
        assert!((first.comparison.mean_diff - 1.2).abs() < 1e-12);
        let raw: Vec<f64> = analysis.pairs.iter().map(|r| r.comparison.t_p).collect();
        let adjusted: Vec<f64> = analysis.pairs.iter().map(|r| r.t_p_holm).collect();
        assert_eq!(adjusted, holm(&raw));
        assert_eq!(analysis.groups[1].n, 4);
    }

    #[test]
    fn units_must_be_single_and_shared() {
        let spec = Bootstrap::default();
        let a = group("a", &[("r0", &[1.0, 2.0]), ("r1", &[2.0])]);
        let b = group("b", &[("r0", &[1.0]), ("r1", &[2.0])]);
        let err = analyze_paired(&[a, b.clone()], "run", &spec).unwrap_err();
        assert!(
            matches!(err, StatsError::RepeatedUnit { count: 2, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("--per run"), "{err}");
        let c = group("c", &[("r0", &[1.0]), ("r1", &[2.0]), ("r2", &[3.0])]);
        let err = analyze_paired(&[b, c], "run", &spec).unwrap_err();
        assert!(
            matches!(&err, StatsError::UnmatchedUnit { group, unit, .. } if group == "b" && unit == "r2"),
            "{err}"
        );
    }
}
