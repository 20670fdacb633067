//! The command-line tool, run as a user would.

use std::io::Write;
use std::process::{Command, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_footstepnet"))
}

/// Runs the command, checks it exits 0 (its stderr in the message otherwise) and parses
/// its stdout as JSON.
fn json_of(cmd: &mut Command) -> serde_json::Value {
    let out = cmd.output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn env_serves_lines_and_exits_zero_at_eof() {
    let mut child = bin()
        .args([
            "env",
            "--preset",
            "right-withball",
            "--collision",
            "corners",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    {
        let stdin = child.stdin.as_mut().unwrap();
        writeln!(stdin, r#"{{"reset": {{"start_foot_pose": [0.5, 0.5, 0], "start_support_foot": "right", "seed": 2}}}}"#).unwrap();
        writeln!(stdin, r#"{{"step": [0.08, 0, 0]}}"#).unwrap();
        writeln!(stdin, "not json").unwrap();
        writeln!(stdin, r#"{{"step": [0.08, 0, 0]}}"#).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[0]["info"]["support_foot"], "right");
    assert_eq!(lines[1]["info"]["support_foot"], "left");
    assert!(lines[1]["reward"].as_f64().unwrap() < -1.0);
    assert!(lines[2]["error"]
        .as_str()
        .unwrap()
        .contains("malformed JSON"));
    assert_eq!(lines[3]["info"]["support_foot"], "right");
}

#[test]
fn plan_json_has_the_documented_shape() {
    let out = bin()
        .args([
            "plan",
            "--start",
            "-0.5,0.2,10,left",
            "--target",
            "0,0,0,right",
            "--json",
        ])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "reached",
        "steps",
        "forecast_steps",
        "footsteps",
        "valid",
        "problems",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    let steps = v["footsteps"].as_array().unwrap();
    assert_eq!(steps.len() as u64, v["steps"].as_u64().unwrap() + 1);
    assert_eq!(steps[0]["foot"], "left");
    assert_eq!(steps[0]["pose"][0].as_f64().unwrap(), -0.5);
    assert!((steps[0]["pose"][2].as_f64().unwrap() - 10f64.to_radians()).abs() < 1e-12);
    // Exit code 0 exactly when the plan is valid.
    assert_eq!(out.status.success(), v["valid"].as_bool().unwrap());
}

#[test]
fn bad_input_is_exit_code_2_with_a_message() {
    for args in [
        vec!["plan", "--start", "1,nan,0", "--target", "0,0,0"],
        vec!["plan", "--start", "1,x,0", "--target", "0,0,0"],
        vec!["plan", "--start", "1,0", "--target", "0,0,0"],
        vec![
            "plan",
            "--start",
            "0.3,0,0",
            "--target",
            "1,1,0",
            "--obstacle",
            "0.3,0,0.1",
        ],
        vec!["plan", "--start", "1,1,0,middle", "--target", "0,0,0"],
        vec![
            "forecast",
            "--start",
            "1,1,0",
            "--target",
            "0.3,0,0",
            "--obstacle",
            "0.3,0,0.1",
        ],
        vec!["env", "--preset", "nowhere"],
        vec!["eval", "--model", "/nonexistent", "--episodes", "1"],
        // The embedded model is Sigmaban's, not the NAO-like robot's.
        vec![
            "experiment",
            "table1",
            "--robot",
            "configs/robots/nao-like.toml",
            "--episodes",
            "1",
            "--out",
            "/nonexistent/table1",
        ],
        vec![
            "plan",
            "--robot",
            "configs/robots/nao-like.toml",
            "--start",
            "1,1,0",
            "--target",
            "0,0,0",
        ],
        vec![
            "eval",
            "--robot",
            "configs/robots/nao-like.toml",
            "--episodes",
            "1",
        ],
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error:"), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// Counts that would abort on allocation, planner settings `eval` used to count as
/// collisions, a target past the proven step bound, a model path that is no model
/// folder: exit 2 naming what is wrong, each reason said once.
#[test]
fn out_of_range_counts_and_paths_are_exit_code_2() {
    for (args, says) in [
        (
            vec!["eval", "--preset", "any", "--episodes", "99999999999999"],
            "--episodes must be in 1..=10000000",
        ),
        (
            vec![
                "eval",
                "--preset",
                "any",
                "--episodes",
                "2",
                "--rollouts",
                "0",
            ],
            "rollouts must be in 1..=10000",
        ),
        (
            vec!["plan", "--start", "0,0,0", "--target", "40,0,0"],
            "needs at least",
        ),
        (
            vec!["generate", "--kind", "WALL", "--count", "2"],
            "more than one scene needs --out DIR",
        ),
        // The anytime planner refuses a horizon past the step cap, as the roll-outs do.
        (
            vec!["plan", "--start", "0,0,0", "--target", "1,0,0", "--horizon", "500"],
            "horizon must be in 1..=max_steps (200), got 500",
        ),
        (
            vec![
                "plan", "--start", "0,0,0", "--target", "1,0,0", "--polygon",
                "0,0,1e200,0,0,1e200",
            ],
            "polygon vertex 1 (1.000e200, 0) is out of range",
        ),
        (
            vec!["generate", "--kind", "FO", "--distance", "2,3"],
            "--distance: FO is the paper's situation",
        ),
        (
            vec!["generate", "--kind", "HEDGE"],
            "--kind: unknown situation \"HEDGE\"",
        ),
        (
            vec![
                "experiment",
                "compare",
                "--situations",
                "WALL",
                "--distance",
                "3,2",
                "--out",
                "/nonexistent/compare",
            ],
            "--distance: distance range 3,2: expected 1 <= MIN < MAX <= 10 m",
        ),
        (
            vec![
                "experiment",
                "table1",
                "--situations",
                "WALL,FO",
                "--distance",
                "2,3",
                "--episodes",
                "1",
                "--out",
                "/nonexistent/table1",
            ],
            "--distance: FO is the paper's situation and draws its own distances: a distance range applies to WALL, CLUTTER, POLY and BORDER: list only those in --situations",
        ),
        (
            vec![
                "plan",
                "--model",
                "models/default/typo",
                "--start",
                "0,0,0",
                "--target",
                "1,0,0",
            ],
            "no such model folder",
        ),
        (
            vec![
                "plan",
                "--model",
                "README.md",
                "--start",
                "0,0,0",
                "--target",
                "1,0,0",
            ],
            "not a model folder",
        ),
        (
            vec![
                "plan",
                "--start",
                "0,0,0",
                "--target",
                "1,0,0",
                "--budget-ms",
                "1e308",
            ],
            "got 1.000e308",
        ),
    ] {
        let out = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let out = bin()
        .args(["plan", "--scene", "/nonexistent/s.json"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
}

/// A ball far from the way (100 m) changes nothing: the plan and its forecast are the
/// planner's, as without it (it once swallowed the budget in a 2 km grid); `--horizon`
/// never calls a failed attempt valid; the forecast behind `plan` keeps `--max-steps`.
#[test]
fn a_far_obstacle_does_not_stop_the_plan() {
    let json = |args: &[&str]| {
        let out = bin().args(args).output().unwrap();
        assert!(out.status.code().is_some_and(|c| c <= 1), "{args:?}");
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let run = |extra: &[&str]| {
        let mut a = vec![
            "plan",
            "--start",
            "0,0,0",
            "--target",
            "1,0,0",
            "--obstacle",
            "0.5,0,0.1",
            "--json",
        ];
        a.extend_from_slice(extra);
        json(&a)
    };
    let v = run(&["--obstacle", "100,100,0.1", "--budget-ms", "50"]);
    assert_eq!(v["valid"], true, "{v}");
    assert_eq!(v["forecast_method"], "planner", "{v}");
    assert!(
        v["forecast_steps"].as_f64().is_some_and(|s| s < 40.0),
        "{v}"
    );
    // ARA* too (its grid grew to 10 000 × 10 000 cells and was refused).
    let v = json(&[
        "ara",
        "--start",
        "0,0,0",
        "--target",
        "1,0,0",
        "--obstacle",
        "0.5,0,0.1",
        "--obstacle",
        "100,100,0.1",
        "--time-limit",
        "1",
        "--json",
    ]);
    assert_eq!(v["valid"], true, "{v}");
    // ARA* uses no model: it plans for a robot nobody has trained one for, and its plan
    // is checked against that robot's step set (with --model, the model must fit).
    let robot = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/configs/robots/polytope-example.toml"
    );
    let ara = [
        "ara",
        "--robot",
        robot,
        "--start",
        "0,0,0",
        "--target",
        "0.6,0.1,0",
        "--time-limit",
        "1",
        "--json",
    ];
    let v = json(&ara);
    assert_eq!(v["valid"], true, "{v}");
    let mut with_model = ara.to_vec();
    with_model.extend([
        "--model",
        concat!(env!("CARGO_MANIFEST_DIR"), "/models/default"),
    ]);
    let out = bin().args(&with_model).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let v = run(&["--horizon", "3", "--budget-rounds", "3"]);
    assert_eq!(v["valid"], true, "{v}");
    assert_eq!(v["steps"], 3, "{v}");
    // The first 3 steps of an attempt that never reached a target boxed in by walls
    // are not a valid plan.
    let v = json(&[
        "plan",
        "--start",
        "-1,0,0",
        "--target",
        "1,0,0",
        "--json",
        "--budget-ms",
        "2",
        "--horizon",
        "3",
        "--polygon",
        "0.5,-0.5,1.5,-0.5,1.5,-0.45,0.5,-0.45",
        "--polygon",
        "0.5,0.45,1.5,0.45,1.5,0.5,0.5,0.5",
        "--polygon",
        "0.5,-0.5,0.55,-0.5,0.55,0.5,0.5,0.5",
        "--polygon",
        "1.45,-0.5,1.5,-0.5,1.5,0.5,1.45,0.5",
    ]);
    assert_eq!(v["valid"], false, "{v}");
    assert_eq!(v["source"], "none", "{v}");
    // A horizon walks its first steps towards a target past the step cap.
    let v = json(&[
        "plan",
        "--start",
        "0,0,0",
        "--target",
        "30,0,0",
        "--rollouts",
        "1",
        "--horizon",
        "10",
        "--json",
    ]);
    assert_eq!(
        (v["valid"].clone(), v["steps"].clone()),
        (true.into(), 10.into()),
        "{v}"
    );
    // A far candidate among several is forecast as out of reach, not an error.
    let v = json(&[
        "forecast", "--start", "0,0,0", "--target", "1,0,0", "--target", "30,0,0", "--json",
    ]);
    assert_eq!(v["best"], 0, "{v}");
    assert_eq!(v["candidates"][1]["method"], "bound", "{v}");
    assert!(v["candidates"][1]["q"].is_null(), "{v}");
    // The near one is still the critic's, with its critic value.
    assert_eq!(v["candidates"][0]["method"], "critic", "{v}");
    assert!(
        v["candidates"][0]["q"].as_f64().is_some_and(|q| q < 0.0),
        "{v}"
    );
    let out = bin()
        .args([
            "plan",
            "--start",
            "0,0,0",
            "--target",
            "30,0,0",
            "--max-steps",
            "1000",
            "--json",
            "--budget-rounds",
            "1",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("at most 200"), "{err}");
}

#[test]
fn a_model_for_another_robot_is_refused() {
    let dir = std::env::temp_dir().join(format!("fsn-robot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let robot = dir.join("robot.toml");
    std::fs::write(&robot, "foot_length = 0.2\n").unwrap();
    let out = bin()
        .args(["plan", "--start", "1,1,0", "--target", "0,0,0", "--robot"])
        .arg(&robot)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("another robot"));
    std::fs::write(&robot, "foot_length = -1\n").unwrap();
    let out = bin()
        .args(["plan", "--start", "1,1,0", "--target", "0,0,0", "--robot"])
        .arg(&robot)
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("robot.foot_length"));
    std::fs::remove_dir_all(&dir).unwrap();
    // The robot a model was trained for is accepted (`eval --robot` as everywhere).
    let v = json_of(bin().args([
        "eval",
        "--model",
        "models/nao-like",
        "--robot",
        "configs/robots/nao-like.toml",
        "--episodes",
        "2",
        "--json",
    ]));
    assert_eq!(v["episodes"], 2, "{v}");
}

#[test]
fn export_writes_onnx_files() {
    let dir = std::env::temp_dir().join(format!("fsn-onnx-{}", std::process::id()));
    let out = bin().args(["export", "--onnx"]).arg(&dir).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in ["actor.onnx", "critic.onnx", "reference.json"] {
        let bytes = std::fs::read(dir.join(f)).unwrap();
        assert!(bytes.len() > 1000, "{f} is too small");
    }
    // ONNX files start with ir_version = 8 (field 1, varint).
    assert_eq!(
        &std::fs::read(dir.join("actor.onnx")).unwrap()[..2],
        &[0x08, 0x08]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every shipped training config parses and validates, and the default one is the
/// feasible-actions setup the embedded model was trained with.
#[test]
fn shipped_training_configs_are_valid() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let c = footstepnet::rl::train::TrainConfig::from_toml_file(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            if path.ends_with("default.toml") {
                assert!(c.td3.feasible_actions);
                let r = c.reward.expect("default.toml sets [reward]");
                assert!(r.penalize_reaching_collision && r.collision_margin > 0.0);
                assert_eq!(c.env, "general");
            }
            n += 1;
        }
    }
    assert!(n >= 2, "configs/ holds {n} configs");
    // Every example robot file reads and validates, and the NAO-like training config's
    // [robot] table is that robot.
    let robots = dir.join("robots");
    let mut m = 0;
    for entry in std::fs::read_dir(&robots).unwrap() {
        let path = entry.unwrap().path();
        footstepnet::RobotConfig::from_toml_file(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        m += 1;
    }
    assert!(m >= 1);
    let nao = footstepnet::RobotConfig::from_toml_file(&robots.join("nao-like.toml")).unwrap();
    let c =
        footstepnet::rl::train::TrainConfig::from_toml_file(&dir.join("nao-like.toml")).unwrap();
    assert_eq!(c.robot, nao);
}

/// A reader that stops early (`footstepnet plan | head -1`) ends the process quietly:
/// no panic message, no error exit.
#[cfg(unix)]
#[test]
fn a_closed_stdout_pipe_is_not_a_panic() {
    let mut child = bin()
        .args(["plan"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before the plan is printed
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(!err.contains("Broken pipe"), "{err}");
}

/// A start beside a ball from which every step lands in it (the paper's FO episodes draw
/// such starts): `plan` and `forecast` both say at once that no plan exists, proved,
/// instead of searching or extrapolating a number.
#[test]
fn a_trapped_start_is_proved_by_plan_and_forecast() {
    let args = [
        "--start",
        "0.0063,0.0060,80.43,left",
        "--target",
        "2,0,0,right",
        "--obstacle",
        "0.3,0,0.25",
        "--json",
    ];
    let out = bin().arg("plan").args(args).output().unwrap();
    assert_eq!(out.status.code(), Some(1), "an invalid plan exits 1");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["valid"], false);
    assert_eq!(v["steps"], 0);
    assert_eq!(v["forecast_method"], "proof");
    assert!(v["forecast_steps"].is_null());
    let p = v["problems"][0].as_str().unwrap();
    assert!(p.starts_with("no plan exists: the start is trapped"), "{p}");
    let out = bin().arg("forecast").args(args).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["candidates"][0]["method"], "proof");
    assert!(v["candidates"][0]["forecast_steps"].is_null());
    assert!(v["best"].is_null());
}

/// `--clearance M` keeps every footstep of `plan` and `ara` M from every obstacle (the
/// plan is valid against the obstacles grown by M, checked here with the library's own
/// check); out-of-range values are exit 2 naming the option.
#[test]
fn clearance_keeps_footsteps_away_from_obstacles() {
    use footstepnet::planner::{check_footsteps, Footstep};
    use footstepnet::{Circle, ConvexPolygon, Foot, Pose2, RobotConfig};
    let c = 0.08;
    let scene = [
        "--start",
        "0,0,0",
        "--target",
        "1.5,0.1,0",
        "--obstacle",
        "0.75,0,0.1",
        "--polygon",
        "0.7,0.35,0.8,0.35,0.8,0.9,0.7,0.9",
        "--clearance",
        "0.08",
        "--json",
    ];
    let grown_c = [Circle::new(0.75, 0.0, 0.1 + c)];
    let grown_p = [ConvexPolygon::from_box(0.7 - c, 0.35 - c, 0.8 + c, 0.9 + c).unwrap()];
    for cmd in [vec!["plan"], vec!["ara", "--time-limit", "1"]] {
        let mut args = cmd.clone();
        args.extend(scene);
        let out = bin().args(&args).output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["valid"], true, "{v}");
        let footsteps: Vec<Footstep> = v["footsteps"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                let p = f["pose"].as_array().unwrap();
                let n = |i: usize| p[i].as_f64().unwrap();
                Footstep {
                    foot: if f["foot"] == "left" {
                        Foot::Left
                    } else {
                        Foot::Right
                    },
                    pose: Pose2::new(n(0), n(1), n(2)),
                }
            })
            .collect();
        let problems = check_footsteps(&RobotConfig::default(), &footsteps, &grown_c, &grown_p);
        assert!(problems.is_empty(), "{cmd:?}: {problems:?}");
    }
    // Exit 2, and the message.
    let refused = |obstacle: &str, clearance: &str| {
        let out = bin()
            .args(["plan", "--start", "0,0,0", "--target", "1,0,0"])
            .args(["--obstacle", obstacle, "--clearance", clearance])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{obstacle} {clearance}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    // A start within the clearance of an obstacle says so.
    let err = refused("0.2,0,0.1", "0.1");
    assert!(
        err.contains("--clearance 0.1") && err.contains("start foot"),
        "{err}"
    );
    for bad in ["-0.1", "2", "nan"] {
        let err = refused("0.5,0,0.1", bad);
        assert!(err.contains("clearance"), "{bad}: {err}");
    }
}

/// `generate` writes the experiments' scenes as scene files that `plan --scene` plans.
#[test]
fn generated_scene_files_are_the_experiments_scenes_and_plan() {
    use footstepnet::experiments::scenes::{generate_spread, SceneKind, Spread};
    let dir = std::env::temp_dir().join(format!("fsn-generate-{}", std::process::id()));
    let out = bin()
        .args([
            "generate", "--kind", "clutter", "--seed", "5", "--index", "3",
        ])
        .args(["--count", "2", "--distance", "2,3", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let far = Spread::parse_distance("2,3").unwrap();
    let robot = footstepnet::RobotConfig::default();
    for i in [3, 4] {
        let path = dir.join(format!("CLUTTER_s5_d2-3_{i}.json"));
        let s = footstepnet::scene::Scene::load(&path).unwrap();
        assert_eq!(
            s,
            generate_spread(SceneKind::Clutter, &robot, 5, i, &far).unwrap()
        );
        let v = json_of(
            bin()
                .args(["plan", "--json", "--budget-rounds", "2", "--scene"])
                .arg(&path),
        );
        assert_eq!(v["valid"], true, "{v}");
    }
    assert!(!dir.join("CLUTTER_s5_d2-3_5.json").exists());
    // The same call again finds the same files: fine. Files holding other scenes (an
    // edit, another robot's) are refused before anything is written, unless --overwrite.
    let again = |extra: &[&str]| {
        bin()
            .args([
                "generate", "--kind", "clutter", "--seed", "5", "--index", "2",
            ])
            .args(["--count", "3", "--distance", "2,3", "--out"])
            .arg(&dir)
            .args(extra)
            .output()
            .unwrap()
    };
    assert_eq!(again(&[]).status.code(), Some(0));
    let name = |i: u64| dir.join(format!("CLUTTER_s5_d2-3_{i}.json"));
    let scene3 = std::fs::read_to_string(name(3)).unwrap();
    let edited = std::fs::read_to_string(name(2)).unwrap();
    for i in [3, 4] {
        std::fs::write(name(i), &edited).unwrap();
    }
    std::fs::remove_file(name(2)).unwrap();
    let out = again(&[]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("CLUTTER_s5_d2-3_3.json (and 1 more") && err.contains("--overwrite"),
        "{err}"
    );
    assert!(!name(2).exists());
    assert_eq!(std::fs::read_to_string(name(3)).unwrap(), edited);
    assert_eq!(again(&["--overwrite"]).status.code(), Some(0));
    assert_eq!(std::fs::read_to_string(name(3)).unwrap(), scene3);
    assert_eq!(std::fs::read_to_string(name(2)).unwrap(), edited);
    // A file that is not text is other content; a folder in a file's place is an error;
    // neither writes anything.
    std::fs::write(name(4), b"\xff\xfe notes").unwrap();
    std::fs::remove_file(name(2)).unwrap();
    assert_eq!(again(&[]).status.code(), Some(2));
    assert!(!name(2).exists());
    std::fs::remove_file(name(4)).unwrap();
    std::fs::create_dir(name(4)).unwrap();
    let out = again(&["--overwrite"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is a folder"));
    assert!(!name(2).exists());
    std::fs::remove_dir(name(4)).unwrap();
    // One scene without --out is printed, for the NAO-like robot's feet too.
    let out = bin()
        .args([
            "generate",
            "--kind",
            "BORDER",
            "--robot",
            "configs/robots/nao-like.toml",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    let s = footstepnet::scene::Scene::from_json(&String::from_utf8_lossy(&out.stdout)).unwrap();
    let nao = footstepnet::RobotConfig::from_toml_file(std::path::Path::new(
        "configs/robots/nao-like.toml",
    ))
    .unwrap();
    assert_eq!(
        s,
        generate_spread(SceneKind::Border, &nao, 0, 0, &Spread::DEFAULT).unwrap()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Kick spots beside the ball are planned, not read by the critic (whose value there is
/// steps too high), and a clear candidate beside them is planned too, so that the best
/// compares plans with plans.
#[test]
fn forecast_plans_kick_spots_beside_the_ball() {
    let v = json_of(bin().args([
        "forecast",
        "--start",
        "0,0,0",
        "--obstacle",
        "1,0,0.07",
        "--target",
        "0.85,-0.05,0",
        "--target",
        "1.0,0.15,-90",
        "--target",
        "1.15,0.05,180",
        "--target",
        "0.4,0.6,0",
        "--json",
    ]));
    let c = v["candidates"].as_array().unwrap();
    assert!(c.iter().all(|c| c["method"] == "planner"), "{v}");
    let steps: Vec<f64> = c
        .iter()
        .map(|c| c["forecast_steps"].as_f64().unwrap())
        .collect();
    let best = v["best"].as_u64().unwrap() as usize;
    assert!(steps.iter().all(|&s| s >= steps[best]), "{v}");
    // A bad candidate is named by its place on the command line.
    let out = bin()
        .args([
            "forecast",
            "--start",
            "0,0,0",
            "--obstacle",
            "1,0,0.2",
            "--target",
            "2,0,0",
            "--target",
            "1,0,0",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("candidate 1 (--target number 2)"), "{err}");
}

/// `plan --previous FILE` reads a `plan --json` output back and walks on from it: from
/// each of its footsteps the plan is never longer than the rest, and where the planner
/// alone plans a longer way from there, the rest is what comes back; a file that is not
/// a plan is exit 2 naming the file.
#[test]
fn plan_walks_on_from_a_previous_plan() {
    let dir = std::env::temp_dir().join(format!("fsn-previous-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Scene 0 of WALL, seed 0: a wall of robots across the way.
    let scene = dir.join("wall.json");
    let out = bin()
        .args(["generate", "--kind", "WALL", "--seed", "0", "--index", "0"])
        .output()
        .unwrap();
    assert!(out.status.success());
    std::fs::write(&scene, &out.stdout).unwrap();
    let scene = scene.to_str().unwrap();
    let first = json_of(bin().args(["plan", "--scene", scene, "--budget-rounds", "6", "--json"]));
    assert_eq!(first["valid"], true, "{first}");
    let path = dir.join("plan.json");
    std::fs::write(&path, first.to_string()).unwrap();
    let steps = first["steps"].as_u64().unwrap();
    let mut kept = 0;
    for k in 1..steps - 1 {
        let at = &first["footsteps"][k as usize];
        let pose: Vec<f64> = serde_json::from_value(at["pose"].clone()).unwrap();
        let start = format!(
            "{},{},{},{}",
            pose[0],
            pose[1],
            pose[2].to_degrees(),
            at["foot"].as_str().unwrap()
        );
        // The scene from footstep k.
        let from = [
            "plan",
            "--scene",
            scene,
            "--start",
            &start,
            "--budget-rounds",
            "1",
            "--json",
        ];
        let afresh = json_of(bin().args(from));
        let next = json_of(
            bin()
                .args(from)
                .args(["--previous", path.to_str().unwrap()]),
        );
        assert_eq!(next["valid"], true, "{next}");
        assert!(next["steps"].as_u64().unwrap() <= steps - k, "{k}: {next}");
        if afresh["steps"].as_u64().unwrap() > steps - k {
            let source = next["source"].as_str().unwrap();
            assert!(source.starts_with("previous-plan"), "{k}: {source}");
            kept += 1;
        }
    }
    assert!(
        kept > 0,
        "the planner alone always did as well: the test shows nothing"
    );
    std::fs::write(
        &path,
        r#"{"footsteps": [{"foot": "left", "pose": [0, 0]}]}"#,
    )
    .unwrap();
    let out = bin()
        .args(["plan", "--previous", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("plan.json") && err.contains("expected an array of 3 numbers"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
