//! README.md and docs/ explain the repository from inside it: every link and image points to a
//! file of the repository (and a `#fragment` to a heading of it), never outside.

use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The pages: README.md and every Markdown file under docs/.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![Path::new(ROOT).join("README.md")];
    for entry in std::fs::read_dir(Path::new(ROOT).join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            pages.push(path);
        }
    }
    pages
}

/// The targets of `[text](target)`, `![alt](target)` and `<scheme://...>` outside code.
fn links(text: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut in_fence = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            in_fence = !in_fence;
            continue;
        }
        if in_fence {
            continue;
        }
        // Inline code is not a link.
        let prose: String = line.split('`').step_by(2).collect::<Vec<_>>().join(" ");
        for (at, _) in prose.match_indices("](") {
            let rest = &prose[at + 2..];
            if let Some(end) = rest.find(')') {
                found.push(rest[..end].trim().to_owned());
            }
        }
        for (at, _) in prose.match_indices('<') {
            let rest = &prose[at + 1..];
            if let Some(end) = rest.find('>')
                && rest[..end].contains("://")
            {
                found.push(rest[..end].to_owned());
            }
        }
    }
    found
}

/// GitHub's anchor of a heading: lower case, spaces to dashes, punctuation dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

#[test]
fn every_link_in_readme_and_docs_points_inside_the_repository() {
    let root = Path::new(ROOT).canonicalize().unwrap();
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let name = page.strip_prefix(&root).unwrap_or(&page).display().to_string();
        for link in links(&text) {
            assert!(
                !link.contains("://") && !link.starts_with("//"),
                "{name} links outside the repository: {link}"
            );
            let (file, fragment) = link.split_once('#').unwrap_or((&link, ""));
            let target = if file.is_empty() { page.clone() } else { page.parent().unwrap().join(file) };
            let target = target
                .canonicalize()
                .unwrap_or_else(|_| panic!("{name} links to {link}, which does not exist"));
            assert!(target.starts_with(&root), "{name} links to {link}, outside the repository");
            if !fragment.is_empty() {
                let headings = std::fs::read_to_string(&target).unwrap();
                let anchors: Vec<String> = headings
                    .lines()
                    .filter_map(|l| l.strip_prefix('#'))
                    .map(|h| anchor(h.trim_start_matches('#')))
                    .collect();
                assert!(
                    anchors.iter().any(|a| a == fragment),
                    "{name} links to {link}: no such heading in {anchors:?}"
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 5, "only {checked} links found: is the parser still reading the pages?");
}

#[test]
fn the_link_check_sees_outside_links_and_missing_files() {
    assert_eq!(links("see [x](https://example.org) and <http://a.b>"), ["https://example.org", "http://a.b"]);
    assert_eq!(links("`[not](a link)`\n```\n[nor](this)\n```\n![img](docs/viewer.png)"), ["docs/viewer.png"]);
    assert_eq!(anchor(" Behaviour under load and at shutdown"), "behaviour-under-load-and-at-shutdown");
}
