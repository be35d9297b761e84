//! Offline bags, replay and figures: a bag written offline replays its own
//! inputs to the same outputs, bit for bit; figures are drawn from a CSV and
//! from a bag, at their stated size.

use crate::common;

use std::path::Path;

use common::{scenario, tmp};
use drillstring_sim::bag::{read_messages, BagWriter};
use drillstring_sim::msgs;
use drillstring_sim::offline::Schedule;
use drillstring_sim::runner::Publication;
use drillstring_sim::Simulator;

/// Runs the default scenario for 1.5 s with `schedule`, into a bag at `dir`.
fn run_to_bag(dir: &Path, schedule: &Schedule) {
    let p = scenario("default", &[]);
    let publication = Publication {
        publish_every: 10,
        clock_every: 10,
        ..Publication::of(&p)
    };
    common::run_to_bag(&p, 1500, schedule, publication, dir);
}

#[test]
fn a_bag_replays_its_own_inputs_to_identical_outputs() {
    // Inputs: a torque step at 0.2 s and a VARD command at 0.5 s.
    let inputs = tmp("inputs");
    let mut b = BagWriter::create(&inputs).unwrap();
    let torque = msgs::SurfaceTorque {
        torque: 4500.0,
        ..Default::default()
    };
    b.write(
        "/rig/surface_torque",
        msgs::SurfaceTorque::TYPE_NAME,
        200_000_000,
        &torque,
    )
    .unwrap();
    let vard = msgs::VardCommand {
        enabled: true,
        amplitude: 8000.0,
        frequency: 60.0,
        ..Default::default()
    };
    b.write(
        "/rig/vard_command",
        msgs::VardCommand::TYPE_NAME,
        500_000_000,
        &vard,
    )
    .unwrap();
    b.finish().unwrap();
    let schedule = Schedule::from_bag(&inputs).unwrap();
    assert_eq!(schedule.len(), 2);
    let (first, second) = (tmp("first"), tmp("second"));
    run_to_bag(&first, &schedule);
    // The first bag holds the inputs it applied; replaying them gives the
    // same bag, message for message, byte for byte.
    run_to_bag(&second, &Schedule::from_bag(&first).unwrap());
    let (a, b) = (
        read_messages(&first).unwrap(),
        read_messages(&second).unwrap(),
    );
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 700);
    assert!(a == b, "replayed outputs differ");
    // And the files themselves: the same bytes, summary section included
    // (mcap before 0.26 wrote its schemas and channels in HashMap order, so
    // two bags of the same run differed).
    let file = |d: &Path| {
        let name = d
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default()
            .to_string();
        std::fs::read(d.join(format!("{name}_0.mcap"))).unwrap()
    };
    assert!(
        file(&first) == file(&second),
        "two bags of the same run differ in bytes"
    );
    // The inputs changed the run: it differs from one without them.
    let none = tmp("none");
    run_to_bag(&none, &Schedule::default());
    assert!(read_messages(&none).unwrap() != a);
    // Applied at the step boundary they were scheduled for.
    let applied: Vec<u64> = a
        .iter()
        .filter(|m| {
            m.type_name == msgs::SurfaceTorque::TYPE_NAME
                || m.type_name == msgs::VardCommand::TYPE_NAME
        })
        .map(|m| m.time_ns)
        .collect();
    assert_eq!(applied, vec![200_000_000, 500_000_000]);
    for d in [inputs, first, second, none] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(
        &b[..8],
        &[0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n']
    );
    (
        u32::from_be_bytes([b[16], b[17], b[18], b[19]]),
        u32::from_be_bytes([b[20], b[21], b[22], b[23]]),
    )
}

#[test]
fn figures_are_drawn_from_a_csv_and_from_a_bag() {
    let bag = tmp("plotbag");
    run_to_bag(&bag, &Schedule::default());
    let csv = tmp("plotcsv").with_extension("csv");
    let p = scenario("thesis_vard", &[]);
    let mut sim = Simulator::new(&p).unwrap();
    let mut text = drillstring_sim::output::csv_header(30, 3, 0) + "\n";
    for _ in 0..400 {
        sim.step().unwrap();
        text += &drillstring_sim::output::Sample::capture(&sim).csv_row();
        text += "\n";
    }
    std::fs::write(&csv, text).unwrap();
    // Both draw the KPI figure (a CSV's KPIs computed here); a CSV adds
    // the hinge forces.
    for (input, expect) in [(bag.clone(), 8usize), (csv.clone(), 9)] {
        let out = tmp("figs");
        let data = drillstring_sim::plot::PlotData::read(&input).unwrap();
        let files = drillstring_sim::plot::draw_all(&data, &out).unwrap();
        assert_eq!(files.len(), expect, "{input:?}");
        for f in &files {
            let len = std::fs::metadata(f).unwrap().len();
            // A drawn 1400 x 900 figure with axes, text and curves compresses
            // to tens of kB; a blank one to a few kB.
            assert!(len > 20_000, "{f:?} is only {len} bytes");
            assert_eq!(png_size(f), drillstring_sim::plot::figures::SIZE);
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    let _ = std::fs::remove_dir_all(&bag);
    let _ = std::fs::remove_file(&csv);
}

#[test]
fn kpis_computed_from_a_csv_are_the_nodes_own_on_the_same_samples() {
    // The default scenario's run as a bag (the node's KPIs, from the bit
    // states every 10 steps) and as a CSV of the same states every 10
    // steps: the KPIs plot computes from the CSV are the node's.
    let bag = tmp("kpibag");
    run_to_bag(&bag, &Schedule::default());
    let p = scenario("default", &[]);
    let mut sim = Simulator::new(&p).unwrap();
    let (n, sk) = (sim.chain().body_count(), sim.chain().stabilizers.len());
    let mut text = drillstring_sim::output::csv_header(n, sk, 0) + "\n";
    text += &drillstring_sim::output::Sample::capture(&sim).csv_row();
    text += "\n";
    for k in 1..=1500 {
        sim.step().unwrap();
        if k % 10 == 0 {
            text += &drillstring_sim::output::Sample::capture(&sim).csv_row();
            text += "\n";
        }
    }
    let csv = tmp("kpicsv").with_extension("csv");
    std::fs::write(&csv, text).unwrap();
    let settings = drillstring_sim::plot::KpiSettings {
        window: p.node.kpi_window,
        bit_radius: p.bit.radius,
        every: 0.01,
    };
    let from_csv = drillstring_sim::plot::PlotData::read_with(&csv, settings).unwrap();
    let from_bag = drillstring_sim::plot::PlotData::read(&bag).unwrap();
    let mut compared = 0;
    for (i, t) in from_bag.kpi_time.iter().enumerate() {
        let Some(j) = from_csv.kpi_time.iter().position(|u| (u - t).abs() < 1e-9) else {
            continue;
        };
        // The CSV prints its numbers in full (shortest round-trip), so the
        // KPIs agree to rounding.
        let (a, b) = (from_csv.stick_slip_index[j], from_bag.stick_slip_index[i]);
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "t {t}: {a} vs {b}"
        );
        let (a, b) = (from_csv.mse[j], from_bag.mse[i]);
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "t {t}: MSE {a} vs {b}"
        );
        compared += 1;
    }
    assert!(compared > 100, "{compared}");
    let _ = std::fs::remove_dir_all(&bag);
    let _ = std::fs::remove_file(&csv);
}
