//! Sweeps: every point's row is what a single run of the same overrides
//! gives, bit for bit, whatever the number of workers; a sweep cut short
//! resumes, running only the points not yet written; a point whose
//! parameters are refused is a failed row with the reason, and the sweep
//! goes on.

use drillstring_sim::sweep::{points, run_point, Axis, Sweep, METRICS};

fn sweep(grid: &[&str]) -> Sweep {
    Sweep {
        params: "params/default.yaml".into(),
        set: vec![],
        axes: grid.iter().map(|g| Axis::parse(g).unwrap()).collect(),
        duration: 0.3,
        metrics: METRICS.iter().map(|(m, _)| m.to_string()).collect(),
    }
}

fn tmp(name: &str) -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("ds_sweep_{}_{name}.csv", std::process::id()));
    let _ = std::fs::remove_file(&p);
    p
}

#[test]
fn rows_are_single_runs_bit_for_bit_on_any_number_of_workers() {
    let s = sweep(&["top.surface_torque=1000:5000:3", "bit.cg_offset=0.0:0.01:2"]);
    let (one, two) = (tmp("one"), tmp("two"));
    let a = s.run(&one, 1, || {}).unwrap();
    let b = s.run(&two, 2, || {}).unwrap();
    assert_eq!((a.points, a.run, a.failed), (6, 6, 0));
    assert_eq!(b.run, 6);
    let text = std::fs::read_to_string(&one).unwrap();
    assert_eq!(text, std::fs::read_to_string(&two).unwrap());
    let all = points(&s.axes);
    for (i, line) in text.lines().skip(1).enumerate() {
        let direct = run_point(&s.params, &s.set, &s.axes, &all[i], s.duration);
        assert_eq!(line, s.row(i, &all[i], &direct));
    }
    // The grid reaches the physics: more torque, faster bit.
    let rpm: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap().parse().unwrap())
        .collect();
    assert!(rpm[0] < rpm[2] && rpm[2] < rpm[4], "{rpm:?}");
}

#[test]
fn a_sweep_cut_short_resumes_with_only_the_points_not_written() {
    let s = sweep(&["top.surface_torque=1000:4000:4"]);
    let out = tmp("resume");
    s.run(&out, 2, || {}).unwrap();
    let full = std::fs::read_to_string(&out).unwrap();
    // A crash after three rows, in the middle of writing the fourth.
    let lines: Vec<&str> = full.lines().collect();
    let cut = format!(
        "{}\n{}\n{}\n{}\n{}",
        lines[0],
        lines[1],
        lines[3],
        lines[4],
        &lines[2][..5]
    );
    std::fs::write(&out, cut).unwrap();
    let ran = std::sync::atomic::AtomicUsize::new(0);
    let r = s
        .run(&out, 2, || {
            ran.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })
        .unwrap();
    assert_eq!((r.run, r.skipped), (1, 3));
    assert_eq!(ran.into_inner(), 1);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), full);
    // Another grid cannot resume into this file.
    let e = sweep(&["top.surface_torque=1000:4000:4", "mud.lateral_drag=0:1:2"])
        .run(&out, 1, || {})
        .unwrap_err();
    assert!(e.to_string().contains("another sweep"), "{e}");
}

#[test]
fn a_refused_point_is_a_failed_row_and_the_sweep_goes_on() {
    let s = sweep(&["stabilizers.clearance=-0.001:0.001:3"]);
    let out = tmp("failed");
    let r = s.run(&out, 2, || {}).unwrap();
    assert_eq!((r.run, r.failed), (3, 1));
    let text = std::fs::read_to_string(&out).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(
        rows[0].contains(",failed,") && rows[0].contains("stabilizers.clearance"),
        "{}",
        rows[0]
    );
    assert!(rows[1].contains(",ok,") && rows[2].contains(",ok,"));
}

#[test]
fn grid_axes_are_parsed_or_refused_by_name() {
    let a = Axis::parse("string.segments=10:30:3").unwrap();
    assert_eq!(a.values, vec![10.0, 20.0, 30.0]);
    assert_eq!(Axis::parse("x=2:9:1").unwrap().values, vec![2.0]);
    for bad in ["nokey", "k=1:2", "k=1:nan:3", "k=1:2:0"] {
        let e = Axis::parse(bad).unwrap_err().to_string();
        assert!(e.contains(bad), "{e}");
    }
}

#[test]
fn a_two_axis_sweep_is_mapped_and_a_one_axis_one_is_refused() {
    use drillstring_sim::plot::sweep_map::draw;
    let s = sweep(&["top.surface_torque=1000:3000:3", "bit.cg_offset=0.0:0.01:2"]);
    let out = tmp("map");
    s.run(&out, 2, || {}).unwrap();
    let png = out.with_extension("png");
    draw(&out, "max_stabilizer_reaction", Some(100.0), &png).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    let size = (
        u32::from_be_bytes(bytes[16..20].try_into().unwrap()),
        u32::from_be_bytes(bytes[20..24].try_into().unwrap()),
    );
    assert_eq!(size, (1400, 900));
    let e = draw(&out, "no_such_metric", None, &png)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no_such_metric"), "{e}");
    let one = tmp("map1");
    sweep(&["top.surface_torque=1000:3000:2"])
        .run(&one, 1, || {})
        .unwrap();
    let e = draw(&one, "max_wob", None, &png).unwrap_err().to_string();
    assert!(e.contains("exactly two axes"), "{e}");
}

#[test]
fn mse_and_whirl_follow_their_definitions() {
    use drillstring_sim::output::Sample;
    use drillstring_sim::params::Params;
    use drillstring_sim::Simulator;
    let index = |name: &str| METRICS.iter().position(|(m, _)| *m == name).unwrap();
    // Teale: MSE = W / A + 2 pi N T / (A R), from the second half's means
    // of the samples simulate writes (2 pi N = omega).
    let (duration, path) = (8.0, "params/drilling.yaml");
    let values = run_point(path, &[], &[], &[], duration).expect("the point runs");
    let (p, _) = Params::load(path, &[]).unwrap();
    let mut sim = Simulator::new(&p).unwrap();
    let steps = (duration / p.simulation.time_step).round() as u64;
    let (mut w, mut t, mut r, mut om, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in 0..steps {
        sim.step().unwrap();
        if 2 * k >= steps {
            let s = Sample::capture(&sim);
            w += s.wob;
            t += s.tob;
            r += s.rop;
            om += s.bodies.last().unwrap().omega;
            n += 1.0;
        }
    }
    let area = std::f64::consts::PI * p.bit.radius * p.bit.radius;
    let mse = (w / n) / area + (om / n) * (t / n) / (area * (r / n));
    let got = values[index("mse")];
    assert!(
        mse > 0.0 && ((got - mse) / mse).abs() < 1e-9,
        "{got} vs {mse}"
    );
    // An unbalanced bit whirls forward, synchronously with its spin: the
    // centre's orbit follows the centrifugal force of the offset mass.
    let values = run_point("params/thesis_unbalance.yaml", &[], &[], &[], 2.0).expect("runs");
    let whirl = values[index("whirl_ratio")];
    assert!((whirl - 1.0).abs() < 0.01, "{whirl}");
    assert_eq!(values[index("bit_bounces")], 0.0);
}

#[test]
fn a_parquet_table_holds_the_csvs_rows_column_by_column() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    // A refused point (past the rated torque) gives nulls and a reason
    // with commas and quotes in it.
    let s = sweep(&[
        "top.surface_torque=1000:70000:2",
        "bit.cg_offset=0.0:0.01:2",
    ]);
    let csv = tmp("pq");
    s.run(&csv, 2, || {}).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let pq = csv.with_extension("parquet");
    drillstring_sim::sweep_parquet::write(&s, &text, &pq).unwrap();
    let reader = SerializedFileReader::new(std::fs::File::open(&pq).unwrap()).unwrap();
    let names: Vec<String> = reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    assert_eq!(names.join(","), text.lines().next().unwrap());
    let rows: Vec<_> = reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| r.unwrap())
        .collect();
    let lines: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 4);
    let mut failed = 0;
    for (row, line) in rows.iter().zip(&lines) {
        let fields: Vec<&str> = line.splitn(names.len(), ',').collect();
        for ((_, value), text) in row.get_column_iter().zip(&fields) {
            match value {
                Field::Long(i) => assert_eq!(i.to_string(), *text),
                Field::Double(x) => assert_eq!(x.to_bits(), text.parse::<f64>().unwrap().to_bits()),
                Field::Str(v) => assert_eq!(*v, text.trim_matches('"').replace("\"\"", "\"")),
                Field::Null => assert!(text.is_empty(), "{text}"),
                other => panic!("unexpected {other:?}"),
            }
        }
        failed += usize::from(fields[3] == "failed");
    }
    assert_eq!(failed, 2);
}

/// In a curved hole the lateral metrics are measured across the hole's
/// axis, as the outputs give them: the pipe lying on the wall of the
/// build-and-hold well is off the axis by its clearance (plus the wall's
/// compliance), not by the well's departure from the vertical.
#[test]
fn in_a_curved_hole_the_lateral_metrics_are_across_the_holes_axis() {
    use drillstring_sim::output::Sample;
    use drillstring_sim::params::Params;
    use drillstring_sim::Simulator;
    let index = |name: &str| METRICS.iter().position(|(m, _)| *m == name).unwrap();
    let (duration, path) = (0.2, "params/wells/build_and_hold.yaml");
    let values = run_point(path, &[], &[], &[], duration).expect("the point runs");
    let (p, _) = Params::load(path, &[]).unwrap();
    let mut sim = Simulator::new(&p).unwrap();
    let steps = (duration / p.simulation.time_step).round() as u64;
    let mut largest = 0.0f64;
    for _ in 0..steps {
        sim.step().unwrap();
        let s = Sample::capture(&sim);
        for b in &s.bodies {
            largest = largest.max(b.x.hypot(b.y));
        }
    }
    let got = values[index("max_lateral_displacement")];
    // The same quantity as the samples' largest offset, to rounding.
    assert!((got - largest).abs() < 1e-12, "{got} vs {largest}");
    // The string's clearance (its tool joints in the 8 1/2 in hole) and
    // what the wall's stiffness lets it in: a few millimetres at most.
    let sec = &p.string.sections[0];
    let contact = sec.tool_joint_diameter.unwrap_or(sec.outer_diameter);
    let clearance =
        p.well.hole.diameters.iter().fold(0.0f64, |a, d| a.max(*d)) / 2.0 - contact / 2.0;
    assert!(
        got > 0.5 * clearance && got < clearance + 0.005,
        "{got} vs clearance {clearance}"
    );
}
