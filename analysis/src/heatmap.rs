//! Heat maps with a labelled colour bar, and contour overlays of two fields, over a grid of
//! two parameters (plotters, SVG and PNG).

use crate::contour::contour;
use crate::plot::{figure, write_figure, PALETTE};
use plotters::prelude::*;
use std::path::Path;

/// A field over a grid: `z[iy][ix]` at (x[ix], y[iy]); None where the point failed.
#[derive(Clone, Debug)]
pub struct Field {
    /// Name with units, for the colour bar or the legend.
    pub label: String,
    /// Values, rows along y.
    pub z: Vec<Vec<Option<f64>>>,
}

/// A heat map of one field.
#[derive(Clone, Debug)]
pub struct HeatMap {
    /// Title above the chart.
    pub title: String,
    /// x-axis label and values.
    pub x_label: String,
    /// Values along x.
    pub x: Vec<f64>,
    /// y-axis label.
    pub y_label: String,
    /// Values along y.
    pub y: Vec<f64>,
    /// The field.
    pub field: Field,
}

/// Viridis-like ramp: t ∈ [0, 1] → colour (dark blue → green → yellow).
pub fn ramp(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (STOPS.len() - 1) as f64;
    let k = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |u: f64, v: f64| (u + f * (v - u)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn range(z: &[Vec<Option<f64>>]) -> Option<(f64, f64)> {
    let (lo, hi) = z
        .iter()
        .flatten()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    lo.is_finite().then(|| {
        if hi > lo {
            (lo, hi)
        } else {
            (
                lo - 0.5 * lo.abs().max(1e-12),
                hi + 0.5 * hi.abs().max(1e-12),
            )
        }
    })
}

fn tick(values: &[f64], v: f64) -> String {
    let k = v.round();
    if (v - k).abs() < 1e-6 && k >= 0.0 && (k as usize) < values.len() {
        format!("{:.3e}", values[k as usize])
    } else {
        String::new()
    }
}

fn draw_heat<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    m: &HeatMap,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (w, _) = root.dim_in_pixel();
    let (main, bar) = root.split_horizontally((w as f64 * 0.8) as u32);
    let (nx, ny) = (m.x.len(), m.y.len());
    let (lo, hi) = range(&m.field.z).unwrap_or((0.0, 1.0));
    let mut chart = ChartBuilder::on(&main)
        .caption(&m.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.5..nx as f64 - 0.5, -0.5..ny as f64 - 0.5)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&m.x_label)
        .y_desc(&m.y_label)
        .x_labels(4 * nx + 1)
        .y_labels(4 * ny + 1)
        .x_label_formatter(&|v| tick(&m.x, *v))
        .y_label_formatter(&|v| tick(&m.y, *v))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    for (iy, row) in m.field.z.iter().enumerate() {
        for (ix, v) in row.iter().enumerate() {
            let (x, y) = (ix as f64, iy as f64);
            let cell = [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)];
            match v.filter(|v| v.is_finite()) {
                Some(v) => {
                    let c = ramp((v - lo) / (hi - lo));
                    chart
                        .draw_series([Rectangle::new(cell, c.filled())])
                        .map_err(|e| e.to_string())?;
                    chart
                        .draw_series([Text::new(
                            format!("{v:.3e}"),
                            (x - 0.35, y + 0.05),
                            ("sans-serif", 12).into_font().color(&WHITE),
                        )])
                        .map_err(|e| e.to_string())?;
                }
                None => {
                    chart
                        .draw_series([Rectangle::new(cell, RGBColor(200, 200, 200).filled())])
                        .map_err(|e| e.to_string())?;
                    chart
                        .draw_series([Text::new("failed", (x - 0.2, y), ("sans-serif", 12))])
                        .map_err(|e| e.to_string())?;
                }
            }
        }
    }
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(40)
        .margin_bottom(60)
        .margin_right(8)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(|e| e.to_string())?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(&m.field.label)
        .y_labels(6)
        .y_label_formatter(&|v| format!("{v:.2e}"))
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    let steps = 64;
    cb.draw_series((0..steps).map(|k| {
        let a = lo + (hi - lo) * k as f64 / steps as f64;
        let b = lo + (hi - lo) * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            ramp((k as f64 + 0.5) / steps as f64).filled(),
        )
    }))
    .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

figure!(HeatMap, (800, 600), draw_heat);

/// Write the heat map as `<stem>.svg` and `<stem>.png` (800×600).
pub fn write_heatmap(m: &HeatMap, stem: &Path) -> Result<(), String> {
    write_figure(m, stem)
}

/// Contour lines of several fields over one grid (the independence view).
#[derive(Clone, Debug)]
pub struct ContourChart {
    /// Title above the chart.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// Values along x.
    pub x: Vec<f64>,
    /// y-axis label.
    pub y_label: String,
    /// Values along y.
    pub y: Vec<f64>,
    /// The fields, each drawn in its own colour at `levels` evenly spaced levels.
    pub fields: Vec<Field>,
    /// Contour levels per field.
    pub levels: usize,
}

fn draw_contours<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    c: &ContourChart,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (nx, ny) = (c.x.len(), c.y.len());
    let mut chart = ChartBuilder::on(&root)
        .caption(&c.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(90)
        .build_cartesian_2d(-0.1..nx as f64 - 0.9, -0.1..ny as f64 - 0.9)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(&c.x_label)
        .y_desc(&c.y_label)
        .x_labels(4 * nx + 1)
        .y_labels(4 * ny + 1)
        .x_label_formatter(&|v| tick(&c.x, *v))
        .y_label_formatter(&|v| tick(&c.y, *v))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, f) in c.fields.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let Some((lo, hi)) = range(&f.z) else {
            continue;
        };
        let mut first = true;
        for l in 1..=c.levels {
            let level = lo + (hi - lo) * l as f64 / (c.levels + 1) as f64;
            let segs = contour(&f.z, level);
            if let Some(s) = segs.first() {
                chart
                    .draw_series([Text::new(
                        format!("{level:.2e}"),
                        s.0,
                        ("sans-serif", 11).into_font().color(&colour),
                    )])
                    .map_err(|e| e.to_string())?;
            }
            for (a, b) in segs {
                let drawn = chart
                    .draw_series(LineSeries::new([a, b], colour.stroke_width(2)))
                    .map_err(|e| e.to_string())?;
                if first {
                    drawn.label(&f.label).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                    first = false;
                }
            }
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

figure!(ContourChart, (800, 600), draw_contours);

/// Write the contour chart as `<stem>.svg` and `<stem>.png` (800×600).
pub fn write_contours(c: &ContourChart, stem: &Path) -> Result<(), String> {
    write_figure(c, stem)
}
