//! PNG plots of the benchmark results, drawn with plotters into a buffer and encoded by `image`:
//! one panel per resolution, one line per variant (and tile size), the legend in a strip
//! of its own so that it never covers a line.

use std::path::Path;

use plotters::prelude::*;
use tilelight::render::Pass;

use crate::{Measurement, ShadingMode};

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
const PANEL: (u32, u32) = (420, 460);
const LEGEND_WIDTH: u32 = 190;
const VARIANTS: [&str; 5] = ["brute", "flat", "binned", "binned-depth", "clustered"];
const COLORS: [RGBColor; 5] = [
    RGBColor(40, 40, 40),
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];

/// One line: its label, colour, dash (for tile sizes beyond the first) and points.
struct Line {
    label: String,
    color: RGBColor,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

pub fn draw(out: &Path, results: &[Measurement]) -> Result<(), String> {
    let font = std::fs::read(FONT)
        .map_err(|e| format!("{FONT}: {e} (apt-get install fonts-dejavu-core)"))?;
    plotters::style::register_font(
        "sans-serif",
        FontStyle::Normal,
        Box::leak(font.into_boxed_slice()),
    )
    .map_err(|_| format!("{FONT} is not a usable font"))?;
    let all = |_: &Measurement| true;
    let tiled = |m: &Measurement| m.config.mode == ShadingMode::Tiled;
    chart(
        &out.join("ms_vs_lights.png"),
        "Lighting pass GPU ms vs lights",
        "GPU ms (median)",
        true,
        results,
        all,
        |m| Some(m.ms(Pass::Lighting).median),
    )?;
    chart(
        &out.join("speedup_vs_lights.png"),
        "Speedup of tiled shading over brute force",
        "brute ms / tiled ms",
        false,
        results,
        tiled,
        |m| m.speedup_vs_brute,
    )?;
    chart(
        &out.join("tightness_vs_lights.png"),
        "Culling tightness (lights shaded / lights truly reaching)",
        "shaded / reaching per pixel",
        false,
        results,
        tiled,
        |m| m.culling_tightness,
    )
}

fn lines(
    results: &[Measurement],
    size: (u32, u32),
    keep: impl Fn(&Measurement) -> bool,
    y: impl Fn(&Measurement) -> Option<f64>,
) -> Vec<Line> {
    let mut tiles: Vec<u32> = results.iter().map(|m| m.config.tile).collect();
    tiles.sort_unstable();
    tiles.dedup();
    let mut lines = Vec::new();
    for (v, variant) in VARIANTS.iter().enumerate() {
        for (t, &tile) in tiles.iter().enumerate() {
            let points: Vec<(f64, f64)> = results
                .iter()
                .filter(|m| keep(m) && m.config.variant() == *variant)
                .filter(|m| (m.config.width, m.config.height) == size && m.config.tile == tile)
                // A log axis has no 0: runs without lights are in the tables only.
                .filter(|m| m.config.lights > 0)
                .filter_map(|m| y(m).map(|v| (m.config.lights as f64, v)))
                .collect();
            if points.is_empty() {
                continue;
            }
            let label = if *variant == "brute" || tiles.len() == 1 {
                variant.to_string()
            } else {
                format!("{variant}, {tile}px tiles")
            };
            lines.push(Line {
                label,
                color: COLORS[v],
                dashed: t > 0,
                points,
            });
        }
    }
    lines
}

#[allow(clippy::too_many_arguments)]
fn chart(
    path: &Path,
    title: &str,
    y_label: &str,
    log_y: bool,
    results: &[Measurement],
    keep: impl Fn(&Measurement) -> bool + Copy,
    y: impl Fn(&Measurement) -> Option<f64> + Copy,
) -> Result<(), String> {
    let err = |e: String| format!("{}: {e}", path.display());
    let mut sizes: Vec<(u32, u32)> = results
        .iter()
        .filter(|m| keep(m) && y(m).is_some() && m.config.lights > 0)
        .map(|m| (m.config.width, m.config.height))
        .collect();
    sizes.sort_unstable();
    sizes.dedup();
    if sizes.is_empty() {
        return Ok(());
    }
    let panels: Vec<Vec<Line>> = sizes.iter().map(|&s| lines(results, s, keep, y)).collect();
    let points = || panels.iter().flatten().flat_map(|l| l.points.iter());
    // No point to draw (no variant the plots know): no chart, rather than an empty range.
    if points().next().is_none() {
        return Ok(());
    }
    let (y_lo, y_hi) = points().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (x_lo, x_hi) = points().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y_lo, y_hi) = if log_y {
        (y_lo.max(1e-3) / 1.5, y_hi * 1.5)
    } else {
        (0.0, y_hi * 1.1)
    };
    let x_range = (x_lo / 1.3)..(x_hi * 1.3);
    let size = (PANEL.0 * sizes.len() as u32 + LEGEND_WIDTH, PANEL.1 + 40);
    let mut buffer = vec![0u8; (size.0 * size.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let root = root
            .titled(title, ("sans-serif", 22))
            .map_err(|e| err(e.to_string()))?;
        let (charts, legend) = root.split_horizontally(size.0 - LEGEND_WIDTH);
        let areas = charts.split_evenly((1, sizes.len()));
        for ((area, &(w, h)), lines) in areas.iter().zip(&sizes).zip(&panels) {
            let mut builder = ChartBuilder::on(area);
            builder
                .caption(format!("{w}x{h}"), ("sans-serif", 18))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60);
            macro_rules! body {
                ($chart:expr) => {{
                    let mut chart = $chart;
                    chart
                        .configure_mesh()
                        .x_desc("lights")
                        .y_desc(y_label)
                        .draw()
                        .map_err(|e| err(e.to_string()))?;
                    for line in lines {
                        let style = line.color.stroke_width(2);
                        if line.dashed {
                            chart
                                .draw_series(DashedLineSeries::new(
                                    line.points.iter().copied(),
                                    6,
                                    4,
                                    style,
                                ))
                                .map_err(|e| err(e.to_string()))?;
                        } else {
                            chart
                                .draw_series(LineSeries::new(line.points.iter().copied(), style))
                                .map_err(|e| err(e.to_string()))?;
                        }
                        chart
                            .draw_series(
                                line.points
                                    .iter()
                                    .map(|&p| Circle::new(p, 3, line.color.filled())),
                            )
                            .map_err(|e| err(e.to_string()))?;
                    }
                }};
            }
            if log_y {
                body!(builder
                    .build_cartesian_2d(x_range.clone().log_scale(), (y_lo..y_hi).log_scale())
                    .map_err(|e| err(e.to_string()))?);
            } else {
                body!(builder
                    .build_cartesian_2d(x_range.clone().log_scale(), y_lo..y_hi)
                    .map_err(|e| err(e.to_string()))?);
            }
        }
        // The legend: every label of every panel, once.
        let mut labels: Vec<(&str, RGBColor, bool)> = Vec::new();
        for line in panels.iter().flatten() {
            if !labels.iter().any(|(l, _, _)| *l == line.label) {
                labels.push((&line.label, line.color, line.dashed));
            }
        }
        for (i, (label, color, dashed)) in labels.iter().enumerate() {
            let y = 60 + 26 * i as i32;
            let segments = if *dashed {
                vec![vec![(10, y), (17, y)], vec![(23, y), (30, y)]]
            } else {
                vec![vec![(10, y), (30, y)]]
            };
            for segment in segments {
                legend
                    .draw(&PathElement::new(segment, color.stroke_width(3)))
                    .map_err(|e| err(e.to_string()))?;
            }
            legend
                .draw(&Text::new(
                    label.to_string(),
                    (38, y - 8),
                    ("sans-serif", 15),
                ))
                .map_err(|e| err(e.to_string()))?;
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    image::RgbImage::from_raw(size.0, size.1, buffer)
        .ok_or_else(|| err("plot buffer has the wrong size".into()))?
        .save(path)
        .map_err(|e| err(e.to_string()))
}
