//! Rendering: SVG scenes and plans in the style of the paper's figures, and training
//! curves.

pub mod plot;
pub mod svg;

use crate::geom::{Circle, Foot, Pose2};
use crate::planner::Footstep;
use crate::robot::RobotConfig;

/// One plan on its scene as an SVG document: metric grid, obstacles, target outline,
/// footsteps coloured by side and fading with order, optional step numbers, and candidate
/// targets with labels (e.g. forecasts).
#[must_use]
#[allow(clippy::too_many_arguments)] // one figure, many independent parts
pub fn plan_svg(
    robot: &RobotConfig,
    footsteps: &[Footstep],
    target: Option<(Foot, Pose2)>,
    obstacles: &[Circle],
    candidates: &[(Foot, Pose2, String)],
    numbers: bool,
    label: &str,
    title: Option<String>,
) -> String {
    let steps: Vec<(Foot, Pose2)> = footsteps.iter().map(|f| (f.foot, f.pose)).collect();
    let scene = svg::Scene {
        robot: robot.clone(),
        obstacles: obstacles.to_vec(),
        target,
        start: steps.first().copied(),
        plans: vec![svg::PlanLayer::new(label, steps)],
        extra_targets: candidates.to_vec(),
    };
    let opts = svg::RenderOptions {
        step_numbers: numbers,
        title,
        ..svg::RenderOptions::default()
    };
    svg::render_svg(&scene, &opts)
}
