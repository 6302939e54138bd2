//! A model file: its text (kept for the report folder and its hash) and the recognizer made
//! from it, parsed and validated once.

use std::path::Path;

use recognizer::{Model, Recognizer};

use crate::error::{Error, Result};
use crate::files;
use crate::stats::fnv1a64;

/// A validated model with the text it was read from.
#[derive(Debug, Clone)]
pub struct ModelFile {
    /// The file's text, as written (JSON and a final newline).
    pub text: String,
    pub recognizer: Recognizer,
}

impl ModelFile {
    /// Parses and validates `text`; `origin` names it in errors (a path, or "learned").
    pub fn from_text(text: String, origin: &str) -> Result<Self> {
        let model = Model::from_json(&text).map_err(|source| Error::Model {
            origin: origin.to_string(),
            source,
        })?;
        let recognizer = Recognizer::new(model).map_err(|source| Error::Model {
            origin: origin.to_string(),
            source,
        })?;
        Ok(Self { text, recognizer })
    }

    /// A learned model, as its file will read.
    pub fn from_model(model: &Model) -> Result<Self> {
        let mut text = model.to_json();
        text.push('\n');
        Self::from_text(text, "learned")
    }

    /// Reads and validates a model file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::from_text(files::read_text(path)?, &path.display().to_string())
    }

    /// The model file at `path`, or the embedded default model without one.
    pub fn read_or_embedded(path: Option<&Path>) -> Result<Self> {
        match path {
            Some(path) => Self::read(path),
            None => Self::from_model(&Model::default()),
        }
    }

    /// FNV-1a 64 of the text: the report's `model_hash`.
    pub fn hash(&self) -> String {
        fnv1a64(self.text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_a_path_the_embedded_model_is_read_and_with_one_the_file() {
        let embedded = ModelFile::read_or_embedded(None).unwrap();
        assert_eq!(embedded.recognizer.model(), &Model::default());
        let other = Model {
            min_polygon_edge_px: 3.0,
            ..Model::default()
        };
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("model.json");
        std::fs::write(&path, other.to_json()).unwrap();
        let read = ModelFile::read_or_embedded(Some(&path)).unwrap();
        assert_eq!(read.recognizer.model(), &other);
    }
}
