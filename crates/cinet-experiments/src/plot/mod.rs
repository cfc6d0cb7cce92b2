//! Figures: line plots with optional spread bands and vertical reference
//! lines, written as an SVG and a PNG side by side (`stem.svg`, `stem.png`).
//!
//! For: the look of every figure `cinet` writes (colours, fonts, legend,
//! axis ranges), the experiments' and `cinet demo`'s. Not for: what is
//! plotted; callers build a [`Plot`] from their results.
//!
//! The PNG's text is drawn with a font embedded in the binary (Ubuntu Light
//! from `epaint_default_fonts`), so rendering needs no system font library;
//! the SVG names the generic `sans-serif` family. The PNG's glyphs are placed
//! by `GlyphText` (`text.rs`), not by plotters' own ab_glyph code, which drops each
//! glyph's side bearing (squeezing spaces away).

use std::ffi::OsString;
use std::path::{Path, PathBuf};

use plotters::coord::cartesian::Cartesian2d;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::{Error, Result};

mod text;
use text::{register_font, GlyphText};

/// One line of a plot: its points `(x, y)` and, optionally, a spread band
/// `(x, low, high)` drawn as a light shaded area in the line's colour (or as
/// an error bar when the band has a single entry). Non-finite values are
/// skipped; an empty `name` keeps the series out of the legend.
#[derive(Debug, Clone, Default)]
pub struct Series {
    /// Legend label.
    pub name: String,
    /// The line's points, joined in the order given.
    pub points: Vec<(f64, f64)>,
    /// Spread around the line: `(x, low, high)`, in any order of `x`.
    pub band: Vec<(f64, f64, f64)>,
}

/// One panel: axes, its series and vertical reference lines.
#[derive(Debug, Clone, Default)]
pub struct Plot {
    /// Caption above the panel.
    pub title: String,
    /// Description under the x axis.
    pub x_label: String,
    /// Description beside the y axis.
    pub y_label: String,
    /// The lines, each in its own colour (the palette repeats after fourteen).
    pub series: Vec<Series>,
    /// Fixed y axis range; `None` (or an empty or non-finite range) fits
    /// the data with a 5% margin.
    pub y_range: Option<(f64, f64)>,
    /// Fixed x axis range; `None` fits the data as `y_range` does.
    pub x_range: Option<(f64, f64)>,
    /// Vertical reference lines with their labels, e.g. `(5.0, "true k")`.
    pub vlines: Vec<(f64, String)>,
}

/// Size in pixels of one panel.
const PANEL: (u32, u32) = (800, 500);
/// The font family every text element asks for.
const FAMILY: &str = "sans-serif";
/// Distinct series colours (Tableau 10).
const PALETTE: [RGBColor; 14] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    // Past the ten of matplotlib's tab10, for figures of many deciders.
    RGBColor(0, 0, 0),
    RGBColor(0, 0, 128),
    RGBColor(128, 128, 0),
    RGBColor(255, 187, 120),
];
/// Series with at most this many points get a marker on each point.
const MARKER_MAX_POINTS: usize = 40;

/// Writes `stem.svg` and `stem.png` (e.g. stem = `DIR/fig4`) with `panels`
/// in a grid of `columns` columns (fewer if there are fewer panels), filled
/// row by row, each panel 800x500 with title, axis labels, ticks and legend.
/// Creates the parent directory if missing. Fails if `panels` is empty.
pub fn write_panels(panels: &[Plot], columns: usize, stem: &Path) -> Result<()> {
    if panels.is_empty() {
        return Err(Error::Msg(format!("no panels to plot into {}", stem.display())));
    }
    register_font()?;
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let size = (PANEL.0 * columns as u32, PANEL.1 * rows as u32);
    if let Some(dir) = stem.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::Msg(format!("creating directory {}: {e}", dir.display())))?;
    }

    let drawing = |path: &Path, e: &dyn std::fmt::Display| {
        Error::Msg(format!("drawing {}: {e}", path.display()))
    };
    let svg = with_suffix(stem, ".svg");
    let root = SVGBackend::new(&svg, size).into_drawing_area();
    draw_grid(panels, rows, columns, &root).map_err(|e| drawing(&svg, &e))?;

    let png = with_suffix(stem, ".png");
    let root = GlyphText(BitMapBackend::new(&png, size)).into_drawing_area();
    draw_grid(panels, rows, columns, &root).map_err(|e| drawing(&png, &e))?;
    Ok(())
}

/// `stem` with `suffix` appended (not replacing any dot already in its name).
fn with_suffix(stem: &Path, suffix: &str) -> PathBuf {
    let mut s = OsString::from(stem.as_os_str());
    s.push(suffix);
    PathBuf::from(s)
}

/// What drawing on backend `DB` can fail with.
type Drawn<DB> = std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Fills the root white, draws each panel into its cell and saves the file.
fn draw_grid<DB: DrawingBackend>(
    panels: &[Plot],
    rows: usize,
    columns: usize,
    root: &DrawingArea<DB, Shift>,
) -> Drawn<DB> {
    root.fill(&WHITE)?;
    for (plot, area) in panels.iter().zip(root.split_evenly((rows, columns))) {
        draw_panel(plot, &area)?;
    }
    root.present()?;
    Ok(())
}

/// A panel's chart, both axes in f64.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A panel's axis box: `((x0, x1), (y0, y1))`.
type Frame = ((f64, f64), (f64, f64));

/// Whether `x` is inside the frame's x range.
fn in_x(((x0, x1), _): Frame, x: f64) -> bool {
    x.is_finite() && x >= x0 && x <= x1
}

/// Draws one panel into `area`: axes, bands, lines, reference lines, legend.
fn draw_panel<DB: DrawingBackend>(plot: &Plot, area: &DrawingArea<DB, Shift>) -> Drawn<DB> {
    let (x0, x1) = axis_range(plot.x_range, x_values(plot));
    let (y0, y1) = axis_range(plot.y_range, y_values(plot));
    let frame = ((x0, x1), (y0, y1));

    let mut chart = ChartBuilder::on(area)
        .caption(&plot.title, (FAMILY, 24))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(&plot.x_label)
        .y_desc(&plot.y_label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 18))
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(BLACK.mix(0.04))
        .draw()?;

    // Bands first, so every line stays on top of every shaded area.
    for (i, s) in plot.series.iter().enumerate() {
        draw_band(&mut chart, &s.band, PALETTE[i % PALETTE.len()], frame)?;
    }
    for (i, s) in plot.series.iter().enumerate() {
        draw_line(&mut chart, s, PALETTE[i % PALETTE.len()], frame)?;
    }
    draw_vlines(&mut chart, &plot.vlines, frame)?;

    if plot.series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .position(legend_position(plot, (x0, x1), (y0, y1)))
            .margin(12)
            .label_font((FAMILY, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.35))
            .draw()?;
    }
    Ok(())
}

/// A series' spread band: a shaded area, or an error bar if it has one entry.
fn draw_band<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    band: &[(f64, f64, f64)],
    colour: RGBColor,
    frame: Frame,
) -> Drawn<DB> {
    let (_, (y0, y1)) = frame;
    let mut band: Vec<_> = band
        .iter()
        .copied()
        .filter(|&(x, lo, hi)| in_x(frame, x) && lo.is_finite() && hi.is_finite())
        .map(|(x, lo, hi)| (x, clamp(lo.min(hi), y0, y1), clamp(lo.max(hi), y0, y1)))
        .collect();
    band.sort_by(|a, b| a.0.total_cmp(&b.0));
    if band.len() == 1 {
        let (x, lo, hi) = band[0];
        let style = colour.mix(0.6).stroke_width(2);
        let cap =
            move |y: f64| EmptyElement::at((x, y)) + PathElement::new(vec![(-6, 0), (6, 0)], style);
        chart.draw_series(std::iter::once(PathElement::new(vec![(x, lo), (x, hi)], style)))?;
        chart.draw_series([cap(lo), cap(hi)])?;
    } else if band.len() > 1 {
        let outline: Vec<(f64, f64)> = band
            .iter()
            .map(|&(x, _, hi)| (x, hi))
            .chain(band.iter().rev().map(|&(x, lo, _)| (x, lo)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(outline, colour.mix(0.18).filled())))?;
    }
    Ok(())
}

/// A series' line, clipped to the frame, with markers on short series and
/// its legend entry if it has a name.
fn draw_line<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    s: &Series,
    colour: RGBColor,
    frame: Frame,
) -> Drawn<DB> {
    let (xr, (y0, y1)) = frame;
    let points: Vec<(f64, f64)> =
        s.points.iter().copied().filter(|&(x, y)| x.is_finite() && y.is_finite()).collect();
    let visible: Vec<(f64, f64)> =
        points.iter().copied().filter(|&(x, y)| in_x(frame, x) && y >= y0 && y <= y1).collect();
    let markers = points.len() <= MARKER_MAX_POINTS;
    let paths = clip_polyline(&points, xr, (y0, y1));
    let line = chart.draw_series(
        paths.into_iter().map(|path| PathElement::new(path, colour.stroke_width(2))),
    )?;
    if !s.name.is_empty() {
        line.label(&s.name).legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(-2, 0), (20, 0)], colour.stroke_width(3))
                + Circle::new((9, 0), if markers { 3 } else { 0 }, colour.filled())
        });
    }
    if markers {
        chart.draw_series(visible.iter().map(|&p| Circle::new(p, 3, colour.filled())))?;
    }
    Ok(())
}

/// The dashed vertical reference lines inside the frame, each label on a
/// light backing at the top.
fn draw_vlines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    vlines: &[(f64, String)],
    frame: Frame,
) -> Drawn<DB> {
    let (_, (y0, y1)) = frame;
    let grey = RGBColor(80, 80, 80);
    for (x, label) in vlines.iter().filter(|(x, _)| in_x(frame, *x)) {
        chart.draw_series(DashedLineSeries::new(
            [(*x, y0), (*x, y1)],
            7,
            5,
            grey.stroke_width(2),
        ))?;
        if !label.is_empty() {
            // On a light backing, so a line passing under it stays readable.
            let (w, h) = GlyphText::measure(15.0, label);
            let backing = Rectangle::new(
                [(3, 4), (w.ceil() as i32 + 7, h.ceil() as i32 + 5)],
                WHITE.mix(0.8).filled(),
            );
            chart.draw_series(std::iter::once(
                EmptyElement::at((*x, y1))
                    + backing
                    + Text::new(label.clone(), (5, 5), (FAMILY, 15).into_font().color(&grey)),
            ))?;
        }
    }
    Ok(())
}

/// Every finite x the panel shows: points, bands and reference lines.
fn x_values(plot: &Plot) -> Vec<f64> {
    let series = plot.series.iter().flat_map(|s| {
        s.points.iter().filter(|p| p.1.is_finite()).map(|p| p.0).chain(s.band.iter().map(|b| b.0))
    });
    series.chain(plot.vlines.iter().map(|v| v.0)).filter(|x| x.is_finite()).collect()
}

/// Every finite y the panel shows: points and both ends of the bands.
fn y_values(plot: &Plot) -> Vec<f64> {
    plot.series
        .iter()
        .flat_map(|s| {
            let points = s.points.iter().filter(|p| p.0.is_finite()).map(|p| p.1);
            let band = s.band.iter().filter(|b| b.0.is_finite()).flat_map(|b| [b.1, b.2]);
            points.chain(band)
        })
        .filter(|y| y.is_finite())
        .collect()
}

/// The fixed range if it is usable, else the values' span with a 5% margin
/// each side (a single value gets a span around it; no values get 0..1).
fn axis_range(fixed: Option<(f64, f64)>, values: Vec<f64>) -> (f64, f64) {
    if let Some((lo, hi)) = fixed {
        if lo.is_finite() && hi.is_finite() && lo < hi {
            return (lo, hi);
        }
    }
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return (0.0, 1.0);
    }
    if lo == hi {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - d, hi + d);
    }
    let margin = (hi - lo) * 0.05;
    (lo - margin, hi + margin)
}

/// A tick value without float noise or trailing zeros: `2`, `0.25`, `1e-7`.
fn tick_label(v: &f64) -> String {
    let v = *v;
    if v != 0.0 && v.abs() < 1e-4 {
        return format!("{v:.2e}");
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn clamp(v: f64, lo: f64, hi: f64) -> f64 {
    v.max(lo).min(hi)
}

/// The parts of the polyline inside the box, one path per stretch that
/// stays inside: segments leaving the box are cut at its edge (so a fixed
/// range that cuts the data never draws over the axes).
fn clip_polyline(points: &[(f64, f64)], xr: (f64, f64), yr: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut paths: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let Some((a, b)) = clip_segment(w[0], w[1], xr, yr) else { continue };
        if current.last() != Some(&a) {
            if current.len() > 1 {
                paths.push(std::mem::take(&mut current));
            }
            current.clear();
            current.push(a);
        }
        current.push(b);
    }
    if current.len() > 1 {
        paths.push(current);
    }
    paths
}

/// Liang–Barsky: the part of segment `a`–`b` inside the box, if any.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    xr: (f64, f64),
    yr: (f64, f64),
) -> Option<((f64, f64), (f64, f64))> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-dx, a.0 - xr.0), (dx, xr.1 - a.0), (-dy, a.1 - yr.0), (dy, yr.1 - a.1)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some(((a.0 + t0 * dx, a.1 + t0 * dy), (a.0 + t1 * dx, a.1 + t1 * dy)))
}

/// The upper corner (else lower) holding the fewest data points, so the
/// legend covers as little as it can.
fn legend_position(plot: &Plot, xr: (f64, f64), yr: (f64, f64)) -> SeriesLabelPosition {
    let (xm, ym) = ((xr.0 + xr.1) / 2.0, (yr.0 + yr.1) / 2.0);
    let mut counts = [0usize; 4]; // upper right, upper left, lower right, lower left
    let ys = plot.series.iter().flat_map(|s| {
        let band = s.band.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]);
        s.points.iter().copied().chain(band)
    });
    for (x, y) in ys.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        counts[usize::from(y < ym) * 2 + usize::from(x < xm)] += 1;
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(0);
    [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ][best]
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh directory for one test's figures; removed by [`done`].
    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("cinet-plot-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Removes a passing test's figures, unless `CINET_KEEP_PLOTS` is set
    /// (to look at them).
    fn done(dir: &Path) {
        if std::env::var_os("CINET_KEEP_PLOTS").is_none() {
            std::fs::remove_dir_all(dir).unwrap();
        }
    }

    /// One panel into `stem.svg` and `stem.png`.
    fn write(plot: &Plot, stem: &Path) -> Result<()> {
        write_panels(std::slice::from_ref(plot), 1, stem)
    }

    /// Width and height from the PNG's IHDR chunk, after checking the signature.
    fn png_size(path: &Path) -> (u32, u32) {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        assert_eq!(&bytes[12..16], b"IHDR");
        let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
        (be(16), be(20))
    }

    fn example(title: &str, k: f64) -> Plot {
        let curve = |shift: f64| -> Vec<(f64, f64)> {
            (1..=12).map(|x| (x as f64, -((x as f64 - k).powi(2)) / 4.0 - shift)).collect()
        };
        let band = curve(0.0).iter().map(|&(x, y)| (x, y - 1.5, y + 1.5)).collect();
        Plot {
            title: title.to_string(),
            x_label: "number of contexts k".to_string(),
            y_label: "held-out log-likelihood".to_string(),
            series: vec![
                Series { name: "cinet".into(), points: curve(0.0), band },
                Series { name: "fixed".into(), points: curve(3.0), band: vec![] },
            ],
            vlines: vec![(k, "true k".to_string())],
            ..Plot::default()
        }
    }

    #[test]
    fn plot_writes_svg_and_png() {
        let dir = temp_dir("single");
        let stem = dir.join("fig");
        write(&example("Model selection & more", 5.0), &stem).unwrap();
        assert_eq!(png_size(&dir.join("fig.png")), (800, 500));
        let svg = std::fs::read_to_string(dir.join("fig.svg")).unwrap();
        assert!(svg.contains("Model selection &amp; more"));
        for text in ["cinet", "fixed", "true k", "number of contexts k"] {
            assert!(svg.contains(text), "SVG lacks {text}");
        }
        done(&dir);
    }

    #[test]
    fn plot_panels_grid() {
        let dir = temp_dir("panels");
        let panels: Vec<Plot> =
            (1..=5).map(|k| example(&format!("true k = {k}"), k as f64 * 2.0)).collect();
        write_panels(&panels, 3, &dir.join("fig4")).unwrap();
        assert_eq!(png_size(&dir.join("fig4.png")), (2400, 1000));
        let svg = std::fs::read_to_string(dir.join("fig4.svg")).unwrap();
        for k in 1..=5 {
            assert!(svg.contains(&format!("true k = {k}")));
        }
        // More columns than panels: one row, as wide as the panels.
        write_panels(&panels[..2], 4, &dir.join("two")).unwrap();
        assert_eq!(png_size(&dir.join("two.png")), (1600, 500));
        assert!(write_panels(&[], 2, &dir.join("none")).is_err());
        done(&dir);
    }

    #[test]
    fn plot_degenerate_inputs_do_not_panic() {
        let dir = temp_dir("degenerate");
        let empty = Plot { title: "empty".into(), ..Plot::default() };
        write(&empty, &dir.join("empty")).unwrap();
        let single = Plot {
            title: "single".into(),
            series: vec![Series {
                name: "one".into(),
                points: vec![(3.0, 2.0)],
                band: vec![(3.0, 1.0, 2.5)],
            }],
            ..Plot::default()
        };
        write(&single, &dir.join("single")).unwrap();
        let nan = Plot {
            title: "nan".into(),
            series: vec![
                Series {
                    name: "holes".into(),
                    points: vec![(0.0, 1.0), (1.0, f64::NAN), (f64::INFINITY, 2.0), (2.0, 3.0)],
                    band: vec![(0.0, f64::NAN, 1.0), (1.0, 0.5, 1.5), (2.0, 2.0, 4.0)],
                },
                Series { name: "all nan".into(), points: vec![(f64::NAN, f64::NAN)], band: vec![] },
            ],
            vlines: vec![(f64::NAN, "nowhere".into())],
            ..Plot::default()
        };
        write(&nan, &dir.join("nan")).unwrap();
        // A fixed range that cuts the data, and one that is unusable.
        let mut cut = example("cut", 5.0);
        cut.y_range = Some((-5.0, 0.0));
        cut.x_range = Some((f64::NAN, 3.0));
        write(&cut, &dir.join("cut")).unwrap();
        for stem in ["empty", "single", "nan", "cut"] {
            assert_eq!(png_size(&dir.join(format!("{stem}.png"))), (800, 500));
            assert!(dir.join(format!("{stem}.svg")).exists());
        }
        done(&dir);
    }

    #[test]
    fn plot_ranges_and_clipping() {
        assert_eq!(axis_range(None, vec![]), (0.0, 1.0));
        assert_eq!(axis_range(None, vec![2.0]), (1.8, 2.2));
        assert_eq!(axis_range(None, vec![0.0, 10.0]), (-0.5, 10.5));
        assert_eq!(axis_range(Some((1.0, 2.0)), vec![0.0, 10.0]), (1.0, 2.0));
        assert_eq!(axis_range(Some((2.0, 1.0)), vec![0.0, 10.0]), (-0.5, 10.5));
        let clipped = clip_polyline(&[(0.0, 0.0), (2.0, 2.0), (4.0, 0.0)], (0.0, 4.0), (0.0, 1.0));
        assert_eq!(clipped, vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(3.0, 1.0), (4.0, 0.0)]]);
        assert_eq!(tick_label(&2.0), "2");
        assert_eq!(tick_label(&(0.1 + 0.2)), "0.3");
        assert_eq!(tick_label(&-0.0), "0");
        assert_eq!(tick_label(&-12.5), "-12.5");
        assert_eq!(with_suffix(Path::new("d/fig.k5"), ".svg"), PathBuf::from("d/fig.k5.svg"));
    }
}
