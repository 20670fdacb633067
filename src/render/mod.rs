//! Rendering: SVG scenes and plans in the style of the paper's figures, and training
//! curves.

pub mod plot;
pub mod svg;

use crate::geom::{Circle, Foot, Pose2};
use crate::planner::Footstep;
use crate::robot::RobotConfig;

/// What [`plan_svg`] draws: one plan on its scene. Every part is optional
/// (`..PlanSvg::default()`): an empty plan, no target, no obstacles, no candidates, no step
/// numbers, no label, no title.
///
/// ```
/// use footstepnet::render::{plan_svg, PlanSvg};
/// use footstepnet::{Circle, Foot, Pose2, RobotConfig};
/// let obstacles = [Circle::new(0.5, 0.0, 0.15)];
/// let svg = plan_svg(
///     &RobotConfig::default(),
///     &PlanSvg {
///         target: Some((Foot::Right, Pose2::new(1.0, 0.0, 0.0))),
///         obstacles: &obstacles,
///         title: Some("an empty plan"),
///         ..PlanSvg::default()
///     },
/// );
/// assert!(svg.contains("<circle"));
/// ```
#[derive(Debug, Clone, Copy, Default)]
pub struct PlanSvg<'a> {
    /// The plan's footsteps, the start foot first (drawn coloured by side, fading with
    /// their order; the first one outlined as the start foot).
    pub footsteps: &'a [Footstep],
    /// The target foot (dashed green outline).
    pub target: Option<(Foot, Pose2)>,
    /// Obstacle circles.
    pub obstacles: &'a [Circle],
    /// Obstacle polygons.
    pub polygons: &'a [crate::geom::ConvexPolygon],
    /// Candidate targets with their labels (e.g. forecasts), dashed purple outlines.
    pub candidates: &'a [(Foot, Pose2, String)],
    /// Print each footstep's number.
    pub numbers: bool,
    /// The plan's name in the legend.
    pub label: &'a str,
    /// The figure's title.
    pub title: Option<&'a str>,
}

/// One plan on its scene as an SVG document: metric grid, obstacles, target outline,
/// footsteps coloured by side and fading with order, optional step numbers, and candidate
/// targets with labels (e.g. forecasts). For several plans on one scene, or other
/// options, use [`svg::render_svg`].
#[must_use]
pub fn plan_svg(robot: &RobotConfig, plan: &PlanSvg<'_>) -> String {
    let steps: Vec<(Foot, Pose2)> = plan.footsteps.iter().map(|f| (f.foot, f.pose)).collect();
    let scene = svg::Scene {
        robot: robot.clone(),
        obstacles: plan.obstacles.to_vec(),
        polygons: plan.polygons.to_vec(),
        target: plan.target,
        start: steps.first().copied(),
        plans: vec![svg::PlanLayer::new(plan.label, steps)],
        extra_targets: plan.candidates.to_vec(),
    };
    let opts = svg::RenderOptions {
        step_numbers: plan.numbers,
        title: plan.title.map(str::to_string),
        ..svg::RenderOptions::default()
    };
    svg::render_svg(&scene, &opts)
}
