//! safetensors helpers: f32 tensors in, f32 tensors out, every read checked.

use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use std::collections::HashMap;

/// A named f32 tensor to write: name, shape, row-major values.
pub type NamedTensor = (String, Vec<usize>, Vec<f32>);

/// Serialises tensors (and optional string metadata) to safetensors bytes.
///
/// # Errors
/// A message if a shape does not match its data length.
#[allow(clippy::implicit_hasher)] // the safetensors crate takes a std HashMap
pub fn to_bytes(
    tensors: &[NamedTensor],
    metadata: Option<HashMap<String, String>>,
) -> Result<Vec<u8>, String> {
    let bytes: Vec<Vec<u8>> = tensors
        .iter()
        .map(|t| t.2.iter().flat_map(|v| v.to_le_bytes()).collect())
        .collect();
    let mut views = Vec::with_capacity(tensors.len());
    for (t, b) in tensors.iter().zip(&bytes) {
        let v = TensorView::new(Dtype::F32, t.1.clone(), b)
            .map_err(|e| format!("tensor {}: {e}", t.0))?;
        views.push((t.0.clone(), v));
    }
    safetensors::serialize(views, metadata).map_err(|e| e.to_string())
}

/// Parsed safetensors bytes.
pub struct TensorFile<'a> {
    st: SafeTensors<'a>,
    /// The `__metadata__` map (empty when absent).
    pub metadata: HashMap<String, String>,
}

impl<'a> TensorFile<'a> {
    /// Parses safetensors bytes (header and offsets are validated by the crate).
    ///
    /// # Errors
    /// A message for truncated or corrupt bytes.
    pub fn parse(bytes: &'a [u8]) -> Result<Self, String> {
        let (_, meta) = SafeTensors::read_metadata(bytes)
            .map_err(|e| format!("not a valid safetensors file: {e}"))?;
        let metadata = meta.metadata().clone().unwrap_or_default();
        let st = SafeTensors::deserialize(bytes)
            .map_err(|e| format!("not a valid safetensors file: {e}"))?;
        Ok(Self { st, metadata })
    }

    /// Reads f32 tensor `name`, checking dtype and shape.
    ///
    /// # Errors
    /// A message naming the tensor when it is missing, of another dtype or shape.
    pub fn f32(&self, name: &str, shape: &[usize]) -> Result<Vec<f32>, String> {
        let t = self
            .st
            .tensor(name)
            .map_err(|_| format!("tensor {name:?} is missing"))?;
        if t.dtype() != Dtype::F32 {
            return Err(format!(
                "tensor {name:?} has dtype {:?}, expected F32",
                t.dtype()
            ));
        }
        if t.shape() != shape {
            return Err(format!(
                "tensor {name:?} has shape {:?}, expected {shape:?}",
                t.shape()
            ));
        }
        Ok(t.data()
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect())
    }

    /// Tensor names in the file.
    #[must_use]
    pub fn names(&self) -> Vec<String> {
        self.st.names().into_iter().map(str::to_string).collect()
    }
}
