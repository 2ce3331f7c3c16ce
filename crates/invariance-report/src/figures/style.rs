//! The font of every figure and the one colour table of the laws.

use invariance_sim::scenario::UNFILTERED;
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

/// The colours of the laws the figures of the paper and of the project show,
/// by name; every other law takes one of [`PALETTE`].
const LAW_COLOURS: [(&str, RGBColor); 6] = [
    (UNFILTERED, RGBColor(150, 150, 150)),
    ("standard", RGBColor(214, 39, 40)),
    ("euler", RGBColor(255, 127, 14)),
    ("novel", RGBColor(31, 119, 180)),
    ("cbf_qp", RGBColor(148, 103, 189)),
    ("smooth", RGBColor(44, 160, 44)),
];

/// The colours of laws without an entry in [`LAW_COLOURS`], none of them one of
/// its colours: a law added to the library is drawn without an edit here.
const PALETTE: [RGBColor; 8] = [
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 128),
    RGBColor(0, 128, 128),
    RGBColor(128, 0, 0),
    RGBColor(204, 170, 0),
];

/// The colour of the curves of `law`, the run at `index` of its figure: its entry
/// of [`LAW_COLOURS`], else the [`PALETTE`] colour at `index` (cyclic).
pub(crate) fn law_colour(law: &str, index: usize) -> RGBColor {
    LAW_COLOURS
        .iter()
        .find(|(name, _)| *name == law)
        .map_or(PALETTE[index % PALETTE.len()], |&(_, colour)| colour)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_law_has_a_colour_of_its_own_in_a_figure() {
        use invariance_sim::LawSpec;
        // Every law of scenario files, and laws the table does not know, as the
        // runs of one figure: no two share a colour.
        let mut laws: Vec<&str> = LawSpec::kinds();
        laws.extend(["a_new_law", "another_new_law"]);
        let colours: Vec<RGBColor> = laws
            .iter()
            .enumerate()
            .map(|(i, law)| law_colour(law, i))
            .collect();
        for (i, colour) in colours.iter().enumerate() {
            assert!(
                !colours[..i].contains(colour),
                "law `{}` shares a colour",
                laws[i]
            );
        }
        // A law without an entry is never drawn in a known law's colour.
        for index in 0..3 * PALETTE.len() {
            let colour = law_colour("a_new_law", index);
            assert!(LAW_COLOURS.iter().all(|(_, c)| *c != colour), "{index}");
        }
    }
}
