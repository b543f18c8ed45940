//! A tiny built-in bitmap font (5x8 cells: cap height 7, one row of descender) for
//! figure captions, so labelling a picture needs no font files or font crates.

use image::{Rgba, RgbaImage};

/// Width of a glyph's cell in font pixels.
pub const GLYPH_WIDTH: u32 = 5;
/// Height of a glyph's cell in font pixels.
pub const GLYPH_HEIGHT: u32 = 8;
/// Horizontal advance per character: the cell and one column of spacing.
pub const ADVANCE: u32 = GLYPH_WIDTH + 1;

/// Rows top to bottom; bit 4 is the leftmost column.
type Glyph = [u8; 8];

#[rustfmt::skip]
const UNKNOWN: Glyph = [0b11111, 0b10001, 0b10001, 0b10001, 0b10001, 0b10001, 0b11111, 0];

#[rustfmt::skip]
const GLYPHS: &[(char, Glyph)] = &[
    (' ', [0; 8]),
    ('a', [0, 0, 0b01110, 0b00001, 0b01111, 0b10001, 0b01111, 0]),
    ('b', [0b10000, 0b10000, 0b11110, 0b10001, 0b10001, 0b10001, 0b11110, 0]),
    ('c', [0, 0, 0b01110, 0b10000, 0b10000, 0b10000, 0b01110, 0]),
    ('d', [0b00001, 0b00001, 0b01111, 0b10001, 0b10001, 0b10001, 0b01111, 0]),
    ('e', [0, 0, 0b01110, 0b10001, 0b11111, 0b10000, 0b01110, 0]),
    ('f', [0b00110, 0b01000, 0b11110, 0b01000, 0b01000, 0b01000, 0b01000, 0]),
    ('g', [0, 0, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110]),
    ('h', [0b10000, 0b10000, 0b11110, 0b10001, 0b10001, 0b10001, 0b10001, 0]),
    ('i', [0b00100, 0, 0b01100, 0b00100, 0b00100, 0b00100, 0b01110, 0]),
    ('j', [0b00010, 0, 0b00110, 0b00010, 0b00010, 0b00010, 0b10010, 0b01100]),
    ('k', [0b10000, 0b10000, 0b10010, 0b10100, 0b11000, 0b10100, 0b10010, 0]),
    ('l', [0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0]),
    ('m', [0, 0, 0b11010, 0b10101, 0b10101, 0b10101, 0b10101, 0]),
    ('n', [0, 0, 0b11110, 0b10001, 0b10001, 0b10001, 0b10001, 0]),
    ('o', [0, 0, 0b01110, 0b10001, 0b10001, 0b10001, 0b01110, 0]),
    ('p', [0, 0, 0b11110, 0b10001, 0b10001, 0b11110, 0b10000, 0b10000]),
    ('q', [0, 0, 0b01111, 0b10001, 0b10001, 0b01111, 0b00001, 0b00001]),
    ('r', [0, 0, 0b10110, 0b11001, 0b10000, 0b10000, 0b10000, 0]),
    ('s', [0, 0, 0b01111, 0b10000, 0b01110, 0b00001, 0b11110, 0]),
    ('t', [0b01000, 0b01000, 0b11110, 0b01000, 0b01000, 0b01001, 0b00110, 0]),
    ('u', [0, 0, 0b10001, 0b10001, 0b10001, 0b10011, 0b01101, 0]),
    ('v', [0, 0, 0b10001, 0b10001, 0b10001, 0b01010, 0b00100, 0]),
    ('w', [0, 0, 0b10001, 0b10001, 0b10101, 0b10101, 0b01010, 0]),
    ('x', [0, 0, 0b10001, 0b01010, 0b00100, 0b01010, 0b10001, 0]),
    ('y', [0, 0, 0b10001, 0b10001, 0b10001, 0b01111, 0b00001, 0b01110]),
    ('z', [0, 0, 0b11111, 0b00010, 0b00100, 0b01000, 0b11111, 0]),
    ('0', [0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110, 0]),
    ('1', [0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110, 0]),
    ('2', [0b01110, 0b10001, 0b00001, 0b00010, 0b00100, 0b01000, 0b11111, 0]),
    ('3', [0b11111, 0b00010, 0b00100, 0b00010, 0b00001, 0b10001, 0b01110, 0]),
    ('4', [0b00010, 0b00110, 0b01010, 0b10010, 0b11111, 0b00010, 0b00010, 0]),
    ('5', [0b11111, 0b10000, 0b11110, 0b00001, 0b00001, 0b10001, 0b01110, 0]),
    ('6', [0b00110, 0b01000, 0b10000, 0b11110, 0b10001, 0b10001, 0b01110, 0]),
    ('7', [0b11111, 0b00001, 0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0]),
    ('8', [0b01110, 0b10001, 0b10001, 0b01110, 0b10001, 0b10001, 0b01110, 0]),
    ('9', [0b01110, 0b10001, 0b10001, 0b01111, 0b00001, 0b00010, 0b01100, 0]),
    ('(', [0b00010, 0b00100, 0b01000, 0b01000, 0b01000, 0b00100, 0b00010, 0]),
    (')', [0b01000, 0b00100, 0b00010, 0b00010, 0b00010, 0b00100, 0b01000, 0]),
    ('-', [0, 0, 0, 0b11111, 0, 0, 0, 0]),
    ('.', [0, 0, 0, 0, 0, 0b01100, 0b01100, 0]),
    (',', [0, 0, 0, 0, 0, 0b01100, 0b00100, 0b01000]),
    (':', [0, 0b01100, 0b01100, 0, 0b01100, 0b01100, 0, 0]),
    ('/', [0b00001, 0b00001, 0b00010, 0b00100, 0b01000, 0b10000, 0b10000, 0]),
    ('+', [0, 0b00100, 0b00100, 0b11111, 0b00100, 0b00100, 0, 0]),
    ('=', [0, 0, 0b11111, 0, 0b11111, 0, 0, 0]),
    ('%', [0b11001, 0b11010, 0b00010, 0b00100, 0b01000, 0b01011, 0b10011, 0]),
];

/// The glyph of `c`; capitals use the small letters, anything else without a glyph
/// is an empty box.
fn glyph(c: char) -> Glyph {
    let c = c.to_ascii_lowercase();
    GLYPHS
        .iter()
        .find(|(k, _)| *k == c)
        .map_or(UNKNOWN, |(_, g)| *g)
}

/// Width in image pixels of `text` drawn at `scale` (without the trailing spacing).
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    (n * ADVANCE).saturating_sub(1) * scale
}

/// Draws `text` with its top-left corner at `(x, y)`, each font pixel a `scale` x
/// `scale` square of `color`; whatever falls outside the image is clipped.
pub fn draw_text(image: &mut RgbaImage, x: u32, y: u32, text: &str, scale: u32, color: Rgba<u8>) {
    let (width, height) = image.dimensions();
    for (i, c) in text.chars().enumerate() {
        let left = x.saturating_add((i as u32).saturating_mul(ADVANCE * scale));
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..GLYPH_WIDTH {
                if bits & (1 << (GLYPH_WIDTH - 1 - col)) == 0 {
                    continue;
                }
                for dy in 0..scale {
                    for dx in 0..scale {
                        let px = left.saturating_add(col * scale + dx);
                        let py = y.saturating_add(row as u32 * scale + dy);
                        if px < width && py < height {
                            image.put_pixel(px, py, color);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_glyph_fits_its_cell_and_appears_once() {
        for (i, (c, g)) in GLYPHS.iter().enumerate() {
            assert!(
                g.iter().all(|row| *row < 1 << GLYPH_WIDTH),
                "`{c}` is too wide"
            );
            assert!(
                GLYPHS[i + 1..].iter().all(|(d, _)| d != c),
                "`{c}` is listed twice"
            );
        }
        for c in ('a'..='z').chain('0'..='9') {
            assert_ne!(glyph(c), UNKNOWN, "`{c}` has no glyph");
        }
    }

    #[test]
    fn text_is_drawn_at_scale_and_clipped() {
        let mut image = RgbaImage::new(20, 10);
        let ink = Rgba([0, 0, 0, 255]);
        draw_text(&mut image, 0, 0, "l", 2, ink);
        // `l` has its top-left bar at columns 1..=2 of row 0: pixels 2..6 at scale 2.
        assert_eq!(image.get_pixel(2, 0), &ink);
        assert_eq!(image.get_pixel(5, 1), &ink);
        assert_eq!(image.get_pixel(0, 0), &Rgba([0, 0, 0, 0]));
        // Far past the right edge: nothing drawn, no panic.
        draw_text(&mut image, 18, 8, "mmmm", 3, ink);
        assert_eq!(text_width("ab", 1), 11);
    }
}
