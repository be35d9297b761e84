//! `drillstring_sim`: the offline command line (no DDS): simulate a params
//! file to CSV or a bag, benchmark, modal analysis, Campbell diagram, plots.

use std::io::{BufWriter, IsTerminal, Write};

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use drillstring_sim::bag::recorder::{output_record, Topics};
use drillstring_sim::bag::BagWriter;
use drillstring_sim::offline::{self, Schedule};
use drillstring_sim::output::{csv_header, Sample};
use drillstring_sim::runner::{steps_per_period, Publication};
use drillstring_sim::{Params, Simulator};

#[derive(Parser)]
#[command(
    name = "drillstring_sim",
    version,
    about = "Coupled axial-lateral-torsional drillstring simulator (offline tools)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the physics core on a params file and write the sampled series.
    Simulate {
        /// ROS 2 params YAML file.
        #[arg(long, default_value = "params/default.yaml")]
        params: String,
        /// Override a parameter: key=value (YAML syntax for the value).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Sim time to run (s).
        #[arg(long)]
        duration: f64,
        /// Output: FILE.csv (the CSV contract), or NAME.mcap (a rosbag2 bag
        /// directory NAME/ with NAME_0.mcap and metadata.yaml, like the node's).
        #[arg(long)]
        output: String,
        /// Sample rate in sim-time Hz (CSV default: every step; bag default:
        /// node.publish_rate).
        #[arg(long)]
        rate: Option<f64>,
        /// Replay the inputs (surface torque, hook load, VARD commands, speed
        /// setpoints) of a recorded bag at the sim times they were applied.
        #[arg(long)]
        inputs: Option<String>,
        /// Namespace of the topics in a written bag.
        #[arg(long, default_value = "/drillstring")]
        namespace: String,
    },
    /// Natural frequencies, damping ratios and mode shapes of the string
    /// linearised about its static equilibrium.
    Modes {
        #[arg(long, default_value = "params/default.yaml")]
        params: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Number of modes to list (lowest first).
        #[arg(long, default_value_t = 12)]
        count: usize,
        /// Write mode shapes to this file (.csv or .json).
        #[arg(long)]
        output: Option<String>,
    },
    /// Real-time factor of the default scenario at several segment counts
    /// (one core; figures, not a pass/fail test).
    Bench {
        #[arg(long, default_value = "params/default.yaml")]
        params: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Segment counts to run.
        #[arg(long, value_delimiter = ',', default_value = "30,100,300")]
        segments: Vec<usize>,
        /// Sim seconds per run (after the warm-up, which is not timed).
        #[arg(long, default_value_t = 4.0)]
        duration: f64,
        /// Sim seconds run before the timing starts: the start from the
        /// static equilibrium (a string spinning up against the wall's
        /// static friction costs several Newton iterations a step for its
        /// first second or so) is then left out, so that the figure is
        /// the steady state's.
        #[arg(long, default_value_t = 0.5)]
        warmup: f64,
        /// Timed runs per segment count: the best and the median are
        /// printed (the machine may be shared; the best is the machine's,
        /// the median what a busy one gives).
        #[arg(long, default_value_t = 5)]
        repeat: usize,
    },
    /// Figures (PNG) from a run: a CSV written by simulate, or a bag.
    Plot {
        /// simulate's CSV, a bag directory or a .mcap file.
        #[arg(long)]
        input: String,
        /// Directory for the PNG files.
        #[arg(long)]
        output_dir: String,
        /// For a CSV (which carries no KPIs): the KPI window (s) and the
        /// bit radius (m) to compute them with; a bag has the node's own.
        #[arg(long, default_value_t = 20.0)]
        kpi_window: f64,
        #[arg(long, default_value_t = 0.108)]
        bit_radius: f64,
    },
    /// Print the parameter table of docs/parameters.md (from the schema).
    ParamsTable,
    /// Campbell diagram: lateral natural frequencies against rotary speed,
    /// with the 1x and 3x excitation lines and the critical speeds.
    Campbell {
        #[arg(long, default_value = "params/default.yaml")]
        params: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Rotary speed sweep FROM:TO:STEP in rpm.
        #[arg(long, default_value = "0:300:10")]
        rpm: String,
        /// Number of lateral branches per whirl direction.
        #[arg(long, default_value_t = 6)]
        count: usize,
        /// PNG file for the diagram.
        #[arg(long)]
        output: Option<String>,
    },
    /// Static torque and drag (soft string, Johancsik 1984) of the string in
    /// its well for several friction factors: hook loads tripping out and
    /// in and rotating, surface torque off and on bottom, with the model's
    /// own static hook load beside them in a vertical hole; optionally the
    /// profiles (CSV) and the broomstick plot (PNG).
    Drag {
        #[arg(long, default_value = "params/default.yaml")]
        params: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Friction factors (default: 0.1, 0.2, 0.3, 0.4 and well.friction).
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        friction: Vec<f64>,
        /// Weight on bit for "on bottom" (N).
        #[arg(long, default_value_t = 100.0e3)]
        wob: f64,
        /// Torque on bit for "on bottom" (N m).
        #[arg(long, default_value_t = 5.0e3)]
        tob: f64,
        /// Directory for drag_profiles.csv and broomstick.png.
        #[arg(long)]
        output_dir: Option<String>,
    },
    /// Run a grid of parameter overrides on all cores: one CSV row per
    /// point with its metrics (a failed point is recorded with its reason);
    /// re-running with the same --output resumes, skipping the points done.
    Sweep {
        #[arg(long, default_value = "params/default.yaml")]
        params: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// An axis KEY=START:STOP:COUNT (repeat for more axes).
        #[arg(long, required = true)]
        grid: Vec<String>,
        /// Sim time per point (s).
        #[arg(long)]
        duration: f64,
        /// Metrics to write (default: all of them).
        #[arg(long)]
        metric: Vec<String>,
        /// The table to write (or resume): FILE.csv, or FILE.parquet (with
        /// FILE.parquet.csv beside it, the CSV it resumes from).
        #[arg(long)]
        output: String,
        /// Worker threads (default: every core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Draw the map of a two-axis sweep into this PNG.
        #[arg(long)]
        map: Option<String>,
        /// The metric the map colours by (default: the first written).
        #[arg(long)]
        map_metric: Option<String>,
        /// Outline the cells whose metric is at least this (a boundary).
        #[arg(long, allow_negative_numbers = true)]
        boundary: Option<f64>,
    },
    /// Bag maintenance.
    Bag {
        #[command(subcommand)]
        command: BagCommand,
    },
}

#[derive(Subcommand)]
enum BagCommand {
    /// Complete a bag whose recorder was killed (kill -9, power loss): keep
    /// every message the MCAP file holds whole, write its summary and
    /// footer and a matching metadata.yaml; the damaged file is kept as
    /// NAME_0.mcap.damaged. A finished bag is left as it is.
    Repair {
        /// The bag directory.
        dir: String,
    },
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Simulate {
            params,
            set,
            duration,
            output,
            rate,
            inputs,
            namespace,
        } => simulate(
            &params,
            &set,
            duration,
            &output,
            rate,
            inputs.as_deref(),
            &namespace,
        ),
        Command::Modes {
            params,
            set,
            count,
            output,
        } => modes(&params, &set, count, output.as_deref()),
        Command::Bench {
            params,
            set,
            segments,
            duration,
            warmup,
            repeat,
        } => bench(&params, &set, &segments, duration, warmup, repeat),
        Command::Plot {
            input,
            output_dir,
            kpi_window,
            bit_radius,
        } => plot(&input, &output_dir, kpi_window, bit_radius),
        Command::ParamsTable => {
            print!("{}", drillstring_sim::params::spec::markdown_table());
            Ok(())
        }
        Command::Campbell {
            params,
            set,
            rpm,
            count,
            output,
        } => campbell(&params, &set, &rpm, count, output.as_deref()),
        Command::Bag {
            command: BagCommand::Repair { dir },
        } => repair(&dir),
        Command::Sweep {
            params,
            set,
            grid,
            duration,
            metric,
            output,
            jobs,
            map,
            map_metric,
            boundary,
        } => sweep(&params, &set, &grid, duration, &metric, &output, jobs).and_then(
            |(first, table)| match map {
                Some(png) => {
                    let m = map_metric.unwrap_or(first);
                    drillstring_sim::plot::sweep_map::draw(
                        std::path::Path::new(&table),
                        &m,
                        boundary,
                        std::path::Path::new(&png),
                    )?;
                    println!("wrote {png}");
                    Ok(())
                }
                None => Ok(()),
            },
        ),
        Command::Drag {
            params,
            set,
            friction,
            wob,
            tob,
            output_dir,
        } => drag(&params, &set, &friction, wob, tob, output_dir.as_deref()),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}

fn sweep(
    params: &str,
    set: &[String],
    grid: &[String],
    duration: f64,
    metric: &[String],
    output: &str,
    jobs: Option<usize>,
) -> Result<(String, String)> {
    use drillstring_sim::sweep::Sweep;
    let sweep = Sweep::new(params, set, grid, duration, metric)?;
    // A Parquet table is written at the end from the CSV the sweep keeps
    // beside it to resume from (Parquet cannot be appended to row by row).
    let parquet = output.ends_with(".parquet");
    let table = if parquet {
        format!("{output}.csv")
    } else {
        output.to_string()
    };
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let total = drillstring_sim::sweep::points(&sweep.axes).len() as u64;
    let bar = if std::io::stderr().is_terminal() {
        indicatif::ProgressBar::new(total)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let started = std::time::Instant::now();
    let summary = sweep.run(std::path::Path::new(&table), jobs, || bar.inc(1))?;
    if parquet {
        let csv = std::fs::read_to_string(&table).with_context(|| format!("reading {table}"))?;
        drillstring_sim::sweep_parquet::write(&sweep, &csv, std::path::Path::new(output))?;
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    println!(
        "{} points: {} run ({} failed), {} already done; {wall:.2} s on {jobs} workers ({:.2} points/s); wrote {output}",
        summary.points,
        summary.run,
        summary.failed,
        summary.skipped,
        summary.run as f64 / wall.max(1e-9)
    );
    Ok((sweep.metrics[0].clone(), table))
}

fn drag(
    path: &str,
    set: &[String],
    friction: &[f64],
    wob: f64,
    tob: f64,
    output_dir: Option<&str>,
) -> Result<()> {
    use drillstring_sim::well::drag::study;
    use drillstring_sim::well::soft_string::BitLoad;
    let (params, _) = Params::load(path, set)?;
    let mut frictions = if friction.is_empty() {
        vec![0.1, 0.2, 0.3, 0.4, params.well.friction]
    } else {
        friction.to_vec()
    };
    for f in &frictions {
        if !(f.is_finite() && (0.0..=2.0).contains(f)) {
            bail!("--friction {f}: allowed are friction factors in [0, 2]");
        }
    }
    if !(wob.is_finite() && tob.is_finite()) {
        bail!("--wob {wob} and --tob {tob} must be finite");
    }
    frictions.sort_by(f64::total_cmp);
    frictions.dedup();
    let d = study(&params, &frictions, BitLoad { wob, tob }, 40);
    // The model's own statics: hung off bottom, not rotating (friction
    // plays no part at rest); in a curved hole it needs the wall.
    let model_hook = if params.well.survey.is_vertical() || params.well.wall.is_some() {
        let mut quiet = params.clone();
        quiet.initial.static_equilibrium = true;
        Simulator::new(&quiet)
            .map(|s| format!("{:.1} kN", s.last_forces().top_axial_force / 1e3))
            .unwrap_or_else(|e| format!("({e})"))
    } else {
        "n/a (in a curved hole the string needs the wall: well.wall_contact:=true)".into()
    };
    println!(
        "string {:.0} m in {} sections; hook loads kN, torques kN m; on bottom: WOB {:.0} kN, TOB {:.1} kN m",
        params.string.length,
        params.string.sections.len(),
        wob / 1e3,
        tob / 1e3
    );
    println!("model statics, hung off bottom: {model_hook}");
    println!(
        "{:>8} {:>10} {:>10} {:>10} {:>10} {:>12} {:>12}",
        "friction", "trip out", "trip in", "rotating", "on bottom", "torque off", "torque on"
    );
    for s in &d.surface {
        println!(
            "{:>8.2} {:>10.1} {:>10.1} {:>10.1} {:>10.1} {:>12.2} {:>12.2}",
            s.friction,
            s.trip_out / 1e3,
            s.trip_in / 1e3,
            s.rotating / 1e3,
            s.hook_on_bottom / 1e3,
            s.torque_off_bottom / 1e3,
            s.torque_on_bottom / 1e3
        );
    }
    if let Some(dir) = output_dir {
        let dir = std::path::Path::new(dir);
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let csv = dir.join("drag_profiles.csv");
        let mut w = BufWriter::new(
            std::fs::File::create(&csv).with_context(|| format!("creating {}", csv.display()))?,
        );
        writeln!(w, "friction,md,tension_trip_out,tension_trip_in,tension_rotating,torque_off_bottom,tension_on_bottom,torque_on_bottom")?;
        for (s, set) in d.surface.iter().zip(&d.profiles) {
            let [out, inn, rot, on] = set;
            for (((a, b), c), e) in out.iter().zip(inn).zip(rot).zip(on) {
                writeln!(
                    w,
                    "{},{},{},{},{},{},{},{}",
                    s.friction,
                    a.md,
                    a.tension,
                    b.tension,
                    c.tension,
                    c.torque,
                    e.tension,
                    e.torque
                )?;
            }
        }
        w.flush()?;
        let png = dir.join("broomstick.png");
        drillstring_sim::plot::drag::broomstick(&d, &png)?;
        println!("wrote {} and {}", csv.display(), png.display());
    }
    Ok(())
}

fn repair(dir: &str) -> Result<()> {
    use drillstring_sim::bag::repair::Repair;
    match drillstring_sim::bag::repair::repair(std::path::Path::new(dir))
        .with_context(|| format!("repairing {dir}"))?
    {
        Repair::Intact { file } => println!("{}: finished, nothing to repair", file.display()),
        Repair::Repaired {
            file,
            original,
            messages,
            last_time_ns,
            stopped_at,
        } => {
            let last =
                last_time_ns.map_or("none".to_string(), |t| format!("{:.3} s", t as f64 * 1e-9));
            println!(
                "{}: rewritten with {messages} messages (last at {last}); reading stopped at: {stopped_at}; the damaged file is kept as {}",
                file.display(),
                original.display()
            );
        }
    }
    Ok(())
}

fn simulate(
    path: &str,
    set: &[String],
    duration: f64,
    output: &str,
    rate: Option<f64>,
    inputs: Option<&str>,
    namespace: &str,
) -> Result<()> {
    if !(duration.is_finite() && duration >= 0.0) {
        bail!("--duration {duration} must be a finite, non-negative number of seconds");
    }
    let (params, _) = Params::load(path, set)?;
    let h = params.simulation.time_step;
    let bag_out = output.ends_with(".mcap");
    if !bag_out && !output.ends_with(".csv") {
        bail!("--output {output}: write FILE.csv or NAME.mcap");
    }
    let every = |r: f64| -> Result<u64> {
        if !(r.is_finite() && r > 0.0) {
            bail!("--rate {r} must be a positive number of Hz");
        }
        if (1.0 / (r * h)).round() < 1.0 {
            bail!(
                "--rate {r} Hz is faster than the time step allows (at most {} Hz)",
                1.0 / h
            );
        }
        Ok(steps_per_period(r, h))
    };
    let schedule = match inputs {
        Some(bag) => {
            let s = Schedule::from_bag(std::path::Path::new(bag))
                .with_context(|| format!("reading inputs from {bag}"))?;
            eprintln!("replaying {} inputs from {bag}", s.len());
            s
        }
        None => Schedule::default(),
    };
    let sim = Simulator::new(&params).context("building the simulator")?;
    let total = (duration / h).round() as u64;
    let bar = progress(total);
    let publication = Publication {
        publish_every: every(rate.unwrap_or(params.node.publish_rate))?,
        clock_every: every(params.node.clock_rate)?,
        ..Publication::of(&params)
    };
    let sim = if bag_out {
        let dir = std::path::PathBuf::from(output.trim_end_matches(".mcap"));
        let mut bag = BagWriter::create(&dir)?;
        let topics = Topics::new(namespace, |n| n.to_string());
        for (topic, depth) in topics.offered_depths() {
            bag.set_offered_depth(topic, *depth);
        }
        let sim = offline::run(
            sim,
            total,
            &schedule,
            publication,
            &params.node.frame_id,
            |o| {
                let it = output_record(o, &topics)?;
                bag.write_cdr(&it.topic, it.type_name, it.time_ns, &it.data)
            },
            |_, k| {
                if k % 1000 == 0 {
                    bar.set_position(k);
                }
                Ok(())
            },
        )?;
        let dir = bag.finish()?;
        bar.finish_and_clear();
        eprintln!("bag written: {}", dir.display());
        sim
    } else {
        let every = match rate {
            Some(r) => every(r)?,
            None => 1,
        };
        let file = std::fs::File::create(output).with_context(|| format!("creating {output}"))?;
        let mut out = BufWriter::new(file);
        let chain = sim.chain();
        writeln!(
            out,
            "{}",
            csv_header(
                chain.body_count(),
                chain.stabilizers.len(),
                chain.wall_contacts.len(),
            )
        )?;
        writeln!(out, "{}", Sample::capture(&sim).csv_row())?;
        let mut io_error = None;
        let sim = offline::run(
            sim,
            total,
            &schedule,
            Publication::NEVER,
            &params.node.frame_id,
            |_| Ok(()),
            |sim, k| {
                if k % every == 0 {
                    if let Err(e) = writeln!(out, "{}", Sample::capture(sim).csv_row()) {
                        io_error.get_or_insert(e);
                    }
                }
                if k % 1000 == 0 {
                    bar.set_position(k);
                }
                Ok(())
            },
        )?;
        if let Some(e) = io_error {
            return Err(e).with_context(|| format!("writing {output}"));
        }
        bar.finish_and_clear();
        out.flush()?;
        sim
    };
    let st = sim.stats();
    eprintln!(
        "simulated {duration} s in {total} steps of {h} s; {:.2} Newton iterations per step, {} sub-stepped, {} unconverged (largest final correction {:.1e})",
        st.iterations as f64 / st.steps.max(1) as f64,
        st.substepped_steps,
        st.unconverged_steps,
        st.worst_correction
    );
    Ok(())
}

fn progress(total: u64) -> indicatif::ProgressBar {
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(total);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({eta} left)",
        ) {
            bar.set_style(style);
        }
        bar
    } else {
        indicatif::ProgressBar::hidden()
    }
}

fn modes(path: &str, set: &[String], count: usize, output: Option<&str>) -> Result<()> {
    let (params, _) = Params::load(path, set)?;
    let modes = match drillstring_sim::modal::natural_modes(&params) {
        Ok(m) => m,
        Err(e @ drillstring_sim::modal::ModalError::Buckled { .. }) => {
            eprintln!("{e}");
            std::process::exit(3);
        }
        Err(e) => return Err(e.into()),
    };
    let shown: Vec<_> = modes.into_iter().take(count).collect();
    if let Some(path) = output {
        if !(path.ends_with(".csv") || path.ends_with(".json")) {
            bail!("--output {path}: mode shapes are written as .csv or .json");
        }
        let chain = drillstring_sim::model::Chain::new(&params);
        let depths: Vec<f64> = chain.bodies.iter().map(|b| b.centre_depth).collect();
        drillstring_sim::modal::modes::write_shapes(path, &shown, &depths)
            .with_context(|| format!("writing {path}"))?;
    }
    println!(
        "{:>4}  {:>12}  {:>12}  {:<10}  {:>9}  {:>12}",
        "mode", "freq (Hz)", "omega (rad/s)", "direction", "damping", "damped (Hz)"
    );
    for (k, m) in shown.iter().enumerate() {
        if m.rigid {
            println!(
                "{:>4}  {:>12}  {:>12}  {:<10}  rigid-body (or neutrally stable) mode",
                k + 1,
                "0",
                "0",
                m.direction
            );
            continue;
        }
        let zeta = m
            .damping_ratio
            .map_or("-".to_string(), |z| format!("{:.4}", z));
        let fd = m
            .damped_frequency_hz
            .map_or("-".to_string(), |f| format!("{f:.6}"));
        println!(
            "{:>4}  {:>12.6}  {:>12.5}  {:<10}  {:>9}  {:>12}",
            k + 1,
            m.frequency_hz,
            m.omega,
            m.direction,
            zeta,
            fd
        );
    }
    Ok(())
}

fn parse_sweep(text: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = text.split(':').collect();
    let nums: Result<Vec<f64>, _> = parts.iter().map(|p| p.trim().parse::<f64>()).collect();
    let nums =
        nums.map_err(|_| anyhow::anyhow!("--rpm {text}: expected FROM:TO:STEP, numbers in rpm"))?;
    if nums.len() != 3 || !nums.iter().all(|x| x.is_finite()) || nums[2] <= 0.0 || nums[1] < nums[0]
    {
        bail!("--rpm {text}: expected FROM:TO:STEP with FROM <= TO and STEP > 0 (rpm)");
    }
    let count = ((nums[1] - nums[0]) / nums[2]).floor() as usize + 1;
    if count > 10_000 {
        bail!("--rpm {text}: {count} speeds is too many (at most 10000)");
    }
    Ok((0..count).map(|k| nums[0] + k as f64 * nums[2]).collect())
}

fn campbell(
    path: &str,
    set: &[String],
    rpm: &str,
    count: usize,
    output: Option<&str>,
) -> Result<()> {
    let (params, _) = Params::load(path, set)?;
    let rpms = parse_sweep(rpm)?;
    let points = match drillstring_sim::modal::campbell(&params, &rpms, count) {
        Ok(p) => p,
        Err(e @ drillstring_sim::modal::ModalError::Buckled { .. }) => {
            eprintln!("{e}");
            std::process::exit(3);
        }
        Err(e) => return Err(e.into()),
    };
    println!(
        "{:>8}  {:>10}  forward whirl (Hz) | backward whirl (Hz)",
        "rpm", "growth 1/s"
    );
    for p in &points {
        let f: Vec<String> = p.forward_hz.iter().map(|x| format!("{x:.4}")).collect();
        let b: Vec<String> = p.backward_hz.iter().map(|x| format!("{x:.4}")).collect();
        println!(
            "{:>8.1}  {:>10.4}  {} | {}",
            p.rpm,
            p.max_growth_rate,
            f.join(" "),
            b.join(" ")
        );
    }
    let crit = drillstring_sim::modal::critical_speeds(&points, &[1, 3]);
    println!("critical speeds (rpm):");
    for c in &crit {
        println!(
            "  {:>8.1} rpm: {}x line crosses {:?} whirl branch {} at {:.4} Hz",
            c.rpm,
            c.order,
            c.whirl,
            c.branch + 1,
            c.frequency_hz
        );
    }
    if let Some(out) = output {
        drillstring_sim::plot::figures::campbell(&points, &crit, std::path::Path::new(out))?;
        println!("figure: {out}");
    }
    Ok(())
}

fn bench(
    path: &str,
    set: &[String],
    segments: &[usize],
    duration: f64,
    warmup: f64,
    repeat: usize,
) -> Result<()> {
    if !(duration.is_finite() && duration > 0.0) {
        bail!("--duration {duration} must be a positive number of seconds");
    }
    if !(warmup.is_finite() && warmup >= 0.0) {
        bail!("--warmup {warmup} must be a number of seconds, zero or more");
    }
    if repeat == 0 {
        bail!("--repeat 0: at least one timed run is needed");
    }
    println!(
        "drillstring_sim bench: {path}, {duration} s of sim time per run after {warmup} s untimed, best and median of {repeat} runs, one thread"
    );
    println!(
        "{:>8}  {:>10}  {:>10}  {:>10}  {:>12}  {:>14}  {:>10}",
        "bodies", "step (s)", "RTF best", "RTF median", "us per step", "ns/step/body", "iter/step"
    );
    let mut per_body = Vec::new();
    let mut layouts = Vec::new();
    for &n in segments {
        let mut all = set.to_vec();
        all.push(format!("string.segments={n}"));
        // A string of sections is cut by their own segment lengths (it
        // refuses another string.segments): it is timed once, at its own
        // body count.
        let params = match Params::load(path, &all) {
            Ok((p, _)) => p,
            Err(e) => match Params::load(path, set) {
                Ok((p, _)) if p.string.sections.len() > 1 => p,
                Ok(_) => return Err(e.into()),
                Err(base) => return Err(base.into()),
            },
        };
        let n = drillstring_sim::model::Chain::new(&params).body_count();
        if layouts.contains(&n) {
            continue;
        }
        layouts.push(n);
        let mut walls = Vec::with_capacity(repeat);
        let mut iterations = 0.0;
        let h = params.simulation.time_step;
        let steps = (duration / h).round().max(1.0) as u64;
        for _ in 0..repeat {
            let mut sim = Simulator::new(&params)?;
            sim.run_until(warmup)?;
            let before = sim.stats();
            let start = std::time::Instant::now();
            for _ in 0..steps {
                sim.step()?;
            }
            walls.push(start.elapsed().as_secs_f64());
            // The same work every run (deterministic): one count serves.
            iterations = (sim.stats().iterations - before.iterations) as f64 / steps as f64;
        }
        walls.sort_by(f64::total_cmp);
        let (best, median) = (walls[0], walls[walls.len() / 2]);
        let per_step = best / steps as f64;
        let ns_body = per_step * 1e9 / n as f64;
        per_body.push((n, ns_body));
        println!(
            "{:>8}  {:>10}  {:>10.1}  {:>10.1}  {:>12.2}  {:>14.1}  {:>10.2}",
            n,
            h,
            duration / best,
            duration / median,
            per_step * 1e6,
            ns_body,
            iterations
        );
    }
    if let (Some(first), Some(last)) = (per_body.first(), per_body.last()) {
        if last.0 > first.0 {
            println!(
                "cost per body per step (best runs) at N={} is {:.2}x that at N={} (1.00 = linear in N)",
                last.0,
                last.1 / first.1,
                first.0
            );
        }
    }
    Ok(())
}

fn plot(input: &str, dir: &str, window: f64, bit_radius: f64) -> Result<()> {
    for (name, v) in [("--kpi-window", window), ("--bit-radius", bit_radius)] {
        if !(v.is_finite() && v > 0.0) {
            anyhow::bail!("{name} = {v}: allowed is a finite value > 0");
        }
    }
    let kpi = drillstring_sim::plot::KpiSettings {
        window,
        bit_radius,
        ..Default::default()
    };
    let data = drillstring_sim::plot::PlotData::read_with(std::path::Path::new(input), kpi)?;
    let files = drillstring_sim::plot::draw_all(&data, std::path::Path::new(dir))?;
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}
