//! The bench plots: the data-path bench's frame time against object count, one line per
//! strategy (and submission variant, when the sweep has several), log-log; the lighting
//! bench's ratio to the unlit frame against the light count, one line per frequency, object
//! count and strategy.

use std::path::Path;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::lighting::{self, LightingReport};
use super::Report;

const WIDTH: u32 = 960;
const HEIGHT: u32 = 640;

/// One line of a plot.
struct Series {
    label: String,
    points: Vec<(f64, f64)>,
}

/// The axes and lines of one plot.
struct Chart<X, Y> {
    caption: String,
    x_desc: &'static str,
    y_desc: &'static str,
    x_range: X,
    y_range: Y,
    series: Vec<Series>,
}

/// Writes the data-path plot as a PNG, atomically (the crate's own PNG writer: plotters
/// draws into a buffer, so it needs no image encoder of its own). Errors are returned as text
/// (the caller reports them; the table, JSON and CSV do not depend on the plot).
pub fn write(report: &Report, path: &Path) -> Result<(), String> {
    let xs: Vec<f64> = report.options.objects.iter().map(|&n| n as f64).collect();
    let ys: Vec<f64> = report
        .cells
        .iter()
        .map(|c| c.measured.frame.median_ms.max(1e-4))
        .collect();
    let (x_min, x_max) = bounds(&xs);
    let (y_min, y_max) = bounds(&ys);
    let variants = report.options.variants();
    let series = variants
        .iter()
        .flat_map(|v| report.options.strategies_for(v).map(move |s| (s, *v)))
        .map(|(strategy, variant)| Series {
            label: if variants.len() > 1 {
                format!("{} [{}]", strategy.name(), variant.label())
            } else {
                strategy.name().to_owned()
            },
            points: report
                .cells
                .iter()
                .map(|c| &c.measured)
                .filter(|c| c.strategy == strategy && c.variant == variant)
                .map(|c| (c.objects as f64, c.frame.median_ms.max(1e-4)))
                .collect(),
        })
        .collect();
    save(
        Chart {
            caption: format!(
                "ms per frame vs tori ({} triangles each), {}",
                report.triangles_per_object, report.device
            ),
            x_desc: "objects (tori) per frame",
            y_desc: "frame time, ms (median)",
            x_range: (x_min.max(1.0) * 0.8..x_max * 1.25).log_scale(),
            y_range: (y_min * 0.8..y_max * 1.25).log_scale(),
            series,
        },
        path,
    )
}

/// Writes the lighting plot as a PNG, atomically, as [`write`] does.
pub fn write_lighting(report: &LightingReport, path: &Path) -> Result<(), String> {
    let xs: Vec<f64> = report.options.lights.iter().map(|&n| n as f64).collect();
    let ys: Vec<f64> = report.cells.iter().map(|c| c.ratio_to_unlit).collect();
    let (x_min, x_max) = bounds(&xs);
    let (_, y_max) = bounds(&ys);
    let grid = &report.options.grid;
    let several = grid.variants().len() > 1 || grid.strategies.len() > 1;
    let mut series: Vec<Series> = Vec::new();
    for unlit in report.cells.iter().filter(|c| c.lit.is_none()) {
        for frequency in lighting::Frequency::ALL {
            let points =
                lighting::lit_points(&report.cells, unlit, frequency, |c| c.ratio_to_unlit);
            let unlit = &unlit.measured;
            let label = if several {
                format!(
                    "{}, {} tori, {} [{}]",
                    frequency.name(),
                    unlit.objects,
                    unlit.strategy.name(),
                    unlit.variant.label()
                )
            } else {
                format!("{}, {} tori", frequency.name(), unlit.objects)
            };
            series.push(Series { label, points });
        }
    }
    save(
        Chart {
            caption: format!(
                "lit frame / unlit frame vs lights ({} tori of {} triangles), {}",
                grid.objects
                    .iter()
                    .map(|n| n.to_string())
                    .collect::<Vec<_>>()
                    .join("/"),
                report.triangles_per_object,
                report.device
            ),
            x_desc: "enabled lights",
            y_desc: "frame time / unlit frame time (medians)",
            x_range: x_min.min(0.0) - 0.25..x_max + 0.25,
            y_range: 0.0..y_max.max(1.0) * 1.15,
            series,
        },
        path,
    )
}

/// Smallest and largest of `values`.
fn bounds(values: &[f64]) -> (f64, f64) {
    (
        values.iter().copied().fold(f64::INFINITY, f64::min),
        values.iter().copied().fold(0.0, f64::max),
    )
}

/// Draws `chart` into a buffer and writes it to `path` through the atomic PNG writer.
fn save<X, Y>(chart: Chart<X, Y>, path: &Path) -> Result<(), String>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut rgb = vec![0u8; (WIDTH * HEIGHT * 3) as usize];
    draw(chart, &mut rgb)?;
    let image = image::RgbImage::from_raw(WIDTH, HEIGHT, rgb)
        .ok_or_else(|| "plot buffer has the wrong size".to_owned())?;
    let rgba = image::DynamicImage::ImageRgb8(image).into_rgba8();
    crate::png::save_atomic(&rgba, path).map_err(|e| e.to_string())
}

fn draw<X, Y>(chart: Chart<X, Y>, rgb: &mut [u8]) -> Result<(), String>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let root = BitMapBackend::with_buffer(rgb, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut context = ChartBuilder::on(&root)
        .caption(chart.caption, ("sans-serif", 20))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(chart.x_range, chart.y_range)
        .map_err(|e| e.to_string())?;
    context
        .configure_mesh()
        .x_desc(chart.x_desc)
        .y_desc(chart.y_desc)
        .draw()
        .map_err(|e| e.to_string())?;
    for (k, series) in chart.series.into_iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        context
            .draw_series(LineSeries::new(
                series.points.clone(),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(series.label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
            });
        context
            .draw_series(
                series
                    .points
                    .iter()
                    .map(|&p| Circle::new(p, 3, color.filled())),
            )
            .map_err(|e| e.to_string())?;
    }
    context
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}
