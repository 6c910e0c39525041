//! No link or section reference in the repository points to something that is not in it.
//!
//! The test walks every file of the repository (`git ls-files --cached --others
//! --exclude-standard`, or a walk of the tree that skips `target*/`, `.git/` and `runs/` when
//! git is not available) whose name ends in `.md`, `.rs`, `.ron`, `.toml`, `.py` or `.sh`, or
//! that is a shell script. It fails, naming `file:line`, on:
//!
//! - (a) a relative markdown link `[text](path)` or `[text](path#anchor)` whose path is not
//!   a file or directory of the repository, or whose anchor is not a heading of the target
//!   page (GitHub-style slugs; for `#anchor` alone, a heading of the page itself). In `.md`
//!   files every link outside code is checked; in the other kinds, links in comments;
//! - (b) a mention of a markdown file (`docs/model.md`, `README.md`, `equations.md#…`) that
//!   names no file of the repository: names are resolved against the repository root, the
//!   mentioning file's directory and `docs/`;
//! - (c) a section reference attached to a markdown file — `docs/equations.md §8.1`, `§2–5,
//!   §7` after it, or `§6 of docs/equations.md` — naming a number that is not a numbered
//!   heading of that page (`## 8. …`, `### 8.1 …`), a decision `docs/model.md A9` that is
//!   not a heading `A9 …` there, or a quoted heading `docs/numerics.md "Stages of one step"`
//!   that does not begin a heading of that page.
//!
//! Section numbers without a file name are not checked; the pages that use them say which
//! page they refer to. The checker itself is tested on synthetic pages at the end.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::process::Command;

/// File kinds whose text is checked.
const KINDS: [&str; 6] = ["md", "rs", "ron", "toml", "py", "sh"];

/// Pages that ignis writes into a directory the user names, mentioned by the code that
/// writes them: not files of the repository.
const GENERATED: [&str; 1] = [
    // `cargo xtask sweep` and `cargo xtask gather` write DIR/sweep.md.
    "sweep.md",
];

/// A set of files: every path (for existence) and the text of the checked ones.
struct Repo {
    /// Every file and directory, relative, `/`-separated (directories without a trailing
    /// slash).
    paths: BTreeSet<String>,
    /// The text of every checked file and every markdown page.
    texts: BTreeMap<String, String>,
}

/// What a markdown page offers as targets.
#[derive(Default)]
struct Page {
    /// GitHub anchors of its headings (and explicit `<a id=…>` / `<a name=…>`).
    slugs: BTreeSet<String>,
    /// Section numbers of its numbered headings: "8", "8.1".
    sections: BTreeSet<String>,
    /// The plain text of each heading.
    headings: Vec<String>,
}

/// One broken reference.
#[derive(Debug, PartialEq)]
struct Problem {
    file: String,
    line: usize,
    message: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.file, self.line, self.message)
    }
}

fn is_checked(path: &str, text: &str) -> bool {
    let ext = path.rsplit_once('.').map(|(_, e)| e);
    match ext {
        Some(e) if KINDS.contains(&e) => true,
        _ => {
            let name = path.rsplit('/').next().unwrap_or(path);
            !name.contains('.')
                && text
                    .lines()
                    .next()
                    .is_some_and(|l| l.starts_with("#!") && l.contains("sh"))
        }
    }
}

impl Repo {
    /// Builds a repository from relative paths and texts (the synthetic tests), adding the
    /// parent directories of every path.
    fn from_files(files: &[(&str, &str)]) -> Self {
        let mut paths = BTreeSet::new();
        let mut texts = BTreeMap::new();
        for (p, t) in files {
            add_with_parents(&mut paths, p);
            texts.insert(p.to_string(), t.to_string());
        }
        Repo { paths, texts }
    }

    /// The repository on disk at `root`.
    fn load(root: &Path) -> Self {
        let mut paths = BTreeSet::new();
        let mut texts = BTreeMap::new();
        for rel in list_files(root) {
            let full = root.join(&rel);
            if !full.is_file() {
                continue; // deleted in the work tree but still in the index
            }
            add_with_parents(&mut paths, &rel);
            let Ok(bytes) = std::fs::read(&full) else {
                continue;
            };
            let Ok(text) = String::from_utf8(bytes) else {
                continue; // binary (pictures, fonts)
            };
            if is_checked(&rel, &text) {
                texts.insert(rel, text);
            }
        }
        Repo { paths, texts }
    }

    fn exists(&self, path: &str) -> bool {
        path.is_empty() || self.paths.contains(path)
    }

    /// `target` resolved against each of `bases` (directories, relative to the root, ""
    /// for the root): the first that exists.
    fn resolve(&self, bases: &[&str], target: &str) -> Option<String> {
        bases
            .iter()
            .filter_map(|b| normalize(&join(b, target)))
            .find(|p| self.exists(p))
    }

    fn page(&self, path: &str, cache: &mut HashMap<String, Page>) -> bool {
        if cache.contains_key(path) {
            return true;
        }
        let Some(text) = self.texts.get(path) else {
            return false;
        };
        cache.insert(path.to_string(), parse_page(text));
        true
    }

    /// Every broken reference in every checked file.
    fn check(&self) -> Vec<Problem> {
        let mut cache = HashMap::new();
        let mut problems = Vec::new();
        for (path, text) in &self.texts {
            self.check_file(path, text, &mut cache, &mut problems);
        }
        problems
    }

    fn check_file(
        &self,
        path: &str,
        text: &str,
        cache: &mut HashMap<String, Page>,
        out: &mut Vec<Problem>,
    ) {
        let is_md = path.ends_with(".md");
        let dir = path.rsplit_once('/').map_or("", |(d, _)| d);
        let mut fenced = false;
        for (i, line) in text.lines().enumerate() {
            let lineno = i + 1;
            let mut report = |message: String| {
                out.push(Problem {
                    file: path.to_string(),
                    line: lineno,
                    message,
                })
            };
            if is_md && line.trim_start().starts_with("```") {
                fenced = !fenced;
                continue;
            }
            if fenced {
                continue;
            }
            // (a) markdown links: outside code in pages, in comments elsewhere.
            let link_text = if is_md {
                Some(strip_code_spans(line))
            } else {
                comment_part(path, line).map(strip_code_spans)
            };
            if let Some(t) = link_text {
                for target in link_targets(&t) {
                    if let Some(m) = self.check_link(path, dir, is_md, &target, cache) {
                        report(m);
                    }
                }
            }
            // (b), (c) mentions of markdown files, anywhere in the line.
            for mention in md_mentions(line) {
                let bases = [dir, "", "docs"];
                let Some(file) = self.resolve(&bases, &mention.name) else {
                    report(format!(
                        "`{}` names no file of the repository (looked in {}/, the root and \
                         docs/)",
                        mention.name,
                        if dir.is_empty() { "." } else { dir }
                    ));
                    continue;
                };
                if !file.ends_with(".md") || !self.page(&file, cache) {
                    continue;
                }
                let page = &cache[&file];
                if let Some(anchor) = &mention.anchor {
                    if !page.slugs.contains(anchor) {
                        report(format!(
                            "`{file}` has no heading with the anchor `#{anchor}`"
                        ));
                    }
                }
                for s in &mention.sections {
                    if !page.sections.contains(s) {
                        report(format!(
                            "`{file}` has no section §{s} (its numbered sections: {})",
                            list(&page.sections)
                        ));
                    }
                }
                if let Some(d) = &mention.decision {
                    let has_decisions = page.headings.iter().any(|h| decision_of(h).is_some());
                    if has_decisions
                        && !page
                            .headings
                            .iter()
                            .any(|h| decision_of(h) == Some(d.as_str()))
                    {
                        report(format!("`{file}` has no heading for decision {d}"));
                    }
                }
                if let Some(q) = &mention.quoted {
                    let q = plain_heading(q).to_lowercase();
                    // A numbered heading matches with or without its number.
                    let begins = |h: &String| {
                        let h = h.to_lowercase();
                        let unnumbered = match section_number(&h) {
                            Some((_, rest)) => rest.trim_start_matches('.').trim_start(),
                            None => h.as_str(),
                        };
                        h.starts_with(&q) || unnumbered.starts_with(&q)
                    };
                    if !page.headings.iter().any(begins) {
                        report(format!("`{file}` has no heading beginning \"{q}\""));
                    }
                }
            }
        }
    }

    /// A problem with one link target, or `None` if it resolves (or is not a path).
    fn check_link(
        &self,
        path: &str,
        dir: &str,
        is_md: bool,
        target: &str,
        cache: &mut HashMap<String, Page>,
    ) -> Option<String> {
        let (file_part, anchor) = match target.split_once('#') {
            Some((f, a)) => (f, Some(a)),
            None => (target, None),
        };
        let file = if file_part.is_empty() {
            path.to_string()
        } else {
            // A page's links are relative to the page; elsewhere also try the root, docs/.
            let bases: &[&str] = if is_md { &[dir] } else { &[dir, "", "docs"] };
            match self.resolve(bases, file_part) {
                Some(f) => f,
                None => return Some(format!("link target `{target}` does not exist")),
            }
        };
        let anchor = anchor?;
        if !file.ends_with(".md") || !self.page(&file, cache) {
            return None;
        }
        if cache[&file].slugs.contains(anchor) {
            None
        } else {
            Some(format!(
                "link `{target}`: `{file}` has no heading with the anchor `#{anchor}`"
            ))
        }
    }
}

fn add_with_parents(paths: &mut BTreeSet<String>, rel: &str) {
    let mut p = rel.to_string();
    loop {
        paths.insert(p.clone());
        match p.rsplit_once('/') {
            Some((d, _)) => p = d.to_string(),
            None => break,
        }
    }
}

/// Files of the repository at `root`, relative and `/`-separated.
fn list_files(root: &Path) -> Vec<String> {
    let git = Command::new("git")
        .args([
            "ls-files",
            "-z",
            "--cached",
            "--others",
            "--exclude-standard",
        ])
        .current_dir(root)
        .output();
    if let Ok(out) = git {
        if out.status.success() && !out.stdout.is_empty() {
            return String::from_utf8_lossy(&out.stdout)
                .split('\0')
                .filter(|s| !s.is_empty())
                .map(str::to_string)
                .collect();
        }
    }
    let mut files = Vec::new();
    walk(root, root, &mut files);
    files
}

fn walk(root: &Path, dir: &Path, files: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p: PathBuf = e.path();
        let name = e.file_name().to_string_lossy().to_string();
        if p.is_dir() {
            let top = dir == root;
            if name == ".git" || (top && (name.starts_with("target") || name == "runs")) {
                continue;
            }
            walk(root, &p, files);
        } else if let Ok(rel) = p.strip_prefix(root) {
            files.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
}

fn join(base: &str, target: &str) -> String {
    if base.is_empty() || target.starts_with('/') {
        target.trim_start_matches('/').to_string()
    } else {
        format!("{base}/{target}")
    }
}

/// Removes `.` and `..` components; `None` if the path climbs out of the repository.
fn normalize(path: &str) -> Option<String> {
    let mut parts: Vec<&str> = Vec::new();
    for c in path.split('/') {
        match c {
            "" | "." => {}
            ".." => {
                parts.pop()?;
            }
            c => parts.push(c),
        }
    }
    Some(parts.join("/"))
}

fn list(set: &BTreeSet<String>) -> String {
    if set.is_empty() {
        "none".to_string()
    } else {
        set.iter()
            .map(|s| format!("§{s}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The comment of a source line (`//` in Rust and RON, `#` in TOML, Python and shell). A
/// marker right after a quote or a colon (`"//…`, `https://`) is taken as part of a string.
fn comment_part<'a>(path: &str, line: &'a str) -> Option<&'a str> {
    let marker = if path.ends_with(".rs") || path.ends_with(".ron") {
        "//"
    } else {
        "#"
    };
    line.match_indices(marker)
        .find(|&(i, _)| !line[..i].ends_with(['"', ':', '\'', '/']))
        .map(|(i, _)| &line[i + marker.len()..])
}

/// `line` with the contents of inline code spans (`` `…` ``) removed.
fn strip_code_spans(line: &str) -> String {
    let mut out = String::new();
    let mut in_code = false;
    for c in line.chars() {
        if c == '`' {
            in_code = !in_code;
            out.push(' ');
        } else if !in_code {
            out.push(c);
        }
    }
    out
}

/// The targets of the relative links `[text](target)` in `text`: not URLs, not Rust paths,
/// not format strings.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(i) = rest.find("](") {
        let after = &rest[i + 2..];
        let end = after
            .find(|c: char| c == ')' || c.is_whitespace())
            .unwrap_or(after.len());
        let target = after[..end].trim_start_matches('<').trim_end_matches('>');
        let is_path = !target.is_empty()
            && !target.contains("://")
            && !target.starts_with("mailto:")
            && !target.contains("::")
            && !target.contains(['{', '}', '"', '\'', '$', '\\']);
        if is_path {
            out.push(target.to_string());
        }
        rest = &after[end..];
    }
    out
}

/// A mention of a markdown file and what it refers to in it.
#[derive(Debug, Default, PartialEq)]
struct Mention {
    /// The file name as written: `docs/model.md`.
    name: String,
    /// `#anchor` right after it.
    anchor: Option<String>,
    /// Section numbers: `§8.1`, `§2–5, §7` after it, or `§6 of` before it.
    sections: Vec<String>,
    /// A decision `A9` right after it.
    decision: Option<String>,
    /// A quoted heading `"…"` right after it.
    quoted: Option<String>,
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '/')
}

/// Every mention of a `*.md` file in `line`.
fn md_mentions(line: &str) -> Vec<Mention> {
    let mut out = Vec::new();
    let bytes = line.as_bytes();
    let mut from = 0;
    while let Some(k) = line[from..].find(".md") {
        let end = from + k + 3;
        from = end;
        // The name must end here and be a whole token.
        if line[end..]
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphanumeric() || c == '_')
        {
            continue;
        }
        let mut start = end - 3;
        while start > 0 && is_name_char(bytes[start - 1] as char) {
            start -= 1;
        }
        let name = line[start..end].trim_start_matches(['.', '/']);
        let prefixed_dot = line[start..end].starts_with("..");
        let name = if prefixed_dot {
            &line[start..end]
        } else {
            name
        };
        if name.len() <= 3 || name.starts_with(".md") {
            continue; // `*.md`, `.md`
        }
        let (dir_part, file_part) = name.rsplit_once('/').unwrap_or(("", name));
        let placeholder = !dir_part.is_empty()
            && dir_part
                .chars()
                .all(|c| c.is_ascii_uppercase() || c == '_' || c == '/');
        if placeholder || GENERATED.contains(&file_part) {
            continue; // `DIR/sweep.md`: a file ignis writes, not one of the repository
        }
        let before = &line[..start];
        if before.ends_with(':') || before.ends_with("](") {
            continue; // a URL, or a link target (checked as a link)
        }
        let mut m = Mention {
            name: name.to_string(),
            ..Mention::default()
        };
        let after = &line[end..];
        if let Some(a) = after.strip_prefix('#') {
            let a: String = a
                .chars()
                .take_while(|c| c.is_alphanumeric() || matches!(c, '-' | '_'))
                .collect();
            m.anchor = (!a.is_empty()).then_some(a);
        } else {
            parse_after(after, &mut m);
        }
        if let Some(s) = section_before(before) {
            m.sections.push(s);
        }
        out.push(m);
    }
    out
}

/// A section number `N(.N)*` at the start of `s`, and the rest.
fn section_number(s: &str) -> Option<(String, &str)> {
    let mut end = 0;
    let b = s.as_bytes();
    while end < b.len() && (b[end].is_ascii_digit() || (b[end] == b'.' && end > 0)) {
        end += 1;
    }
    let num = s[..end].trim_end_matches('.');
    if num.is_empty() || !num.as_bytes()[0].is_ascii_digit() {
        None
    } else {
        Some((num.to_string(), &s[num.len()..]))
    }
}

/// What follows a file name: `§8.1`, `§2–5, §7`, `A9`, `(A9)`, `"heading"`.
fn parse_after(after: &str, m: &mut Mention) {
    let rest = after.trim_start_matches([')', ']', '`', '*', '"', '\'']);
    let rest = rest.strip_prefix(',').unwrap_or(rest).trim_start();
    if let Some(mut s) = rest.strip_prefix('§') {
        while let Some((num, r)) = section_number(s.trim_start()) {
            m.sections.push(num);
            // Continuations: `–5`, `–§7`, `, §7`, `and §7`.
            let t = r.trim_start();
            match ["–§", "-§", "–", ", §", "and §"]
                .iter()
                .find_map(|p| t.strip_prefix(p))
            {
                Some(next) => s = next,
                None => break,
            }
        }
        return;
    }
    let rest = rest.strip_prefix('(').unwrap_or(rest);
    let rest = rest.strip_prefix("decision ").unwrap_or(rest);
    if let Some(d) = rest.strip_prefix('A') {
        let digits: String = d.chars().take_while(|c| c.is_ascii_digit()).collect();
        let next = d[digits.len()..].chars().next();
        if !digits.is_empty() && !next.is_some_and(|c| c.is_alphanumeric()) {
            m.decision = Some(format!("A{digits}"));
        }
        return;
    }
    let rest = rest.strip_prefix("section ").unwrap_or(rest);
    for (open, close) in [('"', '"'), ('“', '”')] {
        if let Some(q) = rest.strip_prefix(open) {
            if let Some(e) = q.find(close) {
                m.quoted = Some(q[..e].to_string());
            }
            return;
        }
    }
}

/// `§6 of ` / `§6 in ` right before a file name.
fn section_before(before: &str) -> Option<String> {
    let t = before.trim_end_matches(['`', '[', '(']);
    let t = t
        .strip_suffix(" of ")
        .or_else(|| t.strip_suffix(" in "))?
        .trim_end();
    let i = t.rfind('§')?;
    let (num, rest) = section_number(&t[i + '§'.len_utf8()..])?;
    rest.trim().is_empty().then_some(num)
}

/// The decision a heading is about: `A9 — The plate …` → `A9`.
fn decision_of(heading: &str) -> Option<&str> {
    let d = heading.strip_prefix('A')?;
    let n = d.chars().take_while(|c| c.is_ascii_digit()).count();
    (n > 0 && !d[n..].starts_with(|c: char| c.is_alphanumeric())).then(|| &heading[..=n])
}

/// The plain text of a heading: code spans, emphasis and link syntax (`[text](url)` →
/// `text`) removed.
fn plain_heading(h: &str) -> String {
    let mut s = String::new();
    let mut rest = h;
    while let Some(i) = rest.find('[') {
        s.push_str(&rest[..i]);
        let after = &rest[i + 1..];
        match after.find("](") {
            Some(j) => {
                s.push_str(&after[..j]);
                let tail = &after[j + 2..];
                rest = tail.find(')').map_or("", |k| &tail[k + 1..]);
            }
            None => {
                s.push('[');
                rest = after;
            }
        }
    }
    s.push_str(rest);
    s.replace(['`', '*'], "").trim().to_string()
}

/// GitHub's anchor of a heading: lower case, punctuation and symbols removed, spaces to
/// hyphens.
fn slug(heading: &str) -> String {
    plain_heading(heading)
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphanumeric() => Some(c),
            _ => None,
        })
        .collect()
}

fn parse_page(text: &str) -> Page {
    let mut page = Page::default();
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced {
            continue;
        }
        for key in ["<a id=\"", "<a name=\""] {
            let mut rest = line;
            while let Some(i) = rest.find(key) {
                let r = &rest[i + key.len()..];
                if let Some(e) = r.find('"') {
                    page.slugs.insert(r[..e].to_string());
                }
                rest = r;
            }
        }
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if hashes == 0 || hashes > 6 || !line[hashes..].starts_with(' ') {
            continue;
        }
        let heading = line[hashes..].trim().trim_end_matches('#').trim();
        let base = slug(heading);
        let n = seen.entry(base.clone()).or_insert(0);
        page.slugs.insert(if *n == 0 {
            base.clone()
        } else {
            format!("{base}-{n}")
        });
        *n += 1;
        let plain = plain_heading(heading);
        if let Some((num, rest)) = section_number(&plain) {
            if rest.starts_with(['.', ' ']) || rest.is_empty() {
                page.sections.insert(num);
            }
        }
        page.headings.push(plain);
    }
    page
}

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests package lives in the repository root")
        .to_path_buf()
}

#[test]
fn every_link_and_section_reference_resolves_in_the_repository() {
    let repo = Repo::load(&repo_root());
    for must in [
        "README.md",
        "docs/equations.md",
        "docs/model.md",
        "Cargo.toml",
    ] {
        assert!(
            repo.texts.contains_key(must),
            "the walk did not find {must}: the checker would check nothing"
        );
    }
    let problems = repo.check();
    assert!(
        problems.is_empty(),
        "{} broken reference(s):\n{}",
        problems.len(),
        problems
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join("\n")
    );
}

// ------------------------------------------------------------------ the checker itself
// The synthetic pages below are written with `.mdx` for `.md` (see `md`), so that this file
// itself names no missing page for the walk above to find.

/// `s` with every `.mdx` turned into `.md`.
fn md(s: &str) -> String {
    s.replace(".mdx", ".md")
}

/// A small synthetic repository: a page with numbered sections, a decisions page, a case
/// file, and `extra` files (names and texts written with `.mdx`, see [`md`]).
fn synthetic(extra: &[(&str, &str)]) -> Vec<Problem> {
    let eq = "# Model\n\n## 1. Phases\n\n## 8. Experiments\n\n### 8.1 Hot spot (Fig. 1)\n\n\
              ```\n## 9. not a heading in a fence\n```\n";
    let dec = "# Decisions\n\n## A2 — Units of hs^f\n\n## A9 — The plate\n";
    let mut files = vec![
        (md("docs/eq.mdx"), eq.to_string()),
        (md("docs/decisions.mdx"), dec.to_string()),
        ("cases/a.ron".to_string(), "// a case".to_string()),
    ];
    files.extend(extra.iter().map(|(p, t)| (md(p), md(t))));
    let files: Vec<(&str, &str)> = files
        .iter()
        .map(|(p, t)| (p.as_str(), t.as_str()))
        .collect();
    Repo::from_files(&files).check()
}

fn lines_of(problems: &[Problem]) -> Vec<(String, usize)> {
    problems.iter().map(|p| (p.file.clone(), p.line)).collect()
}

/// `(file, line)` for each of `lines`, `file` written with `.mdx`.
fn at(file: &str, lines: &[usize]) -> Vec<(String, usize)> {
    lines.iter().map(|&l| (md(file), l)).collect()
}

#[test]
fn checker_accepts_valid_references() {
    let page = "See [the model](eq.mdx), [§8.1](eq.mdx#81-hot-spot-fig-1), \
                [top](#notes), [case](../cases/a.ron) and docs/eq.mdx §8.1, §1.\n\
                # Notes\n\
                Decision docs/decisions.mdx A9 and decisions.mdx (A2); §8 of docs/eq.mdx;\n\
                docs/eq.mdx \"Hot spot\"; `[code](nowhere)` is code; see https://x.org/a.mdx.\n";
    let src = "//! Source: docs/eq.mdx §8, decision A2 of docs/decisions.mdx, [x](docs/eq.mdx).\n\
               let v = a[0](b); // indexing, not a link\n";
    let problems = synthetic(&[("docs/notes.mdx", page), ("src/lib.rs", src)]);
    assert!(problems.is_empty(), "false alarms: {problems:?}");
}

#[test]
fn checker_reports_a_broken_link_with_file_and_line() {
    let page = "Fine line.\nSee [the model](nowhere.mdx) here.\n";
    let problems = synthetic(&[("docs/notes.mdx", page)]);
    assert_eq!(
        lines_of(&problems),
        at("docs/notes.mdx", &[2]),
        "{problems:?}"
    );
    let shown = problems[0].to_string();
    assert!(shown.starts_with(&md("docs/notes.mdx:2: ")), "{shown}");
    // A link to a file that is not a page is checked too.
    let page = "[case](../cases/b.ron)\n";
    let problems = synthetic(&[("docs/notes.mdx", page)]);
    assert_eq!(
        lines_of(&problems),
        at("docs/notes.mdx", &[1]),
        "{problems:?}"
    );
}

#[test]
fn checker_reports_a_missing_anchor_and_a_fenced_heading() {
    // `#9-not-a-heading-in-a-fence` is inside a code fence of the page: no anchor.
    let page = "[a](eq.mdx#8-experiments)\n[b](eq.mdx#7-constants)\n\
                [c](eq.mdx#9-not-a-heading-in-a-fence)\n[d](#nothing)\n\
                docs/eq.mdx#1-phases\ndocs/eq.mdx#2-laws\n";
    let problems = synthetic(&[("docs/notes.mdx", page)]);
    assert_eq!(
        lines_of(&problems),
        at("docs/notes.mdx", &[2, 3, 4, 6]),
        "{problems:?}"
    );
}

#[test]
fn checker_reports_mentions_of_missing_pages() {
    let src = "// as ../outside/NOTES.mdx §8.1 says\n// see PLAN.mdx, step 6\n\
               // fine: docs/eq.mdx\nlet s = \"NOTES.mdx\";\n";
    let problems = synthetic(&[("crates/x/src/lib.rs", src)]);
    assert_eq!(
        lines_of(&problems),
        at("crates/x/src/lib.rs", &[1, 2, 4]),
        "{problems:?}"
    );
}

#[test]
fn checker_reports_missing_sections_decisions_and_headings() {
    let page = "docs/eq.mdx §7\ndocs/eq.mdx §1–5\n§3 of docs/eq.mdx\ndocs/decisions.mdx A12\n\
                docs/eq.mdx \"Constants\"\ndocs/eq.mdx §8.1 (fine), docs/eq.mdx, §1 and §8\n";
    let problems = synthetic(&[("README.mdx", page)]);
    assert_eq!(
        lines_of(&problems),
        at("README.mdx", &[1, 2, 3, 4, 5]),
        "{problems:?}"
    );
}

#[test]
fn slugs_follow_github() {
    assert_eq!(slug("8.1 Hot spot (Fig. 1)"), "81-hot-spot-fig-1");
    assert_eq!(
        slug("A2 — Units of the formation enthalpy hs^f"),
        "a2--units-of-the-formation-enthalpy-hsf"
    );
    assert_eq!(slug("`summary.json`"), "summaryjson");
    assert_eq!(
        slug("A13 — Normalising temperature of α and β"),
        "a13--normalising-temperature-of-α-and-β"
    );
    assert_eq!(slug("[Link](x) text"), "link-text");
}
