//! Plots with axes and labels (plotters' bitmap backend) and labelled image composites.
//!
//! Text is drawn with plotters' `ab_glyph` renderer and the DejaVu Sans font embedded from the
//! `dejavu` crate, so nothing depends on the system's fonts and the pictures are the same on
//! every machine.

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::sync::Once;

static FONT: Once = Once::new();

/// Register the embedded font under plotters' "sans-serif" family (once per process).
pub fn ensure_font() {
    FONT.call_once(|| {
        let _ = register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
        let _ = register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// One curve of a plot.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    /// Line width in pixels; 0 draws no line.
    pub width: u32,
    /// Radius of a dot at every point; 0 draws none.
    pub dots: u32,
    /// Dashed line.
    pub dashed: bool,
}

impl Series {
    pub fn line(label: &str, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.to_string(),
            points,
            color,
            width: 2,
            dots: 0,
            dashed: false,
        }
    }
    pub fn dots(label: &str, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.to_string(),
            points,
            color,
            width: 0,
            dots: 4,
            dashed: false,
        }
    }
    pub fn with_dots(mut self, r: u32) -> Self {
        self.dots = r;
        self
    }
    pub fn with_width(mut self, w: u32) -> Self {
        self.width = w;
        self
    }
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// One panel: title, axis labels, ranges, curves and vertical marker lines.
#[derive(Clone, Debug)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub series: Vec<Series>,
    /// Vertical lines at these x (e.g. where a sequence repeats).
    pub vlines: Vec<f64>,
    /// Horizontal lines at these y.
    pub hlines: Vec<f64>,
    /// Draw the marker lines solid (lattice lines) instead of dashed.
    pub solid_lines: bool,
    /// Text labels at data coordinates.
    pub texts: Vec<(f64, f64, String)>,
    pub legend: bool,
}

impl Panel {
    pub fn new(title: &str, x_label: &str, y_label: &str, x: (f64, f64), y: (f64, f64)) -> Self {
        Panel {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x,
            y,
            series: Vec::new(),
            vlines: Vec::new(),
            hlines: Vec::new(),
            solid_lines: false,
            texts: Vec::new(),
            legend: false,
        }
    }
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }
}

/// Distinct colours for curves.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("plot: {e:?}")
}

/// Draw panels stacked in `rows` x `cols` into a `w` x `h` RGB image (row-major, 3 bytes a
/// pixel).
pub fn draw(panels: &[Panel], rows: usize, cols: usize, w: u32, h: u32) -> Result<Vec<u8>, String> {
    ensure_font();
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let areas = root.split_evenly((rows, cols));
        let scale = (h as f64 / rows as f64 / 300.0).clamp(0.6, 1.6);
        let fs = |s: f64| (s * scale).round() as i32;
        for (p, area) in panels.iter().zip(areas.iter()) {
            let mut chart = ChartBuilder::on(area)
                .caption(&p.title, ("sans-serif", fs(17.0)))
                .margin(fs(8.0))
                .x_label_area_size(fs(38.0))
                .y_label_area_size(fs(52.0))
                .build_cartesian_2d(p.x.0..p.x.1, p.y.0..p.y.1)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(p.x_label.as_str())
                .y_desc(p.y_label.as_str())
                .label_style(("sans-serif", fs(12.0)))
                .axis_desc_style(("sans-serif", fs(13.0)))
                .light_line_style(RGBColor(235, 235, 235))
                .bold_line_style(RGBColor(210, 210, 210))
                .draw()
                .map_err(err)?;
            let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
            for &x in &p.vlines {
                lines.push(vec![(x, p.y.0), (x, p.y.1)]);
            }
            for &y in &p.hlines {
                lines.push(vec![(p.x.0, y), (p.x.1, y)]);
            }
            for l in lines {
                if p.solid_lines {
                    chart
                        .draw_series(LineSeries::new(l, RGBColor(60, 90, 160).stroke_width(1)))
                        .map_err(err)?;
                } else {
                    chart
                        .draw_series(DashedLineSeries::new(
                            l,
                            6,
                            4,
                            RGBColor(120, 120, 120).stroke_width(1),
                        ))
                        .map_err(err)?;
                }
            }
            for (x, y, t) in &p.texts {
                chart
                    .draw_series(std::iter::once(Text::new(
                        t.clone(),
                        (*x, *y),
                        ("sans-serif", fs(12.0))
                            .into_font()
                            .color(&RGBColor(30, 50, 120)),
                    )))
                    .map_err(err)?;
            }
            for s in &p.series {
                let c = s.color;
                if s.width > 0 {
                    let style = c.stroke_width(s.width);
                    let anno = if s.dashed {
                        chart
                            .draw_series(DashedLineSeries::new(s.points.clone(), 8, 5, style))
                            .map_err(err)?
                    } else {
                        chart
                            .draw_series(LineSeries::new(s.points.clone(), style))
                            .map_err(err)?
                    };
                    if !s.label.is_empty() {
                        anno.label(s.label.as_str()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
                        });
                    }
                }
                if s.dots > 0 {
                    let r = s.dots;
                    let anno = chart
                        .draw_series(s.points.iter().map(|&pt| Circle::new(pt, r, c.filled())))
                        .map_err(err)?;
                    if s.width == 0 && !s.label.is_empty() {
                        anno.label(s.label.as_str())
                            .legend(move |(x, y)| Circle::new((x + 9, y), r, c.filled()));
                    }
                }
            }
            if p.legend {
                chart
                    .configure_series_labels()
                    .label_font(("sans-serif", fs(12.0)))
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(160, 160, 160))
                    .position(SeriesLabelPosition::UpperRight)
                    .draw()
                    .map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    Ok(buf)
}

/// An RGB canvas for composing images with labels.
pub struct Canvas {
    pub w: usize,
    pub h: usize,
    pub px: Vec<u8>,
}

impl Canvas {
    pub fn new(w: usize, h: usize, bg: [u8; 3]) -> Self {
        let mut px = Vec::with_capacity(w * h * 3);
        for _ in 0..w * h {
            px.extend_from_slice(&bg);
        }
        Canvas { w, h, px }
    }

    /// Copy an image with its top-left corner at (x, y), clipped.
    pub fn blit(&mut self, x: usize, y: usize, iw: usize, ih: usize, img: &[[u8; 3]]) {
        for r in 0..ih {
            let ty = y + r;
            if ty >= self.h {
                break;
            }
            for c in 0..iw {
                let tx = x + c;
                if tx >= self.w {
                    break;
                }
                let o = (ty * self.w + tx) * 3;
                self.px[o..o + 3].copy_from_slice(&img[r * iw + c]);
            }
        }
    }

    /// Draw text with its top-left corner at (x, y).
    pub fn text(
        &mut self,
        x: i32,
        y: i32,
        text: &str,
        size: f64,
        color: RGBColor,
    ) -> Result<(), String> {
        ensure_font();
        let root = BitMapBackend::with_buffer(&mut self.px, (self.w as u32, self.h as u32))
            .into_drawing_area();
        root.draw(&Text::new(
            text.to_string(),
            (x, y),
            ("sans-serif", size).into_font().color(&color),
        ))
        .map_err(err)?;
        root.present().map_err(err)?;
        Ok(())
    }

    /// Draw text centred horizontally on `cx`.
    pub fn text_centred(
        &mut self,
        cx: i32,
        y: i32,
        text: &str,
        size: f64,
        color: RGBColor,
    ) -> Result<(), String> {
        ensure_font();
        let font = ("sans-serif", size).into_font();
        let (tw, _) = font.box_size(text).map_err(err)?;
        self.text(cx - tw as i32 / 2, y, text, size, color)
    }

    pub fn pixels(&self) -> Vec<[u8; 3]> {
        self.px
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect()
    }
}

/// Flat RGB bytes to pixels.
pub fn to_pixels(flat: &[u8]) -> Vec<[u8; 3]> {
    flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}
