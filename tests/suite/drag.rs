//! The well and the soft-string torque and drag: the reference well's
//! survey lands where the closed form of vertical + build + hold puts it;
//! the rotating hook load is the buoyed weight's axial part whatever the
//! friction, tripping out and in bracket it; above the kick-off the
//! broomstick's lines coincide; the `drag` command writes its table, CSV
//! and figure; bad wells are refused naming the key.

use drillstring_sim::params::Params;
use drillstring_sim::well::drag::{pieces, study};
use drillstring_sim::well::soft_string::BitLoad;
use std::process::Command;

const WELL: &str = "params/wells/reference_well.yaml";

fn reference() -> Params {
    Params::load(WELL, &[]).unwrap().0
}

#[test]
fn the_reference_well_lands_where_vertical_build_and_hold_put_it() {
    let p = reference();
    let s = &p.well.survey;
    let r = 30.0 / 2.5f64.to_radians(); // build radius, 687.55 m
    let i = 50f64.to_radians();
    let tvd = 800.0 + r * i.sin() + 1600.0 * i.cos();
    let departure = r * (1.0 - i.cos()) + 1600.0 * i.sin();
    let end = s.position(3000.0);
    // The build turns to azimuth 45 deg as it builds (the survey gives
    // 0 deg at 800 m, where the hole is vertical and azimuth means nothing).
    assert!((-end.z - tvd).abs() < 1e-6 * tvd, "TVD {} vs {tvd}", -end.z);
    assert!((end.x.hypot(end.y) - departure).abs() < 1e-6 * departure);
    assert!((end.y.atan2(end.x).to_degrees() - 45.0).abs() < 1e-9);
    eprintln!(
        "TD: TVD {:.2} m, departure {:.2} m",
        -end.z,
        end.x.hypot(end.y)
    );
}

#[test]
fn rotating_the_hook_carries_the_weights_axial_part_and_tripping_brackets_it() {
    let p = reference();
    let w = pieces(&p);
    let r = 30.0 / 2.5f64.to_radians();
    let i = 50f64.to_radians();
    // Integral of cos I over each piece: pipe 0-2700 m (800 vertical, the
    // 600 m build, 1300 m held), heavy-weight and collars held at 50 deg.
    let axial = w[0].weight * (800.0 + r * i.sin() + 1300.0 * i.cos())
        + (w[1].weight * 100.0 + w[2].weight * 200.0) * i.cos();
    let d = study(&p, &[0.0, 0.1, 0.25, 0.4], BitLoad::default(), 10);
    for s in &d.surface {
        assert!(
            (s.rotating - axial).abs() < 1e-6 * axial,
            "mu {}: {} vs {axial}",
            s.friction,
            s.rotating
        );
        if s.friction == 0.0 {
            assert!(
                (s.trip_out - axial).abs() < 1e-6 * axial
                    && (s.trip_in - axial).abs() < 1e-6 * axial
            );
            assert_eq!(s.torque_off_bottom, 0.0);
        } else {
            assert!(s.trip_out > s.rotating && s.rotating > s.trip_in);
            assert!(s.torque_off_bottom > 0.0);
        }
    }
    for pair in d.surface.windows(2) {
        assert!(pair[1].trip_out > pair[0].trip_out && pair[1].trip_in < pair[0].trip_in);
        assert!(pair[1].torque_off_bottom > pair[0].torque_off_bottom);
    }
    // Above the kick-off the hole is vertical: no wall, no friction.
    for (out, inn) in &d.broomstick {
        for (k, depth) in d.depths.iter().enumerate() {
            if *depth <= 800.0 {
                assert!(
                    (out[k] - inn[k]).abs() < 1e-9 * out[k].abs().max(1.0),
                    "{depth} m"
                );
            }
        }
    }
}

#[test]
fn the_drag_command_writes_its_table_csv_and_broomstick() {
    let dir = std::env::temp_dir().join(format!("ds_drag_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_drillstring_sim"))
        .args([
            "drag",
            "--params",
            WELL,
            "--friction",
            "0.2,0.3",
            "--output-dir",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("trip out")
            && stdout
                .lines()
                .filter(|l| l.trim_start().starts_with("0."))
                .count()
                == 2,
        "{stdout}"
    );
    let csv = std::fs::read_to_string(dir.join("drag_profiles.csv")).unwrap();
    assert!(
        csv.lines().count() > 2 * 3000,
        "a row per metre per friction factor"
    );
    let png = std::fs::read(dir.join("broomstick.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let (w, h) = (
        u32::from_be_bytes(png[16..20].try_into().unwrap()),
        u32::from_be_bytes(png[20..24].try_into().unwrap()),
    );
    assert_eq!((w, h), (1400, 900));
    let bad = Command::new(env!("CARGO_BIN_EXE_drillstring_sim"))
        .args(["drag", "--params", WELL, "--friction", "-0.1"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--friction -0.1"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn wells_that_cannot_be_right_are_refused_naming_the_key() {
    let cases: [(&[&str], &[&str]); 6] = [
        (
            &["well.survey.azimuth=[0.0, 0.0]"],
            &["well.survey.azimuth", "2 values for the 4 stations"],
        ),
        (
            &["well.survey.md=[0.0, 800.0, 700.0, 3000.0]"],
            &["well.survey.md", "station 2", "not below"],
        ),
        (
            &["well.survey.md=[0.0, 800.0, 810.0, 3000.0]"],
            &["well.survey.md", "dogleg severity", "deg/30 m"],
        ),
        (
            &["well.hole.diameters=[0.2244, 0.16]"],
            &["well.hole.diameters", "section `pipe`", "tool joints"],
        ),
        (
            &["well.hole.bottoms=[]"],
            &["well.hole.diameters", "one diameter more"],
        ),
        // 30 m pipe bodies in the 2.5 deg / 30 m build: their chords sit
        // 30^2 kappa / 8 = 0.164 m inside the axis, past the tool joints'
        // (0.2244 - 0.168) / 2 = 0.0282 m clearance in the casing; the
        // longest that fits is sqrt(8 c / kappa) = 12.45 m.
        (
            &["well.wall_contact=true"],
            &[
                "string.sections.pipe.segment_length",
                "= 30.0",
                "0.1636 m inside",
                "0.0282 m clearance",
                "shorter than 12.45 m",
            ],
        ),
    ];
    for (sets, needles) in cases {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let e = Params::load(WELL, &sets).unwrap_err().to_string();
        for n in needles {
            assert!(e.contains(n), "{sets:?}: {e:?} lacks {n:?}");
        }
    }
}
