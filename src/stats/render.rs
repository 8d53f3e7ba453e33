//! The text report of an [`Analysis`], as `stats` and `experiment` print it.

use super::{Analysis, CONFIDENCE, Comparison};
use std::fmt;

impl fmt::Display for Analysis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name_width = self
            .groups
            .iter()
            .map(|g| g.name.chars().count())
            .chain(std::iter::once("Group".len()))
            .max()
            .unwrap_or(0);
        writeln!(f, "Groups")?;
        writeln!(
            f,
            "  {:<name_width$}  {:>6}  {:>12}  {:>12}",
            "Group", "n", "Mean", "SD"
        )?;
        for g in &self.groups {
            writeln!(
                f,
                "  {:<name_width$}  {:>6}  {:>12}  {:>12}",
                g.name,
                g.n,
                number(g.mean),
                number(g.sd)
            )?;
        }
        writeln!(f)?;
        let a = &self.anova;
        let w = &self.welch;
        let levene = match &self.levene {
            Some(l) => (
                format!("W({}, {}) = {}", l.df1, l.df2, stat(l.w)),
                Some(l.p),
            ),
            None => (
                "undefined (no spread in the deviations from the medians)".to_owned(),
                None,
            ),
        };
        let lines = [
            (
                "One-way ANOVA",
                format!("F({}, {}) = {}", a.df_between, a.df_within, stat(a.f)),
                Some(a.p),
            ),
            (
                "Welch's ANOVA",
                format!("F({}, {:.2}) = {}", w.df1, w.df2, stat(w.f)),
                Some(w.p),
            ),
            ("Levene (median)", levene.0, levene.1),
        ];
        let stat_width = lines
            .iter()
            .filter(|l| l.2.is_some())
            .map(|l| l.1.len())
            .max()
            .unwrap_or(0);
        for (label, statistic, p) in &lines {
            match p {
                Some(p) => writeln!(
                    f,
                    "{label:<15}  {statistic:<stat_width$}  p = {}",
                    pvalue(*p)
                )?,
                None => writeln!(f, "{label:<15}  {statistic}")?,
            }
        }
        let level = (CONFIDENCE * 100.0).round();
        writeln!(f)?;
        writeln!(
            f,
            "Tukey HSD (equal variances), {level}% family-wise intervals"
        )?;
        comparisons(f, &self.tukey)?;
        writeln!(f)?;
        writeln!(
            f,
            "Games–Howell (unequal variances), {level}% family-wise intervals"
        )?;
        comparisons(f, &self.games_howell)
    }
}

fn comparisons(f: &mut fmt::Formatter<'_>, rows: &[Comparison]) -> fmt::Result {
    let labels: Vec<String> = rows.iter().map(|c| format!("{} - {}", c.b, c.a)).collect();
    let width = labels
        .iter()
        .map(|l| l.chars().count())
        .chain(std::iter::once("Comparison".len()))
        .max()
        .unwrap_or(0);
    writeln!(
        f,
        "  {:<width$}  {:>12}  {:>12}  {:>12}  {:>10}",
        "Comparison", "Diff", "Lower", "Upper", "p"
    )?;
    for (label, c) in labels.iter().zip(rows) {
        writeln!(
            f,
            "  {label:<width$}  {:>12}  {:>12}  {:>12}  {:>10}",
            number(c.diff),
            number(c.lower),
            number(c.upper),
            pvalue(c.p)
        )?;
    }
    Ok(())
}

/// Four decimals in the everyday range, scientific outside it.
fn number(x: f64) -> String {
    if x == 0.0 || (1e-3..1e7).contains(&x.abs()) {
        format!("{x:.4}")
    } else {
        format!("{x:.4e}")
    }
}

/// Test statistics to five significant digits.
fn stat(x: f64) -> String {
    if (1e-3..1e7).contains(&x.abs()) {
        let decimals = (4 - x.abs().log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.4e}")
    }
}

/// p-values: four decimals, or three significant digits once they are small.
fn pvalue(p: f64) -> String {
    if p >= 1e-4 {
        format!("{p:.4}")
    } else {
        format!("{p:.3e}")
    }
}
