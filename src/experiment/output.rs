//! What an experiment writes: `curves.csv` (long form), `summary.json`, and the text table.
//! Nothing here depends on the thread count or the clock, so equal inputs give equal bytes.

use super::{AlgorithmSummary, ExperimentSpec, RunResult};
use crate::stats::Analysis;
use serde::Serialize;
use std::fmt::Write as _;
use std::io::{self, Write};

/// The header of `curves.csv`.
pub const CURVES_HEADER: &str =
    "algorithm,run,episode,attended,attended_steps,steps,reached,return,score,labels";

/// Write `curves.csv`: one row per (algorithm, run, episode); episodes and runs are 0-based.
pub fn write_curves(out: &mut impl Write, results: &[RunResult]) -> io::Result<()> {
    writeln!(out, "{CURVES_HEADER}")?;
    for r in results {
        for e in &r.episodes {
            writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{}",
                r.algorithm,
                r.run,
                e.episode,
                e.attended,
                e.attended_steps,
                e.steps,
                e.reached,
                e.ret,
                e.score,
                e.labels
            )?;
        }
    }
    Ok(())
}

/// Statistics on both units of analysis.
#[derive(Debug, Clone, Serialize)]
pub struct Statistics {
    /// On the per-run mean scores (n = runs per algorithm): the statistically proper unit.
    pub per_run: Option<Analysis>,
    /// On the run-averaged score per episode (n = episodes), as the paper's R script did.
    pub paper_aggregation: Option<Analysis>,
    /// Why a test could not be run (fewer than two algorithms, too few runs, no variance).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary<'a> {
    pub program: &'static str,
    pub version: &'static str,
    pub parameters: &'a ExperimentSpec,
    pub table: Vec<TableRow>,
    pub statistics: &'a Statistics,
}

/// One algorithm's line of the table.
#[derive(Debug, Clone, Serialize)]
pub struct TableRow {
    pub algorithm: String,
    pub runs: usize,
    pub score_per_run_mean: f64,
    pub score_per_run_sd: f64,
    pub auc_mean: f64,
    pub auc_sd: f64,
    pub return_mean: f64,
    pub reached_share: f64,
    pub curve: Vec<f64>,
}

pub fn table(summaries: &[AlgorithmSummary]) -> Vec<TableRow> {
    summaries
        .iter()
        .map(|s| TableRow {
            algorithm: s.algorithm.to_string(),
            runs: s.runs,
            score_per_run_mean: s.score_mean,
            score_per_run_sd: s.score_sd,
            auc_mean: s.auc_mean,
            auc_sd: s.auc_sd,
            return_mean: s.return_mean,
            reached_share: s.reached_share,
            curve: s.curve.clone(),
        })
        .collect()
}

/// The table printed to stdout, in the paper's terms.
pub fn render_table(spec: &ExperimentSpec, summaries: &[AlgorithmSummary]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "profile {} · teacher {} · attention {} · {} runs × {} episodes × ≤{} steps · {}×{} grid · seed {}",
        spec.profile.name,
        spec.teacher,
        spec.attention,
        spec.runs,
        spec.episodes,
        spec.max_steps,
        spec.grid,
        spec.grid,
        spec.seed
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:<16} {:>5}  {:>20}  {:>20}  {:>11}  {:>8}",
        "algorithm", "runs", "score per run M (SD)", "paper AUC M (SD)", "mean return", "reached"
    );
    for a in summaries {
        let _ = writeln!(
            s,
            "{:<16} {:>5}  {:>20}  {:>20}  {:>11.3}  {:>7.1}%",
            a.algorithm.title(),
            a.runs,
            format!("{:.4} ({:.4})", a.score_mean, a.score_sd),
            format!("{:.4} ({:.4})", a.auc_mean, a.auc_sd),
            a.return_mean,
            100.0 * a.reached_share
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learner::Algorithm;
    use crate::session::EpisodeSummary;

    #[test]
    fn curves_have_one_row_per_episode() {
        let e = EpisodeSummary {
            episode: 0,
            attended: true,
            attended_steps: 14,
            steps: 14,
            reached: true,
            ret: -3.0,
            score: 26,
            labels: 14,
        };
        let results = vec![RunResult {
            algorithm: Algorithm::BestAction,
            run: 2,
            episodes: vec![e],
        }];
        let mut buf = Vec::new();
        write_curves(&mut buf, &results).unwrap();
        assert_eq!(
            String::from_utf8(buf).unwrap(),
            format!("{CURVES_HEADER}\nbest-action,2,0,true,14,14,true,-3,26,14\n")
        );
    }
}
