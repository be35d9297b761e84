//! The map of a two-axis sweep: one cell per point, coloured by a metric
//! (blue low, red high), failed points grey, and the cells at or above a
//! boundary value outlined (e.g. a stick-slip index of 1: the bit stops).

use std::path::Path;

use plotters::prelude::*;

use super::figures::{figure, register_font};
use super::PlotError;

/// One point of the map: the two grid values and the metric (`None`: the
/// point failed).
type Cell = (f64, f64, Option<f64>);

/// Reads a sweep CSV: the two axes' names, and each row's cell.
fn read(csv: &str, metric: &str) -> Result<(String, String, Vec<Cell>), String> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().ok_or("empty sweep file")?.split(',').collect();
    let status = header
        .iter()
        .position(|h| *h == "status")
        .ok_or("not a sweep file (no status column)")?;
    if status != 3 {
        return Err(format!(
            "a map needs a sweep of exactly two axes, this one has {}",
            status.saturating_sub(1)
        ));
    }
    let m = header.iter().position(|h| *h == metric).ok_or_else(|| {
        format!(
            "the sweep has no metric {metric:?} (it has {})",
            header[4..header.len() - 1].join(", ")
        )
    })?;
    let mut cells = Vec::new();
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let num = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok());
        let (Some(x), Some(y)) = (num(1), num(2)) else {
            continue;
        };
        let value = if f.get(3) == Some(&"ok") {
            num(m).filter(|v| v.is_finite())
        } else {
            None
        };
        cells.push((x, y, value));
    }
    Ok((header[1].to_string(), header[2].to_string(), cells))
}

/// The distinct sorted values of one coordinate.
fn levels(cells: &[Cell], pick: impl Fn(&Cell) -> f64) -> Vec<f64> {
    let mut v: Vec<f64> = cells.iter().map(pick).collect();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v
}

/// Draws the map of `metric` from the sweep file `csv` into `png`.
pub fn draw(csv: &Path, metric: &str, boundary: Option<f64>, png: &Path) -> Result<(), PlotError> {
    let text = std::fs::read_to_string(csv)
        .map_err(|e| PlotError::Io(csv.display().to_string(), e.to_string()))?;
    let (xname, yname, cells) =
        read(&text, metric).map_err(|e| PlotError::Draw(csv.display().to_string(), e))?;
    let (xs, ys) = (levels(&cells, |c| c.0), levels(&cells, |c| c.1));
    let values: Vec<f64> = cells.iter().filter_map(|c| c.2).collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    register_font();
    figure(png, |a| {
        let (nx, ny) = (xs.len() as f64, ys.len() as f64);
        let mut chart = ChartBuilder::on(a)
            .caption(
                format!("{metric} over {xname} x {yname}"),
                ("sans-serif", 28),
            )
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(110)
            // Cell k spans [k - 0.5, k + 0.5], so integer ticks are centres.
            .build_cartesian_2d(-0.5..nx - 0.5, -0.5..ny - 0.5)
            .map_err(|e| e.to_string())?;
        let label = |v: &[f64], x: &f64| {
            let k = x.round();
            if (x - k).abs() > 1e-6 || k < 0.0 {
                return String::new();
            }
            v.get(k as usize).map_or(String::new(), |t| {
                let short = format!("{t}");
                if short.len() > 8 {
                    format!("{t:.5}")
                } else {
                    short
                }
            })
        };
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(xname.as_str())
            .y_desc(yname.as_str())
            .x_labels(xs.len() + 1)
            .y_labels(ys.len() + 1)
            .x_label_formatter(&|x| label(&xs, x))
            .y_label_formatter(&|y| label(&ys, y))
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 20))
            .draw()
            .map_err(|e| e.to_string())?;
        for (x, y, v) in &cells {
            let i = xs.iter().position(|t| t == x).unwrap_or(0) as f64 - 0.5;
            let j = ys.iter().position(|t| t == y).unwrap_or(0) as f64 - 0.5;
            let color = match v {
                Some(v) => {
                    let f = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                    RGBColor((40.0 + 215.0 * f) as u8, 60, (255.0 - 215.0 * f) as u8)
                }
                None => RGBColor(170, 170, 170),
            };
            chart
                .draw_series([Rectangle::new([(i, j), (i + 1.0, j + 1.0)], color.filled())])
                .map_err(|e| e.to_string())?;
            if let (Some(b), Some(v)) = (boundary, v) {
                if *v >= b {
                    chart
                        .draw_series([Rectangle::new(
                            [(i + 0.04, j + 0.04), (i + 0.96, j + 0.96)],
                            BLACK.stroke_width(3),
                        )])
                        .map_err(|e| e.to_string())?;
                }
            }
        }
        let legend = format!(
            "blue {lo:.4} .. red {hi:.4}; grey: failed{}",
            boundary.map_or(String::new(), |b| format!("; outlined: >= {b}"))
        );
        chart
            .draw_series([Text::new(
                legend,
                (-0.45, ny - 0.55),
                ("sans-serif", 18).into_font().color(&WHITE),
            )])
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}
