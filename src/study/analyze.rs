//! `study analyze`: every participant's folder checked against its manifest, each condition's
//! measures per participant, and the within-subject tests across participants — by condition,
//! and by position (the order effect) beside it.

use super::Protocol;
use super::folder::{
    DISTRACTOR, FolderError, MANIFEST, Manifest, PREFERENCE, PROTOCOL_COPY, QUESTIONNAIRE, read,
};
use super::simulate::SimulateError;
use crate::experiment::plot::{Cell, FigureError, Interaction, Trace, t_half_width};
use crate::record::Event;
use crate::record::reader::SessionReader;
use crate::rng::{Stream, StreamRng};
use crate::session::Input;
use crate::stats::{
    Bootstrap, Friedman, PairedRow, RepeatedAnova, UnitGroup, analyze_paired, friedman,
    repeated_anova,
};
use crate::teacher::LabelSource;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Why a study folder cannot be analysed.
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    #[error(transparent)]
    Folder(#[from] FolderError),
    #[error(transparent)]
    Simulate(#[from] SimulateError),
    #[error("{}: {message}", .path.display())]
    Invalid { path: PathBuf, message: String },
    #[error("{} holds no participant's folder (a folder with a {MANIFEST})", .0.display())]
    Empty(PathBuf),
}

fn invalid(path: &Path, message: impl Into<String>) -> AnalyzeError {
    AnalyzeError::Invalid {
        path: path.into(),
        message: message.into(),
    }
}

/// One participant's measures: `values[measure][condition]`, `None` where there is nothing to
/// measure (no label, so no reaction time), and the position each condition was run in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParticipantMeasures {
    pub participant: String,
    /// 1-based position of each condition, in the protocol's order of conditions.
    pub positions: Vec<usize>,
    pub values: Vec<Vec<Option<f64>>>,
}

/// What one session tells about its condition.
struct SessionMeasures {
    score: f64,
    goal_rate: f64,
    labels: f64,
    reaction_ms: Option<f64>,
}

fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| values.iter().sum::<f64>() / values.len() as f64)
}

/// Read one session: it must verify (the learner reproduces every recorded step), then its
/// episodes and its key labels' reaction times (press time − the labelled step's onset).
fn read_session(path: &Path) -> Result<SessionMeasures, AnalyzeError> {
    crate::record::verify::verify(path).map_err(|e| invalid(path, e.to_string()))?;
    let mut reader = SessionReader::open(path).map_err(|e| invalid(path, e.to_string()))?;
    let mut starts = Vec::new();
    let (mut scores, mut reached, mut labels) = (Vec::new(), 0usize, 0u64);
    let mut reactions = Vec::new();
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| invalid(path, e.to_string()))?.1 {
            Event::Step(out) => {
                starts.push(out.time.map(|t| t.start));
                if let Some(end) = out.episode_end {
                    scores.push(f64::from(end.score));
                    reached += usize::from(end.reached);
                    labels += u64::from(end.labels);
                }
            }
            Event::Input(applied) => {
                if let (Input::Label { source, .. }, Some(target), Some(pressed)) =
                    (applied.input, applied.target, applied.pressed)
                    && source == LabelSource::Key
                    && let Some(Some(start)) = starts.get(target.index as usize)
                {
                    reactions.push(pressed.saturating_sub(*start) as f64);
                }
            }
            _ => {}
        }
    }
    let episodes = scores.len();
    if episodes == 0 {
        return Err(invalid(path, "the session finished no episode"));
    }
    Ok(SessionMeasures {
        score: mean(&scores).expect("episodes > 0"),
        goal_rate: reached as f64 / episodes as f64,
        labels: labels as f64 / episodes as f64,
        reaction_ms: mean(&reactions),
    })
}

/// The rows of a CSV file of the folder, by its header's column names.
fn csv_rows(path: &Path, columns: &[&str]) -> Result<Vec<Vec<String>>, AnalyzeError> {
    let bytes = read(path)?;
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let header = reader
        .headers()
        .map_err(|e| invalid(path, e.to_string()))?
        .clone();
    let at: Vec<usize> = columns
        .iter()
        .map(|c| {
            header
                .iter()
                .position(|h| h == *c)
                .ok_or_else(|| invalid(path, format!("no column \"{c}\"")))
        })
        .collect::<Result<_, _>>()?;
    reader
        .records()
        .map(|r| {
            let r = r.map_err(|e| invalid(path, e.to_string()))?;
            Ok(at
                .iter()
                .map(|&i| r.get(i).unwrap_or("").to_owned())
                .collect())
        })
        .collect()
}

fn number(path: &Path, text: &str, what: &str) -> Result<f64, AnalyzeError> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| invalid(path, format!("{what} \"{text}\" is not a number")))
}

/// The measures, in the order of the tables: each a name and what it is.
pub fn measure_names(protocol: &Protocol) -> Vec<(String, String)> {
    let mut names: Vec<(String, String)> = [
        (
            "score",
            "mean score per episode (max steps − steps; 0 on a timeout)",
        ),
        ("goal-rate", "share of episodes that reached the goal"),
        ("labels", "key labels per episode"),
        (
            "reaction-ms",
            "mean time from a labelled step's onset to its key press, ms",
        ),
        (
            "lapse-ms",
            "mean time a distractor task was on screen (attention off), ms",
        ),
        (
            "distractor-accuracy",
            "share of distractor tasks answered right",
        ),
    ]
    .iter()
    .map(|(n, d)| ((*n).to_owned(), (*d).to_owned()))
    .collect();
    for q in &protocol.questions {
        names.push((
            format!("q:{}", q.id),
            format!("{} (1–{})", q.text.trim(), q.points),
        ));
    }
    names.push((
        "preference-rank".to_owned(),
        "rank in the final preference, 1 = liked best".to_owned(),
    ));
    names
}

/// Read and check participant folder `dir` against `protocol`.
fn read_participant(
    dir: &Path,
    manifest: &Manifest,
    protocol: &Protocol,
) -> Result<ParticipantMeasures, AnalyzeError> {
    let k = protocol.conditions.len();
    let index_of = |id: &str, path: &Path| {
        protocol
            .conditions
            .iter()
            .position(|c| c.id == id)
            .ok_or_else(|| invalid(path, format!("condition \"{id}\" is not in the protocol")))
    };
    let manifest_path = dir.join(MANIFEST);
    let mut positions = vec![0; k];
    let mut sessions: Vec<Option<SessionMeasures>> = (0..k).map(|_| None).collect();
    for c in &manifest.conditions {
        let i = index_of(&c.condition, &manifest_path)?;
        if positions[i] != 0 {
            return Err(invalid(
                &manifest_path,
                format!("condition \"{}\" was run twice", c.condition),
            ));
        }
        positions[i] = c.position;
        let path = dir.join(&c.session);
        if c.skipped {
            // Checked, but what it measures is the part of a condition, not the condition.
            crate::record::verify::verify(&path).map_err(|e| invalid(&path, e.to_string()))?;
        } else {
            sessions[i] = Some(read_session(&path)?);
        }
    }
    let skipped: Vec<bool> = (0..k).map(|i| sessions[i].is_none()).collect();
    if let Some(i) = positions.iter().position(|&p| p == 0) {
        return Err(invalid(
            &manifest_path,
            format!("condition \"{}\" was not run", protocol.conditions[i].id),
        ));
    }
    let names = measure_names(protocol);
    let mut values = vec![vec![None; k]; names.len()];
    for (i, s) in sessions.iter().enumerate() {
        let Some(s) = s else { continue };
        values[0][i] = Some(s.score);
        values[1][i] = Some(s.goal_rate);
        values[2][i] = Some(s.labels);
        values[3][i] = s.reaction_ms;
    }
    let path = dir.join(DISTRACTOR);
    let mut lapses = vec![Vec::new(); k];
    let mut right = vec![Vec::new(); k];
    for row in csv_rows(
        &path,
        &["condition", "shown_ms", "answered_ms", "expected", "answer"],
    )? {
        let i = index_of(&row[0], &path)?;
        let shown = number(&path, &row[1], "shown_ms")?;
        let answered = number(&path, &row[2], "answered_ms")?;
        lapses[i].push(answered - shown);
        right[i].push(f64::from(u8::from(row[3].trim() == row[4].trim())));
    }
    for i in (0..k).filter(|&i| !skipped[i]) {
        values[4][i] = mean(&lapses[i]);
        values[5][i] = mean(&right[i]);
    }
    let listed = |name: &str| manifest.files.iter().any(|f| f.name == name);
    if listed(QUESTIONNAIRE) {
        let path = dir.join(QUESTIONNAIRE);
        for row in csv_rows(&path, &["condition", "question", "answer"])? {
            let i = index_of(&row[0], &path)?;
            let q = protocol
                .questions
                .iter()
                .position(|q| q.id == row[1])
                .ok_or_else(|| {
                    invalid(
                        &path,
                        format!("question \"{}\" is not in the protocol", row[1]),
                    )
                })?;
            let answer = number(&path, &row[2], "answer")?;
            let points = f64::from(protocol.questions[q].points);
            if !(1.0..=points).contains(&answer) {
                return Err(invalid(
                    &path,
                    format!("answer {answer} to \"{}\" is outside 1–{points}", row[1]),
                ));
            }
            values[6 + q][i] = Some(answer);
        }
    }
    if listed(PREFERENCE) {
        let path = dir.join(PREFERENCE);
        let rank = names.len() - 1;
        for row in csv_rows(&path, &["rank", "condition"])? {
            let i = index_of(&row[1], &path)?;
            values[rank][i] = Some(number(&path, &row[0], "rank")?);
        }
    }
    Ok(ParticipantMeasures {
        participant: manifest.participant.clone(),
        positions,
        values,
    })
}

/// One level of a factor (a condition, or a position) over the participants.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Level {
    pub level: String,
    pub n: usize,
    pub mean: Option<f64>,
    pub sd: Option<f64>,
}

/// The within-subject tests of one measure across the levels of one factor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FactorTests {
    /// `condition` or `position`.
    pub factor: String,
    pub levels: Vec<Level>,
    pub rm_anova: Option<RepeatedAnova>,
    pub friedman: Option<Friedman>,
    /// Every pair of levels: paired t and Wilcoxon, each Holm-adjusted across the pairs.
    pub pairs: Vec<PairedRow>,
    /// Why a test is missing, if one is.
    pub notes: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasureAnalysis {
    pub measure: String,
    pub description: String,
    pub by_condition: FactorTests,
    pub by_position: FactorTests,
}

/// The whole analysis (`analysis.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyAnalysis {
    pub study: String,
    pub protocol_sha256: String,
    pub conditions: Vec<String>,
    pub participants: Vec<ParticipantMeasures>,
    /// Participants whose sessions were simulated.
    pub simulated: usize,
    pub measures: Vec<MeasureAnalysis>,
}

/// The tests of `table[participant][level]` (a row with a missing value leaves the tests out).
fn factor_tests(
    factor: &str,
    level_names: &[String],
    participants: &[String],
    table: &[Vec<Option<f64>>],
) -> FactorTests {
    let k = level_names.len();
    let levels = (0..k)
        .map(|j| {
            let v: Vec<f64> = table.iter().filter_map(|r| r[j]).collect();
            let m = mean(&v);
            let sd = m.filter(|_| v.len() > 1).map(|m| {
                (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
            });
            Level {
                level: level_names[j].clone(),
                n: v.len(),
                mean: m,
                sd,
            }
        })
        .collect();
    let mut tests = FactorTests {
        factor: factor.to_owned(),
        levels,
        rm_anova: None,
        friedman: None,
        pairs: Vec::new(),
        notes: Vec::new(),
    };
    let missing: Vec<&str> = participants
        .iter()
        .zip(table)
        .filter(|(_, r)| r.iter().any(Option::is_none))
        .map(|(p, _)| p.as_str())
        .collect();
    if !missing.is_empty() {
        tests.notes.push(format!(
            "no tests: {} {} no value under every {factor}",
            missing.join(", "),
            if missing.len() == 1 { "has" } else { "have" }
        ));
        return tests;
    }
    let rows: Vec<Vec<f64>> = table
        .iter()
        .map(|r| r.iter().map(|v| v.expect("checked")).collect())
        .collect();
    match repeated_anova(&rows) {
        Ok(a) => tests.rm_anova = Some(a),
        Err(e) => tests.notes.push(format!("no repeated-measures ANOVA: {e}")),
    }
    match friedman(&rows) {
        Ok(f) => tests.friedman = Some(f),
        Err(e) => tests.notes.push(format!("no Friedman test: {e}")),
    }
    let groups: Vec<UnitGroup> = (0..k)
        .map(|j| UnitGroup {
            name: level_names[j].clone(),
            units: participants
                .iter()
                .zip(&rows)
                .map(|(p, r)| (p.clone(), vec![r[j]]))
                .collect(),
        })
        .collect();
    match analyze_paired(&groups, "participant", &Bootstrap::default()) {
        Ok(p) => tests.pairs = p.pairs,
        Err(e) => tests.notes.push(format!("no pairwise tests: {e}")),
    }
    tests
}

/// Check every participant's folder in `dir` and analyse the study.
pub fn analyze(dir: &Path) -> Result<StudyAnalysis, AnalyzeError> {
    let entries = std::fs::read_dir(dir).map_err(|source| FolderError::Io {
        path: dir.into(),
        source,
    })?;
    let mut folders: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.is_dir() && p.join(MANIFEST).exists())
        .collect();
    // Pseudonyms sort as their numbers do only with the same width: sort by the manifest.
    folders.sort();
    if folders.is_empty() {
        return Err(AnalyzeError::Empty(dir.into()));
    }
    let manifests: Vec<Manifest> = folders
        .iter()
        .map(|f| Manifest::read_checked(f))
        .collect::<Result<_, _>>()?;
    let reference = &manifests[0];
    let reference_path = folders[0].join(PROTOCOL_COPY);
    for (folder, m) in folders.iter().zip(&manifests).skip(1) {
        if m.protocol_sha256 != reference.protocol_sha256 {
            return Err(FolderError::OtherProtocol {
                path: folder.join(PROTOCOL_COPY),
                reference: reference_path.display().to_string(),
                found: m.protocol_sha256.clone(),
                expected: reference.protocol_sha256.clone(),
            }
            .into());
        }
    }
    let text = String::from_utf8(read(&reference_path)?)
        .map_err(|_| invalid(&reference_path, "it is not UTF-8 text"))?;
    let protocol = Protocol::parse(&text, &reference_path)
        .map_err(|e| invalid(&reference_path, e.to_string()))?;
    let mut order: Vec<(u32, usize)> = manifests
        .iter()
        .enumerate()
        .map(|(i, m)| (m.number, i))
        .collect();
    order.sort_unstable();
    if let Some(w) = order.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(invalid(
            &folders[w[1].1].join(MANIFEST),
            format!(
                "participant number {} is also {}'s",
                w[1].0,
                folders[w[0].1].display()
            ),
        ));
    }
    let participants: Vec<ParticipantMeasures> = order
        .iter()
        .map(|&(_, i)| read_participant(&folders[i], &manifests[i], &protocol))
        .collect::<Result<_, _>>()?;
    let ids: Vec<String> = participants.iter().map(|p| p.participant.clone()).collect();
    let conditions: Vec<String> = protocol.conditions.iter().map(|c| c.id.clone()).collect();
    let k = conditions.len();
    let positions: Vec<String> = (1..=k).map(|p| format!("position {p}")).collect();
    let measures = measure_names(&protocol)
        .into_iter()
        .enumerate()
        .map(|(m, (measure, description))| {
            let by_condition: Vec<Vec<Option<f64>>> =
                participants.iter().map(|p| p.values[m].clone()).collect();
            let by_position: Vec<Vec<Option<f64>>> = participants
                .iter()
                .map(|p| {
                    let mut row = vec![None; k];
                    for (c, &position) in p.positions.iter().enumerate() {
                        row[position - 1] = p.values[m][c];
                    }
                    row
                })
                .collect();
            MeasureAnalysis {
                measure,
                description,
                by_condition: factor_tests("condition", &conditions, &ids, &by_condition),
                by_position: factor_tests("position", &positions, &ids, &by_position),
            }
        })
        .collect();
    Ok(StudyAnalysis {
        study: protocol.name.clone(),
        protocol_sha256: reference.protocol_sha256.clone(),
        conditions,
        simulated: manifests.iter().filter(|m| m.simulated.is_some()).count(),
        participants,
        measures,
    })
}

/// A number for a CSV cell: shortest round-trip form, empty when absent.
fn cell(v: Option<f64>) -> String {
    v.map_or_else(String::new, |v| v.to_string())
}

impl StudyAnalysis {
    /// `participants.csv`: one row per participant, condition and measure.
    pub fn participants_csv(&self) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(["participant", "condition", "position", "measure", "value"])
            .expect("writes to memory");
        for p in &self.participants {
            for (c, condition) in self.conditions.iter().enumerate() {
                for (m, measure) in self.measures.iter().enumerate() {
                    w.write_record([
                        &p.participant,
                        condition,
                        &p.positions[c].to_string(),
                        &measure.measure,
                        &cell(p.values[m][c]),
                    ])
                    .expect("writes to memory");
                }
            }
        }
        w.into_inner().expect("writes to memory")
    }

    fn factors(&self) -> impl Iterator<Item = (&MeasureAnalysis, &FactorTests)> {
        self.measures
            .iter()
            .flat_map(|m| [(m, &m.by_condition), (m, &m.by_position)])
    }

    /// `levels.csv`: each measure's mean and SD per condition and per position.
    pub fn levels_csv(&self) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(["measure", "factor", "level", "n", "mean", "sd"])
            .expect("writes to memory");
        for (m, f) in self.factors() {
            for l in &f.levels {
                w.write_record([
                    &m.measure,
                    &f.factor,
                    &l.level,
                    &l.n.to_string(),
                    &cell(l.mean),
                    &cell(l.sd),
                ])
                .expect("writes to memory");
            }
        }
        w.into_inner().expect("writes to memory")
    }

    /// `tests.csv`: the repeated-measures ANOVA and the Friedman test of each measure, by
    /// condition and by position.
    pub fn tests_csv(&self) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "measure",
            "factor",
            "test",
            "n",
            "statistic",
            "df1",
            "df2",
            "p",
            "gg_epsilon",
            "gg_df1",
            "gg_df2",
            "gg_p",
            "generalized_eta_squared",
            "note",
        ])
        .expect("writes to memory");
        for (m, f) in self.factors() {
            let a = f.rm_anova.as_ref();
            let r = f.friedman.as_ref();
            let note = f.notes.join("; ");
            let rows: [[String; 12]; 2] = [
                [
                    "rm-anova".into(),
                    a.map_or_else(String::new, |a| a.n.to_string()),
                    cell(a.map(|a| a.f)),
                    cell(a.map(|a| a.df1)),
                    cell(a.map(|a| a.df2)),
                    cell(a.map(|a| a.p)),
                    cell(a.map(|a| a.epsilon)),
                    cell(a.map(|a| a.gg_df1)),
                    cell(a.map(|a| a.gg_df2)),
                    cell(a.map(|a| a.gg_p)),
                    cell(a.map(|a| a.generalized_eta_squared)),
                    note.clone(),
                ],
                [
                    "friedman".into(),
                    r.map_or_else(String::new, |r| r.n.to_string()),
                    cell(r.map(|r| r.chi_squared)),
                    cell(r.map(|r| r.df)),
                    String::new(),
                    cell(r.map(|r| r.p)),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    note,
                ],
            ];
            for row in rows {
                let mut record = vec![m.measure.clone(), f.factor.clone()];
                record.extend(row);
                w.write_record(&record).expect("writes to memory");
            }
        }
        w.into_inner().expect("writes to memory")
    }

    /// `pairs.csv`: every pair of conditions (and of positions), paired t and Wilcoxon, each
    /// with Holm's adjustment across the pairs of its measure and factor.
    pub fn pairs_csv(&self) -> Vec<u8> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "measure",
            "factor",
            "a",
            "b",
            "n",
            "mean_diff",
            "t",
            "t_p",
            "t_p_holm",
            "wilcoxon_w",
            "wilcoxon_p",
            "wilcoxon_p_holm",
            "d_z",
        ])
        .expect("writes to memory");
        for (m, f) in self.factors() {
            for p in &f.pairs {
                let c = &p.comparison;
                w.write_record([
                    &m.measure,
                    &f.factor,
                    &p.a,
                    &p.b,
                    &c.n.to_string(),
                    &c.mean_diff.to_string(),
                    &c.t.to_string(),
                    &c.t_p.to_string(),
                    &p.t_p_holm.to_string(),
                    &cell(c.wilcoxon_w),
                    &cell(c.wilcoxon_p),
                    &cell(p.wilcoxon_p_holm),
                    &c.d_z.to_string(),
                ])
                .expect("writes to memory");
            }
        }
        w.into_inner().expect("writes to memory")
    }

    /// `analysis.json`.
    pub fn json(&self) -> Vec<u8> {
        let mut text = serde_json::to_vec_pretty(self).expect("an analysis serializes");
        text.push(b'\n');
        text
    }

    /// The power a study of as many participants as these can expect, per measure, by
    /// resampling them: `draws` samples of the same number of participants, drawn with
    /// replacement from those with a value under every condition, each tested by the
    /// Greenhouse–Geisser corrected RM-ANOVA across conditions; the share with p < `alpha`
    /// (a sample the test cannot be computed for counts as not significant). `None` for a
    /// measure fewer than two participants have. Each measure draws from its own stream.
    pub fn resampled_power(&self, draws: u32, alpha: f64, seed: u64) -> Vec<Option<f64>> {
        (0..self.measures.len())
            .map(|m| {
                let rows: Vec<Vec<f64>> = self
                    .participants
                    .iter()
                    .filter_map(|p| p.values[m].iter().copied().collect::<Option<Vec<f64>>>())
                    .collect();
                if rows.len() < 2 || draws == 0 {
                    return None;
                }
                let n = u32::try_from(rows.len()).expect("participants fit in u32");
                let mut rng = StreamRng::new(seed, m as u64, Stream::Bootstrap);
                let significant = (0..draws)
                    .filter(|_| {
                        let sample: Vec<Vec<f64>> = (0..n)
                            .map(|_| rows[rng.below(n) as usize].clone())
                            .collect();
                        repeated_anova(&sample).is_ok_and(|a| a.gg_p < alpha)
                    })
                    .count();
                Some(significant as f64 / f64::from(draws))
            })
            .collect()
    }

    /// One figure per measure with a value under every condition: each condition's mean
    /// over the participants who have one, with its Student's t 95% interval, drawn as the
    /// experiments' figures are (`figures/MEASURE.svg` and `.png`; `q:ID` as `q-ID`).
    pub fn figures(&self) -> Vec<(String, Interaction)> {
        self.measures
            .iter()
            .filter_map(|m| {
                let levels = &m.by_condition.levels;
                let cells = levels
                    .iter()
                    .map(|l| {
                        let mean = l.mean?;
                        let hw = t_half_width(l.sd.unwrap_or(0.0), l.n);
                        Some(Cell {
                            mean,
                            lower: mean - hw,
                            upper: mean + hw,
                        })
                    })
                    .collect::<Option<Vec<_>>>()?;
                let n = levels.iter().map(|l| l.n).max().unwrap_or(0);
                let figure = Interaction {
                    x_factor: "Condition".into(),
                    x_levels: self.conditions.clone(),
                    trace_factor: "Mean".into(),
                    y_label: m.description.clone(),
                    interval_label: "95% CI of the mean".into(),
                    traces: vec![Trace {
                        level: format!("{n} participant{}", if n == 1 { "" } else { "s" }),
                        cells,
                    }],
                    zero_line: false,
                    // Conditions are categories: points side by side, not a path.
                    joined: false,
                };
                Some((m.measure.replace(':', "-"), figure))
            })
            .collect()
    }

    /// Write the four tables, the JSON and the figures into `out` (created if missing; files
    /// replaced: an analysis is remade from the folders at will).
    pub fn write(&self, out: &Path) -> Result<Vec<PathBuf>, FolderError> {
        let figures = out.join("figures");
        std::fs::create_dir_all(&figures).map_err(|source| FolderError::Io {
            path: figures.clone(),
            source,
        })?;
        for (stem, figure) in self.figures() {
            let invalid = |e: FigureError| FolderError::Invalid {
                path: figures.join(format!("{stem}.svg")),
                message: e.to_string(),
            };
            figure
                .render()
                .and_then(|f| f.write(&figures, &stem))
                .map_err(invalid)?;
        }
        let files = [
            ("participants.csv", self.participants_csv()),
            ("levels.csv", self.levels_csv()),
            ("tests.csv", self.tests_csv()),
            ("pairs.csv", self.pairs_csv()),
            ("analysis.json", self.json()),
        ];
        let mut written = Vec::new();
        for (name, bytes) in files {
            let path = out.join(name);
            std::fs::write(&path, bytes).map_err(|source| FolderError::Io {
                path: path.clone(),
                source,
            })?;
            written.push(path);
        }
        written.push(figures);
        Ok(written)
    }
}
