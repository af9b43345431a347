//! A 3×5 bitmap font covering exactly the characters the frames print (digits, sign, point and
//! the letters of "t=…s" and "F=…N"), so the GIF path needs no font file and no system font.

/// Glyph cell size in font pixels (including one column of spacing).
pub const ADVANCE: u32 = 4;
pub const ROWS: u32 = 5;

/// Rows of a glyph, top first, three bits each (bit 2 = left column). `None` for characters
/// the font does not have.
pub fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [0b111, 0b101, 0b101, 0b101, 0b111],
        '1' => [0b010, 0b110, 0b010, 0b010, 0b111],
        '2' => [0b111, 0b001, 0b111, 0b100, 0b111],
        '3' => [0b111, 0b001, 0b011, 0b001, 0b111],
        '4' => [0b101, 0b101, 0b111, 0b001, 0b001],
        '5' => [0b111, 0b100, 0b111, 0b001, 0b111],
        '6' => [0b111, 0b100, 0b111, 0b101, 0b111],
        '7' => [0b111, 0b001, 0b010, 0b010, 0b010],
        '8' => [0b111, 0b101, 0b111, 0b101, 0b111],
        '9' => [0b111, 0b101, 0b111, 0b001, 0b111],
        '.' => [0b000, 0b000, 0b000, 0b000, 0b010],
        '-' => [0b000, 0b000, 0b111, 0b000, 0b000],
        '+' => [0b000, 0b010, 0b111, 0b010, 0b000],
        '=' => [0b000, 0b111, 0b000, 0b111, 0b000],
        ' ' => [0; 5],
        's' => [0b000, 0b011, 0b100, 0b001, 0b110],
        't' => [0b010, 0b111, 0b010, 0b010, 0b011],
        'N' => [0b101, 0b111, 0b111, 0b101, 0b101],
        'F' => [0b111, 0b100, 0b110, 0b100, 0b100],
        '%' => [0b101, 0b001, 0b010, 0b100, 0b101],
        _ => return None,
    })
}

/// The lit font pixels of `text`, as (column, row) in font pixels from the top-left corner.
/// Characters the font lacks are drawn as a filled box, so a missing glyph is visible, not silent.
pub fn pixels(text: &str) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for (i, c) in text.chars().enumerate() {
        let rows = glyph(c).unwrap_or([0b111; 5]);
        for (r, bits) in rows.iter().enumerate() {
            for col in 0..3 {
                if bits & (0b100 >> col) != 0 {
                    out.push((i as u32 * ADVANCE + col, r as u32));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_label_character_has_a_distinct_glyph() {
        let chars = "0123456789.-+= stNF%";
        let glyphs: Vec<[u8; 5]> = chars.chars().map(|c| glyph(c).unwrap()).collect();
        for i in 0..glyphs.len() {
            for j in i + 1..glyphs.len() {
                assert_ne!(glyphs[i], glyphs[j], "{:?} and {:?}", &chars[i..=i], &chars[j..=j]);
            }
        }
        assert_eq!(pixels("1").len(), 8);
        assert!(pixels("10").iter().any(|&(c, _)| c >= ADVANCE));
    }
}
