//! The NAO-like example robot (issue 11): its shipped model plans to random targets
//! without ever putting a foot on the other, and its robot file is the model's robot.

use footstepnet::env::{EnvConfig, ResetOptions};
use footstepnet::model::Model;
use footstepnet::planner::Planner;
use footstepnet::RobotConfig;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn nao_like_model_plans_without_self_collision() {
    let model = Model::load(&root().join("models/nao-like")).unwrap();
    let robot = RobotConfig::from_toml_file(&root().join("configs/robots/nao-like.toml")).unwrap();
    model.check_robot(&robot).unwrap();
    assert!(robot.step_geometry().can_self_collide());
    let mut cfg = EnvConfig::preset("any").unwrap();
    cfg.set_robot(robot.clone());
    let mut planner = Planner::new(&model);
    let (r, _) = footstepnet::eval::evaluate_planner(
        &cfg,
        &ResetOptions::default(),
        200,
        7,
        &mut planner,
        16,
        true,
    )
    .unwrap();
    // Measured at 1000 episodes: 100 % success, 32.0 steps (docs/results.md).
    assert!(r.success_rate >= 0.99, "{r:?}");
    assert_eq!(r.self_collision_rate, 0.0, "{r:?}");
    assert_eq!(r.collision_rate, 0.0, "{r:?}");
    // The actor alone would put its foot on the other in most episodes: the planner (and
    // the environment) move those steps off the support foot.
    let mut scratch = Vec::new();
    let (a, _) = footstepnet::eval::evaluate(&cfg, &ResetOptions::default(), 200, 7, |o| {
        model.policy_action(o, &mut scratch)
    })
    .unwrap();
    assert!(a.self_collision_rate > 0.5, "{a:?}");
}
