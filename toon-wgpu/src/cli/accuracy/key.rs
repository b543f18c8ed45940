//! The key drawn into each error heat map's bottom-right corner: the colour ramp from
//! no error to the full scale, with its values in 1/255 steps, so that a reader of
//! `variants/NAME-error.png` alone can tell what a colour means.

use image::{Rgba, RgbaImage};
use toon_core::accuracy::heat;

use crate::render::font::{draw_text, text_width, GLYPH_HEIGHT};

/// The key's font scale: 16-pixel letters.
const SCALE: u32 = 2;
/// The ramp's size, pixels.
const BAR: (u32, u32) = (256, 14);
/// Space around and between the key's parts.
const GAP: u32 = 6;
const INK: Rgba<u8> = Rgba([235, 235, 235, 255]);
const BACKING: Rgba<u8> = Rgba([0, 0, 0, 255]);

/// Draws the key of a heat map whose full scale is `full_scale_steps` 1/255 steps,
/// on black (the colour of no error, so it reads as the map's own background).
/// A map too small to hold the key four times over in each direction gets none: the
/// key would hide the frame.
pub fn draw_heat_key(map: &mut RgbaImage, full_scale_steps: u32) {
    let title = "error in 1/255 steps";
    let line = GLYPH_HEIGHT * SCALE;
    let width = BAR.0.max(text_width(title, SCALE)) + 2 * GAP;
    let height = line + BAR.1 + line + 4 * GAP;
    if map.width() < 4 * width || map.height() < 4 * height {
        return;
    }
    let (x0, y0) = (map.width() - width - GAP, map.height() - height - GAP);
    for y in y0..y0 + height {
        for x in x0..x0 + width {
            map.put_pixel(x, y, BACKING);
        }
    }
    let left = x0 + GAP;
    draw_text(map, left, y0 + GAP, title, SCALE, INK);
    let bar_y = y0 + 2 * GAP + line;
    for dx in 0..BAR.0 {
        let c = heat(f64::from(dx) / f64::from(BAR.0 - 1));
        for dy in 0..BAR.1 {
            map.put_pixel(left + dx, bar_y + dy, Rgba([c[0], c[1], c[2], 255]));
        }
    }
    // The ends and the middle; a thin outline so that the ramp's black end shows.
    for dx in [0, BAR.0 - 1] {
        for dy in 0..BAR.1 {
            map.put_pixel(left + dx, bar_y + dy, INK);
        }
    }
    let ticks_y = bar_y + BAR.1 + GAP;
    let full = format!("{full_scale_steps}+");
    let middle = format!("{}", full_scale_steps / 2);
    draw_text(map, left, ticks_y, "0", SCALE, INK);
    let mid_x = left + BAR.0 / 2 - text_width(&middle, SCALE) / 2;
    draw_text(map, mid_x, ticks_y, &middle, SCALE, INK);
    let full_x = left + BAR.0 - text_width(&full, SCALE);
    draw_text(map, full_x, ticks_y, &full, SCALE, INK);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_key_shows_the_ramp_in_the_corner_of_a_large_map_only() {
        let mut map = RgbaImage::from_pixel(1280, 720, Rgba([9, 9, 9, 255]));
        draw_heat_key(&mut map, 16);
        // The ramp's white end sits inside the key, at the bottom right.
        let has =
            |c: [u8; 3]| (900..1280).any(|x| (600..720).any(|y| map.get_pixel(x, y).0[..3] == c));
        // The ramp's steps are dx / 255 for dx in 0..256; its ends are outlined in ink.
        assert!(has(heat(254.0 / 255.0)) && has(heat(128.0 / 255.0)));
        // The rest of the map is untouched.
        assert_eq!(map.get_pixel(10, 10), &Rgba([9, 9, 9, 255]));
        let mut small = RgbaImage::from_pixel(96, 54, Rgba([9, 9, 9, 255]));
        draw_heat_key(&mut small, 16);
        assert!(small.pixels().all(|p| p == &Rgba([9, 9, 9, 255])));
    }
}
