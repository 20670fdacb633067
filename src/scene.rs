//! A planning scene: where the robot stands, where its foot must go, and every obstacle
//! (circles and convex polygons), with its JSON file format.
//!
//! # The scene file (JSON)
//! ```json
//! {
//!   "start":  {"foot": "left",  "pose": [-1.0, 0.4, 0.0]},
//!   "target": {"foot": "right", "pose": [0.0, 0.0, 0.0]},
//!   "circles":  [{"center": [-0.5, 0.2], "radius": 0.1}],
//!   "polygons": [[[0.3, -0.6], [0.4, -0.6], [0.4, 0.6], [0.3, 0.6]]]
//! }
//! ```
//! Poses are `[x, y, θ]` in metres and **radians** in the world frame; `foot` is the
//! current support foot (`start`) and the foot that must end on the target (`target`).
//! `circles` and `polygons` may be omitted (no obstacle of that kind), and so may
//! `start` and `target` where they are given beside the file ([`Scene::from_json_with`]).
//! A polygon is its vertex list, convex, in either orientation (a closed ring is taken
//! as the open one). Unknown keys are errors, and so are
//! non-finite numbers, negative radii and non-convex or degenerate polygons.
//!
//! # Example
//! ```
//! use footstepnet::scene::Scene;
//! let s = Scene::from_json(r#"{"start": {"foot": "left", "pose": [-1, 0.4, 0]},
//!     "target": {"foot": "right", "pose": [0, 0, 0]},
//!     "polygons": [[[-0.6, -0.3], [-0.5, -0.3], [-0.5, 0.3]]]}"#).unwrap();
//! assert_eq!(s.polygons.len(), 1);
//! assert!(Scene::from_json(r#"{"start": {"foot": "left", "pose": [0, 0]}}"#).is_err());
//! ```

use crate::error::{Error, Result};
use crate::geom::{foot_collides, Circle, CollisionModel, ConvexPolygon, Foot, Pose2, Real, Vec2};
use crate::robot::RobotConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Largest coordinate accepted anywhere in a scene, m. Far beyond any field, small
/// enough that footstep arithmetic keeps millimetre precision in f64.
pub const MAX_COORDINATE: Real = crate::geom::MAX_COORDINATE;

/// Most obstacles (circles and polygons together) in one scene.
pub const MAX_OBSTACLES: usize = 4096;

/// Largest clearance [`Scene::inflated`] takes, m: a margin, not a way to grow
/// obstacles without bound (radii stay within the circles' own limit).
pub const MAX_CLEARANCE: Real = 1.0;

/// A planning problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The current support foot and its world pose.
    pub start: (Foot, Pose2),
    /// The foot that must end on the target, and the target pose.
    pub target: (Foot, Pose2),
    /// Circular obstacles.
    pub circles: Vec<Circle>,
    /// Convex polygonal obstacles.
    pub polygons: Vec<ConvexPolygon>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FootFile {
    foot: Foot,
    #[serde(with = "pose_array")]
    pose: Pose2,
}

/// A pose as the files write it, `[x, y, θ]` (serde `with` module: scene files and the
/// footsteps of plans).
pub(crate) mod pose_array {
    use crate::geom::{Pose2, Real};
    use serde::{Deserializer, Serialize, Serializer};

    pub(crate) fn serialize<S: Serializer>(p: &Pose2, s: S) -> Result<S::Ok, S::Error> {
        [p.x, p.y, p.theta].serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Pose2, D::Error> {
        let [x, y, theta]: [Real; 3] = super::numbers::<_, 3>(d)?;
        Ok(Pose2::new(x, y, theta))
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CircleFile {
    #[serde(deserialize_with = "numbers::<_, 2>")]
    center: [Real; 2],
    radius: Real,
}

/// An array of exactly `N` numbers, with a message saying how many were given (serde's
/// own says "trailing characters" for one too many).
fn numbers<'de, D: serde::Deserializer<'de>, const N: usize>(
    d: D,
) -> std::result::Result<[Real; N], D::Error> {
    let v: Vec<Real> = Vec::deserialize(d)?;
    v.as_slice().try_into().map_err(|_| {
        serde::de::Error::custom(format!(
            "expected an array of {N} numbers ({}), got {}",
            if N == 3 { "x, y, theta" } else { "x, y" },
            v.len()
        ))
    })
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    // Optional when the caller gives them (`Scene::from_json_with`).
    #[serde(default)]
    start: Option<FootFile>,
    #[serde(default)]
    target: Option<FootFile>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    circles: Vec<CircleFile>,
    // Raw vertex lists, checked one by one so that an error names its polygon.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    polygons: Vec<Vec<Vec<Real>>>,
}

impl SceneFile {
    /// The scene, its numbers checked; `start` and `target` replace the file's.
    fn into_scene(
        self,
        start: Option<(Foot, Pose2)>,
        target: Option<(Foot, Pose2)>,
    ) -> Result<Scene> {
        let pose = |name: &str, given: Option<(Foot, Pose2)>, file: Option<FootFile>| match (
            given, file,
        ) {
            (Some(g), _) => Ok(g),
            (None, Some(f)) => Ok((f.foot, f.pose)),
            (None, None) => Err(Error::InvalidInput(format!(
                "scene: missing field `{name}` (none given beside the file either)"
            ))),
        };
        let s = Scene {
            start: pose("start", start, self.start)?,
            target: pose("target", target, self.target)?,
            circles: self
                .circles
                .iter()
                .map(|c| Circle::new(c.center[0], c.center[1], c.radius))
                .collect(),
            polygons: self
                .polygons
                .iter()
                .enumerate()
                .map(|(i, p)| polygon_from_file(i, p))
                .collect::<Result<_>>()?,
        };
        s.check_numbers()?;
        Ok(s)
    }
}

impl From<&Scene> for SceneFile {
    fn from(s: &Scene) -> Self {
        let ff = |(foot, pose): (Foot, Pose2)| FootFile { foot, pose };
        SceneFile {
            start: Some(ff(s.start)),
            target: Some(ff(s.target)),
            circles: s
                .circles
                .iter()
                .map(|c| CircleFile {
                    center: [c.center.x, c.center.y],
                    radius: c.radius,
                })
                .collect(),
            polygons: s
                .polygons
                .iter()
                .map(|p| p.vertices().iter().map(|v| vec![v.x, v.y]).collect())
                .collect(),
        }
    }
}

/// The scene file's shape (module docs), so that a scene can sit inside a caller's own
/// serde document. Deserializing checks what [`Scene::from_json`] checks, except that
/// it takes any serde form of an object (a JSON array of the fields too).
impl Serialize for Scene {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        SceneFile::from(self).serialize(s)
    }
}

impl<'de> Deserialize<'de> for Scene {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let f = SceneFile::deserialize(d)?;
        if f.start.is_none() {
            return Err(serde::de::Error::missing_field("start"));
        }
        if f.target.is_none() {
            return Err(serde::de::Error::missing_field("target"));
        }
        f.into_scene(None, None)
            .map_err(|e| serde::de::Error::custom(e.detail()))
    }
}

impl Scene {
    /// A scene without obstacles.
    #[must_use]
    pub fn new(start: (Foot, Pose2), target: (Foot, Pose2)) -> Self {
        Self {
            start,
            target,
            circles: Vec::new(),
            polygons: Vec::new(),
        }
    }

    /// Adds a circle after checking it as [`Scene::check_numbers`] would (finite, a
    /// non-negative radius, within ±[`MAX_COORDINATE`], at most [`MAX_OBSTACLES`]
    /// obstacles); the scene is unchanged on error.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the circle by its index.
    pub fn add_circle(&mut self, c: Circle) -> Result<()> {
        self.check_room()?;
        check_circle(self.circles.len(), &c)?;
        self.circles.push(c);
        Ok(())
    }

    /// Builds a polygon from its vertices ([`ConvexPolygon::new`]: convex, in either
    /// orientation) and adds it after the checks of [`Scene::check_numbers`]; the scene
    /// is unchanged on error.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the polygon by its index and what is wrong.
    pub fn add_polygon(&mut self, vertices: Vec<Vec2>) -> Result<()> {
        self.check_room()?;
        let i = self.polygons.len();
        let p = ConvexPolygon::new(vertices)
            .map_err(|e| Error::InvalidInput(format!("polygon {i}: {}", e.detail())))?;
        self.polygons.push(p);
        Ok(())
    }

    fn check_room(&self) -> Result<()> {
        if self.obstacle_count() >= MAX_OBSTACLES {
            return Err(Error::InvalidInput(format!(
                "a scene may hold at most {MAX_OBSTACLES} obstacles"
            )));
        }
        Ok(())
    }

    /// The scene with every obstacle grown by `clearance` metres (circles' radii, and
    /// polygons' edges moved out: [`ConvexPolygon::inflated`]): a plan valid in it keeps
    /// every footstep at least `clearance` from every obstacle of this one (a safety
    /// margin for a robot whose steps land a little off). The start and the target are
    /// unchanged; they may then overlap a grown obstacle, which planning reports.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for a clearance outside `[0, MAX_CLEARANCE]` or not finite.
    pub fn inflated(&self, clearance: Real) -> Result<Self> {
        if !(clearance.is_finite() && (0.0..=MAX_CLEARANCE).contains(&clearance)) {
            return Err(Error::InvalidInput(format!(
                "the clearance must be within 0..={MAX_CLEARANCE} m, got {clearance}"
            )));
        }
        Ok(Self {
            start: self.start,
            target: self.target,
            circles: self
                .circles
                .iter()
                .map(|c| Circle {
                    center: c.center,
                    radius: c.radius + clearance,
                })
                .collect(),
            polygons: self
                .polygons
                .iter()
                .map(|p| p.inflated(clearance))
                .collect::<Result<_>>()?,
        })
    }

    /// Number of obstacles of both kinds.
    #[must_use]
    pub fn obstacle_count(&self) -> usize {
        self.circles.len() + self.polygons.len()
    }

    /// Parses a scene file's text (format in the module docs) and checks its numbers.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming what is malformed or out of range.
    pub fn from_json(text: &str) -> Result<Self> {
        Self::from_json_with(text, None, None)
    }

    /// [`Scene::from_json`] with a start and a target given beside the file: each given
    /// one replaces the file's, and a file may then leave it out (a file of obstacles
    /// only, from a world model, with the robot's pose and target given apart).
    ///
    /// # Errors
    /// As [`Scene::from_json`]; a start or target in neither is named.
    pub fn from_json_with(
        text: &str,
        start: Option<(Foot, Pose2)>,
        target: Option<(Foot, Pose2)>,
    ) -> Result<Self> {
        // An object, as documented (serde would also take the fields as an array).
        if !text.trim_start().starts_with('{') {
            return Err(Error::InvalidInput(
                "scene: expected a JSON object {\"start\": ..., \"target\": ..., \"circles\": [...], \"polygons\": [...]}".into(),
            ));
        }
        let f: SceneFile =
            serde_json::from_str(text).map_err(|e| Error::InvalidInput(format!("scene: {e}")))?;
        f.into_scene(start, target)
    }

    /// The scene file's text (pretty JSON).
    #[must_use]
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&SceneFile::from(self)).expect("scene serializes")
    }

    /// Reads a scene file.
    ///
    /// # Errors
    /// [`Error::Io`] when unreadable, [`Error::Format`] naming the file and what is wrong.
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_with(path, None, None)
    }

    /// [`Scene::load`] with a start and a target given beside the file
    /// ([`Scene::from_json_with`]).
    ///
    /// # Errors
    /// As [`Scene::load`].
    pub fn load_with(
        path: &Path,
        start: Option<(Foot, Pose2)>,
        target: Option<(Foot, Pose2)>,
    ) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_json_with(&text, start, target).map_err(|e| Error::Format {
            path: path.to_owned(),
            reason: e.detail(),
        })
    }

    /// Writes the scene file atomically (a temporary file renamed over `path`).
    ///
    /// # Errors
    /// [`Error::Io`].
    pub fn save(&self, path: &Path) -> Result<()> {
        crate::error::write_atomic(path, self.to_json().as_bytes())
    }

    /// Finite numbers within ±[`MAX_COORDINATE`], non-negative radii, at most
    /// [`MAX_OBSTACLES`] obstacles. (Polygons validate themselves when built.)
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the number.
    pub fn check_numbers(&self) -> Result<()> {
        check_numbers(self.start, self.target, &self.circles, &self.polygons)
    }

    /// [`Scene::check_numbers`], then that the start foot is clear of every obstacle
    /// (unless `allow_start_in_obstacle`) and that the target is not blocked: the target
    /// foot may cut an obstacle a little, since any pose within the distance tolerance
    /// counts, but not so much that the foot shrunk by half the tolerance on every side
    /// meets it ([`crate::env::target_blocked`]).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] naming the obstacle.
    pub fn validate(&self, robot: &RobotConfig, allow_start_in_obstacle: bool) -> Result<()> {
        validate_parts(
            robot,
            (self.start, self.target),
            &self.circles,
            &self.polygons,
            allow_start_in_obstacle,
        )
    }

    /// Does a foot at `pose` overlap any obstacle (exact tests)?
    #[inline]
    #[must_use]
    pub fn foot_collides(&self, robot: &RobotConfig, pose: Pose2) -> bool {
        foot_collides_any(robot, pose, &self.circles, &self.polygons)
    }

    /// The box a plan is searched in before `margin` is added: the start, the target and
    /// every obstacle that reaches into the box grown by `margin` — taken in until no
    /// more does, so a wall of touching obstacles is taken in whole, and one ball 100 m
    /// away is not (no footstep within `margin` of the box can touch it: it cannot
    /// change a plan there, only the size of the grids built over the box).
    #[must_use]
    pub fn planning_bounds(&self, margin: Real) -> (Vec2, Vec2) {
        planning_bounds(
            self.start.1.position(),
            self.target.1.position(),
            &self.circles,
            &self.polygons,
            margin,
        )
    }

    /// The axis-aligned box holding the start, the target and every obstacle:
    /// `(min, max)` corners.
    #[must_use]
    pub fn bounds(&self) -> (Vec2, Vec2) {
        let mut lo = Vec2::new(Real::INFINITY, Real::INFINITY);
        let mut hi = Vec2::new(Real::NEG_INFINITY, Real::NEG_INFINITY);
        let mut add = |p: Vec2, r: Real| {
            lo = Vec2::new(lo.x.min(p.x - r), lo.y.min(p.y - r));
            hi = Vec2::new(hi.x.max(p.x + r), hi.y.max(p.y + r));
        };
        add(self.start.1.position(), 0.0);
        add(self.target.1.position(), 0.0);
        for c in &self.circles {
            add(c.center, c.radius);
        }
        for p in &self.polygons {
            for &v in p.vertices() {
                add(v, 0.0);
            }
        }
        (lo, hi)
    }
}

/// [`Scene::planning_bounds`] of a start and target position among obstacles.
#[must_use]
pub fn planning_bounds(
    s: Vec2,
    t: Vec2,
    circles: &[Circle],
    polygons: &[ConvexPolygon],
    margin: Real,
) -> (Vec2, Vec2) {
    let mut lo = Vec2::new(s.x.min(t.x), s.y.min(t.y));
    let mut hi = Vec2::new(s.x.max(t.x), s.y.max(t.y));
    let mut boxes: Vec<(Vec2, Vec2)> = circles
        .iter()
        .map(|c| {
            let r = Vec2::new(c.radius, c.radius);
            (c.center - r, c.center + r)
        })
        .chain(polygons.iter().map(ConvexPolygon::bounding_box))
        .collect();
    loop {
        let before = boxes.len();
        boxes.retain(|&(a, b)| {
            let near = a.x <= hi.x + margin
                && b.x >= lo.x - margin
                && a.y <= hi.y + margin
                && b.y >= lo.y - margin;
            if near {
                lo = Vec2::new(lo.x.min(a.x), lo.y.min(a.y));
                hi = Vec2::new(hi.x.max(b.x), hi.y.max(b.y));
            }
            !near
        });
        if boxes.len() == before {
            return (lo, hi);
        }
    }
}

/// [`Scene::check_numbers`] on a scene's parts.
fn check_numbers(
    start: (Foot, Pose2),
    target: (Foot, Pose2),
    circles: &[Circle],
    polygons: &[ConvexPolygon],
) -> Result<()> {
    crate::geom::check_pose("start pose", start.1)?;
    crate::geom::check_pose("target pose", target.1)?;
    if circles.len() + polygons.len() > MAX_OBSTACLES {
        return Err(Error::InvalidInput(format!(
            "a scene may hold at most {MAX_OBSTACLES} obstacles, got {}",
            circles.len() + polygons.len()
        )));
    }
    for (i, c) in circles.iter().enumerate() {
        check_circle(i, c)?;
    }
    // Polygons are within range by construction (`ConvexPolygon::new` refuses a vertex
    // past ±MAX_COORDINATE).
    Ok(())
}

/// Circle `i` of a scene: valid and within range.
fn check_circle(i: usize, c: &Circle) -> Result<()> {
    c.validate()
        .map_err(|e| Error::InvalidInput(format!("circle {i}: {}", e.detail())))?;
    if c.center.x.abs() > MAX_COORDINATE
        || c.center.y.abs() > MAX_COORDINATE
        || c.radius > MAX_COORDINATE
    {
        return Err(Error::InvalidInput(format!(
            "circle {i}: numbers must be within ±{MAX_COORDINATE} m"
        )));
    }
    Ok(())
}

/// Polygon `i` of a scene file from its vertex lists, errors naming it.
fn polygon_from_file(i: usize, p: &[Vec<Real>]) -> Result<ConvexPolygon> {
    let v = crate::geom::polygon::vertices_from_lists(p).map_err(|(k, n)| {
        Error::InvalidInput(format!(
            "scene: polygon {i}: vertex {k}: expected 2 numbers (x, y), got {n}"
        ))
    })?;
    ConvexPolygon::new(v)
        .map_err(|e| Error::InvalidInput(format!("scene: polygon {i}: {}", e.detail())))
}

/// [`Scene::validate`] on a scene's parts (`(start, target)` and the obstacles), for
/// callers that hold them apart, such as [`crate::planner::PlanRequest::validate`].
///
/// # Errors
/// [`Error::InvalidInput`] naming the number or the obstacle.
pub fn validate_parts(
    robot: &RobotConfig,
    (start, target): ((Foot, Pose2), (Foot, Pose2)),
    circles: &[Circle],
    polygons: &[ConvexPolygon],
    allow_start_in_obstacle: bool,
) -> Result<()> {
    check_numbers(start, target, circles, polygons)?;
    let (l, w) = (robot.foot_length, robot.foot_width);
    let p = start.1;
    let t = target.1;
    let m = robot.distance_tolerance;
    let (sl, sw) = ((l - m).max(0.0), (w - m).max(0.0));
    for (i, o) in circles.iter().enumerate() {
        if !allow_start_in_obstacle && foot_collides(p, l, w, o, CollisionModel::Exact) {
            return Err(Error::InvalidInput(format!(
                "the start foot at ({:.3}, {:.3}) overlaps obstacle {i} (centre ({:.3}, {:.3}), radius {:.3})",
                p.x, p.y, o.center.x, o.center.y, o.radius
            )));
        }
        if crate::env::target_blocked(t, robot, o) {
            return Err(Error::InvalidInput(format!(
                "the target foot at ({:.3}, {:.3}) overlaps obstacle {i} (centre ({:.3}, {:.3}), radius {:.3}) so much that no pose within the distance tolerance is clear",
                t.x, t.y, o.center.x, o.center.y, o.radius
            )));
        }
    }
    for (i, o) in polygons.iter().enumerate() {
        if !allow_start_in_obstacle && o.foot_collides(p, l, w) {
            return Err(Error::InvalidInput(format!(
                "the start foot at ({:.3}, {:.3}) overlaps polygon {i}",
                p.x, p.y
            )));
        }
        if o.foot_collides(t, sl, sw) {
            return Err(Error::InvalidInput(format!(
                "the target foot at ({:.3}, {:.3}) overlaps polygon {i} so much that no pose within the distance tolerance is clear",
                t.x, t.y
            )));
        }
    }
    Ok(())
}

/// The first obstacle a foot at `pose` overlaps, named as the problems and errors name
/// it ("obstacle 2" for a circle, "polygon 0"); `None` when it is clear.
#[must_use]
pub fn foot_hit(
    robot: &RobotConfig,
    pose: Pose2,
    circles: &[Circle],
    polygons: &[ConvexPolygon],
) -> Option<String> {
    let one =
        |c: &Circle| foot_collides_in::<ConvexPolygon>(robot, pose, std::slice::from_ref(c), &[]);
    if let Some(i) = circles.iter().position(one) {
        return Some(format!("obstacle {i}"));
    }
    polygons
        .iter()
        .position(|p| foot_collides_in(robot, pose, &[], std::slice::from_ref(p)))
        .map(|i| format!("polygon {i}"))
}

/// Does a foot at `pose` overlap any of these obstacles (exact tests)?
#[must_use]
pub fn foot_collides_any(
    robot: &RobotConfig,
    pose: Pose2,
    circles: &[Circle],
    polygons: &[ConvexPolygon],
) -> bool {
    foot_collides_in(robot, pose, circles, polygons)
}

/// [`foot_collides_any`] over polygons held by value or by reference ([`Near`]'s).
#[inline]
fn foot_collides_in<P: std::borrow::Borrow<ConvexPolygon>>(
    robot: &RobotConfig,
    pose: Pose2,
    circles: &[Circle],
    polygons: &[P],
) -> bool {
    let (s, c) = pose.theta.sin_cos();
    let (l, w) = (robot.foot_length, robot.foot_width);
    circles
        .iter()
        .any(|o| crate::geom::rect_circle_intersect_trig(pose, s, c, l, w, o))
        || polygons
            .iter()
            .map(std::borrow::Borrow::borrow)
            .any(|p: &ConvexPolygon| {
                crate::geom::rect_circle_intersect_trig(pose, s, c, l, w, &p.bounding_circle())
                    && p.foot_collides_trig(pose, s, c, l, w)
            })
}

/// The obstacles within reach of a neighbourhood: a broad phase for the many foot tests
/// around one footstep (the collision guard's 128 candidates, a lattice expansion's 125
/// successors). In a crowded scene ([`Near::crowded`]) [`Near::gather`] keeps every
/// obstacle that a foot centred within `reach` of a point could touch, and
/// [`Near::foot_collides`] tests only those, a handful instead of the scene's thousands;
/// otherwise both work on the whole scene. The same answer either way, for a foot
/// centred within the gathered reach. The buffers are reused from one gather to the
/// next.
#[derive(Debug)]
pub(crate) struct Near<'a> {
    all: (&'a [Circle], &'a [ConvexPolygon]),
    crowded: bool,
    circles: Vec<Circle>,
    polygons: Vec<&'a ConvexPolygon>,
}

impl<'a> Near<'a> {
    /// Scenes with at most this many obstacles are tested whole (gathering costs more).
    const WORTH_IT: usize = 16;

    /// Is a scene of `obstacles` (circles and polygons) crowded: past [`Near::WORTH_IT`],
    /// where each foot test over the whole scene is costly (the broad phase pays, and
    /// the planners read the clock more often)?
    pub(crate) fn crowded(obstacles: usize) -> bool {
        obstacles > Self::WORTH_IT
    }

    /// The broad phase over these obstacles (nothing gathered yet).
    pub(crate) fn new(circles: &'a [Circle], polygons: &'a [ConvexPolygon]) -> Self {
        Self {
            all: (circles, polygons),
            crowded: Self::crowded(circles.len() + polygons.len()),
            circles: Vec::new(),
            polygons: Vec::new(),
        }
    }

    /// In a crowded scene, keeps the obstacles that a foot (`robot`'s) centred within
    /// `reach()` of `at` could touch: a foot lies within half its diagonal of its centre,
    /// so a circle (a polygon's bounding circle) farther than `reach` plus half the
    /// diagonal plus its radius from `at` touches none. The bound is widened by a relative
    /// 1e-9 against rounding. `reach` is not called otherwise (the common case pays nothing).
    pub(crate) fn gather(&mut self, robot: &RobotConfig, at: Vec2, reach: impl FnOnce() -> Real) {
        if !self.crowded {
            return;
        }
        let reach = reach();
        let half_diag = 0.5 * robot.foot_length.hypot(robot.foot_width);
        let within = |c: &Circle| {
            let r = (reach + half_diag + c.radius) * (1.0 + 1e-9) + 1e-12;
            let d = c.center - at;
            d.x * d.x + d.y * d.y < r * r
        };
        let (circles, polygons) = self.all;
        self.circles.clear();
        self.circles
            .extend(circles.iter().filter(|c| within(c)).copied());
        self.polygons.clear();
        self.polygons
            .extend(polygons.iter().filter(|p| within(&p.bounding_circle())));
    }

    /// [`foot_collides_any`] for a foot centred within the gathered reach: over the
    /// gathered obstacles in a crowded scene, over the whole scene otherwise.
    pub(crate) fn foot_collides(&self, robot: &RobotConfig, pose: Pose2) -> bool {
        if self.crowded {
            foot_collides_in(robot, pose, &self.circles, &self.polygons)
        } else {
            foot_collides_in(robot, pose, self.all.0, self.all.1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene inside a caller's own serde document: the file's shape, the file's checks.
    #[test]
    fn a_scene_serializes_inside_another_document() {
        #[derive(Serialize, Deserialize, PartialEq, Debug)]
        struct Job {
            name: String,
            scene: Scene,
        }
        let mut scene = Scene::new(
            (Foot::Left, Pose2::new(-1.0, 0.4, 0.0)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.5)),
        );
        scene.add_circle(Circle::new(-0.5, 0.2, 0.1)).unwrap();
        scene
            .add_polygon(vec![
                Vec2::new(0.3, -0.6),
                Vec2::new(0.4, -0.6),
                Vec2::new(0.4, 0.6),
            ])
            .unwrap();
        let job = Job {
            name: "kick-off".into(),
            scene,
        };
        let v = serde_json::to_value(&job).unwrap();
        assert_eq!(
            v["scene"]["start"]["pose"],
            serde_json::json!([-1.0, 0.4, 0.0])
        );
        let as_file: serde_json::Value = serde_json::from_str(&job.scene.to_json()).unwrap();
        assert_eq!(v["scene"], as_file);
        assert_eq!(serde_json::from_value::<Job>(v.clone()).unwrap(), job);
        let mut bad = v.clone();
        bad["scene"]["polygons"][0] = serde_json::json!([[0, 0], [1, 0], [2, 0]]);
        let e = serde_json::from_value::<Job>(bad).unwrap_err().to_string();
        assert!(e.starts_with("scene: polygon 0:"), "{e}");
        let mut bad = v.clone();
        bad["scene"]["circles"][0]["radius"] = (-0.1).into();
        assert!(serde_json::from_value::<Job>(bad).is_err());
        let mut bad = v;
        bad["scene"].as_object_mut().unwrap().remove("start");
        let e = serde_json::from_value::<Job>(bad).unwrap_err().to_string();
        assert!(e.contains("missing field `start`"), "{e}");
    }

    /// A file of obstacles only takes its start and target from beside it; one given
    /// beside a full file replaces the file's; one in neither is named; a pose of the
    /// wrong length says how many numbers it had.
    #[test]
    fn start_and_target_beside_the_file() {
        let obstacles = r#"{"circles": [{"center": [0.5, 0.0], "radius": 0.1}]}"#;
        let st = (Foot::Left, Pose2::new(0.0, 0.0, 0.0));
        let tg = (Foot::Right, Pose2::new(1.0, 0.2, 0.5));
        let s = Scene::from_json_with(obstacles, Some(st), Some(tg)).unwrap();
        assert_eq!((s.start, s.target, s.circles.len()), (st, tg, 1));
        let e = Scene::from_json_with(obstacles, Some(st), None).unwrap_err();
        assert!(e.to_string().contains("missing field `target`"), "{e}");
        assert!(Scene::from_json(obstacles)
            .unwrap_err()
            .to_string()
            .contains("`start`"));
        let full = Scene::from_json_with(obstacles, Some(st), Some(tg))
            .unwrap()
            .to_json();
        let other = (Foot::Left, Pose2::new(-1.0, 0.0, 0.0));
        let s = Scene::from_json_with(&full, Some(other), None).unwrap();
        assert_eq!((s.start, s.target), (other, tg));
        for (bad, want) in [
            (
                r#""pose": [0, 0, 0, 0]"#,
                "expected an array of 3 numbers (x, y, theta), got 4",
            ),
            (
                r#""pose": [0, 0]"#,
                "expected an array of 3 numbers (x, y, theta), got 2",
            ),
        ] {
            // The start's pose (the file's first array) replaced by a bad one.
            let first = &full[full.find(r#""pose""#).unwrap()..=full.find(']').unwrap()];
            let text = full.replacen(first, bad, 1);
            let e = Scene::from_json(&text).unwrap_err().to_string();
            assert!(e.contains(want), "{e}");
        }
        let e = Scene::from_json_with(
            r#"{"circles": [{"center": [0.5], "radius": 0.1}]}"#,
            Some(st),
            Some(tg),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("expected an array of 2 numbers (x, y), got 1"),
            "{e}"
        );
    }

    /// The broad phase answers as the whole scene does, for every foot within its reach,
    /// on a crowded random field (circles and polygons, touching feet included).
    #[test]
    fn near_obstacles_answer_as_the_whole_scene() {
        use rand::{Rng, SeedableRng};
        let robot = RobotConfig::default();
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
        let circles: Vec<Circle> = (0..600)
            .map(|_| {
                Circle::new(
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(0.0..0.06),
                )
            })
            .collect();
        let polygons: Vec<ConvexPolygon> = (0..40)
            .map(|_| {
                let (x, y) = (rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0));
                ConvexPolygon::from_box(x, y, x + rng.random_range(0.01..0.3), y + 0.02).unwrap()
            })
            .collect();
        let mut near = Near::new(&circles, &polygons);
        let (mut hits, mut kept) = (0, 0);
        for _ in 0..300 {
            let at = Vec2::new(rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5));
            let reach = rng.random_range(0.0..0.3);
            near.gather(&robot, at, || reach);
            kept += near.circles.len() + near.polygons.len();
            for _ in 0..50 {
                let (r, a) = (
                    reach * rng.random::<f64>().sqrt(),
                    rng.random_range(-3.2f64..3.2),
                );
                let pose = Pose2::new(
                    at.x + r * a.cos(),
                    at.y + r * a.sin(),
                    rng.random_range(-3.2..3.2),
                );
                let whole = foot_collides_any(&robot, pose, &circles, &polygons);
                assert_eq!(near.foot_collides(&robot, pose), whole, "{pose:?}");
                hits += usize::from(whole);
            }
        }
        // Both answers occur, and the broad phase keeps a small share of the scene.
        assert!(hits > 1000 && hits < 14000, "{hits}");
        assert!(kept < 300 * 640 / 10, "{kept}");
    }

    /// An inflated scene's valid footsteps keep the clearance to the original obstacles;
    /// bad clearances are errors.
    #[test]
    fn inflation_keeps_the_clearance() {
        use rand::{Rng, SeedableRng};
        let s = demo();
        let robot = RobotConfig::default();
        let c = 0.05;
        let big = s.inflated(c).unwrap();
        assert_eq!(big.circles[0].radius, s.circles[0].radius + c);
        let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
        let mut clear = 0;
        for _ in 0..20000 {
            let pose = Pose2::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-3.2..3.2),
            );
            if foot_collides_any(&robot, pose, &big.circles, &big.polygons) {
                continue;
            }
            clear += 1;
            // Clear of the grown obstacles is `c` from the original ones: the foot moved
            // by less than `c` in any direction still misses them.
            for k in 0..8 {
                let a = Real::from(k) * std::f64::consts::FRAC_PI_4;
                let p = Pose2::new(
                    pose.x + 0.999 * c * a.cos(),
                    pose.y + 0.999 * c * a.sin(),
                    pose.theta,
                );
                assert!(
                    !foot_collides_any(&robot, p, &s.circles, &s.polygons),
                    "{p:?}"
                );
            }
        }
        assert!(clear > 1000, "{clear}");
        for bad in [-0.01, f64::NAN, 1.5] {
            let e = s.inflated(bad).unwrap_err().to_string();
            assert!(e.contains("clearance"), "{e}");
        }
    }

    fn demo() -> Scene {
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(-1.0, 0.4, 0.0)),
            (Foot::Right, Pose2::new(0.0, 0.0, 0.5)),
        );
        s.circles.push(Circle::new(-0.5, 0.2, 0.1));
        s.polygons
            .push(ConvexPolygon::from_box(0.3, -0.6, 0.4, 0.6).unwrap());
        s
    }

    #[test]
    fn json_round_trip_and_file() {
        let s = demo();
        let back = Scene::from_json(&s.to_json()).unwrap();
        assert_eq!(back, s);
        let dir = crate::testutil::temp_dir("scene");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.json");
        s.save(&path).unwrap();
        assert_eq!(Scene::load(&path).unwrap(), s);
        std::fs::write(&path, "{\"start\": 3}").unwrap();
        let e = Scene::load(&path).unwrap_err().to_string();
        assert!(e.contains("s.json") && e.contains("line 1"), "{e}");
    }

    /// The planning box takes in what reaches into it, transitively (a wall of touching
    /// circles whole), and leaves out a ball far away.
    #[test]
    fn the_planning_box_leaves_out_what_is_far() {
        let mut s = Scene::new(
            (Foot::Left, Pose2::new(0.0, 0.0, 0.0)),
            (Foot::Right, Pose2::new(1.0, 0.0, 0.0)),
        );
        s.circles.push(Circle::new(100.0, 100.0, 0.1));
        // A chain: the first reaches the box grown by 0.5 m, each next one the last.
        for k in 0..4 {
            s.circles
                .push(Circle::new(0.5, 0.6 + 0.45 * f64::from(k), 0.2));
        }
        let (lo, hi) = s.planning_bounds(0.5);
        assert!((hi.y - (0.6 + 0.45 * 3.0 + 0.2)).abs() < 1e-12, "{hi:?}");
        assert!(hi.x < 2.0 && lo.x > -1.0 && lo.y > -1.0, "{lo:?} {hi:?}");
        // All of it with a margin wide enough to reach the far ball's box.
        let (_, hi) = s.planning_bounds(150.0);
        assert!(hi.x >= 100.1, "{hi:?}");
        assert_eq!(s.planning_bounds(0.5).0, s.bounds().0);
    }

    #[test]
    fn bad_scenes_are_named() {
        let err = |t: &str| Scene::from_json(t).unwrap_err().to_string();
        let ok = r#""start": {"foot": "left", "pose": [0, 0, 0]}, "target": {"foot": "right", "pose": [1, 0, 0]}"#;
        assert!(err(&format!("{{{ok}, \"walls\": []}}")).contains("unknown field `walls`"));
        assert!(err(&format!(
            "{{{ok}, \"circles\": [{{\"center\": [0, 1], \"radius\": -1}}]}}"
        ))
        .contains("circle 0"));
        assert!(err(&format!("{{{ok}, \"polygons\": [[[0, 0], [1, 1]]]}}")).contains("at least 3"));
        // A bad polygon is named by its index, as a bad circle is.
        let tri = "[[2, 2], [3, 2], [3, 3]]";
        let e = err(&format!(
            "{{{ok}, \"polygons\": [{tri}, [[0, 0], [1, 1], [1, 0], [0, 1]]]}}"
        ));
        assert!(e.contains("polygon 1: polygon is not convex"), "{e}");
        let e = err(&format!(
            "{{{ok}, \"polygons\": [{tri}, [[0, 0], [1, 0, 2], [1, 1]]]}}"
        ));
        assert!(
            e.contains("polygon 1: vertex 1: expected 2 numbers (x, y), got 3"),
            "{e}"
        );
        let e = err(&format!(
            "{{{ok}, \"polygons\": [[[0, 0], [1e200, 0], [0, 1e200]]]}}"
        ));
        assert!(
            e.contains("polygon 0: polygon vertex 1") && e.contains("out of range"),
            "{e}"
        );
        assert!(err(r#"{"start": {"foot": "left", "pose": [1e300, 0, 0]}, "target": {"foot": "right", "pose": [1, 0, 0]}}"#)
            .contains("out of range"));
        assert!(err(r#"{"start": {"foot": "middle", "pose": [0, 0, 0]}, "target": {"foot": "right", "pose": [1, 0, 0]}}"#)
            .contains("middle"));
        assert!(err("not json").contains("scene"));
    }

    #[test]
    fn add_checks_the_obstacle_and_leaves_the_scene_alone_on_error() {
        let mut s = demo();
        let before = s.clone();
        let e = s
            .add_circle(Circle::new(0.0, Real::NAN, 0.1))
            .unwrap_err()
            .to_string();
        assert!(e.contains("circle 1"), "{e}");
        let e = s
            .add_circle(Circle::new(2e4, 0.0, 0.1))
            .unwrap_err()
            .to_string();
        assert!(e.contains("circle 1") && e.contains("within"), "{e}");
        let bow_tie = vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
        ];
        let e = s.add_polygon(bow_tie).unwrap_err().to_string();
        assert!(e.contains("polygon 1") && e.contains("not convex"), "{e}");
        let far = vec![
            Vec2::new(2e4, 0.0),
            Vec2::new(2e4 + 1.0, 0.0),
            Vec2::new(2e4, 1.0),
        ];
        assert!(s
            .add_polygon(far)
            .unwrap_err()
            .to_string()
            .contains("within"));
        assert_eq!(s, before);
        s.add_circle(Circle::new(0.5, 0.5, 0.1)).unwrap();
        s.add_polygon(vec![
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 1.2),
            Vec2::new(1.2, 1.0),
        ])
        .unwrap();
        assert_eq!((s.circles.len(), s.polygons.len()), (2, 2));
        s.check_numbers().unwrap();
        s.circles = vec![Circle::new(0.0, 0.0, 0.0); MAX_OBSTACLES - s.polygons.len()];
        let e = s.add_circle(Circle::new(0.0, 0.0, 0.1)).unwrap_err();
        assert!(e.to_string().contains("at most"), "{e}");
    }

    #[test]
    fn validate_checks_start_and_target_against_polygons() {
        let r = RobotConfig::default();
        let mut s = demo();
        s.validate(&r, false).unwrap();
        s.polygons
            .push(ConvexPolygon::from_box(-1.05, 0.35, -0.95, 0.45).unwrap());
        assert!(s
            .validate(&r, false)
            .unwrap_err()
            .to_string()
            .contains("start foot"));
        s.validate(&r, true).unwrap();
        s.polygons.pop();
        s.polygons
            .push(ConvexPolygon::from_box(-0.02, -0.02, 0.02, 0.02).unwrap());
        assert!(s
            .validate(&r, false)
            .unwrap_err()
            .to_string()
            .contains("target foot"));
        assert!(s.foot_collides(&r, Pose2::new(0.0, 0.0, 0.0)));
        assert!(!s.foot_collides(&r, Pose2::new(0.0, 1.0, 0.0)));
        let (lo, hi) = demo().bounds();
        assert_eq!((lo.x, lo.y, hi.x, hi.y), (-1.0, -0.6, 0.4, 0.6));
    }
}
