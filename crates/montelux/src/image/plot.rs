//! Figures drawn with `plotters` (bitmap backend) into an [`Image`]: a log–log line plot
//! ([`LogLogPlot`]) with decade ticks and minor grid lines, labels, a title, several series
//! with distinct colours and markers, solid or dashed, and a legend in the corner the data
//! cross least; plots side by side ([`row`]); and a white [`sheet`] with text, for figures
//! the caller composes (the strategy comparison). Text is DejaVu Sans, embedded
//! (`fonts/DejaVuSans.ttf`, its licence beside it) and registered with plotters' `ab_glyph`
//! renderer, so no system font is needed.
//!
//! plotters draws 8-bit sRGB; the figures come back as linear RGB like every `Image` (the
//! PNG writer applies the sRGB transfer again, exactly), so [`srgb8`] gives the linear value
//! of an sRGB colour code.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use plotters_backend::{BackendCoord, DrawingErrorKind};

use super::raster::{Image, ImageError};
use super::tonemap::srgb_decode;

/// A linear RGB colour.
pub type Rgb = [f32; 3];

pub const WHITE: Rgb = [1.0, 1.0, 1.0];
pub const BLACK: Rgb = [0.0, 0.0, 0.0];

/// The linear colour of 8-bit sRGB codes.
pub fn srgb8(r: u8, g: u8, b: u8) -> Rgb {
    [srgb_decode(r as f32 / 255.0), srgb_decode(g as f32 / 255.0), srgb_decode(b as f32 / 255.0)]
}

/// Series colours, in order (Matplotlib's "tab10", sRGB codes).
pub const PALETTE: [[u8; 3]; 8] =
    [[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189], [140, 86, 75], [227, 119, 194], [23, 190, 207]];

/// The `i`-th palette colour (cycling), sRGB codes.
pub fn palette(i: usize) -> [u8; 3] {
    PALETTE[i % PALETTE.len()]
}

/// The font family name the embedded font is registered under.
const FAMILY: &str = "sans-serif";
static FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

/// Register the embedded font with plotters (once).
fn font() -> Result<(), ImageError> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT).map_err(|_| "the embedded font DejaVu Sans does not load".to_string()))
        .clone()
        .map_err(ImageError::Invalid)
}

fn plot_error(e: impl std::fmt::Display) -> ImageError {
    ImageError::Invalid(format!("plot: {e}"))
}

/// An sRGB buffer drawn by plotters as a linear RGB image.
fn to_image(width: usize, height: usize, buffer: &[u8]) -> Image {
    let lut: Vec<f32> = (0..=255u8).map(|v| srgb_decode(v as f32 / 255.0)).collect();
    Image { width, height, channels: vec!["R".into(), "G".into(), "B".into()], data: buffer.iter().map(|&v| lut[v as usize]).collect() }
}

/// The width and height in pixels of `text` at `size` pixels.
pub fn text_size(text: &str, size: f64) -> Result<(u32, u32), ImageError> {
    font()?;
    let style = (FAMILY, size).into_font();
    style.box_size(text).map_err(plot_error)
}

/// One line of text on a [`sheet`]: its top-left corner, size in pixels and colour.
#[derive(Clone, Debug)]
pub struct Label {
    pub x: i32,
    pub y: i32,
    pub text: String,
    pub size: f64,
    pub color: [u8; 3],
}

/// A white `width` × `height` sheet with `labels` drawn on it.
pub fn sheet(width: usize, height: usize, labels: &[Label]) -> Result<Image, ImageError> {
    font()?;
    let mut buffer = vec![255u8; width * height * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width as u32, height as u32)).into_drawing_area();
        for l in labels {
            let [r, g, b] = l.color;
            let style = (FAMILY, l.size).into_font().color(&RGBColor(r, g, b));
            root.draw_text(&l.text, &style, (l.x, l.y)).map_err(plot_error)?;
        }
        root.present().map_err(plot_error)?;
    }
    Ok(to_image(width, height, &buffer))
}

/// How a series' points are marked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    None,
    Circle,
    Square,
    Diamond,
    Triangle,
}

impl Marker {
    const CYCLE: [Marker; 4] = [Marker::Circle, Marker::Square, Marker::Diamond, Marker::Triangle];
}

/// How a series' points are joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineStyle {
    Solid,
    Dashed,
    None,
}

/// One line of the plot.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    /// (x, y) data; points with a non-positive or non-finite coordinate are skipped (and
    /// break the line).
    pub points: Vec<(f64, f64)>,
    /// None: the palette colour of the series' index (sRGB codes).
    pub color: Option<[u8; 3]>,
    /// None: a marker by the series' index (circle, square, diamond, triangle).
    pub marker: Option<Marker>,
    pub line: LineStyle,
}

impl Series {
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { label: label.into(), points, color: None, marker: None, line: LineStyle::Solid }
    }
    pub fn color(mut self, c: [u8; 3]) -> Series {
        self.color = Some(c);
        self
    }
    pub fn marker(mut self, m: Marker) -> Series {
        self.marker = Some(m);
        self
    }
    pub fn line(mut self, l: LineStyle) -> Series {
        self.line = l;
        self
    }
}

/// A log–log line plot.
#[derive(Clone, Debug)]
pub struct LogLogPlot {
    pub width: usize,
    pub height: usize,
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Text height in pixels (the title a little larger).
    pub font_size: f64,
}

/// Where a plot's axes lay: the plot area in pixels and the decades it spans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Plot area: left, top, right, bottom pixel edges (right and bottom inclusive).
    pub left: f64,
    pub top: f64,
    pub right: f64,
    pub bottom: f64,
    /// The axes span 10^x_decades.0 … 10^x_decades.1 (likewise y).
    pub x_decades: (i32, i32),
    pub y_decades: (i32, i32),
}

impl Layout {
    /// The pixel position of data point (x, y); None when it is not on a log scale.
    pub fn to_pixel(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        if !(x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite()) {
            return None;
        }
        let fx = (x.log10() - self.x_decades.0 as f64) / (self.x_decades.1 - self.x_decades.0) as f64;
        let fy = (y.log10() - self.y_decades.0 as f64) / (self.y_decades.1 - self.y_decades.0) as f64;
        Some((self.left + fx * (self.right - self.left), self.bottom - fy * (self.bottom - self.top)))
    }
}

/// The label of decade 10^k: plain digits for 10⁻³ … 10⁴, else `1e-5` style.
pub fn decade_label(k: i32) -> String {
    if (0..=4).contains(&k) {
        format!("{}", 10u64.pow(k as u32))
    } else if (-3..0).contains(&k) {
        format!("0.{}1", "0".repeat((-k - 1) as usize))
    } else {
        format!("1e{k}")
    }
}

fn positive(p: &(f64, f64)) -> bool {
    p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite()
}

fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| *v > 0.0 && v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0, 1);
    }
    let a = (lo.log10() + 1e-9).floor() as i32;
    let b = (hi.log10() - 1e-9).ceil() as i32;
    if b <= a {
        (a, a + 1)
    } else {
        (a, b)
    }
}

/// The value nearest a decade, when `v` is one (a tick of the log axis), as its exponent.
fn as_decade(v: f64) -> Option<i32> {
    let k = v.log10().round();
    ((v.log10() - k).abs() < 1e-6).then_some(k as i32)
}

const GRID: RGBColor = RGBColor(204, 204, 204);
const MINOR: RGBColor = RGBColor(235, 235, 235);
const LEGEND_FRAME: RGBColor = RGBColor(128, 128, 128);

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

impl LogLogPlot {
    /// A 640 × 480 plot with 18-pixel text.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> LogLogPlot {
        LogLogPlot { width: 640, height: 480, title: title.into(), x_label: x_label.into(), y_label: y_label.into(), series: Vec::new(), font_size: 18.0 }
    }

    pub fn size(mut self, width: usize, height: usize) -> LogLogPlot {
        self.width = width;
        self.height = height;
        self
    }

    pub fn with(mut self, s: Series) -> LogLogPlot {
        self.series.push(s);
        self
    }

    pub fn add(&mut self, s: Series) {
        self.series.push(s);
    }

    fn colour_of(&self, i: usize) -> RGBColor {
        let [r, g, b] = self.series[i].color.unwrap_or_else(|| palette(i));
        RGBColor(r, g, b)
    }

    fn marker_of(&self, i: usize) -> Marker {
        self.series[i].marker.unwrap_or(Marker::CYCLE[i % Marker::CYCLE.len()])
    }

    fn size_px(&self) -> (usize, usize) {
        (self.width.max(160), self.height.max(120))
    }

    /// The decades the axes span: whole decades around the data.
    fn spans(&self) -> ((i32, i32), (i32, i32)) {
        let x = decades(self.series.iter().flat_map(|s| s.points.iter().filter(|p| p.1 > 0.0).map(|p| p.0)));
        let y = decades(self.series.iter().flat_map(|s| s.points.iter().filter(|p| p.0 > 0.0).map(|p| p.1)));
        (x, y)
    }

    /// Draw the plot.
    pub fn render(&self) -> Result<Image, ImageError> {
        Ok(self.render_with_layout()?.0)
    }

    /// Draw the plot, and say where its axes lay.
    pub fn render_with_layout(&self) -> Result<(Image, Layout), ImageError> {
        font()?;
        let (w, h) = self.size_px();
        let mut buffer = vec![255u8; w * h * 3];
        let layout = {
            let root = BitMapBackend::with_buffer(&mut buffer, (w as u32, h as u32)).into_drawing_area();
            let layout = self.draw_on(&root)?;
            root.present().map_err(plot_error)?;
            layout
        };
        Ok((to_image(w, h, &buffer), layout))
    }

    fn draw_on(&self, area: &Area) -> Result<Layout, ImageError> {
        area.fill(&WHITE_RGB).map_err(plot_error)?;
        let (xd, yd) = self.spans();
        // whole decades, widened by a hair so that plotters' log ticks (the powers of ten
        // inside the range, found through a rounded logarithm) include both ends
        let pad = |a: i32, b: i32| (10f64.powi(a) * (1.0 - 1e-12), 10f64.powi(b) * (1.0 + 1e-12));
        let ((x0, x1), (y0, y1)) = (pad(xd.0, xd.1), pad(yd.0, yd.1));
        let fs = self.font_size;
        let text = (FAMILY, fs).into_font();
        let widest_y = (yd.0..=yd.1).filter_map(|k| text.box_size(&decade_label(k)).ok()).map(|s| s.0).max().unwrap_or(0);
        let mut builder = ChartBuilder::on(area);
        builder
            .margin_top(8)
            .margin_bottom(8)
            .margin_left(8)
            .margin_right(((text.box_size(&decade_label(xd.1)).map_or(0, |s| s.0) as f64 * 0.5 + 4.0).max(16.0)) as u32)
            .x_label_area_size((fs * if self.x_label.is_empty() { 1.6 } else { 2.9 }) as u32)
            .y_label_area_size(widest_y + 12 + if self.y_label.is_empty() { 0 } else { (fs * 1.4) as u32 });
        if !self.title.is_empty() {
            builder.caption(&self.title, (FAMILY, fs * 1.15));
        }
        let mut chart = builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()).map_err(plot_error)?;

        // the decades labelled; others get a line of the grid only
        let label = |v: &f64| as_decade(*v).map(decade_label).unwrap_or_default();
        chart
            .configure_mesh()
            .x_labels((xd.1 - xd.0 + 1) as usize * 10)
            .y_labels((yd.1 - yd.0 + 1) as usize * 10)
            .x_label_formatter(&label)
            .y_label_formatter(&label)
            .x_label_style(text.clone())
            .y_label_style(text.clone())
            .bold_line_style(MINOR)
            .light_line_style(TRANSPARENT)
            .axis_style(BLACK_RGB)
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .axis_desc_style(text.clone())
            .draw()
            .map_err(plot_error)?;

        // decade grid lines over the minor ones
        let (px, py) = chart.plotting_area().get_pixel_range();
        let layout =
            Layout { left: px.start as f64, top: py.start as f64, right: (px.end - 1) as f64, bottom: (py.end - 1) as f64, x_decades: xd, y_decades: yd };
        for k in xd.0..=xd.1 {
            let x = 10f64.powi(k);
            chart.draw_series(std::iter::once(PathElement::new(vec![(x, y0), (x, y1)], GRID))).map_err(plot_error)?;
        }
        for k in yd.0..=yd.1 {
            let y = 10f64.powi(k);
            chart.draw_series(std::iter::once(PathElement::new(vec![(x0, y), (x1, y)], GRID))).map_err(plot_error)?;
        }

        for i in 0..self.series.len() {
            let ser = &self.series[i];
            let c = self.colour_of(i);
            let stroke = c.stroke_width(3);
            // runs of plottable points: a skipped point breaks the line
            let runs: Vec<Vec<(f64, f64)>> = ser.points.split(|p| !positive(p)).filter(|r| !r.is_empty()).map(<[_]>::to_vec).collect();
            for run in &runs {
                match ser.line {
                    LineStyle::Solid => {
                        chart.draw_series(LineSeries::new(run.iter().copied(), stroke)).map_err(plot_error)?;
                    }
                    LineStyle::Dashed => {
                        chart.draw_series(DashedLineSeries::new(run.iter().copied(), 8, 5, stroke)).map_err(plot_error)?;
                    }
                    LineStyle::None => {}
                }
            }
            let m = self.marker_of(i);
            let anno = chart.draw_series(ser.points.iter().filter(|p| positive(p)).map(|&p| EmptyElement::at(p) + marker(m, c, (0, 0)))).map_err(plot_error)?;
            if !ser.label.is_empty() {
                let line = ser.line;
                anno.label(ser.label.as_str()).legend(move |(x, y)| {
                    // the legend's sample: the line (three pieces: dashed, solid or none)
                    // 28 pixels long, its marker in the middle
                    let pieces = match line {
                        LineStyle::Solid => [(0, 10), (10, 20), (20, 28)],
                        LineStyle::Dashed => [(0, 8), (13, 21), (26, 28)],
                        LineStyle::None => [(14, 14); 3],
                    };
                    let piece = |(a, b): (i32, i32)| PathElement::new(if a == b { vec![] } else { vec![(a, 0), (b, 0)] }, stroke);
                    EmptyElement::at((x, y)) + piece(pieces[0]) + piece(pieces[1]) + piece(pieces[2]) + marker(m, c, (14, 0))
                });
            }
        }
        chart.plotting_area().draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK_RGB.stroke_width(1))).map_err(plot_error)?;

        if self.series.iter().any(|s| !s.label.is_empty()) {
            let position = self.legend_corner(&layout);
            chart
                .configure_series_labels()
                .position(position)
                .margin(8)
                .legend_area_size(36)
                .label_font(text.clone())
                .background_style(WHITE_RGB)
                .border_style(LEGEND_FRAME)
                .draw()
                .map_err(plot_error)?;
        }
        Ok(layout)
    }

    /// The corner of the plot area that the data cross least (points count ten times a
    /// crossing of their lines).
    fn legend_corner(&self, lay: &Layout) -> SeriesLabelPosition {
        let (w, h) = ((lay.right - lay.left) * 0.45, (lay.bottom - lay.top) * 0.3);
        let corners = [
            (SeriesLabelPosition::UpperRight, lay.right - w, lay.top),
            (SeriesLabelPosition::UpperLeft, lay.left, lay.top),
            (SeriesLabelPosition::LowerRight, lay.right - w, lay.bottom - h),
            (SeriesLabelPosition::LowerLeft, lay.left, lay.bottom - h),
        ];
        let crossings = |x0: f64, y0: f64| -> usize {
            let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x0 + w && p.1 >= y0 && p.1 <= y0 + h;
            let mut n = 0;
            for ser in &self.series {
                let pix: Vec<Option<(f64, f64)>> = ser.points.iter().map(|&(x, y)| lay.to_pixel(x, y)).collect();
                for p in pix.iter().flatten() {
                    n += 10 * inside(*p) as usize;
                }
                for pair in pix.windows(2) {
                    if let (Some(a), Some(z)) = (pair[0], pair[1]) {
                        for k in 0..=32 {
                            let f = k as f64 / 32.0;
                            n += inside((a.0 + f * (z.0 - a.0), a.1 + f * (z.1 - a.1))) as usize;
                        }
                    }
                }
            }
            n
        };
        let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
        for (pos, x, y) in corners {
            let n = crossings(x, y);
            if n < best.0 {
                best = (n, pos);
            }
        }
        best.1
    }
}

const WHITE_RGB: RGBColor = RGBColor(255, 255, 255);
const BLACK_RGB: RGBColor = RGBColor(0, 0, 0);

/// A marker of radius about 4 pixels at `at`, an element of plotters.
struct MarkerAt {
    at: (i32, i32),
    marker: Marker,
    color: RGBColor,
}

fn marker(marker: Marker, color: RGBColor, at: (i32, i32)) -> MarkerAt {
    MarkerAt { at, marker, color }
}

impl<'a> PointCollection<'a, (i32, i32)> for &'a MarkerAt {
    type Point = &'a (i32, i32);
    type IntoIter = std::iter::Once<&'a (i32, i32)>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<DB: DrawingBackend> Drawable<DB> for MarkerAt {
    fn draw<I: Iterator<Item = BackendCoord>>(&self, mut pos: I, backend: &mut DB, _: (u32, u32)) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else { return Ok(()) };
        let fill = self.color.filled();
        match self.marker {
            Marker::None => Ok(()),
            Marker::Circle => backend.draw_circle((x, y), 4, &fill, true),
            Marker::Square => backend.draw_rect((x - 3, y - 3), (x + 3, y + 3), &fill, true),
            Marker::Diamond => backend.fill_polygon([(x, y - 5), (x + 5, y), (x, y + 5), (x - 5, y)], &fill),
            Marker::Triangle => backend.fill_polygon([(x, y - 5), (x + 4, y + 3), (x - 4, y + 3)], &fill),
        }
    }
}

/// Copy the R G B channels of `image` (or its Y channel as grey) into the RGB `canvas` with
/// the top-left at (x, y), each pixel blown up to `zoom` × `zoom`; what falls outside the
/// canvas is left out.
pub fn paste(canvas: &mut Image, image: &Image, x: usize, y: usize, zoom: usize) {
    let idx: [usize; 3] = match image.colour_indices() {
        Some((v, true)) => [v[0], v[1], v[2]],
        Some((v, false)) => [v[0]; 3],
        None => [0; 3],
    };
    let z = zoom.max(1);
    for py in 0..image.height {
        for px in 0..image.width {
            let p = image.pixel(px, py);
            let c = [p[idx[0]], p[idx[1]], p[idx[2]]];
            for cy in y + py * z..(y + (py + 1) * z).min(canvas.height) {
                for cx in x + px * z..(x + (px + 1) * z).min(canvas.width) {
                    canvas.pixel_mut(cx, cy)[..3].copy_from_slice(&c);
                }
            }
        }
    }
}

/// Plots side by side, each drawn in its own share of one figure as wide as their widths
/// together and as tall as the tallest.
pub fn row(plots: &[LogLogPlot]) -> Result<Image, ImageError> {
    if plots.is_empty() {
        return Err(ImageError::Invalid("a row of no plots".into()));
    }
    font()?;
    let sizes: Vec<(usize, usize)> = plots.iter().map(LogLogPlot::size_px).collect();
    let (w, h) = (sizes.iter().map(|s| s.0).sum::<usize>(), sizes.iter().map(|s| s.1).max().unwrap_or(120));
    let mut buffer = vec![255u8; w * h * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w as u32, h as u32)).into_drawing_area();
        let mut x = 0;
        for (plot, &(pw, ph)) in plots.iter().zip(&sizes) {
            let area = root.clone().shrink((x as u32, 0), (pw as u32, ph as u32));
            plot.draw_on(&area)?;
            x += pw;
        }
        root.present().map_err(plot_error)?;
    }
    Ok(to_image(w, h, &buffer))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(c: [u8; 3]) -> Rgb {
        srgb8(c[0], c[1], c[2])
    }

    fn is(c: &[f32], want: Rgb) -> bool {
        c.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6)
    }

    /// Whether some pixel within `radius` of (x, y) has colour `c`.
    fn near(img: &Image, x: f64, y: f64, radius: i64, c: Rgb) -> bool {
        let (cx, cy) = (x.floor() as i64, y.floor() as i64);
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let (px, py) = (cx + dx, cy + dy);
                if px >= 0 && py >= 0 && (px as usize) < img.width && (py as usize) < img.height && is(img.pixel(px as usize, py as usize), c) {
                    return true;
                }
            }
        }
        false
    }

    fn dark(img: &Image, xs: std::ops::Range<usize>, ys: std::ops::Range<usize>) -> usize {
        xs.flat_map(|x| ys.clone().map(move |y| (x, y))).filter(|&(x, y)| img.pixel(x, y).iter().all(|v| *v < 0.2)).count()
    }

    #[test]
    fn image_plot_known_line_is_drawn_along_its_path() {
        // y = 3 x^(-1/2), straight on log–log axes
        let pts: Vec<(f64, f64)> = (0..=10).map(|i| 2f64.powi(i)).map(|x| (x, 3.0 / x.sqrt())).collect();
        let red = [214, 39, 40];
        let plot = LogLogPlot::new("RMSE vs spp", "spp", "RMSE").with(Series::new("measured", pts).color(red).marker(Marker::Circle));
        let (img, lay) = plot.render_with_layout().unwrap();
        assert_eq!((img.width, img.height, img.channels.len()), (640, 480, 3));
        assert_eq!(lay.x_decades, (0, 4));
        assert_eq!(lay.y_decades, (-2, 1));
        let red = linear(red);
        // along the line, between and at the points
        for k in 0..=60 {
            let x = 10f64.powf(k as f64 / 60.0 * 3.0103); // 1 … 1024
            let (px, py) = lay.to_pixel(x, 3.0 / x.sqrt()).unwrap();
            assert!(near(&img, px, py, 1, red), "no series colour near ({px:.1}, {py:.1}) for x = {x}");
        }
        // and not on the mirrored line y = 3 x^(+1/2)/32 away from the crossing
        for x in [1.5, 2.0, 200.0, 800.0] {
            let (px, py) = lay.to_pixel(x, 3.0 * x.sqrt() / 32.0).unwrap();
            assert!(!near(&img, px, py, 2, red), "series colour off the line at x = {x}");
        }
        // background white, frame black, the title's dark pixels in the top band, tick
        // labels under the x axis and left of the y axis, the axis titles beyond them
        assert!(is(img.pixel(1, 1), WHITE));
        assert!(is(img.pixel(lay.left as usize, ((lay.top + lay.bottom) / 2.0) as usize), BLACK));
        assert!(is(img.pixel(((lay.left + lay.right) / 2.0) as usize, lay.bottom as usize), BLACK));
        let (l, t, r, b) = (lay.left as usize, lay.top as usize, lay.right as usize, lay.bottom as usize);
        assert!(dark(&img, 0..img.width, 0..t) > 50, "title pixels");
        assert!(dark(&img, l..r, b + 2..b + 26) > 50, "x tick labels");
        assert!(dark(&img, l..r, b + 26..img.height) > 30, "x axis title");
        assert!(dark(&img, 0..l - 2, t..b) > 80, "y tick labels and title");
    }

    #[test]
    fn image_plot_series_get_distinct_colours_and_a_legend() {
        let a: Vec<(f64, f64)> = (1..=8).map(|i| (i as f64 * 10.0, 1.0 / i as f64)).collect();
        let b: Vec<(f64, f64)> = (1..=8).map(|i| (i as f64 * 10.0, 0.1 / i as f64)).collect();
        let plot = LogLogPlot::new("two", "x", "y").with(Series::new("a", a)).with(Series::new("b", b).line(LineStyle::Dashed));
        let (img, lay) = plot.render_with_layout().unwrap();
        let count = |c: Rgb| img.data.chunks_exact(3).filter(|p| is(p, c)).count();
        let (ca, cb) = (count(linear(palette(0))), count(linear(palette(1))));
        assert!(ca > 200 && cb > 100, "pixels of series a {ca}, b {cb}");
        assert_ne!(palette(0), palette(1));
        // the legend (its grey frame) stands in a corner away from the data: not in the
        // upper left, where both series start
        let grey = linear([128, 128, 128]);
        let (mx, my) = (((lay.left + lay.right) / 2.0) as usize, ((lay.top + lay.bottom) / 2.0) as usize);
        let frame = |xs: std::ops::Range<usize>, ys: std::ops::Range<usize>| {
            xs.flat_map(|x| ys.clone().map(move |y| (x, y))).filter(|&(x, y)| is(img.pixel(x, y), grey)).count()
        };
        let (l, t, r, b) = (lay.left as usize, lay.top as usize, lay.right as usize, lay.bottom as usize);
        assert!(frame(l..r, t..b) > 100, "legend frame pixels: {}", frame(l..r, t..b));
        assert_eq!(frame(l..mx, t..my), 0);
    }

    #[test]
    fn image_plot_decade_labels_and_text() {
        assert_eq!(decade_label(-2), "0.01");
        assert_eq!(decade_label(3), "1000");
        assert_eq!(decade_label(-5), "1e-5");
        assert_eq!(as_decade(1000.0), Some(3));
        assert_eq!(as_decade(0.01), Some(-2));
        assert_eq!(as_decade(20.0), None);
        let (w1, h1) = text_size("00", 12.0).unwrap();
        let (w2, _) = text_size("0000", 12.0).unwrap();
        assert!(w1 > 8 && h1 > 6 && w2 > w1 + 8, "{w1}×{h1}, {w2}");
        let s = sheet(60, 20, &[Label { x: 2, y: 2, text: "Ag".into(), size: 14.0, color: [0, 0, 0] }]).unwrap();
        assert!(dark(&s, 0..30, 0..20) > 10);
        assert_eq!(dark(&s, 40..60, 0..20), 0);
        assert!(is(s.pixel(59, 19), WHITE));
    }

    #[test]
    fn image_plot_row_places_plots_side_by_side() {
        let pts = vec![(1.0, 1.0), (100.0, 0.1)];
        let a = LogLogPlot::new("a", "x", "y").size(300, 200).with(Series::new("", pts.clone()));
        let b = LogLogPlot::new("b", "x", "y").size(400, 250).with(Series::new("", pts));
        let img = row(&[a.clone(), b.clone()]).unwrap();
        assert_eq!((img.width, img.height), (700, 250));
        // each panel is the plot drawn alone
        let (one, _) = a.render_with_layout().unwrap();
        for (x, y) in [(150, 100), (20, 180), (290, 10)] {
            assert_eq!(img.pixel(x, y), one.pixel(x, y), "({x}, {y})");
        }
        let (two, _) = b.render_with_layout().unwrap();
        for (x, y) in [(200, 120), (30, 240)] {
            assert_eq!(img.pixel(300 + x, y), two.pixel(x, y), "({x}, {y})");
        }
        assert!(row(&[]).is_err());
    }

    #[test]
    fn image_plot_paste_places_a_zoomed_image() {
        let mut canvas = sheet(9, 5, &[]).unwrap();
        let small = Image::rgb(2, 1, vec![0.25, 0.5, 0.75, 0.1, 0.2, 0.3]).unwrap();
        paste(&mut canvas, &small, 1, 1, 2);
        assert_eq!(canvas.pixel(0, 0), &[1.0; 3]);
        assert_eq!(canvas.pixel(1, 1), &[0.25, 0.5, 0.75]);
        assert_eq!(canvas.pixel(2, 2), &[0.25, 0.5, 0.75]);
        assert_eq!(canvas.pixel(4, 2), &[0.1, 0.2, 0.3]);
        assert_eq!(canvas.pixel(5, 1), &[1.0; 3]);
        assert_eq!(canvas.pixel(1, 3), &[1.0; 3]);
        // a grey image, and one running off the canvas
        paste(&mut canvas, &Image::luminance(1, 1, vec![0.5]).unwrap(), 7, 3, 4);
        assert_eq!(canvas.pixel(8, 4), &[0.5; 3]);
    }
}
