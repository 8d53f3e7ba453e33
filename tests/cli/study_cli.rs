//! `study simulate` and `study analyze` as a lab runs them: the participants' folders and the
//! analysis, the same bytes on any number of threads, and the mistakes named.

use assert_cmd::Command;
use std::path::Path;

fn amps() -> Command {
    Command::cargo_bin("amps-lab").unwrap()
}

const PROTOCOL: &str = "tests/stats/fixtures/study-protocol.toml";

/// Every file under `dir`, by its path below it, with its bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p.strip_prefix(dir).unwrap().display().to_string();
                out.push((name, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn simulate(out: &Path, threads: &str) -> String {
    let o = amps()
        .args([
            "study",
            "simulate",
            PROTOCOL,
            "--participants",
            "6",
            "--threads",
            threads,
        ])
        .arg("--out")
        .arg(out)
        .assert()
        .success();
    String::from_utf8_lossy(&o.get_output().stdout).into_owned()
}

#[test]
fn a_simulated_study_is_the_same_on_any_number_of_threads_and_is_analysed() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    let text = simulate(&one, "1");
    simulate(&two, "2");
    let (a, b) = (files(&one), files(&two));
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        b.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name} differs between 1 and 2 threads");
    }
    let names: Vec<&str> = a.iter().map(|f| f.0.as_str()).collect();
    for expected in [
        "P01/manifest.json",
        "P01/protocol.toml",
        "P01/order.csv",
        "P01/distractor.csv",
        "P01/1-amps.jsonl",
        "P06/1-amps.jsonl",
        "analysis/analysis.json",
        "analysis/tests.csv",
        "analysis/pairs.csv",
        "analysis/power.csv",
        "analysis/figures/score.svg",
        "analysis/figures/score.png",
    ] {
        assert!(
            names.contains(&expected),
            "{expected} missing from {names:?}"
        );
    }
    assert!(text.contains("simulated 6 participants"), "{text}");
    assert!(
        text.contains("questionnaires and preferences are not simulated"),
        "{text}"
    );
    assert!(text.lines().any(|l| l.starts_with("score")), "{text}");
    let power = text
        .lines()
        .find(|l| l.starts_with("power with 6 participants (share of 1000 resamples"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(
        power.contains("score 0.") || power.contains("score 1.00"),
        "{power}"
    );
    // The copy is the protocol, byte for byte; P02 met the conditions in the square's order.
    assert_eq!(
        std::fs::read(one.join("P01/protocol.toml")).unwrap(),
        std::fs::read(PROTOCOL).unwrap()
    );
    let order = std::fs::read_to_string(one.join("P02/order.csv")).unwrap();
    assert_eq!(
        order,
        "position,name,condition,session\n1,Robot A,best-action,1-best-action.jsonl\n\
         2,Robot B,amps,2-amps.jsonl\n3,Robot C,similarity,3-similarity.jsonl\n"
    );
    // Every session verifies as a recording, and attention went off for the distractor.
    let session = one.join("P01/1-amps.jsonl");
    amps()
        .arg("replay")
        .arg(&session)
        .arg("--verify")
        .assert()
        .success();
    let lines = std::fs::read_to_string(&session).unwrap();
    assert!(lines.contains("{\"input\":\"attention\",\"on\":false}"));
    assert!(lines.contains("\"source\":\"key\""));
    // The analysis can be made again from the folders, into another place.
    let again = dir.path().join("again");
    amps()
        .args(["study", "analyze"])
        .arg(&one)
        .arg("--out")
        .arg(&again)
        .assert()
        .success();
    assert_eq!(
        std::fs::read(again.join("tests.csv")).unwrap(),
        std::fs::read(one.join("analysis/tests.csv")).unwrap()
    );
}

/// `amps-lab ARGS…` fails with `code`; its stderr.
fn failure(args: &[&std::ffi::OsStr], code: i32) -> String {
    let o = amps().args(args).assert().code(code);
    String::from_utf8_lossy(&o.get_output().stderr).into_owned()
}

#[test]
fn simulate_never_overwrites_a_participant_and_names_its_mistakes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("P01")).unwrap();
    let simulate = ["study", "simulate", PROTOCOL, "--participants", "2"].map(std::ffi::OsStr::new);
    let out = std::ffi::OsStr::new("--out");
    let err = failure(&[&simulate[..], &[out, dir.path().as_os_str()]].concat(), 1);
    assert!(err.contains("P01") && err.contains("exists"), "{err}");
    let teacher = dir.path().join("teacher.toml");
    std::fs::write(&teacher, "kind = \"oracle\"\n").unwrap();
    let x = dir.path().join("x");
    let with_teacher = [
        std::ffi::OsStr::new("--teacher"),
        teacher.as_os_str(),
        out,
        x.as_os_str(),
    ];
    let err = failure(&[&simulate[..], &with_teacher].concat(), 2);
    assert!(
        err.contains("teacher.toml") && err.contains("simulated-human"),
        "{err}"
    );
    // Nothing was made, and a folder of no participants is said to be one.
    assert!(!dir.path().join("P02").exists() && !x.exists());
    let analyze = ["study", "analyze"].map(std::ffi::OsStr::new);
    let err = failure(&[&analyze[..], &[dir.path().as_os_str()]].concat(), 1);
    assert!(err.contains("holds no participant's folder"), "{err}");
}

#[test]
fn study_run_without_a_terminal_says_so_and_makes_no_folder_and_names_a_bad_pseudonym_first() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("study");
    let run = |id: &str| {
        amps()
            .args([
                "study",
                "run",
                PROTOCOL,
                "--participant",
                id,
                "--arm",
                "none",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = run("P01");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("study run needs a terminal"), "{stderr}");
    assert!(!out.join("P01").exists(), "nothing made without a terminal");
    let o = run("Alice");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("\"Alice\" is not a pseudonym"), "{stderr}");
}
