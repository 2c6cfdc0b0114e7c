//! Every repository path that the README and the pages of `docs/` name exists, and every
//! link to a heading finds it.
//!
//! Checked, in `README.md` and `docs/*.md`:
//! - relative links and images, `[text](path)` and `[text](path#heading)`, resolved against
//!   the page's directory; a `#heading` must be a heading of the target page (or of the
//!   page itself for `(#heading)`), as GitHub makes its anchors;
//! - paths in code, inline or fenced, that start with a directory of the repository
//!   (`robots/`, `examples/`, `crates/`, `tools/`, `docs/`, `python/`, `src/`, `tests/`,
//!   `.ci/`), resolved against the repository root. A placeholder (`CASE`, `DIR`, `*`,
//!   `{…}`, …) stops a path: the part before it must exist. Paths a command creates
//!   (`out/…`, `target/…`) are not repository paths and are not checked.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Directories of the repository that a path in code may start with.
const ROOTS: [&str; 9] = [
    "robots/",
    "examples/",
    "crates/",
    "tools/",
    "docs/",
    "python/",
    "src/",
    "tests/",
    ".ci/",
];

/// Words the pages use as placeholders in paths.
const PLACEHOLDERS: [&str; 12] = [
    "CASE", "DIR", "FOOT", "JOINT", "METRIC", "NAME", "OUT", "PATH", "PID", "SCENARIO", "SPEC",
    "URDF",
];

#[test]
fn every_path_the_docs_name_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);

    let mut problems = vec![];
    let mut checked = 0;
    for page in &pages {
        let text = std::fs::read_to_string(page).expect("a page");
        let name = page.strip_prefix(root).unwrap().display().to_string();
        for reference in references(&text) {
            checked += 1;
            if let Err(why) = check(root, page, &reference) {
                problems.push(format!("{name}:{}: {why}", reference.line));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "{} of the {checked} paths and links in README.md and docs/*.md do not resolve:\n{}",
        problems.len(),
        problems.join("\n")
    );
    // Not vacuous: the pages name well over a hundred paths and links.
    assert!(checked > 100, "only {checked} paths and links found");
}

#[test]
fn the_checker_reports_what_is_missing() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let page = root.join("docs/example.md");
    let text =
        "# A page\n\nSee [the CLI](cli.md#sea-simulate), [nothing](cli.md#no-such-heading), \
                `robots/sea_1dof/sea_1dof.urdf`, `robots/no_such_robot.urdf` and\n\
                `examples/scenarios/paper_1dof/chirp_CASE.toml`.\n\n```sh\n\
                sea simulate examples/scenarios/none.toml --out out/x\n```\n";
    let found: Vec<_> = references(text)
        .iter()
        .map(|r| (r.target.clone(), check(root, &page, r).is_ok()))
        .collect();
    assert_eq!(
        found,
        [
            // code paths of a line first, then its links
            ("robots/sea_1dof/sea_1dof.urdf".to_string(), true),
            ("robots/no_such_robot.urdf".to_string(), false),
            ("cli.md#sea-simulate".to_string(), true),
            ("cli.md#no-such-heading".to_string(), false),
            (
                "examples/scenarios/paper_1dof/chirp_CASE.toml".to_string(),
                true
            ),
            ("examples/scenarios/none.toml".to_string(), false),
        ]
    );
}

#[test]
fn anchors_are_githubs() {
    let headings = anchors(
        "# The `sea` command\n## `[[obstacles]]` and `[contact]`\n\
                            ## Fig. 4 revisited: the link blocked and free\n## Notes\n## Notes\n\
                            ```sh\n# not a heading\n```\n",
    );
    let expected = [
        "the-sea-command",
        "obstacles-and-contact",
        "fig-4-revisited-the-link-blocked-and-free",
        "notes",
        "notes-1",
    ];
    assert_eq!(headings, expected.iter().map(|s| s.to_string()).collect());
}

/// A link target or a path in code, and the line it is on.
#[derive(Debug)]
struct Reference {
    line: usize,
    target: String,
    /// A link (relative to the page) rather than a path in code (relative to the root).
    link: bool,
}

/// The links and code paths of a page.
fn references(text: &str) -> Vec<Reference> {
    let mut out = vec![];
    let mut fence = false;
    // Inside an inline code span: spans may run over a line break, not over a blank line.
    let mut span = false;
    for (i, line) in text.lines().enumerate() {
        let line_no = i + 1;
        if line.trim_start().starts_with("```") {
            fence = !fence;
            span = false;
            continue;
        }
        if fence {
            code_paths(line, line_no, &mut out);
            continue;
        }
        if line.trim().is_empty() {
            span = false;
        }
        // Inline code spans: the text between pairs of backticks.
        let mut prose = String::new();
        for (k, part) in line.split('`').enumerate() {
            if k > 0 {
                span = !span;
            }
            if span {
                code_paths(part, line_no, &mut out);
                prose.push_str("``");
            } else {
                prose.push_str(part);
            }
        }
        // Links in the prose: `](target)`.
        let mut rest = prose.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let Some(end) = after.find(')') else { break };
            let target = after[..end].trim();
            if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
                out.push(Reference {
                    line: line_no,
                    target: target.to_string(),
                    link: true,
                });
            }
            rest = &after[end..];
        }
    }
    out
}

/// The repository paths in a piece of code.
fn code_paths(code: &str, line: usize, out: &mut Vec<Reference>) {
    let separators = |c: char| c.is_whitespace() || "\"'`()[],;=".contains(c);
    for token in code.split(separators) {
        let token = token.trim_end_matches(['.', ',', ':', ';']);
        if ROOTS.iter().any(|r| token.starts_with(r)) {
            out.push(Reference {
                line,
                target: token.to_string(),
                link: false,
            });
        }
    }
}

/// Whether a reference resolves; why not, if it does not.
fn check(root: &Path, page: &Path, reference: &Reference) -> Result<(), String> {
    let (path, anchor) = match reference.target.split_once('#') {
        Some((path, anchor)) => (path, Some(anchor)),
        None => (reference.target.as_str(), None),
    };
    let base = if reference.link {
        page.parent().unwrap().to_path_buf()
    } else {
        root.to_path_buf()
    };
    let file = if path.is_empty() {
        page.to_path_buf()
    } else {
        base.join(checkable_part(path))
    };
    if !file.exists() {
        return Err(format!(
            "`{}` does not exist ({})",
            reference.target,
            file.strip_prefix(root).unwrap_or(&file).display()
        ));
    }
    if let Some(anchor) = anchor.filter(|_| reference.link) {
        if file.extension().is_some_and(|e| e == "md") {
            let text = std::fs::read_to_string(&file).map_err(|e| e.to_string())?;
            if !anchors(&text).contains(anchor) {
                return Err(format!(
                    "`{}`: no heading `#{anchor}` in {}",
                    reference.target,
                    file.strip_prefix(root).unwrap_or(&file).display()
                ));
            }
        }
    }
    Ok(())
}

/// The part of a path before its first placeholder, without a `:line` suffix.
fn checkable_part(path: &str) -> String {
    let path = match path.rsplit_once(':') {
        Some((head, tail)) if tail.chars().all(|c| c.is_ascii_digit()) => head,
        _ => path,
    };
    let mut kept = vec![];
    for segment in path.split('/') {
        let placeholder = segment.contains(['*', '{', '}', '<', '>', '…'])
            || segment.contains("...")
            || segment
                .split(|c: char| !c.is_ascii_alphabetic())
                .any(|word| PLACEHOLDERS.contains(&word));
        if placeholder {
            break;
        }
        kept.push(segment);
    }
    kept.join("/")
}

/// The anchors GitHub gives a page's headings: lower case, letters, digits, `-` and `_`
/// kept, spaces to `-`, everything else dropped; a repeated one gets `-1`, `-2`, ….
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut fence = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fence = !fence;
            continue;
        }
        if fence || !line.starts_with('#') {
            continue;
        }
        let title = line.trim_start_matches('#');
        if !title.starts_with(' ') {
            continue;
        }
        let slug: String = title
            .trim()
            .to_lowercase()
            .chars()
            .filter_map(|c| match c {
                ' ' => Some('-'),
                c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
                _ => None,
            })
            .collect();
        let mut unique = slug.clone();
        let mut n = 0;
        while seen.contains(&unique) {
            n += 1;
            unique = format!("{slug}-{n}");
        }
        seen.insert(unique);
    }
    seen
}
