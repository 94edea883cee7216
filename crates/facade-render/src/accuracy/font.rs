//! A 3x5 pixel font for the plot's labels: digits, upper-case letters (lower case is drawn as
//! upper case) and a little punctuation; other characters are drawn as spaces.

use image::{Rgb, RgbImage};

/// Each glyph as five rows of three bits, top row first, the high bit on the left.
const GLYPHS: [(char, [u8; 5]); 47] = [
    ('0', [7, 5, 5, 5, 7]),
    ('1', [2, 6, 2, 2, 7]),
    ('2', [7, 1, 7, 4, 7]),
    ('3', [7, 1, 7, 1, 7]),
    ('4', [5, 5, 7, 1, 1]),
    ('5', [7, 4, 7, 1, 7]),
    ('6', [7, 4, 7, 5, 7]),
    ('7', [7, 1, 1, 2, 2]),
    ('8', [7, 5, 7, 5, 7]),
    ('9', [7, 5, 7, 1, 7]),
    ('A', [2, 5, 7, 5, 5]),
    ('B', [6, 5, 6, 5, 6]),
    ('C', [3, 4, 4, 4, 3]),
    ('D', [6, 5, 5, 5, 6]),
    ('E', [7, 4, 6, 4, 7]),
    ('F', [7, 4, 6, 4, 4]),
    ('G', [3, 4, 5, 5, 3]),
    ('H', [5, 5, 7, 5, 5]),
    ('I', [7, 2, 2, 2, 7]),
    ('J', [1, 1, 1, 5, 2]),
    ('K', [5, 5, 6, 5, 5]),
    ('L', [4, 4, 4, 4, 7]),
    ('M', [5, 7, 7, 5, 5]),
    ('N', [6, 5, 5, 5, 5]),
    ('O', [2, 5, 5, 5, 2]),
    ('P', [6, 5, 6, 4, 4]),
    ('Q', [2, 5, 5, 6, 3]),
    ('R', [6, 5, 6, 5, 5]),
    ('S', [3, 4, 2, 1, 6]),
    ('T', [7, 2, 2, 2, 2]),
    ('U', [5, 5, 5, 5, 7]),
    ('V', [5, 5, 5, 5, 2]),
    ('W', [5, 5, 7, 7, 5]),
    ('X', [5, 5, 2, 5, 5]),
    ('Y', [5, 5, 2, 2, 2]),
    ('Z', [7, 1, 2, 4, 7]),
    ('.', [0, 0, 0, 0, 2]),
    (',', [0, 0, 0, 2, 4]),
    (':', [0, 2, 0, 2, 0]),
    ('-', [0, 0, 7, 0, 0]),
    ('+', [0, 2, 7, 2, 0]),
    ('_', [0, 0, 0, 0, 7]),
    ('/', [1, 1, 2, 4, 4]),
    ('%', [5, 1, 2, 4, 5]),
    ('(', [2, 4, 4, 4, 2]),
    (')', [2, 1, 1, 1, 2]),
    ('=', [0, 7, 0, 7, 0]),
];

/// Pixels per font pixel.
pub const SCALE: u32 = 2;
/// Advance per character, pixels (three font pixels and one of spacing).
pub const ADVANCE_PX: u32 = 4 * SCALE;
/// Height of a line of text, pixels.
pub const HEIGHT_PX: u32 = 5 * SCALE;

/// Width of `text` in pixels.
pub fn width_px(text: &str) -> u32 {
    (text.chars().count() as u32 * ADVANCE_PX).saturating_sub(SCALE)
}

/// Draws `text` with its top-left corner at (`x`, `y`); pixels outside the image are skipped.
pub fn draw(img: &mut RgbImage, x: i64, y: i64, text: &str, colour: Rgb<u8>) {
    for (i, c) in text.chars().enumerate() {
        let upper = c.to_ascii_uppercase();
        let Some((_, rows)) = GLYPHS.iter().find(|(g, _)| *g == upper) else {
            continue;
        };
        let left = x + i as i64 * i64::from(ADVANCE_PX);
        for (row, bits) in rows.iter().enumerate() {
            for col in 0..3 {
                if bits & (4 >> col) == 0 {
                    continue;
                }
                for dy in 0..SCALE {
                    for dx in 0..SCALE {
                        let px = left + i64::from(col * SCALE + dx);
                        let py = y + row as i64 * i64::from(SCALE) + i64::from(dy);
                        if px >= 0
                            && py >= 0
                            && px < i64::from(img.width())
                            && py < i64::from(img.height())
                        {
                            img.put_pixel(px as u32, py as u32, colour);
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
    fn glyphs_are_unique_and_draw_inside_their_box() {
        for (i, (c, rows)) in GLYPHS.iter().enumerate() {
            assert!(GLYPHS[i + 1..].iter().all(|(d, _)| d != c), "{c} twice");
            assert!(rows.iter().all(|r| *r < 8), "{c}");
            let mut img = RgbImage::new(ADVANCE_PX, HEIGHT_PX);
            draw(&mut img, 0, 0, &c.to_string(), Rgb([255, 255, 255]));
            let lit = img.pixels().filter(|p| p.0[0] == 255).count() as u32;
            let bits: u32 = rows.iter().map(|r| r.count_ones()).sum();
            assert_eq!(lit, bits * SCALE * SCALE, "{c}");
        }
        assert_eq!(width_px("ab"), 2 * ADVANCE_PX - SCALE);
    }
}
