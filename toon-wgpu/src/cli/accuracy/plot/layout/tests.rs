//! The plot's boxes checked against each other. The extents are the ones the figure is
//! drawn with: toon's bitmap font's `text_width` and `GLYPH_HEIGHT` at `TEXT_SCALE`
//! for every text, a marker's circle as its square. "Overlap" is any shared pixel:
//! there is no tolerance, a label one pixel into another box fails.

use super::super::{figure_layout, Row};
use super::*;

/// Everything wrong with one panel's placement, in words.
fn problems(panel: &PanelLayout) -> Vec<String> {
    let mut out = Vec::new();
    let texts: Vec<&Text> = panel.texts().collect();
    for t in &texts {
        // Cut-off text: every text wholly inside its own panel.
        if !panel.frame.contains(&t.rect) {
            out.push(format!(
                "`{}` {:?} leaves the panel {:?}",
                t.text, t.rect, panel.frame
            ));
        }
    }
    for (i, a) in texts.iter().enumerate() {
        for b in &texts[i + 1..] {
            if a.rect.intersects(&b.rect) {
                out.push(format!(
                    "`{}` {:?} overlaps `{}` {:?}",
                    a.text, a.rect, b.text, b.rect
                ));
            }
        }
        for m in &panel.markers {
            if a.rect.intersects(&m.rect()) {
                out.push(format!(
                    "`{}` {:?} covers marker {}",
                    a.text, a.rect, m.point
                ));
            }
        }
    }
    for label in panel.all_labels() {
        if !label.free {
            out.push(format!("`{}` found no free place", label.text.text));
        }
        let r = label.text.rect;
        // On one line with another text, a space's width apart at least.
        for t in texts.iter().filter(|t| t.rect != r) {
            let same_line = r.y < t.rect.bottom() && t.rect.y < r.bottom();
            let gap = (t.rect.x - r.right()).max(r.x - t.rect.right());
            if same_line && gap < WORD_GAP {
                out.push(format!("`{}` runs into `{}`", label.text.text, t.text));
            }
        }
        if let Some((_, window)) = panel.window.as_ref().map(|(w, l)| (l, w)) {
            if r.intersects(window) {
                out.push(format!("`{}` lies in the window's box", label.text.text));
            }
        }
        for (a, b) in &panel.front {
            if r.crosses(*a, *b) {
                out.push(format!("`{}` covers the pareto front", label.text.text));
            }
        }
        let Some((a, b)) = label.leader else {
            continue;
        };
        // A marker on top of the label's own, or inside the window's box, is where any
        // leader starts: only the others must stay clear of it.
        let own = panel
            .markers
            .iter()
            .find(|m| m.point == label.point)
            .map(Marker::rect);
        let anchor = own.or(panel.window.as_ref().map(|(w, _)| *w));
        let apart = |m: &&Marker| anchor.is_none_or(|a| !exempt(&a, &m.rect()));
        for m in panel
            .markers
            .iter()
            .filter(|m| m.point != label.point)
            .filter(apart)
        {
            if m.rect().crosses(a, b) {
                let name = &label.text.text;
                out.push(format!("`{name}`'s leader crosses marker {}", m.point));
            }
        }
        for t in texts.iter().filter(|t| t.rect != label.text.rect) {
            if t.rect.crosses(a, b) {
                out.push(format!(
                    "`{}`'s leader crosses `{}`",
                    label.text.text, t.text
                ));
            }
        }
    }
    out
}

fn assert_readable(rows: &[Row]) {
    let (panels, _, _) = figure_layout(rows);
    let found: Vec<String> = panels.iter().flat_map(problems).collect();
    assert!(
        found.is_empty(),
        "{} problems:\n{}",
        found.len(),
        found.join("\n")
    );
    // Every point with a marker is named in some panel of its row.
    for (r, row) in rows.iter().enumerate() {
        for (i, p) in row.points.iter().enumerate() {
            let named = panels[2 * r..2 * r + 2]
                .iter()
                .any(|panel| panel.labels.iter().any(|l| l.point == i));
            assert!(named, "`{}` of row {r} has no label", p.name);
        }
    }
}

/// The rows of the figure in docs/accuracy/, from its `accuracy.json`.
fn documented_rows() -> Vec<Row> {
    let json: serde_json::Value = serde_json::from_str(include_str!(
        "../../../../../../docs/accuracy/accuracy.json"
    ))
    .expect("docs/accuracy/accuracy.json parses");
    let variants = json["variants"].as_array().expect("a variants list");
    let point = |v: &serde_json::Value, ms: &str, rmse: f64, front: &str| Point {
        name: v["name"].as_str().expect("a name").to_owned(),
        ms: v[ms].as_f64().expect("a time"),
        rmse: rmse * 255.0,
        front: v[front].as_bool().expect("a front flag"),
        default: v["default"].as_bool().expect("a default flag"),
    };
    let cpu = variants
        .iter()
        .map(|v| point(v, "cpu_ms", v["rmse"].as_f64().unwrap(), "pareto_cpu"))
        .collect();
    let gpu = variants
        .iter()
        .filter(|v| v["gpu_ms"].is_number())
        .map(|v| {
            point(
                v,
                "gpu_ms",
                v["gpu_error"]["rmse"].as_f64().unwrap(),
                "pareto_gpu",
            )
        })
        .collect();
    vec![
        Row {
            name: "cpu simulator".into(),
            points: cpu,
        },
        Row {
            name: "gpu (llvmpipe)".into(),
            points: gpu,
        },
    ]
}

#[test]
fn the_documented_figures_labels_overlap_nothing() {
    let rows = documented_rows();
    assert!(
        rows[0].points.len() >= 10,
        "the docs' run has every variant"
    );
    assert_readable(&rows);
}

#[test]
fn points_on_one_pixel_get_labels_fanned_out_around_it() {
    let points: Vec<Point> = (0..13)
        .map(|i| Point {
            name: format!("variant-{i}"),
            ms: 20.0,
            rmse: 2.5,
            front: i < 2,
            default: i == 0,
        })
        .collect();
    assert_readable(&[Row {
        name: "cpu".into(),
        points,
    }]);
}

#[test]
fn a_default_equal_to_the_reference_still_lays_out() {
    // An error of 0 (a tiny frame can equal its reference) has no place on a log axis;
    // the window around it then reaches 0 and is clipped to the plot area.
    let points: Vec<Point> = (0..4)
        .map(|i| Point {
            name: format!("v{i}"),
            ms: 1.0 + f64::from(i),
            rmse: if i == 0 { 0.0 } else { f64::from(i) },
            front: i < 2,
            default: i == 0,
        })
        .collect();
    let (panels, _, _) = figure_layout(&[Row {
        name: "cpu".into(),
        points,
    }]);
    let found: Vec<String> = panels.iter().flat_map(problems).collect();
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// A seeded xorshift64, so that a failing set fails again.
fn next(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn random_sets_of_thirteen_variants_are_labelled_apart() {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    for set in 0..40 {
        // Half of them crowd within 20 % of the default, as the anti-aliasing forms
        // do; the rest spread over the decades the emulated and literal variants span.
        let points: Vec<Point> = (0..13)
            .map(|i| {
                let (ms, rmse) = if i % 2 == 0 {
                    (
                        24.0 * (0.8 + 0.4 * next(&mut state)),
                        2.5 * (0.8 + 0.4 * next(&mut state)),
                    )
                } else {
                    (
                        2.0 * 250f64.powf(next(&mut state)),
                        150f64.powf(next(&mut state)),
                    )
                };
                Point {
                    name: format!("set{set}-v{i}"),
                    ms,
                    rmse,
                    front: i % 3 == 0,
                    default: i == 0,
                }
            })
            .collect();
        assert_readable(&[Row {
            name: "cpu".into(),
            points,
        }]);
    }
}

#[test]
fn ranges_and_ticks() {
    let r = log_range([4.0, 200.0].into_iter());
    assert!(r.start < 4.0 && r.end > 200.0, "{r:?}");
    let log = |range: Range<f64>| Axis { range, log: true };
    let values = |axis: &Axis| ticks(axis).into_iter().map(|t| t.0).collect::<Vec<_>>();
    assert_eq!(
        values(&log(3.0..250.0)),
        [5.0, 10.0, 20.0, 50.0, 100.0, 200.0]
    );
    // A narrow range gets its ends.
    assert_eq!(values(&log(4.2..4.9)), [4.2, 4.9]);
    assert_eq!(log_range([f64::NAN, -1.0].into_iter()), 1.0..10.0);
    let one = log_range([5.0].into_iter());
    assert!(one.contains(&5.0) && one.end / one.start > 1.4);
    // Linear: a round step, as many decimals as it needs.
    let linear = Axis {
        range: 2.45..3.27,
        log: false,
    };
    let texts: Vec<String> = ticks(&linear).into_iter().map(|t| t.1).collect();
    assert_eq!(texts, ["2.6", "2.8", "3.0", "3.2"]);
    assert_eq!(tick_text(0.5, None), "0.50");
    assert_eq!(tick_text(12.0, None), "12");
    assert_eq!(tick_text(25.0, Some(0.5)), "25.0");
}

#[test]
fn a_segment_crosses_a_box_only_where_it_enters_it() {
    let r = Rect {
        x: 10,
        y: 10,
        w: 10,
        h: 10,
    };
    assert!(r.crosses((0.0, 15.0), (30.0, 15.0)));
    assert!(!r.crosses((0.0, 0.0), (30.0, 5.0)));
    assert!(r.crosses((12.0, 12.0), (13.0, 13.0)), "wholly inside");
    assert!(segments_cross(
        ((0.0, 0.0), (2.0, 2.0)),
        ((0.0, 2.0), (2.0, 0.0))
    ));
    assert!(!segments_cross(
        ((0.0, 0.0), (1.0, 1.0)),
        ((2.0, 2.0), (3.0, 0.0))
    ));
}
