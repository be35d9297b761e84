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

/// The rows of the table: segments, step, RTF best, RTF median, us per
/// step, ns per step per body, iterations per step.
fn rows(text: &str) -> Vec<[f64; 7]> {
    text.lines()
        .filter_map(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect();
            v.try_into().ok()
        })
        .collect()
}

fn run_ok(args: &[&str]) -> String {
    let out = bench(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// One row per segment count, in the order asked, whose columns agree with
/// each other (they are derived from one best wall time: RTF x us per step
/// is the step in us, ns per body is us per step over the body count, and
/// the linearity ratio is the ratio of the ns-per-body column), to the
/// rounding of the printed digits. The iteration counts are the solver's
/// and deterministic: a second run prints the same ones.
#[test]
fn bench_columns_agree_with_each_other_and_iterations_repeat() {
    let args = ["--segments", "12,30", "--duration", "0.05", "--repeat", "3"];
    let text = run_ok(&args);
    let table = rows(&text);
    assert_eq!(table.len(), 2, "{text}");
    for (row, n) in table.iter().zip([12.0, 30.0]) {
        let [segments, step, rtf_best, _, us_per_step, ns_body, _] = *row;
        assert_eq!(segments, n, "{text}");
        assert_eq!(step, 0.001, "{text}");
        // Printed with 1 and 2 decimals: relative rounding 0.05/rtf + 0.005/us.
        let tolerance = 0.05 / rtf_best + 0.005 / us_per_step;
        let step_us = rtf_best * us_per_step;
        assert!(
            (step_us / (step * 1e6) - 1.0).abs() <= tolerance,
            "RTF {rtf_best} x {us_per_step} us is not the {step} s step: {text}"
        );
        let per_body = us_per_step * 1e3 / segments;
        assert!(
            (per_body / ns_body - 1.0).abs() <= 0.05 / ns_body + 0.005 / us_per_step,
            "{us_per_step} us over {segments} bodies is not {ns_body} ns: {text}"
        );
    }
    let ratio: f64 = text
        .lines()
        .find(|l| l.starts_with("cost per body per step"))
        .and_then(|l| l.split(" is ").nth(1))
        .and_then(|r| r.split('x').next())
        .and_then(|r| r.trim().parse().ok())
        .unwrap_or_else(|| panic!("no linearity ratio line: {text}"));
    let expected = table[1][5] / table[0][5];
    assert!(
        (ratio - expected).abs() <= 0.005 + expected * (0.05 / table[1][5] + 0.05 / table[0][5]),
        "ratio {ratio} is not {expected} from the rows: {text}"
    );
    let again = rows(&run_ok(&args));
    let iterations = |t: &[[f64; 7]]| t.iter().map(|r| r[6]).collect::<Vec<_>>();
    assert_eq!(
        iterations(&table),
        iterations(&again),
        "iterations per step changed between runs"
    );
}

#[test]
fn bench_refuses_zero_runs_and_a_bad_duration_naming_the_flag() {
    for (args, flag) in [
        (["--repeat=0", "--duration=1"], "--repeat"),
        (["--duration=-1", "--repeat=1"], "--duration"),
        (["--warmup=-1", "--repeat=1"], "--warmup"),
        (["--warmup=NaN", "--repeat=1"], "--warmup"),
    ] {
        let out = bench(&args);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag), "{err}");
    }
}
