//! Scenes and footstep plans as standalone SVG 1.1 figures, in the style of the
//! FootstepNet paper's figures: a metric grid, circular obstacles, the target foot, and
//! footsteps as rectangles coloured by side and fading with their order.
//!
//! # Conventions
//! - World frame: x to the right, y up; the SVG y axis points down, so y is flipped.
//!   The view is the bounding box of every drawn item (feet corners, obstacles) plus
//!   [`RenderOptions::margin_m`], at one scale on both axes (aspect ratio kept).
//! - A foot is a `foot_length × foot_width` rectangle (`<polygon>`) centred on its pose,
//!   rotated by θ, with a small filled triangle (`<path>`) in its front half pointing
//!   forward. Left and right feet of a plan take [`PlanLayer::color_left`] and
//!   [`PlanLayer::color_right`].
//! - Fading: within a plan, the first footstep is drawn at opacity 1.0 and the last at
//!   0.35 (linear in between), so the start of a walk reads strongest and the target
//!   outline stays visible over the last steps.
//! - The start foot has a thick outline (colour of its side, from the first plan or the
//!   defaults); the target foot a dashed green outline; candidate targets a dashed purple
//!   outline with their label above them. Obstacles are grey filled circles with a darker
//!   outline (the only `<circle>` elements of the figure).
//! - Layers, bottom to top: grid, obstacles, plans (in order, later plans above earlier
//!   ones), candidate targets, target (translucent, so the feet under it show), start
//!   foot, step numbers, labels, axes, legend.
//!
//! # Robustness
//! - An item with a non-finite number — a footstep, start, target or candidate pose, an
//!   obstacle centre or radius (or a negative radius) — is skipped, as is one with a
//!   coordinate beyond ±1e6 m; the rest of the figure is drawn. The numbering and fading
//!   of a plan still count skipped footsteps, so step `k` keeps its number.
//! - A non-finite or non-positive foot size falls back to Sigmaban's 0.14 × 0.08 m; bad
//!   options fall back to their defaults (`width_px` is clamped to `[200, 20000]`).
//! - Text (title, labels) is XML-escaped; characters XML 1.0 forbids (most C0 controls)
//!   are replaced by U+FFFD. Colours are escaped as attribute values; an empty colour
//!   takes the default.
//! - The output is deterministic: same input, same bytes. Pixel coordinates are printed
//!   with at most 2 decimals, opacities with 2.
//!
//! # Example
//! ```
//! use footstepnet::geom::{Circle, Foot, Pose2};
//! use footstepnet::render::svg::{render_svg, PlanLayer, RenderOptions, Scene};
//! let scene = Scene {
//!     obstacles: vec![Circle::new(0.5, 0.0, 0.15)],
//!     target: Some((Foot::Left, Pose2::new(1.0, 0.1, 0.0))),
//!     plans: vec![PlanLayer::new(
//!         "plan",
//!         vec![(Foot::Left, Pose2::new(0.0, 0.075, 0.0)), (Foot::Right, Pose2::new(0.08, -0.075, 0.0))],
//!     )],
//!     ..Scene::default()
//! };
//! let svg = render_svg(&scene, &RenderOptions::default());
//! assert!(svg.starts_with("<?xml") && svg.contains("<circle"));
//! ```

use crate::geom::{rect_corners, Circle, Foot, Pose2, Real, Vec2};
use crate::robot::RobotConfig;
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Default colour of left feet (blue).
pub const DEFAULT_LEFT_COLOR: &str = "#1f77b4";
/// Default colour of right feet (red).
pub const DEFAULT_RIGHT_COLOR: &str = "#d62728";
/// Colour of the target foot outline (green).
pub const TARGET_COLOR: &str = "#2ca02c";
/// Colour of candidate target outlines (purple).
pub const CANDIDATE_COLOR: &str = "#9467bd";

/// Coordinates beyond this many metres are treated like non-finite ones.
const MAX_COORD: Real = 1e6;
/// Opacity of a plan's last footstep (the first is 1.0).
const LAST_OPACITY: Real = 0.35;
/// At most this many grid lines per axis (the grid is coarsened beyond).
const MAX_GRID_LINES: i64 = 400;
/// Minor grid lines per major one.
const MAJOR_EVERY: i64 = 5;

/// How a figure is laid out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RenderOptions {
    /// Total figure width, px (the height follows from the aspect ratio). Default 800.
    pub width_px: f64,
    /// Empty space around the drawn items, m. Default 0.3.
    pub margin_m: f64,
    /// Minor grid spacing, m; a major (labelled) line every 5 minor ones. Default 0.1.
    /// Coarsened automatically when the view would hold more than 400 lines.
    pub grid_m: f64,
    /// Print each footstep's 1-based index at its centre. Only the first plan is numbered
    /// (numbers of overlaid plans collide), and only when a foot is at least 9 px wide.
    /// Default false.
    pub step_numbers: bool,
    /// A title above the figure (also its SVG `<title>`). Default none.
    pub title: Option<String>,
    /// A legend below the figure: one entry per plan, plus start, target, candidates and
    /// obstacles when present. Default true.
    pub show_legend: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            width_px: 800.0,
            margin_m: 0.3,
            grid_m: 0.1,
            step_numbers: false,
            title: None,
            show_legend: true,
        }
    }
}

/// One plan drawn on the scene; several may be overlaid (e.g. FootstepNet vs ARA*).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanLayer {
    /// Legend label.
    pub label: String,
    /// The footsteps in order (world frame), each with the foot that is placed.
    pub footsteps: Vec<(Foot, Pose2)>,
    /// Colour of left feet (any SVG colour). Empty: [`DEFAULT_LEFT_COLOR`].
    pub color_left: String,
    /// Colour of right feet. Empty: [`DEFAULT_RIGHT_COLOR`].
    pub color_right: String,
}

impl PlanLayer {
    /// A plan with the default blue (left) and red (right) colours.
    #[must_use]
    pub fn new(label: impl Into<String>, footsteps: Vec<(Foot, Pose2)>) -> Self {
        Self {
            label: label.into(),
            footsteps,
            color_left: DEFAULT_LEFT_COLOR.to_owned(),
            color_right: DEFAULT_RIGHT_COLOR.to_owned(),
        }
    }

    /// The same plan with other colours.
    #[must_use]
    pub fn with_colors(mut self, left: impl Into<String>, right: impl Into<String>) -> Self {
        self.color_left = left.into();
        self.color_right = right.into();
        self
    }

    fn color(&self, foot: Foot) -> &str {
        let (c, d) = match foot {
            Foot::Left => (&self.color_left, DEFAULT_LEFT_COLOR),
            Foot::Right => (&self.color_right, DEFAULT_RIGHT_COLOR),
        };
        if c.trim().is_empty() {
            d
        } else {
            c
        }
    }
}

/// Everything a figure shows.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Scene {
    /// Gives the foot size.
    pub robot: RobotConfig,
    /// Circular obstacles.
    pub obstacles: Vec<Circle>,
    /// Convex polygonal obstacles (drawn like the circles).
    pub polygons: Vec<crate::geom::ConvexPolygon>,
    /// The target foot (dashed green outline).
    pub target: Option<(Foot, Pose2)>,
    /// The start (support) foot (thick outline).
    pub start: Option<(Foot, Pose2)>,
    /// Plans, drawn in order.
    pub plans: Vec<PlanLayer>,
    /// Candidate targets (e.g. for forecasting), each with a label like "12.3 steps".
    pub extra_targets: Vec<(Foot, Pose2, String)>,
}

/// Renders `scene` as a standalone SVG 1.1 document (see the module docs).
#[must_use]
pub fn render_svg(scene: &Scene, opts: &RenderOptions) -> String {
    let (fl, fw) = foot_size(&scene.robot);
    let width_px = if opts.width_px.is_finite() {
        opts.width_px.clamp(200.0, 20000.0)
    } else {
        800.0
    };
    let margin = if opts.margin_m.is_finite() && opts.margin_m >= 0.0 {
        opts.margin_m.min(MAX_COORD)
    } else {
        0.3
    };
    let grid = if opts.grid_m.is_finite() && opts.grid_m > 0.0 {
        opts.grid_m
    } else {
        0.1
    };

    // ---- World bounding box --------------------------------------------------------
    let mut bb = BBox::empty();
    let feet_iter = scene
        .plans
        .iter()
        .flat_map(|p| p.footsteps.iter().map(|&(_, q)| q))
        .chain(scene.start.map(|(_, q)| q))
        .chain(scene.target.map(|(_, q)| q))
        .chain(scene.extra_targets.iter().map(|(_, q, _)| *q));
    for q in feet_iter.filter(|q| pose_ok(*q)) {
        for c in rect_corners(q, fl, fw) {
            bb.add(c.x, c.y);
        }
    }
    for c in scene.obstacles.iter().filter(|c| circle_ok(c)) {
        bb.add(c.center.x - c.radius, c.center.y - c.radius);
        bb.add(c.center.x + c.radius, c.center.y + c.radius);
    }
    for p in &scene.polygons {
        for v in p.vertices() {
            if v.x.abs() <= MAX_COORD && v.y.abs() <= MAX_COORD {
                bb.add(v.x, v.y);
            }
        }
    }
    if bb.is_empty() {
        bb.add(-0.5, -0.5);
        bb.add(0.5, 0.5);
    }
    let (mut x0, mut x1, mut y0, mut y1) = (
        bb.x0 - margin,
        bb.x1 + margin,
        bb.y0 - margin,
        bb.y1 + margin,
    );
    // A minimal extent, so that a lone point still gives a usable view.
    for (a, b) in [(&mut x0, &mut x1), (&mut y0, &mut y1)] {
        if *b - *a < 0.2 {
            let c = 0.5 * (*a + *b);
            *a = c - 0.1;
            *b = c + 0.1;
        }
    }

    // ---- Pixel layout ----------------------------------------------------------------
    let title = opts.title.as_deref().filter(|t| !t.trim().is_empty());
    let (gut_l, gut_r) = (56.0, 16.0);
    let gut_t = if title.is_some() { 40.0 } else { 14.0 };
    let gut_b = 44.0;
    let plot_w = width_px - gut_l - gut_r;
    let scale = plot_w / (x1 - x0);
    let plot_h = (y1 - y0) * scale;
    let view = View {
        x0,
        y1,
        scale,
        left: gut_l,
        top: gut_t,
    };

    let entries = legend_entries(scene, opts.show_legend);
    let rows = legend_rows(&entries, plot_w);
    let legend_h = if rows.is_empty() {
        0.0
    } else {
        8.0 + 20.0 * rows.len() as f64
    };
    let height_px = gut_t + plot_h + gut_b + legend_h;

    let mut s = String::with_capacity(16 * 1024);
    let _ = write!(
        s,
        concat!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n",
            "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" ",
            "width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" ",
            "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"12\">\n"
        ),
        w = n2(width_px),
        h = n2(height_px)
    );
    if let Some(t) = title {
        let _ = writeln!(s, "<title>{}</title>", esc(t));
    }
    let _ = writeln!(
        s,
        "<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#ffffff\"/>",
        n2(width_px),
        n2(height_px)
    );

    // ---- Grid ----------------------------------------------------------------------------
    let (px0, px1) = (gut_l, gut_l + plot_w);
    let (py0, py1) = (gut_t, gut_t + plot_h);
    let mut step = grid;
    while (((x1 - x0) / step) as i64) > MAX_GRID_LINES
        || (((y1 - y0) / step) as i64) > MAX_GRID_LINES
    {
        step *= MAJOR_EVERY as f64;
    }
    let minor_px = step * scale;
    let major_px = minor_px * MAJOR_EVERY as f64;
    // Label every `stride`-th major line so that labels are at least 48 px apart.
    let mut stride: i64 = 1;
    while major_px * stride as f64 * 1.0 < 48.0 && stride < 1_000_000 {
        stride = next_nice(stride);
    }
    let xs = grid_indices(x0, x1, step);
    let ys = grid_indices(y0, y1, step);
    s.push_str("<g class=\"grid\" fill=\"none\">\n");
    for pass_major in [false, true] {
        if !pass_major && minor_px < 4.0 {
            continue;
        }
        let (stroke, sw) = if pass_major {
            ("#c8c8c8", "1")
        } else {
            ("#ececec", "0.6")
        };
        let mut d = String::new();
        for &k in &xs {
            if (k % MAJOR_EVERY == 0) == pass_major {
                let x = view.px(k as f64 * step);
                let _ = write!(d, "M{} {}V{}", n2(x), n2(py0), n2(py1));
            }
        }
        for &k in &ys {
            if (k % MAJOR_EVERY == 0) == pass_major {
                let y = view.py(k as f64 * step);
                let _ = write!(d, "M{} {}H{}", n2(px0), n2(y), n2(px1));
            }
        }
        if !d.is_empty() {
            let _ = writeln!(
                s,
                "<path d=\"{d}\" stroke=\"{stroke}\" stroke-width=\"{sw}\"/>"
            );
        }
    }
    s.push_str("</g>\n");

    // ---- Obstacles -------------------------------------------------------------------
    s.push_str(
        "<g class=\"obstacles\" fill=\"#9e9e9e\" stroke=\"#505050\" stroke-width=\"1.5\">\n",
    );
    for c in scene.obstacles.iter().filter(|c| circle_ok(c)) {
        let _ = writeln!(
            s,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"/>",
            n2(view.px(c.center.x)),
            n2(view.py(c.center.y)),
            n2(c.radius * scale)
        );
    }
    for p in &scene.polygons {
        let pts: Vec<String> = p
            .vertices()
            .iter()
            .map(|v| format!("{},{}", n2(view.px(v.x)), n2(view.py(v.y))))
            .collect();
        let _ = writeln!(s, "<polygon points=\"{}\"/>", pts.join(" "));
    }
    s.push_str("</g>\n");

    let mut labels = String::new();

    // ---- Plans ------------------------------------------------------------------------
    let show_numbers = opts.step_numbers && fw * scale >= 9.0;
    let num_size = (fw * scale * 0.5).clamp(7.0, 11.0);
    let mut numbers = String::new();
    for (li, plan) in scene.plans.iter().enumerate() {
        let _ = writeln!(s, "<g class=\"plan\" data-layer=\"{li}\">");
        let count = plan.footsteps.len();
        for (i, &(side, q)) in plan.footsteps.iter().enumerate() {
            if !pose_ok(q) {
                continue;
            }
            let t = if count > 1 {
                i as f64 / (count - 1) as f64
            } else {
                0.0
            };
            let color = plan.color(side);
            let style = FootStyle {
                class: "foot",
                stroke: color,
                fill: color,
                fill_opacity: 0.3,
                stroke_width: 1.2,
                dash: None,
                opacity: 1.0 - (1.0 - LAST_OPACITY) * t,
                hollow_mark: false,
            };
            foot(&mut s, &view, q, fl, fw, &style);
            if show_numbers && li == 0 {
                let _ = writeln!(
                    numbers,
                    "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" dominant-baseline=\"central\" font-size=\"{}\" fill=\"#202020\" {HALO}>{}</text>",
                    n2(view.px(q.x)),
                    n2(view.py(q.y)),
                    n2(num_size),
                    i + 1
                );
            }
        }
        s.push_str("</g>\n");
    }

    // ---- Candidate targets and target -----------------------------------------------------
    for (_, q, label) in scene.extra_targets.iter().filter(|(_, q, _)| pose_ok(*q)) {
        let style = FootStyle {
            class: "candidate",
            stroke: CANDIDATE_COLOR,
            fill: CANDIDATE_COLOR,
            fill_opacity: 0.08,
            stroke_width: 1.5,
            dash: Some("4 3"),
            opacity: 1.0,
            hollow_mark: true,
        };
        foot(&mut s, &view, *q, fl, fw, &style);
        if !label.trim().is_empty() {
            // Above the foot's highest screen point.
            let top = rect_corners(*q, fl, fw)
                .iter()
                .map(|c| view.py(c.y))
                .fold(f64::INFINITY, f64::min);
            let _ = writeln!(
                labels,
                "<text class=\"candidate-label\" x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"11\" fill=\"{CANDIDATE_COLOR}\" {HALO}>{}</text>",
                n2(view.px(q.x)),
                n2(top - 4.0),
                esc(label)
            );
        }
    }
    if let Some((_, q)) = scene.target.filter(|(_, q)| pose_ok(*q)) {
        let style = FootStyle {
            class: "target",
            stroke: TARGET_COLOR,
            fill: TARGET_COLOR,
            fill_opacity: 0.1,
            stroke_width: 2.0,
            dash: Some("5 3"),
            opacity: 1.0,
            hollow_mark: true,
        };
        foot(&mut s, &view, q, fl, fw, &style);
    }

    // ---- Start foot -------------------------------------------------------------------
    if let Some((side, q)) = scene.start.filter(|(_, q)| pose_ok(*q)) {
        let color = scene.plans.first().map_or_else(
            || match side {
                Foot::Left => DEFAULT_LEFT_COLOR,
                Foot::Right => DEFAULT_RIGHT_COLOR,
            },
            |p| p.color(side),
        );
        let style = FootStyle {
            class: "start",
            stroke: color,
            fill: color,
            fill_opacity: 0.3,
            stroke_width: 3.0,
            dash: None,
            opacity: 1.0,
            hollow_mark: false,
        };
        foot(&mut s, &view, q, fl, fw, &style);
    }

    if !numbers.is_empty() {
        s.push_str("<g class=\"step-numbers\">\n");
        s.push_str(&numbers);
        s.push_str("</g>\n");
    }
    if !labels.is_empty() {
        s.push_str("<g class=\"labels\">\n");
        s.push_str(&labels);
        s.push_str("</g>\n");
    }

    // ---- Frame, axis labels, title ------------------------------------------------------
    let _ = writeln!(
        s,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#404040\" stroke-width=\"1\"/>",
        n2(px0),
        n2(py0),
        n2(plot_w),
        n2(plot_h)
    );
    s.push_str("<g class=\"axes\" fill=\"#303030\" font-size=\"11\">\n");
    let mut ticks = String::new();
    for &k in xs.iter().filter(|&&k| k % (MAJOR_EVERY * stride) == 0) {
        let x = view.px(k as f64 * step);
        let _ = write!(ticks, "M{} {}v4", n2(x), n2(py1));
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            n2(x),
            n2(py1 + 16.0),
            metres(k, step)
        );
    }
    for &k in ys.iter().filter(|&&k| k % (MAJOR_EVERY * stride) == 0) {
        let y = view.py(k as f64 * step);
        let _ = write!(ticks, "M{} {}h-4", n2(px0), n2(y));
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{}</text>",
            n2(px0 - 6.0),
            n2(y + 4.0),
            metres(k, step)
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">x [m]</text>",
        n2(px0 + plot_w / 2.0),
        n2(py1 + 34.0)
    );
    let (yx, yy) = (n2(14.0), n2(py0 + plot_h / 2.0));
    let _ = writeln!(
        s,
        "<text x=\"{yx}\" y=\"{yy}\" text-anchor=\"middle\" transform=\"rotate(-90 {yx} {yy})\">y [m]</text>"
    );
    s.push_str("</g>\n");
    if !ticks.is_empty() {
        let _ = writeln!(
            s,
            "<path d=\"{ticks}\" stroke=\"#404040\" stroke-width=\"1\" fill=\"none\"/>"
        );
    }
    if let Some(t) = title {
        let _ = writeln!(
            s,
            "<text class=\"title\" x=\"{}\" y=\"26\" text-anchor=\"middle\" font-size=\"16\" font-weight=\"bold\" fill=\"#202020\">{}</text>",
            n2(px0 + plot_w / 2.0),
            esc(t)
        );
    }

    // ---- Legend -------------------------------------------------------------------------
    if !rows.is_empty() {
        s.push_str("<g class=\"legend\" font-size=\"12\" fill=\"#202020\">\n");
        let mut y = py1 + gut_b + 14.0;
        for row in &rows {
            let mut x = px0;
            for &ei in row {
                let e = &entries[ei];
                legend_entry(&mut s, e, x, y);
                x += e.width();
            }
            y += 20.0;
        }
        s.push_str("</g>\n");
    }

    s.push_str("</svg>\n");
    s
}

// ---- Helpers ----------------------------------------------------------------------------

/// White outline behind text, so labels stay readable over feet and grid.
const HALO: &str =
    "stroke=\"#ffffff\" stroke-width=\"3\" stroke-linejoin=\"round\" paint-order=\"stroke\"";

struct View {
    x0: Real,
    y1: Real,
    scale: Real,
    left: f64,
    top: f64,
}

impl View {
    fn px(&self, x: Real) -> f64 {
        self.left + (x - self.x0) * self.scale
    }
    /// World y up, SVG y down.
    fn py(&self, y: Real) -> f64 {
        self.top + (self.y1 - y) * self.scale
    }
}

struct BBox {
    x0: Real,
    x1: Real,
    y0: Real,
    y1: Real,
}

impl BBox {
    fn empty() -> Self {
        Self {
            x0: Real::INFINITY,
            x1: Real::NEG_INFINITY,
            y0: Real::INFINITY,
            y1: Real::NEG_INFINITY,
        }
    }
    fn is_empty(&self) -> bool {
        self.x0 > self.x1
    }
    fn add(&mut self, x: Real, y: Real) {
        self.x0 = self.x0.min(x);
        self.x1 = self.x1.max(x);
        self.y0 = self.y0.min(y);
        self.y1 = self.y1.max(y);
    }
}

fn coord_ok(v: Real) -> bool {
    v.is_finite() && v.abs() <= MAX_COORD
}

fn pose_ok(p: Pose2) -> bool {
    coord_ok(p.x) && coord_ok(p.y) && p.theta.is_finite()
}

fn circle_ok(c: &Circle) -> bool {
    coord_ok(c.center.x) && coord_ok(c.center.y) && coord_ok(c.radius) && c.radius >= 0.0
}

fn foot_size(robot: &RobotConfig) -> (Real, Real) {
    let good = |v: Real| v.is_finite() && v > 0.0 && v <= 100.0;
    if good(robot.foot_length) && good(robot.foot_width) {
        (robot.foot_length, robot.foot_width)
    } else {
        (0.14, 0.08)
    }
}

struct FootStyle<'a> {
    class: &'a str,
    stroke: &'a str,
    fill: &'a str,
    fill_opacity: f64,
    stroke_width: f64,
    dash: Option<&'a str>,
    opacity: f64,
    /// Front triangle as an outline (target, candidates) rather than filled.
    hollow_mark: bool,
}

/// One foot: the outline polygon and the front triangle, in one group.
fn foot(s: &mut String, view: &View, q: Pose2, fl: Real, fw: Real, st: &FootStyle<'_>) {
    let mut pts = String::new();
    for (i, c) in rect_corners(q, fl, fw).iter().enumerate() {
        if i > 0 {
            pts.push(' ');
        }
        let _ = write!(pts, "{},{}", n2(view.px(c.x)), n2(view.py(c.y)));
    }
    let tri = [
        Vec2::new(0.45 * fl, 0.0),
        Vec2::new(0.22 * fl, 0.28 * fw),
        Vec2::new(0.22 * fl, -0.28 * fw),
    ];
    let mut d = String::new();
    for (i, p) in tri.iter().enumerate() {
        let w = q.transform_point(*p);
        let _ = write!(
            d,
            "{}{} {}",
            if i == 0 { "M" } else { "L" },
            n2(view.px(w.x)),
            n2(view.py(w.y))
        );
    }
    d.push('Z');
    let stroke = esc(st.stroke);
    let fill = esc(st.fill);
    let _ = write!(s, "<g class=\"{}\"", st.class);
    if st.opacity < 1.0 {
        let _ = write!(s, " opacity=\"{}\"", n2(st.opacity));
    }
    let _ = write!(
        s,
        "><polygon class=\"{}\" points=\"{pts}\" fill=\"{fill}\" fill-opacity=\"{}\" stroke=\"{stroke}\" stroke-width=\"{}\" stroke-linejoin=\"round\"",
        st.class,
        n2(st.fill_opacity),
        n2(st.stroke_width)
    );
    if let Some(dash) = st.dash {
        let _ = write!(s, " stroke-dasharray=\"{dash}\"");
    }
    if st.hollow_mark {
        let _ = writeln!(
            s,
            "/><path d=\"{d}\" fill=\"none\" stroke=\"{stroke}\" stroke-width=\"1.2\" stroke-linejoin=\"round\"/></g>"
        );
    } else {
        let _ = writeln!(s, "/><path d=\"{d}\" fill=\"{stroke}\"/></g>");
    }
}

/// Grid line indices `k` with `k·step` inside `[a, b]`.
fn grid_indices(a: Real, b: Real, step: Real) -> Vec<i64> {
    let k0 = (a / step - 1e-9).ceil() as i64;
    let k1 = (b / step + 1e-9).floor() as i64;
    (k0..=k1).collect()
}

/// 1, 2, 5, 10, 20, 50, ...
fn next_nice(k: i64) -> i64 {
    let mut m = 1;
    while m * 10 <= k {
        m *= 10;
    }
    match k / m {
        1 => 2 * m,
        2..=4 => 5 * m,
        _ => 10 * m,
    }
}

/// A grid value in metres, without float noise ("0.5", "-1", "1.25").
fn metres(k: i64, step: Real) -> String {
    trim(format!("{:.3}", k as f64 * step))
}

/// A number with at most 2 decimals, no trailing zeros, no "-0".
fn n2(v: f64) -> String {
    trim(format!("{v:.2}"))
}

fn trim(mut t: String) -> String {
    if t.contains('.') {
        while t.ends_with('0') {
            t.pop();
        }
        if t.ends_with('.') {
            t.pop();
        }
    }
    if t == "-0" {
        return "0".to_owned();
    }
    t
}

/// XML-escapes text or an attribute value; characters XML 1.0 forbids become U+FFFD.
fn esc(t: &str) -> String {
    let mut o = String::with_capacity(t.len());
    for ch in t.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\t' | '\n' | '\r' => o.push(ch),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => o.push('\u{FFFD}'),
            c => o.push(c),
        }
    }
    o
}

// ---- Legend ----------------------------------------------------------------------------

enum LegendKind {
    Plan(String, String),
    Start(String),
    Target,
    Candidate,
    Obstacle,
}

struct LegendEntry {
    kind: LegendKind,
    label: String,
}

impl LegendEntry {
    /// Estimated width, px (swatch + text at ~7 px a character + gap).
    fn width(&self) -> f64 {
        let sw = match self.kind {
            LegendKind::Plan(..) => 34.0,
            _ => 22.0,
        };
        sw + 7.0 * self.label.chars().count() as f64 + 22.0
    }
}

fn legend_entries(scene: &Scene, show: bool) -> Vec<LegendEntry> {
    if !show {
        return Vec::new();
    }
    let mut v: Vec<LegendEntry> = scene
        .plans
        .iter()
        .map(|p| LegendEntry {
            kind: LegendKind::Plan(
                p.color(Foot::Left).to_owned(),
                p.color(Foot::Right).to_owned(),
            ),
            label: if p.label.trim().is_empty() {
                "plan".to_owned()
            } else {
                p.label.clone()
            },
        })
        .collect();
    if let Some((side, _)) = scene.start.filter(|(_, q)| pose_ok(*q)) {
        let c = scene.plans.first().map_or(
            match side {
                Foot::Left => DEFAULT_LEFT_COLOR,
                Foot::Right => DEFAULT_RIGHT_COLOR,
            },
            |p| p.color(side),
        );
        v.push(LegendEntry {
            kind: LegendKind::Start(c.to_owned()),
            label: "start".to_owned(),
        });
    }
    if scene.target.is_some_and(|(_, q)| pose_ok(q)) {
        v.push(LegendEntry {
            kind: LegendKind::Target,
            label: "target".to_owned(),
        });
    }
    if scene.extra_targets.iter().any(|(_, q, _)| pose_ok(*q)) {
        v.push(LegendEntry {
            kind: LegendKind::Candidate,
            label: "candidate targets".to_owned(),
        });
    }
    if scene.obstacles.iter().any(circle_ok) || !scene.polygons.is_empty() {
        v.push(LegendEntry {
            kind: LegendKind::Obstacle,
            label: "obstacle".to_owned(),
        });
    }
    v
}

/// Greedy wrapping of the entries into rows of at most `width` px.
fn legend_rows(entries: &[LegendEntry], width: f64) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = f64::INFINITY;
    for (i, e) in entries.iter().enumerate() {
        let w = e.width();
        if used + w > width && rows.last().is_none_or(|r| !r.is_empty()) {
            rows.push(Vec::new());
            used = 0.0;
        }
        rows.last_mut().expect("a row").push(i);
        used += w;
    }
    rows
}

/// One legend entry with its swatch left of (x, y), y being the text baseline.
fn legend_entry(s: &mut String, e: &LegendEntry, x: f64, y: f64) {
    let sy = y - 9.0;
    let rect = |s: &mut String, x: f64, color: &str, extra: &str| {
        let c = esc(color);
        let _ = write!(
            s,
            "<rect x=\"{}\" y=\"{}\" width=\"14\" height=\"8\" fill=\"{c}\" fill-opacity=\"0.3\" stroke=\"{c}\" {extra}/>",
            n2(x),
            n2(sy)
        );
    };
    let text_x = match &e.kind {
        LegendKind::Plan(l, r) => {
            rect(s, x, l, "stroke-width=\"1.2\"");
            rect(s, x + 16.0, r, "stroke-width=\"1.2\"");
            x + 36.0
        }
        LegendKind::Start(c) => {
            rect(s, x, c, "stroke-width=\"2.5\"");
            x + 22.0
        }
        LegendKind::Target => {
            rect(
                s,
                x,
                TARGET_COLOR,
                "stroke-width=\"1.5\" stroke-dasharray=\"3 2\"",
            );
            x + 22.0
        }
        LegendKind::Candidate => {
            rect(
                s,
                x,
                CANDIDATE_COLOR,
                "stroke-width=\"1.5\" stroke-dasharray=\"3 2\"",
            );
            x + 22.0
        }
        LegendKind::Obstacle => {
            let _ = write!(
                s,
                "<rect x=\"{}\" y=\"{}\" width=\"12\" height=\"12\" rx=\"6\" fill=\"#9e9e9e\" stroke=\"#505050\" stroke-width=\"1.2\"/>",
                n2(x + 1.0),
                n2(y - 11.0)
            );
            x + 22.0
        }
    };
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\">{}</text>",
        n2(text_x),
        n2(y),
        esc(&e.label)
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An element of the tiny XML reader: name and attributes (entities left as is).
    #[derive(Debug)]
    struct El {
        name: String,
        attrs: Vec<(String, String)>,
    }

    impl El {
        fn attr(&self, k: &str) -> Option<&str> {
            self.attrs
                .iter()
                .find(|(a, _)| a == k)
                .map(|(_, v)| v.as_str())
        }
    }

    fn check_entities(t: &str) -> Result<(), String> {
        let mut rest = t;
        while let Some(i) = rest.find('&') {
            let after = &rest[i + 1..];
            let end = after.find(';').ok_or("unterminated entity")?;
            let ent = &after[..end];
            let ok = matches!(ent, "amp" | "lt" | "gt" | "quot" | "apos")
                || ent
                    .strip_prefix("#x")
                    .is_some_and(|h| !h.is_empty() && h.chars().all(|c| c.is_ascii_hexdigit()))
                || ent
                    .strip_prefix('#')
                    .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()));
            if !ok {
                return Err(format!("bad entity &{ent};"));
            }
            rest = &after[end + 1..];
        }
        Ok(())
    }

    fn is_name(n: &str) -> bool {
        !n.is_empty()
            && n.chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | ':' | '.'))
            && !n.starts_with(|c: char| c.is_ascii_digit() || c == '-')
    }

    /// A small well-formedness check: one root, balanced tags, quoted attributes, no
    /// duplicate attribute, valid entities, no stray `<` or `>`-less tag. Returns the
    /// elements in document order.
    fn parse_xml(doc: &str) -> Result<Vec<El>, String> {
        let mut els = Vec::new();
        let mut stack: Vec<String> = Vec::new();
        let mut roots = 0;
        let mut rest = doc;
        if let Some(r) = rest.strip_prefix("<?xml") {
            rest = &r[r.find("?>").ok_or("unterminated XML declaration")? + 2..];
        }
        loop {
            let lt = rest.find('<');
            let text = &rest[..lt.unwrap_or(rest.len())];
            if text.contains('>') && !text.is_empty() {
                // '>' in text is legal XML, but our writer always escapes it.
                return Err(format!("raw '>' in text {text:?}"));
            }
            check_entities(text)?;
            if stack.is_empty() && !text.trim().is_empty() {
                return Err(format!("text outside the root: {text:?}"));
            }
            let Some(lt) = lt else { break };
            rest = &rest[lt + 1..];
            if let Some(r) = rest.strip_prefix("!--") {
                rest = &r[r.find("-->").ok_or("unterminated comment")? + 3..];
                continue;
            }
            let gt = rest.find('>').ok_or("unterminated tag")?;
            let tag = &rest[..gt];
            rest = &rest[gt + 1..];
            if tag.contains('<') {
                return Err(format!("'<' inside tag {tag:?}"));
            }
            if let Some(name) = tag.strip_prefix('/') {
                let open = stack.pop().ok_or("close tag without open")?;
                if open != name.trim() {
                    return Err(format!("</{name}> closes <{open}>"));
                }
                continue;
            }
            let (body, self_closing) = match tag.strip_suffix('/') {
                Some(b) => (b, true),
                None => (tag, false),
            };
            let name_end = body.find(char::is_whitespace).unwrap_or(body.len());
            let name = &body[..name_end];
            if !is_name(name) {
                return Err(format!("bad element name {name:?}"));
            }
            let mut attrs: Vec<(String, String)> = Vec::new();
            let mut a = body[name_end..].trim_start();
            while !a.is_empty() {
                let eq = a
                    .find('=')
                    .ok_or(format!("attribute without value in {tag:?}"))?;
                let key = a[..eq].trim();
                if !is_name(key) {
                    return Err(format!("bad attribute name {key:?}"));
                }
                let v = a[eq + 1..].trim_start();
                let q = v.chars().next().ok_or("missing attribute value")?;
                if q != '"' && q != '\'' {
                    return Err(format!("unquoted attribute {key}"));
                }
                let close = v[1..].find(q).ok_or("unterminated attribute")? + 1;
                let val = &v[1..close];
                check_entities(val)?;
                if attrs.iter().any(|(k, _)| k == key) {
                    return Err(format!("duplicate attribute {key}"));
                }
                attrs.push((key.to_owned(), val.to_owned()));
                let after = &v[close + 1..];
                if !after.is_empty() && !after.starts_with(char::is_whitespace) {
                    return Err(format!("no space after attribute {key}"));
                }
                a = after.trim_start();
            }
            if stack.is_empty() {
                roots += 1;
            }
            els.push(El {
                name: name.to_owned(),
                attrs,
            });
            if !self_closing {
                stack.push(name.to_owned());
            }
        }
        if !stack.is_empty() {
            return Err(format!("unclosed {stack:?}"));
        }
        if roots != 1 {
            return Err(format!("{roots} root elements"));
        }
        Ok(els)
    }

    fn polygon_centre(el: &El) -> (f64, f64) {
        let pts: Vec<(f64, f64)> = el
            .attr("points")
            .unwrap()
            .split(' ')
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        let n = pts.len() as f64;
        (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        )
    }

    fn walk(n: usize) -> Vec<(Foot, Pose2)> {
        (0..n)
            .map(|i| {
                let side = if i % 2 == 0 { Foot::Left } else { Foot::Right };
                let y = if side == Foot::Left { 0.075 } else { -0.075 };
                (side, Pose2::new(0.04 * i as f64, y, 0.0))
            })
            .collect()
    }

    fn sample_scene() -> Scene {
        Scene {
            obstacles: vec![Circle::new(0.3, 0.3, 0.1), Circle::new(-0.2, 0.5, 0.05)],
            target: Some((Foot::Left, Pose2::new(0.6, 0.2, 0.3))),
            start: Some((Foot::Right, Pose2::new(-0.04, -0.075, 0.0))),
            plans: vec![
                PlanLayer::new("FootstepNet", walk(6)),
                PlanLayer::new("ARA*", walk(4)).with_colors("#17becf", "#ff7f0e"),
            ],
            extra_targets: vec![(Foot::Right, Pose2::new(0.2, -0.4, 1.0), "12.3 steps".into())],
            ..Scene::default()
        }
    }

    #[test]
    fn well_formed_with_one_shape_per_item() {
        let scene = sample_scene();
        let opts = RenderOptions {
            title: Some("A <b> & \"c\" 'd' \u{1}".into()),
            step_numbers: true,
            ..RenderOptions::default()
        };
        let svg = render_svg(&scene, &opts);
        let els = parse_xml(&svg).unwrap_or_else(|e| panic!("{e}\n{svg}"));
        assert_eq!(els[0].name, "svg");
        assert_eq!(els[0].attr("xmlns"), Some("http://www.w3.org/2000/svg"));
        let count = |name: &str, class: Option<&str>| {
            els.iter()
                .filter(|e| e.name == name && class.is_none_or(|c| e.attr("class") == Some(c)))
                .count()
        };
        assert_eq!(count("polygon", Some("foot")), 10);
        assert_eq!(count("polygon", Some("start")), 1);
        assert_eq!(count("polygon", Some("target")), 1);
        assert_eq!(count("polygon", Some("candidate")), 1);
        assert_eq!(count("polygon", None), 13);
        assert_eq!(count("circle", None), 2);
        assert!(svg.contains("A &lt;b&gt; &amp; &quot;c&quot; &apos;d&apos; \u{FFFD}"));
        assert!(!svg.contains("<b>"));
        assert!(svg.contains(">12.3 steps<"));
        assert!(svg.contains(">FootstepNet<") && svg.contains(">ARA*<"));
        // Step numbers 1..=6 of the first plan only.
        let numbers = els
            .iter()
            .filter(|e| e.name == "text" && e.attr("dominant-baseline").is_some())
            .count();
        assert_eq!(numbers, 6);
        assert!(svg.contains(">6</text>"));
    }

    #[test]
    fn y_is_flipped_and_x_is_not() {
        let scene = Scene {
            plans: vec![PlanLayer::new(
                "p",
                vec![
                    (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
                    (Foot::Right, Pose2::new(0.5, 1.0, 0.0)),
                ],
            )],
            ..Scene::default()
        };
        let svg = render_svg(&scene, &RenderOptions::default());
        let els = parse_xml(&svg).unwrap();
        let feet: Vec<_> = els
            .iter()
            .filter(|e| e.name == "polygon")
            .map(polygon_centre)
            .collect();
        assert_eq!(feet.len(), 2);
        assert!(feet[1].1 < feet[0].1, "{feet:?}");
        assert!(feet[1].0 > feet[0].0, "{feet:?}");
        // Scale is the same on both axes: 0.5 m in x, 1 m in y.
        let (dx, dy) = (feet[1].0 - feet[0].0, feet[0].1 - feet[1].1);
        assert!((dy / dx - 2.0).abs() < 1e-2, "{dx} {dy}");
    }

    #[test]
    fn front_mark_points_forward() {
        // A foot facing +y: its triangle tip is above (smaller SVG y than) its centre.
        let scene = Scene {
            plans: vec![PlanLayer::new(
                "p",
                vec![(
                    Foot::Left,
                    Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
                )],
            )],
            ..Scene::default()
        };
        let svg = render_svg(&scene, &RenderOptions::default());
        let els = parse_xml(&svg).unwrap();
        let poly = els.iter().find(|e| e.name == "polygon").unwrap();
        let (_, cy) = polygon_centre(poly);
        let d = els
            .iter()
            .find(|e| e.name == "path" && e.attr("d").is_some_and(|d| d.ends_with('Z')))
            .unwrap()
            .attr("d")
            .unwrap();
        let tip_y: f64 = d[1..]
            .split('L')
            .next()
            .unwrap()
            .split(' ')
            .nth(1)
            .unwrap()
            .parse()
            .unwrap();
        assert!(tip_y < cy - 5.0, "{tip_y} {cy}");
    }

    #[test]
    fn fading_goes_from_opaque_to_faint() {
        let scene = Scene {
            plans: vec![PlanLayer::new("p", walk(5))],
            ..Scene::default()
        };
        let svg = render_svg(&scene, &RenderOptions::default());
        let els = parse_xml(&svg).unwrap();
        let op: Vec<f64> = els
            .iter()
            .filter(|e| e.name == "g" && e.attr("class") == Some("foot"))
            .map(|e| e.attr("opacity").map_or(1.0, |o| o.parse().unwrap()))
            .collect();
        assert_eq!(op.len(), 5);
        assert!((op[0] - 1.0).abs() < 1e-9 && (op[4] - LAST_OPACITY).abs() < 1e-9);
        assert!(op.windows(2).all(|w| w[1] < w[0]), "{op:?}");
    }

    #[test]
    fn deterministic() {
        let scene = sample_scene();
        let opts = RenderOptions {
            step_numbers: true,
            title: Some("t".into()),
            ..RenderOptions::default()
        };
        let a = render_svg(&scene, &opts);
        let b = render_svg(&scene.clone(), &opts.clone());
        assert_eq!(a, b);
    }

    #[test]
    fn non_finite_items_are_skipped() {
        let mut scene = sample_scene();
        scene.plans[0]
            .footsteps
            .push((Foot::Left, Pose2::new(f64::NAN, 0.0, 0.0)));
        scene.plans[0]
            .footsteps
            .push((Foot::Right, Pose2::new(0.0, f64::INFINITY, 0.0)));
        scene.plans[0]
            .footsteps
            .push((Foot::Right, Pose2::new(0.0, 0.0, f64::NAN)));
        scene.plans[0]
            .footsteps
            .push((Foot::Right, Pose2::new(1e300, 0.0, 0.0)));
        scene.obstacles.push(Circle::new(0.0, 0.0, f64::NAN));
        scene
            .obstacles
            .push(Circle::new(f64::NEG_INFINITY, 0.0, 0.1));
        scene.obstacles.push(Circle::new(0.0, 0.0, -1.0));
        scene
            .extra_targets
            .push((Foot::Left, Pose2::new(f64::NAN, 0.0, 0.0), "x".into()));
        let clean = render_svg(&sample_scene(), &RenderOptions::default());
        let svg = render_svg(&scene, &RenderOptions::default());
        let els = parse_xml(&svg).unwrap();
        assert_eq!(els.iter().filter(|e| e.name == "polygon").count(), 13);
        assert_eq!(els.iter().filter(|e| e.name == "circle").count(), 2);
        let lower = svg.to_ascii_lowercase();
        assert!(!lower.contains("nan") && !lower.contains("inf"), "{svg}");
        // Same view and same shapes: only the fading of plan 0 differs (more steps).
        assert_eq!(
            clean.lines().nth(1),
            svg.lines().nth(1),
            "same figure size expected"
        );

        // Everything bad at once, including options and the robot.
        let bad = Scene {
            robot: RobotConfig {
                foot_length: f64::NAN,
                ..RobotConfig::default()
            },
            target: Some((Foot::Left, Pose2::new(f64::NAN, 0.0, 0.0))),
            start: Some((Foot::Left, Pose2::new(0.0, f64::NAN, 0.0))),
            ..Scene::default()
        };
        let opts = RenderOptions {
            width_px: f64::NAN,
            margin_m: f64::INFINITY,
            grid_m: -1.0,
            ..RenderOptions::default()
        };
        let svg = render_svg(&bad, &opts);
        parse_xml(&svg).unwrap();
        let lower = svg.to_ascii_lowercase();
        assert!(!lower.contains("nan") && !lower.contains("inf"), "{svg}");
        assert!(!svg.contains("<polygon"));
    }

    #[test]
    fn colours_and_labels_are_escaped() {
        let scene = Scene {
            plans: vec![PlanLayer::new("a<&>\"", walk(2)).with_colors("\"><x", "")],
            extra_targets: vec![(Foot::Left, Pose2::new(0.0, 0.5, 0.0), "<3 & 'so'".into())],
            ..Scene::default()
        };
        let svg = render_svg(&scene, &RenderOptions::default());
        parse_xml(&svg).unwrap_or_else(|e| panic!("{e}\n{svg}"));
        assert!(svg.contains("a&lt;&amp;&gt;&quot;"));
        assert!(svg.contains("&lt;3 &amp; &apos;so&apos;"));
        assert!(
            svg.contains(DEFAULT_RIGHT_COLOR),
            "empty colour takes the default"
        );
    }

    #[test]
    fn large_and_empty_scenes_stay_small_and_valid() {
        // 2 km of walk: the grid is coarsened, not 20,000 lines.
        let scene = Scene {
            plans: vec![PlanLayer::new(
                "p",
                vec![
                    (Foot::Left, Pose2::new(-1000.0, 0.0, 0.0)),
                    (Foot::Right, Pose2::new(1000.0, 5.0, 0.0)),
                ],
            )],
            ..Scene::default()
        };
        let svg = render_svg(&scene, &RenderOptions::default());
        parse_xml(&svg).unwrap();
        assert!(svg.len() < 200_000, "{}", svg.len());
        let svg = render_svg(&Scene::default(), &RenderOptions::default());
        parse_xml(&svg).unwrap();
    }

    #[test]
    fn the_checker_rejects_broken_xml() {
        for bad in [
            "<a><b></a></b>",
            "<a x=1/>",
            "<a>&foo;</a>",
            "<a x=\"<\"/>",
            "<a/><b/>",
            "<a>",
            "<a x=\"1\" x=\"2\"/>",
        ] {
            assert!(parse_xml(bad).is_err(), "{bad}");
        }
        assert!(parse_xml("<?xml version=\"1.0\"?>\n<a x='1'><b/>t &amp; u</a>\n").is_ok());
    }

    #[test]
    fn number_formatting() {
        assert_eq!(n2(1.0), "1");
        assert_eq!(n2(-0.001), "0");
        assert_eq!(n2(2.345_678), "2.35");
        assert_eq!(metres(3, 0.1), "0.3");
        assert_eq!(metres(-5, 0.25), "-1.25");
        assert_eq!(next_nice(1), 2);
        assert_eq!(next_nice(2), 5);
        assert_eq!(next_nice(5), 10);
        assert_eq!(next_nice(10), 20);
    }
}
