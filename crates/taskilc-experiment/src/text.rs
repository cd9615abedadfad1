//! Text as strokes, in the single-stroke Hershey fonts (data/HERSHEY-NOTICE.md says where the
//! glyphs come from and carries their acknowledgement).
//!
//! A glyph is a list of polylines in font units, y down, capital letters from y = 1 (top) to
//! y = 22 (the baseline), and an advance: twice the font's offset `o`, or more where the ink
//! reaches past it (its right end plus 2 units). Laid out at `height_m` per capital height (21
//! units), glyph after glyph (a space is 10 units), slanted by `slant_deg`, the first glyph's
//! baseline start at `origin`.

use nalgebra::Vector3;

/// The fonts built in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Font {
    /// Hershey Sans 1-stroke ("futural").
    Sans,
    /// Hershey Script 1-stroke ("scripts").
    Script,
}

const SANS: &str = include_str!("../data/hershey-sans.txt");
const SCRIPT: &str = include_str!("../data/hershey-script.txt");

/// Font units from the top of a capital to the baseline.
const CAP_HEIGHT: f64 = 21.0;
/// The baseline's y in font units.
const BASELINE: f64 = 22.0;
/// The width of a space (font units).
const SPACE: f64 = 10.0;

/// One glyph: its strokes in font units (x right, y down).
pub fn glyph(font: Font, c: char) -> Option<Glyph> {
    glyph_with_offset(font, c).map(|(_, g)| g)
}

/// A glyph's strokes in font units.
pub type Glyph = Vec<Vec<(f64, f64)>>;

/// One glyph and the font's offset `o` for it (font units).
fn glyph_with_offset(font: Font, c: char) -> Option<(f64, Glyph)> {
    let data = match font {
        Font::Sans => SANS,
        Font::Script => SCRIPT,
    };
    let code = c as u32;
    let line = data
        .lines()
        .find(|l| l.split('\t').next().and_then(|n| n.parse::<u32>().ok()) == Some(code))?;
    let o: f64 = line.split('\t').nth(1)?.parse().ok()?;
    let d = line.split('\t').nth(2)?;
    let mut strokes: Vec<Vec<(f64, f64)>> = Vec::new();
    for token in d.split_whitespace() {
        let (start, pair) = match token.strip_prefix('M') {
            Some(rest) => (true, rest),
            None => (false, token.trim_start_matches('L')),
        };
        let (x, y) = pair.split_once(',')?;
        let p = (x.parse().ok()?, y.parse().ok()?);
        if start || strokes.is_empty() {
            strokes.push(vec![p]);
        } else {
            strokes.last_mut()?.push(p);
        }
    }
    Some((o, strokes))
}

/// Why text cannot be laid out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TextError {
    /// Characters the font has no glyph for.
    #[error("the font has no glyph for {0}")]
    Missing(String),
}

/// The strokes of `text` in the task plane (m): each glyph's polylines, in order.
pub fn strokes(
    font: Font,
    text: &str,
    height_m: f64,
    origin: Vector3<f64>,
    slant_deg: f64,
) -> Result<Vec<Vec<Vector3<f64>>>, TextError> {
    let missing: Vec<String> = text
        .chars()
        .filter(|&c| c != ' ' && glyph(font, c).is_none())
        .map(|c| format!("{c:?}"))
        .collect();
    if !missing.is_empty() {
        let mut unique = missing.clone();
        unique.dedup();
        return Err(TextError::Missing(unique.join(", ")));
    }
    let scale = height_m / CAP_HEIGHT;
    let shear = slant_deg.to_radians().tan();
    let mut pen = 0.0;
    let mut out = Vec::new();
    for c in text.chars() {
        if c == ' ' {
            pen += SPACE;
            continue;
        }
        let (o, g) = glyph_with_offset(font, c).expect("checked above");
        let hi = g.iter().flatten().fold(f64::MIN, |hi, p| hi.max(p.0));
        for stroke in &g {
            out.push(
                stroke
                    .iter()
                    .map(|&(x, y)| {
                        let up = BASELINE - y;
                        Vector3::new(
                            origin.x + scale * (pen + x + shear * up),
                            origin.y + scale * up,
                            origin.z,
                        )
                    })
                    .collect(),
            );
        }
        pen += (2.0 * o).max(hi + 2.0);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyph_strokes_are_the_font_data() {
        // 'L' is two strokes: down the stem, along the baseline
        assert_eq!(
            glyph(Font::Sans, 'L').unwrap(),
            vec![
                vec![(4.0, 1.0), (4.0, 22.0)],
                vec![(4.0, 22.0), (16.0, 22.0)]
            ]
        );
        // 'I' is one stroke, 'C' one polyline of 18 points, from the data's text
        assert_eq!(
            glyph(Font::Sans, 'I').unwrap(),
            vec![vec![(4.0, 1.0), (4.0, 22.0)]]
        );
        let c = glyph(Font::Sans, 'C').unwrap();
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].len(), 18);
        assert_eq!((c[0][0], c[0][17]), ((18.0, 6.0), (18.0, 17.0)));
        // every printable ASCII character is in both fonts
        for font in [Font::Sans, Font::Script] {
            for code in 33u8..=126 {
                assert!(
                    glyph(font, code as char).is_some(),
                    "{font:?} {}",
                    code as char
                );
            }
        }
        assert!(glyph(Font::Sans, 'é').is_none());
    }

    #[test]
    fn text_is_laid_out_at_its_height_from_its_origin() {
        let o = Vector3::new(0.1, 0.3, 0.0);
        let s = strokes(Font::Sans, "IL", 0.021, o, 0.0).unwrap();
        // 'I' (o = 4, its stem at x = 4): from the cap height down to the baseline, 4 mm in
        assert_eq!(s[0].len(), 2);
        assert!((s[0][0] - Vector3::new(0.104, 0.321, 0.0)).norm() < 1e-15);
        assert!((s[0][1] - Vector3::new(0.104, 0.3, 0.0)).norm() < 1e-15);
        // 'L' after the I's advance of 2 o = 8 units, its stem 4 units further
        assert!((s[1][0].x - 0.112).abs() < 1e-15, "{}", s[1][0].x);
        // the characters the font lacks are named
        assert_eq!(
            strokes(Font::Sans, "Größe", 0.02, o, 0.0),
            Err(TextError::Missing("'ö', 'ß'".into()))
        );
    }
}
