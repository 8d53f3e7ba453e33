//! `amps-lab sweep` and `--set` as a user meets them: the shipped design expands, a re-run
//! skips the cells already done, the tables and figures are the same bytes for any thread
//! count, and bad designs and assignments are named.

use assert_cmd::Command;
use std::path::Path;

fn amps() -> Command {
    Command::cargo_bin("amps-lab").unwrap()
}

/// A small design: two parts, seven distinct cells, a run parameter among the factors, a
/// factorial of two factors.
const DESIGN: &str = r#"
algorithms = ["amps", "best-action"]
runs = 4

[[part]]
name = "oat"
mode = "one-at-a-time"
profile = "seed-code"
set = { episodes = 6 }
factor = [
    { field = "teacher", levels = ["oracle"] },
    { field = "grid", levels = [5] },
]

[[part]]
name = "fact"
mode = "factorial"
profile = "paper"
set = { episodes = 6, attention = "1-2" }
factor = [
    { field = "extension-unattended", levels = ["good-only", "boost-only"] },
    { field = "selection", levels = ["argmax", "sample"] },
]
"#;

fn sweep(design: &Path, out: &Path, threads: &str) -> String {
    let o = amps()
        .args(["sweep"])
        .arg(design)
        .arg("--out")
        .arg(out)
        .args(["--threads", threads])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

/// [`sweep`] on one thread with more flags.
fn sweep_with(design: &Path, out: &Path, flags: &[&str]) -> String {
    let o = amps()
        .args(["sweep"])
        .arg(design)
        .arg("--out")
        .arg(out)
        .args(["--threads", "1"])
        .args(flags)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

/// [`sweep`] on one thread of the design `toml`, written into `dir`: the output folder and
/// what it printed.
fn sweep_design(dir: &Path, toml: &str) -> (std::path::PathBuf, String) {
    let design = dir.join("design.toml");
    std::fs::write(&design, toml).unwrap();
    let out = dir.join("out");
    let said = sweep(&design, &out, "1");
    (out, said)
}

fn read(dir: &Path, f: &str) -> Vec<u8> {
    std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"))
}

#[test]
fn a_rerun_skips_done_cells_and_tables_do_not_depend_on_threads() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("design.toml");
    std::fs::write(&design, DESIGN).unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let first = sweep(&design, &a, "1");
    assert!(
        first.contains("7 cells (7 distinct): 7 run now, 0 already done"),
        "{first}"
    );
    // A re-run that runs nothing still draws the figures.
    std::fs::remove_dir_all(a.join("figures")).unwrap();
    let again = sweep(&design, &a, "2");
    assert!(again.contains("0 run now, 7 already done"), "{again}");
    sweep(&design, &b, "2");
    for f in ["runs.csv", "comparisons.csv", "summary.json"]
        .into_iter()
        .chain(FIGURES)
    {
        assert_eq!(
            read(&a, f),
            read(&b, f),
            "{f} differs between --threads 1 and 2"
        );
    }
    let runs = String::from_utf8(read(&a, "runs.csv")).unwrap();
    let mut lines = runs.lines();
    assert_eq!(
        lines.next().unwrap(),
        "variant,part,teacher,grid,extension-unattended,selection,algorithm,run,score,return,reached,\
         boosts,boosts_changed_choice,revived,unattended_empty_good,labels,labels_oracle,\
         labels_noisy_oracle,labels_seed_rule,key"
    );
    // 7 cells × 2 algorithms × 4 runs, 0-based runs, the levels of each cell.
    assert_eq!(lines.clone().count(), 7 * 2 * 4);
    let first_row = lines.next().unwrap();
    assert!(
        first_row.starts_with("oat: base,oat,seed-rule,7,good-only,argmax,amps,0,"),
        "{first_row}"
    );
    assert!(runs.contains("\noat: grid=5,oat,seed-rule,5,good-only,argmax,best-action,3,"));
    assert!(runs.contains(
        "\n\"fact: extension-unattended=boost-only, selection=sample\",fact,oracle,7,boost-only,sample,"
    ));

    // Changing one cell's parameters re-runs that cell only.
    std::fs::write(&design, DESIGN.replace("levels = [5]", "levels = [6]")).unwrap();
    let changed = sweep(&design, &a, "2");
    assert!(changed.contains("1 run now, 6 already done"), "{changed}");

    let comparisons = String::from_utf8(read(&a, "comparisons.csv")).unwrap();
    assert!(comparisons.starts_with(
        "variant,part,algorithm,reference,n,mean_algorithm,mean_reference,diff,lower,upper,p,\
         p_holm,wilcoxon_p,boot_lower,boot_upper,dz\n"
    ));
    assert_eq!(comparisons.lines().count(), 1 + 7);
}

/// Every file a sweep of [`DESIGN`] writes besides the cache.
fn outputs() -> impl Iterator<Item = &'static str> {
    ["runs.csv", "comparisons.csv", "summary.json"]
        .into_iter()
        .chain(FIGURES)
}

#[test]
fn three_shards_in_separate_processes_then_an_assembly_equal_one_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("design.toml");
    std::fs::write(&design, DESIGN).unwrap();
    let (whole, shared) = (dir.path().join("whole"), dir.path().join("shared"));
    sweep(&design, &whole, "1");
    // Three processes at once on one cache folder, as a job array on a shared disk would.
    let shards: Vec<_> = ["1/3", "2/3", "3/3"]
        .iter()
        .map(|k| {
            std::process::Command::new(env!("CARGO_BIN_EXE_amps-lab"))
                .arg("sweep")
                .arg(&design)
                .arg("--out")
                .arg(&shared)
                .args(["--threads", "1", "--shard", k])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let said: Vec<String> = shards
        .into_iter()
        .map(|child| {
            let o = child.wait_with_output().unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            String::from_utf8(o.stdout).unwrap()
        })
        .collect();
    // 7 distinct cells dealt round robin: 3, 2 and 2; a shard writes no tables.
    assert!(
        said[0].starts_with("shard 1/3: 3 of 7 distinct cells: 3 run now, 0 already done"),
        "{}",
        said[0]
    );
    assert!(
        said[1].starts_with("shard 2/3: 2 of 7 distinct cells: 2 run now"),
        "{}",
        said[1]
    );
    assert!(
        said[2].starts_with("shard 3/3: 2 of 7 distinct cells: 2 run now"),
        "{}",
        said[2]
    );
    assert!(!shared.join("runs.csv").exists());
    let cached = std::fs::read_dir(shared.join("cells")).unwrap().count();
    assert_eq!(
        cached, 7,
        "one file per distinct cell and no temporary files left"
    );
    // A shard run again finds its cells done.
    let again = sweep_with(&design, &shared, &["--shard", "2/3"]);
    assert!(
        again.contains("2 of 7 distinct cells: 0 run now, 2 already done"),
        "{again}"
    );

    let assembled = sweep(&design, &shared, "2");
    assert!(
        assembled.contains("0 run now, 7 already done"),
        "{assembled}"
    );
    for f in outputs() {
        assert_eq!(
            read(&whole, f),
            read(&shared, f),
            "{f} differs between sharded and whole"
        );
    }
}

#[test]
fn a_shard_that_is_not_k_of_n_is_a_usage_error() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("design.toml");
    std::fs::write(&design, DESIGN).unwrap();
    for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
        let o = amps()
            .arg("sweep")
            .arg(&design)
            .args(["--out"])
            .arg(dir.path().join("out"))
            .args(["--shard", bad])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{bad}: {err}");
        assert!(err.contains("K/N"), "{bad}: {err}");
    }
    assert!(
        !dir.path().join("out").exists(),
        "nothing written on a usage error"
    );
}

/// The figures of [`DESIGN`]: a forest plot per part, an interaction plot for the factorial.
const FIGURES: [&str; 6] = [
    "figures/oat-forest.svg",
    "figures/oat-forest.png",
    "figures/fact-forest.svg",
    "figures/fact-forest.png",
    "figures/fact-interaction-best-action.svg",
    "figures/fact-interaction-best-action.png",
];

#[test]
fn every_part_has_a_forest_plot_and_the_factorial_an_interaction_plot() {
    let dir = tempfile::tempdir().unwrap();
    let design = dir.path().join("design.toml");
    std::fs::write(&design, DESIGN).unwrap();
    let out = dir.path().join("out");
    let printed = sweep(&design, &out, "2");
    assert!(printed.contains("and 3 figures"), "{printed}");
    for f in FIGURES {
        let bytes = read(&out, f);
        if f.ends_with(".png") {
            assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{f} is not a PNG");
        }
    }
    let svg = |f: &str| String::from_utf8(read(&out, f)).unwrap();
    let forest = svg("figures/oat-forest.svg");
    // One row per (variant, algorithm other than the reference), the part's prefix dropped;
    // the reference named on the axis.
    for label in [
        "base · Best Action",
        "teacher=oracle · Best Action",
        "grid=5 · Best Action",
        "Mean score per run, algorithm − AMPS (paired, 95% t CI)",
    ] {
        assert!(forest.contains(label), "{label:?} not in oat-forest.svg");
    }
    assert!(
        !forest.contains("oat: "),
        "the part's prefix is in the labels"
    );
    // Beside the differences, the scores they are taken between.
    for label in [
        "Mean score per run (95% t CI of each)",
        "AMPS; filled: the compared algorithm",
    ] {
        assert!(forest.contains(label), "{label:?} not in oat-forest.svg");
    }
    let fact = svg("figures/fact-forest.svg");
    assert!(fact.contains("extension-unattended=boost-only, selection=sample · Best Action"));
    let interaction = svg("figures/fact-interaction-best-action.svg");
    for label in [
        "extension-unattended",
        "good-only",
        "boost-only",
        "selection",
        "argmax",
        "sample",
        "Best Action − AMPS, mean score per run",
    ] {
        assert!(
            interaction.contains(label),
            "{label:?} not in the interaction plot"
        );
    }
    // Named readings are categories: no line joins a trace's points (width 2 in its colour).
    assert!(!interaction.contains(r##"stroke="#0072B2" stroke-width="2""##));
}

/// A factor of numbers (a boost) is ordered: its interaction traces are lines.
#[test]
fn an_ordered_first_factor_joins_the_interaction_traces() {
    let dir = tempfile::tempdir().unwrap();
    let (out, _) = sweep_design(
        dir.path(),
        r#"
algorithms = ["amps", "best-action"]
runs = 2
[[part]]
name = "boost"
mode = "factorial"
profile = "paper"
set = { episodes = 3 }
factor = [
    { field = "boost", levels = [1.5, 2.0] },
    { field = "selection", levels = ["argmax", "sample"] },
]
"#,
    );
    let svg = String::from_utf8(read(&out, "figures/boost-interaction-best-action.svg")).unwrap();
    // The trace and its legend swatch.
    assert_eq!(
        svg.matches(r##"stroke="#0072B2" stroke-width="2""##)
            .count(),
        2
    );
}

/// A factorial of three factors draws one interaction plot per level of the third, each
/// point from its own cell's runs, not the runs of both levels pooled.
#[test]
fn a_third_factor_splits_the_interaction_plots_instead_of_pooling() {
    let dir = tempfile::tempdir().unwrap();
    let (out, said) = sweep_design(
        dir.path(),
        r#"
algorithms = ["amps", "best-action"]
runs = 3
[[part]]
name = "three"
mode = "factorial"
profile = "seed-code"
set = { episodes = 3 }
factor = [
    { field = "label-timing", levels = ["every-step", "attended"] },
    { field = "shaping", levels = [false, true] },
    { field = "selection", levels = ["argmax", "sample"] },
]
"#,
    );
    assert!(said.contains("and 3 figures"), "{said}");
    for level in ["argmax", "sample"] {
        let svg = String::from_utf8(read(
            &out,
            &format!("figures/three-interaction-best-action-selection-{level}.svg"),
        ))
        .unwrap();
        assert!(
            svg.contains(&format!("label-timing (at selection={level})")),
            "{level}"
        );
    }
    assert!(
        !out.join("figures/three-interaction-best-action.svg")
            .exists()
    );
}

#[test]
fn the_shipped_ablation_design_expands() {
    let design = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/sweeps/paper-ablation.toml");
    let text = std::fs::read_to_string(&design).unwrap();
    let d = amps_lab::experiment::sweep::Design::from_toml(&text).unwrap();
    let cells = d.cells(design.parent().unwrap()).unwrap();
    // Two one-at-a-time parts, the factorial from each base, teacher × timing from each base,
    // noise × attention.
    assert_eq!(cells.len(), 13 + 13 + 8 + 8 + 4 + 4 + 12);
    assert!(
        cells
            .iter()
            .all(|c| c.spec.runs == 200 && c.spec.algorithms.len() == 3)
    );
    // Each reading's base is the built-in profile, the label timing said explicitly.
    assert_eq!(cells[0].variant, "from paper: base");
    assert_eq!(
        cells[13].spec.base.profile.selection,
        amps_lab::profile::Selection::Argmax
    );
}

/// The reading-sensitivity design holds the cell docs/findings.md quotes: the literal reading
/// (`boost-only`) at the paper's settings, everything else the `paper` profile's.
#[test]
fn the_shipped_reading_design_has_the_literal_reading_at_the_papers_settings() {
    use amps_lab::profile::{ExtensionUnattended, Profile};
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/sweeps");
    let load = |name: &str| {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        let d = amps_lab::experiment::sweep::Design::from_toml(&text).unwrap();
        d.cells(&dir).unwrap()
    };
    let cells = load("reading-sensitivity.toml");
    assert_eq!(cells.len(), 2 * 3 * 2 + 2 * 4);
    let literal = cells
        .iter()
        .find(|c| {
            c.variant
                == "reading: extension-unattended=boost-only, attention=paper, \
                    unexplored=no-positive-feedback"
        })
        .expect("the boost-only cell at the paper's settings");
    let mut profile = literal.spec.base.profile.clone();
    assert_eq!(profile.extension_unattended, ExtensionUnattended::BoostOnly);
    profile.extension_unattended = ExtensionUnattended::GoodOnly;
    profile.name = "paper".into();
    assert_eq!(profile, Profile::paper());
    // Every headline in 5 seed blocks.
    let headlines = load("headlines.toml");
    assert_eq!(headlines.len(), 6 * 5);
    let seeds: std::collections::BTreeSet<u64> =
        headlines.iter().map(|c| c.spec.base.seed).collect();
    assert_eq!(seeds.into_iter().collect::<Vec<_>>(), [1, 2, 3, 4, 5]);
}

/// The human-timing design crosses speed, the teacher's delay and the credit rule, every cell
/// taught by the simulated human, with matched and mismatched rule/teacher pairs.
#[test]
fn the_shipped_human_timing_design_crosses_speed_delay_and_rule() {
    use amps_lab::teacher::Teacher;
    use amps_lab::timing::CreditRule;
    use std::collections::BTreeSet;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/sweeps");
    let text = std::fs::read_to_string(dir.join("human-timing.toml")).unwrap();
    let cells = amps_lab::experiment::sweep::Design::from_toml(&text)
        .unwrap()
        .cells(&dir)
        .unwrap();
    assert_eq!(cells.len(), 2 * 4 * 3 + 3 * 4);
    let mut seen = BTreeSet::new();
    for c in &cells {
        let Teacher::SimulatedHuman(m) = c.spec.base.profile.teacher else {
            panic!("{}: not the simulated human", c.variant);
        };
        let rule = match c.spec.base.profile.credit {
            CreditRule::Immediate => (0, 0),
            CreditRule::DelayWindow { min_ms, max_ms } => (min_ms, max_ms),
        };
        seen.insert((
            rule,
            m.delay_ms.mean as u64,
            (c.spec.base.speed * 2.0) as u64,
        ));
    }
    for speed in [1, 2, 4, 8] {
        for delay in [300, 700, 1200] {
            assert!(seen.contains(&((0, 0), delay, speed)));
            assert!(seen.contains(&((200, 1000), delay, speed)));
        }
        // Matched, and the slow teacher's window for the quick one.
        assert!(seen.contains(&((100, 550), 300, speed)));
        assert!(seen.contains(&((500, 2100), 1200, speed)));
        assert!(seen.contains(&((500, 2100), 300, speed)));
    }
}

#[test]
fn bad_designs_and_assignments_are_usage_errors() {
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("out");
    let fails = |args: &[&str], needles: &[&str]| {
        let out = amps().args(args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        for n in needles {
            assert!(err.contains(n), "{args:?}: expected '{n}' in: {err}");
        }
    };
    let design = dir.path().join("bad.toml");
    std::fs::write(&design, DESIGN.replace("\"grid\"", "\"gird\"")).unwrap();
    let d = design.to_str().unwrap();
    let out = o.to_str().unwrap();
    fails(
        &["sweep", d, "--out", out],
        &["bad.toml", "oat", "'gird'", "grid"],
    );
    std::fs::write(
        &design,
        DESIGN.replace("mode = \"factorial\"", "mode = \"latin\""),
    )
    .unwrap();
    fails(&["sweep", d, "--out", out], &["bad.toml", "latin"]);
    std::fs::write(&design, DESIGN).unwrap();
    fails(&["sweep", d, "--out", out, "--set", "alpha=2"], &["alpha"]);
    fails(
        &[
            "experiment",
            "--runs",
            "2",
            "--out",
            out,
            "--set",
            "selction=sample",
        ],
        &["'selction'", "selection", "runs"],
    );
    fails(
        &[
            "experiment",
            "--runs",
            "2",
            "--out",
            out,
            "--set",
            "selection",
        ],
        &["--set", "FIELD=VALUE"],
    );
    fails(
        &[
            "experiment",
            "--runs",
            "2",
            "--out",
            out,
            "--set",
            "boost-apply=rescale",
        ],
        &["'boost-apply'", "scale"],
    );
}

#[test]
fn set_and_the_variant_name_reach_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = amps()
        .args([
            "experiment",
            "--runs",
            "3",
            "--episodes",
            "5",
            "--set",
            "name=\"no-shaping\"",
            "--set",
            "shaping=false",
            "--set",
            "teacher={kind=\"noisy-oracle\", correctness=0.7}",
            "--set",
            "label-timing=every-step",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("profile no-shaping · teacher noisy-oracle:0.7 (every-step)"),
        "{text}"
    );
    let curves = std::fs::read_to_string(dir.path().join("curves.csv")).unwrap();
    assert!(curves.lines().skip(1).all(|l| l.starts_with("no-shaping,")));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("summary.json")).unwrap()).unwrap();
    let profile = &summary["parameters"]["base"]["profile"];
    assert_eq!(profile["shaping"], false);
    assert_eq!(profile["label-timing"], "every-step");
    assert_eq!(summary["parameters"]["base"]["teacher"]["correctness"], 0.7);
}
