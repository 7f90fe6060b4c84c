//! The labels of `rgb_array` frames: a 3 × 5 pixel font (lower-case letters, digits and a
//! few signs) drawn as filled squares, and a scale bar. tiny-skia has no text, and a font
//! rasteriser would be a dependency for three short labels.

use tiny_skia::{Paint, Pixmap, Rect, Transform};

/// Glyph rows, top to bottom; bit 2 is the left column, bit 0 the right.
fn glyph(c: char) -> [u8; 5] {
    match c.to_ascii_lowercase() {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'a' => [2, 5, 7, 5, 5],
        'b' => [6, 5, 6, 5, 6],
        'c' => [3, 4, 4, 4, 3],
        'd' => [6, 5, 5, 5, 6],
        'e' => [7, 4, 6, 4, 7],
        'f' => [7, 4, 6, 4, 4],
        'g' => [3, 4, 5, 5, 3],
        'h' => [5, 5, 7, 5, 5],
        'i' => [7, 2, 2, 2, 7],
        'j' => [1, 1, 1, 5, 2],
        'k' => [5, 5, 6, 5, 5],
        'l' => [4, 4, 4, 4, 7],
        'm' => [5, 7, 7, 5, 5],
        'n' => [6, 5, 5, 5, 5],
        'o' => [2, 5, 5, 5, 2],
        'p' => [6, 5, 6, 4, 4],
        'q' => [2, 5, 5, 6, 3],
        'r' => [6, 5, 6, 5, 5],
        's' => [3, 4, 2, 1, 6],
        't' => [7, 2, 2, 2, 2],
        'u' => [5, 5, 5, 5, 7],
        'v' => [5, 5, 5, 5, 2],
        'w' => [5, 5, 7, 7, 5],
        'x' => [5, 5, 2, 5, 5],
        'y' => [5, 5, 2, 2, 2],
        'z' => [7, 1, 2, 4, 7],
        '.' => [0, 0, 0, 0, 2],
        ':' => [0, 2, 0, 2, 0],
        '_' => [0, 0, 0, 0, 7],
        '-' => [0, 0, 7, 0, 0],
        '=' => [0, 7, 0, 7, 0],
        '/' => [1, 1, 2, 4, 4],
        '(' => [2, 4, 4, 4, 2],
        ')' => [2, 1, 1, 1, 2],
        _ => [0; 5],
    }
}

/// Width in pixels of `text` at `scale` pixels per font pixel.
pub fn text_width(text: &str, scale: f32) -> f32 {
    text.chars().count() as f32 * 4.0 * scale
}

/// Draws `text` with its top-left corner at `(x, y)`.
pub fn draw_text(pm: &mut Pixmap, text: &str, x: f32, y: f32, scale: f32, paint: &Paint<'_>) {
    for (k, c) in text.chars().enumerate() {
        let x0 = x + k as f32 * 4.0 * scale;
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..3 {
                if bits & (4 >> col) != 0
                    && let Some(r) = Rect::from_xywh(x0 + col as f32 * scale, y + row as f32 * scale, scale, scale)
                {
                    pm.fill_rect(r, paint, Transform::identity(), None);
                }
            }
        }
    }
}

/// The longest "nice" length (1, 2 or 5 × 10^k m) that is at most `max_m` metres.
pub fn nice_length(max_m: f64) -> f64 {
    if !(max_m > 0.0) || !max_m.is_finite() {
        return 0.0;
    }
    let p = 10f64.powf(max_m.log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|f| f * p).find(|&l| l <= max_m).unwrap_or(p)
}

/// A label for a length in metres: "50 m", "1.5 km".
pub fn length_label(m: f64) -> String {
    if m >= 1000.0 { format!("{} km", m / 1000.0) } else { format!("{m} m") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_lengths() {
        assert_eq!(nice_length(230.0), 200.0);
        assert_eq!(nice_length(99.0), 50.0);
        assert_eq!(nice_length(10.0), 10.0);
        assert_eq!(nice_length(0.0), 0.0);
        assert_eq!(length_label(2000.0), "2 km");
        assert_eq!(length_label(50.0), "50 m");
    }

    #[test]
    fn every_glyph_of_a_label_is_drawn() {
        let mut pm = Pixmap::new(200, 20).unwrap();
        let mut p = Paint::default();
        p.set_color_rgba8(0, 0, 0, 255);
        draw_text(&mut pm, "shape t=12.5s", 1.0, 1.0, 2.0, &p);
        let dark = pm.data().chunks_exact(4).filter(|px| px[3] == 255).count();
        assert!(dark > 100, "{dark} pixels drawn");
        assert_eq!(text_width("ab", 2.0), 16.0);
    }
}
