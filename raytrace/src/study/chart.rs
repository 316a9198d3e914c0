//! Line charts for the experiments, in the manner of the paper's figures: the time of each
//! technique against one parameter, beside the heterogeneous technique's advantage with the
//! paper's figures marked.
//!
//! Drawn with `plotters` into an RGB buffer and encoded with `image`. Text needs a TrueType font
//! (plotters lays text out with it, for SVG too); [`find_font`] looks for one in the usual system
//! places (or `RAYTRACE_FONT`); without one, charts are refused with an error that says so.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

/// One line of a panel: a name and its points.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// `(x, y)` points in x order.
    pub points: Vec<(f64, f64)>,
    /// Drawn dashed with hollow markers (the paper's figures) rather than solid.
    pub dashed: bool,
    /// Index into the palette, so a technique has one colour in both panels.
    pub colour: usize,
}

/// A chart of two panels sharing an x axis.
#[derive(Clone, Debug)]
pub struct Chart {
    /// Title over both panels.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Left panel: time of each technique.
    pub left: (String, Vec<Series>),
    /// Right panel: advantage over the homogeneous technique.
    pub right: (String, Vec<Series>),
}

const SIZE: (u32, u32) = (1100, 440);
const COLOURS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(0, 0, 0),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
];

/// Places a TrueType font usually lives, tried in order after `RAYTRACE_FONT`.
const FONT_PATHS: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation-sans/LiberationSans-Regular.ttf",
    "/usr/share/fonts/truetype/noto/NotoSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// Registers a system font for chart text, once; the path used, or why none could be used.
///
/// # Errors
/// When no font is found or none parses.
pub fn find_font() -> Result<&'static str, String> {
    static FONT: OnceLock<Result<String, String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let env = std::env::var("RAYTRACE_FONT").ok();
        let candidates = env.iter().map(String::as_str).chain(FONT_PATHS.iter().copied());
        let mut tried = Vec::new();
        for path in candidates {
            let Ok(bytes) = std::fs::read(path) else {
                tried.push(path.to_string());
                continue;
            };
            // plotters keeps the font for the life of the process.
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            match plotters::style::register_font("sans-serif", FontStyle::Normal, bytes) {
                Ok(()) => return Ok(path.to_string()),
                Err(_) => tried.push(format!("{path} (not a usable TrueType font)")),
            }
        }
        Err(format!("no TrueType font for chart text; set RAYTRACE_FONT to one (tried {})", tried.join(", ")))
    })
    .as_ref()
    .map(String::as_str)
    .map_err(Clone::clone)
}

impl Chart {
    /// The chart as PNG bytes.
    ///
    /// # Errors
    /// When no font is available ([`find_font`]) or drawing fails.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        png(SIZE, |root| self.draw(root))
    }

    /// The chart as an SVG document.
    ///
    /// # Errors
    /// When no font is available ([`find_font`]) or drawing fails.
    pub fn svg(&self) -> Result<String, String> {
        svg(SIZE, |root| self.draw(root))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("drawing a chart: {e}");
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(&self.title, ("sans-serif", 22)).map_err(err)?;
        let (l, r) = root.split_horizontally(SIZE.0 / 2);
        panel(&l, &self.x_label, &self.left.0, &self.left.1).map_err(err)?;
        panel(&r, &self.x_label, &self.right.0, &self.right.1).map_err(err)?;
        root.present().map_err(err)
    }
}

/// A drawing of `size` as PNG bytes: into an RGB buffer, encoded by `image`.
fn png(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<Vec<u8>, String> {
    find_font()?;
    let (w, h) = size;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw(&root)?;
    }
    let img = image::RgbImage::from_raw(w, h, buf).ok_or("chart buffer has the wrong size")?;
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).map_err(|e| format!("PNG encoding: {e}"))?;
    Ok(out.into_inner())
}

/// A drawing of `size` as an SVG document.
fn svg(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<String, String> {
    find_font()?;
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        draw(&root)?;
    }
    Ok(s)
}

/// The range `lo..hi` padded by 5% each side (or by 1 when flat).
fn padded(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
    (lo - pad)..(hi + pad)
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let all = || series.iter().flat_map(|s| s.points.iter().copied());
    let (x0, x1) = all().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let (y0, y1) = all().fold((0.0_f64, f64::NEG_INFINITY), |(a, b), p| (a.min(p.1), b.max(p.1)));
    let (x0, x1, y1) = if x0.is_finite() { (x0, x1, y1) } else { (0.0, 1.0, 1.0) };
    // Headroom above the data for the legend.
    let top = y1 + 0.3 * (y1 - y0.min(0.0)).max(1e-9);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(padded(x0, x1), 0.0_f64.min(y0)..top)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .light_line_style(RGBColor(235, 235, 235))
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_label_formatter(&|y| if top >= 10.0 { format!("{y:.0}") } else { format!("{y:.2}") })
        .draw()?;
    for s in series {
        let c = COLOURS[s.colour % COLOURS.len()];
        let style = ShapeStyle { color: c.to_rgba(), filled: false, stroke_width: 2 };
        let pts = s.points.clone();
        if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 6, style))?;
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 5, style)))?;
        } else {
            chart.draw_series(LineSeries::new(pts.clone(), style))?;
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, c.filled())))?;
        }
        let dashed = s.dashed;
        chart.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?.label(&s.name).legend(
            move |(x, y)| {
                let e = if dashed { 4 } else { 10 };
                PathElement::new(vec![(x, y), (x + e, y), (x + 2 * e, y)], style)
            },
        );
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    Ok(())
}

/// A scatter chart on log axes: groups of points (one colour each) and a Pareto front drawn
/// through its points (none when empty). Zero values are drawn at the bottom of the axis (a log axis has no zero).
#[derive(Clone, Debug)]
pub struct Scatter {
    /// Title.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// Legend text and `(x, y)` points of each group.
    pub groups: Vec<(String, Vec<(f64, f64)>)>,
    /// The Pareto front's points, in x order.
    pub front: Vec<(f64, f64)>,
}

const SCATTER_SIZE: (u32, u32) = (900, 560);

impl Scatter {
    /// The chart as PNG bytes.
    ///
    /// # Errors
    /// When no font is available ([`find_font`]) or drawing fails.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        png(SCATTER_SIZE, |root| self.draw(root))
    }

    /// The chart as an SVG document.
    ///
    /// # Errors
    /// When no font is available ([`find_font`]) or drawing fails.
    pub fn svg(&self) -> Result<String, String> {
        svg(SCATTER_SIZE, |root| self.draw(root))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| format!("drawing a chart: {e}");
        root.fill(&WHITE).map_err(err)?;
        let all = || self.groups.iter().flat_map(|g| g.1.iter().copied()).filter(|p| p.0.is_finite());
        let pos = |v: f64| v > 0.0 && v.is_finite();
        let xs = all().map(|p| p.0).filter(|&v| pos(v));
        let (x0, x1) = xs.fold((f64::INFINITY, 0.0_f64), |(a, b), v| (a.min(v), b.max(v)));
        let ys = all().map(|p| p.1).filter(|&v| pos(v));
        let (y0, y1) = ys.fold((f64::INFINITY, 0.0_f64), |(a, b), v| (a.min(v), b.max(v)));
        let (x0, x1) = if x0.is_finite() { (x0 / 1.3, x1 * 1.3) } else { (1.0, 10.0) };
        // The bottom holds the exact (zero-error) points, a decade under the smallest error.
        let (y0, y1) = if y0.is_finite() { (y0 / 10.0, y1 * 20.0) } else { (1e-9, 1.0) };
        let clamp = move |p: (f64, f64)| (p.0.max(x0), if pos(p.1) { p.1 } else { y0 });
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(80)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .light_line_style(RGBColor(235, 235, 235))
            .x_label_formatter(&|x| format!("{x:.0}"))
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .draw()
            .map_err(err)?;
        let front: Vec<(f64, f64)> = self.front.iter().map(|&p| clamp(p)).collect();
        let grey = ShapeStyle { color: RGBColor(120, 120, 120).to_rgba(), filled: false, stroke_width: 2 };
        if !front.is_empty() {
            chart
                .draw_series(DashedLineSeries::new(front.clone(), 8, 5, grey))
                .map_err(err)?
                .label("Pareto front")
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey));
            chart.draw_series(front.iter().map(|&p| Circle::new(p, 9, grey))).map_err(err)?;
        }
        for (i, (name, pts)) in self.groups.iter().enumerate() {
            let c = COLOURS[i % COLOURS.len()];
            let pts: Vec<(f64, f64)> = pts.iter().map(|&p| clamp(p)).collect();
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 5, c.filled())))
                .map_err(err)?
                .label(name)
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, c.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Chart {
        let s = |name: &str, k: f64, dashed| Series {
            colour: usize::from(dashed),
            name: name.into(),
            points: (1..=5).map(|i| (10.0 * i as f64, k * i as f64)).collect(),
            dashed,
        };
        Chart {
            title: "sample".into(),
            x_label: "objects".into(),
            left: ("time (ms)".into(), vec![s("a", 2.0, false), s("b", 1.0, false)]),
            right: ("advantage (%)".into(), vec![s("ours", 10.0, false), s("paper", 5.0, true)]),
        }
    }

    #[test]
    fn svg_has_the_labels() {
        let svg = sample().svg().unwrap();
        for text in ["sample", "objects", "time (ms)", "advantage (%)", "paper"] {
            assert!(svg.contains(text), "{text} missing from the SVG");
        }
    }

    #[test]
    fn scatter_svg_has_its_labels_and_png_its_size() {
        let sc = Scatter {
            title: "speed against error".into(),
            x_label: "time (ms)".into(),
            y_label: "RMSE".into(),
            groups: vec![("f32".into(), vec![(10.0, 1e-3), (20.0, 1e-4)]), ("f64".into(), vec![(40.0, 0.0)])],
            front: vec![(10.0, 1e-3), (20.0, 1e-4), (40.0, 0.0)],
        };
        let svg = sc.svg().unwrap();
        for text in ["speed against error", "time (ms)", "RMSE", "Pareto front", "f64"] {
            assert!(svg.contains(text), "{text} missing from the SVG");
        }
        let img = image::load_from_memory(&sc.png().unwrap()).unwrap();
        assert_eq!((img.width(), img.height()), SCATTER_SIZE);
    }

    #[test]
    fn png_decodes_to_the_chart_size() {
        // Needs a system font (.ci/run installs DejaVu where it is missing).
        let bytes = sample().png().unwrap();
        let img = image::load_from_memory(&bytes).unwrap();
        assert_eq!((img.width(), img.height()), SIZE);
    }
}
