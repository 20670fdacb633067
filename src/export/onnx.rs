//! ONNX export of the actor and the critic, for inference outside Rust (ONNX Runtime,
//! OpenVINO, TensorRT, …).
//!
//! The ONNX protobuf is encoded by hand: the handful of messages an MLP needs
//! (`ModelProto`, `GraphProto`, `NodeProto`, `AttributeProto`, `TensorProto`,
//! `ValueInfoProto`, `TypeProto`, `OperatorSetIdProto`, `StringStringEntryProto`) are a few
//! varint / length-delimited fields each, so no protobuf or ONNX crate is needed. Field
//! numbers are those of `onnx.proto`; fields are written in increasing field-number order
//! and repeated scalars unpacked, as the reference protobuf serializer does, so
//! `onnx.load(f).SerializeToString()` gives back the same bytes.
//!
//! # The exported graphs (opset 17, IR version 8, float32)
//!
//! **`actor.onnx`** — input `obs` `[batch, 8]`; outputs
//! - `action` `[batch, 3]`: the actor's raw output (`tanh`, in `[-1, 1]`), and
//! - `action_physical` `[batch, 3]`: `action * action_scale` — the step `(dx [m], dy [m],
//!   dθ [rad])` *before* clipping to the feasible step set.
//!
//! **`critic.onnx`** — inputs `obs` `[batch, 8]` and `action` `[batch, 3]` (the scaled
//! action in `[-1, 1]`, i.e. the actor's `action` output, not `action_physical`); output `q`
//! `[batch, 1]`. The graph concatenates `[obs, action]` along axis 1 and runs the MLP.
//!
//! Each linear layer is a `Gemm` with `transB = 1` (weights stored in PyTorch's
//! `[out][in]` order as `raw_data`, little-endian f32), hidden layers are followed by
//! `LeakyRelu` (`alpha` = [`MlpConfig::leaky_slope`](crate::nn::mlp::MlpConfig)), the output
//! layer by `Tanh` when the network's output activation is
//! [`Activation::Tanh`](crate::nn::mlp::Activation) (the actor) and by nothing when it is
//! `Identity` (the critic).
//!
//! # Frame: the mirrored right-support frame
//!
//! Observations (see [`crate::env::obs`]) are expressed in the support foot's frame,
//! **mirrored so that the policy always stands on its right foot**: with σ = +1 on a right
//! support and σ = −1 on a left one, the entries are `[target_x, σ·target_y, cos θ, σ·sin θ,
//! support_is_target_foot, obstacle_x, σ·obstacle_y, obstacle_radius]` (zeros for the
//! obstacle when there is none). The actions are in the same mirrored frame: on a left
//! support the caller negates `dy` and `dθ` of `action_physical` (then clips the step, see
//! [`crate::env::sim::displacement`]) — the exported graphs do neither.
//!
//! The same information is stored in each model's `doc_string` and in its metadata
//! (`metadata_props`: `obs_layout`, `action_layout`, `action_scale`, `frame`,
//! `leaky_slope`), which ONNX Runtime exposes as `custom_metadata_map`.
//!
//! [`write_onnx_dir`] also writes a `reference.json` with sample inputs and this crate's
//! outputs for them, which `onnx_check.py` compares against ONNX Runtime.

use std::path::Path;

use crate::env::obs::{ACTION_DIM, OBS_DIM, OBS_LAYOUT};
use crate::error::write_atomic;
use crate::nn::mlp::{Activation, Mlp};

/// ONNX IR version written in `ModelProto.ir_version` (IR 8 = ONNX 1.13+, opset ≤ 18).
pub const IR_VERSION: i64 = 8;
/// Default-domain operator set version (`ai.onnx` opset 17).
pub const OPSET_VERSION: i64 = 17;
/// `ModelProto.producer_name`.
pub const PRODUCER_NAME: &str = "footstepnet";
/// Name of the symbolic (dynamic) batch dimension of every input and output.
pub const BATCH_DIM: &str = "batch";
/// Names of the action entries (mirrored right-support frame), in order.
pub const ACTION_LAYOUT: [&str; ACTION_DIM] = ["dx", "dy_mirrored", "dtheta_mirrored"];
/// Value of the `frame` metadata entry.
pub const FRAME: &str = "mirrored_right_support";

const ACTOR_DOC: &str = "footstepnet TD3 actor (footstep policy). \
Input 'obs' float32 [batch, 8]: the observation in the mirrored right-support frame \
(sigma = +1 on a right support foot, -1 on a left one): [target_x, sigma*target_y, \
cos(target_theta), sigma*sin(target_theta), support_is_target_foot (0/1), obstacle_x, \
sigma*obstacle_y, obstacle_radius] (obstacle entries 0 when there is none); positions in m, \
relative to the support foot. \
Output 'action' float32 [batch, 3]: tanh output in [-1, 1] (dx, dy, dtheta; mirrored frame). \
Output 'action_physical' float32 [batch, 3]: action * action_scale = (dx m, dy m, dtheta rad) \
in the mirrored frame, before clipping: on a left support negate dy and dtheta, then clip \
to the robot's feasible step set.";

const CRITIC_DOC: &str = "footstepnet TD3 critic (Q function). \
Input 'obs' float32 [batch, 8]: the observation in the mirrored right-support frame \
(sigma = +1 on a right support foot, -1 on a left one): [target_x, sigma*target_y, \
cos(target_theta), sigma*sin(target_theta), support_is_target_foot (0/1), obstacle_x, \
sigma*obstacle_y, obstacle_radius]. \
Input 'action' float32 [batch, 3]: the scaled action in [-1, 1] (the actor's 'action' output, \
not 'action_physical'), mirrored frame. \
Output 'q' float32 [batch, 1]: Q(obs, action), computed on concat([obs, action], axis=1).";

/// Minimal protobuf writer (wire format only) and the `onnx.proto` field numbers used.
mod pb {
    /// Wire type of varint fields (`int32`, `int64`, enums).
    const VARINT: u8 = 0;
    /// Wire type of length-delimited fields (strings, bytes, sub-messages).
    const LEN: u8 = 2;
    /// Wire type of `float` fields.
    const FIXED32: u8 = 5;

    /// One message being encoded.
    #[derive(Default)]
    pub struct Msg(pub Vec<u8>);

    impl Msg {
        pub fn new() -> Self {
            Self::default()
        }

        fn varint(&mut self, mut v: u64) {
            while v >= 0x80 {
                self.0.push((v as u8) | 0x80);
                v >>= 7;
            }
            self.0.push(v as u8);
        }

        fn tag(&mut self, field: u32, wire: u8) {
            self.varint((u64::from(field) << 3) | u64::from(wire));
        }

        /// `int32` / `int64` / enum field (negative values take ten bytes, as in protobuf).
        pub fn int(&mut self, field: u32, v: i64) -> &mut Self {
            self.tag(field, VARINT);
            self.varint(v as u64);
            self
        }

        pub fn float(&mut self, field: u32, v: f32) -> &mut Self {
            self.tag(field, FIXED32);
            self.0.extend_from_slice(&v.to_le_bytes());
            self
        }

        pub fn bytes(&mut self, field: u32, b: &[u8]) -> &mut Self {
            self.tag(field, LEN);
            self.varint(b.len() as u64);
            self.0.extend_from_slice(b);
            self
        }

        pub fn str(&mut self, field: u32, s: &str) -> &mut Self {
            self.bytes(field, s.as_bytes())
        }

        pub fn msg(&mut self, field: u32, m: &Msg) -> &mut Self {
            self.bytes(field, &m.0)
        }
    }

    // Field numbers from onnx.proto (same in onnx.proto3).
    pub mod model {
        pub const IR_VERSION: u32 = 1;
        pub const PRODUCER_NAME: u32 = 2;
        pub const PRODUCER_VERSION: u32 = 3;
        pub const DOC_STRING: u32 = 6;
        pub const GRAPH: u32 = 7;
        pub const OPSET_IMPORT: u32 = 8;
        pub const METADATA_PROPS: u32 = 14;
    }
    pub mod opset {
        pub const DOMAIN: u32 = 1;
        pub const VERSION: u32 = 2;
    }
    pub mod entry {
        pub const KEY: u32 = 1;
        pub const VALUE: u32 = 2;
    }
    pub mod graph {
        pub const NODE: u32 = 1;
        pub const NAME: u32 = 2;
        pub const INITIALIZER: u32 = 5;
        pub const DOC_STRING: u32 = 10;
        pub const INPUT: u32 = 11;
        pub const OUTPUT: u32 = 12;
    }
    pub mod node {
        pub const INPUT: u32 = 1;
        pub const OUTPUT: u32 = 2;
        pub const NAME: u32 = 3;
        pub const OP_TYPE: u32 = 4;
        pub const ATTRIBUTE: u32 = 5;
    }
    pub mod attr {
        pub const NAME: u32 = 1;
        pub const F: u32 = 2;
        pub const I: u32 = 3;
        pub const TYPE: u32 = 20;
        /// `AttributeProto.AttributeType.FLOAT`.
        pub const TYPE_FLOAT: i64 = 1;
        /// `AttributeProto.AttributeType.INT`.
        pub const TYPE_INT: i64 = 2;
    }
    pub mod tensor {
        pub const DIMS: u32 = 1;
        pub const DATA_TYPE: u32 = 2;
        pub const NAME: u32 = 8;
        pub const RAW_DATA: u32 = 9;
        /// `TensorProto.DataType.FLOAT`.
        pub const FLOAT: i64 = 1;
    }
    pub mod value_info {
        pub const NAME: u32 = 1;
        pub const TYPE: u32 = 2;
        pub const DOC_STRING: u32 = 3;
    }
    pub mod type_proto {
        pub const TENSOR_TYPE: u32 = 1;
        pub const ELEM_TYPE: u32 = 1;
        pub const SHAPE: u32 = 2;
        pub const DIM: u32 = 1;
        pub const DIM_VALUE: u32 = 1;
        pub const DIM_PARAM: u32 = 2;
    }
}

use pb::Msg;

/// A float32 initializer of shape `dims`, stored as little-endian `raw_data`.
fn tensor_f32(name: &str, dims: &[usize], data: &[f32]) -> Msg {
    use pb::tensor as t;
    debug_assert_eq!(dims.iter().product::<usize>(), data.len());
    let mut m = Msg::new();
    for &d in dims {
        m.int(t::DIMS, d as i64);
    }
    m.int(t::DATA_TYPE, t::FLOAT).str(t::NAME, name);
    let raw: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    m.bytes(t::RAW_DATA, &raw);
    m
}

/// A float32 graph input/output of shape `[batch, width]`.
fn value_info(name: &str, width: usize, doc: &str) -> Msg {
    use pb::type_proto as tp;
    let mut batch = Msg::new();
    batch.str(tp::DIM_PARAM, BATCH_DIM);
    let mut w = Msg::new();
    w.int(tp::DIM_VALUE, width as i64);
    let mut shape = Msg::new();
    shape.msg(tp::DIM, &batch).msg(tp::DIM, &w);
    let mut tensor = Msg::new();
    tensor
        .int(tp::ELEM_TYPE, pb::tensor::FLOAT)
        .msg(tp::SHAPE, &shape);
    let mut ty = Msg::new();
    ty.msg(tp::TENSOR_TYPE, &tensor);
    let mut m = Msg::new();
    m.str(pb::value_info::NAME, name)
        .msg(pb::value_info::TYPE, &ty)
        .str(pb::value_info::DOC_STRING, doc);
    m
}

enum Attr {
    Int(&'static str, i64),
    Float(&'static str, f32),
}

fn node(op: &str, name: &str, inputs: &[&str], outputs: &[&str], attrs: &[Attr]) -> Msg {
    use pb::{attr as a, node as n};
    let mut m = Msg::new();
    for i in inputs {
        m.str(n::INPUT, i);
    }
    for o in outputs {
        m.str(n::OUTPUT, o);
    }
    m.str(n::NAME, name).str(n::OP_TYPE, op);
    for at in attrs {
        let mut am = Msg::new();
        match *at {
            Attr::Float(name, f) => am
                .str(a::NAME, name)
                .float(a::F, f)
                .int(a::TYPE, a::TYPE_FLOAT),
            Attr::Int(name, i) => am.str(a::NAME, name).int(a::I, i).int(a::TYPE, a::TYPE_INT),
        };
        m.msg(n::ATTRIBUTE, &am);
    }
    m
}

/// Nodes and initializers of `mlp` reading tensor `input` and writing tensor `output`;
/// names are prefixed by `prefix` (`"actor"` / `"critic"`).
fn mlp_graph(mlp: &Mlp, prefix: &str, input: &str, output: &str) -> (Vec<Msg>, Vec<Msg>) {
    let cfg = mlp.config();
    let nl = mlp.num_layers();
    let mut nodes = Vec::new();
    let mut inits = Vec::new();
    let mut cur = input.to_string();
    for (i, l) in mlp.layout().iter().enumerate() {
        let last = i + 1 == nl;
        let w = format!("{prefix}.layer{i}.weight");
        let b = format!("{prefix}.layer{i}.bias");
        inits.push(tensor_f32(&w, &[l.output, l.input], &mlp.layer_weights(i)));
        inits.push(tensor_f32(&b, &[l.output], mlp.layer_bias(i)));
        let lin = if last && cfg.output_activation == Activation::Identity {
            output.to_string()
        } else {
            format!("{prefix}.linear{i}")
        };
        nodes.push(node(
            "Gemm",
            &format!("{prefix}.gemm{i}"),
            &[&cur, &w, &b],
            &[&lin],
            &[Attr::Int("transB", 1)],
        ));
        if !last {
            let h = format!("{prefix}.hidden{i}");
            nodes.push(node(
                "LeakyRelu",
                &format!("{prefix}.leaky_relu{i}"),
                &[&lin],
                &[&h],
                &[Attr::Float("alpha", cfg.leaky_slope)],
            ));
            cur = h;
        } else if cfg.output_activation == Activation::Tanh {
            nodes.push(node(
                "Tanh",
                &format!("{prefix}.tanh"),
                &[&lin],
                &[output],
                &[],
            ));
        }
    }
    (nodes, inits)
}

fn metadata(mlp: &Mlp, action_scale: Option<[f64; ACTION_DIM]>) -> Vec<(String, String)> {
    let mut md = vec![
        ("obs_layout".to_string(), OBS_LAYOUT.join(",")),
        ("action_layout".to_string(), ACTION_LAYOUT.join(",")),
        ("frame".to_string(), FRAME.to_string()),
        (
            "leaky_slope".to_string(),
            format!("{}", mlp.config().leaky_slope),
        ),
    ];
    if let Some([x, y, t]) = action_scale {
        md.push(("action_scale".to_string(), format!("[{x}, {y}, {t}]")));
    }
    md
}

/// Assembles the `ModelProto`.
#[allow(clippy::too_many_arguments)]
fn model_bytes(
    graph_name: &str,
    doc: &str,
    nodes: &[Msg],
    inits: &[Msg],
    inputs: &[Msg],
    outputs: &[Msg],
    metadata: &[(String, String)],
) -> Vec<u8> {
    use pb::{graph as g, model as m};
    let mut graph = Msg::new();
    for n in nodes {
        graph.msg(g::NODE, n);
    }
    graph.str(g::NAME, graph_name);
    for t in inits {
        graph.msg(g::INITIALIZER, t);
    }
    graph.str(g::DOC_STRING, doc);
    for i in inputs {
        graph.msg(g::INPUT, i);
    }
    for o in outputs {
        graph.msg(g::OUTPUT, o);
    }
    let mut opset = Msg::new();
    opset
        .str(pb::opset::DOMAIN, "")
        .int(pb::opset::VERSION, OPSET_VERSION);
    let mut model = Msg::new();
    model
        .int(m::IR_VERSION, IR_VERSION)
        .str(m::PRODUCER_NAME, PRODUCER_NAME)
        .str(m::PRODUCER_VERSION, env!("CARGO_PKG_VERSION"))
        .str(m::DOC_STRING, doc)
        .msg(m::GRAPH, &graph)
        .msg(m::OPSET_IMPORT, &opset);
    for (k, v) in metadata {
        let mut e = Msg::new();
        e.str(pb::entry::KEY, k).str(pb::entry::VALUE, v);
        model.msg(m::METADATA_PROPS, &e);
    }
    model.0
}

fn check_actor(actor: &Mlp) -> Result<(), String> {
    let c = actor.config();
    if c.input != OBS_DIM || c.output != ACTION_DIM {
        return Err(format!(
            "actor_onnx: the actor must map {OBS_DIM} -> {ACTION_DIM}, got {} -> {}",
            c.input, c.output
        ));
    }
    Ok(())
}

fn check_critic(critic: &Mlp) -> Result<(), String> {
    let c = critic.config();
    if c.input != OBS_DIM + ACTION_DIM || c.output != 1 {
        return Err(format!(
            "critic_onnx: the critic must map {} -> 1, got {} -> {}",
            OBS_DIM + ACTION_DIM,
            c.input,
            c.output
        ));
    }
    Ok(())
}

/// Serialises the actor as an ONNX model (opset 17, IR 8).
///
/// Input `obs` float32 `[batch, 8]`: the observation in the **mirrored right-support frame**
/// ([`crate::env::obs`]: positions relative to the support foot, `y` and `sin θ` negated on
/// a left support). Outputs `action` float32 `[batch, 3]` — the network's output (`tanh`,
/// in `[-1, 1]`; no `Tanh` node if the network's output activation is `Identity`) — and
/// `action_physical` `[batch, 3]` = `action * action_scale` (`dx` m, `dy` m, `dθ` rad), still
/// in the mirrored frame and unclipped: on a left support negate `dy`, `dθ`, then clip (see
/// the [module docs](self)). `action_scale` is rounded to f32.
///
/// # Panics
/// If `actor` does not map [`OBS_DIM`] inputs to [`ACTION_DIM`] outputs.
#[must_use]
pub fn actor_onnx(actor: &Mlp, action_scale: [f64; ACTION_DIM]) -> Vec<u8> {
    if let Err(e) = check_actor(actor) {
        panic!("{e}");
    }
    let (mut nodes, mut inits) = mlp_graph(actor, "actor", "obs", "action");
    let scale: Vec<f32> = action_scale.iter().map(|&s| s as f32).collect();
    inits.push(tensor_f32("action_scale", &[ACTION_DIM], &scale));
    nodes.push(node(
        "Mul",
        "actor.scale",
        &["action", "action_scale"],
        &["action_physical"],
        &[],
    ));
    let inputs = [value_info(
        "obs",
        OBS_DIM,
        "observation, mirrored right-support frame (see model doc_string)",
    )];
    let outputs = [
        value_info(
            "action",
            ACTION_DIM,
            "tanh action in [-1, 1], mirrored frame",
        ),
        value_info(
            "action_physical",
            ACTION_DIM,
            "action * action_scale: (dx m, dy m, dtheta rad), mirrored frame, unclipped",
        ),
    ];
    model_bytes(
        "footstepnet_actor",
        ACTOR_DOC,
        &nodes,
        &inits,
        &inputs,
        &outputs,
        &metadata(actor, Some(action_scale)),
    )
}

/// Serialises the critic as an ONNX model (opset 17, IR 8).
///
/// Inputs `obs` float32 `[batch, 8]` (mirrored right-support frame, as for [`actor_onnx`])
/// and `action` float32 `[batch, 3]` — the **scaled** action in `[-1, 1]` (the actor's
/// `action` output, not `action_physical`), also in the mirrored frame. The graph computes
/// `Concat([obs, action], axis = 1)` and runs the network; output `q` float32 `[batch, 1]`.
///
/// # Panics
/// If `critic` does not map `OBS_DIM + ACTION_DIM` inputs to 1 output.
#[must_use]
pub fn critic_onnx(critic: &Mlp) -> Vec<u8> {
    if let Err(e) = check_critic(critic) {
        panic!("{e}");
    }
    let (mlp_nodes, inits) = mlp_graph(critic, "critic", "critic.input", "q");
    let mut nodes = vec![node(
        "Concat",
        "critic.concat",
        &["obs", "action"],
        &["critic.input"],
        &[Attr::Int("axis", 1)],
    )];
    nodes.extend(mlp_nodes);
    let inputs = [
        value_info(
            "obs",
            OBS_DIM,
            "observation, mirrored right-support frame (see model doc_string)",
        ),
        value_info(
            "action",
            ACTION_DIM,
            "scaled action in [-1, 1] (actor 'action' output), mirrored frame",
        ),
    ];
    let outputs = [value_info("q", 1, "Q(obs, action)")];
    model_bytes(
        "footstepnet_critic",
        CRITIC_DOC,
        &nodes,
        &inits,
        &inputs,
        &outputs,
        &metadata(critic, None),
    )
}

/// SplitMix64: deterministic sample inputs without an RNG dependency.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Number of samples in `reference.json`.
const N_REFERENCE: usize = 16;

/// Deterministic, plausible observations: a fixed "target 1 m ahead" one, then random
/// targets with and without obstacles, and two out-of-range ones (saturated tanh).
fn reference_observations() -> Vec<[f32; OBS_DIM]> {
    let mut r = SplitMix(0x5EED_F007);
    let mut out = vec![[1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0]];
    while out.len() < N_REFERENCE - 2 {
        let th = r.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let with_obstacle = out.len() % 2 == 0;
        let (ox, oy, or) = if with_obstacle {
            (
                r.uniform(-1.0, 2.0),
                r.uniform(-1.0, 1.0),
                r.uniform(0.05, 0.5),
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        let o = [
            r.uniform(-3.0, 3.0),
            r.uniform(-3.0, 3.0),
            th.cos(),
            th.sin(),
            f64::from(u8::from(r.next_u64() & 1 == 1)),
            ox,
            oy,
            or,
        ];
        out.push(o.map(|v| v as f32));
    }
    out.push([40.0, -35.0, -1.0, 0.0, 0.0, 5.0, -5.0, 2.0]);
    out.push([-40.0, 35.0, 0.0, -1.0, 1.0, -5.0, 5.0, 0.1]);
    out
}

/// `reference.json`: sample inputs with the outputs of [`Mlp::forward_one`] (the path used
/// at inference time), for cross-checking an ONNX runtime.
fn reference_json(actor: &Mlp, critic: &Mlp, action_scale: [f64; ACTION_DIM]) -> String {
    let obs = reference_observations();
    let mut scratch = Vec::new();
    let mut act = Vec::with_capacity(obs.len());
    let mut phys = Vec::with_capacity(obs.len());
    for o in &obs {
        let mut a = [0.0f32; ACTION_DIM];
        actor.forward_one(o, &mut a, &mut scratch);
        phys.push(std::array::from_fn::<f64, ACTION_DIM, _>(|k| {
            f64::from(a[k]) * action_scale[k]
        }));
        act.push(a);
    }
    // Critic actions: the actor's own action on even samples (Q on-policy), random ones in
    // [-1, 1] on odd samples, and the corners of the box on the last two.
    let mut r = SplitMix(0xC417_1C50);
    let n = obs.len();
    let critic_act: Vec<[f32; ACTION_DIM]> = (0..n)
        .map(|i| match i {
            _ if i == n - 2 => [1.0, 1.0, 1.0],
            _ if i == n - 1 => [-1.0, -1.0, -1.0],
            _ if i % 2 == 0 => act[i],
            _ => std::array::from_fn(|_| r.uniform(-1.0, 1.0) as f32),
        })
        .collect();
    let q: Vec<[f32; 1]> = obs
        .iter()
        .zip(&critic_act)
        .map(|(o, a)| {
            let mut x = [0.0f32; OBS_DIM + ACTION_DIM];
            x[..OBS_DIM].copy_from_slice(o);
            x[OBS_DIM..].copy_from_slice(a);
            let mut y = [0.0f32; 1];
            critic.forward_one(&x, &mut y, &mut scratch);
            y
        })
        .collect();
    let v = serde_json::json!({
        "format": 1,
        "producer": PRODUCER_NAME,
        "frame": FRAME,
        "obs_layout": OBS_LAYOUT,
        "action_layout": ACTION_LAYOUT,
        "action_scale": action_scale,
        "atol": 1e-5,
        "actor": { "obs": obs, "action": act, "action_physical": phys },
        "critic": { "obs": obs, "action": critic_act, "q": q },
    });
    serde_json::to_string_pretty(&v).expect("reference.json serialisation cannot fail")
}

/// Writes `actor.onnx` ([`actor_onnx`]), `critic.onnx` ([`critic_onnx`]) and
/// `reference.json` into `dir` (created if missing), each atomically (temporary file in
/// `dir`, fsync, rename).
///
/// `reference.json` holds 16 sample inputs (`actor.obs`, `critic.obs`,
/// `critic.action`) and this crate's outputs for them (`actor.action`,
/// `actor.action_physical`, `critic.q`, computed with [`Mlp::forward_one`]), plus
/// `action_scale`, the layouts and a tolerance `atol`; `onnx_check.py DIR` compares them
/// with ONNX Runtime.
///
/// # Errors
/// [`crate::Error::InvalidInput`] when the networks have the wrong shapes (actor
/// `8 -> 3`, critic `11 -> 1`) or `action_scale` is not finite; [`crate::Error::Io`]
/// otherwise. Each file is written atomically.
pub fn write_onnx_dir(
    dir: &Path,
    actor: &Mlp,
    critic: &Mlp,
    action_scale: [f64; ACTION_DIM],
) -> crate::Result<()> {
    let invalid = crate::Error::InvalidInput;
    check_actor(actor).map_err(invalid)?;
    check_critic(critic).map_err(invalid)?;
    if !action_scale.iter().all(|s| s.is_finite()) {
        return Err(invalid(format!(
            "write_onnx_dir: action_scale must be finite, got {action_scale:?}"
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::io(dir, e))?;
    write_atomic(&dir.join("actor.onnx"), &actor_onnx(actor, action_scale))?;
    write_atomic(&dir.join("critic.onnx"), &critic_onnx(critic))?;
    write_atomic(
        &dir.join("reference.json"),
        reference_json(actor, critic, action_scale).as_bytes(),
    )
}

#[cfg(test)]
#[allow(clippy::float_cmp, clippy::needless_range_loop)] // exact equality is the point here
mod tests {
    use super::*;
    use crate::nn::mlp::MlpConfig;
    use crate::testutil::temp_dir;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;
    use std::collections::HashMap;

    // ---- a minimal protobuf reader -------------------------------------------------

    #[derive(Clone, Copy, Debug, PartialEq)]
    enum V<'a> {
        Int(u64),
        F32(u32),
        Len(&'a [u8]),
    }

    fn read_varint(b: &[u8], pos: &mut usize) -> u64 {
        let mut v = 0u64;
        for shift in (0..64).step_by(7) {
            let byte = b[*pos];
            *pos += 1;
            v |= u64::from(byte & 0x7f) << shift;
            if byte < 0x80 {
                return v;
            }
        }
        panic!("varint too long");
    }

    /// All `(field, value)` pairs of a message, in wire order; panics on malformed input.
    fn parse(b: &[u8]) -> Vec<(u32, V<'_>)> {
        let mut pos = 0;
        let mut out = Vec::new();
        while pos < b.len() {
            let key = read_varint(b, &mut pos);
            let field = u32::try_from(key >> 3).unwrap();
            assert!(field > 0, "field number 0");
            let v = match key & 7 {
                0 => V::Int(read_varint(b, &mut pos)),
                2 => {
                    let len = usize::try_from(read_varint(b, &mut pos)).unwrap();
                    let s = &b[pos..pos + len];
                    pos += len;
                    V::Len(s)
                }
                5 => {
                    let s = u32::from_le_bytes(b[pos..pos + 4].try_into().unwrap());
                    pos += 4;
                    V::F32(s)
                }
                w => panic!("unexpected wire type {w}"),
            };
            out.push((field, v));
        }
        assert_eq!(pos, b.len());
        out
    }

    fn all(b: &[u8], f: u32) -> Vec<V<'_>> {
        parse(b)
            .into_iter()
            .filter(|(k, _)| *k == f)
            .map(|(_, v)| v)
            .collect()
    }

    fn one(b: &[u8], f: u32) -> V<'_> {
        let v = all(b, f);
        assert_eq!(v.len(), 1, "field {f}: {} occurrences", v.len());
        v[0]
    }

    fn bytes(v: V<'_>) -> &[u8] {
        match v {
            V::Len(s) => s,
            other => panic!("expected bytes, got {other:?}"),
        }
    }

    fn string(v: V<'_>) -> String {
        String::from_utf8(bytes(v).to_vec()).unwrap()
    }

    fn int(v: V<'_>) -> i64 {
        match v {
            V::Int(i) => i as i64,
            other => panic!("expected varint, got {other:?}"),
        }
    }

    fn strings(b: &[u8], f: u32) -> Vec<String> {
        all(b, f).into_iter().map(string).collect()
    }

    // ---- decoded graph + tiny interpreter ----------------------------------------------

    struct Node {
        op: String,
        inputs: Vec<String>,
        outputs: Vec<String>,
        ints: HashMap<String, i64>,
        floats: HashMap<String, f32>,
    }

    struct Graph {
        nodes: Vec<Node>,
        inits: HashMap<String, (Vec<usize>, Vec<f32>)>,
        /// `(name, dims)`; dims `None` = the symbolic batch dimension.
        inputs: Vec<(String, Vec<Option<usize>>)>,
        outputs: Vec<(String, Vec<Option<usize>>)>,
    }

    fn decode_value_info(b: &[u8]) -> (String, Vec<Option<usize>>) {
        let name = string(one(b, 1));
        let tensor = bytes(one(bytes(one(b, 2)), 1));
        assert_eq!(int(one(tensor, 1)), 1, "elem_type FLOAT");
        let dims = all(bytes(one(tensor, 2)), 1)
            .into_iter()
            .map(|d| {
                let d = bytes(d);
                match parse(d)[..] {
                    [(1, V::Int(v))] => Some(v as usize),
                    [(2, V::Len(p))] => {
                        assert_eq!(p, BATCH_DIM.as_bytes());
                        None
                    }
                    ref other => panic!("bad dim {other:?}"),
                }
            })
            .collect();
        (name, dims)
    }

    fn decode_model(b: &[u8]) -> Graph {
        let g = bytes(one(b, 7));
        let nodes = all(g, 1)
            .into_iter()
            .map(|n| {
                let n = bytes(n);
                let mut ints = HashMap::new();
                let mut floats = HashMap::new();
                for a in all(n, 5) {
                    let a = bytes(a);
                    let name = string(one(a, 1));
                    match int(one(a, 20)) {
                        1 => match one(a, 2) {
                            V::F32(bits) => {
                                floats.insert(name, f32::from_bits(bits));
                            }
                            other => panic!("attr f: {other:?}"),
                        },
                        2 => {
                            ints.insert(name, int(one(a, 3)));
                        }
                        t => panic!("attr type {t}"),
                    }
                }
                Node {
                    op: string(one(n, 4)),
                    inputs: strings(n, 1),
                    outputs: strings(n, 2),
                    ints,
                    floats,
                }
            })
            .collect();
        let inits = all(g, 5)
            .into_iter()
            .map(|t| {
                let t = bytes(t);
                let dims: Vec<usize> = all(t, 1).into_iter().map(|d| int(d) as usize).collect();
                assert_eq!(int(one(t, 2)), 1, "data_type FLOAT");
                let raw = bytes(one(t, 9));
                assert_eq!(raw.len(), 4 * dims.iter().product::<usize>());
                let data = raw
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
                    .collect();
                (string(one(t, 8)), (dims, data))
            })
            .collect();
        Graph {
            nodes,
            inits,
            inputs: all(g, 11)
                .into_iter()
                .map(|v| decode_value_info(bytes(v)))
                .collect(),
            outputs: all(g, 12)
                .into_iter()
                .map(|v| decode_value_info(bytes(v)))
                .collect(),
        }
    }

    /// 2-D row-major tensor `(rows, cols, data)`; 1-D constants have `rows == 1`.
    type T = (usize, usize, Vec<f32>);

    /// Evaluates the decoded graph (only the ops the exporter emits), in f32.
    fn run(g: &Graph, feeds: &[(&str, T)]) -> HashMap<String, T> {
        let mut env: HashMap<String, T> = feeds
            .iter()
            .map(|(k, v)| ((*k).to_string(), v.clone()))
            .collect();
        for (k, (dims, d)) in &g.inits {
            let (r, c) = match dims[..] {
                [c] => (1, c),
                [r, c] => (r, c),
                _ => panic!("rank"),
            };
            env.insert(k.clone(), (r, c, d.clone()));
        }
        for n in &g.nodes {
            let x = &env[&n.inputs[0]];
            let y: T = match n.op.as_str() {
                "Gemm" => {
                    assert_eq!(n.ints.get("transB"), Some(&1));
                    let (w, b) = (&env[&n.inputs[1]], &env[&n.inputs[2]]);
                    let (rows, k, o) = (x.0, x.1, w.0);
                    assert_eq!(w.1, k);
                    assert_eq!(b.1, o);
                    let mut y = vec![0.0f32; rows * o];
                    for i in 0..rows {
                        for j in 0..o {
                            let dot: f32 = (0..k).map(|t| x.2[i * k + t] * w.2[j * k + t]).sum();
                            y[i * o + j] = dot + b.2[j];
                        }
                    }
                    (rows, o, y)
                }
                "LeakyRelu" => {
                    let a = n.floats["alpha"];
                    (
                        x.0,
                        x.1,
                        x.2.iter()
                            .map(|&v| if v < 0.0 { v * a } else { v })
                            .collect(),
                    )
                }
                "Tanh" => (x.0, x.1, x.2.iter().map(|v| v.tanh()).collect()),
                "Mul" => {
                    let s = &env[&n.inputs[1]];
                    assert_eq!((s.0, s.1), (1, x.1));
                    let d =
                        x.2.iter()
                            .enumerate()
                            .map(|(i, v)| v * s.2[i % x.1])
                            .collect();
                    (x.0, x.1, d)
                }
                "Concat" => {
                    assert_eq!(n.ints.get("axis"), Some(&1));
                    let z = &env[&n.inputs[1]];
                    assert_eq!(x.0, z.0);
                    let mut d = Vec::new();
                    for i in 0..x.0 {
                        d.extend_from_slice(&x.2[i * x.1..(i + 1) * x.1]);
                        d.extend_from_slice(&z.2[i * z.1..(i + 1) * z.1]);
                    }
                    (x.0, x.1 + z.1, d)
                }
                op => panic!("unexpected op {op}"),
            };
            assert_eq!(n.outputs.len(), 1);
            env.insert(n.outputs[0].clone(), y);
        }
        env
    }

    // ---- fixtures ------------------------------------------------------------------

    fn nets(seed: u64) -> (Mlp, Mlp) {
        let mut r = Xoshiro256PlusPlus::seed_from_u64(seed);
        let actor =
            MlpConfig::new(OBS_DIM, vec![64, 64], ACTION_DIM, Activation::Tanh).init(&mut r);
        let mut cc = MlpConfig::new(OBS_DIM + ACTION_DIM, vec![64, 64], 1, Activation::Identity);
        cc.leaky_slope = 0.2; // a non-default slope, so a wrong alpha would show
        (actor, cc.init(&mut r))
    }

    const SCALE: [f64; 3] = [0.08, 0.04, 0.3];

    fn parse_le_f32(raw: &[u8]) -> Vec<f32> {
        raw.chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    // ---- tests -----------------------------------------------------------------------

    #[test]
    fn protobuf_writer_encodes_the_wire_format() {
        let mut m = Msg::new();
        m.int(1, 8)
            .int(2, 300)
            .int(3, -1)
            .float(2, 0.5)
            .str(4, "ab");
        assert_eq!(
            m.0,
            [
                0x08, 8, // field 1 varint
                0x10, 0xAC, 0x02, // field 2 varint 300
                0x18, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x01, // -1
                0x15, 0x00, 0x00, 0x00, 0x3F, // field 2 fixed32 0.5f
                0x22, 2, b'a', b'b', // field 4 bytes
            ]
        );
    }

    #[test]
    fn actor_model_header_and_fields() {
        let (actor, _) = nets(1);
        let b = actor_onnx(&actor, SCALE);
        // ir_version = 8 (field 1, varint), then producer_name (field 2, bytes).
        let mut head = vec![0x08, 0x08, 0x12, PRODUCER_NAME.len() as u8];
        head.extend_from_slice(PRODUCER_NAME.as_bytes());
        assert_eq!(&b[..head.len()], &head[..]);
        // Top-level fields in increasing field-number order, as protobuf serializes them.
        let fields: Vec<u32> = parse(&b).iter().map(|(f, _)| *f).collect();
        assert!(fields.windows(2).all(|w| w[0] <= w[1]), "{fields:?}");
        assert_eq!(int(one(&b, 1)), IR_VERSION);
        let opset = bytes(one(&b, 8));
        assert_eq!(string(one(opset, 1)), "");
        assert_eq!(int(one(opset, 2)), OPSET_VERSION);
        let doc = string(one(&b, 6));
        assert!(doc.contains("mirrored right-support frame"), "{doc}");
        assert!(doc.contains("action_physical"));
        let md: HashMap<String, String> = all(&b, 14)
            .into_iter()
            .map(|e| (string(one(bytes(e), 1)), string(one(bytes(e), 2))))
            .collect();
        assert_eq!(md["frame"], FRAME);
        assert_eq!(md["obs_layout"], OBS_LAYOUT.join(","));
        assert_eq!(md["action_scale"], "[0.08, 0.04, 0.3]");
        assert_eq!(md["leaky_slope"], "0.01");
    }

    #[test]
    fn actor_graph_structure_and_raw_weights() {
        let (actor, _) = nets(2);
        let b = actor_onnx(&actor, SCALE);
        let g = decode_model(&b);
        let ops: Vec<&str> = g.nodes.iter().map(|n| n.op.as_str()).collect();
        assert_eq!(
            ops,
            [
                "Gemm",
                "LeakyRelu",
                "Gemm",
                "LeakyRelu",
                "Gemm",
                "Tanh",
                "Mul"
            ]
        );
        assert_eq!(g.nodes[1].floats["alpha"], actor.config().leaky_slope);
        assert_eq!(g.inputs, [("obs".to_string(), vec![None, Some(OBS_DIM)])]);
        assert_eq!(
            g.outputs,
            [
                ("action".to_string(), vec![None, Some(ACTION_DIM)]),
                ("action_physical".to_string(), vec![None, Some(ACTION_DIM)]),
            ]
        );
        for i in 0..actor.num_layers() {
            let l = actor.layout()[i];
            let (dims, w) = &g.inits[&format!("actor.layer{i}.weight")];
            assert_eq!(dims, &[l.output, l.input]);
            assert_eq!(w, &actor.layer_weights(i), "layer {i} weights ([out][in])");
            let (dims, bias) = &g.inits[&format!("actor.layer{i}.bias")];
            assert_eq!(dims, &[l.output]);
            assert_eq!(bias, actor.layer_bias(i));
        }
        let (_, s) = &g.inits["action_scale"];
        assert_eq!(s, &SCALE.map(|v| v as f32));
        // The first weight tensor's raw_data is literally the little-endian f32 bytes.
        let w0: Vec<u8> = actor
            .layer_weights(0)
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let pos = b.windows(w0.len()).position(|w| w == &w0[..]);
        assert!(pos.is_some(), "layer0 weights not found as raw LE bytes");
        assert_eq!(parse_le_f32(&w0), actor.layer_weights(0));
    }

    #[test]
    fn critic_graph_structure() {
        let (_, critic) = nets(3);
        let g = decode_model(&critic_onnx(&critic));
        let ops: Vec<&str> = g.nodes.iter().map(|n| n.op.as_str()).collect();
        assert_eq!(
            ops,
            ["Concat", "Gemm", "LeakyRelu", "Gemm", "LeakyRelu", "Gemm"]
        );
        assert_eq!(g.nodes[0].inputs, ["obs", "action"]);
        assert_eq!(g.nodes[2].floats["alpha"], 0.2);
        assert_eq!(g.nodes.last().unwrap().outputs, ["q"]);
        let names: Vec<&str> = g.inputs.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["obs", "action"]);
        assert_eq!(g.inputs[1].1, [None, Some(ACTION_DIM)]);
        assert_eq!(g.outputs, [("q".to_string(), vec![None, Some(1)])]);
    }

    #[test]
    fn decoded_graphs_reproduce_forward_one() {
        let (actor, critic) = nets(4);
        let obs = reference_observations();
        let n = obs.len();
        let flat: Vec<f32> = obs.iter().flatten().copied().collect();
        let ga = decode_model(&actor_onnx(&actor, SCALE));
        let out = run(&ga, &[("obs", (n, OBS_DIM, flat.clone()))]);
        let (act, phys) = (&out["action"], &out["action_physical"]);
        assert_eq!((act.0, act.1), (n, ACTION_DIM));
        let mut scratch = Vec::new();
        let mut worst = 0.0f32;
        for (i, o) in obs.iter().enumerate() {
            let mut y = [0.0f32; 3];
            actor.forward_one(o, &mut y, &mut scratch);
            for k in 0..3 {
                worst = worst.max((act.2[i * 3 + k] - y[k]).abs());
                let p = f64::from(y[k]) * SCALE[k];
                assert!((f64::from(phys.2[i * 3 + k]) - p).abs() < 1e-6);
            }
        }
        assert!(worst < 1e-5, "actor max diff {worst}");

        let gc = decode_model(&critic_onnx(&critic));
        let a: Vec<f32> = (0..n * 3)
            .map(|i| ((i * 7) % 11) as f32 / 5.0 - 1.0)
            .collect();
        let q = &run(
            &gc,
            &[("obs", (n, OBS_DIM, flat)), ("action", (n, 3, a.clone()))],
        )["q"];
        assert_eq!((q.0, q.1), (n, 1));
        for (i, o) in obs.iter().enumerate() {
            let mut x = o.to_vec();
            x.extend_from_slice(&a[i * 3..i * 3 + 3]);
            let mut y = [0.0f32];
            critic.forward_one(&x, &mut y, &mut scratch);
            assert!(
                (q.2[i] - y[0]).abs() < 1e-4 * (1.0 + y[0].abs()),
                "sample {i}"
            );
        }
    }

    #[test]
    fn no_hidden_layer_and_identity_actor() {
        let mut r = Xoshiro256PlusPlus::seed_from_u64(5);
        let actor = MlpConfig::new(OBS_DIM, vec![], ACTION_DIM, Activation::Identity).init(&mut r);
        let g = decode_model(&actor_onnx(&actor, [1.0, 2.0, 3.0]));
        let ops: Vec<&str> = g.nodes.iter().map(|n| n.op.as_str()).collect();
        assert_eq!(ops, ["Gemm", "Mul"]);
        let obs = [0.5f32, -0.25, 1.0, 0.0, 1.0, 0.3, -0.2, 0.1];
        let out = run(&g, &[("obs", (1, OBS_DIM, obs.to_vec()))]);
        let mut y = [0.0f32; 3];
        actor.forward_one(&obs, &mut y, &mut Vec::new());
        for k in 0..3 {
            assert!((out["action"].2[k] - y[k]).abs() < 1e-6);
            assert!((out["action_physical"].2[k] - y[k] * (k + 1) as f32).abs() < 1e-5);
        }
    }

    #[test]
    #[should_panic(expected = "actor must map")]
    fn actor_wrong_shape_panics() {
        let (_, critic) = nets(6);
        let _ = actor_onnx(&critic, SCALE);
    }

    #[test]
    fn write_dir_rejects_bad_inputs() {
        let (actor, critic) = nets(7);
        let d = temp_dir("onnx_bad");
        let e = write_onnx_dir(&d, &critic, &actor, SCALE).unwrap_err();
        assert!(matches!(e, crate::Error::InvalidInput(_)), "{e}");
        let e = write_onnx_dir(&d, &actor, &critic, [f64::NAN, 1.0, 1.0]).unwrap_err();
        assert!(matches!(e, crate::Error::InvalidInput(_)), "{e}");
        assert!(!d.exists(), "nothing is written on invalid input");
    }

    /// Writes the directory `onnx_check.py` reads: a random 8-[64,64]-3 actor and
    /// 11-[64,64]-1 critic. With `FSN_ONNX_EXPORT_DIR` set it writes there and keeps it
    /// (`FSN_ONNX_EXPORT_DIR=/tmp/x cargo test write_onnx_dir_files && python3
    /// onnx_check.py /tmp/x`); otherwise it uses a temporary folder and removes it.
    #[test]
    fn write_onnx_dir_files() {
        let (actor, critic) = nets(8);
        let keep = std::env::var_os("FSN_ONNX_EXPORT_DIR").map(std::path::PathBuf::from);
        let d = keep
            .clone()
            .unwrap_or_else(|| temp_dir("onnx_dir").join("nested"));
        write_onnx_dir(&d, &actor, &critic, SCALE).unwrap();
        // Rewriting replaces the files in place.
        write_onnx_dir(&d, &actor, &critic, SCALE).unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["actor.onnx", "critic.onnx", "reference.json"],
            "no temp files left"
        );
        assert_eq!(
            std::fs::read(d.join("actor.onnx")).unwrap(),
            actor_onnx(&actor, SCALE)
        );
        assert_eq!(
            std::fs::read(d.join("critic.onnx")).unwrap(),
            critic_onnx(&critic)
        );
        let r: serde_json::Value =
            serde_json::from_slice(&std::fs::read(d.join("reference.json")).unwrap()).unwrap();
        let obs = r["actor"]["obs"].as_array().unwrap();
        assert_eq!(obs.len(), N_REFERENCE);
        assert_eq!(r["critic"]["q"].as_array().unwrap().len(), N_REFERENCE);
        // The stored outputs are forward_one's, and survive the JSON round trip exactly.
        let o0: Vec<f32> = obs[3]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap() as f32)
            .collect();
        let mut y = [0.0f32; 3];
        actor.forward_one(&o0, &mut y, &mut Vec::new());
        let stored: Vec<f32> = r["actor"]["action"][3]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap() as f32)
            .collect();
        assert_eq!(stored, y);
        assert_eq!(r["action_scale"][2].as_f64(), Some(0.3));
        if keep.is_none() {
            std::fs::remove_dir_all(d.parent().unwrap()).unwrap();
        }
    }

    /// Runs `onnx_check.py` (ONNX Runtime + `onnx.checker`) on a freshly written directory.
    /// Skipped with a message without python3; the script itself prints `SKIPPED` and
    /// succeeds without onnxruntime. The script is
    /// looked up at `$FSN_ONNX_CHECK_SCRIPT`, else `onnx_check.py` /
    /// `scripts/onnx_check.py` in the crate root.
    #[test]
    fn onnx_python_check() {
        if std::process::Command::new("python3")
            .arg("--version")
            .output()
            .is_err()
        {
            println!("SKIPPED: python3 not found, the ONNX Runtime check did not run");
            return;
        }
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let script = std::env::var_os("FSN_ONNX_CHECK_SCRIPT")
            .map(std::path::PathBuf::from)
            .or_else(|| {
                ["onnx_check.py", "scripts/onnx_check.py"]
                    .iter()
                    .map(|p| root.join(p))
                    .find(|p| p.exists())
            })
            .expect("onnx_check.py not found");
        let (actor, critic) = nets(9);
        let d = temp_dir("onnx_py");
        write_onnx_dir(&d, &actor, &critic, SCALE).unwrap();
        let out = std::process::Command::new("python3")
            .arg(&script)
            .arg(&d)
            .output()
            .expect("python3 not runnable");
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        println!("{text}");
        std::fs::remove_dir_all(&d).unwrap();
        assert!(out.status.success(), "onnx_check.py failed:\n{text}");
    }
}
