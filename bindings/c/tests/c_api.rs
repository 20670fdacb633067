//! The C API: the checked-in header is what cbindgen generates, the C example compiles
//! with `cc` and plans the README's demo scene with the CLI's footsteps, and calls with
//! bad arguments return an error status with a message.

use footstepnet_c::*;
use std::ffi::CStr;
use std::path::{Path, PathBuf};
use std::process::Command;

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `target/debug` (or release) of this test binary.
fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().unwrap().parent().unwrap().to_path_buf()
}

/// bindings/c/footstepnet.h equals cbindgen's output for the crate; with
/// FOOTSTEPNET_BLESS=1 it is rewritten instead.
#[test]
fn header_is_up_to_date() {
    let dir = crate_dir();
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_crate(&dir)
        .with_config(config)
        .generate()
        .expect("cbindgen parses the crate")
        .write(&mut out);
    let fresh = String::from_utf8(out).unwrap();
    let path = dir.join("footstepnet.h");
    if std::env::var_os("FOOTSTEPNET_BLESS").is_some() {
        std::fs::write(&path, &fresh).unwrap();
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        checked_in == fresh,
        "bindings/c/footstepnet.h is stale: regenerate it with `FOOTSTEPNET_BLESS=1 cargo test -p footstepnet-c header`"
    );
}

/// The `footstepnet` CLI of this build (built by the same `cargo test`, else built now).
fn cli() -> PathBuf {
    let p = target_dir().join("footstepnet");
    if !p.exists() {
        let st = Command::new(env!("CARGO"))
            .args(["build", "-p", "footstepnet", "--bin", "footstepnet"])
            .current_dir(crate_dir())
            .status()
            .unwrap();
        assert!(st.success(), "building the CLI");
    }
    p
}

fn compile_example(out: &Path) {
    let root = crate_dir().join("../..");
    // The cdylib is built with the tests, into target/*/deps (and copied one level up
    // by a plain `cargo build`).
    let has = |d: &Path| {
        d.join("libfootstepnet_c.so").exists() || d.join("libfootstepnet_c.dylib").exists()
    };
    let lib = [target_dir().join("deps"), target_dir()]
        .into_iter()
        .find(|d| has(d))
        .expect("libfootstepnet_c is built with the tests");
    let st = Command::new(std::env::var("CC").unwrap_or_else(|_| "cc".into()))
        .arg(root.join("examples/c/plan_demo.c"))
        .arg("-std=c99")
        .arg("-Wall")
        .arg("-Werror")
        .arg("-D_DEFAULT_SOURCE")
        .arg(format!("-I{}", crate_dir().display()))
        .arg(format!("-L{}", lib.display()))
        .arg("-lfootstepnet_c")
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .arg("-lm")
        .arg("-o")
        .arg(out)
        .status()
        .expect("a C compiler (cc) is installed");
    assert!(st.success(), "compiling examples/c/plan_demo.c");
}

/// The C example's footsteps are the CLI's roll-out plan (`footstepnet plan --rollouts 16
/// --json`, the demo scene),
/// bit for bit; its forecast picks a candidate and bad input gives the library's message.
#[test]
fn c_example_plans_the_demo_scene_like_the_cli() {
    let exe = std::env::temp_dir().join(format!("fsn_plan_demo_{}", std::process::id()));
    compile_example(&exe);
    let out = Command::new(&exe).output().unwrap();
    let _ = std::fs::remove_file(&exe);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "plan_demo failed: {text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cli_out = Command::new(cli())
        .args(["plan", "--rollouts", "16", "--json"])
        .output()
        .unwrap();
    assert!(cli_out.status.success());
    let json = String::from_utf8(cli_out.stdout).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    // serde_json's default float parsing may be off by an ulp: the poses are read from the
    // text with Rust's exact `str::parse` instead.
    let poses: Vec<[f64; 3]> = json
        .split("\"pose\":[")
        .skip(1)
        .map(|rest| {
            let nums: Vec<f64> = rest[..rest.find(']').unwrap()]
                .split(',')
                .map(|x| x.trim().parse().unwrap())
                .collect();
            [nums[0], nums[1], nums[2]]
        })
        .collect();
    let feet = v["footsteps"].as_array().unwrap();
    assert_eq!(poses.len(), feet.len());
    let cli_steps: Vec<(String, [f64; 3])> = feet
        .iter()
        .zip(poses)
        .map(|(f, p)| (f["foot"].as_str().unwrap().to_string(), p))
        .collect();
    let c_steps: Vec<(String, [f64; 3])> = text
        .lines()
        .filter(|l| l.starts_with("left ") || l.starts_with("right "))
        .map(|l| {
            let w: Vec<&str> = l.split(' ').collect();
            (
                w[0].to_string(),
                [
                    w[1].parse().unwrap(),
                    w[2].parse().unwrap(),
                    w[3].parse().unwrap(),
                ],
            )
        })
        .collect();
    assert!(cli_steps.len() > 5);
    assert_eq!(c_steps, cli_steps);
    let summary = format!(
        "steps {} reached 1 valid 1 problems 0",
        v["steps"].as_u64().unwrap()
    );
    assert!(text.contains(&summary), "{text}");
    // The candidate next to the start is the cheapest; the demo target's forecast is the
    // CLI's.
    let fc: Vec<&str> = text
        .lines()
        .find(|l| l.starts_with("forecast "))
        .unwrap()
        .split(' ')
        .collect();
    assert_eq!(fc[4..], ["best", "2"], "{text}");
    let est0: f64 = fc[1].parse().unwrap();
    assert!((est0 - v["forecast_steps"].as_f64().unwrap()).abs() < 1e-12);
    assert!(
        text.contains(&format!(
            "error {} invalid input: obstacle 0",
            FsnStatus::InvalidInput as i32
        )),
        "{text}"
    );
}

fn demo() -> (FsnFootstep, FsnFootstep, [FsnCircle; 1]) {
    (
        FsnFootstep {
            x: -1.2,
            y: 0.6,
            theta: (-30f64).to_radians(),
            foot: 0,
        },
        FsnFootstep {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
            foot: 1,
        },
        [FsnCircle {
            x: -0.55,
            y: 0.25,
            radius: 0.15,
        }],
    )
}

fn last_error() -> String {
    // SAFETY: a NUL-terminated string owned by the library.
    unsafe { CStr::from_ptr(fsn_last_error()) }
        .to_string_lossy()
        .into_owned()
}

/// Through the ABI from Rust: statuses and messages for NULLs, bad feet, small buffers
/// and missing folders; forecasts equal the library's.
#[test]
fn statuses_and_messages() {
    unsafe {
        let mut model = std::ptr::null_mut();
        assert_eq!(
            fsn_model_new_default(std::ptr::null_mut()),
            FsnStatus::NullArgument
        );
        assert!(last_error().contains("out is NULL"));
        let dir = c"/nonexistent/model";
        assert_eq!(fsn_model_load(dir.as_ptr(), &raw mut model), FsnStatus::Io);
        assert!(
            last_error().contains("/nonexistent/model"),
            "{}",
            last_error()
        );
        assert_eq!(fsn_model_new_default(&raw mut model), FsnStatus::Ok);
        assert_eq!(last_error(), "");
        let mut planner = std::ptr::null_mut();
        assert_eq!(fsn_planner_new(model, &raw mut planner), FsnStatus::Ok);
        let (start, target, obstacles) = demo();
        let mut r = FsnPlanResult {
            n_footsteps: 0,
            steps: 0,
            reached: false,
            valid: false,
            n_problems: 0,
        };
        let bad_foot = FsnFootstep { foot: 2, ..start };
        let st = fsn_plan(
            planner,
            bad_foot,
            target,
            obstacles.as_ptr(),
            1,
            std::ptr::null(),
            std::ptr::null_mut(),
            0,
            &raw mut r,
        );
        assert_eq!(st, FsnStatus::InvalidInput);
        assert!(last_error().contains("start.foot must be 0 (left) or 1 (right)"));
        let mut buf = vec![start; 4];
        let st = fsn_plan(
            planner,
            start,
            target,
            obstacles.as_ptr(),
            1,
            std::ptr::null(),
            buf.as_mut_ptr(),
            4,
            &raw mut r,
        );
        assert_eq!(st, FsnStatus::BufferTooSmall);
        assert!(r.n_footsteps > 4 && r.valid);
        // A capped plan reports its problem.
        let mut o = fsn_plan_options_default();
        o.max_steps = 18;
        o.rollouts = 1;
        let mut buf = vec![start; 32];
        let st = fsn_plan(
            planner,
            start,
            target,
            obstacles.as_ptr(),
            1,
            &raw const o,
            buf.as_mut_ptr(),
            32,
            &raw mut r,
        );
        assert_eq!(st, FsnStatus::Ok);
        assert!(!r.valid && r.n_problems == 1);
        let p = CStr::from_ptr(fsn_planner_problem(planner, 0))
            .to_str()
            .unwrap();
        assert!(p.contains("target not reached within 18 steps"), "{p}");
        assert!(fsn_planner_problem(planner, 1).is_null());

        let targets = [
            target,
            FsnFootstep {
                x: 0.5,
                y: -0.5,
                theta: 1.0,
                foot: 0,
            },
        ];
        let (mut steps, mut q, mut best) = ([0.0; 2], [0.0; 2], 7usize);
        let st = fsn_forecast(
            planner,
            start,
            targets.as_ptr(),
            2,
            obstacles.as_ptr(),
            1,
            steps.as_mut_ptr(),
            q.as_mut_ptr(),
            &raw mut best,
        );
        assert_eq!(st, FsnStatus::Ok);
        let mut lib =
            footstepnet::planner::Planner::new(&footstepnet::model::Model::embedded().unwrap());
        let c = [footstepnet::Circle::new(-0.55, 0.25, 0.15)];
        let s0 = (
            footstepnet::Foot::Left,
            footstepnet::Pose2::new(start.x, start.y, start.theta),
        );
        let f0 = lib.forecast(
            s0,
            (
                footstepnet::Foot::Right,
                footstepnet::Pose2::new(0.0, 0.0, 0.0),
            ),
            &c,
        );
        assert_eq!((steps[0], q[0]), (f0.steps, f0.q));
        assert!(best < 2 && steps[best] <= steps[1 - best]);
        let st = fsn_forecast(
            planner,
            start,
            targets.as_ptr(),
            2,
            std::ptr::null(),
            1,
            steps.as_mut_ptr(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
        );
        assert_eq!(st, FsnStatus::NullArgument);
        assert!(last_error().contains("obstacles is NULL"));
        fsn_planner_free(planner);
        fsn_model_free(model);
        fsn_planner_free(std::ptr::null_mut());
        fsn_model_free(std::ptr::null_mut());
        assert!(!fsn_version().is_null());
    }
}
