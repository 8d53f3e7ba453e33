//! `study analyze` on the fixture study (tests/stats/fixtures/study/, six participants made by
//! `study simulate` with questionnaire answers added) against the reference values that
//! tests/stats/fixtures/study.py computed from the same raw files with pingouin and SciPy
//! (study_reference.json); and a folder that was tampered with, refused with the file named.

use amps_lab::study::analyze::{FactorTests, StudyAnalysis, analyze};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/stats/fixtures/study")
}

fn reference() -> Value {
    serde_json::from_str(include_str!("fixtures/study_reference.json")).unwrap()
}

/// Agreement to 4 significant digits, as the acceptance asks.
fn close(found: f64, expected: f64, what: &str) {
    let tolerance = 0.5e-3 * expected.abs().max(f64::MIN_POSITIVE);
    assert!(
        (found - expected).abs() <= tolerance,
        "{what}: {found} against {expected}"
    );
}

fn check_factor(found: &FactorTests, expected: &Value, what: &str) {
    let num = |v: &Value, key: &str| v[key].as_f64().unwrap_or_else(|| panic!("{what} {key}"));
    match (&found.rm_anova, expected.get("rm_anova")) {
        (Some(a), Some(e)) => {
            close(a.f, num(e, "f"), &format!("{what} F"));
            close(a.df1, num(e, "df1"), &format!("{what} df1"));
            close(a.df2, num(e, "df2"), &format!("{what} df2"));
            close(a.p, num(e, "p"), &format!("{what} p"));
            close(a.epsilon, num(e, "epsilon"), &format!("{what} GG ε"));
            close(
                a.gg_df1,
                num(e, "epsilon") * num(e, "df1"),
                &format!("{what} GG df1"),
            );
            close(
                a.gg_df2,
                num(e, "epsilon") * num(e, "df2"),
                &format!("{what} GG df2"),
            );
            close(a.gg_p, num(e, "gg_p"), &format!("{what} GG p"));
        }
        (None, None) => {}
        (a, e) => panic!("{what}: RM-ANOVA {a:?} against pingouin's {e:?}"),
    }
    match (&found.friedman, expected.get("friedman")) {
        (Some(f), Some(e)) => {
            close(f.chi_squared, num(e, "chi_squared"), &format!("{what} χ²"));
            close(f.p, num(e, "p"), &format!("{what} Friedman p"));
        }
        (None, None) => {}
        (f, e) => panic!("{what}: Friedman {f:?} against SciPy's {e:?}"),
    }
    let pairs = expected["pairs"].as_array().cloned().unwrap_or_default();
    assert_eq!(found.pairs.len(), pairs.len(), "{what}: pairs");
    for (p, e) in found.pairs.iter().zip(&pairs) {
        let name = format!("{what} {}–{}", p.a, p.b);
        assert_eq!(
            (p.a.as_str(), p.b.as_str()),
            (e["a"].as_str().unwrap(), e["b"].as_str().unwrap())
        );
        close(p.comparison.t, num(e, "t"), &format!("{name} t"));
        close(p.comparison.t_p, num(e, "t_p"), &format!("{name} t p"));
        close(p.t_p_holm, num(e, "t_p_holm"), &format!("{name} t p Holm"));
        match (p.comparison.wilcoxon_p, e.get("wilcoxon_p")) {
            (Some(w), Some(ew)) => {
                close(w, ew.as_f64().unwrap(), &format!("{name} Wilcoxon p"));
                close(
                    p.wilcoxon_p_holm.unwrap(),
                    num(e, "wilcoxon_p_holm"),
                    &format!("{name} Wilcoxon p Holm"),
                );
            }
            (None, None) => {}
            (w, ew) => panic!("{name}: Wilcoxon {w:?} against SciPy's {ew:?}"),
        }
    }
}

fn measure<'a>(
    analysis: &'a StudyAnalysis,
    name: &str,
) -> &'a amps_lab::study::analyze::MeasureAnalysis {
    analysis
        .measures
        .iter()
        .find(|m| m.measure == name)
        .unwrap_or_else(|| panic!("no measure {name}"))
}

#[test]
fn the_fixture_studys_measures_and_tests_match_pingouin_and_scipy() {
    let analysis = analyze(&fixture()).unwrap();
    let reference = reference();
    let ids: Vec<&str> = analysis
        .participants
        .iter()
        .map(|p| p.participant.as_str())
        .collect();
    assert_eq!(ids, ["P01", "P02", "P03", "P04", "P05", "P06"]);
    assert_eq!(analysis.simulated, 6);
    let measures = reference["measures"].as_object().unwrap();
    assert_eq!(measures.len(), analysis.measures.len());
    let mut tested = 0;
    for (name, expected) in measures {
        let m = measure(&analysis, name);
        // Every participant's value under every condition, read from the raw files by Python.
        for (p, row) in analysis
            .participants
            .iter()
            .zip(expected["values"].as_array().unwrap())
        {
            let index = analysis
                .measures
                .iter()
                .position(|x| &x.measure == name)
                .unwrap();
            for (found, e) in p.values[index].iter().zip(row.as_array().unwrap()) {
                match (found, e.as_f64()) {
                    (Some(f), Some(e)) => close(*f, e, &format!("{} {name}", p.participant)),
                    (None, None) => {}
                    (f, e) => panic!("{} {name}: {f:?} against {e:?}", p.participant),
                }
            }
        }
        if let Some(e) = expected.get("condition") {
            check_factor(&m.by_condition, e, &format!("{name} by condition"));
            check_factor(
                &m.by_position,
                &expected["position"],
                &format!("{name} by position"),
            );
            tested += usize::from(m.by_condition.rm_anova.is_some());
        } else {
            assert!(m.by_condition.rm_anova.is_none() && !m.by_condition.notes.is_empty());
        }
    }
    // The fixture is useful only if most measures could be tested.
    assert!(tested >= 6, "only {tested} measures had an RM-ANOVA");
}

/// A copy of the fixture to spoil.
fn copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for folder in std::fs::read_dir(fixture()).unwrap() {
        let folder = folder.unwrap().path();
        let to = dir.path().join(folder.file_name().unwrap());
        std::fs::create_dir(&to).unwrap();
        for file in std::fs::read_dir(&folder).unwrap() {
            let file = file.unwrap().path();
            std::fs::copy(&file, to.join(file.file_name().unwrap())).unwrap();
        }
    }
    dir
}

fn refused(dir: &Path) -> String {
    match analyze(dir) {
        Ok(_) => panic!("{} was analysed", dir.display()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_changed_file_is_refused_naming_it() {
    let dir = copy();
    let session = dir.path().join("P03/1-similarity.jsonl");
    let mut text = std::fs::read_to_string(&session).unwrap();
    text = text.replacen("\"reward\":-1.0", "\"reward\":-2.0", 1);
    std::fs::write(&session, text).unwrap();
    let e = refused(dir.path());
    assert!(
        e.contains("P03/1-similarity.jsonl") && e.contains("was changed after the study wrote it"),
        "{e}"
    );
}

#[test]
fn a_missing_file_is_refused_naming_it() {
    let dir = copy();
    std::fs::remove_file(dir.path().join("P05/distractor.csv")).unwrap();
    let e = refused(dir.path());
    assert!(
        e.contains("P05/distractor.csv") && e.contains("is missing"),
        "{e}"
    );
    std::fs::remove_file(dir.path().join("P02/manifest.json")).unwrap();
    // A folder without its manifest is not a participant's folder: the others are still read.
    let e = refused(dir.path());
    assert!(e.contains("P05/distractor.csv"), "{e}");
}

#[test]
fn another_protocol_is_refused_naming_its_copy() {
    let dir = copy();
    let p2 = dir.path().join("P02");
    // A protocol edited after the study: its copy no longer matches the manifest.
    let protocol = p2.join("protocol.toml");
    let text = std::fs::read_to_string(&protocol)
        .unwrap()
        .replace("Teach the robot.", "Teach the robots.");
    std::fs::write(&protocol, &text).unwrap();
    let e = refused(dir.path());
    assert!(
        e.contains("P02/protocol.toml") && e.contains("was changed"),
        "{e}"
    );
    // The same edit made consistently in P02's manifest: a participant of another protocol.
    let manifest_path = p2.join("manifest.json");
    let mut manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest_path).unwrap()).unwrap();
    let hash = amps_lab::study::folder::sha256_hex(text.as_bytes());
    manifest["protocol_sha256"] = hash.clone().into();
    for f in manifest["files"].as_array_mut().unwrap() {
        if f["name"] == "protocol.toml" {
            f["sha256"] = hash.clone().into();
            f["bytes"] = text.len().into();
        }
    }
    std::fs::write(&manifest_path, manifest.to_string()).unwrap();
    let e = refused(dir.path());
    assert!(
        e.contains("P02/protocol.toml")
            && e.contains("another protocol")
            && e.contains("P01/protocol.toml"),
        "{e}"
    );
}

#[test]
fn an_answer_off_the_scale_is_refused_naming_the_file() {
    let dir = copy();
    let q = dir.path().join("P04/questionnaire.csv");
    let text = std::fs::read_to_string(&q).unwrap() + "amps,robot-learned,9\n";
    std::fs::write(&q, &text).unwrap();
    // Re-list it so that only the answer is wrong.
    let manifest_path = dir.path().join("P04/manifest.json");
    let mut manifest: Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest_path).unwrap()).unwrap();
    for f in manifest["files"].as_array_mut().unwrap() {
        if f["name"] == "questionnaire.csv" {
            f["sha256"] = amps_lab::study::folder::sha256_hex(text.as_bytes()).into();
            f["bytes"] = text.len().into();
        }
    }
    std::fs::write(&manifest_path, manifest.to_string()).unwrap();
    let e = refused(dir.path());
    assert!(
        e.contains("P04/questionnaire.csv") && e.contains("outside 1–7"),
        "{e}"
    );
}

#[test]
fn every_measure_with_values_gets_a_figure_of_its_condition_means_with_t_intervals() {
    let analysis = analyze(&fixture()).unwrap();
    let figures = analysis.figures();
    let drawn: Vec<&str> = figures.iter().map(|(stem, _)| stem.as_str()).collect();
    let expected: Vec<String> = analysis
        .measures
        .iter()
        .filter(|m| m.by_condition.levels.iter().all(|l| l.mean.is_some()))
        .map(|m| m.measure.replace(':', "-"))
        .collect();
    assert_eq!(drawn, expected);
    assert!(
        drawn.contains(&"score") && drawn.contains(&"q-mental-demand"),
        "{drawn:?}"
    );
    // t(0.975, 5) = 2.570582 (R: qt(0.975, 5)): six participants, one cell per condition.
    let t5 = 2.570_582;
    for (stem, figure) in &figures {
        let m = analysis
            .measures
            .iter()
            .find(|m| m.measure.replace(':', "-") == *stem)
            .unwrap();
        assert_eq!(figure.x_levels, analysis.conditions);
        for (cell, level) in figure.traces[0].cells.iter().zip(&m.by_condition.levels) {
            let half = t5 * level.sd.unwrap() / 6f64.sqrt();
            assert_eq!(cell.mean, level.mean.unwrap());
            assert!(
                (cell.upper - cell.mean - half).abs() < 1e-5 * half.max(1.0),
                "{stem}"
            );
            assert!(
                (cell.mean - cell.lower - half).abs() < 1e-5 * half.max(1.0),
                "{stem}"
            );
        }
    }
    let out = tempfile::tempdir().unwrap();
    analysis.write(out.path()).unwrap();
    for stem in drawn {
        let png = std::fs::read(out.path().join(format!("figures/{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}");
        let svg = std::fs::read_to_string(out.path().join(format!("figures/{stem}.svg"))).unwrap();
        for c in &analysis.conditions {
            assert!(svg.contains(c.as_str()), "{stem}: {c}");
        }
    }
}

#[test]
fn resampled_power_is_near_one_for_a_large_effect_low_without_one_and_repeatable() {
    let mut a = analyze(&fixture()).unwrap();
    for (i, p) in a.participants.iter_mut().enumerate() {
        let noise = [0.3, -0.2, 0.5, -0.4, 0.1, 0.0][i];
        // The third condition 10 above the others for everyone.
        p.values[0] = vec![
            Some(1.0 + noise),
            Some(1.0 - noise),
            Some(11.0 + 2.0 * noise),
        ];
        // No condition effect: each participant's values are a rotation of 0, 1, 2.
        p.values[1] = (0..3).map(|j| Some(((i + j) % 3) as f64)).collect();
        // The same value under every condition: no test can be computed.
        p.values[2] = vec![Some(i as f64); 3];
        // Only one participant has a value.
        p.values[3] = vec![(i == 0).then_some(1.0); 3];
    }
    let power = a.resampled_power(400, 0.05, 7);
    assert!(power[0].unwrap() >= 0.99, "{power:?}");
    assert!(power[1].unwrap() < 0.3, "{power:?}");
    assert_eq!(power[2], Some(0.0), "{power:?}");
    assert_eq!(power[3], None, "{power:?}");
    assert_eq!(
        a.resampled_power(400, 0.05, 7),
        power,
        "the same seed, the same power"
    );
}
