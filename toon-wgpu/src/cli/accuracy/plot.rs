//! `accuracy.png`: RMSE against frame time, one panel per backend, both axes
//! logarithmic, each variant a point, the Pareto front joined by a line and the default
//! in red.
//!
//! plotters draws the axes, points and lines; the labels use toon's built-in bitmap
//! font (`render::font`), so drawing the plot needs no font files or font
//! libraries on the machine.

use std::ops::Range;

use image::{Rgba, RgbaImage};
use plotters::prelude::*;

use crate::render::font::{draw_text, text_width, GLYPH_HEIGHT};

use super::report::Report;

const PANEL: (u32, u32) = (640, 480);
/// Margins inside a panel: left (y labels), right, top (title), bottom (x labels).
const MARGIN: (i32, i32, i32, i32) = (70, 20, 56, 50);
const TEXT_SCALE: u32 = 2;

/// One point of a panel.
struct Point<'a> {
    name: &'a str,
    ms: f64,
    rmse: f64,
    front: bool,
    default: bool,
}

/// Where a label goes, in figure pixels, and its text.
type Label = (i32, i32, String);

pub fn figure(report: &Report) -> anyhow::Result<RgbaImage> {
    let cpu: Vec<Point> = report
        .variants
        .iter()
        .map(|v| Point {
            name: &v.name,
            ms: v.cpu_ms,
            rmse: v.rmse * 255.0,
            front: v.pareto_cpu,
            default: v.default,
        })
        .collect();
    let gpu: Vec<Point> = report
        .variants
        .iter()
        .filter_map(|v| {
            Some(Point {
                name: &v.name,
                ms: v.gpu_ms?,
                rmse: v.gpu_error.as_ref()?.rmse * 255.0,
                front: v.pareto_gpu,
                default: v.default,
            })
        })
        .collect();
    let (w, h) = (PANEL.0 * 2, PANEL.1);
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    let mut labels = Vec::new();
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        let (left, right) = root.split_horizontally(PANEL.0);
        labels.extend(panel(&left, 0, "cpu", &cpu)?);
        let gpu_title = match &report.gpu_adapter {
            Some(a) => format!("gpu: {}", a.split(" (").next().unwrap_or(a)),
            None => "gpu: not measured".to_owned(),
        };
        labels.extend(panel(
            &right,
            PANEL.0 as i32,
            &gpu_title.to_lowercase(),
            &gpu,
        )?);
        root.present()?;
    }
    let mut image = RgbaImage::from_fn(w, h, |x, y| {
        let i = ((y * w + x) * 3) as usize;
        Rgba([rgb[i], rgb[i + 1], rgb[i + 2], 255])
    });
    for (x, y, text) in labels {
        let x = x.clamp(0, (w - text_width(&text, TEXT_SCALE)) as i32) as u32;
        let y = y.clamp(0, (h - GLYPH_HEIGHT * TEXT_SCALE) as i32) as u32;
        draw_text(&mut image, x, y, &text, TEXT_SCALE, Rgba([20, 20, 20, 255]));
    }
    Ok(image)
}

/// Draws one panel into `area` (whose left edge is `x0` in the figure) and returns its
/// labels in figure pixels.
fn panel(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    x0: i32,
    title: &str,
    points: &[Point<'_>],
) -> anyhow::Result<Vec<Label>> {
    let mut labels = vec![
        (x0 + 8, 6, title.to_owned()),
        (
            x0 + 8,
            26,
            "rmse in 1/255 (log) against time (log)".to_owned(),
        ),
    ];
    if points.is_empty() {
        let middle = PANEL.1 as i32 / 2;
        labels.push((x0 + MARGIN.0, middle, "no measurements".to_owned()));
        return Ok(labels);
    }
    // Both axes logarithmic: the variants' times span emulation (hundreds of ms) and
    // plain shading (a few ms), and their errors differ by a few percent.
    let x_range = log_range(points.iter().map(|p| p.ms));
    let y_range = log_range(points.iter().map(|p| p.rmse));
    let chart = ChartBuilder::on(area)
        .margin_left(MARGIN.0 as u32)
        .margin_right(MARGIN.1 as u32)
        .margin_top(MARGIN.2 as u32)
        .margin_bottom(MARGIN.3 as u32)
        .build_cartesian_2d(x_range.clone().log_scale(), y_range.clone().log_scale())?;
    let plot = chart.plotting_area();
    let (xa, xb, ya, yb) = (x_range.start, x_range.end, y_range.start, y_range.end);
    let grid = RGBColor(225, 225, 225);
    // `backend_coord` gives pixels of the whole figure, this panel's offset included.
    let at = |x: f64, y: f64| chart.backend_coord(&(x, y));
    for t in ticks(&x_range) {
        plot.draw(&PathElement::new(vec![(t, ya), (t, yb)], grid))?;
        let (px, py) = at(t, ya);
        let text = tick_text(t);
        labels.push((px - text_width(&text, TEXT_SCALE) as i32 / 2, py + 6, text));
    }
    for t in ticks(&y_range) {
        plot.draw(&PathElement::new(vec![(xa, t), (xb, t)], grid))?;
        let (px, py) = at(xa, t);
        let text = tick_text(t);
        labels.push((px - text_width(&text, TEXT_SCALE) as i32 - 6, py - 8, text));
    }
    let axis = BLACK.stroke_width(1);
    plot.draw(&PathElement::new(vec![(xa, ya), (xb, ya)], axis))?;
    plot.draw(&PathElement::new(vec![(xa, ya), (xa, yb)], axis))?;
    let (px, py) = at((xa * xb).sqrt(), ya);
    labels.push((px - 70, py + 28, "ms per frame".to_owned()));

    let mut front: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.front)
        .map(|p| (p.ms, p.rmse))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    plot.draw(&PathElement::new(front, BLUE.stroke_width(2)))?;
    for p in points {
        let (style, radius) = if p.default {
            (RED.filled(), 6)
        } else if p.front {
            (BLUE.filled(), 4)
        } else {
            (RGBColor(120, 120, 120).filled(), 4)
        };
        plot.draw(&Circle::new((p.ms, p.rmse), radius, style))?;
        let (px, py) = at(p.ms, p.rmse);
        let label = free_place(&labels, px + 8, py - 8, p.name);
        labels.push(label);
    }
    Ok(labels)
}

/// A point's label at `(x, y)`, or the nearest place a whole line up or down from it
/// (at most ten lines), right of the point first and then left of it, where it
/// overlaps no label placed so far: the anti-aliasing forms cost about the same and
/// sit in one cluster.
fn free_place(placed: &[Label], x: i32, y: i32, text: &str) -> Label {
    let w = text_width(text, TEXT_SCALE) as i32;
    let h = (GLYPH_HEIGHT * TEXT_SCALE) as i32;
    let overlaps = |x: i32, y: i32| {
        placed.iter().any(|(x2, y2, t2)| {
            let w2 = text_width(t2, TEXT_SCALE) as i32;
            x < x2 + w2 && *x2 < x + w && y < y2 + h && *y2 < y + h
        })
    };
    let lines = (0..=10).flat_map(|i| [i, -i]).skip(1);
    // Left of the point: its right end 16 pixels before the point's label position.
    let left = x - 16 - w;
    let (x, y) = [x, left]
        .into_iter()
        .flat_map(|x| lines.clone().map(move |i| (x, y + i * h)))
        .find(|&(x, y)| !overlaps(x, y))
        .unwrap_or((x, y));
    (x, y, text.to_owned())
}

/// A logarithmic axis range around `values` (their positive, finite ones), widened a
/// little each way; 1..10 when there are none.
fn log_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if hi <= 0.0 {
        return 1.0..10.0;
    }
    // At least a factor of 1.5 across, so that a single point sits inside the range.
    let widen = (hi / lo).powf(0.06).max(1.22);
    lo / widen..hi * widen
}

/// Ticks at 1, 2 and 5 times powers of ten inside `range`; where fewer than two fall
/// inside, the range's ends.
fn ticks(range: &Range<f64>) -> Vec<f64> {
    let first = range.start.log10().floor() as i32;
    let last = range.end.log10().ceil() as i32;
    let mut out: Vec<f64> = (first..=last)
        .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
        .filter(|t| range.contains(t))
        .collect();
    if out.len() < 2 {
        out = vec![range.start, range.end];
    }
    out
}

fn tick_text(v: f64) -> String {
    if v >= 10.0 {
        format!("{v:.0}")
    } else if v >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ranges_and_ticks() {
        let r = log_range([4.0, 200.0].into_iter());
        assert!(r.start < 4.0 && r.end > 200.0, "{r:?}");
        assert_eq!(ticks(&(3.0..250.0)), [5.0, 10.0, 20.0, 50.0, 100.0, 200.0]);
        // A narrow range gets its ends.
        assert_eq!(ticks(&(4.2..4.9)), [4.2, 4.9]);
        assert_eq!(log_range([f64::NAN, -1.0].into_iter()), 1.0..10.0);
        let one = log_range([5.0].into_iter());
        assert!(one.contains(&5.0) && one.end / one.start > 1.4);
        assert_eq!(tick_text(0.5), "0.50");
        assert_eq!(tick_text(12.0), "12");
    }

    #[test]
    fn labels_move_down_out_of_each_others_way() {
        let first = free_place(&[], 10, 10, "aa-4x");
        let second = free_place(std::slice::from_ref(&first), 12, 12, "aa-16x");
        assert_eq!(second.0, 12);
        let h = (GLYPH_HEIGHT * TEXT_SCALE) as i32;
        assert!(second.1 >= first.1 + h || second.1 + h <= first.1);
    }
}
