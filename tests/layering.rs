//! The layering rule of ARCHITECTURE.md, checked on the source text (issue 16): every file
//! under `src/` belongs to one layer by its path, and
//! - no file imports a file of a higher layer, nor of another layer of the same rank
//!   (`pilot_node` and `puma_node` do not import each other; `pilot` and `vehicle` neither);
//! - the file-level import graph within `src/` has no circle.
//!
//! An import is any path that names a module of this package: `use` trees and paths in code
//! starting with `crate::`, `$crate::`, `self::`, `super::`, `biopilot::` (the binaries and
//! `cli/`), or with a child module the file declares. A path to a module's `mod.rs` that names
//! an item the `mod.rs` re-exports (`pub use child::Item`) is followed to the child, so a facade
//! does not make a circle. Comments and string literals are not code. The checker is tested
//! below on synthetic trees, so it is known to fail on an upward import and on a circle.
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The layers, lowest first: (name, rank, path prefixes relative to `src/`). A file may import
/// its own layer and any layer of a lower rank. The first matching prefix wins.
const LAYERS: &[(&str, u32, &[&str])] = &[
    // physics: no threads, no clocks, no DDS; pure models and their numerics.
    ("lti", 0, &["lti/"]),
    ("signal", 0, &["signal/"]),
    ("model_file", 1, &["model_file.rs", "plot.rs"]),
    ("pilot", 2, &["pilot/"]),
    ("vehicle", 2, &["vehicle/"]),
    ("closed_loop", 3, &["closed_loop/"]),
    // runtime: the fixed-rate loop, clocks, wait-free rings, loop telemetry. No DDS.
    ("runtime", 4, &["runtime/"]),
    // ROS 2 plumbing both nodes share.
    ("ros", 5, &["ros/"]),
    // the nodes, each only what is its own.
    ("pilot_node", 6, &["pilot_node/"]),
    ("puma_node", 6, &["puma_node/"]),
    // entry points: the binaries, the CLI, the fuzzing entry points, the crate roots.
    (
        "entry",
        7,
        &["bin/", "cli/", "main.rs", "lib.rs", "untrusted.rs"],
    ),
];

/// One import of a module of this package: where it is written and which file it names.
#[derive(Clone, Debug, PartialEq)]
struct Import {
    from: String,
    line: usize,
    to: String,
    path: String,
}

/// The package's crates: the library (`lib.rs`), the CLI binary (`main.rs` + `cli/`) and one
/// per `bin/*.rs`. `crate::` means the file's own crate; `biopilot::` the library.
fn crate_root(file: &str) -> &str {
    if file == "main.rs" || file.starts_with("cli/") {
        "main.rs"
    } else if file.starts_with("bin/") {
        file
    } else {
        "lib.rs"
    }
}

/// The module path of a file within its crate.
fn module_of(file: &str) -> Vec<String> {
    if file == crate_root(file) {
        return Vec::new();
    }
    let stem = file.strip_suffix(".rs").unwrap_or(file);
    let mut segs: Vec<String> = stem.split('/').map(str::to_string).collect();
    if segs.last().map(String::as_str) == Some("mod") {
        segs.pop();
    }
    segs
}

/// Blanks comments, string and char literals (keeping line breaks), so that only code is
/// parsed. Lifetimes (`'a`) are kept.
fn strip(src: &str) -> String {
    let b: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
        } else if (c == 'r' || c == 'b')
            && !prev_is_ident(&b, i)
            && raw_string_start(&b, i).is_some()
        {
            let (hashes, body) = raw_string_start(&b, i).unwrap();
            for _ in i..body {
                out.push(' ');
            }
            i = body;
            loop {
                if i >= b.len() {
                    break;
                }
                if b[i] == '"' && (0..hashes).all(|k| b.get(i + 1 + k) == Some(&'#')) {
                    for _ in 0..=hashes {
                        out.push(' ');
                    }
                    i += 1 + hashes;
                    break;
                }
                out.push(blank(b[i]));
                i += 1;
            }
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' {
            // A char literal is 'x' or '\..'; anything else is a lifetime or a label.
            let close = if next == Some('\\') {
                (i + 3..b.len().min(i + 14)).find(|&k| b[k] == '\'')
            } else if b.get(i + 2) == Some(&'\'') {
                Some(i + 2)
            } else {
                None
            };
            match close {
                Some(k) => {
                    for _ in i..=k {
                        out.push(' ');
                    }
                    i = k + 1;
                }
                None => {
                    out.push(c);
                    i += 1;
                }
            }
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn prev_is_ident(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

/// `r"`, `r#"`, `br"`...: the number of hashes and the index just past the opening quote.
fn raw_string_start(b: &[char], i: usize) -> Option<(usize, usize)> {
    let mut k = i;
    if b[k] == 'b' {
        k += 1;
    }
    if b.get(k) != Some(&'r') {
        return None;
    }
    k += 1;
    let mut hashes = 0;
    while b.get(k) == Some(&'#') {
        hashes += 1;
        k += 1;
    }
    (b.get(k) == Some(&'"')).then_some((hashes, k + 1))
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    Punct(char),
}

/// Identifiers (with `$crate` as one) and single punctuation, each with its line.
fn tokens(code: &str) -> Vec<(Tok, usize)> {
    let mut out = Vec::new();
    let mut line = 1;
    let b: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c.is_alphabetic() || c == '_' || (c == '$' && b.get(i + 1) == Some(&'c')) {
            let start = i;
            i += 1;
            while i < b.len() && (b[i].is_alphanumeric() || b[i] == '_') {
                i += 1;
            }
            out.push((Tok::Ident(b[start..i].iter().collect()), line));
        } else if c.is_ascii_digit() {
            while i < b.len() && (b[i].is_alphanumeric() || b[i] == '_' || b[i] == '.') {
                i += 1;
            }
        } else {
            out.push((Tok::Punct(c), line));
            i += 1;
        }
    }
    out
}

/// A path as written, with the module it is written in (inline `mod x {}` included).
#[derive(Clone, Debug)]
struct RawPath {
    segs: Vec<String>,
    line: usize,
    scope: Vec<String>,
    in_use: bool,
    is_pub_use: bool,
}

fn is_sep(t: &[(Tok, usize)], k: usize) -> bool {
    matches!(t.get(k), Some((Tok::Punct(':'), _)))
        && matches!(t.get(k + 1), Some((Tok::Punct(':'), _)))
}

fn ident(t: &[(Tok, usize)], k: usize) -> Option<&str> {
    match t.get(k) {
        Some((Tok::Ident(s), _)) => Some(s.as_str()),
        _ => None,
    }
}

/// Expands a `use` tree starting at token `k` into its paths; returns the index after it.
fn use_tree(
    t: &[(Tok, usize)],
    mut k: usize,
    prefix: Vec<String>,
    out: &mut Vec<(Vec<String>, usize)>,
) -> usize {
    let mut segs = prefix;
    let mut line = t.get(k).map_or(0, |x| x.1);
    loop {
        if is_sep(t, k) {
            k += 2;
            continue;
        }
        match t.get(k) {
            Some((Tok::Ident(s), l)) if s == "as" => {
                // `as name`: the path is complete.
                out.push((segs.clone(), *l));
                return k + 2;
            }
            Some((Tok::Ident(s), l)) => {
                segs.push(s.clone());
                line = *l;
                k += 1;
            }
            Some((Tok::Punct('*'), _)) => {
                out.push((segs.clone(), line));
                return k + 1;
            }
            Some((Tok::Punct('{'), _)) => {
                k += 1;
                loop {
                    match t.get(k) {
                        Some((Tok::Punct('}'), _)) => return k + 1,
                        Some((Tok::Punct(','), _)) => k += 1,
                        None => return k,
                        _ => k = use_tree(t, k, segs.clone(), out),
                    }
                }
            }
            _ => {
                if !segs.is_empty() {
                    out.push((segs.clone(), line));
                }
                return k;
            }
        }
    }
}

/// Every path of a file that may name a module of the package, and the modules it declares
/// (`mod x;` at each scope).
fn paths_of(code: &str) -> (Vec<RawPath>, BTreeSet<Vec<String>>) {
    let t = tokens(code);
    let mut paths = Vec::new();
    let mut declared = BTreeSet::new();
    let mut scope: Vec<String> = Vec::new();
    // (brace depth at which an inline module's body closes)
    let mut inline: Vec<usize> = Vec::new();
    let mut depth = 0usize;
    let mut k = 0;
    while k < t.len() {
        match &t[k].0 {
            Tok::Punct('{') => {
                depth += 1;
                k += 1;
            }
            Tok::Punct('}') => {
                if inline.last() == Some(&depth) {
                    inline.pop();
                    scope.pop();
                }
                depth = depth.saturating_sub(1);
                k += 1;
            }
            Tok::Ident(s) if s == "mod" && !is_sep(&t, k + 1) => {
                if let Some(name) = ident(&t, k + 1) {
                    let mut m = scope.clone();
                    m.push(name.to_string());
                    match t.get(k + 2) {
                        Some((Tok::Punct('{'), _)) => {
                            depth += 1;
                            inline.push(depth);
                            scope.push(name.to_string());
                            declared.insert(m);
                            k += 3;
                            continue;
                        }
                        Some((Tok::Punct(';'), _)) => {
                            declared.insert(m);
                        }
                        _ => {}
                    }
                }
                k += 1;
            }
            Tok::Ident(s) if s == "use" && !is_sep(&t, k + 1) => {
                let is_pub = k >= 1 && ident(&t, k - 1) == Some("pub")
                    || k >= 4
                        && matches!(t[k - 1].0, Tok::Punct(')'))
                        && ident(&t, k - 4) == Some("pub");
                let mut found = Vec::new();
                k = use_tree(&t, k + 1, Vec::new(), &mut found);
                for (segs, line) in found {
                    paths.push(RawPath {
                        segs,
                        line,
                        scope: scope.clone(),
                        in_use: true,
                        is_pub_use: is_pub,
                    });
                }
            }
            Tok::Ident(first) => {
                // A path in code: ident (:: ident)+, not itself the tail of a longer path.
                let after_sep = k >= 2 && is_sep(&t, k - 2);
                if !after_sep && is_sep(&t, k + 1) {
                    let line = t[k].1;
                    let mut segs = vec![first.clone()];
                    let mut j = k + 1;
                    while is_sep(&t, j) {
                        match ident(&t, j + 2) {
                            Some(s) => {
                                segs.push(s.to_string());
                                j += 3;
                            }
                            None => break,
                        }
                    }
                    paths.push(RawPath {
                        segs,
                        line,
                        scope: scope.clone(),
                        in_use: false,
                        is_pub_use: false,
                    });
                    k = j;
                } else {
                    k += 1;
                }
            }
            _ => k += 1,
        }
    }
    (paths, declared)
}

/// A parsed file: its module, the modules it declares, its paths, and its re-exports
/// (`pub use a::b::Item` as `Item` -> the absolute path).
struct FileInfo {
    crate_root: String,
    module: Vec<String>,
    declared: BTreeSet<Vec<String>>,
    paths: Vec<RawPath>,
}

/// The absolute path (crate root, segments) a written path names, if it names this package.
fn absolute(
    f: &FileInfo,
    p: &RawPath,
    uses: &BTreeMap<String, Vec<String>>,
) -> Option<(String, Vec<String>)> {
    let mut here = f.module.clone();
    here.extend(p.scope.iter().cloned());
    let first = p.segs[0].as_str();
    let rest = &p.segs[1..];
    let mut abs = match first {
        "crate" | "$crate" => {
            let root = if first == "$crate" {
                "lib.rs"
            } else {
                f.crate_root.as_str()
            };
            return Some((root.to_string(), rest.to_vec()));
        }
        "biopilot" => return Some(("lib.rs".to_string(), rest.to_vec())),
        "self" => here,
        "super" => {
            let mut m = here;
            let mut i = 0;
            while p.segs.get(i).map(String::as_str) == Some("super") {
                m.pop();
                i += 1;
            }
            m.extend(p.segs[i..].iter().cloned());
            return Some((f.crate_root.clone(), m));
        }
        _ => {
            // Relative: a child module declared in this scope, or a module brought in by a
            // `use` of this file (`use super::params; params::x`).
            let mut child = here.clone();
            child.push(first.to_string());
            let scoped: Vec<String> = p.scope.iter().cloned().chain([first.to_string()]).collect();
            if f.declared.contains(&scoped) {
                child
            } else if !p.in_use {
                let base = uses.get(first)?;
                let mut m = base.clone();
                m.extend(rest.iter().cloned());
                return Some((f.crate_root.clone(), m));
            } else {
                return None;
            }
        }
    };
    abs.extend(rest.iter().cloned());
    Some((f.crate_root.clone(), abs))
}

/// Checks a tree given as (path relative to `src/`, source text). Returns the imports and the
/// violations found, each a readable line.
fn check(files: &[(String, String)]) -> (Vec<Import>, Vec<String>) {
    let mut infos: BTreeMap<String, FileInfo> = BTreeMap::new();
    for (name, text) in files {
        let (paths, declared) = paths_of(&strip(text));
        infos.insert(
            name.clone(),
            FileInfo {
                crate_root: crate_root(name).to_string(),
                module: module_of(name),
                declared,
                paths,
            },
        );
    }
    // (crate root, module path) -> file
    let mut by_module: BTreeMap<(String, Vec<String>), String> = BTreeMap::new();
    for (name, f) in &infos {
        by_module.insert((f.crate_root.clone(), f.module.clone()), name.clone());
    }
    // Absolute `use` paths per file, keyed by the name they bind (for relative code paths).
    let mut use_names: BTreeMap<String, BTreeMap<String, Vec<String>>> = BTreeMap::new();
    let mut reexports: BTreeMap<String, BTreeMap<String, (String, Vec<String>)>> = BTreeMap::new();
    for (name, f) in &infos {
        let empty = BTreeMap::new();
        for p in f.paths.iter().filter(|p| p.in_use && p.scope.is_empty()) {
            if let Some((root, mut abs)) = absolute(f, p, &empty) {
                if abs.last().map(String::as_str) == Some("self") {
                    abs.pop();
                }
                if root == f.crate_root {
                    if let Some(last) = abs.last() {
                        use_names
                            .entry(name.clone())
                            .or_default()
                            .insert(last.clone(), abs.clone());
                    }
                }
                if p.is_pub_use {
                    if let Some(last) = p.segs.last() {
                        reexports
                            .entry(name.clone())
                            .or_default()
                            .insert(last.clone(), (root, abs));
                    }
                }
            }
        }
    }
    let resolve = |root: &str, segs: &[String]| -> Option<String> {
        let mut root = root.to_string();
        let mut segs = segs.to_vec();
        let mut last = None;
        for _ in 0..8 {
            let mut hit = None;
            for n in (0..=segs.len()).rev() {
                if let Some(file) = by_module.get(&(root.clone(), segs[..n].to_vec())) {
                    hit = Some((n, file.clone()));
                    break;
                }
            }
            let Some((n, file)) = hit else { return last };
            last = Some(file.clone());
            // Follow a re-exported item to where it is defined.
            match segs.get(n).and_then(|item| reexports.get(&file)?.get(item)) {
                Some((r, target)) if n < segs.len() => {
                    let mut next = target.clone();
                    next.extend(segs[n + 1..].iter().cloned());
                    if (r.clone(), next.clone()) == (root.clone(), segs.clone()) {
                        return Some(file);
                    }
                    root = r.clone();
                    segs = next;
                }
                _ => return Some(file),
            }
        }
        last
    };
    let mut imports = Vec::new();
    let empty = BTreeMap::new();
    for (name, f) in &infos {
        let uses = use_names.get(name).unwrap_or(&empty);
        for p in &f.paths {
            let Some((root, abs)) = absolute(f, p, uses) else {
                continue;
            };
            let Some(to) = resolve(&root, &abs) else {
                continue;
            };
            // The crate roots only declare modules; a path to one is no dependency.
            if to == *name || to == crate_root(&to) {
                continue;
            }
            if imports
                .iter()
                .any(|i: &Import| i.from == *name && i.line == p.line && i.to == to)
            {
                continue;
            }
            imports.push(Import {
                from: name.clone(),
                line: p.line,
                to,
                path: p.segs.join("::"),
            });
        }
    }
    let mut bad = Vec::new();
    for (name, _) in files {
        if layer(name).is_none() {
            bad.push(format!("{name}: in no layer (add its folder to LAYERS)"));
        }
    }
    for i in &imports {
        let (Some(a), Some(b)) = (layer(&i.from), layer(&i.to)) else {
            continue;
        };
        if !(a.0 == b.0 || b.1 < a.1) {
            bad.push(format!(
                "upward import: src/{}:{} ({}, layer {} rank {}) uses `{}` in src/{} (layer {} rank {})",
                i.from, i.line, i.from, a.0, a.1, i.path, i.to, b.0, b.1
            ));
        }
    }
    for cycle in cycles(&imports) {
        let members: BTreeSet<&String> = cycle.iter().collect();
        let edges: Vec<String> = imports
            .iter()
            .filter(|i| members.contains(&i.from) && members.contains(&i.to))
            .map(|i| format!("src/{}:{} -> src/{} (`{}`)", i.from, i.line, i.to, i.path))
            .collect();
        bad.push(format!(
            "circle between files {:?}:\n    {}",
            cycle,
            edges.join("\n    ")
        ));
    }
    (imports, bad)
}

fn layer(file: &str) -> Option<(&'static str, u32)> {
    LAYERS
        .iter()
        .find(|(_, _, prefixes)| {
            prefixes
                .iter()
                .any(|p| file == *p || (p.ends_with('/') && file.starts_with(p)))
        })
        .map(|(n, r, _)| (*n, *r))
}

/// The strongly connected components with more than one file (Tarjan).
fn cycles(imports: &[Import]) -> Vec<Vec<String>> {
    let mut adj: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for i in imports {
        adj.entry(&i.from).or_default().insert(&i.to);
        adj.entry(&i.to).or_default();
    }
    struct T<'a> {
        adj: &'a BTreeMap<&'a str, BTreeSet<&'a str>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        t.on.insert(v);
        for &w in &t.adj[v] {
            if !t.index.contains_key(w) {
                visit(t, w);
                let l = t.low[v].min(t.low[w]);
                t.low.insert(v, l);
            } else if t.on.contains(w) {
                let l = t.low[v].min(t.index[w]);
                t.low.insert(v, l);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        adj: &adj,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    let keys: Vec<&str> = adj.keys().copied().collect();
    for v in keys {
        if !t.index.contains_key(v) {
            visit(&mut t, v);
        }
    }
    t.out
}

fn read_tree(dir: &Path, base: &Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            read_tree(&p, base, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let rel = p
                .strip_prefix(base)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            out.push((rel, std::fs::read_to_string(&p).unwrap()));
        }
    }
}

#[test]
fn src_follows_the_layers_and_has_no_circles() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    read_tree(&src, &src, &mut files);
    assert!(
        files.len() > 100,
        "read {} files from {}",
        files.len(),
        src.display()
    );
    let (imports, bad) = check(&files);
    // The parser finds the imports it must: a known one of each kind.
    assert!(imports.len() > 500, "only {} imports found", imports.len());
    assert!(
        bad.is_empty(),
        "{} layering violation(s) (see ARCHITECTURE.md, \"Layers\"):\n{}",
        bad.len(),
        bad.join("\n")
    );
}

fn tree(files: &[(&str, &str)]) -> Vec<(String, String)> {
    files
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect()
}

#[test]
fn an_upward_import_is_reported_with_its_file_and_line() {
    let t = tree(&[
        ("lib.rs", "pub mod lti;\npub mod pilot_node;\n"),
        ("lti/mod.rs", "pub mod poles;\n"),
        (
            "lti/poles.rs",
            "//! Poles.\nuse std::fmt;\n\nfn f() { crate::pilot_node::step::go(); }\n",
        ),
        ("pilot_node/mod.rs", "pub mod step;\n"),
        ("pilot_node/step.rs", "pub fn go() {}\n"),
    ]);
    let (_, bad) = check(&t);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("upward import: src/lti/poles.rs:4"),
        "{}",
        bad[0]
    );
    assert!(bad[0].contains("src/pilot_node/step.rs"), "{}", bad[0]);
}

#[test]
fn imports_between_the_two_nodes_and_between_pilot_and_vehicle_are_refused() {
    let t = tree(&[
        ("puma_node/io.rs", "use crate::pilot_node::io::x;\n"),
        ("pilot_node/io.rs", "pub fn x() {}\n"),
        (
            "vehicle/core.rs",
            "use biopilot::pilot::arm::{Arm, model::{self, Model}};\n",
        ),
        ("pilot/arm/model.rs", ""),
    ]);
    let (_, bad) = check(&t);
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(bad[0].contains("src/puma_node/io.rs:1"));
    assert!(bad[1].contains("src/vehicle/core.rs:1") && bad[1].contains("src/pilot/arm/model.rs"));
}

#[test]
fn a_circle_between_two_files_is_reported_with_both_edges() {
    let t = tree(&[
        ("lti/mod.rs", "pub mod margins;\nmod margin_grid;\n"),
        ("lti/margins.rs", "use super::margin_grid::Grid;\n"),
        (
            "lti/margin_grid.rs",
            "pub struct Grid;\nfn f() -> super::margins::M { todo!() }\n",
        ),
    ]);
    let (_, bad) = check(&t);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].starts_with("circle between files"), "{}", bad[0]);
    assert!(
        bad[0].contains("src/lti/margins.rs:1 -> src/lti/margin_grid.rs"),
        "{}",
        bad[0]
    );
    assert!(
        bad[0].contains("src/lti/margin_grid.rs:2 -> src/lti/margins.rs"),
        "{}",
        bad[0]
    );
}

#[test]
fn a_circle_through_the_cli_binary_crate_is_found() {
    let t = tree(&[
        ("main.rs", "mod cli;\n"),
        ("cli/mod.rs", "pub mod bdft;\npub mod bdft_full;\n"),
        (
            "cli/bdft.rs",
            "use crate::cli::bdft_full::run;\nuse biopilot::lti::StateSpace;\n",
        ),
        (
            "cli/bdft_full.rs",
            "pub fn run() { crate::cli::bdft::x(); }\n",
        ),
        (
            "lti/mod.rs",
            "pub use state_space::StateSpace;\nmod state_space;\n",
        ),
        ("lti/state_space.rs", ""),
    ]);
    let (imports, bad) = check(&t);
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(bad[0].contains("cli/bdft.rs") && bad[0].contains("cli/bdft_full.rs"));
    // `biopilot::lti::StateSpace` is followed through the facade to its file.
    assert!(imports
        .iter()
        .any(|i| i.from == "cli/bdft.rs" && i.to == "lti/state_space.rs"));
}

#[test]
fn comments_strings_tests_and_facades_make_no_false_circle() {
    let t = tree(&[
        (
            "lti/mod.rs",
            "//! Uses `crate::lti::poles::x` in a comment.\npub mod poles;\npub mod state_space;\npub use poles::Pole;\npub use state_space::StateSpace;\n",
        ),
        (
            "lti/poles.rs",
            "use crate::lti::StateSpace;\nconst S: &str = \"crate::lti::state_space\";\nlet c = '\"'; fn f<'a>(x: &'a str) {}\n/* crate::lti::state_space */\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
        ),
        ("lti/state_space.rs", "pub struct StateSpace;\nfn p() -> crate::lti::Pole { todo!() }\n"),
    ]);
    let (imports, bad) = check(&t);
    // poles -> state_space through the facade; state_space -> poles: a real circle.
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("src/lti/poles.rs:1 -> src/lti/state_space.rs"),
        "{}",
        bad[0]
    );
    assert!(
        bad[0].contains("src/lti/state_space.rs:2 -> src/lti/poles.rs"),
        "{}",
        bad[0]
    );
    // No edge from the comment, the string, the char, the block comment or `super::*`.
    assert_eq!(
        imports.iter().filter(|i| i.from == "lti/poles.rs").count(),
        1,
        "{imports:?}"
    );
    // Without state_space's return type there is no circle: the facade is not one.
    let mut t2 = t.clone();
    t2[2].1 = "pub struct StateSpace;\n".to_string();
    assert!(check(&t2).1.is_empty());
}

#[test]
fn a_file_outside_every_layer_is_reported() {
    let (_, bad) = check(&tree(&[("node/app.rs", "")]));
    assert_eq!(
        bad,
        vec!["node/app.rs: in no layer (add its folder to LAYERS)".to_string()]
    );
}
