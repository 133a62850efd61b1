//! Text for pixel pictures without system fonts: the public-domain 8×8 bitmap glyphs of the
//! `font8x8` crate, drawn at a whole-number scale.

use font8x8::legacy::BASIC_LEGACY;

/// The 8 rows of a printable ASCII character's glyph (bit 0 is the leftmost pixel); other
/// characters come out as `?`.
pub fn glyph(c: char) -> [u8; 8] {
    let code = c as usize;
    if (0x20..0x7f).contains(&code) {
        BASIC_LEGACY[code]
    } else {
        BASIC_LEGACY['?' as usize]
    }
}

/// The pixel scale of text of `size` px.
pub fn scale(size: f32) -> u32 {
    ((size / 10.0).round() as u32).max(1)
}

/// The width of `text` at `size`, px.
pub fn width(text: &str, size: f32) -> f32 {
    (text.chars().count() as u32 * 8 * scale(size)) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn letters_have_ink_and_spaces_do_not() {
        assert!(glyph('A').iter().any(|row| *row != 0));
        assert!(glyph(' ').iter().all(|row| *row == 0));
        assert_eq!(glyph('→'), glyph('?'));
    }
}
