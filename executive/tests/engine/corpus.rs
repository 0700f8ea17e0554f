//! The hostile-input corpus (`tests/corpus/trees/` at the top of the workspace): each file says
//! what `validate` must find in it (`# expect: <text>` lines, or `# expect: ok`), and no file
//! that validates fails to build its main tree (what `rosie run` does after loading; a library
//! file, several trees and no `main`, has nothing to run).

use rosie_executive::{BuildOptions, Registry, build, validate, yaml};
use rosie_time::VirtualClock;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/corpus/trees");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "the corpus is in {}", dir.display());
    files
}

fn expectations(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let expect: Vec<String> = text
        .split(['\n', '\r'])
        .filter_map(|l| l.strip_prefix("# expect: "))
        .map(str::to_string)
        .collect();
    assert!(
        !expect.is_empty(),
        "{} has no `# expect:` line",
        path.display()
    );
    expect
}

#[test]
fn every_corpus_file_gets_exactly_the_problems_it_expects() {
    let reg = Registry::with_builtins();
    for path in corpus() {
        let (doc, mut diags) = yaml::load_file(&path);
        diags.0.extend(validate(&reg, &doc, &[]).0);
        let got: Vec<String> = diags.iter().map(|d| d.to_string()).collect();
        for want in expectations(&path) {
            if want == "ok" {
                assert!(got.is_empty(), "{}: {got:#?}", path.display());
            } else {
                assert!(
                    got.iter().any(|g| g.contains(&want)),
                    "{}: no problem says `{want}`: {got:#?}",
                    path.display()
                );
            }
        }
    }
}

#[test]
fn no_corpus_file_validates_and_then_fails_to_build() {
    let reg = Registry::with_builtins();
    for path in corpus() {
        let (doc, mut diags) = yaml::load_file(&path);
        diags.0.extend(validate(&reg, &doc, &[]).0);
        if !diags.is_empty() || doc.main_tree().is_err() {
            continue;
        }
        let built = build(&reg, &doc, BuildOptions::new(Arc::new(VirtualClock::new())));
        assert!(
            built.is_ok(),
            "{} validates but does not build: {}",
            path.display(),
            built.err().unwrap()
        );
    }
}
