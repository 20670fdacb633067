//! ARA* on scenes with polygons: it avoids them, and ignoring them would collide.

use footstepnet::experiments::reference::check_scene_plan;
use footstepnet::experiments::scenes::{generate, SceneKind};
use footstepnet::geom::{ConvexPolygon, Foot, Pose2};
use footstepnet::robot::RobotConfig;
use footstepnet::scene::Scene;
use footstepnet::search::lattice::{plan_ara, plan_ara_scene, AraPlannerConfig};

fn config() -> AraPlannerConfig {
    let mut c = AraPlannerConfig::default();
    c.ara.time_limit = None;
    c.ara.search_until_first_solution = true;
    c.ara.max_expansions = Some(400_000);
    c
}

#[test]
fn ara_walks_round_a_box_it_would_otherwise_cross() {
    let robot = RobotConfig::default();
    let mut s = Scene::new(
        (Foot::Left, Pose2::new(0.0, 0.075, 0.0)),
        (Foot::Right, Pose2::new(1.0, 0.0, 0.0)),
    );
    // A wall box square across the straight way.
    s.polygons
        .push(ConvexPolygon::from_box(0.45, -0.35, 0.55, 0.35).unwrap());
    s.validate(&robot, false).unwrap();
    let p = plan_ara_scene(&s, &robot, &config())
        .unwrap()
        .expect("a plan");
    let problems = check_scene_plan(&robot, &p.footsteps, &s);
    assert!(problems.is_empty(), "{problems:?}");
    // Blind to the box, ARA* walks through it.
    let blind = plan_ara(s.start, s.target, &[], &robot, &config())
        .unwrap()
        .expect("a plan");
    assert!(blind
        .footsteps
        .iter()
        .skip(1)
        .any(|f| s.foot_collides(&robot, f.1)));
    assert!(p.steps() > blind.steps());
}

#[test]
fn ara_plans_generated_border_and_poly_scenes_soundly() {
    let robot = RobotConfig::default();
    for kind in [SceneKind::Border, SceneKind::Poly] {
        for i in 0..2 {
            let s = generate(kind, &robot, 5, i);
            let p = plan_ara_scene(&s, &robot, &config()).unwrap();
            let p = p.unwrap_or_else(|| panic!("{} {i}: no plan", kind.name()));
            let problems = check_scene_plan(&robot, &p.footsteps, &s);
            assert!(problems.is_empty(), "{} {i}: {problems:?}", kind.name());
        }
    }
}
