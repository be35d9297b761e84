//! The benchmark's command line: what it prints and what it refuses (its
//! figures are read by people, its timings are not asserted: the machine is
//! shared).

use std::process::Command;

fn bench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_drillstring_sim"))
        .arg("bench")
        .args(args)
        .output()
        .expect("the drillstring_sim binary runs")
}

/// One row per segment count, in the order asked, each with a positive
/// real-time factor, best >= median (the best is the fastest run), and at
/// least one Newton iteration per step (every step solves once); then the
/// linearity ratio line.
#[test]
fn bench_prints_a_row_per_segment_count_with_best_and_median() {
    let out = bench(&["--segments", "12,30", "--duration", "0.05", "--repeat", "3"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter_map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect();
            (v.len() == 7).then_some(v)
        })
        .collect();
    assert_eq!(rows.len(), 2, "{text}");
    for (row, n) in rows.iter().zip([12.0, 30.0]) {
        let [segments, step, best, median, _, _, iterations] = row[..] else {
            unreachable!()
        };
        assert_eq!(segments, n, "{text}");
        assert_eq!(step, 0.001, "{text}");
        assert!(best > 0.0 && best >= median, "{text}");
        assert!(iterations >= 1.0, "{text}");
    }
    assert!(text.contains("cost per body per step"), "{text}");
}

#[test]
fn bench_refuses_zero_runs_and_a_bad_duration_naming_the_flag() {
    for (args, flag) in [
        (["--repeat=0", "--duration=1"], "--repeat"),
        (["--duration=-1", "--repeat=1"], "--duration"),
    ] {
        let out = bench(&args);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag), "{err}");
    }
}
