//! What an experiment writes: `curves.csv` (long form), `summary.json`, and the text table.
//! Nothing here depends on the thread count or the clock, so equal inputs give equal bytes.

use super::{AlgorithmSummary, ExperimentSpec, RunResult};
use crate::learner::Algorithm;
use crate::stats::{Analysis, Group, analyze};
use serde::Serialize;
use std::fmt::Write as _;
use std::io::{self, Write};

/// One row of `curves.csv`; the field order is the column order.
#[derive(Debug, Serialize)]
struct CurveRow<'a> {
    variant: &'a str,
    algorithm: Algorithm,
    run: u32,
    episode: u32,
    attended: bool,
    attended_steps: u32,
    steps: u32,
    reached: bool,
    #[serde(rename = "return")]
    ret: f64,
    score: u32,
    labels: u32,
    boosts: u32,
    boosts_changed_choice: u32,
    revived: u32,
    unattended_empty_good: u32,
    labels_oracle: u32,
    labels_noisy_oracle: u32,
    labels_seed_rule: u32,
    labels_key: u32,
}

/// Write `curves.csv`: one row per (algorithm, run, episode), runs and episodes 0-based,
/// `variant` the profile's name; the per-episode diagnostics after the paper's columns.
pub fn write_curves(out: impl Write, variant: &str, results: &[RunResult]) -> io::Result<()> {
    // One buffer, the writer's own, large enough that a row never waits on a write call.
    let mut w = csv::WriterBuilder::new()
        .buffer_capacity(1 << 16)
        .from_writer(out);
    for r in results {
        for (e, d) in r.episodes.iter().zip(&r.diagnostics) {
            w.serialize(CurveRow {
                variant,
                algorithm: r.algorithm,
                run: r.run,
                episode: e.episode,
                attended: e.attended,
                attended_steps: e.attended_steps,
                steps: e.steps,
                reached: e.reached,
                ret: e.ret,
                score: e.score,
                labels: e.labels,
                boosts: d.boosts,
                boosts_changed_choice: d.boosts_changed_choice,
                revived: d.revived,
                unattended_empty_good: d.unattended_empty_good,
                labels_oracle: d.labels_oracle,
                labels_noisy_oracle: d.labels_noisy_oracle,
                labels_seed_rule: d.labels_seed_rule,
                labels_key: d.labels_key,
            })
            .map_err(io::Error::other)?;
        }
    }
    w.flush()
}

/// Statistics on per-run means and on the paper's aggregation; a test that cannot run is
/// explained in `notes` rather than failing the experiment.
pub fn statistics(summaries: &[AlgorithmSummary]) -> Statistics {
    let mut notes = Vec::new();
    let mut run = |what: &str, groups: Vec<Group>| match analyze(&groups) {
        Ok(a) => Some(a),
        Err(e) => {
            notes.push(format!("{what}: {e}"));
            None
        }
    };
    let per_run = run(
        "per-run scores",
        summaries
            .iter()
            .map(|s| Group::new(s.algorithm.title(), s.per_run_scores.clone()))
            .collect(),
    );
    let paper_aggregation = run(
        "paper aggregation",
        summaries
            .iter()
            .map(|s| Group::new(s.algorithm.title(), s.curve.clone()))
            .collect(),
    );
    Statistics {
        per_run,
        paper_aggregation,
        notes,
    }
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
    let b = &spec.base;
    let _ = writeln!(
        s,
        "profile {} · teacher {} ({}) · attention {} · {} runs × {} episodes × ≤{} steps · {}×{} grid{} · seed {}",
        b.profile.name,
        b.teacher,
        b.profile.label_timing,
        b.attention,
        spec.runs,
        b.episodes,
        b.max_steps,
        b.grid,
        b.grid,
        if b.profile.wall_bumps {
            " with wall bumps"
        } else {
            ""
        },
        b.seed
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
    use crate::session::{EpisodeDiagnostics, EpisodeSummary};

    #[test]
    fn curves_have_one_row_per_episode_with_the_variant_and_the_diagnostics() {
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
        let d = EpisodeDiagnostics {
            boosts: 5,
            boosts_changed_choice: 2,
            revived: 1,
            unattended_empty_good: 4,
            labels_oracle: 14,
            ..EpisodeDiagnostics::default()
        };
        let results = vec![RunResult {
            algorithm: Algorithm::BestAction,
            run: 2,
            episodes: vec![e],
            diagnostics: vec![d],
        }];
        let mut buf = Vec::new();
        write_curves(&mut buf, "lab, \"v2\"", &results).unwrap();
        assert_eq!(
            String::from_utf8(buf).unwrap(),
            "variant,algorithm,run,episode,attended,attended_steps,steps,reached,return,score,labels,\
             boosts,boosts_changed_choice,revived,unattended_empty_good,\
             labels_oracle,labels_noisy_oracle,labels_seed_rule,labels_key\n\
             \"lab, \"\"v2\"\"\",best-action,2,0,true,14,14,true,-3.0,26,14,5,2,1,4,14,0,0,0\n"
        );
    }
}
