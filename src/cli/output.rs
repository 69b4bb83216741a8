//! Small helpers shared by the commands: loading with context, printing JSON.
use std::path::Path;

use anyhow::Result;
use biopilot::model_file::ModelFile;
use clap::Args;

pub fn load_model(path: &Path) -> Result<ModelFile> {
    Ok(ModelFile::load(path)?)
}

pub fn print_json(value: &serde_json::Value) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// Formats a number compactly for tables.
pub fn num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e-3 && x.abs() < 1e5 {
        format!("{x:.6}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{x:.4e}")
    }
}

/// `--json`, flattened into the commands that print a result.
#[derive(Args, Debug, Clone, Copy)]
pub struct JsonFlag {
    /// Print machine-readable JSON on stdout instead of text
    #[arg(long)]
    pub json: bool,
}
