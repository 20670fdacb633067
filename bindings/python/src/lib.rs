//! Python bindings of footstepnet: thin wrappers around the core crate's environment,
//! planner, forecast, rendering and training (no planning logic here).
//!
//! Every function runs its body through [`guard`]: a library error becomes a Python
//! exception carrying the library's message ([`to_py_err`], the one conversion place), and
//! a panic becomes a `RuntimeError` instead of reaching the interpreter.

use footstepnet::env::{EnvConfig, FootstepEnv, Obs, ResetOptions, OBS_DIM};
use footstepnet::geom::{Circle, CollisionModel, ConvexPolygon, Foot, Pose2, Vec2};
use footstepnet::model::Model;
use footstepnet::planner::{PlanRequest, Planner};
use footstepnet::robot::RobotConfig;
use footstepnet::Error;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

mod train;

/// The one place where library errors become Python exceptions: bad configs, inputs and
/// files are `ValueError`, a missing file `FileNotFoundError`, other I/O `OSError`.
fn to_py_err(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::Io { error, .. } if error.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        Error::Io { .. } => PyOSError::new_err(msg),
        _ => PyValueError::new_err(msg),
    }
}

/// Runs `f`, turning a library error into its Python exception and a panic into
/// `RuntimeError` (no panic unwinds into the interpreter).
fn guard<T>(f: impl FnOnce() -> Result<T, PyErr>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "footstepnet internal error (please report): {what}"
            )))
        }
    }
}

/// `Result<T, footstepnet::Error>` → `PyResult<T>`.
trait IntoPy<T> {
    fn py(self) -> PyResult<T>;
}
impl<T> IntoPy<T> for footstepnet::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py_err)
    }
}

fn invalid(msg: impl Into<String>) -> PyErr {
    to_py_err(Error::InvalidInput(msg.into()))
}

fn parse_foot(what: &str, s: &str) -> PyResult<Foot> {
    s.parse::<Foot>()
        .map_err(|e| invalid(format!("{what}: {}", e.detail())))
}

fn parse_collision(s: &str) -> PyResult<CollisionModel> {
    match s {
        "exact" => Ok(CollisionModel::Exact),
        "corners" => Ok(CollisionModel::Corners),
        _ => Err(invalid(format!(
            "collision must be \"exact\" or \"corners\", got {s:?}"
        ))),
    }
}

fn pose(what: &str, p: [f64; 3]) -> PyResult<Pose2> {
    let pose = Pose2::new(p[0], p[1], p[2]);
    footstepnet::geom::check_pose(&format!("{what} pose"), pose).py()?;
    Ok(pose)
}

/// A scene from the planner methods' arguments (poses, circles, polygons, feet).
fn scene_of(
    start: [f64; 3],
    target: [f64; 3],
    obstacles: Option<Vec<[f64; 3]>>,
    polygons: Option<Vec<Vec<[f64; 2]>>>,
    start_foot: &str,
    target_foot: &str,
) -> PyResult<footstepnet::scene::Scene> {
    Ok(footstepnet::scene::Scene {
        start: (parse_foot("start_foot", start_foot)?, pose("start", start)?),
        target: (
            parse_foot("target_foot", target_foot)?,
            pose("target", target)?,
        ),
        circles: circles(obstacles),
        polygons: self::polygons(polygons)?,
    })
}

fn circles(obstacles: Option<Vec<[f64; 3]>>) -> Vec<Circle> {
    obstacles
        .unwrap_or_default()
        .into_iter()
        .map(|o| Circle::new(o[0], o[1], o[2]))
        .collect()
}

fn polygons(p: Option<Vec<Vec<[f64; 2]>>>) -> PyResult<Vec<ConvexPolygon>> {
    p.unwrap_or_default()
        .into_iter()
        .enumerate()
        .map(|(i, v)| {
            ConvexPolygon::new(v.into_iter().map(|q| Vec2::new(q[0], q[1])).collect())
                .map_err(|e| invalid(format!("polygon {i}: {e}")))
        })
        .collect()
}

fn reset_options(json: Option<&str>) -> PyResult<ResetOptions> {
    match json {
        None => Ok(ResetOptions::default()),
        Some(j) => {
            let o: ResetOptions =
                serde_json::from_str(j).map_err(|e| invalid(format!("reset options: {e}")))?;
            o.validate().py()?;
            Ok(o)
        }
    }
}

/// The reference's observation box (float32): ±√32 m for positions, [−1, 1] for the
/// target's cos/sin, {0, 1} for the target-foot flag, [0, 0.25] m for the radius.
fn obs_bounds() -> ([f32; OBS_DIM], [f32; OBS_DIM]) {
    let d = 32f64.sqrt() as f32;
    (
        [-d, -d, -1.0, -1.0, 0.0, -d, -d, 0.0],
        [d, d, 1.0, 1.0, 1.0, d, d, 0.25],
    )
}

/// Clips an observation into the declared box (only positions beyond √32 m and radii above
/// 0.25 m are affected).
#[inline]
fn clip_obs(o: &Obs, lo: &[f32; OBS_DIM], hi: &[f32; OBS_DIM]) -> Obs {
    std::array::from_fn(|i| o[i].clamp(lo[i], hi[i]))
}

fn action3(a: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    // Any stride (a slice `a[::2]` is not contiguous).
    let v: Vec<f64> = if let Ok(arr) = a.cast::<PyArray1<f32>>() {
        arr.readonly()
            .as_array()
            .iter()
            .map(|&x| f64::from(x))
            .collect()
    } else if let Ok(arr) = a.cast::<PyArray1<f64>>() {
        arr.readonly().as_array().to_vec()
    } else {
        a.extract().map_err(|_| {
            invalid("action must be a sequence of 3 numbers (dx [m], dy [m], dθ [rad])")
        })?
    };
    if v.len() != 3 {
        return Err(invalid(format!(
            "action must have 3 entries (dx, dy, dθ), got {}",
            v.len()
        )));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(invalid(format!("action must be finite, got {v:?}")));
    }
    Ok([v[0], v[1], v[2]])
}

fn env_config(preset: &str, collision: &str) -> PyResult<EnvConfig> {
    let mut cfg = EnvConfig::preset(preset).py()?;
    cfg.collision = parse_collision(collision)?;
    Ok(cfg)
}

/// `(obs, reward, terminated, truncated, info)` of [`PyEnv::step`].
type EnvStepOut<'py> = (
    Bound<'py, PyArray1<f32>>,
    f64,
    bool,
    bool,
    Bound<'py, PyDict>,
);

/// One footstep environment of a preset, without time limit (gymnasium's `TimeLimit`
/// truncates). Used by `footstepnet.envs.FootstepsPlanningEnv`.
#[pyclass(module = "footstepnet._footstepnet", name = "Env")]
struct PyEnv {
    env: FootstepEnv,
    rng: Xoshiro256PlusPlus,
    lo: [f32; OBS_DIM],
    hi: [f32; OBS_DIM],
}

#[pymethods]
impl PyEnv {
    #[new]
    #[pyo3(signature = (preset, collision = "exact"))]
    fn new(preset: &str, collision: &str) -> PyResult<Self> {
        guard(|| {
            let cfg = env_config(preset, collision)?;
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
            let env = FootstepEnv::new(cfg, &mut rng).py()?;
            let (lo, hi) = obs_bounds();
            Ok(Self { env, rng, lo, hi })
        })
    }

    /// Resets (re-seeding the environment's stream when `seed` is given) with the
    /// reference's options, given as a JSON object; returns the observation.
    #[pyo3(signature = (seed = None, options = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        options: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        guard(|| {
            if let Some(s) = seed {
                self.rng = Xoshiro256PlusPlus::seed_from_u64(s);
            }
            let opts = reset_options(options)?;
            let o = self.env.reset_with(&mut self.rng, &opts).py()?;
            Ok(PyArray1::from_slice(py, &clip_obs(&o, &self.lo, &self.hi)))
        })
    }

    /// One step: `(obs, reward, terminated, False, {})`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<EnvStepOut<'py>> {
        guard(|| {
            let a = action3(action)?;
            let s = self.env.step(a);
            Ok((
                PyArray1::from_slice(py, &clip_obs(&s.obs, &self.lo, &self.hi)),
                s.reward,
                s.terminated,
                false,
                PyDict::new(py),
            ))
        })
    }

    /// The current state as a dict: support foot and pose, target foot and pose,
    /// obstacle `(x, y, r)` or `None`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let d = PyDict::new(py);
            let p = self.env.support_pose();
            let t = self.env.target_pose();
            d.set_item("support_foot", self.env.support_foot().as_str())?;
            d.set_item("support_pose", (p.x, p.y, p.theta))?;
            d.set_item("target_foot", self.env.target_foot().as_str())?;
            d.set_item("target_pose", (t.x, t.y, t.theta))?;
            d.set_item(
                "obstacle",
                self.env
                    .obstacle()
                    .map(|c| (c.center.x, c.center.y, c.radius)),
            )?;
            Ok(d)
        })
    }

    /// Half-extents of the action box `(dx, dy, dθ)` (m, m, rad).
    #[getter]
    fn action_high(&self) -> [f64; 3] {
        self.env.config().robot.action_box().1
    }
}

struct Slot {
    env: FootstepEnv,
    rng: Xoshiro256PlusPlus,
    elapsed: u32,
    needs_reset: bool,
}

#[derive(Clone, Copy, Default)]
struct SlotOut {
    obs: Obs,
    reward: f64,
    terminated: bool,
    truncated: bool,
    /// The episode's last observation, in same-step mode when it ended.
    final_obs: Option<Obs>,
}

/// N environments of one preset stepped in Rust (in parallel on large batches) with
/// gymnasium 1.x autoreset: `next_step` (the default: an ended environment is reset by the
/// next `step`, whose action it ignores, returning reward 0) or `same_step` (reset at once;
/// the last observation is returned separately).
#[pyclass(module = "footstepnet._footstepnet", name = "VecEnv")]
struct PyVecEnv {
    slots: Vec<Slot>,
    max_steps: u32,
    same_step: bool,
    lo: [f32; OBS_DIM],
    hi: [f32; OBS_DIM],
    out: Vec<SlotOut>,
}

impl PyVecEnv {
    fn obs_array<'py>(
        &self,
        py: Python<'py>,
        pick: impl Fn(&SlotOut) -> Obs,
    ) -> Bound<'py, PyArray2<f32>> {
        let n = self.out.len();
        let mut v = Vec::with_capacity(n * OBS_DIM);
        for o in &self.out {
            v.extend_from_slice(&clip_obs(&pick(o), &self.lo, &self.hi));
        }
        // cannot fail: n * OBS_DIM values
        Array2::from_shape_vec((n, OBS_DIM), v)
            .expect("shape matches")
            .into_pyarray(py)
    }
}

type VecStepOut<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Option<(Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<bool>>)>,
);

#[pymethods]
impl PyVecEnv {
    #[new]
    #[pyo3(signature = (preset, num_envs, max_episode_steps, collision = "exact", same_step = false))]
    fn new(
        preset: &str,
        num_envs: usize,
        max_episode_steps: u32,
        collision: &str,
        same_step: bool,
    ) -> PyResult<Self> {
        guard(|| {
            if num_envs == 0 || num_envs > 1 << 20 {
                return Err(invalid(format!(
                    "num_envs must be in 1..=1048576, got {num_envs}"
                )));
            }
            if max_episode_steps == 0 {
                return Err(invalid("max_episode_steps must be >= 1"));
            }
            let cfg = env_config(preset, collision)?;
            let mut slots = Vec::with_capacity(num_envs);
            for i in 0..num_envs {
                let mut rng = Xoshiro256PlusPlus::seed_from_u64(i as u64);
                let env = FootstepEnv::new(cfg.clone(), &mut rng).py()?;
                slots.push(Slot {
                    env,
                    rng,
                    elapsed: 0,
                    needs_reset: false,
                });
            }
            let (lo, hi) = obs_bounds();
            Ok(Self {
                slots,
                max_steps: max_episode_steps,
                same_step,
                lo,
                hi,
                out: vec![SlotOut::default(); num_envs],
            })
        })
    }

    /// Resets the environments (all, or those where `mask` is true); with `seed`,
    /// environment `i` is re-seeded with `seed + i` (as gymnasium's vector envs). Returns
    /// the observations of all environments.
    #[pyo3(signature = (seed = None, options = None, mask = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
        options: Option<&str>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        guard(|| {
            let opts = reset_options(options)?;
            if let Some(m) = &mask {
                if m.len() != self.slots.len() {
                    return Err(invalid(format!(
                        "reset mask has {} entries for {} environments",
                        m.len(),
                        self.slots.len()
                    )));
                }
            }
            for (i, s) in self.slots.iter_mut().enumerate() {
                if mask.as_ref().is_some_and(|m| !m[i]) {
                    continue;
                }
                if let Some(sd) = seed {
                    s.rng = Xoshiro256PlusPlus::seed_from_u64(sd.wrapping_add(i as u64));
                }
                let o = s.env.reset_with(&mut s.rng, &opts).py()?;
                s.elapsed = 0;
                s.needs_reset = false;
                self.out[i].obs = o;
            }
            Ok(self.obs_array(py, |o| o.obs))
        })
    }

    /// Steps every environment with its row of `actions` (shape `(num_envs, 3)`, float32
    /// or float64): `(obs, rewards, terminated, truncated, final)` where `final` is `None`
    /// in next-step mode and `(final_obs, ended)` in same-step mode.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<VecStepOut<'py>> {
        guard(|| {
            let n = self.slots.len();
            let acts: Vec<[f64; 3]> = if let Ok(a) = actions.extract::<PyReadonlyArray2<'_, f32>>()
            {
                rows(&a.as_array().mapv(f64::from).view(), n)?
            } else if let Ok(a) = actions.extract::<PyReadonlyArray2<'_, f64>>() {
                rows(&a.as_array(), n)?
            } else {
                return Err(invalid(format!(
                    "actions must be a float32 or float64 array of shape ({n}, 3)"
                )));
            };
            let max = self.max_steps;
            let same = self.same_step;
            let work = |s: &mut Slot, a: &[f64; 3], o: &mut SlotOut| {
                if s.needs_reset {
                    *o = SlotOut {
                        obs: s.env.reset(&mut s.rng),
                        ..SlotOut::default()
                    };
                    s.elapsed = 0;
                    s.needs_reset = false;
                    return;
                }
                let st = s.env.step(*a);
                s.elapsed += 1;
                let truncated = s.elapsed >= max;
                let ended = st.terminated || truncated;
                *o = SlotOut {
                    obs: st.obs,
                    reward: st.reward,
                    terminated: st.terminated,
                    truncated,
                    final_obs: None,
                };
                if ended {
                    if same {
                        o.final_obs = Some(st.obs);
                        o.obs = s.env.reset(&mut s.rng);
                        s.elapsed = 0;
                    } else {
                        s.needs_reset = true;
                    }
                }
            };
            let slots = &mut self.slots;
            let out = &mut self.out;
            py.detach(|| {
                if n >= 256 {
                    slots
                        .par_chunks_mut(128)
                        .zip(acts.par_chunks(128))
                        .zip(out.par_chunks_mut(128))
                        .for_each(|((s, a), o)| {
                            for i in 0..s.len() {
                                work(&mut s[i], &a[i], &mut o[i]);
                            }
                        });
                } else {
                    for i in 0..n {
                        work(&mut slots[i], &acts[i], &mut out[i]);
                    }
                }
            });
            let obs = self.obs_array(py, |o| o.obs);
            let rew: Vec<f64> = self.out.iter().map(|o| o.reward).collect();
            let term: Vec<bool> = self.out.iter().map(|o| o.terminated).collect();
            let trunc: Vec<bool> = self.out.iter().map(|o| o.truncated).collect();
            let fin = if self.same_step {
                let ended: Vec<bool> = self.out.iter().map(|o| o.final_obs.is_some()).collect();
                let fo = self.obs_array(py, |o| o.final_obs.unwrap_or(o.obs));
                Some((fo, ended.into_pyarray(py)))
            } else {
                None
            };
            Ok((
                obs,
                rew.into_pyarray(py),
                term.into_pyarray(py),
                trunc.into_pyarray(py),
                fin,
            ))
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.slots.len()
    }
}

fn rows(a: &numpy::ndarray::ArrayView2<'_, f64>, n: usize) -> PyResult<Vec<[f64; 3]>> {
    if a.shape() != [n, 3] {
        return Err(invalid(format!(
            "actions must have shape ({n}, 3), got {:?}",
            a.shape()
        )));
    }
    let v: Vec<[f64; 3]> = a.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
    if v.iter().flatten().any(|x| !x.is_finite()) {
        return Err(invalid("actions must be finite"));
    }
    Ok(v)
}

/// A biped's geometry and step limits (`footstepnet::robot::RobotConfig`): distances in
/// metres, angles in degrees.
#[pyclass(module = "footstepnet._footstepnet", name = "Robot")]
#[derive(Clone)]
struct PyRobot {
    inner: RobotConfig,
}

#[pymethods]
impl PyRobot {
    /// The default robot (the paper's Sigmaban), or one from keyword fields.
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        guard(|| {
            let inner = match fields {
                None => RobotConfig::default(),
                Some(d) => {
                    // The fields as `to_dict` gives them: numbers, and `step_set` as a
                    // dict (so `Robot(**r.to_dict())` is `r`).
                    // Numbers as floats (numpy scalars included: json.dumps takes no
                    // np.float32), the step set as given.
                    let plain = PyDict::new(d.py());
                    for (k, v) in d.iter() {
                        let name: String = k.extract()?;
                        if name == "step_set" {
                            plain.set_item(&name, v)?;
                        } else {
                            let x: f64 = v.extract().map_err(|_| {
                                invalid(format!("robot field {name} must be a number"))
                            })?;
                            plain.set_item(&name, x)?;
                        }
                    }
                    let text: String = d
                        .py()
                        .import("json")?
                        .call_method1("dumps", (plain,))
                        .and_then(|t| t.extract())
                        .map_err(|e| invalid(format!("robot: {e}")))?;
                    let r: RobotConfig =
                        serde_json::from_str(&text).map_err(|e| invalid(format!("robot: {e}")))?;
                    r.validate().py()?;
                    r
                }
            };
            Ok(Self { inner })
        })
    }

    /// Reads a robot TOML file (unspecified fields keep Sigmaban's values).
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        guard(|| {
            Ok(Self {
                inner: RobotConfig::from_toml_file(&path).py()?,
            })
        })
    }

    /// The fields as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            json_to_py(
                py,
                &serde_json::to_string(&self.inner).map_err(|e| invalid(e.to_string()))?,
            )
        })
    }

    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        let d = self.to_dict(py)?;
        d.get_item(name).map(Bound::unbind).map_err(|_| {
            pyo3::exceptions::PyAttributeError::new_err(format!("Robot has no field {name:?}"))
        })
    }

    #[allow(clippy::unused_self)] // pyo3's __setattr__ takes self
    fn __setattr__(&self, name: &str, _value: &Bound<'_, PyAny>) -> PyResult<()> {
        Err(pyo3::exceptions::PyAttributeError::new_err(format!(
            "Robot is immutable: make another, e.g. Robot(**{{**robot.to_dict(), {name:?}: value}})"
        )))
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!("Robot({:?})", self.inner)
    }

    /// Pickling (and `copy`): `Robot(**to_dict())` rebuilds the robot exactly.
    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyAny>)> {
        Ok((PyTuple::empty(py), self.to_dict(py)?))
    }
}

fn json_to_py<'py>(py: Python<'py>, s: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (s,))
}

/// A trained model: the embedded default or a saved model folder.
#[pyclass(module = "footstepnet._footstepnet", name = "Model")]
struct PyModel {
    inner: Model,
    /// The folder's `assistant/` model, when it has one (`Model::load_assistant`).
    assistant: Option<Model>,
}

#[pymethods]
impl PyModel {
    /// `Model()` is the embedded default model; `Model(path)` loads a model folder.
    #[new]
    #[pyo3(signature = (path = None))]
    fn new(path: Option<PathBuf>) -> PyResult<Self> {
        guard(|| {
            let (inner, assistant) = match path {
                None => (Model::embedded().py()?, None),
                Some(p) => (Model::load(&p).py()?, Model::load_assistant(&p).py()?),
            };
            Ok(Self { inner, assistant })
        })
    }

    /// The embedded default model.
    #[staticmethod]
    fn default() -> PyResult<Self> {
        Self::new(None)
    }

    /// Loads a model folder (`model.safetensors` + `model.json`).
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Self::new(Some(path))
    }

    /// Saves the model into a folder (files written atomically).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        guard(|| self.inner.save(&path).py())
    }

    /// The model's metadata (`model.json`) as a dict.
    #[getter]
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        guard(|| {
            json_to_py(
                py,
                &serde_json::to_string(&self.inner.meta).map_err(|e| invalid(e.to_string()))?,
            )
        })
    }

    /// The robot the model was trained for.
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot {
            inner: self.inner.meta.robot.clone(),
        }
    }

    /// The deterministic actor's physical action `(dx, dy, dθ)` for an observation.
    fn act(&self, obs: [f32; OBS_DIM]) -> PyResult<[f64; 3]> {
        guard(|| {
            let mut scratch = Vec::new();
            Ok(self.inner.policy_action(&obs, &mut scratch))
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(env_preset={:?}, training_steps={})",
            self.inner.meta.env_preset, self.inner.meta.training_steps
        )
    }

    /// Pickling (and `copy`, `multiprocessing`): the model's files as bytes, its
    /// assistant's too; unpickling checks them as loading a folder does.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        guard(|| {
            let files = |m: &Model| -> PyResult<(Bound<'py, PyBytes>, String)> {
                let (tensors, json) = m.to_bytes().py()?;
                Ok((PyBytes::new(py, &tensors), json))
            };
            let assistant = self.assistant.as_ref().map(files).transpose()?;
            let args = (files(&self.inner)?, assistant)
                .into_pyobject(py)?
                .into_any();
            let rebuild = py
                .import("footstepnet._footstepnet")?
                .getattr("_model_from_files")?;
            Ok((rebuild, args))
        })
    }
}

/// Unpickles a [`PyModel`] (its `__reduce__`).
#[pyfunction]
#[pyo3(name = "_model_from_files")]
#[allow(clippy::type_complexity)]
fn model_from_files(
    model: (Bound<'_, PyBytes>, String),
    assistant: Option<(Bound<'_, PyBytes>, String)>,
) -> PyResult<PyModel> {
    guard(|| {
        let load = |(tensors, json): (Bound<'_, PyBytes>, String)| {
            Model::from_bytes(tensors.as_bytes(), &json).py()
        };
        Ok(PyModel {
            inner: load(model)?,
            assistant: assistant.map(load).transpose()?,
        })
    })
}

/// A planned footstep sequence: `footsteps` (K × 3: x, y, θ), `feet`, `steps`,
/// `reached`, `valid`, `problems`.
#[pyclass(module = "footstepnet._footstepnet", name = "Plan")]
struct PyPlan {
    plan: footstepnet::planner::Plan,
    robot: RobotConfig,
    target: (Foot, Pose2),
    obstacles: Vec<Circle>,
    polygons: Vec<ConvexPolygon>,
    source: Option<String>,
}

#[pymethods]
impl PyPlan {
    /// Which method of the anytime planner produced the plan (`None` for a roll-out plan).
    #[getter]
    fn source(&self) -> Option<String> {
        self.source.clone()
    }
    /// The footsteps as a `(K, 3)` float64 array of world poses `x, y, θ` (m, m, rad); the
    /// first is the start support foot.
    #[getter]
    fn footsteps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v: Vec<f64> = self
            .plan
            .footsteps
            .iter()
            .flat_map(|f| [f.pose.x, f.pose.y, f.pose.theta])
            .collect();
        // cannot fail: 3 values per footstep
        Array2::from_shape_vec((self.plan.footsteps.len(), 3), v)
            .expect("shape matches")
            .into_pyarray(py)
    }
    /// Which foot each footstep is (`"left"` / `"right"`).
    #[getter]
    fn feet<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.plan.footsteps.iter().map(|f| f.foot.as_str()))
    }
    /// Number of steps (footsteps − 1).
    #[getter]
    fn steps(&self) -> usize {
        self.plan.steps
    }
    /// The target foot ends on the target.
    #[getter]
    fn reached(&self) -> bool {
        self.plan.reached
    }
    /// Every step feasible and collision-free (and, for a full roll-out, reached).
    #[getter]
    fn valid(&self) -> bool {
        self.plan.valid
    }
    /// What failed the check.
    #[getter]
    fn problems(&self) -> Vec<String> {
        self.plan.problems.clone()
    }
    /// The plan as JSON (the CLI's `plan --json` footstep objects).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.plan).map_err(|e| invalid(e.to_string()))
    }
    /// An SVG picture of the plan, its target and obstacles.
    #[pyo3(signature = (numbers = false, title = None))]
    fn svg(&self, numbers: bool, title: Option<String>) -> PyResult<String> {
        guard(|| {
            let label = format!("FootstepNet ({} steps)", self.plan.steps);
            Ok(footstepnet::render::plan_svg(
                &self.robot,
                &footstepnet::render::PlanSvg {
                    footsteps: &self.plan.footsteps,
                    target: Some(self.target),
                    obstacles: &self.obstacles,
                    polygons: &self.polygons,
                    numbers,
                    label: &label,
                    title: title.as_deref(),
                    ..footstepnet::render::PlanSvg::default()
                },
            ))
        })
    }
    fn __len__(&self) -> usize {
        self.plan.footsteps.len()
    }

    /// Pickling (and `copy`, `multiprocessing`): every field as plain Python values.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        guard(|| {
            let pose = |p: Pose2| (p.x, p.y, p.theta);
            let footsteps: Vec<_> = self
                .plan
                .footsteps
                .iter()
                .map(|f| (f.foot.as_str(), pose(f.pose)))
                .collect();
            let circles: Vec<_> = self
                .obstacles
                .iter()
                .map(|c| (c.center.x, c.center.y, c.radius))
                .collect();
            let polygons: Vec<Vec<_>> = self
                .polygons
                .iter()
                .map(|p| p.vertices().iter().map(|v| (v.x, v.y)).collect())
                .collect();
            let robot = serde_json::to_string(&self.robot).map_err(|e| invalid(e.to_string()))?;
            let state = (
                footsteps,
                (self.plan.reached, self.plan.steps, self.plan.valid),
                self.plan.problems.clone(),
                robot,
                (self.target.0.as_str(), pose(self.target.1)),
                circles,
                polygons,
                self.source.clone(),
            );
            let rebuild = py
                .import("footstepnet._footstepnet")?
                .getattr("_plan_from_state")?;
            Ok((rebuild, (state,).into_pyobject(py)?.into_any()))
        })
    }
    fn __repr__(&self) -> String {
        format!(
            "Plan(steps={}, reached={}, valid={}, problems={:?})",
            self.plan.steps, self.plan.reached, self.plan.valid, self.plan.problems
        )
    }
}

/// The step cap past which the forecasts answer ∞ (the anytime planner's default).
const DEFAULT_MAX_STEPS: usize = 200;

/// A [`PyPlan`] as its `__reduce__` writes it.
type PlanState = (
    Vec<(String, [f64; 3])>,
    (bool, usize, bool),
    Vec<String>,
    String,
    (String, [f64; 3]),
    Vec<[f64; 3]>,
    Vec<Vec<[f64; 2]>>,
    Option<String>,
);

/// Unpickles a [`PyPlan`] (its `__reduce__`).
#[pyfunction]
#[pyo3(name = "_plan_from_state")]
fn plan_from_state(state: PlanState) -> PyResult<PyPlan> {
    guard(|| {
        let (
            footsteps,
            (reached, steps, valid),
            problems,
            robot,
            target,
            circles,
            polygons,
            source,
        ) = state;
        let pose = |[x, y, theta]: [f64; 3]| Pose2::new(x, y, theta);
        let footsteps = footsteps
            .into_iter()
            .map(|(foot, p)| {
                Ok(footstepnet::planner::Footstep {
                    foot: parse_foot("footstep", &foot)?,
                    pose: pose(p),
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let robot: RobotConfig =
            serde_json::from_str(&robot).map_err(|e| invalid(format!("robot: {e}")))?;
        let polygons = polygons
            .into_iter()
            .map(|v| ConvexPolygon::new(v.into_iter().map(|[x, y]| Vec2::new(x, y)).collect()).py())
            .collect::<PyResult<Vec<_>>>()?;
        Ok(PyPlan {
            plan: footstepnet::planner::Plan {
                footsteps,
                reached,
                steps,
                valid,
                problems,
            },
            robot,
            target: (parse_foot("target", &target.0)?, pose(target.1)),
            obstacles: circles
                .into_iter()
                .map(|[x, y, r]| Circle::new(x, y, r))
                .collect(),
            polygons,
            source,
        })
    })
}

/// The actor and critic ready for on-line planning and forecasting.
#[pyclass(module = "footstepnet._footstepnet", name = "Planner")]
struct PyPlanner {
    inner: Planner,
    /// The model it was made from (`None`: the embedded one), for pickling.
    model: Option<Py<PyModel>>,
}

#[pymethods]
impl PyPlanner {
    /// A planner for `model` (default: the embedded model, with the embedded
    /// three-obstacle model as its assistant behind walls); with `robot`, checks the model
    /// was trained for it.
    #[new]
    #[pyo3(signature = (model = None, robot = None))]
    fn new(model: Option<PyRef<'_, PyModel>>, robot: Option<PyRef<'_, PyRobot>>) -> PyResult<Self> {
        guard(|| {
            let embedded;
            let m = if let Some(m) = &model {
                &m.inner
            } else {
                embedded = Model::embedded().py()?;
                &embedded
            };
            if let Some(r) = &robot {
                m.check_robot(&r.inner).py()?;
            }
            // The embedded model plans with the embedded three-obstacle assistant, as the
            // CLI does (Planner::embedded).
            // A loaded folder's own assistant/ model, as `--model DIR`.
            let inner = match &model {
                None => Planner::new(m).with_embedded_assistant().py()?,
                Some(pm) => match &pm.assistant {
                    Some(a) => Planner::new(m).with_assistant(a).py()?,
                    None => Planner::new(m),
                },
            };
            Ok(Self {
                inner,
                model: model.map(Into::into),
            })
        })
    }

    /// Pickling (and `copy`, `multiprocessing`): a planner of the same model (which
    /// pickles its files).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let args = (self.model.as_ref().map(|m| m.clone_ref(py)),).into_pyobject(py)?;
        Ok((py.get_type::<Self>().into_any(), args.into_any()))
    }

    /// The roll-out planner: from the support foot `start` (x, y, θ in m, m, rad; foot
    /// `start_foot`) to place `target_foot` at `target`, around circular `obstacles`
    /// (rows x, y, r) and convex `polygons` (vertex lists). Defaults are those of
    /// `footstepnet plan --rollouts 16`: 16 roll-outs, collision guard on, 200-step cap,
    /// seed 0.
    #[pyo3(signature = (start, target, obstacles = None, polygons = None, *, start_foot = "left", target_foot = "right", horizon = None, max_steps = 200, rollouts = 16, seed = 0, guard = true, allow_start_in_obstacle = false, clearance = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn plan(
        &mut self,
        py: Python<'_>,
        start: [f64; 3],
        target: [f64; 3],
        obstacles: Option<Vec<[f64; 3]>>,
        polygons: Option<Vec<Vec<[f64; 2]>>>,
        start_foot: &str,
        target_foot: &str,
        horizon: Option<usize>,
        max_steps: usize,
        rollouts: usize,
        seed: u64,
        guard: bool,
        allow_start_in_obstacle: bool,
        clearance: f64,
    ) -> PyResult<PyPlan> {
        self::guard(|| {
            let scene = scene_of(start, target, obstacles, polygons, start_foot, target_foot)?
                .inflated(clearance)
                .py()?;
            let req = PlanRequest {
                horizon,
                max_steps,
                rollouts,
                seed,
                guard,
                allow_start_in_obstacle,
                ..PlanRequest::from_scene(&scene)
            };
            let planner = &mut self.inner;
            let plan = py.detach(|| planner.plan(&req)).py()?;
            Ok(PyPlan {
                plan,
                robot: self.inner.robot().clone(),
                target: req.target,
                obstacles: req.obstacles,
                polygons: req.polygons,
                source: None,
            })
        })
    }

    /// The anytime planner (what `footstepnet plan` runs without `--rollouts`): a valid
    /// plan whenever its search space holds one, then shorter ones until the budget —
    /// `budget_ms` of wall time (default: the CLI's `--budget-ms`), or `budget_rounds`
    /// improvement rounds (the same plan on every machine). `horizon`: return only the
    /// plan's first H steps (the library's `AnytimeOptions::horizon`). `previous`: the
    /// `Plan` the robot is walking (the last call's), to start from: its rest from the
    /// footstep nearest the start is kept when shorter than the first roll-outs' plans
    /// (`AnytimeOptions::previous`).
    #[pyo3(signature = (start, target, obstacles = None, polygons = None, *, start_foot = "left", target_foot = "right", budget_ms = None, budget_rounds = None, max_steps = 200, seed = 0, allow_start_in_obstacle = false, clearance = 0.0, horizon = None, previous = None))]
    #[allow(clippy::too_many_arguments)]
    fn plan_anytime(
        &mut self,
        py: Python<'_>,
        start: [f64; 3],
        target: [f64; 3],
        obstacles: Option<Vec<[f64; 3]>>,
        polygons: Option<Vec<Vec<[f64; 2]>>>,
        start_foot: &str,
        target_foot: &str,
        budget_ms: Option<f64>,
        budget_rounds: Option<u32>,
        max_steps: usize,
        seed: u64,
        allow_start_in_obstacle: bool,
        clearance: f64,
        horizon: Option<usize>,
        previous: Option<PyRef<'_, PyPlan>>,
    ) -> PyResult<PyPlan> {
        guard(|| {
            let budget = match (budget_ms, budget_rounds) {
                (Some(_), Some(_)) => {
                    return Err(invalid("give budget_ms or budget_rounds, not both"))
                }
                (_, Some(n)) => footstepnet::planner::Budget::Rounds(n),
                (ms, None) => {
                    let ms = ms.unwrap_or(footstepnet::planner::DEFAULT_BUDGET_MS as f64);
                    if !(ms.is_finite() && ms > 0.0 && ms <= 600_000.0) {
                        return Err(invalid(format!(
                            "budget_ms must be in (0, 600000], got {ms}"
                        )));
                    }
                    footstepnet::planner::Budget::Time(std::time::Duration::from_secs_f64(ms / 1e3))
                }
            };
            let scene = scene_of(start, target, obstacles, polygons, start_foot, target_foot)?
                .inflated(clearance)
                .py()?;
            let opts = footstepnet::planner::AnytimeOptions {
                budget,
                seed,
                max_steps,
                allow_start_in_obstacle,
                horizon,
                previous: previous.map(|p| p.plan.footsteps.clone()),
                ..footstepnet::planner::AnytimeOptions::default()
            };
            let planner = &mut self.inner;
            let a = py.detach(|| planner.plan_anytime(&scene, &opts)).py()?;
            Ok(PyPlan {
                plan: a.plan,
                robot: self.inner.robot().clone(),
                target: scene.target,
                obstacles: scene.circles,
                polygons: scene.polygons,
                source: Some(a.source),
            })
        })
    }

    /// The steps of a scene, forecast with what can see what matters (the library's
    /// `forecast_scene`): `(steps, method, in_training_range)`. `method` is `"critic"`
    /// (the critic can read the scene: at most one circle, no polygon, the target within
    /// the training distance, the circle's edge at least 0.4 m from the target), `"planner"` (an anytime plan's steps, 3 ms; infinite when
    /// none is found), `"proof"` (the start is proved trapped: no plan exists, steps
    /// infinite) or `"bound"` (no plan of at most 200 steps can reach the target: steps
    /// infinite).
    #[pyo3(signature = (start, target, obstacles = None, polygons = None, *, start_foot = "left", target_foot = "right", clearance = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn forecast_scene(
        &mut self,
        py: Python<'_>,
        start: [f64; 3],
        target: [f64; 3],
        obstacles: Option<Vec<[f64; 3]>>,
        polygons: Option<Vec<Vec<[f64; 2]>>>,
        start_foot: &str,
        target_foot: &str,
        clearance: f64,
    ) -> PyResult<(f64, &'static str, bool)> {
        guard(|| {
            let scene = scene_of(start, target, obstacles, polygons, start_foot, target_foot)?
                .inflated(clearance)
                .py()?;
            let planner = &mut self.inner;
            let f = py.detach(|| planner.forecast_scene(&scene)).py()?;
            Ok((f.steps, f.method, f.in_training_range))
        })
    }

    /// Candidate targets from one start among the same obstacles, forecast so that
    /// their steps compare (the library's `Planner::forecast_scenes`): each as
    /// `forecast_scene` does, and where some are the critic's and others the planner's,
    /// up to 16 critic ones are planned too (the critic forecasts the policy's roll-out,
    /// about 12 % longer than the planner's plans). Returns `([(steps, method,
    /// in_training_range), ...], best)`: `best` the index of the fewest finite steps,
    /// `None` when none is finite. A bad candidate is a `ValueError` naming it.
    #[pyo3(signature = (start, targets, obstacles = None, polygons = None, *, start_foot = "left", target_foot = "right", clearance = 0.0))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn forecast_scenes(
        &mut self,
        py: Python<'_>,
        start: [f64; 3],
        targets: Vec<[f64; 3]>,
        obstacles: Option<Vec<[f64; 3]>>,
        polygons: Option<Vec<Vec<[f64; 2]>>>,
        start_foot: &str,
        target_foot: &str,
        clearance: f64,
    ) -> PyResult<(Vec<(f64, &'static str, bool)>, Option<usize>)> {
        guard(|| {
            // The shared start and obstacles (the scene's target stands on the start),
            // then each candidate, named.
            let tf = parse_foot("target_foot", target_foot)?;
            let ts = targets
                .iter()
                .enumerate()
                .map(|(i, t)| Ok((tf, pose(&format!("candidate {i}: target"), *t)?)))
                .collect::<PyResult<Vec<_>>>()?;
            let scene = scene_of(start, start, obstacles, polygons, start_foot, target_foot)?
                .inflated(clearance)
                .py()?;
            let planner = &mut self.inner;
            let (f, best) = py.detach(|| planner.forecast_targets(&scene, &ts)).py()?;
            Ok((
                f.iter()
                    .map(|f| (f.steps, f.method, f.in_training_range))
                    .collect(),
                best,
            ))
        })
    }

    /// The critic's forecast of the steps from `start` to `target`: `(steps, q)`; the
    /// scene is checked as a plan's (a start foot on a circle is a `ValueError`), and a
    /// target no plan of at most 200 steps can reach is `(inf, nan)`. The critic sees
    /// the nearest circle only: `forecast_scene` says which method it used.
    #[pyo3(signature = (start, target, obstacles = None, *, start_foot = "left", target_foot = "right"))]
    fn forecast(
        &mut self,
        start: [f64; 3],
        target: [f64; 3],
        obstacles: Option<Vec<[f64; 3]>>,
        start_foot: &str,
        target_foot: &str,
    ) -> PyResult<(f64, f64)> {
        guard(|| {
            let s = (parse_foot("start_foot", start_foot)?, pose("start", start)?);
            let t = (
                parse_foot("target_foot", target_foot)?,
                pose("target", target)?,
            );
            let obs = circles(obstacles);
            let (f, _) = self
                .inner
                .forecast_candidates_checked(s, &[t], &obs, DEFAULT_MAX_STEPS)
                .py()?;
            Ok((f[0].steps, f[0].q))
        })
    }

    /// Forecasts a batch of candidate targets (`targets`: `(M, 3)` array of x, y, θ; one
    /// foot for all or one per candidate): `(steps, q, best)` with `best` the index of the
    /// fewest finite steps (`None` when there is none); checked as `forecast`, a target
    /// out of reach of 200 steps has `inf` steps and `nan` q.
    #[pyo3(signature = (start, targets, obstacles = None, *, start_foot = "left", target_feet = None))]
    #[allow(clippy::type_complexity)]
    fn forecast_batch<'py>(
        &mut self,
        py: Python<'py>,
        start: [f64; 3],
        targets: &Bound<'py, PyAny>,
        obstacles: Option<Vec<[f64; 3]>>,
        start_foot: &str,
        target_feet: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Option<usize>,
    )> {
        guard(|| {
            let s = (parse_foot("start_foot", start_foot)?, pose("start", start)?);
            // Lists, float32 or integer arrays too: as numpy.asarray(targets, float64).
            let kw = PyDict::new(py);
            kw.set_item("dtype", "float64")?;
            let targets: PyReadonlyArray2<'py, f64> = py
                .import("numpy")?
                .call_method("asarray", (targets,), Some(&kw))
                .and_then(|a| a.extract())
                .map_err(|_| invalid("targets must be an (M, 3) array of numbers (x, y, θ)"))?;
            let a = targets.as_array();
            if a.ncols() != 3 {
                return Err(invalid(format!(
                    "targets must have shape (M, 3), got {:?}",
                    a.shape()
                )));
            }
            let m = a.nrows();
            let feet: Vec<Foot> = match target_feet {
                None => vec![Foot::Right; m],
                Some(f) => {
                    if let Ok(one) = f.extract::<String>() {
                        vec![parse_foot("target_feet", &one)?; m]
                    } else {
                        let v: Vec<String> = f.extract().map_err(|_| {
                            invalid("target_feet must be a foot name or a list of them")
                        })?;
                        if v.len() != m {
                            return Err(invalid(format!(
                                "target_feet has {} entries for {m} targets",
                                v.len()
                            )));
                        }
                        v.iter()
                            .map(|x| parse_foot("target_feet", x))
                            .collect::<PyResult<_>>()?
                    }
                }
            };
            let mut ts = Vec::with_capacity(m);
            for (i, r) in a.rows().into_iter().enumerate() {
                ts.push((feet[i], pose(&format!("target {i}"), [r[0], r[1], r[2]])?));
            }
            let obs = circles(obstacles);
            let planner = &mut self.inner;
            let (f, best) = py
                .detach(|| planner.forecast_candidates_checked(s, &ts, &obs, DEFAULT_MAX_STEPS))
                .py()?;
            let steps: Vec<f64> = f.iter().map(|x| x.steps).collect();
            let q: Vec<f64> = f.iter().map(|x| x.q).collect();
            Ok((steps.into_pyarray(py), q.into_pyarray(py), best))
        })
    }

    /// The robot the model was trained for.
    #[getter]
    fn robot(&self) -> PyRobot {
        PyRobot {
            inner: self.inner.robot().clone(),
        }
    }
}

/// Evaluates a model's deterministic actor (or, with `planner=True`, the planner) on
/// `episodes` fixed episodes (seeds `seed..`) of a preset; returns the report as a dict.
#[pyfunction]
#[pyo3(signature = (model = None, env = "general", episodes = 300, seed = 1_000_000, *, collision = "exact", planner = false, rollouts = 1, guard = false))]
#[allow(clippy::too_many_arguments)]
fn evaluate<'py>(
    py: Python<'py>,
    model: Option<PyRef<'_, PyModel>>,
    env: &str,
    episodes: usize,
    seed: u64,
    collision: &str,
    planner: bool,
    rollouts: usize,
    guard: bool,
) -> PyResult<Bound<'py, PyAny>> {
    self::guard(|| {
        footstepnet::eval::check_episodes("episodes", episodes).py()?;
        let cfg = env_config(env, collision)?;
        let embedded;
        let m = if let Some(m) = &model {
            &m.inner
        } else {
            embedded = Model::embedded().py()?;
            &embedded
        };
        let report = py
            .detach(|| {
                if planner {
                    let mut p = Planner::new(m);
                    footstepnet::eval::evaluate_planner(
                        &cfg,
                        &ResetOptions::default(),
                        episodes,
                        seed,
                        &mut p,
                        rollouts,
                        guard,
                    )
                } else {
                    footstepnet::rl::train::evaluate_model(m, &cfg, episodes, seed)
                }
            })
            .py()?
            .0;
        json_to_py(
            py,
            &serde_json::to_string(&report).map_err(|e| invalid(e.to_string()))?,
        )
    })
}

/// Median seconds per `Planner::plan` call timed inside Rust (for `footstepnet.bench`: the
/// same request as `Planner.plan` with these arguments and the CLI's other defaults).
#[pyfunction]
#[pyo3(name = "_bench_plan_rust")]
fn bench_plan_rust(
    py: Python<'_>,
    start: [f64; 3],
    target: [f64; 3],
    obstacles: Vec<[f64; 3]>,
    rollouts: usize,
    calls: usize,
    repeats: usize,
) -> PyResult<f64> {
    guard(|| {
        let mut planner = Planner::new(&Model::embedded().py()?);
        let mut req = PlanRequest::new(
            (Foot::Left, pose("start", start)?),
            (Foot::Right, pose("target", target)?),
        );
        req.obstacles = circles(Some(obstacles));
        req.rollouts = rollouts;
        planner.plan(&req).py()?;
        let mut times = py.detach(|| {
            (0..repeats.max(1))
                .map(|_| {
                    let t = std::time::Instant::now();
                    for _ in 0..calls.max(1) {
                        std::hint::black_box(planner.plan(std::hint::black_box(&req)).ok());
                    }
                    t.elapsed().as_secs_f64() / calls.max(1) as f64
                })
                .collect::<Vec<_>>()
        });
        times.sort_by(f64::total_cmp);
        Ok(times[times.len() / 2])
    })
}

/// Scene `index` of a generated kind (`experiments::scenes`, the scenes the experiments
/// and `footstepnet generate` draw), as the keyword arguments of `Planner.plan_anytime`,
/// `Planner.forecast_scene` and `Planner.plan`: `start`, `target`, `obstacles`,
/// `polygons`, `start_foot`, `target_foot`.
#[pyfunction]
#[pyo3(signature = (kind, seed = 0, index = 0, *, distance = None, robot = None))]
fn generate_scene<'py>(
    py: Python<'py>,
    kind: &str,
    seed: u64,
    index: u64,
    distance: Option<(f64, f64)>,
    robot: Option<PyRef<'_, PyRobot>>,
) -> PyResult<Bound<'py, PyDict>> {
    use footstepnet::experiments::scenes::{generate_spread, SceneKind, Spread};
    guard(|| {
        let kind = SceneKind::parse(kind).py()?;
        let spread = Spread {
            distance: distance.map(|(lo, hi)| [lo, hi]),
        };
        let robot = robot.map_or_else(RobotConfig::default, |r| r.inner.clone());
        let s = generate_spread(kind, &robot, seed, index, &spread).py()?;
        let foot = |f: Foot| if f == Foot::Left { "left" } else { "right" };
        let d = PyDict::new(py);
        let p = |q: Pose2| (q.x, q.y, q.theta);
        d.set_item("start", p(s.start.1))?;
        d.set_item("target", p(s.target.1))?;
        let obstacles: Vec<[f64; 3]> = s
            .circles
            .iter()
            .map(|c| [c.center.x, c.center.y, c.radius])
            .collect();
        d.set_item("obstacles", obstacles)?;
        let polygons: Vec<Vec<[f64; 2]>> = s
            .polygons
            .iter()
            .map(|q| q.vertices().iter().map(|v| [v.x, v.y]).collect())
            .collect();
        d.set_item("polygons", polygons)?;
        d.set_item("start_foot", foot(s.start.0))?;
        d.set_item("target_foot", foot(s.target.0))?;
        Ok(d)
    })
}

/// The names of the environment presets (the reference's 15 and ours).
#[pyfunction]
fn presets() -> Vec<&'static str> {
    footstepnet::env::PRESETS.to_vec()
}

/// The native part of the `footstepnet` package.
#[pymodule]
fn _footstepnet(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEnv>()?;
    m.add_class::<PyVecEnv>()?;
    m.add_class::<PyRobot>()?;
    m.add_class::<PyModel>()?;
    m.add_class::<PyPlan>()?;
    m.add_class::<PyPlanner>()?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(generate_scene, m)?)?;
    m.add_function(wrap_pyfunction!(bench_plan_rust, m)?)?;
    m.add_function(wrap_pyfunction!(train::train, m)?)?;
    m.add_function(wrap_pyfunction!(model_from_files, m)?)?;
    m.add_function(wrap_pyfunction!(plan_from_state, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
