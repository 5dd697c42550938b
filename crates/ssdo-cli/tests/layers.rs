//! The CLI's layers, held by a simple scanner over `crates/ssdo-cli/src` (no GPU, no parser
//! crate): no module import cycle, and no function over [`MAX_FN_LINES`] lines.
//!
//! A module is a file (`main.rs` the crate root, `x.rs` or `x/mod.rs` the module `x`). Every
//! path a module names (`crate::a::b`, `super::c`, `self::d`, a `use` tree, or a bare `x::` where
//! `x` is a submodule it declares) is an edge to the deepest module the path reaches; `mod x;`
//! itself is not. Every edge counts, a parent's to its children and a child's to its parent
//! alike, so a folder's `mod.rs` holds the types its files share and never calls into them; the
//! crate root only dispatches (the shared `Failure`, files and parsers live in their own
//! modules). A function's length runs from its `fn` line to its closing brace; data tables
//! (`const`, `static`) are no functions.
//!
//! Run: `cargo test -p ssdo-cli --test layers` (it prints the longest functions and the edges).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The longest a function may be, in lines.
const MAX_FN_LINES: usize = 120;

/// One source file: its module path (`crate`, `crate::bench`, ...) and its text without
/// comments, strings and character literals (line breaks kept).
struct Source {
    module: String,
    file: PathBuf,
    code: String,
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn sources() -> Vec<Source> {
    let root = src_dir();
    let mut files = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("src is readable") {
            let p = entry.expect("an entry").path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "rs") {
                files.push(p);
            }
        }
    }
    files.sort();
    files
        .into_iter()
        .map(|file| {
            let rel = file.strip_prefix(&root).expect("under src");
            let mut parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            let last = parts.pop().expect("a file name");
            match last.as_str() {
                "main.rs" | "lib.rs" | "mod.rs" => {}
                name => parts.push(name.trim_end_matches(".rs").to_string()),
            }
            let module = std::iter::once("crate".to_string())
                .chain(parts)
                .collect::<Vec<_>>()
                .join("::");
            let text = std::fs::read_to_string(&file).expect("a readable file");
            Source {
                module,
                file,
                code: strip(&text),
            }
        })
        .collect()
}

/// The text with comments, string literals and character literals blanked (line breaks kept,
/// so line numbers hold).
fn strip(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let blank = |out: &mut String, ch: char| out.push(if ch == '\n' { '\n' } else { ' ' });
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    blank(&mut out, c[i]);
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && (next == Some('"') || next == Some('#'))
            && !c[..i]
                .last()
                .is_some_and(|p| p.is_alphanumeric() || *p == '_')
        {
            // A raw string: r"...", r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            j += 1;
            while j < c.len() {
                if c[j] == '"' && (0..hashes).all(|k| c.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                blank(&mut out, c[j]);
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                if let Some(&ch) = c.get(i) {
                    blank(&mut out, ch);
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' {
            // A character literal ('x', '\n', '\u{..}'), or a lifetime ('a).
            if next == Some('\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push_str("' '");
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
                out.push_str("' '");
            } else {
                out.push(c[i]);
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn is_ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

/// Identifier-or-punctuation tokens with their line numbers (`::` is one token).
fn tokens(code: &str) -> Vec<(String, usize)> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if is_ident(ch) {
            let start = i;
            while i < c.len() && is_ident(c[i]) {
                i += 1;
            }
            out.push((c[start..i].iter().collect(), line));
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push(("::".into(), line));
            i += 2;
        } else {
            out.push((ch.to_string(), line));
            i += 1;
        }
    }
    out
}

/// Every function: (module::name, first line, lines).
fn functions(s: &Source) -> Vec<(String, usize, usize)> {
    let t = tokens(&s.code);
    let mut out = Vec::new();
    for k in 0..t.len() {
        if t[k].0 != "fn" || !t.get(k + 1).is_some_and(|n| n.0.chars().all(is_ident)) {
            continue;
        }
        // The body: the first `{` outside parentheses and angle-free brackets, unless a `;`
        // (a declaration without a body) comes first.
        let mut j = k + 2;
        let mut parens = 0i32;
        while j < t.len() {
            match t[j].0.as_str() {
                "(" | "[" => parens += 1,
                ")" | "]" => parens -= 1,
                "{" if parens == 0 => break,
                ";" if parens == 0 => break,
                _ => {}
            }
            j += 1;
        }
        if j >= t.len() || t[j].0 == ";" {
            continue;
        }
        let mut depth = 0;
        let mut end = j;
        while end < t.len() {
            match t[end].0.as_str() {
                "{" => depth += 1,
                "}" => {
                    depth -= 1;
                    if depth == 0 {
                        break;
                    }
                }
                _ => {}
            }
            end += 1;
        }
        let last = t.get(end).map_or(t[j].1, |x| x.1);
        out.push((
            format!("{}::{}", s.module, t[k + 1].0),
            t[k].1,
            last - t[k].1 + 1,
        ));
    }
    out
}

/// The module a path names, starting at `base`: the deepest known module it reaches.
fn resolve(modules: &BTreeSet<String>, base: &str, segments: &[String]) -> Option<String> {
    let mut at = base.to_string();
    let mut best = None;
    for seg in segments {
        at = match seg.as_str() {
            "crate" => "crate".to_string(),
            "self" => at,
            "super" => match at.rfind("::") {
                Some(p) => at[..p].to_string(),
                None => return best,
            },
            name => format!("{at}::{name}"),
        };
        if modules.contains(&at) {
            best = Some(at.clone());
        } else if !matches!(seg.as_str(), "crate" | "self" | "super") {
            break;
        }
    }
    best
}

/// Reads a path (tree) starting at token `k` (`crate`, `super`, `self` or a child module),
/// appending every full path it spells (a `use` tree's braces expanded).
fn paths_at(
    t: &[(String, usize)],
    mut k: usize,
    prefix: Vec<String>,
    out: &mut Vec<Vec<String>>,
) -> usize {
    let mut path = prefix;
    while let Some((tok, _)) = t.get(k) {
        if tok == "{" {
            // A group: comma-separated subtrees.
            k += 1;
            loop {
                match t.get(k).map(|x| x.0.as_str()) {
                    Some("}") => {
                        k += 1;
                        break;
                    }
                    Some(",") => k += 1,
                    Some(_) => k = paths_at(t, k, path.clone(), out),
                    None => break,
                }
            }
            return k;
        }
        if !tok.chars().all(is_ident) {
            break;
        }
        path.push(tok.clone());
        k += 1;
        if t.get(k).is_some_and(|x| x.0 == "::") {
            k += 1;
        } else {
            break;
        }
    }
    out.push(path);
    k
}

/// Every module `s` names, with the line it first does so.
fn edges(s: &Source, modules: &BTreeSet<String>) -> BTreeMap<String, usize> {
    let t = tokens(&s.code);
    let children: BTreeSet<String> = modules
        .iter()
        .filter_map(|m| m.strip_prefix(&format!("{}::", s.module)))
        .filter(|rest| !rest.contains("::"))
        .map(str::to_string)
        .collect();
    let mut out = BTreeMap::new();
    // Inline modules (`mod tests { .. }`): their paths start inside them; their uses are the
    // file's.
    let mut inline: Vec<(String, usize)> = Vec::new();
    let mut depth = 0;
    let mut k = 0;
    while k < t.len() {
        let tok = t[k].0.as_str();
        match tok {
            "{" => depth += 1,
            "}" => {
                depth -= 1;
                inline.retain(|(_, d)| *d <= depth);
            }
            "mod" if t.get(k + 2).is_some_and(|x| x.0 == "{") => {
                inline.push((t[k + 1].0.clone(), depth + 1));
            }
            _ => {}
        }
        let base = std::iter::once(s.module.clone())
            .chain(inline.iter().map(|(n, _)| n.clone()))
            .collect::<Vec<_>>()
            .join("::");
        let prev = k.checked_sub(1).map(|p| t[p].0.as_str());
        // `mod x;` declares, it does not use; `a::crate` cannot happen; `x::y` where x is not
        // at the start of a path is someone else's segment.
        let starts = prev != Some("::") && prev != Some("mod");
        let root = matches!(tok, "crate" | "super" | "self")
            || (children.contains(tok) && t.get(k + 1).is_some_and(|x| x.0 == "::"));
        if starts && root && t.get(k + 1).is_some_and(|x| x.0 == "::") {
            let line = t[k].1;
            let mut found = Vec::new();
            let next = paths_at(&t, k, Vec::new(), &mut found);
            for p in found {
                if let Some(m) = resolve(modules, &base, &p).filter(|m| *m != s.module) {
                    out.entry(m).or_insert(line);
                }
            }
            k = next.max(k + 1);
        } else {
            k += 1;
        }
    }
    out
}

#[test]
fn no_module_cycle() {
    let srcs = sources();
    let modules: BTreeSet<String> = srcs.iter().map(|s| s.module.clone()).collect();
    let graph: BTreeMap<String, BTreeMap<String, usize>> = srcs
        .iter()
        .map(|s| (s.module.clone(), edges(s, &modules)))
        .collect();
    for (m, to) in &graph {
        println!(
            "{m} -> {}",
            to.keys().cloned().collect::<Vec<_>>().join(", ")
        );
    }
    // Depth-first search; a back edge is a cycle.
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeMap<String, usize>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
        cycles: &mut Vec<Vec<String>>,
    ) {
        state.insert(m.to_string(), 1);
        stack.push(m.to_string());
        for next in graph.get(m).into_iter().flat_map(|e| e.keys()) {
            match state.get(next.as_str()).copied().unwrap_or(0) {
                0 => visit(next, graph, state, stack, cycles),
                1 => {
                    let from = stack.iter().position(|s| s == next).expect("on the stack");
                    let mut c = stack[from..].to_vec();
                    c.push(next.clone());
                    cycles.push(c);
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(m.to_string(), 2);
    }
    let mut state = BTreeMap::new();
    let mut cycles = Vec::new();
    for m in graph.keys() {
        if state.get(m.as_str()).copied().unwrap_or(0) == 0 {
            visit(m, &graph, &mut state, &mut Vec::new(), &mut cycles);
        }
    }
    let file_of = |m: &str| {
        srcs.iter()
            .find(|s| s.module == m)
            .map(|s| {
                s.file
                    .strip_prefix(src_dir())
                    .unwrap_or(&s.file)
                    .display()
                    .to_string()
            })
            .unwrap_or_default()
    };
    let described: Vec<String> = cycles
        .iter()
        .map(|c| {
            c.windows(2)
                .map(|w| format!("{} ({}:{})", w[0], file_of(&w[0]), graph[&w[0]][&w[1]]))
                .chain(c.last().cloned())
                .collect::<Vec<_>>()
                .join(" -> ")
        })
        .collect();
    assert!(
        cycles.is_empty(),
        "module cycles in crates/ssdo-cli/src (module (file:line of the first use) -> ...):\n{}",
        described.join("\n")
    );
    println!("{} modules, no cycle", graph.len());
}

#[test]
fn no_function_over_the_limit() {
    let mut all: Vec<(String, usize, usize, PathBuf)> = Vec::new();
    for s in sources() {
        for (name, line, lines) in functions(&s) {
            all.push((name, line, lines, s.file.clone()));
        }
    }
    all.sort_by_key(|f| std::cmp::Reverse(f.2));
    for (name, _, lines, _) in all.iter().take(5) {
        println!("{lines:>4} lines  {name}");
    }
    let over: Vec<String> = all
        .iter()
        .filter(|f| f.2 > MAX_FN_LINES)
        .map(|(name, line, lines, file)| {
            let rel = file.strip_prefix(src_dir()).unwrap_or(file);
            format!("{name} ({}:{line}): {lines} lines", rel.display())
        })
        .collect();
    assert!(
        over.is_empty(),
        "functions over {MAX_FN_LINES} lines in crates/ssdo-cli/src:\n{}",
        over.join("\n")
    );
    println!("{} functions, none over {MAX_FN_LINES} lines", all.len());
}

/// The scanner itself: a cycle and a long function in a made-up crate are found.
#[test]
fn the_scanner_finds_what_it_looks_for() {
    let modules: BTreeSet<String> = ["crate", "crate::a", "crate::b", "crate::b::c"]
        .map(String::from)
        .into();
    let src = |module: &str, text: &str| Source {
        module: module.into(),
        file: PathBuf::from("x.rs"),
        code: strip(text),
    };
    let a = src(
        "crate::a",
        "use crate::{b::{c::X, Y}, Failure};\n// crate::nothing\nfn f() { let s = \"super::b\"; }",
    );
    let e = edges(&a, &modules);
    assert_eq!(
        e.keys().collect::<Vec<_>>(),
        ["crate", "crate::b", "crate::b::c"]
    );
    let c = src(
        "crate::b::c",
        "fn g<'a>(x: &'a str) -> char { super::super::a::f(); '{' }",
    );
    assert_eq!(edges(&c, &modules).keys().collect::<Vec<_>>(), ["crate::a"]);
    let b = src("crate::b", "mod c;\nfn h() {\n c::g();\n}\nfn i();");
    assert_eq!(
        edges(&b, &modules).keys().collect::<Vec<_>>(),
        ["crate::b::c"]
    );
    let t = src(
        "crate::a",
        "fn f() {}\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\nfn g() { super::b::h(); }",
    );
    assert_eq!(edges(&t, &modules).keys().collect::<Vec<_>>(), ["crate::b"]);
    let f = functions(&b);
    assert_eq!(f, [("crate::b::h".to_string(), 2, 3)]);
}
