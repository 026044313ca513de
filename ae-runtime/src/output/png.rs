//! PNG copies of the SVG plots, for reports that take bitmaps: the SVG file ae wrote
//! is read back and rasterised by resvg (pure Rust, no system library), its text in
//! one of the machine's own fonts.

use super::OutputError;
use resvg::tiny_skia::{Color, Pixmap, Transform};
use resvg::usvg::fontdb::{Database, Family};
use resvg::usvg::{Options, Tree};
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// Largest width or height of a PNG, px: 16384 x 16384 is already 1 GiB of pixels,
/// far past any report, and a larger request is a mistake better refused than an
/// allocation that aborts the process.
const MAX_SIDE: u32 = 16_384;

/// Fonts for the generic `sans-serif` family the plots ask for, in order of
/// preference, for when fontconfig names none or one that is not installed.
const SANS_SERIF: [&str; 6] = [
    "DejaVu Sans",
    "Liberation Sans",
    "Noto Sans",
    "Arial",
    "Helvetica",
    "FreeSans",
];

/// What [`svg_to_png`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PngReport {
    /// Width of the PNG, px (the one asked for).
    pub width: u32,
    /// Height of the PNG, px: the width times the SVG's aspect ratio, rounded.
    pub height: u32,
    /// Whether the SVG's text is in the PNG: `false` when the SVG has text but no
    /// font was found to draw it (a machine without fonts), so the PNG shows the
    /// lines and axes without titles, labels or legends; `true` otherwise, also for
    /// an SVG without text.
    pub text_rendered: bool,
    /// A sentence for the user when something was left out (the text, for want of
    /// a font); `None` when the PNG shows everything.
    pub warning: Option<String>,
}

/// Rasterises the SVG file `svg` into a PNG file `png` of `width_px` pixels wide
/// and the SVG's aspect ratio, on a white background.
///
/// Text is drawn in the machine's fonts (the system fonts, loaded once per
/// process); the generic `sans-serif` of the plots goes to fontconfig's choice or,
/// when that is not installed, to DejaVu Sans, Liberation Sans, Noto Sans, Arial,
/// Helvetica, FreeSans or, failing all these, any installed font. With no font at
/// all the PNG is still written, without its text, and the report says so
/// ([`PngReport::text_rendered`], [`PngReport::warning`]).
///
/// Errors name the files: [`OutputError::Png`] when the SVG cannot be read or
/// parsed, or when `width_px`, or the height it gives, is 0 or more than 16384 px;
/// [`OutputError::Io`] when the PNG cannot be written.
pub fn svg_to_png(svg: &Path, png: &Path, width_px: u32) -> Result<PngReport, OutputError> {
    rasterise(svg, png, width_px, system_fonts())
}

/// [`svg_to_png`] with the fonts given (the tests give none).
fn rasterise(
    svg: &Path,
    png: &Path,
    width: u32,
    fonts: Arc<Database>,
) -> Result<PngReport, OutputError> {
    let fail = |message: String| OutputError::Png {
        svg: svg.to_path_buf(),
        png: png.to_path_buf(),
        message,
    };
    if width == 0 || width > MAX_SIDE {
        return Err(fail(format!(
            "the width must be 1 to {MAX_SIDE} px, not {width}"
        )));
    }
    let data = std::fs::read(svg).map_err(|e| fail(format!("cannot read the SVG: {e}")))?;
    let options = Options {
        fontdb: fonts,
        ..Options::default()
    };
    let tree =
        Tree::from_data(&data, &options).map_err(|e| fail(format!("not a valid SVG: {e}")))?;

    // usvg guarantees a positive, finite size.
    let size = tree.size();
    let exact_height = f64::from(width) * f64::from(size.height()) / f64::from(size.width());
    let height = exact_height.round().max(1.0);
    if height > f64::from(MAX_SIDE) {
        return Err(fail(format!(
            "{width} px wide, the PNG would be {height} px high, more than {MAX_SIDE}"
        )));
    }
    // In 1..=MAX_SIDE, so the cast is exact.
    let height = height as u32;
    let mut pixmap =
        Pixmap::new(width, height).ok_or_else(|| fail(format!("no {width} x {height} image")))?;
    // Plotters paints its own white background; this one also covers an SVG that
    // does not, so a PNG pasted on a coloured page is never transparent.
    pixmap.fill(Color::WHITE);
    // Each axis scaled on its own, so the drawing fills the rounded height exactly.
    let transform =
        Transform::from_scale(width as f32 / size.width(), height as f32 / size.height());
    resvg::render(&tree, transform, &mut pixmap.as_mut());
    let bytes = pixmap
        .encode_png()
        .map_err(|e| fail(format!("cannot encode the PNG: {e}")))?;
    std::fs::write(png, bytes).map_err(|source| OutputError::Io {
        path: png.to_path_buf(),
        source,
    })?;

    // usvg leaves out the text it finds no font for; a plain search for `<text`
    // tells whether there was any (ae's SVGs spell their text elements that way).
    let has_text = data.windows(5).any(|w| w == b"<text");
    let text_rendered = !has_text || tree.has_text_nodes();
    let warning = (!text_rendered).then(|| {
        format!(
            "no font found on this machine: {} has no text (titles, labels, legends)",
            png.display()
        )
    });
    Ok(PngReport {
        width,
        height,
        text_rendered,
        warning,
    })
}

/// The system fonts, loaded once per process (the scan of the font folders takes
/// about 10 ms for 22 faces, far longer on a desktop with thousands), with
/// `sans-serif` set to a font that is installed.
fn system_fonts() -> Arc<Database> {
    static FONTS: OnceLock<Arc<Database>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            let mut db = Database::new();
            db.load_system_fonts();
            map_sans_serif(&mut db);
            Arc::new(db)
        })
        .clone()
}

/// Points the generic `sans-serif` at an installed font: fontdb takes fontconfig's
/// first preference, or "Arial" without fontconfig, whether or not it is installed
/// (on a Debian machine with only DejaVu fonts, fontconfig's first is FreeSans). An
/// empty database is left as it is.
fn map_sans_serif(db: &mut Database) {
    let installed = |db: &Database, name: &str| {
        db.faces()
            .any(|face| face.families.iter().any(|(family, _)| family == name))
    };
    if installed(db, db.family_name(&Family::SansSerif)) {
        return;
    }
    let choice = SANS_SERIF
        .iter()
        .find(|name| installed(db, name))
        .map(|name| name.to_string())
        .or_else(|| {
            db.faces()
                .find_map(|face| face.families.first())
                .map(|(family, _)| family.clone())
        });
    if let Some(family) = choice {
        db.set_sans_serif_family(family);
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::scratch_dir;
    use super::super::{plot_displays, Display, TimeHistory};
    use super::*;
    use resvg::usvg::fontdb::Query;

    /// Whether `db` has a face for the generic `sans-serif` family.
    fn has_sans_serif(db: &Database) -> bool {
        db.query(&Query {
            families: &[Family::SansSerif],
            ..Query::default()
        })
        .is_some()
    }

    /// The module doc's example history: theta = sin t, q = cos t over 10 s.
    fn sine_history() -> TimeHistory {
        let mut history = TimeHistory::new(["theta", "q"], ["rad", "rad/s"]);
        for k in 0..=100 {
            let t = 0.1 * k as f64;
            history.push(t, &[t.sin(), t.cos()]).unwrap();
        }
        history
    }

    /// The value of attribute `name` of the root `<svg>` element of `svg`.
    fn svg_attribute(svg: &str, name: &str) -> f64 {
        let root = &svg[..svg.find('>').unwrap()];
        let start = root.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        let len = root[start..].find('"').unwrap();
        root[start..start + len].parse().unwrap()
    }

    /// Width and height from the PNG's IHDR chunk (bytes 16-23, big-endian).
    fn ihdr_size(bytes: &[u8]) -> (u32, u32) {
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&bytes[12..16], b"IHDR");
        let word = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
        (word(16), word(20))
    }

    /// Pixels of ink: lines, axes and text, with a channel below 160 (the fine grey
    /// mesh, about 230, and the white background are left out).
    fn ink(pixmap: &Pixmap) -> usize {
        pixmap
            .pixels()
            .iter()
            .filter(|p| p.red().min(p.green()).min(p.blue()) < 160)
            .count()
    }

    #[test]
    fn a_plot_becomes_a_png_of_the_width_and_aspect_asked() {
        // Expected: 800 px wide, 800 * 320 / 900 = 284.4 -> 284 px high for the
        // one-panel 900 x 320 SVG; axes, two lines and text are about 3 % of the
        // picture (6683 px with DejaVu Sans), not nothing and not most of it.
        let dir = scratch_dir("png-size");
        let (svg, png) = (dir.join("run.svg"), dir.join("run.png"));
        let pitch = Display::new("Pitch", "rad, rad/s", ["theta", "q"]);
        plot_displays(&sine_history(), &[pitch], &svg).unwrap();
        let report = svg_to_png(&svg, &png, 800).unwrap();

        let text = std::fs::read_to_string(&svg).unwrap();
        let (w_svg, h_svg) = (
            svg_attribute(&text, "width"),
            svg_attribute(&text, "height"),
        );
        let expected_height = (800.0 * h_svg / w_svg).round();
        assert!((f64::from(report.height) - expected_height).abs() <= 1.0);
        assert_eq!(report.width, 800);

        let bytes = std::fs::read(&png).unwrap();
        let (width, height) = ihdr_size(&bytes);
        assert_eq!(width, 800);
        assert!(
            (f64::from(height) - expected_height).abs() <= 1.0,
            "{height} px high, expected {expected_height}"
        );
        let pixmap = Pixmap::decode_png(&bytes).unwrap();
        assert_eq!((pixmap.width(), pixmap.height()), (width, height));
        // Opaque everywhere: the white background is painted under the plot.
        assert!(pixmap.pixels().iter().all(|p| p.alpha() == 255));
        let fraction = ink(&pixmap) as f64 / f64::from(width * height);
        assert!(
            (0.01..0.10).contains(&fraction),
            "{:.2} % of the pixels are ink",
            100.0 * fraction
        );
    }

    #[test]
    fn a_constant_series_is_a_horizontal_line_across_the_plot_area() {
        // Expected: a constant 1.0 gets the axis range 0.9..1.1, so its blue
        // (31, 119, 180) line runs at the middle of the plot area, across most of
        // its width; 2 px wide in the SVG, it covers at most a few rows.
        let dir = scratch_dir("png-line");
        let (svg, png) = (dir.join("level.svg"), dir.join("level.png"));
        let mut history = TimeHistory::new(["level"], ["m"]);
        for k in 0..=20 {
            history.push(0.5 * k as f64, &[1.0]).unwrap();
        }
        plot_displays(&history, &[Display::new("Level", "m", ["level"])], &svg).unwrap();
        let report = svg_to_png(&svg, &png, 900).unwrap();
        let pixmap = Pixmap::load_png(&png).unwrap();
        assert_eq!((pixmap.width(), pixmap.height()), (900, report.height));

        // Blue: much more blue than red, as the line and its anti-aliased edge
        // (blended with white) are; the axes, text and grid are grey or black.
        let blue = |x: u32, y: u32| {
            let p = pixmap.pixel(x, y).unwrap();
            i32::from(p.blue()) - i32::from(p.red()) > 60
        };
        let blue_in_row = |y: u32| (0..pixmap.width()).filter(|&x| blue(x, y)).count();
        let rows: Vec<u32> = (0..pixmap.height())
            .filter(|&y| blue_in_row(y) as f64 > 0.6 * f64::from(pixmap.width()))
            .collect();
        assert!(
            (1..=4).contains(&rows.len()),
            "rows mostly blue: {rows:?} of {}",
            pixmap.height()
        );
        // The plot area runs from below the caption to above the time axis labels;
        // its middle lies within the middle fifth of the panel.
        let row = f64::from(rows[0]) / f64::from(pixmap.height());
        assert!((0.4..0.6).contains(&row), "line at {row:.3} of the height");
    }

    #[test]
    fn bad_inputs_are_errors_naming_the_file() {
        let dir = scratch_dir("png-errors");
        let svg = dir.join("good.svg");
        plot_displays(
            &sine_history(),
            &[Display::new("Pitch", "rad", ["theta"])],
            &svg,
        )
        .unwrap();
        let png = dir.join("out.png");

        let missing = dir.join("missing.svg");
        let err = svg_to_png(&missing, &png, 800).unwrap_err();
        assert!(matches!(err, OutputError::Png { .. }), "{err:?}");
        assert!(err.to_string().contains("missing.svg"), "{err}");

        let malformed = dir.join("malformed.svg");
        std::fs::write(&malformed, "<svg width=\"10\" height=\"10\"><rect").unwrap();
        let err = svg_to_png(&malformed, &png, 800).unwrap_err();
        assert!(matches!(err, OutputError::Png { .. }), "{err:?}");
        assert!(err.to_string().contains("malformed.svg"), "{err}");
        let not_svg = dir.join("plain.svg");
        std::fs::write(&not_svg, "theta, q\n0.0, 1.0\n").unwrap();
        let err = svg_to_png(&not_svg, &png, 800).unwrap_err();
        assert!(err.to_string().contains("plain.svg"), "{err}");

        for width in [0, MAX_SIDE + 1] {
            let err = svg_to_png(&svg, &png, width).unwrap_err();
            assert!(matches!(err, OutputError::Png { .. }), "{err:?}");
            assert!(err.to_string().contains("good.svg"), "{err}");
            assert!(err.to_string().contains(&format!("not {width}")), "{err}");
        }
        // A very tall SVG whose height at the width asked is over the limit.
        let tall = dir.join("tall.svg");
        std::fs::write(
            &tall,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="1" height="100"/>"#,
        )
        .unwrap();
        let err = svg_to_png(&tall, &png, 1000).unwrap_err();
        assert!(err.to_string().contains("tall.svg"), "{err}");

        let nowhere = dir.join("no-such-folder").join("out.png");
        let err = svg_to_png(&svg, &nowhere, 800).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }), "{err:?}");
        assert!(err.to_string().contains("out.png"), "{err}");
        assert!(!png.exists(), "no PNG is written for a bad input");
    }

    #[test]
    fn text_is_drawn_with_system_fonts_and_left_out_without() {
        // Expected: with the machine's fonts the title, labels and legend are drawn;
        // with none the PNG is still written, the same size, with fewer dark pixels
        // (no text), and the report says the text is missing.
        let dir = scratch_dir("png-fonts");
        let svg = dir.join("run.svg");
        let pitch = Display::new("Pitch", "rad, rad/s", ["theta", "q"]);
        plot_displays(&sine_history(), &[pitch], &svg).unwrap();

        let no_fonts = dir.join("no-fonts.png");
        let bare = rasterise(&svg, &no_fonts, 800, Arc::new(Database::new())).unwrap();
        assert!(!bare.text_rendered);
        assert!(bare.warning.as_deref().unwrap().contains("no-fonts.png"));
        let bare_pixels = ink(&Pixmap::load_png(&no_fonts).unwrap());
        // Axes and two lines: about 4800 px of ink at this size.
        assert!(bare_pixels > 2000, "{bare_pixels} px of ink without text");

        let fonts = system_fonts();
        if fonts.is_empty() {
            // A machine without any font (a bare container): nothing to check
            // beyond the fontless rendering above.
            eprintln!("no system fonts: text rendering not checked");
            return;
        }
        assert!(
            has_sans_serif(&fonts),
            "sans-serif maps to no installed font"
        );
        let with_fonts = dir.join("fonts.png");
        let report = svg_to_png(&svg, &with_fonts, 800).unwrap();
        assert!(report.text_rendered);
        assert_eq!(report.warning, None);
        assert_eq!((report.width, report.height), (bare.width, bare.height));
        let text_pixels = ink(&Pixmap::load_png(&with_fonts).unwrap());
        // The text (title, axis numbers and labels, legend) adds about 1900 px of
        // ink here (6683 against 4810); a different sans-serif font moves that a
        // little, not below a few hundred.
        assert!(
            text_pixels > bare_pixels + 500,
            "{text_pixels} pixels with text, {bare_pixels} without"
        );
    }

    #[test]
    fn sans_serif_goes_to_an_installed_font() {
        // Expected: a database whose sans-serif names a missing font is pointed at
        // the first installed preference; an empty one is left alone.
        let mut empty = Database::new();
        map_sans_serif(&mut empty);
        assert!(!has_sans_serif(&empty));

        let fonts = system_fonts();
        let Some(face) = fonts.faces().next() else {
            eprintln!("no system fonts: mapping not checked");
            return;
        };
        let mut db = Database::new();
        // Only one installed font, and sans-serif pointing at one that is not.
        if let Some(data) = fonts.with_face_data(face.id, |data, _| data.to_vec()) {
            db.load_font_data(data);
        }
        db.set_sans_serif_family("No Such Font");
        assert!(!has_sans_serif(&db));
        map_sans_serif(&mut db);
        assert!(has_sans_serif(&db));
    }
}
