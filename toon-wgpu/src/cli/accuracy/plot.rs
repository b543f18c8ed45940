//! `accuracy.png`: RMSE against frame time, a row per backend. Left, every variant on
//! logarithmic axes (emulation costs hundreds of ms, plain shading a few; the
//! chapter's literal code errs forty times more than the rest); right, the window
//! around the default on linear axes, where the variants that cost the same within
//! the machine's noise stand apart. Each variant is a point, the Pareto front is
//! joined by a line, the default is red.
//!
//! Where everything goes is `layout`, a pure function from points to boxes; plotters
//! only rasterises circles and lines at those pixels, and the text uses toon's
//! built-in bitmap font (`render::font`), so drawing the plot needs no font files or
//! font libraries on the machine.

mod layout;

use std::ops::Range;

use image::{Rgba, RgbaImage};
use plotters::prelude::*;

use crate::render::font::{draw_text, text_width, GLYPH_HEIGHT};

use super::report::Report;
use layout::{
    linear_range, log_range, text_box, Axis, MarkerKind, PanelLayout, PanelSpec, Point, Rect,
    PANEL, TEXT_SCALE,
};

/// The detail panel's window: the variants within this factor of the default's time
/// and of its error. The forms that evaluate the pattern once, the ramp filter and the
/// exact sRGB curve fall inside (at most 1.26 times the default's RMSE and within
/// lavapipe's noise in time, docs/benchmarks.md); 16x supersampling on the CPU, the
/// emulated precisions and the literal code do not, and the overview shows them apart.
const WINDOW: f64 = 1.3;
/// The legend's strip under the panels.
const LEGEND_HEIGHT: i32 = 36;

const INK: Rgba<u8> = Rgba([20, 20, 20, 255]);
const GRID: RGBColor = RGBColor(225, 225, 225);
const LEADER: RGBColor = RGBColor(140, 140, 140);
const WINDOW_EDGE: RGBColor = RGBColor(120, 120, 120);
const OTHER: RGBColor = RGBColor(110, 110, 110);
/// The front and its points: a blue that stays apart from the default's red and from
/// the grey of the rest.
const FRONT: RGBColor = RGBColor(30, 90, 220);
const DEFAULT: RGBColor = RGBColor(220, 30, 30);

pub fn figure(report: &Report) -> anyhow::Result<RgbaImage> {
    let gpu_name = match &report.gpu_adapter {
        Some(a) => format!("gpu ({})", a.split(" (").next().unwrap_or(a)),
        None => "gpu (not measured)".to_owned(),
    };
    let rows = rows(report, &gpu_name.to_lowercase());
    draw(&rows)
}

/// One backend's points and its name.
struct Row {
    name: String,
    points: Vec<Point>,
}

fn rows(report: &Report, gpu_name: &str) -> Vec<Row> {
    let cpu = report
        .variants
        .iter()
        .map(|v| Point {
            name: v.name.clone(),
            ms: v.cpu_ms,
            rmse: v.rmse * 255.0,
            front: v.pareto_cpu,
            default: v.default,
        })
        .collect();
    let gpu = report
        .variants
        .iter()
        .filter_map(|v| {
            Some(Point {
                name: v.name.clone(),
                ms: v.gpu_ms?,
                rmse: v.gpu_error.as_ref()?.rmse * 255.0,
                front: v.pareto_gpu,
                default: v.default,
            })
        })
        .collect();
    vec![
        Row {
            name: "cpu simulator".to_owned(),
            points: cpu,
        },
        Row {
            name: gpu_name.to_owned(),
            points: gpu,
        },
    ]
}

/// The layout of the whole figure: per row an overview and a detail panel (none for a
/// backend without measurements), and the size of the figure.
fn figure_layout(rows: &[Row]) -> (Vec<PanelLayout>, Vec<layout::Text>, (u32, u32)) {
    let mut panels = Vec::new();
    let mut notes = Vec::new();
    for (r, row) in rows.iter().enumerate() {
        let y0 = r as i32 * PANEL.1;
        if row.points.is_empty() {
            notes.push(layout::Text {
                text: format!("{}: no measurements", row.name),
                rect: text_box(8, y0 + 8, &format!("{}: no measurements", row.name)),
            });
            continue;
        }
        let window = window(&row.points);
        let in_window = |p: &Point| window.0.contains(&p.ms) && window.1.contains(&p.rmse);
        let crowd = row.points.iter().filter(|p| in_window(p)).count();
        let overview = PanelSpec {
            origin: (0, y0),
            title: format!("{}: every variant", row.name),
            x: Axis {
                range: log_range(row.points.iter().map(|p| p.ms)),
                log: true,
            },
            y: Axis {
                range: log_range(row.points.iter().map(|p| p.rmse)),
                log: true,
            },
            points: &row.points,
            labelled: row.points.iter().map(|p| !in_window(p)).collect(),
            window: Some((
                window.0.clone(),
                window.1.clone(),
                format!("{crowd} shown at right"),
            )),
        };
        let detail = PanelSpec {
            origin: (PANEL.0, y0),
            title: format!("{}: near the default", row.name),
            x: Axis {
                range: window.0.clone(),
                log: false,
            },
            y: Axis {
                range: window.1.clone(),
                log: false,
            },
            points: &row.points,
            labelled: vec![true; row.points.len()],
            window: None,
        };
        panels.push(layout::panel(&overview));
        panels.push(layout::panel(&detail));
    }
    // Two panels a row; a row without measurements keeps its place for its note.
    let width = panels
        .iter()
        .map(|p| p.frame.right())
        .fold(2 * PANEL.0, i32::max);
    let height = rows.len() as i32 * PANEL.1 + LEGEND_HEIGHT;
    (panels, notes, (width as u32, height as u32))
}

/// The detail panel's axis ranges: around the points within [`WINDOW`] of the
/// default's time and error (the default alone where it has none, or the first point
/// where no variant is the default).
fn window(points: &[Point]) -> (Range<f64>, Range<f64>) {
    let center = points.iter().find(|p| p.default).unwrap_or(&points[0]);
    let near = |v: f64, c: f64| v >= c / WINDOW && v <= c * WINDOW;
    let crowd: Vec<&Point> = points
        .iter()
        .filter(|p| near(p.ms, center.ms) && near(p.rmse, center.rmse))
        .collect();
    (
        linear_range(crowd.iter().map(|p| p.ms)),
        linear_range(crowd.iter().map(|p| p.rmse)),
    )
}

/// The legend under the panels: what the colours and the grey box mean.
fn legend(height: i32) -> Vec<(Option<MarkerKind>, layout::Text)> {
    let y = height - LEGEND_HEIGHT + (LEGEND_HEIGHT - (GLYPH_HEIGHT * TEXT_SCALE) as i32) / 2;
    let items = [
        (Some(MarkerKind::Default), "the default"),
        (Some(MarkerKind::Front), "on the pareto front (joined)"),
        (Some(MarkerKind::Other), "not on it"),
        (None, "box: the window shown at right"),
    ];
    let mut x = 16;
    items
        .into_iter()
        .map(|(kind, text)| {
            let start = x + 20;
            x = start + text_width(text, TEXT_SCALE) as i32 + 32;
            (
                kind,
                layout::Text {
                    text: text.to_owned(),
                    rect: text_box(start, y, text),
                },
            )
        })
        .collect()
}

fn draw(rows: &[Row]) -> anyhow::Result<RgbaImage> {
    let (panels, notes, (w, h)) = figure_layout(rows);
    let legend = legend(h as i32);
    let mut rgb = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        for panel in &panels {
            draw_panel(&root, panel)?;
        }
        for (kind, text) in &legend {
            let (x, y) = (text.rect.x - 12, text.rect.y + text.rect.h / 2);
            match kind {
                Some(kind) => {
                    let color = marker_color(*kind);
                    root.draw(&Circle::new((x, y), kind.radius(), color.filled()))?;
                }
                None => root.draw(&Rectangle::new(
                    [(x - 6, y - 6), (x + 6, y + 6)],
                    WINDOW_EDGE.stroke_width(1),
                ))?,
            }
        }
        root.present()?;
    }
    let mut image = RgbaImage::from_fn(w, h, |x, y| {
        let i = ((y * w + x) * 3) as usize;
        Rgba([rgb[i], rgb[i + 1], rgb[i + 2], 255])
    });
    let texts = panels
        .iter()
        .flat_map(PanelLayout::texts)
        .chain(&notes)
        .chain(legend.iter().map(|(_, t)| t));
    for t in texts {
        let (x, y) = (t.rect.x.max(0) as u32, t.rect.y.max(0) as u32);
        draw_text(&mut image, x, y, &t.text, TEXT_SCALE, INK);
    }
    Ok(image)
}

fn marker_color(kind: MarkerKind) -> RGBColor {
    match kind {
        MarkerKind::Default => DEFAULT,
        MarkerKind::Front => FRONT,
        MarkerKind::Other => OTHER,
    }
}

fn draw_panel(
    root: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    panel: &PanelLayout,
) -> anyhow::Result<()> {
    let Rect { x, y, w, h } = panel.plot;
    let (right, bottom) = (x + w - 1, y + h - 1);
    for (tx, _) in &panel.x_ticks {
        root.draw(&PathElement::new(vec![(*tx, y), (*tx, bottom)], GRID))?;
    }
    for (ty, _) in &panel.y_ticks {
        root.draw(&PathElement::new(vec![(x, *ty), (right, *ty)], GRID))?;
    }
    let axis = BLACK.stroke_width(1);
    root.draw(&PathElement::new(vec![(x, bottom), (right, bottom)], axis))?;
    root.draw(&PathElement::new(vec![(x, y), (x, bottom)], axis))?;
    if let Some((r, _)) = &panel.window {
        root.draw(&Rectangle::new(
            [(r.x, r.y), (r.right() - 1, r.bottom() - 1)],
            WINDOW_EDGE.stroke_width(1),
        ))?;
    }
    let pixel = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    for label in panel.all_labels() {
        if let Some((a, b)) = label.leader {
            root.draw(&PathElement::new(vec![pixel(a), pixel(b)], LEADER))?;
        }
    }
    for (a, b) in &panel.front {
        root.draw(&PathElement::new(
            vec![pixel(*a), pixel(*b)],
            FRONT.stroke_width(2),
        ))?;
    }
    // The default last, so that it is never hidden under a point it shares pixels with.
    let mut markers = panel.markers.clone();
    markers.sort_by_key(|m| m.kind == MarkerKind::Default);
    for m in markers {
        let color = marker_color(m.kind);
        root.draw(&Circle::new(m.center, m.radius, color.filled()))?;
    }
    Ok(())
}
