//! Labelled figures: panels of equal size in a grid, each with its caption underneath,
//! as the chapter's Figure 3.4 lays out its stages.

use image::{imageops, Rgba, RgbaImage};

use super::font;

/// The page behind the panels and captions.
pub const PAPER: Rgba<u8> = Rgba([255, 255, 255, 255]);
/// The captions' colour.
pub const INK: Rgba<u8> = Rgba([24, 24, 24, 255]);

/// Space between panels and around the figure, in pixels.
const GUTTER: u32 = 8;
/// Space between a panel and its caption, and between caption lines.
const LEADING: u32 = 4;

/// One panel and its caption.
#[derive(Clone, Debug)]
pub struct Panel {
    /// The caption, e.g. `(a) albedo`.
    pub label: String,
    /// The picture; every panel of a figure has the same size.
    pub image: RgbaImage,
}

/// Lays `panels` out row by row, `columns` to a row, each with its caption below it,
/// on white with gutters between them.
///
/// Captions are as large as two lines of a panel's width allow (`caption_scale`) and
/// wrap at spaces. Panels of different sizes are an error.
pub fn compose(panels: &[Panel], columns: u32) -> Result<RgbaImage, String> {
    let Some(first) = panels.first() else {
        return Err("a figure needs at least one panel".to_string());
    };
    let columns = columns.clamp(1, panels.len() as u32);
    let (w, h) = first.image.dimensions();
    if let Some(odd) = panels.iter().find(|p| p.image.dimensions() != (w, h)) {
        return Err(format!(
            "panel `{}` is {}x{}, but `{}` is {w}x{h}; a figure's panels share one size",
            odd.label,
            odd.image.width(),
            odd.image.height(),
            first.label
        ));
    }

    let scale = caption_scale(panels, w, h);
    let captions: Vec<Vec<String>> = panels.iter().map(|p| wrap(&p.label, w, scale)).collect();
    let lines = captions.iter().map(Vec::len).max().unwrap_or(1) as u32;
    let line_height = font::GLYPH_HEIGHT * scale;
    let caption_height = LEADING + lines * line_height + (lines - 1) * LEADING;
    let rows = (panels.len() as u32).div_ceil(columns);
    let cell_w = w + GUTTER;
    let cell_h = h + caption_height + GUTTER;
    let mut page = RgbaImage::from_pixel(GUTTER + columns * cell_w, GUTTER + rows * cell_h, PAPER);
    for (index, (panel, caption)) in panels.iter().zip(&captions).enumerate() {
        let (col, row) = (index as u32 % columns, index as u32 / columns);
        let (x, y) = (GUTTER + col * cell_w, GUTTER + row * cell_h);
        imageops::replace(&mut page, &panel.image, i64::from(x), i64::from(y));
        for (n, line) in caption.iter().enumerate() {
            let text_x = x + (w.saturating_sub(font::text_width(line, scale))) / 2;
            let text_y = y + h + LEADING + n as u32 * (line_height + LEADING);
            font::draw_text(&mut page, text_x, text_y, line, scale, INK);
        }
    }
    Ok(page)
}

/// The largest font scale (1 up to one step per 90 pixels of panel height) at which
/// every caption fits in at most two lines of a panel's width, and 1 where none does.
///
/// The README shows the stages figure (three 640-pixel panels a row, 1952 pixels) in a
/// column about 830 pixels wide: at scale 3 its letters were 10 pixels tall there,
/// smaller than the text around it; at 4 (13 pixels) they match it, and the longer
/// captions take two lines.
fn caption_scale(panels: &[Panel], width: u32, height: u32) -> u32 {
    let largest = (height / 90).max(1);
    let fits = |scale: u32| {
        panels.iter().all(|p| {
            let lines = wrap(&p.label, width, scale);
            lines.len() <= 2 && lines.iter().all(|l| font::text_width(l, scale) <= width)
        })
    };
    (1..=largest).rev().find(|&s| fits(s)).unwrap_or(1)
}

/// `text` in lines no wider than `width` at `scale`, broken at spaces (a single word
/// wider than that stands on its own line, clipped); two lines are balanced, broken
/// where the longer of them is shortest.
fn wrap(text: &str, width: u32, scale: u32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if line.is_empty() || font::text_width(&candidate, scale) <= width {
            line = candidate;
        } else {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        }
    }
    lines.push(line);
    if lines.len() == 2 {
        // Two lines of even length read better than a full line and a leftover word.
        let words: Vec<&str> = text.split_whitespace().collect();
        let best = (1..words.len())
            .map(|i| [words[..i].join(" "), words[i..].join(" ")])
            .filter(|pair| pair.iter().all(|l| font::text_width(l, scale) <= width))
            .min_by_key(|pair| pair.iter().map(|l| font::text_width(l, scale)).max());
        if let Some(pair) = best {
            return pair.to_vec();
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panel(label: &str, w: u32, h: u32, shade: u8) -> Panel {
        Panel {
            label: label.to_string(),
            image: RgbaImage::from_pixel(w, h, Rgba([shade, shade, shade, 255])),
        }
    }

    #[test]
    fn six_panels_make_a_three_by_two_grid_with_captions() {
        let panels: Vec<Panel> = (0..6)
            .map(|i| panel(&format!("({}) stage", (b'a' + i) as char), 60, 40, 10 * i))
            .collect();
        let page = compose(&panels, 3).unwrap();
        let scale = caption_scale(&panels, 60, 40);
        let caption = LEADING + font::GLYPH_HEIGHT * scale;
        assert_eq!(page.width(), GUTTER + 3 * (60 + GUTTER));
        assert_eq!(page.height(), GUTTER + 2 * (40 + caption + GUTTER));
        // Panel (e): second row, middle column.
        let (x, y) = (
            GUTTER + 60 + GUTTER,
            GUTTER + 40 + caption + GUTTER + GUTTER,
        );
        assert_eq!(page.get_pixel(x + 5, y + 5).0, [40, 40, 40, 255]);
        // Its caption has ink under it; the gutter has none.
        let ink_below =
            (0..60).any(|dx| (0..caption).any(|dy| page.get_pixel(x + dx, y + 40 + dy) == &INK));
        assert!(ink_below);
        assert_eq!(page.get_pixel(GUTTER / 2, GUTTER / 2), &PAPER);
    }

    #[test]
    fn long_captions_wrap_at_spaces_to_fit_a_narrow_panel() {
        let lines = wrap("(d) halftone over the flat shading", 60, 1);
        assert!(lines.len() > 1, "{lines:?}");
        assert!(
            lines.iter().all(|l| font::text_width(l, 1) <= 60),
            "{lines:?}"
        );
        assert_eq!(lines.join(" "), "(d) halftone over the flat shading");
        // Two lines are balanced: not "(c) soft light of (b) over" and "(a)".
        let scale4 = font::text_width("(c) soft light of (b) over", 4);
        assert_eq!(
            wrap("(c) soft light of (b) over (a)", scale4, 4),
            ["(c) soft light", "of (b) over (a)"]
        );
    }

    #[test]
    fn panels_of_different_sizes_are_refused() {
        let err = compose(&[panel("a", 4, 4, 0), panel("b", 5, 4, 0)], 2).unwrap_err();
        assert!(err.contains("`b` is 5x4"), "{err}");
        assert!(compose(&[], 3).is_err());
    }
}
