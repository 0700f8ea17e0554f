//! `rosie validate`, `rosie show`, `rosie schema`: working with tree files.

use super::{Result, registry};
use crate::cli::ShowFormat;
use crate::output::{errln, out, outln};
use rosie_executive::render::{Format, render};
use rosie_executive::{BuildOptions, load_doubles, plan, validate as check, yaml};
use rosie_time::VirtualClock;
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;

pub fn validate(files: &[std::path::PathBuf], doubles: Option<&Path>) -> Result<ExitCode> {
    let reg = registry();
    let doubles = match doubles.map(load_doubles).transpose() {
        Ok(d) => d.unwrap_or_default(),
        Err(diags) => {
            errln!("{diags}");
            return Ok(ExitCode::FAILURE);
        }
    };
    let mut problems = 0;
    for file in files {
        let (doc, mut diags) = yaml::load_file(file);
        diags.0.extend(check(&reg, &doc, &doubles).0);
        diags.sort_dedup();
        for d in diags.iter() {
            errln!("{d}");
        }
        problems += diags.len();
        if diags.is_empty() {
            outln!(
                "{}: ok ({} tree{})",
                file.display(),
                doc.trees.len(),
                if doc.trees.len() == 1 { "" } else { "s" }
            )?;
        }
    }
    if problems > 0 {
        errln!(
            "{problems} problem{} found",
            if problems == 1 { "" } else { "s" }
        );
        Ok(ExitCode::FAILURE)
    } else {
        Ok(ExitCode::SUCCESS)
    }
}

pub fn show(file: &Path, tree: Option<&str>, format: ShowFormat) -> Result<ExitCode> {
    let reg = registry();
    let (doc, diags) = yaml::load_file(file);
    if !diags.is_empty() {
        errln!("{diags}");
        return Ok(ExitCode::FAILURE);
    }
    // Checked as a run would be, but no node is built: showing a mission needs no robot.
    let mut opts = BuildOptions::new(Arc::new(VirtualClock::new()));
    opts.tree = tree;
    match plan(&reg, &doc, opts) {
        Ok(info) => {
            let format = match format {
                ShowFormat::Text => Format::Text,
                ShowFormat::Dot => Format::Dot,
                ShowFormat::Mermaid => Format::Mermaid,
            };
            out!("{}", render(&info, format))?;
            Ok(ExitCode::SUCCESS)
        }
        Err(diags) => {
            errln!("{diags}");
            Ok(ExitCode::FAILURE)
        }
    }
}

pub fn schema() -> Result<ExitCode> {
    let s = rosie_executive::schema::schema(&registry());
    outln!("{}", serde_json::to_string_pretty(&s)?)?;
    Ok(ExitCode::SUCCESS)
}
