//! The README's command-line examples run as written: every line of its ```sh blocks that
//! starts with `sea ` is run from the repository root with the `sea` binary of this build,
//! its `--out` directory moved into a temporary directory, and must succeed and print one
//! JSON object.

use std::path::Path;
use std::process::Command;

#[test]
fn the_readme_commands_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let tmp = std::env::temp_dir().join(format!("sea-readme-commands-{}", std::process::id()));
    let mut ran = 0;
    for line in sh_lines(&readme) {
        let command = line.split(" #").next().unwrap().trim();
        let Some(args) = command.strip_prefix("sea ") else {
            continue;
        };
        assert!(
            !args.contains(['"', '\'', '\\', '|', '&', ';', '$']),
            "README: `{command}` is not a plain command line"
        );
        let mut args: Vec<String> = args.split_whitespace().map(String::from).collect();
        if let Some(at) = args.iter().position(|a| a == "--out") {
            let out = args.get_mut(at + 1).expect("a directory after --out");
            *out = tmp.join(out.as_str()).display().to_string();
        }
        let done = Command::new(env!("CARGO_BIN_EXE_sea"))
            .args(&args)
            .current_dir(root)
            .output()
            .expect("the sea binary runs");
        let stdout = String::from_utf8_lossy(&done.stdout);
        assert!(
            done.status.success(),
            "README: `{command}` failed ({}):\n{}",
            done.status,
            String::from_utf8_lossy(&done.stderr)
        );
        assert!(
            stdout.trim_start().starts_with('{') && stdout.trim_end().ends_with('}'),
            "README: `{command}` printed no JSON object:\n{stdout}"
        );
        ran += 1;
    }
    let _ = std::fs::remove_dir_all(&tmp);
    assert!(ran >= 3, "only {ran} `sea` commands found in the README");
}

/// The lines of a page's ```sh blocks.
fn sh_lines(text: &str) -> Vec<&str> {
    let mut lines = vec![];
    let mut in_sh = false;
    for line in text.lines() {
        if let Some(info) = line.trim_start().strip_prefix("```") {
            in_sh = !in_sh && info.trim() == "sh";
            continue;
        }
        if in_sh {
            lines.push(line);
        }
    }
    lines
}
