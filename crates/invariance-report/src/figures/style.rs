//! The font of every figure and the one colour table of the laws.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::sync::Once;

pub(crate) const FONT: &str = "sans-serif";

pub(crate) fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped by the `dejavu` crate; should
        // registration fail anyway, text falls back to nothing rather than panics.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// The colour of each law kind of scenario files ([`LawSpec::KINDS`]).
fn known_law_colour(law: &str) -> Option<RGBColor> {
    Some(match law {
        "nominal" => RGBColor(150, 150, 150),
        "standard" => RGBColor(214, 39, 40),
        "euler" => RGBColor(255, 127, 14),
        "novel" => RGBColor(31, 119, 180),
        "cbf_qp" => RGBColor(148, 103, 189),
        "smooth" => RGBColor(44, 160, 44),
        _ => return None,
    })
}

/// Colour of a law's curves; unknown laws cycle through a palette.
pub(crate) fn law_colour(law: &str, index: usize) -> RGBColor {
    known_law_colour(law).unwrap_or_else(|| {
        let (r, g, b) = Palette99::pick(index).to_rgba().rgb();
        RGBColor(r, g, b)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_law_kind_has_its_own_colour() {
        use invariance_sim::LawSpec;
        let mut colours = Vec::new();
        for kind in LawSpec::KINDS {
            let colour = known_law_colour(kind);
            assert!(colour.is_some(), "law `{kind}` has no colour in law_colour");
            assert!(!colours.contains(&colour), "law `{kind}` shares a colour");
            colours.push(colour);
        }
    }
}
