//! The C API: the checked-in header is what cbindgen generates, the C examples compile
//! with `cc`: one plans the README's demo scene with the CLI's footsteps, the other a
//! scene with a wall and a box with the library's anytime plan; calls with bad arguments
//! return an error status with a message.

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
    let fresh = c_header(&String::from_utf8(out).unwrap());
    assert!(
        fresh.is_ascii(),
        "a character past ASCII is left in the header"
    );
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

/// cbindgen's output made a C header: the version macros after the include guard, the
/// doc comments' Rust links in C terms (`[`fsn_plan`]` → `fsn_plan()`,
/// `[`FsnStatus::InvalidInput`]` → `FSN_STATUS_INVALID_INPUT`, `[`FsnFootstep::foot`]`
/// → `FsnFootstep.foot`), and their few non-ASCII characters in ASCII.
fn c_header(generated: &str) -> String {
    let version = env!("CARGO_PKG_VERSION");
    let mut parts = version.split('.');
    let mut next = || parts.next().unwrap_or("0");
    let (major, minor, patch) = (next(), next(), next());
    let macros = format!(
        "#define FOOTSTEPNET_H\n\n\
         // The version of this header (and of the library it was generated with; fsn_version()\n\
         // returns the library's at run time).\n\
         #define FSN_VERSION \"{version}\"\n\
         #define FSN_VERSION_MAJOR {major}\n\
         #define FSN_VERSION_MINOR {minor}\n\
         #define FSN_VERSION_PATCH {patch}\n"
    );
    let mut s = generated.replacen("#define FOOTSTEPNET_H\n", &macros, 1);
    // Doc links.
    let mut out = String::with_capacity(s.len());
    let mut rest = s.as_str();
    while let Some(i) = rest.find("[`") {
        let Some(j) = rest[i + 2..].find("`]") else {
            break;
        };
        out.push_str(&rest[..i]);
        let name = &rest[i + 2..i + 2 + j];
        out.push_str(&c_name(name));
        rest = &rest[i + 2 + j + 2..];
    }
    out.push_str(rest);
    s = out;
    for (from, to) in [
        ("±", "+/-"),
        ("−", "-"),
        ("—", "--"),
        ("–", "-"),
        ("²", "^2"),
        ("≥", ">="),
        ("≤", "<="),
        ("×", "x"),
        ("°", " deg"),
        ("…", "..."),
        ("′", "'"),
        ("θ", "theta"),
        ("π", "pi"),
        ("→", "->"),
        ("µ", "u"),
        ("∞", "infinity"),
    ] {
        s = s.replace(from, to);
    }
    s
}

/// A Rust doc link's target in C terms.
fn c_name(name: &str) -> String {
    fn snake(camel: &str) -> String {
        let mut o = String::new();
        for (k, c) in camel.chars().enumerate() {
            if c.is_ascii_uppercase() && k > 0 {
                o.push('_');
            }
            o.push(c.to_ascii_uppercase());
        }
        o
    }
    match name.split_once("::") {
        // An enum's variant: its C constant.
        Some((ty, v)) if v.starts_with(|c: char| c.is_ascii_uppercase()) => {
            format!("FSN_{}_{}", snake(ty.trim_start_matches("Fsn")), snake(v))
        }
        // A struct's field.
        Some((ty, f)) => format!("{ty}.{f}"),
        None if name.starts_with("fsn_") => format!("{name}()"),
        None => name.to_string(),
    }
}

#[test]
fn doc_links_become_c_names() {
    assert_eq!(
        c_name("FsnStatus::BufferTooSmall"),
        "FSN_STATUS_BUFFER_TOO_SMALL"
    );
    assert_eq!(
        c_name("FsnForecastMethod::Bound"),
        "FSN_FORECAST_METHOD_BOUND"
    );
    assert_eq!(c_name("FsnFootstep::foot"), "FsnFootstep.foot");
    assert_eq!(c_name("fsn_plan"), "fsn_plan()");
    assert_eq!(c_name("FSN_MAX_OBSTACLES"), "FSN_MAX_OBSTACLES");
    let h = c_header(
        "#define FOOTSTEPNET_H\n// See [`fsn_plan`], ±1 m — [`FsnStatus::InvalidInput`].\n",
    );
    assert!(
        h.contains("// See fsn_plan(), +/-1 m -- FSN_STATUS_INVALID_INPUT.\n"),
        "{h}"
    );
    assert!(
        h.contains(&format!(
            "#define FSN_VERSION \"{}\"",
            env!("CARGO_PKG_VERSION")
        )),
        "{h}"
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

/// Compiles `examples/c/{name}` against the library built with these tests and runs it,
/// the loader pointed at that library: cargo's `LD_LIBRARY_PATH`, which the example
/// inherits and which comes before its rpath, lists `target/*` too, where a plain `cargo
/// build` leaves a copy of the library that may be older than this test build's.
fn run_example(name: &str) -> std::process::Output {
    let exe = std::env::temp_dir().join(format!(
        "fsn_{}_{}",
        name.trim_end_matches(".c"),
        std::process::id()
    ));
    let lib = compile_example(name, &exe);
    let mut cmd = Command::new(&exe);
    for var in ["LD_LIBRARY_PATH", "DYLD_LIBRARY_PATH"] {
        cmd.env(var, &lib);
    }
    let out = cmd.output().unwrap();
    let _ = std::fs::remove_file(&exe);
    out
}

/// Compiles an example into `out`; returns the folder of the library it linked.
fn compile_example(name: &str, out: &Path) -> PathBuf {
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
        .arg(root.join("examples/c").join(name))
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
    assert!(st.success(), "compiling examples/c/{name}");
    lib
}

/// The C example's footsteps are the CLI's roll-out plan (`footstepnet plan --rollouts 16
/// --json`, the demo scene),
/// bit for bit; its forecast picks a candidate and bad input gives the library's message.
#[test]
fn c_example_plans_the_demo_scene_like_the_cli() {
    let out = run_example("plan_demo.c");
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
            "error {} invalid input: circle 0: obstacle radius must be finite",
            FsnStatus::InvalidInput as i32
        )),
        "{text}"
    );
}

/// `fsn_plan_anytime` in `scene` into the whole of `buf`.
unsafe fn anytime_into(
    planner: *mut FsnPlanner,
    scene: *const FsnScene,
    o: &FsnAnytimeOptions,
    buf: &mut [FsnFootstep],
    r: &mut FsnAnytimeResult,
) -> FsnStatus {
    // SAFETY: live handles and a buffer of the length passed.
    unsafe { fsn_plan_anytime(planner, scene, o, buf.as_mut_ptr(), buf.len(), r) }
}

/// `fsn_plan` among `circles` into the whole of `buf` (`o` NULL when `None`).
unsafe fn plan_into(
    planner: *mut FsnPlanner,
    (start, target): (FsnFootstep, FsnFootstep),
    circles: &[FsnCircle],
    o: Option<&FsnPlanOptions>,
    buf: &mut [FsnFootstep],
    r: &mut FsnPlanResult,
) -> FsnStatus {
    let o = o.map_or(std::ptr::null(), std::ptr::from_ref);
    // SAFETY: live handles and buffers of the lengths passed.
    unsafe {
        fsn_plan(
            planner,
            start,
            target,
            circles.as_ptr(),
            circles.len(),
            o,
            buf.as_mut_ptr(),
            buf.len(),
            r,
        )
    }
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
        // A free leaves the message of the failed call alone.
        let mut spare = std::ptr::null_mut();
        assert_eq!(fsn_model_new_default(&raw mut spare), FsnStatus::Ok);
        assert_eq!(fsn_model_load(dir.as_ptr(), &raw mut model), FsnStatus::Io);
        fsn_model_free(spare);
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
        let st = plan_into(planner, (start, target), &obstacles, None, &mut buf, &mut r);
        assert_eq!(st, FsnStatus::BufferTooSmall);
        assert!(r.n_footsteps > 4 && r.valid);
        // A capped plan reports its problem.
        let mut o = fsn_plan_options_default();
        o.max_steps = 18;
        o.rollouts = 1;
        let mut buf = vec![start; 32];
        let st = plan_into(
            planner,
            (start, target),
            &obstacles,
            Some(&o),
            &mut buf,
            &mut r,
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

/// The scene of examples/c/scene_demo.c: a wall of four robots across the way and a box
/// beside it (the anytime planner's own wall test), built through the library.
fn wall_scene() -> footstepnet::scene::Scene {
    use footstepnet::{Circle, Foot, Pose2, Vec2};
    let mut s = footstepnet::scene::Scene::new(
        (Foot::Left, Pose2::new(-1.2, 0.1, 0.0)),
        (Foot::Right, Pose2::new(0.4, 0.0, 0.0)),
    );
    for k in 0..4 {
        s.add_circle(Circle::new(-0.4, -0.36 + 0.24 * f64::from(k), 0.15))
            .unwrap();
    }
    let v = [(-0.5, 0.45), (-0.3, 0.45), (-0.3, 0.6), (-0.5, 0.6)];
    s.add_polygon(v.iter().map(|&(x, y)| Vec2::new(x, y)).collect())
        .unwrap();
    s
}

fn rounds(n: u32) -> footstepnet::planner::AnytimeOptions {
    footstepnet::planner::AnytimeOptions {
        budget: footstepnet::planner::Budget::Rounds(n),
        ..footstepnet::planner::AnytimeOptions::default()
    }
}

/// Everything after `prefix ` on the output line starting with it.
fn line<'a>(text: &'a str, prefix: &str) -> &'a str {
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("{prefix} ")))
        .unwrap_or_else(|| panic!("no line {prefix:?} in\n{text}"))
}

/// The C scene example plans round the wall and the box with the default planner's
/// anytime planner (rounds budget): valid, reached, and the footsteps, source and rounds
/// of the library's `plan_anytime` on the same scene, bit for bit; the scene read back
/// from its JSON plans the same; the forecasts say their method; bad polygons, NaN and
/// NULL give an error status and the library's message.
#[test]
fn c_scene_example_plans_like_the_library() {
    let out = run_example("scene_demo.c");
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "scene_demo failed: {text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let scene = wall_scene();
    let mut lib = footstepnet::planner::Planner::embedded().unwrap();
    let a = lib.plan_anytime(&scene, &rounds(4)).unwrap();
    assert!(a.plan.valid && a.plan.reached, "{:?}", a.plan.problems);
    let lib_steps: Vec<(String, [f64; 3])> = a
        .plan
        .footsteps
        .iter()
        .map(|f| {
            (
                f.foot.as_str().to_string(),
                [f.pose.x, f.pose.y, f.pose.theta],
            )
        })
        .collect();
    let c_steps: Vec<(String, [f64; 3])> = text
        .lines()
        .filter_map(|l| l.strip_prefix("anytime "))
        .map(|l| {
            let w: Vec<&str> = l.split(' ').collect();
            let n = |i: usize| w[i].parse::<f64>().unwrap();
            (w[0].to_string(), [n(1), n(2), n(3)])
        })
        .collect();
    assert!(c_steps.len() > 5);
    assert_eq!(c_steps, lib_steps);
    assert_eq!(
        line(&text, "summary"),
        format!(
            "steps {} reached 1 valid 1 problems 0 source {} rounds {} exhausted {} first_valid 1",
            a.plan.steps,
            a.source,
            a.rounds,
            u8::from(a.exhausted)
        )
    );
    assert_eq!(line(&text, "json_same"), "1");
    // Walked step by step from the plan being walked: never longer than the first plan.
    let walk: Vec<&str> = line(&text, "walk").split(' ').collect();
    assert_eq!(walk[0], "steps");
    assert_eq!(walk[2..], ["arrived", "1"], "{text}");
    let taken: usize = walk[1].parse().unwrap();
    assert!(taken > 5 && taken <= a.plan.steps, "{text}");
    // Polygons and a wall: the planner forecasts; one circle: the critic, as the library.
    let w: Vec<&str> = line(&text, "forecast_scene").split(' ').collect();
    assert_eq!(w[1..], ["method", "1", "in_range", "1"], "{text}");
    let est: f64 = w[0].parse().unwrap();
    // The steps of a plan (its budget is time, so not necessarily the one above).
    assert!(est.is_finite() && est.fract() == 0.0 && est > 5.0, "{text}");
    let mut one = footstepnet::scene::Scene::new(scene.start, scene.target);
    one.add_circle(footstepnet::Circle::new(-0.4, 0.6, 0.1))
        .unwrap();
    let f = lib.forecast_scene(&one).unwrap();
    assert_eq!(f.method, "critic");
    let w: Vec<&str> = line(&text, "forecast_critic").split(' ').collect();
    assert_eq!(w[1..], ["method", "0", "in_range", "1"], "{text}");
    // `%.17g` round-trips a double exactly.
    assert_eq!(w[0].parse::<f64>().unwrap(), f.steps);
    let invalid = FsnStatus::InvalidInput as i32;
    let bad = line(&text, "error bad_polygon");
    assert!(
        bad.starts_with(&format!(
            "{invalid} invalid input: polygon 1: polygon is not convex"
        )),
        "{bad}"
    );
    let bad = line(&text, "error degenerate_polygon");
    assert!(
        bad.starts_with(&format!("{invalid} invalid input: polygon 1: "))
            && bad.contains("collinear"),
        "{bad}"
    );
    let bad = line(&text, "error nan_circle");
    assert!(
        bad.starts_with(&format!("{invalid} invalid input: circle 4: ")) && bad.contains("finite"),
        "{bad}"
    );
    let bad = line(&text, "error nan_budget");
    assert!(
        bad.starts_with(&format!(
            "{invalid} options.budget_ms must be in (0, 600000], got NaN"
        )),
        "{bad}"
    );
    assert_eq!(
        line(&text, "error null_scene"),
        format!("{} scene is NULL", FsnStatus::NullArgument as i32)
    );
    // The bad obstacles left the scene as it was.
    assert_eq!(line(&text, "obstacles"), "4 1");
}

fn new_scene(s: &footstepnet::scene::Scene) -> *mut FsnScene {
    let text = std::ffi::CString::new(s.to_json()).unwrap();
    let mut out = std::ptr::null_mut();
    // SAFETY: a NUL-terminated string and a location to write to.
    assert_eq!(
        unsafe { fsn_scene_from_json(text.as_ptr(), &raw mut out) },
        FsnStatus::Ok
    );
    out
}

fn zero_result() -> FsnAnytimeResult {
    FsnAnytimeResult {
        n_footsteps: 0,
        steps: 0,
        reached: false,
        valid: false,
        n_problems: 0,
        source: std::ptr::null(),
        first_valid_ms: 0.0,
        elapsed_ms: 0.0,
        rounds: 0,
        exhausted: false,
    }
}

/// Scenes and the anytime planner through the ABI from Rust: NULLs, bad numbers, bad
/// options and small buffers are statuses with messages and leave the scene unchanged;
/// a scene built piece by piece equals its JSON; the anytime plan with a buffer too small
/// reports its size, and its problems are readable when no plan is valid.
#[test]
fn scene_and_anytime_statuses() {
    unsafe {
        let lib_scene = wall_scene();
        let (start, target) = (
            FsnFootstep {
                x: -1.2,
                y: 0.1,
                theta: 0.0,
                foot: FSN_FOOT_LEFT,
            },
            FsnFootstep {
                x: 0.4,
                y: 0.0,
                theta: 0.0,
                foot: FSN_FOOT_RIGHT,
            },
        );
        // Built piece by piece: the library's scene.
        assert_eq!(
            fsn_scene_new(start, target, std::ptr::null_mut()),
            FsnStatus::NullArgument
        );
        let nan = FsnFootstep {
            theta: f64::NAN,
            ..start
        };
        let mut scene = std::ptr::null_mut();
        assert_eq!(
            fsn_scene_new(nan, target, &raw mut scene),
            FsnStatus::InvalidInput
        );
        assert!(
            last_error().contains("start pose must be finite"),
            "{}",
            last_error()
        );
        assert!(scene.is_null());
        let far = FsnFootstep { x: 1e5, ..target };
        assert_eq!(
            fsn_scene_new(start, far, &raw mut scene),
            FsnStatus::InvalidInput
        );
        assert!(last_error().contains("out of range"), "{}", last_error());
        assert_eq!(fsn_scene_new(start, target, &raw mut scene), FsnStatus::Ok);
        let wall: Vec<FsnCircle> = lib_scene
            .circles
            .iter()
            .map(|c| FsnCircle {
                x: c.center.x,
                y: c.center.y,
                radius: c.radius,
            })
            .collect();
        // All or nothing: a bad third circle adds none.
        let mut bad_wall = wall.clone();
        bad_wall[2].radius = -0.1;
        assert_eq!(
            fsn_scene_add_circles(scene, bad_wall.as_ptr(), 4),
            FsnStatus::InvalidInput
        );
        assert!(last_error().contains("circle 2"), "{}", last_error());
        assert_eq!(
            fsn_scene_add_circles(scene, std::ptr::null(), 4),
            FsnStatus::NullArgument
        );
        assert_eq!(
            fsn_scene_add_circles(scene, std::ptr::null(), 0),
            FsnStatus::Ok
        );
        let (mut nc, mut np) = (9, 9);
        assert_eq!(
            fsn_scene_obstacle_counts(scene, &raw mut nc, &raw mut np),
            FsnStatus::Ok
        );
        assert_eq!((nc, np), (0, 0));
        assert_eq!(
            fsn_scene_add_circles(scene, wall.as_ptr(), 4),
            FsnStatus::Ok
        );
        let pts =
            [(-0.5, 0.45), (-0.3, 0.45), (-0.3, 0.6), (-0.5, 0.6)].map(|(x, y)| FsnPoint { x, y });
        assert_eq!(
            fsn_scene_add_polygon(scene, pts.as_ptr(), 2),
            FsnStatus::InvalidInput
        );
        assert!(last_error().contains("at least 3"), "{}", last_error());
        let mut nan_pts = pts;
        nan_pts[1].y = f64::INFINITY;
        assert_eq!(
            fsn_scene_add_polygon(scene, nan_pts.as_ptr(), 4),
            FsnStatus::InvalidInput
        );
        assert!(
            last_error().contains("polygon 0: polygon vertex 1 must be finite"),
            "{}",
            last_error()
        );
        assert_eq!(
            fsn_scene_add_polygon(scene, std::ptr::null(), 4),
            FsnStatus::NullArgument
        );
        assert_eq!(
            fsn_scene_add_polygon(std::ptr::null_mut(), pts.as_ptr(), 4),
            FsnStatus::NullArgument
        );
        assert!(last_error().contains("scene is NULL"));
        assert_eq!(fsn_scene_add_polygon(scene, pts.as_ptr(), 4), FsnStatus::Ok);
        assert_eq!(fsn_scene_set_start(scene, nan), FsnStatus::InvalidInput);
        assert_eq!(
            fsn_scene_set_target(scene, FsnFootstep { foot: 5, ..target }),
            FsnStatus::InvalidInput
        );
        assert!(last_error().contains("target.foot must be 0 (left) or 1 (right)"));
        // The JSON text: its size first, then the text, which is the library scene's.
        let mut len = 0usize;
        assert_eq!(
            fsn_scene_to_json(scene, std::ptr::null_mut(), 0, &raw mut len),
            FsnStatus::BufferTooSmall
        );
        let mut buf = vec![0 as std::ffi::c_char; len];
        assert_eq!(
            fsn_scene_to_json(scene, buf.as_mut_ptr(), len, &raw mut len),
            FsnStatus::BufferTooSmall,
            "no room for the NUL"
        );
        buf.push(0);
        assert_eq!(
            fsn_scene_to_json(scene, buf.as_mut_ptr(), len + 1, &raw mut len),
            FsnStatus::Ok
        );
        let text = CStr::from_ptr(buf.as_ptr()).to_str().unwrap();
        assert_eq!(text.len(), len);
        assert_eq!(
            footstepnet::scene::Scene::from_json(text).unwrap(),
            lib_scene
        );
        let mut js = std::ptr::null_mut();
        assert_eq!(
            fsn_scene_from_json(c"{\"start\": 1}".as_ptr(), &raw mut js),
            FsnStatus::InvalidInput
        );
        assert!(last_error().contains("scene:"), "{}", last_error());
        assert_eq!(
            fsn_scene_from_json(std::ptr::null(), &raw mut js),
            FsnStatus::NullArgument
        );

        // The anytime plan: a buffer too small reports the size; the plan is the library's.
        let mut planner = std::ptr::null_mut();
        assert_eq!(fsn_planner_new_default(&raw mut planner), FsnStatus::Ok);
        let mut o = fsn_anytime_options_default();
        assert_eq!(
            (o.budget_kind, o.budget_ms, o.max_steps),
            (FSN_BUDGET_TIME, 6.0, 200)
        );
        o.budget_kind = FSN_BUDGET_ROUNDS;
        o.budget_rounds = 4;
        let mut r = zero_result();
        let mut buf = vec![start; 3];
        assert_eq!(
            anytime_into(planner, scene, &o, &mut buf, &mut r),
            FsnStatus::BufferTooSmall
        );
        assert!(r.valid && r.reached && r.n_footsteps > 3);
        let mut lib = footstepnet::planner::Planner::embedded().unwrap();
        let a = lib.plan_anytime(&lib_scene, &rounds(4)).unwrap();
        assert_eq!(r.n_footsteps, a.plan.footsteps.len());
        assert_eq!(CStr::from_ptr(r.source).to_str().unwrap(), a.source);
        assert!(r.first_valid_ms >= 0.0 && r.elapsed_ms >= r.first_valid_ms);
        assert_eq!(r.rounds, a.rounds);
        let mut buf = vec![start; r.n_footsteps];
        assert_eq!(
            anytime_into(planner, scene, &o, &mut buf, &mut r),
            FsnStatus::Ok
        );
        for (c, f) in buf.iter().zip(&a.plan.footsteps) {
            assert_eq!((c.x, c.y, c.theta), (f.pose.x, f.pose.y, f.pose.theta));
            assert_eq!(c.foot, i32::from(f.foot == footstepnet::Foot::Right));
        }
        // A clearance plans in the scene grown by it (the library's plan there), and the
        // scene itself is unchanged; out of range is bad input naming it.
        let wide = FsnAnytimeOptions {
            clearance: 0.05,
            ..o
        };
        let mut buf = vec![start; 256];
        assert_eq!(
            anytime_into(planner, scene, &wide, &mut buf, &mut r),
            FsnStatus::Ok
        );
        let g = lib
            .plan_anytime(&lib_scene.inflated(0.05).unwrap(), &rounds(4))
            .unwrap();
        assert!(r.valid && r.n_footsteps == g.plan.footsteps.len());
        assert!(buf
            .iter()
            .zip(&g.plan.footsteps)
            .all(|(c, f)| c.x == f.pose.x && c.y == f.pose.y));
        for bad in [-0.01, 1.5, f64::NAN] {
            let b = FsnAnytimeOptions {
                clearance: bad,
                ..o
            };
            let st = anytime_into(planner, scene, &b, &mut buf, &mut r);
            assert_eq!(st, FsnStatus::InvalidInput);
            assert!(
                last_error().contains("options.clearance"),
                "{}",
                last_error()
            );
        }
        // The plan being walked: from its fourth footstep, never longer than its rest.
        let walked: Vec<FsnFootstep> = a
            .plan
            .footsteps
            .iter()
            .map(|f| FsnFootstep {
                x: f.pose.x,
                y: f.pose.y,
                theta: f.pose.theta,
                foot: i32::from(f.foot == footstepnet::Foot::Right),
            })
            .collect();
        assert_eq!(fsn_scene_set_start(scene, walked[3]), FsnStatus::Ok);
        let on = FsnAnytimeOptions {
            previous: walked.as_ptr(),
            n_previous: walked.len(),
            budget_rounds: 1,
            ..o
        };
        let mut buf = vec![start; 256];
        assert_eq!(
            anytime_into(planner, scene, &on, &mut buf, &mut r),
            FsnStatus::Ok,
            "{}",
            last_error()
        );
        assert!(r.valid && r.steps <= a.plan.steps - 3 && buf[0] == walked[3]);
        let mut bad = walked.clone();
        bad[2].y = f64::NAN;
        let b = FsnAnytimeOptions {
            previous: bad.as_ptr(),
            ..on
        };
        assert_eq!(
            anytime_into(planner, scene, &b, &mut buf, &mut r),
            FsnStatus::InvalidInput
        );
        assert!(
            last_error().contains("options.previous[2]"),
            "{}",
            last_error()
        );
        let b = FsnAnytimeOptions {
            previous: std::ptr::null(),
            ..on
        };
        assert_eq!(
            anytime_into(planner, scene, &b, &mut buf, &mut r),
            FsnStatus::NullArgument
        );
        assert_eq!(fsn_scene_set_start(scene, start), FsnStatus::Ok);
        // A horizon: the first steps of the library's plan with the same horizon.
        let cut = FsnAnytimeOptions { horizon: 5, ..o };
        assert_eq!(
            anytime_into(planner, scene, &cut, &mut buf, &mut r),
            FsnStatus::Ok
        );
        let lib_cut = lib
            .plan_anytime(
                &lib_scene,
                &footstepnet::planner::AnytimeOptions {
                    horizon: Some(5),
                    ..rounds(4)
                },
            )
            .unwrap();
        assert!(r.valid && !r.reached && r.steps == 5 && r.n_footsteps == 6);
        assert!(buf[..6]
            .iter()
            .zip(&lib_cut.plan.footsteps)
            .all(|(c, f)| c.x == f.pose.x && c.y == f.pose.y && c.theta == f.pose.theta));
        let too_far = FsnAnytimeOptions {
            horizon: o.max_steps + 1,
            ..o
        };
        assert_eq!(
            anytime_into(planner, scene, &too_far, &mut buf, &mut r),
            FsnStatus::InvalidInput
        );
        assert!(
            last_error().contains("horizon must be in"),
            "{}",
            last_error()
        );
        // Bad options and handles.
        for (kind, ms, what) in [
            (7, 6.0, "budget_kind must be"),
            (FSN_BUDGET_TIME, 0.0, "budget_ms must be in"),
            (FSN_BUDGET_TIME, f64::INFINITY, "budget_ms must be in"),
        ] {
            let bad = FsnAnytimeOptions {
                budget_kind: kind,
                budget_ms: ms,
                ..o
            };
            let st = fsn_plan_anytime(
                planner,
                scene,
                &raw const bad,
                std::ptr::null_mut(),
                0,
                &raw mut r,
            );
            assert_eq!(st, FsnStatus::InvalidInput);
            assert!(last_error().contains(what), "{}", last_error());
        }
        let capped = FsnAnytimeOptions { max_steps: 0, ..o };
        assert_eq!(
            fsn_plan_anytime(
                planner,
                scene,
                &raw const capped,
                std::ptr::null_mut(),
                0,
                &raw mut r
            ),
            FsnStatus::InvalidInput
        );
        assert!(last_error().contains("max_steps"), "{}", last_error());
        assert_eq!(
            fsn_plan_anytime(
                std::ptr::null_mut(),
                scene,
                &raw const o,
                std::ptr::null_mut(),
                0,
                &raw mut r
            ),
            FsnStatus::NullArgument
        );
        assert!(last_error().contains("planner is NULL"));
        assert_eq!(
            fsn_plan_anytime(
                planner,
                scene,
                &raw const o,
                std::ptr::null_mut(),
                0,
                std::ptr::null_mut()
            ),
            FsnStatus::NullArgument
        );
        assert!(last_error().contains("result is NULL"));
        // A start foot inside a robot is bad input unless allowed.
        assert_eq!(
            fsn_scene_add_circle(
                scene,
                FsnCircle {
                    x: -1.2,
                    y: 0.1,
                    radius: 0.05
                }
            ),
            FsnStatus::Ok
        );
        assert_eq!(
            fsn_plan_anytime(
                planner,
                scene,
                &raw const o,
                std::ptr::null_mut(),
                0,
                &raw mut r
            ),
            FsnStatus::InvalidInput
        );
        assert!(last_error().contains("start foot"), "{}", last_error());
        let allowed = FsnAnytimeOptions {
            allow_start_in_obstacle: true,
            ..o
        };
        let mut buf = vec![start; 256];
        assert_eq!(
            anytime_into(planner, scene, &allowed, &mut buf, &mut r),
            FsnStatus::Ok,
            "{}",
            last_error()
        );
        assert!(r.n_footsteps > 1 && buf[0].x == start.x);

        // A target walled in by robots: not an error, no valid plan, problems readable.
        assert_eq!(fsn_scene_clear_obstacles(scene), FsnStatus::Ok);
        assert_eq!(
            fsn_scene_set_start(
                scene,
                FsnFootstep {
                    x: -1.0,
                    y: 0.0,
                    ..start
                }
            ),
            FsnStatus::Ok
        );
        assert_eq!(
            fsn_scene_set_target(scene, FsnFootstep { x: 0.0, ..target }),
            FsnStatus::Ok
        );
        for k in 0..16 {
            let t = std::f64::consts::TAU * f64::from(k) / 16.0;
            let c = FsnCircle {
                x: 0.45 * t.cos(),
                y: 0.45 * t.sin(),
                radius: 0.1,
            };
            assert_eq!(fsn_scene_add_circle(scene, c), FsnStatus::Ok);
        }
        let timed = FsnAnytimeOptions {
            budget_kind: FSN_BUDGET_TIME,
            budget_ms: 30.0,
            ..o
        };
        let mut buf = vec![start; 512];
        assert_eq!(
            anytime_into(planner, scene, &timed, &mut buf, &mut r),
            FsnStatus::Ok
        );
        // No valid plan (the attempt returned may reach the target through the ring).
        assert!(!r.valid && r.n_problems > 0);
        assert_eq!(CStr::from_ptr(r.source).to_str().unwrap(), "none");
        assert!(r.first_valid_ms < 0.0);
        assert!(!fsn_planner_problem(planner, 0).is_null());
        assert!(fsn_planner_problem(planner, r.n_problems).is_null());

        // The roll-out planner in a scene with a polygon: the library's PlanRequest plan.
        let sc2 = new_scene(&lib_scene);
        let mut pr = FsnPlanResult {
            n_footsteps: 0,
            steps: 0,
            reached: false,
            valid: false,
            n_problems: 0,
        };
        let mut buf = vec![start; 256];
        assert_eq!(
            fsn_plan_scene(
                planner,
                sc2,
                std::ptr::null(),
                buf.as_mut_ptr(),
                256,
                &raw mut pr
            ),
            FsnStatus::Ok
        );
        let mut req = footstepnet::planner::PlanRequest::from_scene(&lib_scene);
        req.rollouts = 16;
        let want = lib.plan(&req).unwrap();
        assert_eq!(
            (pr.n_footsteps, pr.valid, pr.reached),
            (want.footsteps.len(), want.valid, want.reached)
        );
        assert_eq!(
            buf[pr.n_footsteps - 1].x,
            want.footsteps.last().unwrap().pose.x
        );

        // forecast_scene: NULLs and a bad scene are statuses.
        let mut f = FsnSceneForecast {
            steps: 0.0,
            method: FsnForecastMethod::Critic,
            in_training_range: false,
        };
        assert_eq!(fsn_forecast_scene(planner, sc2, &raw mut f), FsnStatus::Ok);
        assert_eq!(f.method, FsnForecastMethod::Planner);
        assert_eq!(
            fsn_forecast_scene(planner, sc2, std::ptr::null_mut()),
            FsnStatus::NullArgument
        );
        assert_eq!(
            fsn_forecast_scene(planner, std::ptr::null(), &raw mut f),
            FsnStatus::NullArgument
        );
        assert_eq!(
            fsn_forecast_scene(planner, scene, &raw mut f),
            FsnStatus::Ok
        );
        // A start beside a ball from which every step lands in it: proved, no steps.
        let mut trapped = footstepnet::scene::Scene::new(
            (
                footstepnet::Foot::Left,
                footstepnet::Pose2::new(0.0063, 0.0060, 1.4038),
            ),
            (
                footstepnet::Foot::Right,
                footstepnet::Pose2::new(2.0, 0.0, 0.0),
            ),
        );
        trapped
            .circles
            .push(footstepnet::Circle::new(0.3, 0.0, 0.25));
        let sc3 = new_scene(&trapped);
        assert_eq!(fsn_forecast_scene(planner, sc3, &raw mut f), FsnStatus::Ok);
        assert_eq!(f.method, FsnForecastMethod::Proof);
        assert!(f.steps.is_infinite());
        fsn_scene_free(sc3);

        // forecast_targets: kick spots beside a ball are planned, as the library's
        // forecast_scenes; a bad candidate is named and nothing is written.
        let mut ball = footstepnet::scene::Scene::new(
            (
                footstepnet::Foot::Left,
                footstepnet::Pose2::new(0.0, 0.0, 0.0),
            ),
            (
                footstepnet::Foot::Right,
                footstepnet::Pose2::new(2.0, 0.0, 0.0),
            ),
        );
        ball.circles.push(footstepnet::Circle::new(1.0, 0.0, 0.07));
        let sc4 = new_scene(&ball);
        let spot = |x: f64, y: f64, theta: f64| FsnFootstep {
            x,
            y,
            theta,
            foot: FSN_FOOT_RIGHT,
        };
        let spots = [
            spot(0.85, -0.05, 0.0),
            spot(1.0, 0.15, -std::f64::consts::FRAC_PI_2),
            spot(1.15, 0.05, std::f64::consts::PI),
        ];
        let mut out = [f; 3];
        let mut best = usize::MAX;
        assert_eq!(
            fsn_forecast_targets(
                planner,
                sc4,
                spots.as_ptr(),
                3,
                out.as_mut_ptr(),
                &raw mut best
            ),
            FsnStatus::Ok
        );
        assert!(out.iter().all(|o| o.method == FsnForecastMethod::Planner));
        assert!(out
            .iter()
            .all(|o| o.steps >= out[best].steps && o.steps.fract() == 0.0));
        let scenes: Vec<_> = spots
            .iter()
            .map(|t| {
                let mut s = ball.clone();
                s.target = (
                    footstepnet::Foot::Right,
                    footstepnet::Pose2::new(t.x, t.y, t.theta),
                );
                s
            })
            .collect();
        let (lf, _) = lib.forecast_scenes(&scenes).unwrap();
        assert!(lf.iter().all(|l| l.method == "planner"));
        let bad = [spots[0], spot(f64::NAN, 0.0, 0.0)];
        let mut untouched = [f; 2];
        untouched[0].steps = -7.0;
        assert_eq!(
            fsn_forecast_targets(
                planner,
                sc4,
                bad.as_ptr(),
                2,
                untouched.as_mut_ptr(),
                &raw mut best
            ),
            FsnStatus::InvalidInput
        );
        assert_eq!(untouched[0].steps, -7.0);
        assert!(last_error().contains("targets[1]"), "{}", last_error());
        assert_eq!(
            fsn_forecast_targets(
                planner,
                sc4,
                spots.as_ptr(),
                3,
                std::ptr::null_mut(),
                &raw mut best
            ),
            FsnStatus::NullArgument
        );
        fsn_scene_free(sc4);

        // An assistant for a planner of a loaded model; NULL model is a status.
        let mut model = std::ptr::null_mut();
        assert_eq!(fsn_model_new_default(&raw mut model), FsnStatus::Ok);
        let mut plain = std::ptr::null_mut();
        assert_eq!(fsn_planner_new(model, &raw mut plain), FsnStatus::Ok);
        assert_eq!(
            fsn_planner_set_assistant(plain, std::ptr::null()),
            FsnStatus::NullArgument
        );
        assert_eq!(fsn_planner_set_assistant(plain, model), FsnStatus::Ok);
        fsn_model_free(model);
        fsn_planner_free(plain);

        fsn_scene_free(sc2);
        fsn_scene_free(scene);
        fsn_scene_free(std::ptr::null_mut());
        fsn_planner_free(planner);
    }
}

/// A C user's review (session 13): "unlimited" horizons, far and bad forecast targets,
/// counts past the limits and a model that does not fit are statuses with messages,
/// never an empty "valid" plan, a panic status, a silent number or a read past the array.
#[test]
fn limits_far_targets_and_misfits_are_statuses() {
    unsafe {
        let mut planner = std::ptr::null_mut();
        assert_eq!(fsn_planner_new_default(&raw mut planner), FsnStatus::Ok);
        let (start, target, obstacles) = demo();
        let mut r = FsnPlanResult {
            n_footsteps: 0,
            steps: 0,
            reached: false,
            valid: false,
            n_problems: 0,
        };
        let mut buf = vec![start; 256];
        for rollouts in [1, 16] {
            let mut o = fsn_plan_options_default();
            o.horizon = usize::MAX;
            o.rollouts = rollouts;
            let st = plan_into(
                planner,
                (start, target),
                &obstacles,
                Some(&o),
                &mut buf,
                &mut r,
            );
            assert_eq!(st, FsnStatus::InvalidInput, "rollouts {rollouts}");
            assert!(last_error().contains("horizon must be in 1..=max_steps (200)"));
        }
        // Counts past the limits are refused before the arrays are read (a dangling
        // pointer: reading it would crash).
        let dangling = std::ptr::NonNull::<FsnCircle>::dangling().as_ptr();
        let st = fsn_plan(
            planner,
            start,
            target,
            dangling,
            usize::MAX,
            std::ptr::null(),
            buf.as_mut_ptr(),
            buf.len(),
            &raw mut r,
        );
        assert_eq!(st, FsnStatus::InvalidInput);
        assert!(last_error().contains("at most 4096"), "{}", last_error());
        let mut scene = std::ptr::null_mut();
        assert_eq!(fsn_scene_new(start, target, &raw mut scene), FsnStatus::Ok);
        assert_eq!(
            fsn_scene_add_circles(scene, dangling, usize::MAX - 2),
            FsnStatus::InvalidInput
        );
        let v = std::ptr::NonNull::<FsnPoint>::dangling().as_ptr();
        assert_eq!(
            fsn_scene_add_polygon(scene, v, FSN_MAX_POLYGON_VERTICES + 1),
            FsnStatus::InvalidInput
        );
        assert!(last_error().contains("at most 256"), "{}", last_error());
        // A bad circle's message says so once.
        let nan = [FsnCircle {
            x: f64::NAN,
            y: 0.0,
            radius: 0.1,
        }];
        let st = plan_into(planner, (start, target), &nan, None, &mut buf, &mut r);
        assert_eq!(st, FsnStatus::InvalidInput);
        assert_eq!(
            last_error().matches("invalid input").count(),
            1,
            "{}",
            last_error()
        );
        // A target past the step cap: the scene forecast is a bound, the batch ∞.
        let far = FsnFootstep { x: 60.0, ..target };
        let mut sc = std::ptr::null_mut();
        assert_eq!(fsn_scene_new(start, far, &raw mut sc), FsnStatus::Ok);
        let mut f = FsnSceneForecast {
            steps: 0.0,
            method: FsnForecastMethod::Critic,
            in_training_range: true,
        };
        assert_eq!(fsn_forecast_scene(planner, sc, &raw mut f), FsnStatus::Ok);
        assert_eq!(f.method, FsnForecastMethod::Bound);
        assert!(f.steps.is_infinite() && !f.in_training_range);
        let targets = [far, target];
        let (mut steps, mut q, mut best) = ([0.0; 2], [0.0; 2], 7usize);
        let forecast = |t: &[FsnFootstep], obs: &[FsnCircle], s, q: *mut f64, best| {
            fsn_forecast(
                planner,
                start,
                t.as_ptr(),
                t.len(),
                obs.as_ptr(),
                obs.len(),
                s,
                q,
                best,
            )
        };
        let st = forecast(
            &targets,
            &obstacles,
            steps.as_mut_ptr(),
            q.as_mut_ptr(),
            &raw mut best,
        );
        assert_eq!(st, FsnStatus::Ok);
        assert!(steps[0].is_infinite() && q[0].is_nan() && steps[1].is_finite());
        assert_eq!(best, 1);
        let st = forecast(
            &targets[..1],
            &[],
            steps.as_mut_ptr(),
            q.as_mut_ptr(),
            &raw mut best,
        );
        assert_eq!(st, FsnStatus::Ok);
        assert_eq!(best, usize::MAX, "no finite forecast: no best");
        // Checked as a scene: a start on a circle, a target past ±10 km.
        let on_start = [FsnCircle {
            x: start.x,
            y: start.y,
            radius: 0.1,
        }];
        let st = forecast(
            &targets[1..],
            &on_start,
            steps.as_mut_ptr(),
            q.as_mut_ptr(),
            &raw mut best,
        );
        assert_eq!(st, FsnStatus::InvalidInput);
        assert!(last_error().contains("start foot"), "{}", last_error());
        let huge = [FsnFootstep { x: 1e300, ..target }];
        let st = forecast(
            &huge,
            &[],
            steps.as_mut_ptr(),
            q.as_mut_ptr(),
            &raw mut best,
        );
        assert_eq!(st, FsnStatus::InvalidInput);
        assert!(last_error().contains("target 0 pose"), "{}", last_error());
        // An assistant for another robot is a model that does not fit.
        let dir = crate_dir().join("../../models/nao-like");
        let dir = std::ffi::CString::new(dir.to_str().unwrap()).unwrap();
        let mut nao = std::ptr::null_mut();
        assert_eq!(fsn_model_load(dir.as_ptr(), &raw mut nao), FsnStatus::Ok);
        assert_eq!(fsn_planner_set_assistant(planner, nao), FsnStatus::Model);
        assert!(last_error().contains("another robot"), "{}", last_error());
        fsn_model_free(nao);
        fsn_scene_free(sc);
        fsn_scene_free(scene);
        fsn_planner_free(planner);
    }
}
