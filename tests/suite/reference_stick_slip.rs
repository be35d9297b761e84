//! Stick-slip of the whole string in the reference well (3000 m, built to
//! 50 deg, wall friction on every body): on bottom with velocity-weakening
//! bit friction under the stiff speed loop, the bit sticks and slips at low
//! rpm with a period at the string's first torsional period (top clamped,
//! bit free), and at high rpm with a light WOB the start-up's torsional
//! ringing dies out: the bit turns smoothly.

use crate::common;

use common::{bit_speeds_to as bit_speeds, crossing_frequency, scenario, LONG_STEP};
use drillstring_sim::Simulator;

const SCENARIO: &str = "wells/reference_stick_slip";

/// (min, max, mean) of the bit speed over [t0, t1].
fn range(samples: &[(f64, f64)], t0: f64, t1: f64) -> (f64, f64, f64) {
    let w: Vec<f64> = samples
        .iter()
        .filter(|(t, _)| *t >= t0 && *t <= t1)
        .map(|s| s.1)
        .collect();
    let lo = w.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (lo, hi, w.iter().sum::<f64>() / w.len() as f64)
}

/// The string's first torsional period with the top clamped and the bit
/// free, as the drive's design computes it (s).
fn first_torsional_period(sim: &Simulator) -> f64 {
    let w = sim
        .model()
        .top_drive
        .as_ref()
        .map_or(f64::NAN, |t| t.stick_slip_frequency);
    2.0 * std::f64::consts::PI / w
}

#[test]
fn at_60_rpm_the_bit_sticks_and_slips_at_the_strings_first_torsional_period() {
    sticks_and_slips(&[]);
}

#[test]
fn at_the_long_step_the_bit_still_sticks_and_slips() {
    sticks_and_slips(&LONG_STEP);
}

#[test]
fn at_the_long_step_the_bit_still_turns_smoothly_at_200_rpm() {
    turns_smoothly(&LONG_STEP);
}

fn sticks_and_slips(step: &[&str]) {
    let p = scenario(SCENARIO, step);
    let setpoint = p.top_drive.speed_setpoint;
    let mut sim = Simulator::new(&p).expect("simulator");
    let t1 = first_torsional_period(&sim);
    // The first stick, from the start on bottom, lasts about 8 s; from 10 s
    // the cycle repeats (about four periods to 40 s).
    let s = bit_speeds(&mut sim, 40.0);
    let (lo, hi, _) = range(&s, 10.0, 40.0);
    let late: Vec<(f64, f64)> = s.iter().copied().filter(|(t, _)| *t >= 10.0).collect();
    let (t, w): (Vec<f64>, Vec<f64>) = late.iter().map(|&(t, w)| (t, w - setpoint)).unzip();
    let period = 1.0 / crossing_frequency(&t, &w);
    eprintln!(
        "reference well, 60 rpm, 100 kN, {step:?}: bit {lo:.3} to {hi:.2} rad/s (setpoint {setpoint:.3}), period {period:.3} s, first torsional period {t1:.3} s (ratio {:.3})",
        period / t1
    );
    // Sticks: the bit all but stops (the regularised friction lets it
    // creep at a few per cent of the setpoint while stuck).
    assert!(lo < 0.1 * setpoint, "the bit never sticks: min {lo}");
    // Slips: the wound-up string releases it to above twice the setpoint.
    assert!(hi > 2.0 * setpoint, "the bit never slips: max {hi}");
    // The stick-slip period sits at 1 to 1.6 times the first torsional
    // period: the string swings as its first mode while the bit slips, and
    // the sticks lengthen the cycle.
    let ratio = period / t1;
    assert!((1.0..=1.6).contains(&ratio), "period {period} vs {t1}");
}

#[test]
fn at_200_rpm_with_a_light_wob_the_bit_turns_smoothly() {
    turns_smoothly(&[]);
}

fn turns_smoothly(step: &[&str]) {
    // 21 rad/s with 50 kN on the bit (the hung 770.2 kN less 50 kN): the
    // bit's friction is at its dynamic level and no longer weakens with
    // speed, so nothing feeds the torsional mode and the start-up's ringing
    // decays with the string's damping (hinge damping at 5 % of critical,
    // mud drag).
    let mut set = vec![
        "top_drive.speed_setpoint=21.0",
        "initial.angular_velocity=21.0",
        "top.hook_load=720200.0",
    ];
    set.extend_from_slice(step);
    let p = scenario(SCENARIO, &set);
    let mut sim = Simulator::new(&p).expect("simulator");
    let s = bit_speeds(&mut sim, 90.0);
    let (lo1, hi1, _) = range(&s, 30.0, 45.0);
    let (lo2, hi2, mean) = range(&s, 75.0, 90.0);
    let index = (hi2 - lo2) / (2.0 * mean);
    eprintln!(
        "reference well, 200 rpm, 50 kN, {step:?}: bit swing {:.2} rad/s over 30-45 s, {:.2} over 75-90 s; index {index:.3}, mean {mean:.3}",
        hi1 - lo1,
        hi2 - lo2
    );
    // A limit cycle keeps its amplitude; this decays, by a factor 0.16 over
    // the 45 s (about 4 % of critical on the 6.5 s mode); at most half is
    // asserted, which a self-sustained oscillation cannot meet.
    assert!(hi2 - lo2 < 0.5 * (hi1 - lo1), "the ringing does not decay");
    // And the bit turns smoothly: within 10 % of its mean.
    assert!(index < 0.1, "index {index}");
    assert!((mean / 21.0 - 1.0).abs() < 0.02, "mean bit speed {mean}");
}
