//! Where everything of one panel of `accuracy.png` goes, in figure pixels, as plain
//! data: the plot area, the ticks, the titles, the markers, the Pareto front and each
//! variant's label with its leader line. Nothing here draws, so the placement can be
//! checked box against box (`tests`), with the same text extents the drawing uses:
//! toon's bitmap font's `text_width` and `GLYPH_HEIGHT` at [`TEXT_SCALE`].
//!
//! The variants crowd: most cost the same time within the machine's noise and differ
//! in error by a few percent, so on axes that also hold the emulated and the literal
//! variants (ten times slower, forty times worse) their markers lie on top of each
//! other. An overview panel therefore labels only the points outside a window around
//! the default, and a detail panel shows that window on linear axes, where the same
//! points stand apart. In both, each label is put at the nearest free place around its
//! marker, joined to it by a leader line when it had to move away.

use std::ops::Range;

use crate::render::font::{text_width, ADVANCE, GLYPH_HEIGHT};

/// The labels' font scale: 16-pixel letters, 12 pixels tall where the documentation
/// shows the 1280-pixel figure in a column about 980 pixels wide.
pub const TEXT_SCALE: u32 = 2;
/// Size of one panel, pixels.
pub const PANEL: (i32, i32) = (640, 480);
/// The plot area inside a panel: left (room for the y ticks), right, top (the title
/// and the y axis' title), bottom (the x ticks and the x axis' title).
const MARGIN: (i32, i32, i32, i32) = (70, 24, 64, 52);
/// Free pixels kept around a label, so that it does not touch what it avoids.
const PAD: i32 = 2;
/// The least gap beside a label to another text: the font's space at [`TEXT_SCALE`]
/// (its advance, 6 font pixels).
const WORD_GAP: i32 = (ADVANCE * TEXT_SCALE) as i32;
/// Gap between an axis and its tick labels.
const TICK_GAP: i32 = 6;
/// How far a label may move from its marker, pixels: past this the panel is full.
const MAX_DISTANCE: i32 = 480;
/// The step between the places tried for a label, pixels.
const GRID: i32 = 3;
/// A label closer to its marker than this needs no leader line.
const LEADER_MIN: f64 = 6.0;

/// A rectangle in figure pixels: `x..x + w` by `y..y + h`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x: i32,
    pub y: i32,
    pub w: i32,
    pub h: i32,
}

impl Rect {
    pub fn right(&self) -> i32 {
        self.x + self.w
    }

    pub fn bottom(&self) -> i32 {
        self.y + self.h
    }

    /// Whether the two share any pixel.
    pub fn intersects(&self, other: &Rect) -> bool {
        self.x < other.right()
            && other.x < self.right()
            && self.y < other.bottom()
            && other.y < self.bottom()
    }

    /// Whether `other` lies wholly inside.
    pub fn contains(&self, other: &Rect) -> bool {
        other.x >= self.x
            && other.y >= self.y
            && other.right() <= self.right()
            && other.bottom() <= self.bottom()
    }

    fn grow(&self, by: i32) -> Rect {
        Rect {
            x: self.x - by,
            y: self.y - by,
            w: self.w + 2 * by,
            h: self.h + 2 * by,
        }
    }

    fn center(&self) -> (f64, f64) {
        (
            f64::from(self.x) + f64::from(self.w) / 2.0,
            f64::from(self.y) + f64::from(self.h) / 2.0,
        )
    }

    /// Whether the segment from `a` to `b` passes through the rectangle (Liang and
    /// Barsky's clip: some part of it is left inside).
    pub fn crosses(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        clip(a, b, self).is_some()
    }
}

/// The part of the segment `a`..`b` inside `r`, if any (Liang–Barsky).
pub fn clip(a: (f64, f64), b: (f64, f64), r: &Rect) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    let edges = [
        (-dx, a.0 - f64::from(r.x)),
        (dx, f64::from(r.right()) - a.0),
        (-dy, a.1 - f64::from(r.y)),
        (dy, f64::from(r.bottom()) - a.1),
    ];
    for (p, q) in edges {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 < t1).then_some({
        (
            (a.0 + t0 * dx, a.1 + t0 * dy),
            (a.0 + t1 * dx, a.1 + t1 * dy),
        )
    })
}

/// A text's box at the bitmap font's extents.
pub fn text_box(x: i32, y: i32, text: &str) -> Rect {
    Rect {
        x,
        y,
        w: text_width(text, TEXT_SCALE) as i32,
        h: (GLYPH_HEIGHT * TEXT_SCALE) as i32,
    }
}

/// A piece of text and the box it is drawn in.
#[derive(Clone, Debug, PartialEq)]
pub struct Text {
    pub text: String,
    pub rect: Rect,
}

impl Text {
    fn at(x: i32, y: i32, text: impl Into<String>) -> Text {
        let text = text.into();
        Text {
            rect: text_box(x, y, &text),
            text,
        }
    }
}

/// One variant as the plot sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub name: String,
    /// Median frame time, ms.
    pub ms: f64,
    /// Interior RMSE, in 1/255 steps.
    pub rmse: f64,
    pub front: bool,
    pub default: bool,
}

/// What a marker means, which sets its colour and size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerKind {
    Default,
    Front,
    Other,
}

impl MarkerKind {
    /// The marker's radius, pixels: the default larger, so that it shows where others
    /// crowd around it.
    pub fn radius(self) -> i32 {
        match self {
            MarkerKind::Default => 5,
            MarkerKind::Front | MarkerKind::Other => 3,
        }
    }
}

/// A point's marker: a filled circle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marker {
    /// Index of the point in the panel's points.
    pub point: usize,
    pub center: (i32, i32),
    pub radius: i32,
    pub kind: MarkerKind,
}

impl Marker {
    /// The square the circle is drawn in.
    pub fn rect(&self) -> Rect {
        Rect {
            x: self.center.0 - self.radius,
            y: self.center.1 - self.radius,
            w: 2 * self.radius + 1,
            h: 2 * self.radius + 1,
        }
    }
}

/// A variant's label and, where it stands away from its marker, the line joining them.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Index of the point in the panel's points (`usize::MAX` for the window's caption).
    pub point: usize,
    pub text: Text,
    pub leader: Option<((f64, f64), (f64, f64))>,
    /// False where no free place was found and the label sits on something.
    pub free: bool,
}

/// One axis: its range and whether it is logarithmic.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub range: Range<f64>,
    pub log: bool,
}

impl Axis {
    /// Where `v` falls in the range, 0 at its start and 1 at its end.
    fn fraction(&self, v: f64) -> f64 {
        let t = |v: f64| if self.log { v.log10() } else { v };
        (t(v) - t(self.range.start)) / (t(self.range.end) - t(self.range.start))
    }
}

/// What one panel shows.
#[derive(Clone, Debug)]
pub struct PanelSpec<'a> {
    /// The panel's top-left corner in the figure.
    pub origin: (i32, i32),
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    /// Every variant; those outside the axes' ranges are not drawn, but the Pareto
    /// front runs through them (clipped to the plot area).
    pub points: &'a [Point],
    /// Which points get a label (the others are left to the detail panel).
    pub labelled: Vec<bool>,
    /// A window of data (ms, rmse) drawn as a box, with its caption: where the detail
    /// panel looks.
    pub window: Option<(Range<f64>, Range<f64>, String)>,
}

/// Everything of one panel, in figure pixels.
#[derive(Clone, Debug)]
pub struct PanelLayout {
    /// The whole panel.
    pub frame: Rect,
    /// The plot area, inside the axes.
    pub plot: Rect,
    /// The title and the axes' titles.
    pub titles: Vec<Text>,
    /// Tick positions (x in pixels, then y in pixels) with their labels.
    pub x_ticks: Vec<(i32, Text)>,
    pub y_ticks: Vec<(i32, Text)>,
    pub markers: Vec<Marker>,
    /// The Pareto front, in order of time, clipped to the plot area (pieces).
    pub front: Vec<((f64, f64), (f64, f64))>,
    /// The window's box and its caption, placed like a label.
    pub window: Option<(Rect, Label)>,
    pub labels: Vec<Label>,
}

impl PanelLayout {
    /// Every piece of text: titles, ticks, labels and the window's caption.
    pub fn texts(&self) -> impl Iterator<Item = &Text> {
        self.titles
            .iter()
            .chain(self.x_ticks.iter().map(|(_, t)| t))
            .chain(self.y_ticks.iter().map(|(_, t)| t))
            .chain(self.window.iter().map(|(_, l)| &l.text))
            .chain(self.labels.iter().map(|l| &l.text))
    }

    /// Every label with a leader line, the window's caption included.
    pub fn all_labels(&self) -> impl Iterator<Item = &Label> {
        self.window.iter().map(|(_, l)| l).chain(&self.labels)
    }
}

/// Lays one panel out.
pub fn panel(spec: &PanelSpec<'_>) -> PanelLayout {
    let (ox, oy) = spec.origin;
    let frame = Rect {
        x: ox,
        y: oy,
        w: PANEL.0,
        h: PANEL.1,
    };
    let plot = Rect {
        x: ox + MARGIN.0,
        y: oy + MARGIN.2,
        w: PANEL.0 - MARGIN.0 - MARGIN.1,
        h: PANEL.1 - MARGIN.2 - MARGIN.3,
    };
    let px = |x: f64| f64::from(plot.x) + spec.x.fraction(x) * f64::from(plot.w - 1);
    let py = |y: f64| f64::from(plot.bottom() - 1) - spec.y.fraction(y) * f64::from(plot.h - 1);
    let line = (GLYPH_HEIGHT * TEXT_SCALE) as i32;

    let x_title = if spec.x.log {
        "ms per frame (log)"
    } else {
        "ms per frame"
    };
    let y_title = if spec.y.log {
        "rmse, 1/255 steps (log)"
    } else {
        "rmse, 1/255 steps"
    };
    let titles = vec![
        Text::at(ox + 8, oy + 8, &spec.title),
        Text::at(ox + 8, plot.y - line - 8, y_title),
        Text::at(
            plot.x + (plot.w - text_box(0, 0, x_title).w) / 2,
            plot.bottom() + TICK_GAP + line + 6,
            x_title,
        ),
    ];
    let x_ticks = thin(
        ticks(&spec.x)
            .into_iter()
            .map(|(v, text)| {
                let x = px(v).round() as i32;
                let w = text_box(0, 0, &text).w;
                (x, Text::at(x - w / 2, plot.bottom() + TICK_GAP, text))
            })
            .collect(),
        |a, b| a.rect.grow(4).intersects(&b.rect),
    );
    let y_ticks = thin(
        ticks(&spec.y)
            .into_iter()
            .map(|(v, text)| {
                let y = py(v).round() as i32;
                let w = text_box(0, 0, &text).w;
                (y, Text::at(plot.x - TICK_GAP - w, y - line / 2, text))
            })
            .collect(),
        |a, b| a.rect.grow(2).intersects(&b.rect),
    );

    // Points outside the axes' ranges (the detail panel's window) have no marker.
    let inside = |p: &Point| spec.x.range.contains(&p.ms) && spec.y.range.contains(&p.rmse); // Where the axes meet, the first x tick can run into the lowest y tick: it goes.
    let x_ticks: Vec<(i32, Text)> = x_ticks
        .into_iter()
        .filter(|(_, t)| {
            !y_ticks
                .iter()
                .any(|(_, y)| y.rect.grow(2).intersects(&t.rect))
        })
        .collect();

    let markers: Vec<Marker> = spec
        .points
        .iter()
        .enumerate()
        .filter(|(_, p)| inside(p))
        .map(|(point, p)| {
            let kind = if p.default {
                MarkerKind::Default
            } else if p.front {
                MarkerKind::Front
            } else {
                MarkerKind::Other
            };
            Marker {
                point,
                center: (px(p.ms).round() as i32, py(p.rmse).round() as i32),
                radius: kind.radius(),
                kind,
            }
        })
        .collect();

    let mut front: Vec<(f64, f64)> = spec
        .points
        .iter()
        .filter(|p| p.front)
        .map(|p| (px(p.ms), py(p.rmse)))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let front: Vec<_> = front
        .windows(2)
        .filter_map(|w| clip(w[0], w[1], &plot))
        .collect();

    let mut placer = Placer {
        area: plot,
        fixed: titles
            .iter()
            .chain(x_ticks.iter().map(|(_, t)| t))
            .chain(y_ticks.iter().map(|(_, t)| t))
            .map(|t| t.rect)
            .collect(),
        markers: markers.iter().map(Marker::rect).collect(),
        segments: front.clone(),
        placed: Vec::new(),
        leaders: Vec::new(),
    };
    let window = spec.window.as_ref().map(|(xs, ys, caption)| {
        // Clamped to the plot area: a window reaching 0 has no place on a log axis.
        let clamp_x = |v: f64| v.clamp(f64::from(plot.x), f64::from(plot.right() - 1));
        let clamp_y = |v: f64| v.clamp(f64::from(plot.y), f64::from(plot.bottom() - 1));
        let (x0, x1) = (
            clamp_x(px(xs.start)).floor() as i32,
            clamp_x(px(xs.end)).ceil() as i32,
        );
        let (y0, y1) = (
            clamp_y(py(ys.end)).floor() as i32,
            clamp_y(py(ys.start)).ceil() as i32,
        );
        let rect = Rect {
            x: x0,
            y: y0,
            w: x1 - x0 + 1,
            h: y1 - y0 + 1,
        };
        placer.fixed.push(rect);
        let label = placer.place(usize::MAX, rect, caption);
        (rect, label)
    });
    let labelled: Vec<&Marker> = markers
        .iter()
        .filter(|m| spec.labelled.get(m.point).copied().unwrap_or(true))
        .collect();
    // The default first, then the front, then the rest from the fastest: the labels
    // a reader looks for first get the places nearest their points. A greedy
    // placement can corner a late label, so where that order leaves one without a
    // free place, others are tried: top to bottom, bottom to top, and the first
    // reversed; the first that frees every label wins, else the one freeing most.
    let point = |m: &Marker| &spec.points[m.point];
    let rank = |p: &Point| (!p.default, !p.front);
    let mut first = labelled.clone();
    first.sort_by(|a, b| {
        let (pa, pb) = (point(a), point(b));
        rank(pa)
            .cmp(&rank(pb))
            .then(pa.ms.total_cmp(&pb.ms))
            .then(pa.rmse.total_cmp(&pb.rmse))
    });
    let mut top_down = labelled.clone();
    top_down.sort_by_key(|m| (m.center.1, m.center.0));
    let bottom_up: Vec<&Marker> = top_down.iter().rev().copied().collect();
    let reversed: Vec<&Marker> = first.iter().rev().copied().collect();
    let attempt = |order: &[&Marker]| {
        let mut placer = placer.clone();
        let labels: Vec<Label> = order
            .iter()
            .map(|m| placer.place(m.point, m.rect(), &point(m).name))
            .collect();
        let stuck = labels.iter().filter(|l| !l.free).count();
        (stuck, labels)
    };
    let mut best: Option<(usize, Vec<Label>)> = None;
    for order in [first, top_down, bottom_up, reversed] {
        let (stuck, labels) = attempt(&order);
        if best.as_ref().is_none_or(|(s, _)| stuck < *s) {
            best = Some((stuck, labels));
        }
        if stuck == 0 {
            break;
        }
    }
    let mut labels = best.map(|(_, l)| l).unwrap_or_default();
    labels.sort_by_key(|l| l.point);
    PanelLayout {
        frame,
        plot,
        titles,
        x_ticks,
        y_ticks,
        markers,
        front,
        window,
        labels,
    }
}

/// Drops ticks whose labels would run into the one kept before them.
fn thin(ticks: Vec<(i32, Text)>, clash: impl Fn(&Text, &Text) -> bool) -> Vec<(i32, Text)> {
    let mut kept: Vec<(i32, Text)> = Vec::new();
    for tick in ticks {
        if kept.last().is_none_or(|last| !clash(&last.1, &tick.1)) {
            kept.push(tick);
        }
    }
    kept
}

/// Finds free places for labels one at a time, each avoiding all placed before it.
#[derive(Clone)]
struct Placer {
    /// Where labels may go: the plot area.
    area: Rect,
    /// Titles, ticks and the window's box.
    fixed: Vec<Rect>,
    markers: Vec<Rect>,
    /// The Pareto front, which labels must leave visible.
    segments: Vec<((f64, f64), (f64, f64))>,
    placed: Vec<Rect>,
    leaders: Vec<((f64, f64), (f64, f64))>,
}

impl Placer {
    /// The label `text` of `anchor` (a marker's square, or the window's box) at the
    /// nearest free place beside it: every position on a [`GRID`]-pixel grid over the
    /// plot area wholly right or left of it, nearest first (by the gap between the
    /// boxes; right before left, on its line before above or below it). Free means overlapping no text,
    /// marker, front, placed label or leader, inside the plot area, with a leader line
    /// that crosses no other marker or label, nor (unless nothing else is free)
    /// another leader. Candidates on a grid rather than in a
    /// few directions let a crowd's labels stack in columns beside it, their leaders
    /// fanning out between them. Where nothing is free (a panel too full), the label
    /// goes right of its point, marked not free.
    fn place(&mut self, point: usize, anchor: Rect, text: &str) -> Label {
        let size = text_box(0, 0, text);
        let right_of = |rect: &Rect| Rect {
            x: anchor.right() + PAD + 1,
            y: anchor.y + (anchor.h - rect.h) / 2,
            ..*rect
        };
        let mut candidates: Vec<(i32, Rect)> = (self.area.x..self.area.right() - size.w)
            .step_by(GRID as usize)
            .flat_map(|x| {
                (self.area.y..self.area.bottom() - size.h)
                    .step_by(GRID as usize)
                    .map(move |y| Rect { x, y, ..size })
            })
            .chain([right_of(&size)])
            .map(|rect| (cost(anchor, rect), rect))
            .filter(|(c, _)| *c <= MAX_DISTANCE * 2)
            .collect();
        candidates.sort_by_key(|(c, r)| (*c, r.y, r.x));
        // Beside the anchor first, not above or below it: a label there would close
        // the way out for the leader lines of its neighbours' labels, and a crowd's
        // labels then stack in a column either side. Only where nothing beside it is
        // free does a label go above or below.
        let beside = |rect: &Rect| rect.x > anchor.right() + PAD || rect.right() + PAD < anchor.x;
        // Last, its leader may cross another leader (two lines crossing still lead
        // each to its point; a label on a line or marker would not).
        let free = |rect: &Rect, cross: bool| {
            let leader = leader(anchor, *rect);
            self.is_free(*rect, leader, anchor, cross)
                .then_some((*rect, leader))
        };
        let found = (candidates.iter().filter(|(_, r)| beside(r)))
            .find_map(|(_, r)| free(r, false))
            .or_else(|| candidates.iter().find_map(|(_, r)| free(r, false)))
            .or_else(|| candidates.iter().find_map(|(_, r)| free(r, true)));
        let (rect, leader, free) = match found {
            Some((rect, leader)) => (rect, leader, true),
            None => (right_of(&size), None, false),
        };
        self.placed.push(rect);
        self.leaders.extend(leader);
        Label {
            point,
            text: Text {
                text: text.to_owned(),
                rect,
            },
            leader,
            free,
        }
    }

    fn is_free(
        &self,
        rect: Rect,
        leader: Option<((f64, f64), (f64, f64))>,
        anchor: Rect,
        cross_leaders: bool,
    ) -> bool {
        let padded = rect.grow(PAD);
        if !self.area.contains(&padded) {
            return false;
        }
        // Side by side, two texts need a space's width between them, or they read as
        // one word.
        let spaced = Rect {
            x: rect.x - WORD_GAP,
            w: rect.w + 2 * WORD_GAP,
            ..padded
        };
        let blocked = self.markers.iter().any(|r| r.intersects(&padded))
            || (self.fixed.iter().chain(&self.placed)).any(|r| r.intersects(&spaced));
        // Neither the front nor the leader lines placed so far may run under it.
        let lines = self.segments.iter().chain(&self.leaders);
        if blocked || lines.into_iter().any(|s| padded.crosses(s.0, s.1)) {
            return false;
        }
        let Some((a, b)) = leader else {
            return true;
        };
        // Markers that share pixels with a marker anchor, or lie inside the window's
        // box, are where any leader starts.
        let others = self.markers.iter().filter(|m| !exempt(&anchor, m));
        let crosses_box = others
            .chain(&self.placed)
            .chain(self.fixed.iter().filter(|r| **r != anchor))
            .any(|r| r.crosses(a, b));
        !crosses_box && (cross_leaders || !self.leaders.iter().any(|l| segments_cross((a, b), *l)))
    }
}

/// Whether `marker` may touch a leader line from `anchor`: it shares pixels with the
/// anchor (points on top of each other), or the anchor is a box around it.
pub fn exempt(anchor: &Rect, marker: &Rect) -> bool {
    let anchor_is_marker = anchor.w <= 2 * MarkerKind::Default.radius() + 1;
    anchor.intersects(marker) && (anchor_is_marker || anchor.contains(marker))
}

/// The leader line from `anchor`'s edge to the nearest point of the label's box, or
/// none where the label is close enough to read as its point's.
fn leader(anchor: Rect, label: Rect) -> Option<((f64, f64), (f64, f64))> {
    let (cx, cy) = anchor.center();
    let near = (
        cx.clamp(f64::from(label.x), f64::from(label.right())),
        cy.clamp(f64::from(label.y), f64::from(label.bottom())),
    );
    let (dx, dy) = (near.0 - cx, near.1 - cy);
    let length = dx.hypot(dy);
    // Start on the anchor's edge: the ray from its centre leaves the box where the
    // larger of its two steps reaches the half width or half height.
    let half = (f64::from(anchor.w) / 2.0, f64::from(anchor.h) / 2.0);
    let t = (dx.abs() / half.0).max(dy.abs() / half.1);
    if t <= 1.0 {
        return None;
    }
    let start = (cx + dx / t, cy + dy / t);
    let gap = (near.0 - start.0).hypot(near.1 - start.1);
    (length > 0.0 && gap >= LEADER_MIN).then_some((start, near))
}

/// How far a label at `rect` is from `anchor`, in doubled pixels of the gap between
/// their boxes, plus a little for being left of the anchor (2) or off its line (1):
/// labels read best to the right of their points, on the same line.
fn cost(anchor: Rect, rect: Rect) -> i32 {
    let gap_x = (anchor.x - rect.right())
        .max(rect.x - anchor.right())
        .max(0);
    let gap_y = (anchor.y - rect.bottom())
        .max(rect.y - anchor.bottom())
        .max(0);
    let gap = f64::from(gap_x).hypot(f64::from(gap_y));
    let left = i32::from(rect.right() <= anchor.x);
    let off_line = i32::from(gap_y > 0);
    (2.0 * gap).round() as i32 + 2 * left + off_line
}

/// Whether two segments cross (touching at an end does not count).
pub fn segments_cross(a: ((f64, f64), (f64, f64)), b: ((f64, f64), (f64, f64))) -> bool {
    let orient = |p: (f64, f64), q: (f64, f64), r: (f64, f64)| {
        (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0)
    };
    let (d1, d2) = (orient(b.0, b.1, a.0), orient(b.0, b.1, a.1));
    let (d3, d4) = (orient(a.0, a.1, b.0), orient(a.0, a.1, b.1));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// An axis' ticks and their labels: on a logarithmic axis 1, 2 and 5 times powers of
/// ten, on a linear one multiples of a round step (1, 2 or 5 times a power of ten)
/// giving 4 to 10 ticks; where fewer than two fall inside, the range's ends.
pub fn ticks(axis: &Axis) -> Vec<(f64, String)> {
    let range = &axis.range;
    let (values, step) = if axis.log {
        let first = range.start.log10().floor() as i32;
        let last = range.end.log10().ceil() as i32;
        let values: Vec<f64> = (first..=last)
            .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
            .filter(|t| range.contains(t))
            .collect();
        (values, None)
    } else {
        let step = round_step((range.end - range.start) / 5.0);
        let first = (range.start / step).ceil() as i64;
        let last = (range.end / step).floor() as i64;
        let values = (first..=last).map(|k| k as f64 * step).collect();
        (values, Some(step))
    };
    let values = if values.len() < 2 {
        vec![range.start, range.end]
    } else {
        values
    };
    values
        .into_iter()
        .map(|v| (v, tick_text(v, step)))
        .collect()
}

/// The round step (1, 2 or 5 times a power of ten) nearest above `raw`.
fn round_step(raw: f64) -> f64 {
    let power = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * power)
        .find(|s| *s >= raw * 0.999)
        .unwrap_or(10.0 * power)
}

/// A tick's text: as many decimals as its step needs (or, on a log axis, as its size
/// needs: none from 10, one from 1, two below).
pub fn tick_text(v: f64, step: Option<f64>) -> String {
    let decimals = match step {
        Some(step) => (-step.log10().floor()).max(0.0) as usize,
        None if v >= 10.0 => 0,
        None if v >= 1.0 => 1,
        None => 2,
    };
    format!("{v:.decimals$}")
}

/// A logarithmic axis range around `values` (their positive, finite ones), widened a
/// little each way; 1..10 when there are none.
pub fn log_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = bounds(values.filter(|v| *v > 0.0));
    if hi <= 0.0 {
        return 1.0..10.0;
    }
    // At least a factor of 1.5 across, so that a single point sits inside the range.
    let widen = (hi / lo).powf(0.06).max(1.22);
    lo / widen..hi * widen
}

/// A linear axis range around `values` (their finite, non-negative ones), widened by
/// 8 % of its span each way (or by 5 % of the value, for a single one), not below 0;
/// 0..1 when there are none or all are 0 (an error of 0, a frame equal to the
/// reference).
pub fn linear_range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = bounds(values.filter(|v| *v >= 0.0));
    if hi <= 0.0 {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.08).max(hi * 0.05);
    (lo - pad).max(0.0)..hi + pad
}

/// The smallest and largest finite value, `(inf, 0)` for none (every caller keeps only
/// values of at least 0).
fn bounds(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

#[cfg(test)]
mod tests;
