//! Headless batch experiments: many independent runs per algorithm, aggregated in the paper's
//! terms. Runs are independent and seeded by (seed, run index), so results do not depend on
//! the number of threads or their scheduling; rayon's ordered collect keeps the output order.

pub mod cli;
pub mod output;
pub mod plot;

use crate::attention::AttentionSchedule;
use crate::learner::Algorithm;
use crate::profile::Profile;
use crate::session::{AttentionControl, ConfigError, EpisodeSummary, Session, SessionConfig};
use crate::teacher::Teacher;
use rayon::prelude::*;
use serde::Serialize;

/// What to run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExperimentSpec {
    pub profile: Profile,
    pub algorithms: Vec<Algorithm>,
    pub runs: u32,
    pub episodes: u32,
    pub max_steps: u32,
    pub grid: u16,
    pub seed: u64,
    pub teacher: Teacher,
    pub attention: AttentionSchedule,
}

impl ExperimentSpec {
    /// The paper's experiment under `profile`: AMPS, Best Action and Similarity, 15 runs of 50
    /// episodes of at most 40 steps on 7×7.
    pub fn paper(profile: Profile) -> Self {
        let base = SessionConfig::new(profile, Algorithm::Amps);
        ExperimentSpec {
            algorithms: vec![
                Algorithm::Amps,
                Algorithm::BestAction,
                Algorithm::Similarity,
            ],
            runs: 15,
            episodes: base.episodes,
            max_steps: base.max_steps,
            grid: base.grid,
            seed: base.seed,
            teacher: base.teacher,
            attention: base.attention,
            profile: base.profile,
        }
    }

    /// The session configuration of one run.
    pub fn session(&self, algorithm: Algorithm, run: u32) -> SessionConfig {
        SessionConfig {
            profile: self.profile.clone(),
            algorithm,
            grid: self.grid,
            episodes: self.episodes,
            max_steps: self.max_steps,
            teacher: self.teacher,
            attention: self.attention.clone(),
            attention_control: AttentionControl::Schedule,
            seed: self.seed,
            run: u64::from(run),
        }
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.runs == 0 {
            return Err(ConfigError::Invalid("runs must be at least 1".into()));
        }
        if self.algorithms.is_empty() {
            return Err(ConfigError::Invalid(
                "at least one algorithm is needed".into(),
            ));
        }
        if self.teacher == Teacher::Human {
            return Err(ConfigError::Invalid(
                "the human teacher needs the console (amps-lab teach); experiments use oracle, noisy-oracle or seed-rule".into(),
            ));
        }
        self.session(self.algorithms[0], 0).validate()
    }
}

/// The episodes of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult {
    pub algorithm: Algorithm,
    pub run: u32,
    pub episodes: Vec<EpisodeSummary>,
}

/// Run every (algorithm, run) pair, in parallel on the current rayon pool. `progress` is called
/// once per finished run (from worker threads).
pub fn run_all(
    spec: &ExperimentSpec,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<RunResult>, ConfigError> {
    spec.validate()?;
    let jobs: Vec<(Algorithm, u32)> = spec
        .algorithms
        .iter()
        .flat_map(|&a| (0..spec.runs).map(move |r| (a, r)))
        .collect();
    Ok(jobs
        .into_par_iter()
        .map(|(algorithm, run)| {
            let mut s = Session::new(spec.session(algorithm, run)).expect("validated above");
            s.run_to_end();
            progress();
            RunResult {
                algorithm,
                run,
                episodes: s.summaries().to_vec(),
            }
        })
        .collect())
}

/// Mean and SD (n − 1) of a sample; SD is 0 for fewer than two values.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let ss: f64 = v.iter().map(|x| (x - mean) * (x - mean)).sum();
    (mean, (ss / (n - 1.0)).sqrt())
}

/// One algorithm's results in the paper's terms.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlgorithmSummary {
    pub algorithm: Algorithm,
    pub runs: usize,
    /// Mean score of each run (the statistically proper unit).
    pub per_run_scores: Vec<f64>,
    /// Mean and SD over runs of the per-run mean score.
    pub score_mean: f64,
    pub score_sd: f64,
    /// Score per episode averaged over runs: the paper's curve.
    pub curve: Vec<f64>,
    /// SD over runs of the score per episode.
    pub curve_sd: Vec<f64>,
    /// The paper's "area under the reward curve": mean and SD (n − 1) of `curve`.
    pub auc_mean: f64,
    pub auc_sd: f64,
    /// Mean return per episode over all runs and episodes.
    pub return_mean: f64,
    /// Share of episodes that reached the goal.
    pub reached_share: f64,
}

/// Aggregate the runs of each algorithm, in the order of `algorithms`.
pub fn summarise(algorithms: &[Algorithm], results: &[RunResult]) -> Vec<AlgorithmSummary> {
    algorithms
        .iter()
        .map(|&algorithm| {
            let runs: Vec<&RunResult> = results
                .iter()
                .filter(|r| r.algorithm == algorithm)
                .collect();
            let episodes = runs.first().map_or(0, |r| r.episodes.len());
            let per_run_scores: Vec<f64> = runs
                .iter()
                .map(|r| {
                    r.episodes.iter().map(|e| f64::from(e.score)).sum::<f64>()
                        / r.episodes.len() as f64
                })
                .collect();
            let (score_mean, score_sd) = mean_sd(&per_run_scores);
            let (curve, curve_sd): (Vec<f64>, Vec<f64>) = (0..episodes)
                .map(|e| {
                    mean_sd(
                        &runs
                            .iter()
                            .map(|r| f64::from(r.episodes[e].score))
                            .collect::<Vec<_>>(),
                    )
                })
                .unzip();
            let (auc_mean, auc_sd) = mean_sd(&curve);
            let all = runs.iter().flat_map(|r| r.episodes.iter());
            let total = (runs.len() * episodes).max(1) as f64;
            let (ret, reached) = all.fold((0.0, 0usize), |(s, n), e| {
                (s + e.ret, n + usize::from(e.reached))
            });
            AlgorithmSummary {
                algorithm,
                runs: runs.len(),
                per_run_scores,
                score_mean,
                score_sd,
                curve,
                curve_sd,
                auc_mean,
                auc_sd,
                return_mean: ret / total,
                reached_share: reached as f64 / total,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::ProfileName;

    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        let spec = ExperimentSpec {
            runs: 6,
            ..ExperimentSpec::paper(Profile::paper())
        };
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        let one = pool(1).install(|| run_all(&spec, &|| {})).unwrap();
        let three = pool(3).install(|| run_all(&spec, &|| {})).unwrap();
        assert_eq!(one, three);
        assert_eq!(one.len(), 18);
        assert_eq!(
            (one[0].algorithm, one[0].run, one[17].algorithm),
            (Algorithm::Amps, 0, Algorithm::Similarity)
        );
    }

    #[test]
    fn the_summary_uses_the_papers_aggregation() {
        let spec = ExperimentSpec {
            runs: 4,
            ..ExperimentSpec::paper(ProfileName::SeedCode.profile())
        };
        let results = run_all(&spec, &|| {}).unwrap();
        let s = summarise(&spec.algorithms, &results);
        assert_eq!(s.len(), 3);
        for a in &s {
            assert_eq!(a.curve.len(), 50);
            // Both aggregations average the same numbers.
            assert!((a.auc_mean - a.score_mean).abs() < 1e-9);
        }
    }

    #[test]
    fn invalid_specs_are_refused() {
        let spec = ExperimentSpec {
            runs: 0,
            ..ExperimentSpec::paper(Profile::paper())
        };
        assert!(run_all(&spec, &|| {}).is_err());
        let spec = ExperimentSpec {
            teacher: Teacher::Human,
            ..ExperimentSpec::paper(Profile::paper())
        };
        assert!(run_all(&spec, &|| {}).is_err());
    }
}
