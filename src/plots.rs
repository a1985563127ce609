//! SVG plots of a run's [`Records`], drawn with plotters' SVG back-end (no font files: the
//! text is SVG `<text>` that the viewer renders).
//!
//! Each function returns one SVG document as a `String`; [`all_plots`] makes the set that
//! [`crate::output::write_outputs`] writes and [`crate::report`] embeds. Time axes are the
//! recorded state's time `t` (s, end of the tick). Long series are thinned to at most
//! [`MAX_POINTS`] points per line, keeping each bucket's minimum and maximum (spikes survive).
//! Values outside a panel's range are drawn at its edge (clipped), and said so in the title.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use loadshare_dynamics::JointType;

use loadshare_numfmt::significant;

use crate::artifact::{PlotError, check_records, torque_plot_files};
use crate::records::Records;
use crate::scenario::CellSpec;

/// Most points drawn per line (min–max thinning beyond).
pub const MAX_POINTS: usize = 1000;

/// One plot: its file name, a title and what it shows (for the report), and the SVG.
#[derive(Clone, Debug)]
pub struct Plot {
    /// File name (`tracking.svg`, …).
    pub file: String,
    /// Short title.
    pub title: String,
    /// What the figure shows (one or two sentences, for the report).
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

const FONT: &str = "sans-serif";
/// tab10, the matplotlib palette: distinguishable, colour-blind tolerable.
const PALETTE: [RGBColor; 10] = [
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
];
/// Colours of the x, y, z components.
const XYZ: [RGBColor; 3] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
];
const BOUND: RGBColor = RGBColor(200, 0, 0);

/// The colour of robot `i` in every plot and the replay.
pub fn robot_color(i: usize) -> (u8, u8, u8) {
    let c = PALETTE[i % PALETTE.len()];
    (c.0, c.1, c.2)
}

#[derive(Clone, Copy, PartialEq)]
enum Dash {
    Solid,
    Dashed,
}

/// One line of a panel.
struct Line {
    label: Option<String>,
    color: RGBAColor,
    width: u32,
    dash: Dash,
    points: Vec<(f64, f64)>,
}

impl Line {
    fn new(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: Some(label.into()),
            color: color.to_rgba(),
            width: 2,
            dash: Dash::Solid,
            points,
        }
    }

    /// The planned series' look: wide and translucent, so a measured line drawn over it shows.
    fn planned(mut self) -> Self {
        self.color = self.color.mix(0.35);
        self.width = 5;
        self
    }

    fn thin(mut self) -> Self {
        self.width = 1;
        self
    }

    fn dashed(mut self) -> Self {
        self.dash = Dash::Dashed;
        self
    }

    fn unlabelled(mut self) -> Self {
        self.label = None;
        self
    }
}

/// One chart of a figure.
struct Panel {
    title: String,
    y_desc: String,
    lines: Vec<Line>,
    /// Draw the legend (first panel of a grid, typically).
    legend: bool,
    /// Compute the y range from points with `t >= range_from` only (the rest is clipped).
    range_from: Option<f64>,
    /// A vertical marker `(t, label)`.
    vline: Option<(f64, String)>,
    /// Keep 0 in the y range (norms, errors).
    include_zero: bool,
}

impl Panel {
    fn new(title: impl Into<String>, y_desc: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            y_desc: y_desc.into(),
            lines: Vec::new(),
            legend: true,
            range_from: None,
            vline: None,
            include_zero: false,
        }
    }
}

/// A figure: a grid of panels sharing the time axis description.
struct Figure {
    title: String,
    cols: usize,
    panel_size: (u32, u32),
    panels: Vec<Panel>,
}

/// Thins `points` to at most [`MAX_POINTS`], keeping each bucket's minimum and maximum in
/// time order; non-finite values are dropped.
fn thin(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = points
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    if pts.len() <= MAX_POINTS {
        return pts;
    }
    let bucket = pts.len().div_ceil(MAX_POINTS / 2);
    let mut out = Vec::with_capacity(MAX_POINTS + 2);
    for chunk in pts.chunks(bucket) {
        let (mut lo, mut hi) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[lo].1 {
                lo = i;
            }
            if p.1 > chunk[hi].1 {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

/// A padded range covering `values` (finite ones); `(0, 1)` when there are none.
fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let pad = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// Decimals for tick labels over a span (about 8 ticks).
fn decimals(span: f64) -> usize {
    let step = span / 8.0;
    if !(step.is_finite() && step > 0.0) {
        return 2;
    }
    (-step.log10().floor()).clamp(0.0, 9.0) as usize
}

/// Tick label: fixed decimals, `-0` written `0`.
fn tick_label(v: f64, dec: usize) -> String {
    let s = format!("{v:.dec$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        format!("{:.dec$}", 0.0)
    } else {
        s
    }
}

/// The legend corner (or edge middle) that covers the fewest drawn points: the box size is
/// plotters' layout with the naive font metrics (0.7 em per byte, em = size / 1.24²), the
/// lines sampled every 4 px.
fn legend_position(
    chart: &ChartContext<'_, SVGBackend<'_>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    panel: &Panel,
    (y0, y1): (f64, f64),
) -> SeriesLabelPosition {
    use SeriesLabelPosition::*;
    let area = chart.plotting_area();
    let (aw, ah) = area.dim_in_pixel();
    let (xs, ys) = area.get_pixel_range();
    let labels: Vec<&str> = panel
        .lines
        .iter()
        .filter_map(|l| l.label.as_deref())
        .collect();
    let em = 12.0 / 1.24 / 1.24;
    let longest = labels.iter().map(|l| l.len()).max().unwrap_or(0) as f64;
    // Text + legend mark area (30) + margins (2 × 10); lines ~1.25 em apart + margins.
    let w = (0.7 * em * longest) as i32 + 30 + 20;
    let h = (labels.len() as f64 * 1.25 * 12.0) as i32 + 20;
    let mut samples: Vec<(i32, i32)> = Vec::new();
    for line in &panel.lines {
        let px: Vec<(i32, i32)> = line
            .points
            .iter()
            .map(|p| {
                let (x, y) = area.map_coordinate(&(p.0, p.1.clamp(y0, y1)));
                (x - xs.start, y - ys.start)
            })
            .collect();
        for pair in px.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 4).max(1);
            for k in 0..n {
                samples.push((a.0 + (b.0 - a.0) * k / n, a.1 + (b.1 - a.1) * k / n));
            }
        }
        if let Some(&last) = px.last() {
            samples.push(last);
        }
    }
    let (aw, ah) = (aw as i32, ah as i32);
    let candidates = [
        UpperRight,
        UpperLeft,
        LowerRight,
        LowerLeft,
        MiddleRight,
        MiddleLeft,
        UpperMiddle,
        LowerMiddle,
    ];
    let mut best = (usize::MAX, UpperRight);
    for c in candidates {
        // plotters' `layout_label_area`.
        let x = match c {
            UpperLeft | MiddleLeft | LowerLeft => 5,
            UpperMiddle | LowerMiddle => (aw - w) / 2,
            _ => aw - w - 5,
        };
        let y = match c {
            UpperLeft | UpperMiddle | UpperRight => 5,
            MiddleLeft | MiddleRight => (ah - h) / 2,
            _ => ah - h - 5,
        };
        let covered = samples
            .iter()
            .filter(|p| p.0 >= x && p.0 <= x + w && p.1 >= y && p.1 <= y + h)
            .count();
        if covered < best.0 {
            best = (covered, c);
        }
    }
    best.1
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    panel: &Panel,
    x_range: (f64, f64),
) -> DrawResult {
    let from = panel.range_from.unwrap_or(f64::NEG_INFINITY);
    let (y0, y1) = padded_range(
        panel
            .lines
            .iter()
            .flat_map(|l| l.points.iter())
            .filter(|p| p.0 >= from)
            .map(|p| p.1)
            .chain(panel.include_zero.then_some(0.0)),
    );
    let clipped = panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter())
        .any(|p| p.1 < y0 || p.1 > y1);
    let title = if clipped && panel.range_from.is_some() {
        format!("{} (settling transient clipped)", panel.title)
    } else if clipped {
        format!("{} (clipped)", panel.title)
    } else {
        panel.title.clone()
    };
    let (xd, yd) = (decimals(x_range.1 - x_range.0), decimals(y1 - y0));
    let x_fmt = move |v: &f64| tick_label(*v, xd);
    let y_fmt = move |v: &f64| tick_label(*v, yd);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 15))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x_range.0..x_range.1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(panel.y_desc.as_str())
        .x_labels(8)
        .y_labels(7)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()?;
    let clip = |p: &(f64, f64)| (p.0, p.1.clamp(y0, y1));
    let mut labelled = false;
    for line in &panel.lines {
        let style = ShapeStyle {
            color: line.color,
            filled: false,
            stroke_width: line.width,
        };
        let pts: Vec<(f64, f64)> = line.points.iter().map(clip).collect();
        let anno = match line.dash {
            Dash::Solid => chart.draw_series(LineSeries::new(pts, style))?,
            Dash::Dashed => chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?,
        };
        if let Some(label) = &line.label {
            labelled = true;
            match line.dash {
                Dash::Solid => anno
                    .label(label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style)),
                // Two strokes read as a dashed line at legend size (offsets from the anchor).
                Dash::Dashed => anno.label(label.as_str()).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (8, 0)], style)
                        + PathElement::new(vec![(13, 0), (22, 0)], style)
                }),
            };
        }
    }
    if let Some((t, label)) = &panel.vline
        && *t >= x_range.0
        && *t <= x_range.1
    {
        let grey = RGBColor(120, 120, 120);
        chart.draw_series(DashedLineSeries::new(
            vec![(*t, y0), (*t, y1)],
            4,
            4,
            ShapeStyle {
                color: grey.to_rgba(),
                filled: false,
                stroke_width: 1,
            },
        ))?;
        chart.draw_series(std::iter::once(Text::new(
            label.clone(),
            (*t, y1),
            (FONT, 11)
                .into_font()
                .color(&grey)
                .pos(Pos::new(HPos::Left, VPos::Top)),
        )))?;
    }
    if panel.legend && labelled {
        let position = legend_position(&chart, panel, (y0, y1));
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font((FONT, 12))
            .draw()?;
    }
    Ok(())
}

/// Renders `figure` over the time range `x_range` as an SVG document.
fn render(file: &str, figure: &Figure, x_range: (f64, f64)) -> Result<String, PlotError> {
    let err = |e: Box<dyn std::error::Error>| PlotError {
        plot: file.to_string(),
        message: e.to_string(),
    };
    let cols = figure.cols.max(1);
    let rows = figure.panels.len().div_ceil(cols).max(1);
    let title_h = 40;
    let size = (
        figure.panel_size.0 * cols as u32,
        figure.panel_size.1 * rows as u32 + title_h,
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let result: DrawResult = (|| {
            root.fill(&WHITE)?;
            let body = root.titled(&figure.title, (FONT, 20))?;
            let areas = body.split_evenly((rows, cols));
            for (area, panel) in areas.iter().zip(&figure.panels) {
                draw_panel(area, panel, x_range)?;
            }
            root.present()?;
            Ok(())
        })();
        result.map_err(err)?;
    }
    Ok(svg)
}

/// From the run's start (the first record's `t − dt`) to the last record.
fn time_range(r: &Records) -> (f64, f64) {
    match (r.ticks.first(), r.ticks.last()) {
        (Some(a), Some(b)) => (a.t - r.dt, b.t.max(a.t)),
        _ => (0.0, 1.0),
    }
}

fn series(r: &Records, f: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
    thin((0..r.len()).map(|k| (r.ticks[k].t, f(k))))
}

/// `alpha.svg`: each robot's share α_i(t) of the resultant wrench (Choi–Lee eq. 10), and
/// their sum (1 when the distribution is exact).
pub fn alpha_svg(records: &Records) -> Result<String, PlotError> {
    check_records(records).map_err(|e| PlotError {
        plot: "alpha.svg".into(),
        message: e.to_string(),
    })?;
    let r = records;
    let l = r.num_grasps();
    let mut panel = Panel::new("load share of each grip", "α (1)");
    for i in 0..l {
        let name = r.grip_label(i);
        let mut line = Line::new(
            format!("α {name}"),
            PALETTE[i % PALETTE.len()],
            series(r, |k| r.grasps[k * l + i].alpha),
        );
        // Earlier robots wider, so equal shares stay visible one over the other.
        line.width = 2 + 2 * (l - 1 - i).min(3) as u32;
        panel.lines.push(line);
    }
    panel.lines.push(
        Line::new(
            "Σ α",
            RGBColor(90, 90, 90),
            series(r, |k| (0..l).map(|i| r.grasps[k * l + i].alpha).sum()),
        )
        .thin()
        .dashed(),
    );
    let figure = Figure {
        title: "Load distribution α_i(t)".into(),
        cols: 1,
        panel_size: (900, 380),
        panels: vec![panel],
    };
    render("alpha.svg", &figure, time_range(r))
}

/// `torques_<robot>.svg`: robot `robot`'s applied joint torques τ (and the feed-forward
/// τ_ff) against the bounds, one panel per joint; each title gives the peak |τ| as a share of
/// the bound. The finite bounds are drawn (dashed) when the peak reaches a quarter of them;
/// below, the panel zooms on the torque and its title gives the bounds. N·m (N for a
/// prismatic joint).
pub fn torques_svg(
    config: &CellSpec,
    records: &Records,
    robot: usize,
) -> Result<String, PlotError> {
    let file = torque_plot_files(&records.robots)
        .get(robot)
        .cloned()
        .unwrap_or_else(|| format!("torques_{robot}.svg"));
    let fail = |message: String| PlotError {
        plot: file.clone(),
        message,
    };
    check_records(records).map_err(|e| fail(e.to_string()))?;
    let r = records;
    let Some(arm) = r.arms.get(robot) else {
        return Err(fail(format!(
            "robot index {robot} out of range ({} robots)",
            r.robots.len()
        )));
    };
    let model = config.arms().get(robot).map(|c| &**c.model());
    let (t0, t1) = time_range(r);
    let (lo, hi) = &r.bounds[robot];
    let mut panels = Vec::with_capacity(arm.n);
    for j in 0..arm.n {
        let prismatic = model
            .and_then(|m| m.joints.get(j))
            .is_some_and(|jt| jt.joint_type == JointType::Prismatic);
        let unit = if prismatic { "N" } else { "N·m" };
        let tau = series(r, |k| arm.tau[k * arm.n + j]);
        let peak = tau.iter().fold(0.0_f64, |a, p| a.max(p.1.abs()));
        let limit = lo[j].abs().max(hi[j].abs());
        let bounded = limit.is_finite() && limit > 0.0;
        // The bounds are drawn when the torque uses a quarter of them or more; below, they
        // would flatten the curve to a line, and the title gives them instead.
        let show_bounds = bounded && peak >= 0.25 * limit;
        let share = if bounded {
            format!(", {} % of the bound", significant(100.0 * peak / limit, 2))
        } else {
            ", no bound".to_string()
        };
        let off_scale = if bounded && !show_bounds {
            format!(
                " (bounds [{}, {}] off scale)",
                significant(lo[j], 3),
                significant(hi[j], 3)
            )
        } else {
            String::new()
        };
        let mut panel = Panel::new(
            format!(
                "{}: peak |τ| {} {unit}{share}{off_scale}",
                r.joint_names[robot][j],
                significant(peak, 3)
            ),
            format!("τ ({unit})"),
        );
        panel.legend = j == 0;
        panel.lines.push(
            Line::new(
                "τ_ff (planned)",
                RGBColor(120, 120, 120),
                series(r, |k| arm.tau_ff[k * arm.n + j]),
            )
            .planned(),
        );
        panel
            .lines
            .push(Line::new("τ applied", PALETTE[robot % PALETTE.len()], tau));
        if show_bounds {
            let mut first_bound = true;
            for b in [lo[j], hi[j]] {
                if b.is_finite() {
                    let line = Line::new("bounds", BOUND, vec![(t0, b), (t1, b)]).dashed();
                    panel
                        .lines
                        .push(if first_bound { line } else { line.unlabelled() });
                    first_bound = false;
                }
            }
        }
        panels.push(panel);
    }
    let figure = Figure {
        title: format!(
            "Joint torques of `{}` against their bounds",
            r.robots[robot]
        ),
        cols: 2,
        panel_size: (560, 300),
        panels,
    };
    render(&file, &figure, (t0, t1))
}

/// `grip_wrenches.svg`: per robot, the planned grip force and moment components (wide,
/// translucent) and the measured ones (thin; the grasp joint's impulse reading), robot on
/// object, world axes, at the grip point (N, N·m). The y range ignores the settling window
/// `settle` (s), marked by a dashed line.
pub fn grip_wrenches_svg(records: &Records, settle: f64) -> Result<String, PlotError> {
    check_records(records).map_err(|e| PlotError {
        plot: "grip_wrenches.svg".into(),
        message: e.to_string(),
    })?;
    let r = records;
    let l = r.num_grasps();
    let (t0, t1) = time_range(r);
    let t_start = r.ticks.first().map_or(0.0, |t| t.t - r.dt);
    let settle_at = t_start + settle;
    let mut panels = Vec::new();
    for i in 0..l {
        let name = r.grip_label(i);
        for (part, symbol, unit, offset) in [("force", "f", "N", 0), ("moment", "m", "N·m", 3)] {
            let mut panel = Panel::new(
                format!("`{name}`: grip {part}"),
                format!("{symbol} ({unit})"),
            );
            if settle > 0.0 {
                panel.range_from = Some(settle_at);
                panel.vline = Some((settle_at, " settle".into()));
            }
            for (c, axis) in ["x", "y", "z"].iter().enumerate() {
                panel.lines.push(
                    Line::new(
                        format!("{symbol}_{axis} plan"),
                        XYZ[c],
                        series(r, |k| r.grasps[k * l + i].planned[offset + c]),
                    )
                    .planned(),
                );
                panel.lines.push(
                    Line::new(
                        format!("{symbol}_{axis} measured"),
                        XYZ[c],
                        series(r, |k| r.grasps[k * l + i].measured[offset + c]),
                    )
                    .thin(),
                );
            }
            panels.push(panel);
        }
    }
    let figure = Figure {
        title: "Grip wrenches on the object at the grips, world axes: planned (wide) vs measured (thin)"
            .into(),
        cols: 2,
        panel_size: (600, 320),
        panels,
    };
    render("grip_wrenches.svg", &figure, (t0, t1))
}

/// `internal.svg`: the internal component of the grip wrenches, stacked force norm (N) and
/// moment norm (N·m), planned (wide) and measured (thin), per definition (Euclidean;
/// stiffness-weighted when a contact stiffness was given; see `loadshare_solver::internal`).
/// The y range ignores the settling window `settle` (s), marked by a dashed line.
pub fn internal_svg(records: &Records, settle: f64) -> Result<String, PlotError> {
    let r = records;
    let (t0, t1) = time_range(r);
    let settle_at = t0 + settle;
    let mut force = Panel::new("internal force ‖f_int‖", "force (N)");
    let mut moment = Panel::new("internal moment ‖m_int‖", "moment (N·m)");
    moment.legend = false;
    force.include_zero = true;
    moment.include_zero = true;
    if settle > 0.0 {
        for p in [&mut force, &mut moment] {
            p.range_from = Some(settle_at);
            p.vline = Some((settle_at, " settle".into()));
        }
    }
    let defs: [(&str, RGBColor, bool); 2] = [
        ("Euclidean", PALETTE[0], true),
        (
            "stiffness-weighted",
            PALETTE[1],
            r.ticks
                .first()
                .is_some_and(|t| t.internal_planned_stiffness.is_some()),
        ),
    ];
    for (d, (name, color, present)) in defs.into_iter().enumerate() {
        if !present {
            continue;
        }
        let pick = |k: usize, planned: bool| {
            let t = &r.ticks[k];
            let n = match (d, planned) {
                (0, true) => Some(t.internal_planned_euclidean),
                (0, false) => Some(t.internal_measured_euclidean),
                (_, true) => t.internal_planned_stiffness,
                (_, false) => t.internal_measured_stiffness,
            };
            n.unwrap_or_default()
        };
        for (panel, is_force) in [(&mut force, true), (&mut moment, false)] {
            let value = |k: usize, planned: bool| {
                let n = pick(k, planned);
                if is_force { n.force } else { n.moment }
            };
            panel.lines.push(
                Line::new(
                    format!("{name}, planned"),
                    color,
                    series(r, |k| value(k, true)),
                )
                .planned(),
            );
            panel.lines.push(
                Line::new(
                    format!("{name}, measured"),
                    color,
                    series(r, |k| value(k, false)),
                )
                .thin(),
            );
        }
    }
    let figure = Figure {
        title: "Internal grip wrench, planned vs measured".into(),
        cols: 1,
        panel_size: (900, 300),
        panels: vec![force, moment],
    };
    render("internal.svg", &figure, (t0, t1))
}

/// `tracking.svg`: the object's position error |p_sim − p_plan| (mm) and orientation error
/// angle(R_planᵀ R_sim) (mrad) over time.
pub fn tracking_svg(records: &Records) -> Result<String, PlotError> {
    let r = records;
    if r.object.len() != r.len() {
        return Err(PlotError {
            plot: "tracking.svg".into(),
            message: format!("{} object rows for {} ticks", r.object.len(), r.len()),
        });
    }
    let mut pos = Panel::new("position error of the centre of mass", "error (mm)");
    pos.lines.push(Line::new(
        "|p_sim − p_plan|",
        PALETTE[0],
        series(r, |k| 1e3 * r.object[k].position_error),
    ));
    pos.include_zero = true;
    let mut ori = Panel::new("orientation error", "error (mrad)");
    ori.include_zero = true;
    ori.lines.push(Line::new(
        "angle(R_planᵀ R_sim)",
        PALETTE[3],
        series(r, |k| 1e3 * r.object[k].orientation_error),
    ));
    let figure = Figure {
        title: "Object tracking: simulated vs planned".into(),
        cols: 1,
        panel_size: (900, 300),
        panels: vec![pos, ori],
    };
    render("tracking.svg", &figure, time_range(r))
}

/// `pads.svg`, for a run with friction pads (issue #16): per pad (in its grip's robot colour),
/// the normal force `n · f` (N), planned (wide) and measured (thin); the friction margin
/// `μ (n · f) − ‖f_t‖` of the pad's resultant force with the true μ (N; 0 is the cone's
/// boundary), planned and measured; and the measured slip over the object (mm) since t = 0,
/// against the scenario's `slip_limit` `slip_limit` (m) in the panel's title.
pub fn pads_svg(records: &Records, slip_limit: f64) -> Result<String, PlotError> {
    let r = records;
    let l = r.num_grasps();
    let mut normal = Panel::new("normal force n · f", "force (N)");
    let mut margin = Panel::new(
        "friction margin μ (n · f) − ‖f_t‖ (true μ; below 0 the force leaves its cone)",
        "margin (N)",
    );
    let mut slip = Panel::new(
        format!(
            "slip over the object since t = 0 (the run stops past {} mm)",
            loadshare_numfmt::significant(1e3 * slip_limit, 3)
        ),
        "slip (mm)",
    );
    normal.include_zero = true;
    margin.include_zero = true;
    slip.include_zero = true;
    margin.legend = false;
    for i in 0..l {
        if r.grasps.first().is_none_or(|_| r.pad(0, i).is_none()) {
            continue;
        }
        let name = r.grip_label(i);
        let color = PALETTE[r.grips[i].robot % PALETTE.len()];
        // Column `c` of the pad's record: planned / measured normal force, then margin.
        let value = |k: usize, c: usize| {
            r.pad(k, i).map_or(f64::NAN, |p| {
                [
                    p.plan_normal_force,
                    p.sim_normal_force,
                    p.plan_friction_margin,
                    p.sim_friction_margin,
                ][c]
            })
        };
        for (panel, c) in [(&mut normal, 0), (&mut margin, 2)] {
            panel.lines.push(
                Line::new(
                    format!("`{name}` planned"),
                    color,
                    series(r, |k| value(k, c)),
                )
                .planned(),
            );
            panel.lines.push(
                Line::new(
                    format!("`{name}` measured"),
                    color,
                    series(r, |k| value(k, c + 1)),
                )
                .thin(),
            );
        }
        slip.lines.push(Line::new(
            format!("`{name}`"),
            color,
            series(r, |k| 1e3 * r.grasp(k, i).closure_distance),
        ));
    }
    let figure = Figure {
        title: "Friction pads: planned (wide) vs measured (thin)".into(),
        cols: 1,
        panel_size: (900, 300),
        panels: vec![normal, margin, slip],
    };
    render("pads.svg", &figure, time_range(r))
}

/// Every plot of a run, in report order: tracking, α, grip wrenches, internal wrench, the
/// friction pads (a run with pads), one torque plot per robot.
pub fn all_plots(config: &CellSpec, records: &Records) -> Result<Vec<Plot>, PlotError> {
    let mut plots = vec![
        Plot {
            file: "tracking.svg".into(),
            title: "Object tracking".into(),
            caption: "Position error of the object's centre of mass (mm) and orientation error \
                      (mrad) of the simulated object against the plan."
                .into(),
            svg: tracking_svg(records)?,
        },
        Plot {
            file: "alpha.svg".into(),
            title: "Load distribution".into(),
            caption: "Each robot's share α_i of the resultant wrench on the object (Choi–Lee \
                      eq. 10); the shares sum to 1."
                .into(),
            svg: alpha_svg(records)?,
        },
        Plot {
            file: "grip_wrenches.svg".into(),
            title: "Grip wrenches".into(),
            caption: "Force (N) and moment (N·m) each robot applies on the object at its grip, \
                      world axes: planned (wide, translucent) and measured from the grasp \
                      joint's impulse (thin). The dashed line ends the settling window."
                .into(),
            svg: grip_wrenches_svg(records, config.settle())?,
        },
        Plot {
            file: "internal.svg".into(),
            title: "Internal wrench".into(),
            caption: "Norm of the internal (object-squeezing) part of the stacked grip \
                      wrenches, force (N) and moment (N·m), planned and measured, per \
                      definition."
                .into(),
            svg: internal_svg(records, config.settle())?,
        },
    ];
    if config.has_pads() {
        plots.push(Plot {
            file: "pads.svg".into(),
            title: "Friction pads".into(),
            caption: "Each pad's normal force (N) and the friction margin μ f_n − ‖f_t‖ of its \
                      resultant force with the true μ (N; the cone's boundary is 0), planned \
                      (wide, translucent) and measured from Rapier's contact manifolds (thin), \
                      and its measured slip over the object (mm)."
                .into(),
            svg: pads_svg(records, config.slip_limit())?,
        });
    }
    for (i, file) in torque_plot_files(&records.robots).into_iter().enumerate() {
        plots.push(Plot {
            file,
            title: format!("Joint torques of `{}`", records.robots[i]),
            caption: "Applied torque τ per joint and the planned feed-forward τ_ff (wide, \
                      grey) against the torque bounds (red, dashed; drawn when the torque \
                      reaches a quarter of them, otherwise given in the panel's title)."
                .into(),
            svg: torques_svg(config, records, i)?,
        });
    }
    Ok(plots)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_extremes() {
        let n = 10 * MAX_POINTS;
        // One spike in a flat series must survive the thinning.
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|i| (i as f64, if i == n / 3 + 7 { 7.0 } else { 0.0 }))
            .collect();
        let t = thin(pts.into_iter());
        assert!(t.len() <= MAX_POINTS + 2, "{}", t.len());
        assert!(t.iter().any(|p| p.1 == 7.0));
        assert!(t.windows(2).all(|w| w[0].0 < w[1].0), "time order kept");
    }

    #[test]
    fn ranges_and_labels() {
        assert_eq!(padded_range([].into_iter()), (0.0, 1.0));
        let (a, b) = padded_range([2.0, 2.0].into_iter());
        assert!(a < 2.0 && b > 2.0);
        assert_eq!(tick_label(-0.0001, 2), "0.00");
        assert_eq!(decimals(1.0), 1);
    }
}
