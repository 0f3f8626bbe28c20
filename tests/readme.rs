//! The README stays a two-minute read that leads somewhere: under 8 KB, and its two
//! commands are `scripts/run` and `scripts/test`, the latter what `.ci/run` runs. (Its links,
//! with every Markdown page's, are checked by `tests/standalone.rs`.)

use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

#[test]
fn readme_is_under_8_kb() {
    let n = read("README.md").len();
    assert!(
        n < 8192,
        "README.md is {n} bytes; keep it under 8,192: move the detail to a page in docs/ and link it"
    );
}

/// The README's two commands: the indented lines under "## The two commands", first word.
fn readme_commands() -> Vec<String> {
    let text = read("README.md");
    let section = text
        .split("\n## The two commands\n")
        .nth(1)
        .expect("README.md has a section \"## The two commands\"");
    let section = section.split("\n## ").next().unwrap();
    section
        .lines()
        .filter(|l| l.starts_with("    ") && !l.trim().is_empty())
        .map(|l| l.split_whitespace().next().unwrap().to_string())
        .collect()
}

#[test]
fn the_two_commands_are_scripts_run_and_scripts_test_and_ci_runs_the_test_command() {
    let commands = readme_commands();
    assert_eq!(
        commands,
        ["scripts/run", "scripts/test"],
        "the README's two commands (the indented lines under \"## The two commands\")"
    );
    #[cfg(unix)]
    for c in &commands {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(root().join(c))
            .unwrap_or_else(|e| panic!("{c}: {e}"))
            .permissions()
            .mode();
        assert!(mode & 0o111 != 0, "{c} is not executable");
    }
    // .ci/run runs exactly the README's test command, with no arguments.
    let ci = read(".ci/run");
    let steps: Vec<&str> = ci
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .filter(|l| !l.starts_with("set ") && !l.starts_with("cd "))
        .collect();
    assert_eq!(steps, [commands[1].as_str()], ".ci/run's steps");
    // The scripts are the cargo commands the README names.
    for (script, cargo) in [
        ("scripts/run", "cargo run --release"),
        ("scripts/test", "cargo test --release"),
    ] {
        assert!(
            read(script).lines().any(|l| {
                let l = l.trim_start();
                l.starts_with(&format!("exec {cargo}")) || l.starts_with(cargo)
            }),
            "{script} no longer runs `{cargo}` as the README says"
        );
    }
    // Then the Python package's tests, as the README's test command says.
    assert!(
        read("scripts/test")
            .lines()
            .any(|l| l.trim() == "scripts/python-test"),
        "scripts/test no longer runs scripts/python-test"
    );
}
