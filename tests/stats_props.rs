//! `analyze` on arbitrary finite data: no panic, and an `Ok` result is entirely finite.

use amps_lab::stats::{Group, analyze};
use proptest::prelude::*;

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e3..1e3_f64,
        (0..4_i32).prop_map(f64::from),
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
    ]
}

fn groups() -> impl Strategy<Value = Vec<Group>> {
    prop::collection::vec(prop::collection::vec(value(), 1..9), 0..5).prop_map(|lists| {
        lists
            .into_iter()
            .enumerate()
            .map(|(i, values)| Group::new(format!("g{i}"), values))
            .collect()
    })
}

proptest! {
    // Each case integrates the studentized range several times; unoptimised tests are slow.
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn analyze_never_panics_and_never_returns_nan(groups in groups()) {
        if let Ok(analysis) = analyze(&groups) {
            // NaN and infinity would serialize as null; an undefined Levene is the one null.
            let mut value = serde_json::to_value(&analysis).unwrap();
            if analysis.levene.is_none() {
                value.as_object_mut().unwrap().remove("levene");
            }
            let json = value.to_string();
            prop_assert!(!json.contains("null"), "{json}");
            let p_values = [analysis.anova.p, analysis.welch.p]
                .into_iter()
                .chain(analysis.levene.as_ref().map(|l| l.p))
                .chain(analysis.tukey.iter().chain(&analysis.games_howell).map(|c| c.p));
            for p in p_values {
                prop_assert!((0.0..=1.0).contains(&p), "p = {p}");
            }
            for c in analysis.tukey.iter().chain(&analysis.games_howell) {
                prop_assert!(c.lower.is_finite() && c.upper.is_finite() && c.diff.is_finite());
                prop_assert!(c.lower <= c.diff && c.diff <= c.upper, "{c:?}");
            }
        }
    }
}
