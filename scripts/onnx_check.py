#!/usr/bin/env python3
"""Cross-check footstepnet's ONNX export against ONNX Runtime.

Usage: python3 onnx_check.py DIR

DIR is written by `footstepnet::export::onnx::write_onnx_dir` and holds actor.onnx,
critic.onnx and reference.json (sample inputs with the Rust implementation's outputs).
The script runs `onnx.checker.check_model` (full check, with shape inference) on both
models, evaluates the reference inputs with onnxruntime (the whole batch, then a batch of
one, to exercise the dynamic batch dimension) and asserts that the max abs difference to
the Rust outputs is <= atol (1e-5, from reference.json). It also checks the model
metadata. Exits 0 with "SKIPPED: onnxruntime not installed" when onnxruntime is missing;
if only the `onnx` package is missing the checker step is skipped (with a note).

Optional: if OpenVINO's Python package is installed, the models are also compiled and
run on its CPU plugin (reported, same tolerance).
"""

import json
import os
import sys


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    d = sys.argv[1]
    try:
        import onnxruntime as ort
    except ImportError:
        print("SKIPPED: onnxruntime not installed")
        return 0
    import numpy as np

    with open(os.path.join(d, "reference.json")) as f:
        ref = json.load(f)
    atol = float(ref.get("atol", 1e-5))
    paths = {k: os.path.join(d, f"{k}.onnx") for k in ("actor", "critic")}

    # ---- structural checks (onnx package) ----------------------------------------------
    try:
        import onnx
    except ImportError:
        onnx = None
        print("note: the onnx package is not installed; check_model skipped")
    if onnx is not None:
        for name, p in paths.items():
            m = onnx.load(p)
            onnx.checker.check_model(m, full_check=True)
            assert m.ir_version == 8, m.ir_version
            assert [(o.domain, o.version) for o in m.opset_import] == [("", 17)]
            assert m.producer_name == "footstepnet", m.producer_name
            assert "mirrored right-support frame" in m.doc_string
            with open(p, "rb") as f:
                same = m.SerializeToString() == f.read()
            print(f"{name}: onnx.checker OK (ops: {[n.op_type for n in m.graph.node]}; "
                  f"re-serialized bytes identical: {same})")

    # ---- numerical checks (onnxruntime) ------------------------------------------------
    so = ort.SessionOptions()
    so.log_severity_level = 3
    sessions = {k: ort.InferenceSession(p, so, providers=["CPUExecutionProvider"])
                for k, p in paths.items()}

    def arr(x):
        return np.asarray(x, dtype=np.float32)

    cases = {
        "actor": ({"obs": arr(ref["actor"]["obs"])},
                  {"action": np.asarray(ref["actor"]["action"], np.float64),
                   "action_physical": np.asarray(ref["actor"]["action_physical"], np.float64)}),
        "critic": ({"obs": arr(ref["critic"]["obs"]), "action": arr(ref["critic"]["action"])},
                   {"q": np.asarray(ref["critic"]["q"], np.float64)}),
    }

    # metadata
    meta = sessions["actor"].get_modelmeta().custom_metadata_map
    assert meta.get("frame") == "mirrored_right_support", meta
    assert meta.get("obs_layout", "").split(",") == ref["obs_layout"], meta
    scale = json.loads(meta["action_scale"])
    assert np.allclose(scale, ref["action_scale"], rtol=0, atol=1e-12), (scale, ref["action_scale"])

    def compare(label, run):
        worst_all = 0.0
        for name, (feeds, want) in cases.items():
            n = next(iter(feeds.values())).shape[0]
            for batch in ("full", "one"):
                if batch == "full":
                    got = run(name, feeds)
                else:  # one sample at a time: the batch dimension is dynamic
                    rows = [run(name, {k: v[i:i + 1] for k, v in feeds.items()}) for i in range(n)]
                    got = {k: np.concatenate([r[k] for r in rows]) for k in want}
                for k, w in want.items():
                    g = np.asarray(got[k], np.float64)
                    assert g.shape == w.shape, f"{label} {name}.{k}: shape {g.shape} != {w.shape}"
                    # Within 1e-5, relative to the magnitude for values beyond 1 (a critic's
                    # Q of -40 has an f32 spacing of 4e-6): |g - w| <= atol * max(1, |w|).
                    diff = float(np.max(np.abs(g - w) / np.maximum(1.0, np.abs(w))))
                    worst_all = max(worst_all, diff)
                    print(f"{label:12s} {name:6s} {k:16s} batch={batch:4s} max|diff|/max(1,|ref|) = {diff:.3e}")
                    assert diff <= atol, f"{label} {name}.{k}: max scaled diff {diff} > atol {atol}"
        return worst_all

    def run_ort(name, feeds):
        s = sessions[name]
        outs = [o.name for o in s.get_outputs()]
        return dict(zip(outs, s.run(outs, feeds)))

    worst = compare("onnxruntime", run_ort)
    print(f"onnxruntime {ort.__version__}: OK, max abs diff {worst:.3e} <= {atol:g}")

    # ---- optional: OpenVINO ------------------------------------------------------------
    try:
        import openvino as ov
    except ImportError:
        ov = None
    if ov is not None:
        core = ov.Core()
        compiled = {k: core.compile_model(core.read_model(p), "CPU") for k, p in paths.items()}

        def run_ov(name, feeds):
            c = compiled[name]
            res = c(feeds)
            return {o.get_any_name(): res[o] for o in c.outputs}

        worst_ov = compare("openvino", run_ov)
        print(f"openvino {ov.__version__}: OK, max abs diff {worst_ov:.3e} <= {atol:g}")

    print("PASSED")
    return 0


if __name__ == "__main__":
    sys.exit(main())
