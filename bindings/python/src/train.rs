//! `footstepnet.train`: the core crate's training loop with a Python callback.

use super::{guard, invalid, to_py_err, PyModel};
use footstepnet::rl::train::{EvalRecord, Progress, TrainConfig, TrainObserver};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Why the training loop was stopped from Python (the callback raised, or Ctrl-C).
struct Stopped;

/// Forwards training events to a Python callable `callback(event, data)`; an exception it
/// raises (or a pending KeyboardInterrupt) stops training and is re-raised by `train`.
struct PyObserver {
    callback: Option<Py<PyAny>>,
    error: Option<PyErr>,
}

impl PyObserver {
    fn send(
        &mut self,
        event: &str,
        fill: impl FnOnce(Python<'_>, &Bound<'_, PyDict>) -> PyResult<()>,
    ) {
        if self.error.is_some() {
            return;
        }
        let r = Python::attach(|py| -> PyResult<()> {
            py.check_signals()?;
            if let Some(cb) = &self.callback {
                let d = PyDict::new(py);
                fill(py, &d)?;
                cb.call1(py, (event, d))?;
            }
            Ok(())
        });
        if let Err(e) = r {
            self.error = Some(e);
            // Unwinds out of the training loop (which releases the run folder's lock);
            // caught in `train` below.
            std::panic::resume_unwind(Box::new(Stopped));
        }
    }
}

impl TrainObserver for PyObserver {
    fn on_progress(&mut self, p: &Progress) {
        self.send("progress", |_, d| {
            d.set_item("steps", p.steps)?;
            d.set_item("total", p.total)?;
            d.set_item("episodes", p.episodes)?;
            d.set_item("recent_success", p.recent_success)?;
            d.set_item("recent_length", p.recent_length)?;
            d.set_item("steps_per_s", p.steps_per_s)
        });
    }
    fn on_eval(&mut self, r: &EvalRecord) {
        let json = serde_json::to_string(r).unwrap_or_default();
        self.send("eval", |py, d| {
            let v = py.import("json")?.call_method1("loads", (json,))?;
            d.update(v.cast()?)
        });
    }
    fn on_checkpoint(&mut self, steps: u64) {
        self.send("checkpoint", |_, d| d.set_item("steps", steps));
    }
    fn on_resume(&mut self, steps: u64) {
        self.send("resume", |_, d| d.set_item("steps", steps));
    }
}

/// Trains a TD3 model into the run folder `out` (as `footstepnet train`): `config` is a
/// TOML file path or a dict of the same keys; `resume` continues a killed run exactly.
/// `callback(event, data)` receives `"progress"`, `"eval"`, `"checkpoint"` and `"resume"`
/// events; an exception it raises stops training (the checkpoint stays usable).
#[pyfunction]
#[pyo3(signature = (config, out, *, resume = false, seed = None, steps = None, callback = None))]
pub(crate) fn train(
    py: Python<'_>,
    config: &Bound<'_, PyAny>,
    out: PathBuf,
    resume: bool,
    seed: Option<u64>,
    steps: Option<u64>,
    callback: Option<Py<PyAny>>,
) -> PyResult<PyModel> {
    guard(|| {
        let mut cfg = if let Ok(d) = config.cast::<PyDict>() {
            let json: String = py.import("json")?.call_method1("dumps", (d,))?.extract()?;
            let c: TrainConfig = serde_json::from_str(&json)
                .map_err(|e| invalid(format!("training config: {e}")))?;
            c
        } else {
            let path: PathBuf = config
                .extract()
                .map_err(|_| invalid("config must be a TOML file path or a dict"))?;
            TrainConfig::from_toml_file(&path).map_err(to_py_err)?
        };
        if let Some(s) = seed {
            cfg.seed = s;
        }
        if let Some(n) = steps {
            cfg.n_timesteps = n;
        }
        cfg.validate().map_err(to_py_err)?;
        let mut obs = PyObserver {
            callback,
            error: None,
        };
        let r = py.detach(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                footstepnet::rl::train::train(&cfg, &out, resume, &mut obs)
            }))
        });
        match r {
            Ok(m) => Ok(PyModel {
                inner: m.map_err(to_py_err)?,
                assistant: None,
            }),
            Err(p) => match obs.error.take() {
                Some(e) => Err(e),
                None => std::panic::resume_unwind(p),
            },
        }
    })
}
