//! The figures a driller reads, as PNG: rotation speeds, WOB and TOB, axial
//! bit motion, lateral displacement per span with a whirl orbit,
//! stabilizer reactions, and amplitude spectra (the VARD line, torsional
//! modes). Titles, axes with units, legends. Drawn with plotters and an
//! embedded DejaVu Sans, so no system fonts are needed.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::data::{PlotData, PlotError};
use crate::analysis::fit::rms;
use crate::analysis::spectrum::amplitude_spectrum;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

/// Pixel size of every figure.
pub const SIZE: (u32, u32) = (1400, 900);

pub(super) const COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn err(path: &Path) -> impl Fn(String) -> PlotError + '_ {
    move |e| PlotError::Draw(path.display().to_string(), e)
}

fn range(values: &[&[f64]]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values {
        for x in v.iter().filter(|x| x.is_finite()) {
            lo = lo.min(*x);
            hi = hi.max(*x);
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-12 * hi.abs().max(1.0));
    if hi - lo < 1e-300 {
        (lo - 1.0, hi + 1.0)
    } else {
        (lo - pad, hi + pad)
    }
}

/// A line chart with a legend in one drawing area.
fn lines(
    area: &DrawingArea<BitMapBackend, Shift>,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[(&str, &[f64], &[f64])],
) -> Result<(), String> {
    let xs: Vec<&[f64]> = series.iter().map(|s| s.1).collect();
    let ys: Vec<&[f64]> = series.iter().map(|s| s.2).collect();
    let (x0, x1) = range(&xs);
    let (y0, y1) = range(&ys);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 28))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(90)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(xlabel)
        .y_desc(ylabel)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, (name, x, y)) in series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                x.iter()
                    .zip(y.iter())
                    .filter(|(a, b)| a.is_finite() && b.is_finite())
                    .map(|(a, b)| (*a, *b)),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(*name)
            .legend(move |(px, py)| {
                PathElement::new(vec![(px, py), (px + 25, py)], color.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// An amplitude spectrum on a logarithmic amplitude axis.
fn spectrum_panel(
    area: &DrawingArea<BitMapBackend, Shift>,
    title: &str,
    unit: &str,
    time: &[f64],
    x: &[f64],
    f_max: f64,
) -> Result<(), String> {
    let dt = if time.len() > 1 {
        (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64
    } else {
        1.0
    };
    let s = amplitude_spectrum(x, dt);
    let f_max = f_max.min(0.5 / dt);
    let pts: Vec<(f64, f64)> = s
        .freq
        .iter()
        .zip(&s.amplitude)
        .filter(|(f, _)| **f > 0.0 && **f <= f_max)
        .map(|(f, a)| (*f, *a))
        .collect();
    let top = pts.iter().map(|p| p.1).fold(0.0, f64::max);
    let title = if top > 0.0 {
        title.to_string()
    } else {
        format!("{title}: no motion")
    };
    let top = if top > 0.0 { top } else { 1.0 };
    let floor = top * 1e-6;
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 28))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(100)
        .build_cartesian_2d(0.0..f_max, (floor..top * 2.0).log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("frequency (Hz)")
        .y_desc(format!("amplitude ({unit})"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(LineSeries::new(
            pts.into_iter().map(|(f, a)| (f, a.max(floor))),
            COLORS[0].stroke_width(2),
        ))
        .map_err(|e| e.to_string())?;
    Ok(())
}

pub(super) fn figure(
    path: &Path,
    draw: impl FnOnce(&DrawingArea<BitMapBackend, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path)(e.to_string()))?;
    draw(&root).map_err(err(path))?;
    root.present().map_err(|e| err(path)(e.to_string()))
}

/// Registers the embedded font (once).
pub(super) fn register_font() {
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Draws every figure into `dir`; returns the files written.
pub fn draw_all(d: &PlotData, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
    std::fs::create_dir_all(dir)
        .map_err(|e| PlotError::Io(dir.display().to_string(), e.to_string()))?;
    let mut out = Vec::new();
    let t = &d.time;

    let p = dir.join("rotation_speed.png");
    figure(&p, |a| {
        lines(
            a,
            "Rotation speed",
            "time (s)",
            "speed (rpm)",
            &[("bit", t, &d.bit_rpm), ("surface (top)", t, &d.surface_rpm)],
        )
    })?;
    out.push(p);

    let p = dir.join("wob_tob.png");
    figure(&p, |a| {
        let panels = a.split_evenly((2, 1));
        let wob: Vec<f64> = d.wob.iter().map(|w| w / 1e3).collect();
        let tob: Vec<f64> = d.tob.iter().map(|w| w / 1e3).collect();
        lines(
            &panels[0],
            "Weight on bit",
            "time (s)",
            "WOB (kN)",
            &[("WOB", t, &wob)],
        )?;
        lines(
            &panels[1],
            "Torque on bit",
            "time (s)",
            "TOB (kN m)",
            &[("TOB", t, &tob)],
        )
    })?;
    out.push(p);

    if !d.kpi_time.is_empty() {
        let p = dir.join("kpis.png");
        figure(&p, |a| {
            let panels = a.split_evenly((2, 1));
            let kt = &d.kpi_time;
            lines(
                &panels[0],
                "Stick-slip index over the KPI window",
                "time (s)",
                "(max - min) / (2 mean) of bit rpm",
                &[("stick-slip index", kt, &d.stick_slip_index)],
            )?;
            let mse: Vec<f64> = d.mse.iter().map(|m| m / 1e6).collect();
            lines(
                &panels[1],
                "Mechanical specific energy (Teale)",
                "time (s)",
                "MSE (MPa)",
                &[("MSE", kt, &mse)],
            )
        })?;
        out.push(p);
    }

    let p = dir.join("bit_axial.png");
    figure(&p, |a| {
        let z: Vec<f64> = d.bit_axial.iter().map(|z| z * 1e3).collect();
        lines(
            a,
            "Axial motion of the bit",
            "time (s)",
            "axial displacement (mm, up +)",
            &[("bit", t, &z)],
        )
    })?;
    out.push(p);

    let p = dir.join("bit_lateral.png");
    figure(&p, |a| {
        let bit = d.x.len() - 1;
        let x: Vec<f64> = d.x[bit].iter().map(|v| v * 1e3).collect();
        let y: Vec<f64> = d.y[bit].iter().map(|v| v * 1e3).collect();
        lines(
            a,
            "Lateral motion of the bit",
            "time (s)",
            "displacement (mm)",
            &[("X", t, &x), ("Y", t, &y)],
        )
    })?;
    out.push(p);

    if d.hinge_axial_force.len() >= 4 {
        let p = dir.join("hinge_axial_force.png");
        figure(&p, |a| {
            let n = d.hinge_axial_force.len();
            let picks = [0, n / 3, 2 * n / 3, n - 1];
            let names: Vec<String> = picks
                .iter()
                .map(|j| format!("hinge {j} (below body {j})"))
                .collect();
            let kn: Vec<Vec<f64>> = picks
                .iter()
                .map(|j| d.hinge_axial_force[*j].iter().map(|f| f / 1e3).collect())
                .collect();
            let series: Vec<(&str, &[f64], &[f64])> = names
                .iter()
                .zip(&kn)
                .map(|(nm, v)| (nm.as_str(), t.as_slice(), v.as_slice()))
                .collect();
            lines(
                a,
                "Axial force along the string (compression positive)",
                "time (s)",
                "axial force (kN)",
                &series,
            )
        })?;
        out.push(p);
    }

    let p = dir.join("lateral.png");
    figure(&p, |a| {
        let panels = a.split_evenly((1, 2));
        let radial = |i: usize| -> Vec<f64> {
            d.x[i]
                .iter()
                .zip(&d.y[i])
                .map(|(x, y)| x.hypot(*y) * 1e3)
                .collect()
        };
        // Per span: the largest radial displacement in it at each time.
        let mut names = Vec::new();
        let mut curves = Vec::new();
        if d.spans.is_empty() {
            let worst = (0..d.x.len())
                .max_by(|a, b| rms(&radial(*a)).total_cmp(&rms(&radial(*b))))
                .unwrap_or(0);
            names.push(format!("body {worst} (largest)"));
            curves.push(radial(worst));
            names.push(format!("body {} (bit)", d.x.len() - 1));
            curves.push(radial(d.x.len() - 1));
        } else {
            for (top, bottom, bodies) in &d.spans {
                let mut c = vec![0.0f64; t.len()];
                for &i in bodies {
                    for (k, r) in radial(i).iter().enumerate() {
                        c[k] = c[k].max(*r);
                    }
                }
                names.push(format!("span {top:.0}-{bottom:.0} m"));
                curves.push(c);
            }
        }
        let series: Vec<(&str, &[f64], &[f64])> = names
            .iter()
            .zip(&curves)
            .map(|(n, c)| (n.as_str(), t.as_slice(), c.as_slice()))
            .collect();
        lines(
            &panels[0],
            "Lateral displacement per span (largest in span)",
            "time (s)",
            "radial displacement (mm)",
            &series,
        )?;
        let bit = d.x.len() - 1;
        let worst = (0..d.x.len())
            .max_by(|a, b| rms(&radial(*a)).total_cmp(&rms(&radial(*b))))
            .unwrap_or(bit);
        let label = |i: usize| match d.body_depth.get(i).copied().flatten() {
            Some(z) => format!("at {z:.1} m"),
            None => format!("body {i}"),
        };
        let mm = |v: &[f64]| -> Vec<f64> { v.iter().map(|x| x * 1e3).collect() };
        let (bx, by, wx, wy) = (
            mm(&d.x[bit]),
            mm(&d.y[bit]),
            mm(&d.x[worst]),
            mm(&d.y[worst]),
        );
        let (nb, nw) = (
            format!("bit ({})", label(bit)),
            format!("largest motion ({})", label(worst)),
        );
        lines(
            &panels[1],
            "Whirl orbit",
            "x (mm)",
            "y (mm)",
            &[(nb.as_str(), &bx, &by), (nw.as_str(), &wx, &wy)],
        )
    })?;
    out.push(p);

    if !d.stabilizers.is_empty() {
        let p = dir.join("stabilizers.png");
        figure(&p, |a| {
            let names: Vec<String> = d
                .stabilizers
                .iter()
                .enumerate()
                .map(|(k, s)| match s.depth {
                    Some(z) => format!("stabilizer at {z:.1} m"),
                    None => format!("stabilizer {k}"),
                })
                .collect();
            let mags: Vec<Vec<f64>> = d
                .stabilizers
                .iter()
                .map(|s| {
                    s.fx.iter()
                        .zip(&s.fy)
                        .map(|(x, y)| x.hypot(*y) / 1e3)
                        .collect()
                })
                .collect();
            let series: Vec<(&str, &[f64], &[f64])> = names
                .iter()
                .zip(&mags)
                .map(|(n, m)| (n.as_str(), t.as_slice(), m.as_slice()))
                .collect();
            lines(
                a,
                "Stabilizer reactions",
                "time (s)",
                "reaction force (kN)",
                &series,
            )
        })?;
        out.push(p);
    }

    let p = dir.join("spectra.png");
    figure(&p, |a| {
        let panels = a.split_evenly((2, 1));
        let z: Vec<f64> = d.bit_axial.iter().map(|z| z * 1e3).collect();
        spectrum_panel(
            &panels[0],
            "Spectrum of the bit's axial motion (VARD line, axial modes)",
            "mm",
            t,
            &z,
            200.0,
        )?;
        spectrum_panel(
            &panels[1],
            "Spectrum of the bit's angular velocity (torsional modes)",
            "rad/s",
            t,
            &d.bit_omega,
            50.0,
        )
    })?;
    out.push(p);
    Ok(out)
}

/// The Campbell diagram: lateral whirl frequencies against rotary speed,
/// the 1x and 3x excitation lines and the critical speeds where they cross.
pub fn campbell(
    points: &[crate::modal::CampbellPoint],
    critical: &[crate::modal::CriticalSpeed],
    path: &Path,
) -> Result<(), PlotError> {
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
    figure(path, |a| {
        let rpm_max = points.iter().map(|p| p.rpm).fold(0.0, f64::max).max(1.0);
        let f_max = points
            .iter()
            .flat_map(|p| p.forward_hz.iter().chain(&p.backward_hz))
            .fold(0.0f64, |m, f| m.max(*f))
            .max(3.0 * rpm_max / 60.0 * 0.5)
            * 1.1;
        let mut chart = ChartBuilder::on(a)
            .caption(
                "Campbell diagram: lateral modes against rotary speed",
                ("sans-serif", 28),
            )
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(90)
            .build_cartesian_2d(points.first().map_or(0.0, |p| p.rpm)..rpm_max, 0.0..f_max)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("rotary speed (rpm)")
            .y_desc("frequency (Hz)")
            .label_style(("sans-serif", 18))
            .axis_desc_style(("sans-serif", 20))
            .draw()
            .map_err(|e| e.to_string())?;
        let branches = points
            .iter()
            .map(|p| p.forward_hz.len().min(p.backward_hz.len()))
            .min()
            .unwrap_or(0);
        for b in 0..branches {
            let fw = COLORS[0];
            let bw = COLORS[1];
            let s = chart
                .draw_series(LineSeries::new(
                    points.iter().map(|p| (p.rpm, p.forward_hz[b])),
                    fw.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?;
            if b == 0 {
                s.label("forward whirl").legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 25, y)], fw.stroke_width(3))
                });
            }
            let s = chart
                .draw_series(LineSeries::new(
                    points.iter().map(|p| (p.rpm, p.backward_hz[b])),
                    bw.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?;
            if b == 0 {
                s.label("backward whirl").legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 25, y)], bw.stroke_width(3))
                });
            }
        }
        let r0 = points.first().map_or(0.0, |p| p.rpm);
        for (order, color) in [(1.0, BLACK), (3.0, COLORS[2])] {
            // Ends where it leaves the frame (plotters does not clip lines).
            let r1 = rpm_max.min(f_max * 60.0 / order);
            chart
                .draw_series(LineSeries::new(
                    [(r0, order * r0 / 60.0), (r1, order * r1 / 60.0)],
                    color.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(format!("{order}x rotation"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 25, y)], color.stroke_width(3))
                });
        }
        chart
            .draw_series(
                critical
                    .iter()
                    .map(|c| Circle::new((c.rpm, c.frequency_hz), 6, COLORS[3].filled())),
            )
            .map_err(|e| e.to_string())?
            .label("critical speed")
            .legend(|(x, y)| Circle::new((x + 12, y), 6, COLORS[3].filled()));
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 18))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|e| e.to_string())
    })
}
