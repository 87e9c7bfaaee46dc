//! The paper's figures as PNG files, drawn with `plotters` into memory and encoded with `png`.
//!
//! - Fig. 3a: success against normalized set size, conformal methods and Simple Set as curves
//!   over alpha (alpha = 1, where most rules form empty sets, as an open circle apart from the
//!   curve), the set baselines as points;
//! - Fig. 3b: success against help rate, the same curves, every baseline as a point;
//! - coverage against 1 - alpha for the conformal methods, with the guarantee's band
//!   [1 - alpha, 1 - alpha + 1/(n + 1)];
//! - coverage per setting against 1 - alpha, each method calibrated by detail beside the same
//!   method calibrated on every pair pooled;
//! - Fig. 4: a floor map with the intended room and two methods' sets highlighted.
//!
//! Text is drawn with DejaVu Sans embedded from the `dejavu` crate through plotters' ab_glyph
//! backend, so no system font (and no fontconfig) is needed on the machine.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::ExperimentError;
use crate::contender::Contender;
use crate::journal::write_atomic;
use crate::report::{AVERAGE, CurveRow};

/// Width and height of a chart figure, pixels.
pub const FIGURE_PX: (u32, u32) = (800, 600);

const FONT: &str = "sans-serif";

fn register_fonts() -> Result<(), ExperimentError> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .and_then(|()| {
                plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            })
            .map_err(|_| "the embedded DejaVu Sans font could not be parsed".to_string())
    })
    .clone()
    .map_err(ExperimentError::Figure)
}

fn fig_err<E: std::error::Error + Send + Sync + 'static>(e: E) -> ExperimentError {
    ExperimentError::Plot(Box::new(e))
}

/// Draws into an RGB buffer of `size` with `draw`, then writes the PNG atomically to `path`.
fn render_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(
        &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    ) -> Result<(), ExperimentError>,
) -> Result<(), ExperimentError> {
    register_fonts()?;
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(fig_err)?;
        draw(&root)?;
        root.present().map_err(fig_err)?;
    }
    let png = sim::RgbImage {
        width: size.0,
        height: size.1,
        pixels: buf,
    }
    .to_png()
    .map_err(fig_err)?;
    write_atomic(path, &png)
}

/// A contender's colour in the figures.
fn colour(method: Contender) -> RGBColor {
    let [r, g, b] = method.colour();
    RGBColor(r, g, b)
}

/// A point of a chart, (x, y).
type Point = (f64, f64);

/// A swept method's points as drawn: the curve, joined in alpha's order (so that a method whose
/// x is not monotone in alpha, with empty sets at large alpha, is not zig-zagged), and apart
/// from it the points at alpha = 1, drawn as open circles. At alpha = 1 no coverage is asked
/// for, and most rules form empty sets there (Simple Set's set jumps from the top room at
/// alpha = 0.99 to no room): a line to that point would show operating points that do not
/// exist.
fn swept_curve(rows: &[&CurveRow], x_of: fn(&CurveRow) -> f64) -> (Vec<Point>, Vec<Point>) {
    let mut rows = rows.to_vec();
    rows.sort_by(|a, b| {
        let (a, b) = (a.alpha.unwrap_or(0.0), b.alpha.unwrap_or(0.0));
        a.total_cmp(&b)
    });
    let (ends, line): (Vec<&CurveRow>, Vec<&CurveRow>) = rows
        .into_iter()
        .partition(|r| r.alpha.is_some_and(|a| a >= 1.0));
    let point = |r: &CurveRow| (x_of(r), r.success);
    (
        line.into_iter().map(point).collect(),
        ends.into_iter().map(point).collect(),
    )
}

/// Methods with rows in the `average` setting, in first-appearance order.
fn methods_of(curves: &[CurveRow]) -> Vec<Contender> {
    let mut out: Vec<Contender> = Vec::new();
    for r in curves.iter().filter(|r| r.setting == AVERAGE) {
        if !out.contains(&r.method) {
            out.push(r.method);
        }
    }
    out
}

/// A chart's coordinates: x in [0, 1], y in [0, 1.02].
type UnitChart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A chart over the unit square (y up to 1.02, so that 1 is not on the frame) with its caption,
/// mesh and axis descriptions, as every chart figure has.
fn unit_chart<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
) -> Result<UnitChart<'a, 'b>, ExperimentError> {
    let mut chart = ChartBuilder::on(root)
        .caption(title, (FONT, 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(60)
        .build_cartesian_2d(0f64..1f64, 0f64..1.02f64)
        .map_err(fig_err)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()
        .map_err(fig_err)?;
    Ok(chart)
}

/// Draws the legend of `chart` at `position`.
fn draw_legend<'a, 'b: 'a>(
    chart: &mut UnitChart<'a, 'b>,
    position: SeriesLabelPosition,
) -> Result<(), ExperimentError> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(fig_err)
}

/// The legend key of a line series: a short stroke of `colour`, `width` pixels wide.
fn line_key(colour: RGBColor, width: u32) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
}

/// Draws one success-against-x chart; with `bound`, the line success = No Help's success + x
/// (dashed), which no method whose question ends in the right room can cross.
#[allow(clippy::too_many_arguments)]
fn success_chart(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    x_of: fn(&CurveRow) -> f64,
    points_for: &[Contender],
    curves: &[CurveRow],
    bound: bool,
) -> Result<(), ExperimentError> {
    let methods = methods_of(curves);
    let no_help = curves
        .iter()
        .find(|r| r.setting == AVERAGE && r.method == Contender::NoHelp)
        .map(|r| r.success);
    render_png(path, FIGURE_PX, |root| {
        let mut chart = unit_chart(root, title, x_desc, y_desc)?;
        if let (true, Some(s0)) = (bound, no_help) {
            // Dashes: short segments along (h, s0 + h) up to success 1.
            let grey = RGBColor(110, 110, 110);
            let end = (1.0 - s0).max(0.0);
            let dashes = (0..50).map(move |i| {
                let a = end * f64::from(i) / 50.0;
                let b = a + 0.6 * end / 50.0;
                PathElement::new(vec![(a, s0 + a), (b, s0 + b)], grey.stroke_width(2))
            });
            chart
                .draw_series(dashes)
                .map_err(fig_err)?
                .label("bound: No Help + help rate")
                .legend(line_key(grey, 2));
        }
        for &m in &methods {
            let rows: Vec<&CurveRow> = curves
                .iter()
                .filter(|r| r.setting == AVERAGE && r.method == m)
                .collect();
            let c = colour(m);
            let name = m.legend();
            if m.swept() {
                let (line, ends) = swept_curve(&rows, x_of);
                let style = if m == Contender::SimpleSet {
                    c.stroke_width(2)
                } else {
                    c.stroke_width(3)
                };
                chart
                    .draw_series(LineSeries::new(line, style))
                    .map_err(fig_err)?
                    .label(name)
                    .legend(line_key(c, 3));
                chart
                    .draw_series(
                        ends.into_iter()
                            .map(|p| Circle::new(p, 5, c.stroke_width(2))),
                    )
                    .map_err(fig_err)?;
            } else if points_for.contains(&m) {
                let pts: Vec<Point> = rows.iter().map(|r| (x_of(r), r.success)).collect();
                chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, 7, c.filled())))
                    .map_err(fig_err)?
                    .label(name)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 6, c.filled()));
            }
        }
        // Above the bound, the upper left of Fig. 3b is empty by construction.
        let corner = if bound {
            SeriesLabelPosition::UpperLeft
        } else {
            SeriesLabelPosition::LowerRight
        };
        draw_legend(&mut chart, corner)
    })
}

/// Fig. 3a: success against normalized set size (average over the settings). No Help and
/// Binary Set give no set and are not drawn, as in the paper.
pub fn fig3a(path: &Path, curves: &[CurveRow]) -> Result<(), ExperimentError> {
    success_chart(
        path,
        "Success vs. normalized prediction set size",
        "Normalized prediction set size",
        "Success rate",
        |r| r.normalized_set_size,
        &[Contender::TopK, Contender::PromptSet],
        curves,
        false,
    )
}

/// Fig. 3b: success against help rate (average over the settings), with the bound
/// success <= No Help's success + help rate.
pub fn fig3b(path: &Path, curves: &[CurveRow]) -> Result<(), ExperimentError> {
    success_chart(
        path,
        "Success vs. human help rate",
        "Human help rate",
        "Success rate",
        |r| r.help_rate,
        &[
            Contender::NoHelp,
            Contender::TopK,
            Contender::PromptSet,
            Contender::BinarySet,
        ],
        curves,
        true,
    )
}

/// Fig. 3a with the person and the chair in the loop: task success (the chair reached the
/// intended room after the whole dialogue) against the first set's normalized size. `curves`
/// are [`crate::embodied::EmbodiedRow::as_task_curve`] rows.
pub fn fig3a_embodied(path: &Path, curves: &[CurveRow]) -> Result<(), ExperimentError> {
    success_chart(
        path,
        "Task success (person and chair in the loop) vs. set size",
        "Normalized prediction set size",
        "Task success rate",
        |r| r.normalized_set_size,
        &[Contender::TopK],
        curves,
        false,
    )
}

/// Fig. 3b with the person and the chair in the loop: task success against help rate, with
/// the bound task success <= No Help's task success + help rate (a question turns at most one
/// failure into a success).
pub fn fig3b_embodied(path: &Path, curves: &[CurveRow]) -> Result<(), ExperimentError> {
    success_chart(
        path,
        "Task success (person and chair in the loop) vs. help rate",
        "Human help rate",
        "Task success rate",
        |r| r.help_rate,
        &[Contender::NoHelp, Contender::TopK],
        curves,
        true,
    )
}

/// Coverage against 1 - alpha for the conformal methods (average over the settings), with the
/// band of the guarantee for `n` calibration pairs. For `ask-when-unsure`, whose guarantee is on
/// the unassisted error rather than on coverage, the line is 1 - its unassisted error, which
/// the guarantee keeps at or above 1 - alpha.
pub fn coverage_figure(path: &Path, curves: &[CurveRow], n: usize) -> Result<(), ExperimentError> {
    let methods: Vec<Contender> = methods_of(curves)
        .into_iter()
        .filter(|m| m.is_conformal())
        .collect();
    render_png(path, FIGURE_PX, |root| {
        let mut chart = unit_chart(
            root,
            "Coverage vs. 1 - alpha",
            "1 - alpha",
            "Empirical coverage",
        )?;
        let bound = 1.0 / (n as f64 + 1.0);
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, 0.0), (1.0, 1.0)],
                grey.stroke_width(2),
            ))
            .map_err(fig_err)?
            .label("1 - alpha (lower bound)")
            .legend(line_key(grey, 2));
        let light = RGBColor(200, 200, 200);
        chart
            .draw_series(LineSeries::new(
                vec![(0.0, bound), ((1.0 - bound).max(0.0), 1.0)],
                light.stroke_width(2),
            ))
            .map_err(fig_err)?
            .label(format!("1 - alpha + 1/(n+1), n = {n}"))
            .legend(line_key(light, 2));
        for &m in &methods {
            let risk = m.controls_unassisted_error();
            let mut pts: Vec<(f64, f64)> = curves
                .iter()
                .filter(|r| r.setting == AVERAGE && r.method == m)
                .filter_map(|r| {
                    let y = if risk {
                        1.0 - r.unassisted_error
                    } else {
                        r.coverage
                    };
                    r.alpha.map(|a| (1.0 - a, y))
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let c = colour(m);
            let name = if risk {
                format!("{}: 1 - unassisted error", m.legend())
            } else {
                m.legend().to_string()
            };
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(3)))
                .map_err(fig_err)?
                .label(name)
                .legend(line_key(c, 3));
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)
    })
}

/// One room of a floor map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapRoom {
    /// The footprint, world metres (x, y).
    pub polygon: Vec<[f64; 2]>,
    /// A short label drawn at its centre (the room type's code or name).
    pub label: String,
}

/// One panel of Fig. 4: a method's set on the floor.
#[derive(Debug, Clone, PartialEq)]
pub struct MapPanel {
    /// The panel's title (the method and its set size).
    pub title: String,
    /// The rooms in the set (positions in the floor's rooms).
    pub set: Vec<usize>,
    /// The fill colour of the set, RGB.
    pub colour: [u8; 3],
}

/// A qualitative case: a floor, the intended room and the sets of several methods.
#[derive(Debug, Clone, PartialEq)]
pub struct QualitativeCase {
    /// The heading (floor and instruction).
    pub heading: String,
    /// The rooms.
    pub rooms: Vec<MapRoom>,
    /// The intended room (position).
    pub intended: usize,
    /// One panel per method.
    pub panels: Vec<MapPanel>,
}

fn centroid(poly: &[[f64; 2]]) -> (f64, f64) {
    let n = poly.len().max(1) as f64;
    let (sx, sy) = poly
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p[0], y + p[1]));
    (sx / n, sy / n)
}

/// The key of a map's room labels: each distinct label that is a Matterport3D region code, with
/// the room type's name, in alphabetical order of the codes (`z` before `Z`). Labels that are
/// not codes explain themselves.
fn label_key(rooms: &[MapRoom]) -> Vec<(String, &'static str)> {
    let codes: std::collections::BTreeSet<&str> = rooms.iter().map(|r| r.label.as_str()).collect();
    let mut key: Vec<(String, &'static str)> = codes
        .into_iter()
        .filter_map(|c| {
            scenes::taxonomy::RegionLabel::from_code(c).map(|l| (c.to_owned(), l.name()))
        })
        .collect();
    key.sort_by_key(|(c, _)| (c.to_lowercase(), c.chars().any(char::is_uppercase)));
    key
}

/// Width of one entry of the label key, and height of one of its rows, pixels.
const KEY_ENTRY_PX: (u32, u32) = (270, 22);

/// Fig. 4: the floor map once per panel, side by side; the intended room is outlined in green,
/// each panel's set is filled with its colour. A key under the maps names the room codes.
pub fn qualitative_figure(path: &Path, case: &QualitativeCase) -> Result<(), ExperimentError> {
    let panels = case.panels.len().max(1) as u32;
    let key = label_key(&case.rooms);
    let width = 560 * panels;
    let key_columns = ((width - 24) / KEY_ENTRY_PX.0).max(1);
    let key_rows = (key.len() as u32).div_ceil(key_columns);
    let key_px = if key.is_empty() {
        0
    } else {
        36 + key_rows * KEY_ENTRY_PX.1
    };
    let size = (width, 620 + key_px);
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in case.rooms.iter().flat_map(|r| &r.polygon) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if lo[0] > hi[0] {
        return Err(ExperimentError::Figure(
            "the floor has no room footprints".into(),
        ));
    }
    // A square extent keeps the map's proportions.
    let side = (hi[0] - lo[0]).max(hi[1] - lo[1]) + 1.0;
    let cx = 0.5 * (lo[0] + hi[0]);
    let cy = 0.5 * (lo[1] + hi[1]);
    let xr = (cx - side / 2.0)..(cx + side / 2.0);
    let yr = (cy - side / 2.0)..(cy + side / 2.0);
    render_png(path, size, |root| {
        let (top, rest) = root.split_vertically(50);
        top.draw_text(&case.heading, &(FONT, 18).into_text_style(&top), (12, 14))
            .map_err(fig_err)?;
        let (body, bottom) = rest.split_vertically(570);
        if !key.is_empty() {
            let bold = (FONT, 15)
                .into_font()
                .style(FontStyle::Bold)
                .into_text_style(&bottom);
            let plain = (FONT, 15).into_text_style(&bottom);
            bottom
                .draw_text("Room codes", &bold, (12, 8))
                .map_err(fig_err)?;
            for (i, (code, name)) in key.iter().enumerate() {
                let i = i as u32;
                let x = (12 + (i % key_columns) * KEY_ENTRY_PX.0) as i32;
                let y = (32 + (i / key_columns) * KEY_ENTRY_PX.1) as i32;
                bottom.draw_text(code, &bold, (x, y)).map_err(fig_err)?;
                bottom
                    .draw_text(name, &plain, (x + 22, y))
                    .map_err(fig_err)?;
            }
        }
        let areas = body.split_evenly((1, panels as usize));
        for (area, panel) in areas.iter().zip(&case.panels) {
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, (FONT, 18))
                .margin(10)
                .build_cartesian_2d(xr.clone(), yr.clone())
                .map_err(fig_err)?;
            let fill = RGBColor(panel.colour[0], panel.colour[1], panel.colour[2]);
            for (i, room) in case.rooms.iter().enumerate() {
                let pts: Vec<(f64, f64)> = room.polygon.iter().map(|p| (p[0], p[1])).collect();
                let face = if panel.set.contains(&i) {
                    fill.mix(0.75).filled()
                } else {
                    RGBColor(238, 238, 238).filled()
                };
                chart
                    .draw_series(std::iter::once(Polygon::new(pts.clone(), face)))
                    .map_err(fig_err)?;
                let mut ring = pts.clone();
                if let Some(&first) = pts.first() {
                    ring.push(first);
                }
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        ring,
                        RGBColor(90, 90, 90).stroke_width(1),
                    )))
                    .map_err(fig_err)?;
            }
            if let Some(room) = case.rooms.get(case.intended) {
                let mut ring: Vec<(f64, f64)> = room.polygon.iter().map(|p| (p[0], p[1])).collect();
                if let Some(&first) = ring.first() {
                    ring.push(first);
                }
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        ring,
                        RGBColor(0, 150, 0).stroke_width(5),
                    )))
                    .map_err(fig_err)?;
            }
            for room in &case.rooms {
                let (x, y) = centroid(&room.polygon);
                chart
                    .draw_series(std::iter::once(Text::new(
                        room.label.clone(),
                        (x, y),
                        (FONT, 12).into_font().color(&BLACK),
                    )))
                    .map_err(fig_err)?;
            }
        }
        Ok(())
    })
}

/// A label drawn on a rendered floor map, centred on a pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct MapLabel {
    /// The pixel (column, row) the label is centred on.
    pub at_px: (i32, i32),
    /// The text, one or more lines ("4\nbedroom").
    pub text: String,
}

/// A rendered floor map with `labels` written on it (dark text on a light box, so that it
/// reads on any floor finish), for a person looking for a room.
///
/// # Errors
///
/// [`ExperimentError::Figure`] when the font cannot be loaded, [`ExperimentError::Plot`] when
/// drawing fails.
pub fn label_map(
    map: &sim::RgbImage,
    labels: &[MapLabel],
) -> Result<sim::RgbImage, ExperimentError> {
    register_fonts()?;
    let size = (map.width, map.height);
    let mut pixels = map.pixels.clone();
    {
        let root = BitMapBackend::with_buffer(&mut pixels, size).into_drawing_area();
        let px = (f64::from(map.width.max(map.height)) / 70.0).clamp(10.0, 28.0);
        let style = TextStyle::from((FONT, px).into_font()).color(&BLACK).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Center,
            ),
        );
        for l in labels {
            // One line above the other ("4" over "bedroom"), so that labels of small rooms
            // side by side do not run into each other.
            let lines: Vec<&str> = l.text.lines().collect();
            let mut w = 0;
            let mut line_h = 0;
            for line in &lines {
                let (lw, lh) = root.estimate_text_size(line, &style).map_err(fig_err)?;
                w = w.max(lw as i32);
                line_h = line_h.max(lh as i32);
            }
            let n = lines.len() as i32;
            let (x, y) = l.at_px;
            let (half_w, half_h) = (w / 2 + 3, n * line_h / 2 + 2);
            root.draw(&Rectangle::new(
                [(x - half_w, y - half_h), (x + half_w, y + half_h)],
                RGBColor(255, 255, 235).mix(0.85).filled(),
            ))
            .map_err(fig_err)?;
            for (i, line) in lines.iter().enumerate() {
                let row = y - (n - 1) * line_h / 2 + i as i32 * line_h;
                root.draw_text(line, &style, (x, row)).map_err(fig_err)?;
            }
        }
        root.present().map_err(fig_err)?;
    }
    Ok(sim::RgbImage {
        width: map.width,
        height: map.height,
        pixels,
    })
}

/// Size of the per-setting coverage figure: a panel of 500 x 420 pixels per setting and per
/// pair of methods, under a heading.
const BY_SETTING_PANEL_PX: (u32, u32) = (500, 420);

/// Coverage per setting against 1 - alpha: one row of panels per method calibrated by detail in
/// `curves`, one panel per setting (in the curves' order), each with the method calibrated by
/// detail (thick) and the same method calibrated on every pair pooled (thin), over 1 - alpha in
/// [0.5, 1]. For ask-when-unsure the line is 1 - its unassisted error, which its guarantee keeps
/// at or above 1 - alpha. Each panel writes both figures at the experiment's `alpha`, where a
/// dotted line marks 1 - alpha.
pub fn coverage_by_setting_figure(
    path: &Path,
    curves: &[CurveRow],
    alpha: f64,
) -> Result<(), ExperimentError> {
    let pairs: Vec<(Contender, Contender)> = methods_of(curves)
        .into_iter()
        .filter(|m| m.by_detail())
        .map(|m| (m.pooled(), m))
        .collect();
    let mut settings: Vec<&str> = Vec::new();
    for r in curves.iter().filter(|r| r.setting != AVERAGE) {
        if !settings.contains(&r.setting.as_str()) {
            settings.push(&r.setting);
        }
    }
    if pairs.is_empty() || settings.is_empty() {
        return Err(ExperimentError::Figure(
            "no method calibrated by detail in the curves".into(),
        ));
    }
    let size = (
        BY_SETTING_PANEL_PX.0 * settings.len() as u32,
        BY_SETTING_PANEL_PX.1 * pairs.len() as u32 + 40,
    );
    // A method's line in one setting: (1 - alpha, coverage or 1 - unassisted error).
    let line = |m: Contender, setting: &str| -> Vec<(f64, f64)> {
        let mut pts: Vec<(f64, f64)> = curves
            .iter()
            .filter(|r| r.method == m && r.setting == setting)
            .filter_map(|r| {
                let y = if m.controls_unassisted_error() {
                    1.0 - r.unassisted_error
                } else {
                    r.coverage
                };
                r.alpha.map(|a| (1.0 - a, y))
            })
            .filter(|(x, _)| *x >= 0.5)
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        pts
    };
    let at_alpha = |pts: &[(f64, f64)]| {
        pts.iter()
            .find(|(x, _)| (x - (1.0 - alpha)).abs() < 1e-9)
            .map(|p| p.1)
    };
    render_png(path, size, |root| {
        let (top, body) = root.split_vertically(40);
        top.draw_text(
            "Coverage per setting (the agent is not told it): calibrated by detail vs. pooled",
            &(FONT, 20).into_text_style(&top),
            (12, 10),
        )
        .map_err(fig_err)?;
        let areas = body.split_evenly((pairs.len(), settings.len()));
        for (k, area) in areas.iter().enumerate() {
            let (pooled, by) = pairs[k / settings.len()];
            let setting = settings[k % settings.len()];
            let what = if by.controls_unassisted_error() {
                "1 - unassisted error"
            } else {
                "coverage"
            };
            let mut chart = ChartBuilder::on(area)
                .caption(format!("{}: {setting}", by.pooled().label()), (FONT, 17))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(48)
                .build_cartesian_2d(0.5f64..1f64, 0.5f64..1.01f64)
                .map_err(fig_err)?;
            chart
                .configure_mesh()
                .x_desc("1 - alpha")
                .y_desc(what)
                .label_style((FONT, 13))
                .axis_desc_style((FONT, 14))
                .draw()
                .map_err(fig_err)?;
            let grey = RGBColor(150, 150, 150);
            chart
                .draw_series(LineSeries::new(
                    vec![(0.5, 0.5), (1.0, 1.0)],
                    grey.stroke_width(2),
                ))
                .map_err(fig_err)?
                .label("1 - alpha")
                .legend(line_key(grey, 2));
            let x0 = 1.0 - alpha;
            let dots = (0..25).map(move |i| {
                let y = 0.5 + 0.51 * f64::from(i) / 25.0;
                PathElement::new(vec![(x0, y), (x0, y + 0.008)], grey.stroke_width(1))
            });
            chart.draw_series(dots).map_err(fig_err)?;
            let mut figures = vec![format!("at alpha {alpha}:")];
            for (m, width) in [(pooled, 2), (by, 4)] {
                let pts = line(m, setting);
                if let Some(y) = at_alpha(&pts) {
                    let name = if m.by_detail() { "by detail" } else { "pooled" };
                    figures.push(format!("{name} {:.1}%", 100.0 * y));
                }
                let c = colour(m);
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(width)))
                    .map_err(fig_err)?
                    .label(m.legend())
                    .legend(line_key(c, width));
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
            // The lower right of a panel is empty: every line runs near the diagonal.
            let style = (FONT, 15).into_text_style(area);
            let (w, h) = area.dim_in_pixel();
            for (i, text) in figures.iter().enumerate() {
                let y = h as i32 - 130 + 20 * i as i32;
                area.draw_text(text, &style, (w as i32 - 170, y))
                    .map_err(fig_err)?;
            }
        }
        Ok(())
    })
}

/// The histogram's last bin, in cm: drives that kept this much or more share it.
const CLEARANCE_TOP_CM: usize = 30;

/// Counts of least clearances (metres) in the histogram's bins: bin 0 below 0 (a contact), bin
/// k in 1..=30 from k - 1 to k cm, bin 31 from 30 cm; a clearance that is not finite (a drive
/// with no trace) is left out.
fn clearance_bins(least_m: &[f64]) -> Vec<usize> {
    let mut bins = vec![0usize; CLEARANCE_TOP_CM + 2];
    for &c in least_m.iter().filter(|c| c.is_finite()) {
        let b = if c < 0.0 {
            0
        } else {
            ((c * 100.0).floor() as usize + 1).min(CLEARANCE_TOP_CM + 1)
        };
        bins[b] += 1;
    }
    bins
}

/// The least footprint clearance of each drive, as a histogram in 1 cm bins from 0 to 30 cm
/// (a last bin holds the drives that kept more, a first one those that touched), with the
/// guard's floor (2 cm) and margin (3 cm) marked: written to `path` by the contact survey
/// (`experiment/examples/drive_contacts.rs`).
pub fn clearance_histogram(path: &Path, least_m: &[f64]) -> Result<(), ExperimentError> {
    let bins = clearance_bins(least_m);
    let n = least_m.len().max(1) as f64;
    let share: Vec<f64> = bins.iter().map(|&k| 100.0 * k as f64 / n).collect();
    let y_top = share.iter().copied().fold(1.0, f64::max) * 1.15;
    let x = |b: usize| b as f64 - 1.0;
    render_png(path, (960, 540), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!(
                    "Least footprint clearance along each drive ({} drives)",
                    least_m.len()
                ),
                (FONT, 22),
            )
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(60)
            .build_cartesian_2d(-1f64..(CLEARANCE_TOP_CM as f64 + 1.0), 0f64..y_top)
            .map_err(fig_err)?;
        chart
            .configure_mesh()
            .x_desc("least clearance, cm (left of 0: touched; right of 30: 30 cm or more)")
            .y_desc("share of drives, %")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()
            .map_err(fig_err)?;
        let blue = RGBColor(31, 119, 180);
        chart
            .draw_series(share.iter().enumerate().map(|(b, &s)| {
                let colour = if b == 0 { RED } else { blue };
                Rectangle::new([(x(b) + 0.08, 0.0), (x(b) + 0.92, s)], colour.filled())
            }))
            .map_err(fig_err)?;
        for (cm, label, colour) in [
            (2.0, "guard floor 2 cm", RGBColor(214, 39, 40)),
            (3.0, "margin 3 cm", RGBColor(44, 160, 44)),
        ] {
            chart
                .draw_series(LineSeries::new(
                    [(cm, 0.0), (cm, y_top)],
                    colour.stroke_width(2),
                ))
                .map_err(fig_err)?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(method: Contender, alpha: Option<f64>, s: f64, h: f64, n: f64) -> CurveRow {
        CurveRow {
            method,
            setting: AVERAGE.into(),
            alpha,
            success: s,
            help_rate: h,
            avg_set_size: n * 20.0,
            normalized_set_size: n,
            coverage: s,
            empty_rate: 0.0,
            unassisted_error: 0.0,
        }
    }

    #[test]
    fn a_swept_curve_joins_its_points_in_alpha_order_and_leaves_alpha_one_apart() {
        // Simple Set's shape: the set shrinks with alpha to the top room, then at alpha = 1
        // empties (help 1, success 0).
        let rows = [
            curve(Contender::SimpleSet, Some(0.99), 0.27, 0.0, 0.02),
            curve(Contender::SimpleSet, Some(1.0), 0.0, 1.0, 0.0),
            curve(Contender::SimpleSet, Some(0.0), 1.0, 1.0, 1.0),
            curve(Contender::SimpleSet, Some(0.5), 0.6, 0.5, 0.1),
        ];
        let refs: Vec<&CurveRow> = rows.iter().collect();
        let (line, ends) = swept_curve(&refs, |r| r.help_rate);
        assert_eq!(line, vec![(1.0, 1.0), (0.5, 0.6), (0.0, 0.27)]);
        assert_eq!(ends, vec![(1.0, 0.0)]);
    }

    fn png_size(bytes: &[u8]) -> (u32, u32) {
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let reader = dec.read_info().expect("a PNG");
        let info = reader.info();
        (info.width, info.height)
    }

    #[test]
    fn figures_are_pngs_with_ink() {
        let dir = tempfile::tempdir().unwrap();
        let mut curves = Vec::new();
        for i in 0..=10 {
            let a = f64::from(i) / 10.0;
            curves.push(curve(
                Contender::Lac,
                Some(a),
                1.0 - 0.8 * a,
                1.0 - a,
                0.5 * (1.0 - a),
            ));
            curves.push(curve(
                Contender::SimpleSet,
                Some(a),
                0.9 - 0.8 * a,
                0.9 - a * 0.9,
                0.4 * (1.0 - a),
            ));
        }
        curves.push(curve(Contender::NoHelp, None, 0.12, 0.0, 0.05));
        curves.push(curve(Contender::TopK, None, 0.3, 1.0, 0.1));
        for (name, f) in [
            (
                "a.png",
                fig3a as fn(&Path, &[CurveRow]) -> Result<(), ExperimentError>,
            ),
            ("b.png", fig3b),
        ] {
            let p = dir.path().join(name);
            f(&p, &curves).unwrap();
            let bytes = std::fs::read(&p).unwrap();
            assert_eq!(png_size(&bytes), FIGURE_PX);
        }
        let p = dir.path().join("c.png");
        coverage_figure(&p, &curves, 100).unwrap();
        // Same input, same bytes.
        let first = std::fs::read(&p).unwrap();
        coverage_figure(&p, &curves, 100).unwrap();
        assert_eq!(first, std::fs::read(&p).unwrap());
        // Text was drawn: a figure has many distinct grey levels (anti-aliased glyphs).
        let dec = png::Decoder::new(std::io::Cursor::new(&first));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut buf).unwrap();
        let mut greys = std::collections::BTreeSet::new();
        for px in buf.chunks(3) {
            if px[0] == px[1] && px[1] == px[2] {
                greys.insert(px[0]);
            }
        }
        assert!(greys.len() > 30, "{}", greys.len());
    }

    #[test]
    fn the_per_setting_coverage_figure_pairs_each_rule_by_detail_with_its_pooled_rule() {
        let dir = tempfile::tempdir().unwrap();
        let mut curves = Vec::new();
        for setting in ["detailed", "ambiguous", AVERAGE] {
            for i in 0..=20 {
                let a = f64::from(i) / 20.0;
                for m in [Contender::LacPlus1, Contender::LacPlus1ByDetail] {
                    let mut r = curve(m, Some(a), 1.0 - a, 1.0, 0.3);
                    r.setting = setting.into();
                    curves.push(r);
                }
            }
        }
        let p = dir.path().join("s.png");
        coverage_by_setting_figure(&p, &curves, 0.1).unwrap();
        let (w, h) = png_size(&std::fs::read(&p).unwrap());
        assert_eq!(
            (w, h),
            (2 * BY_SETTING_PANEL_PX.0, BY_SETTING_PANEL_PX.1 + 40)
        );
        // Without a rule by detail there is nothing to draw.
        curves.retain(|r| r.method == Contender::LacPlus1);
        assert!(coverage_by_setting_figure(&p, &curves, 0.1).is_err());
    }

    #[test]
    fn qualitative_map() {
        let dir = tempfile::tempdir().unwrap();
        let sq = |x: f64, y: f64| vec![[x, y], [x + 3.0, y], [x + 3.0, y + 3.0], [x, y + 3.0]];
        let case = QualitativeCase {
            heading: "scan/level0: take me to the bedroom".into(),
            rooms: vec![
                MapRoom {
                    polygon: sq(0.0, 0.0),
                    label: "b".into(),
                },
                MapRoom {
                    polygon: sq(3.0, 0.0),
                    label: "b".into(),
                },
                MapRoom {
                    polygon: sq(0.0, 3.0),
                    label: "k".into(),
                },
            ],
            intended: 1,
            panels: vec![
                MapPanel {
                    title: "CP set (2)".into(),
                    set: vec![0, 1],
                    colour: [31, 119, 180],
                },
                MapPanel {
                    title: "Simple Set (1)".into(),
                    set: vec![0],
                    colour: [255, 127, 14],
                },
            ],
        };
        let p = dir.path().join("q.png");
        qualitative_figure(&p, &case).unwrap();
        // The maps, and under them a key of one row for the two codes.
        assert_eq!(png_size(&std::fs::read(&p).unwrap()), (1120, 620 + 36 + 22));
        assert_eq!(
            label_key(&case.rooms),
            vec![("b".to_owned(), "bedroom"), ("k".to_owned(), "kitchen")]
        );
    }

    #[test]
    fn clearances_fall_in_centimetre_bins_with_contacts_and_the_far_ones_apart() {
        let least = [-0.01, 0.0, 0.015, 0.0299, 0.03, 0.2999, 0.3, 2.0, f64::NAN];
        let bins = clearance_bins(&least);
        assert_eq!(bins.len(), CLEARANCE_TOP_CM + 2);
        assert_eq!(bins[0], 1, "a contact");
        assert_eq!(bins[1], 1, "0 to 1 cm");
        assert_eq!(bins[2], 1, "1 to 2 cm");
        assert_eq!(bins[3], 1, "2 to 3 cm");
        assert_eq!(bins[4], 1, "3 to 4 cm");
        assert_eq!(bins[30], 1, "29 to 30 cm");
        assert_eq!(bins[31], 2, "30 cm or more");
        assert_eq!(bins.iter().sum::<usize>(), 8, "the NaN is left out");
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("clearance.png");
        clearance_histogram(&p, &least).unwrap();
        assert_eq!(png_size(&std::fs::read(&p).unwrap()), (960, 540));
    }
}
