//! The shipped model that sees three obstacles (`models/clutter`, issue 9 item 3) beside
//! the paper's 8-float model.

use footstepnet::experiments::scenes::{generate, SceneKind};
use footstepnet::model::Model;
use footstepnet::planner::{PlanRequest, Planner};
use footstepnet::{Foot, Pose2};
use std::path::Path;
use std::process::Command;

fn clutter() -> Model {
    Model::load(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("models/clutter")
            .as_path(),
    )
    .unwrap()
}

/// Its layout says three obstacles (14 floats); the paper's model still reads 8.
#[test]
fn the_clutter_model_sees_three_obstacles_and_the_default_one() {
    let m = clutter();
    assert_eq!(m.view_obstacles(), 3);
    assert_eq!(m.actor.config().input, 14);
    assert_eq!(m.meta.observation_layout.len(), 14);
    let d = Model::embedded().unwrap();
    assert_eq!(d.view_obstacles(), 1);
    let s = (Foot::Left, Pose2::new(-1.0, 0.3, 0.0));
    let t = (Foot::Right, Pose2::new(0.0, 0.0, 0.0));
    let circles = [
        footstepnet::Circle::new(-0.5, 0.1, 0.1),
        footstepnet::Circle::new(-0.5, -0.15, 0.12),
    ];
    assert_eq!(Planner::new(&d).observe(s, t, &circles).len(), 8);
    let o = Planner::new(&m).observe(s, t, &circles);
    assert_eq!(o.len(), 14);
    assert_eq!(&o[..8], &Planner::new(&d).observe(s, t, &circles)[..]);
    assert_eq!(o[10], 0.12);
    assert_eq!(&o[11..], &[0.0; 3]);
}

/// What it was trained for: behind a free-kick wall the actor's guarded single roll-out
/// of the paper's model mostly ends in the wall, this model's mostly arrives (measured
/// 44.5 % against 99.5 % valid on 200 scenes: docs/results.md).
#[test]
fn the_clutter_model_walks_round_walls_where_the_paper_model_does_not() {
    let robot = footstepnet::robot::RobotConfig::default();
    let mut wide = Planner::new(&clutter());
    let mut paper = Planner::new(&Model::embedded().unwrap());
    let (mut a, mut b) = (0, 0);
    for i in 0..20 {
        let s = generate(SceneKind::Wall, &robot, 4242, i);
        let req = PlanRequest::from_scene(&s);
        a += usize::from(wide.plan(&req).unwrap().valid);
        b += usize::from(paper.plan(&req).unwrap().valid);
    }
    assert!(a >= 17, "the three-obstacle model: {a} / 20 valid");
    assert!(a >= b + 5, "{a} against the paper model's {b}");
}

/// `--model models/clutter` works in `plan` and `forecast`; ONNX export, which writes the
/// paper's 8-float graph, refuses it with a clear error (exit 2).
#[test]
fn the_cli_plans_and_forecasts_with_it() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/clutter");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_footstepnet"))
            .args(args)
            .output()
            .unwrap()
    };
    let model = dir.to_str().unwrap();
    let scene = [
        "--model",
        model,
        "--start",
        "-1,0.3,0",
        "--target",
        "0,0,0",
        "--obstacle",
        "-0.5,0.1,0.1",
        "--obstacle",
        "-0.5,-0.1,0.1",
    ];
    let out = run(&[&["plan", "--json"], &scene[..]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["valid"], true);
    let out = run(&[&["forecast", "--json"], &scene[..]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let tmp = std::env::temp_dir().join(format!("fsn_onnx_wide_{}", std::process::id()));
    let out = run(&["export", "--onnx", tmp.to_str().unwrap(), "--model", model]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("14 -> 3"));
}
