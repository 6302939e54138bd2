//! Scenario files: the embedded default (`scenarios/paper.toml`, the README's main job) or a
//! file, read and validated into a [`Scenario`]; and the default folders of a scenario's data set
//! and report.

use std::path::{Path, PathBuf};

use sim::scenario::Scenario;

use crate::error::{Error, Result};

/// The scenario used when none is given.
pub const DEFAULT_SCENARIO: &str = include_str!("../../scenarios/paper.toml");

/// Reads and validates a scenario file, or the embedded default.
pub fn load_scenario(path: Option<&Path>) -> Result<Scenario> {
    let (text, origin) = match path {
        Some(path) => (
            std::fs::read_to_string(path).map_err(Error::io("reading scenario", path))?,
            path.display().to_string(),
        ),
        None => (DEFAULT_SCENARIO.to_string(), "(embedded)".to_string()),
    };
    Scenario::from_toml(&text).map_err(|source| Error::Scenario { origin, source })
}

/// A scenario's data set folder: `data/<name>`.
pub fn default_data_dir(scenario: &Scenario) -> PathBuf {
    Path::new("data").join(&scenario.name)
}

/// A scenario's report folder: `reports/<name>`.
pub fn default_report_dir(scenario: &Scenario) -> PathBuf {
    Path::new("reports").join(&scenario.name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_scenario_is_valid_and_a_missing_file_names_itself() {
        let paper = load_scenario(None).unwrap();
        assert_eq!(paper.name, "paper");
        assert_eq!(default_data_dir(&paper), Path::new("data/paper"));
        let e = load_scenario(Some(Path::new("/nonexistent/x.toml"))).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/x.toml"), "{e}");
    }
}
