//! The broomstick plot of a `drag` study: hook load against bit depth,
//! tripping out and in, one pair of lines per friction factor (depth down).

use std::path::Path;

use plotters::prelude::*;

use super::figures::{figure, register_font, COLORS};
use super::PlotError;
use crate::well::drag::Drag;

/// Draws the broomstick of `d` into `path`.
pub fn broomstick(d: &Drag, path: &Path) -> Result<(), PlotError> {
    register_font();
    figure(path, |a| {
        let depth_max = d.depths.last().copied().unwrap_or(1.0);
        let load_max = d
            .broomstick
            .iter()
            .flat_map(|(o, i)| o.iter().chain(i))
            .fold(0.0f64, |m, x| m.max(*x))
            .max(1.0)
            / 1e3
            * 1.05;
        let load_min = d
            .broomstick
            .iter()
            .flat_map(|(o, i)| o.iter().chain(i))
            .fold(0.0f64, |m, x| m.min(*x))
            / 1e3;
        let mut chart = ChartBuilder::on(a)
            .caption(
                "Broomstick: hook load against bit depth (soft string)",
                ("sans-serif", 28),
            )
            .margin(15)
            .x_label_area_size(55)
            .y_label_area_size(90)
            .build_cartesian_2d(load_min.min(0.0)..load_max, depth_max..0.0)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("hook load (kN)")
            .y_desc("bit depth, measured (m)")
            .label_style(("sans-serif", 18))
            .axis_desc_style(("sans-serif", 20))
            .draw()
            .map_err(|e| e.to_string())?;
        for (k, (s, (out, inn))) in d.surface.iter().zip(&d.broomstick).enumerate() {
            let color = COLORS[k % COLORS.len()];
            for (loads, what, width) in [(out, "out", 3), (inn, "in", 1)] {
                chart
                    .draw_series(LineSeries::new(
                        loads.iter().zip(&d.depths).map(|(h, z)| (h / 1e3, *z)),
                        color.stroke_width(width),
                    ))
                    .map_err(|e| e.to_string())?
                    .label(format!("friction {:.2}, tripping {what}", s.friction))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 25, y)], color.stroke_width(width))
                    });
            }
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 18))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())
    })
}
