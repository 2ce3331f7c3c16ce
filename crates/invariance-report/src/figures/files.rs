//! One drawing written as PNG and as SVG.

use crate::ReportError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

pub(crate) fn plot_error(path: &Path) -> impl Fn(String) -> ReportError + '_ {
    move |message| ReportError::Plot {
        path: path.to_path_buf(),
        message,
    }
}

/// A figure's drawing on a PNG area.
pub(crate) type PngDraw<'a> =
    &'a dyn Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>;
/// The same drawing on an SVG area.
pub(crate) type SvgDraw<'a> = &'a dyn Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>;

/// Writes `stem.png` and `stem.svg` of `size`, each filled white and drawn by
/// `png` and `svg` (the same drawing, once per backend). The extensions are
/// appended, so a stem with a dot (a variant named `v1.5`) keeps its name.
pub(crate) fn write_png_and_svg(
    stem: &Path,
    size: (u32, u32),
    png: PngDraw<'_>,
    svg: SvgDraw<'_>,
) -> Result<Vec<PathBuf>, ReportError> {
    let with = |extension: &str| {
        let mut path = stem.as_os_str().to_owned();
        path.push(extension);
        PathBuf::from(path)
    };
    let (png_path, svg_path) = (with(".png"), with(".svg"));
    {
        let root = BitMapBackend::new(&png_path, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|_| png(&root))
            .and_then(|_| root.present().map_err(|e| e.to_string()))
            .map_err(plot_error(&png_path))?;
    }
    {
        let root = SVGBackend::new(&svg_path, size).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| e.to_string())
            .and_then(|_| svg(&root))
            .and_then(|_| root.present().map_err(|e| e.to_string()))
            .map_err(plot_error(&svg_path))?;
    }
    Ok(vec![png_path, svg_path])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_files_keep_a_stem_with_a_dot() {
        // Variant names may hold dots (`v1.5`): the extension is appended.
        let dir = std::env::temp_dir().join(format!("figures-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let stem = dir.join("v1.5-trajectory");
        let written = write_png_and_svg(&stem, (20, 20), &|_| Ok(()), &|_| Ok(())).unwrap();
        let names: Vec<_> = written
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["v1.5-trajectory.png", "v1.5-trajectory.svg"]);
        assert!(written.iter().all(|p| p.is_file()));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
