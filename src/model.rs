//! The model file: the trained actor and critics (safetensors) plus JSON metadata (format
//! version, robot, scene, observation layout, γ, reward, network sizes, training steps,
//! last evaluation). Loading validates all of it.
//!
//! On disk a model is a folder with `model.safetensors` and `model.json`. Tensors are named
//! `actor.{i}.weight` (PyTorch `[out][in]` order), `actor.{i}.bias`, and likewise
//! `critic1.*`, `critic2.*`.

use crate::env::{EnvConfig, RewardConfig, ACTION_DIM};
use crate::error::{write_atomic, Error, Result};
use crate::metrics::EvalReport;
use crate::nn::mlp::{Activation, Mlp, MlpConfig};
use crate::robot::RobotConfig;
use crate::tensors::{NamedTensor, TensorFile};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The model format this build reads and writes.
pub const FORMAT_VERSION: u32 = 1;
const FORMAT_NAME: &str = "footstepnet-model";

/// Everything about a model except its weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelMeta {
    /// Always `footstepnet-model`.
    pub format: String,
    /// [`FORMAT_VERSION`] at writing.
    pub format_version: u32,
    /// The robot the model was trained for.
    pub robot: RobotConfig,
    /// The training scene's preset name.
    pub env_preset: String,
    /// The full training scene.
    pub env: EnvConfig,
    /// Observation entries, in order: [`crate::env::obs::OBS_LAYOUT`] (the paper's 8
    /// floats) or, for a model that sees `k` obstacles, [`crate::env::obs::obs_layout`]
    /// of `k` — which is how loading a model knows its view.
    pub observation_layout: Vec<String>,
    /// Physical action = actor output (in `[-1, 1]`) × this (m, m, rad).
    pub action_scale: [f64; ACTION_DIM],
    /// Discount factor γ the critics were trained with.
    pub gamma: f64,
    /// Reward the critics were trained on.
    pub reward: RewardConfig,
    /// Actor network shape.
    pub actor: MlpConfig,
    /// Critic network shape (both critics).
    pub critic: MlpConfig,
    /// Environment steps of training.
    pub training_steps: u64,
    /// The last evaluation during training, if any.
    pub last_evaluation: Option<EvalReport>,
    /// Forecast calibration `[k, c]`: steps = inverse(−Q / k) + c, fitted on roll-outs
    /// ([`crate::forecast::calibrate`]); `None`: the analytic inversion alone.
    #[serde(default)]
    pub forecast_calibration: Option<[f64; 2]>,
    /// The critics were trained on actions projected onto the feasible ellipsoid
    /// ([`crate::rl::td3::Td3Config::feasible_actions`]): the forecast projects the actor's
    /// output the same way before the critic reads it (files without the field: `false`).
    #[serde(default)]
    pub feasible_actions: bool,
    /// Version of footstepnet that wrote the file.
    pub created_by: String,
    /// Checksum of the `model.safetensors` written with this file
    /// (`fnv1a64:<16 hex digits>`), set by [`Model::to_bytes`]: the two files are written
    /// one after the other, and a run killed between the two renames leaves new weights
    /// beside old metadata (or the reverse), which loading then refuses instead of
    /// reading same-shaped tensors under the wrong metadata. Files without it load
    /// unchecked.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tensors_checksum: Option<String>,
}

/// FNV-1a (64-bit) of `bytes` as `fnv1a64:<hex>`: an integrity check of a file pair, not
/// a cryptographic hash (a dozen lines; no crate needed for it).
fn tensors_checksum(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// Range of a forecast calibration `[a, b]` ([`ModelMeta::forecast_calibration`]): what
/// [`crate::forecast::calibrate`] writes (it clamps its fit into it) and loading accepts.
pub const CALIBRATION_MIN_A: f64 = 1e-3;
/// See [`CALIBRATION_MIN_A`].
pub const CALIBRATION_MAX_A: f64 = 1e3;
/// See [`CALIBRATION_MIN_A`].
pub const CALIBRATION_MAX_B: f64 = 1e3;

/// A trained model.
#[derive(Debug, Clone)]
pub struct Model {
    /// Metadata.
    pub meta: ModelMeta,
    /// The actor π: obs → action in `[-1, 1]³`.
    pub actor: Mlp,
    /// The first critic (forecasting reads this one, as the paper).
    pub critic1: Mlp,
    /// The second critic.
    pub critic2: Mlp,
}

/// The embedded default model's files.
const DEFAULT_TENSORS: &[u8] = include_bytes!("../models/default/model.safetensors");
const DEFAULT_JSON: &str = include_str!("../models/default/model.json");

/// The embedded three-obstacle model's files (`models/clutter`: the anytime planner's
/// assistant where the way is blocked, [`crate::planner::Planner::embedded`]).
const CLUTTER_TENSORS: &[u8] = include_bytes!("../models/clutter/model.safetensors");
const CLUTTER_JSON: &str = include_str!("../models/clutter/model.json");

fn bad(msg: impl Into<String>) -> Error {
    Error::Model(msg.into())
}

impl ModelMeta {
    /// Checks consistency: format, version, robot, scene, layout, shapes.
    ///
    /// # Errors
    /// [`Error::Model`] naming what is wrong.
    pub fn validate(&self) -> Result<()> {
        if self.format != FORMAT_NAME {
            return Err(bad(format!(
                "format is {:?}, expected {FORMAT_NAME:?}",
                self.format
            )));
        }
        if self.format_version != FORMAT_VERSION {
            return Err(bad(format!(
                "format version {} is not supported (this build reads {FORMAT_VERSION})",
                self.format_version
            )));
        }
        self.robot
            .validate()
            .map_err(|e| bad(format!("metadata robot: {e}")))?;
        self.env
            .validate()
            .map_err(|e| bad(format!("metadata env: {e}")))?;
        if self.env.robot != self.robot {
            return Err(bad("metadata env.robot differs from robot"));
        }
        let Some(view) = crate::env::obs::view_of_layout(&self.observation_layout) else {
            return Err(bad(format!(
                "observation layout {:?} is none of this build's ({:?}, optionally followed by obstacle2..obstacle{} x, y_mirrored, radius)",
                self.observation_layout,
                crate::env::obs::OBS_LAYOUT,
                crate::env::obs::MAX_VIEW
            )));
        };
        let obs_dim = crate::env::obs::obs_dim(view);
        let (_, hi) = self.robot.action_box();
        for i in 0..ACTION_DIM {
            if (self.action_scale[i] - hi[i]).abs() > 1e-9 {
                return Err(bad(format!(
                    "action_scale {:?} does not match the robot's action box {hi:?}",
                    self.action_scale
                )));
            }
        }
        if let Some(c) = self.forecast_calibration {
            // steps ≈ inverse(−Q / a) + b: a near 1 (1.23 for the default model, the
            // fit's floor 1e-3 for a critic far off), b a few steps; far outside what
            // `calibrate` writes, the file is corrupt.
            if !(c[0].is_finite()
                && c[1].is_finite()
                && (CALIBRATION_MIN_A..=CALIBRATION_MAX_A).contains(&c[0])
                && c[1].abs() <= CALIBRATION_MAX_B)
            {
                return Err(bad(format!(
                    "forecast_calibration [{}, {}] must be [a, b] with a in [1e-3, 1000] and |b| <= 1000",
                    crate::error::short_number(c[0]),
                    crate::error::short_number(c[1])
                )));
            }
        }
        if !(self.gamma > 0.0 && self.gamma < 1.0) {
            return Err(bad(format!("gamma must be in (0, 1), got {}", self.gamma)));
        }
        let check = |name: &str, c: &MlpConfig, input: usize, output: usize, act: Activation| {
            c.validate().map_err(|e| bad(format!("{name}: {e}")))?;
            if c.input != input || c.output != output || c.output_activation != act {
                return Err(bad(format!(
                    "{name} must map {input} inputs to {output} outputs with {act:?} output, got {} -> {} ({:?})",
                    c.input, c.output, c.output_activation
                )));
            }
            if c.hidden.iter().any(|&w| w > 4096) || c.hidden.len() > 8 {
                return Err(bad(format!(
                    "{name}: hidden layers {:?} are implausible",
                    c.hidden
                )));
            }
            Ok(())
        };
        check("actor", &self.actor, obs_dim, ACTION_DIM, Activation::Tanh)?;
        check(
            "critic",
            &self.critic,
            obs_dim + ACTION_DIM,
            1,
            Activation::Identity,
        )?;
        Ok(())
    }
}

/// The folder inside a model folder that holds its assistant model
/// ([`Model::load_assistant`]).
pub const ASSISTANT_DIR: &str = "assistant";

/// Where the assistant of the model at `path` (a model folder, or either of its files)
/// is: `DIR/assistant` ([`Model::load_assistant`]).
#[must_use]
pub fn assistant_path(path: &Path) -> std::path::PathBuf {
    let dir = if path.is_dir() {
        path
    } else {
        path.parent().unwrap_or(Path::new("."))
    };
    dir.join(ASSISTANT_DIR)
}

impl Model {
    /// The model embedded in the binary (trained on the `general` scene for Sigmaban).
    ///
    /// # Errors
    /// Only if the embedded files are corrupt (a build defect).
    pub fn embedded() -> Result<Model> {
        Self::from_bytes(DEFAULT_TENSORS, DEFAULT_JSON)
    }

    /// The embedded three-obstacle model (`models/clutter`, Sigmaban; docs/results.md,
    /// "a view of several obstacles"): the default planner's assistant behind walls.
    ///
    /// # Errors
    /// [`Error::Model`] if the embedded files are corrupt (a build defect).
    pub fn embedded_clutter() -> Result<Model> {
        Self::from_bytes(CLUTTER_TENSORS, CLUTTER_JSON)
    }

    /// Parses a model from its two files' contents.
    ///
    /// # Errors
    /// [`Error::Model`] for malformed JSON, corrupt or truncated tensors, a missing or
    /// misshapen tensor, non-finite weights, or metadata that does not validate.
    pub fn from_bytes(tensors: &[u8], json: &str) -> Result<Model> {
        let mut meta: ModelMeta =
            serde_json::from_str(json).map_err(|e| bad(format!("model.json: {e}")))?;
        meta.validate()?;
        // Checked, then dropped: it belongs to the file pair, not to the model (a model
        // read from files equals the same model held in memory; saving writes it anew).
        if let Some(want) = meta.tensors_checksum.take() {
            let got = tensors_checksum(tensors);
            if got != want {
                return Err(bad(format!(
                    "model.safetensors does not match model.json (checksum {got}, the metadata says {want}): the pair was not written together (a save cut short?) or one file was replaced"
                )));
            }
        }
        let file =
            TensorFile::parse(tensors).map_err(|e| bad(format!("model.safetensors: {e}")))?;
        let actor = read_mlp(&file, "actor", &meta.actor)?;
        let critic1 = read_mlp(&file, "critic1", &meta.critic)?;
        let critic2 = read_mlp(&file, "critic2", &meta.critic)?;
        let expected = 2 * (meta.actor.hidden.len() + 1) + 4 * (meta.critic.hidden.len() + 1);
        let names = file.names();
        if names.len() != expected {
            return Err(bad(format!(
                "model.safetensors holds {} tensors, expected {expected}",
                names.len()
            )));
        }
        Ok(Model {
            meta,
            actor,
            critic1,
            critic2,
        })
    }

    /// The assistant of the model at `path` (a model folder or either of its files): the
    /// model in its `assistant/` folder ([`assistant_path`]), `None` when there is none.
    /// The default planner of a model folder rolls it out where the way is blocked
    /// ([`crate::planner::Planner::load`]).
    ///
    /// # Errors
    /// As [`Model::load`], for an `assistant/` folder that is not a readable model.
    pub fn load_assistant(path: &Path) -> Result<Option<Model>> {
        let a = assistant_path(path);
        if a.exists() {
            Model::load(&a).map(Some)
        } else {
            Ok(None)
        }
    }

    /// Loads a model folder (or either of its two files' paths).
    ///
    /// # Errors
    /// [`Error::Io`] when a file is unreadable, else as [`Model::from_bytes`].
    pub fn load(path: &Path) -> Result<Model> {
        let is_model_file = path
            .file_name()
            .is_some_and(|n| n == "model.safetensors" || n == "model.json");
        let dir = if path.is_dir() {
            path.to_path_buf()
        } else if is_model_file && path.is_file() {
            path.parent().unwrap_or(Path::new(".")).to_path_buf()
        } else if path.exists() {
            return Err(Error::Model(format!(
                "{}: not a model folder, nor its model.safetensors or model.json",
                path.display()
            )));
        } else {
            return Err(Error::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such model folder"),
            ));
        };
        let tp = dir.join("model.safetensors");
        let jp = dir.join("model.json");
        let tensors = std::fs::read(&tp).map_err(|e| Error::io(&tp, e))?;
        let json = std::fs::read_to_string(&jp).map_err(|e| Error::io(&jp, e))?;
        Self::from_bytes(&tensors, &json).map_err(|e| match e {
            Error::Model(m) => Error::Model(format!("{}: {m}", dir.display())),
            other => other,
        })
    }

    /// Writes `model.safetensors` and `model.json` into `dir` (created if needed), each
    /// atomically.
    ///
    /// # Errors
    /// [`Error::Io`].
    pub fn save(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let (tensors, json) = self.to_bytes()?;
        write_atomic(&dir.join("model.safetensors"), &tensors)?;
        write_atomic(&dir.join("model.json"), json.as_bytes())
    }

    /// The two files' contents.
    ///
    /// # Errors
    /// [`Error::Model`] if serialisation fails (a shape bug).
    pub fn to_bytes(&self) -> Result<(Vec<u8>, String)> {
        let mut owned: Vec<NamedTensor> = Vec::new();
        for (name, net) in [
            ("actor", &self.actor),
            ("critic1", &self.critic1),
            ("critic2", &self.critic2),
        ] {
            push_mlp(&mut owned, name, net);
        }
        let bytes = crate::tensors::to_bytes(&owned, None).map_err(bad)?;
        let meta = ModelMeta {
            tensors_checksum: Some(tensors_checksum(&bytes)),
            ..self.meta.clone()
        };
        let json = serde_json::to_string_pretty(&meta).map_err(|e| bad(e.to_string()))?;
        Ok((bytes, json))
    }

    /// Metadata for a model trained on `env` with `gamma`; the observation layout follows
    /// the actor's input width (8: the paper's; `8 + 3(k − 1)`: `k` obstacles seen).
    #[must_use]
    pub fn make_meta(
        env_preset: &str,
        env: &EnvConfig,
        gamma: f64,
        actor: &MlpConfig,
        critic: &MlpConfig,
        training_steps: u64,
        last_evaluation: Option<EvalReport>,
    ) -> ModelMeta {
        let (_, hi) = env.robot.action_box();
        ModelMeta {
            format: FORMAT_NAME.into(),
            format_version: FORMAT_VERSION,
            robot: env.robot.clone(),
            env_preset: env_preset.into(),
            env: env.clone(),
            observation_layout: crate::env::obs::obs_layout(
                (actor.input.saturating_sub(crate::env::OBS_DIM) / 3 + 1)
                    .min(crate::env::obs::MAX_VIEW),
            ),
            action_scale: hi,
            gamma,
            reward: env.reward.clone(),
            actor: actor.clone(),
            critic: critic.clone(),
            training_steps,
            last_evaluation,
            forecast_calibration: None,
            feasible_actions: false,
            created_by: format!("footstepnet {}", env!("CARGO_PKG_VERSION")),
            tensors_checksum: None,
        }
    }

    /// Whether observations without an obstacle must be given a radius-0 stand-in
    /// ([`crate::env::obs::fill_absent_obstacle`]): true when every episode of the training
    /// scene held an obstacle, so the reference's all-zero "no obstacle" encoding was never
    /// seen in training. The planner, the forecast and `eval` apply it.
    #[must_use]
    pub fn needs_obstacle_stand_in(&self) -> bool {
        self.meta.env.obstacle.is_some()
    }

    /// How many obstacles the model sees (1: the paper's 8-float observation), from its
    /// observation layout.
    #[must_use]
    pub fn view_obstacles(&self) -> usize {
        crate::env::obs::view_of_layout(&self.meta.observation_layout).unwrap_or(1)
    }

    /// The actor's raw action for an environment observation, in physical units (applies
    /// the stand-in obstacle when the model needs it). An observation narrower than the
    /// model's ([`crate::env::obs::obs_dim`] of [`Model::view_obstacles`]; e.g. the
    /// paper's 8 floats given to a model that sees three obstacles) is read with the
    /// missing further obstacles absent (zeros); a wider one is cut to the model's width.
    #[must_use]
    pub fn policy_action(&self, obs: &[f32], scratch: &mut Vec<f32>) -> [f64; ACTION_DIM] {
        let mut o = [0.0f32; crate::env::obs::MAX_OBS_DIM];
        let o = &mut o[..self.actor.config().input];
        let n = obs.len().min(o.len());
        o[..n].copy_from_slice(&obs[..n]);
        if self.needs_obstacle_stand_in() {
            crate::env::obs::fill_absent_obstacle(o);
        }
        let mut out = [0.0f32; ACTION_DIM];
        self.actor.forward_one(o, &mut out, scratch);
        std::array::from_fn(|k| f64::from(out[k]) * self.meta.action_scale[k])
    }

    /// Checks that this model was trained for `robot` (same geometry and limits).
    ///
    /// # Errors
    /// [`Error::Model`] describing the mismatch.
    pub fn check_robot(&self, robot: &RobotConfig) -> Result<()> {
        if &self.meta.robot == robot {
            return Ok(());
        }
        // Name the fields that differ: `key model's (model) vs given`.
        let fields = |r: &RobotConfig| -> Vec<(String, String)> {
            match serde_json::to_value(r) {
                Ok(serde_json::Value::Object(m)) => {
                    m.into_iter().map(|(k, v)| (k, v.to_string())).collect()
                }
                _ => Vec::new(),
            }
        };
        let (mine, given) = (fields(&self.meta.robot), fields(robot));
        let mut diff: Vec<String> = Vec::new();
        for (k, v) in &mine {
            let g = given
                .iter()
                .find(|(gk, _)| gk == k)
                .map(|(_, g)| g.as_str());
            if g != Some(v.as_str()) {
                diff.push(format!("{k} {v} (model) vs {}", g.unwrap_or("default")));
            }
        }
        for (k, g) in &given {
            if !mine.iter().any(|(mk, _)| mk == k) {
                diff.push(format!("{k} default (model) vs {g}"));
            }
        }
        Err(bad(format!(
            "the model was trained for another robot: {}; train one for this robot with `footstepnet train`",
            diff.join(", ")
        )))
    }
}

/// Appends an MLP's tensors (PyTorch layout) under `prefix`.
pub(crate) fn push_mlp(out: &mut Vec<NamedTensor>, prefix: &str, net: &Mlp) {
    for (i, l) in net.layout().iter().enumerate() {
        out.push((
            format!("{prefix}.{i}.weight"),
            vec![l.output, l.input],
            net.layer_weights(i),
        ));
        out.push((
            format!("{prefix}.{i}.bias"),
            vec![l.output],
            net.layer_bias(i).to_vec(),
        ));
    }
}

/// Reads an MLP of shape `config` stored under `prefix`, rejecting non-finite weights.
pub(crate) fn read_mlp(file: &TensorFile<'_>, prefix: &str, config: &MlpConfig) -> Result<Mlp> {
    let mut net = Mlp::zeros(config.clone()).map_err(bad)?;
    let widths = config.widths();
    for i in 0..widths.len() - 1 {
        let w = file
            .f32(&format!("{prefix}.{i}.weight"), &[widths[i + 1], widths[i]])
            .map_err(bad)?;
        let b = file
            .f32(&format!("{prefix}.{i}.bias"), &[widths[i + 1]])
            .map_err(bad)?;
        if w.iter().chain(&b).any(|v| !v.is_finite()) {
            return Err(bad(format!("{prefix}.{i}: non-finite weights")));
        }
        net.set_layer(i, &w, &b).map_err(bad)?;
    }
    Ok(net)
}

#[cfg(test)]
mod checksum_tests {
    use super::*;

    /// A weights file from another save (same shapes, other numbers) beside this
    /// metadata is refused; metadata without a checksum (files of earlier versions)
    /// still loads.
    #[test]
    fn a_mismatched_file_pair_is_refused() {
        let m = Model::embedded().unwrap();
        let (mut tensors, json) = m.to_bytes().unwrap();
        assert!(Model::from_bytes(&tensors, &json).is_ok());
        // The last byte is inside the last tensor's data: another number, same shape.
        let n = tensors.len();
        tensors[n - 1] ^= 0x01;
        let e = Model::from_bytes(&tensors, &json).unwrap_err().to_string();
        assert!(e.contains("does not match model.json"), "{e}");
        let mut meta: serde_json::Value = serde_json::from_str(&json).unwrap();
        meta.as_object_mut().unwrap().remove("tensors_checksum");
        assert!(Model::from_bytes(&tensors, &meta.to_string()).is_ok());
    }

    /// Every shipped model (the embedded ones too) carries its weights' checksum, and it
    /// matches: a model folder replaced by hand without one would load unchecked.
    #[test]
    fn shipped_models_carry_a_matching_checksum() {
        for d in [
            "models/default",
            "models/clutter",
            "models/nao-like",
            "models/nao-like/assistant",
        ] {
            let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(d);
            let json = std::fs::read_to_string(dir.join("model.json")).unwrap();
            let meta: serde_json::Value = serde_json::from_str(&json).unwrap();
            let want = meta["tensors_checksum"]
                .as_str()
                .unwrap_or_else(|| panic!("{d}"));
            let tensors = std::fs::read(dir.join("model.safetensors")).unwrap();
            assert_eq!(tensors_checksum(&tensors), want, "{d}");
            Model::load(&dir).unwrap();
        }
        assert!(Model::embedded().is_ok());
    }

    /// Loading takes every calibration `calibrate` can write (its fit is clamped into the
    /// same range) and refuses a corrupt one.
    #[test]
    fn calibrations_in_the_written_range_load() {
        let m = Model::embedded().unwrap();
        let (_, json) = m.to_bytes().unwrap();
        let m0 = Model::embedded().unwrap();
        let (tensors, _) = m0.to_bytes().unwrap();
        let with = |c: serde_json::Value| {
            let mut meta: serde_json::Value = serde_json::from_str(&json).unwrap();
            meta.as_object_mut().unwrap().remove("tensors_checksum");
            meta["forecast_calibration"] = c;
            Model::from_bytes(&tensors, &meta.to_string())
        };
        assert!(with(serde_json::json!([CALIBRATION_MIN_A, 0.0])).is_ok());
        assert!(with(serde_json::json!([0.0243, -CALIBRATION_MAX_B])).is_ok());
        assert!(with(serde_json::json!([1e308, 1e308])).is_err());
        assert!(with(serde_json::json!([1.0, 5000.0])).is_err());
    }
}
