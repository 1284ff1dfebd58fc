//! The shape of the source tree, checked on every test run (docs/development.md, "Layout"):
//!
//! * **No import cycles.** Each file under `src/` is one module; module `m` depends on
//!   module `n` when code in `m` names a path `crate::…` / `super::…` / `self::…` (in a `use`
//!   tree or inline) that resolves to an item of `n` (the longest module prefix of the path).
//!   Paths into a module's own descendants are the parent's business and are not counted
//!   (a `mod.rs` owns its children); paths that end at the crate root (its re-exports) are
//!   not counted either. Comments, doc links, strings and `#[cfg(test)]` modules are skipped.
//!   The library (`src/lib.rs`) and the binary (`src/main.rs` with `src/cli/`) are separate
//!   crates. The dependency graph must have no strongly connected component of two or more
//!   modules.
//! * **No long functions**: no `fn` in `src/` spans more than [`MAX_FN_LINES`] lines, from its
//!   signature to its closing brace.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The longest function allowed in `src/`, in lines.
const MAX_FN_LINES: usize = 120;

/// One source file: its crate (`true` for the binary), module path and text.
struct SourceFile {
    binary: bool,
    module: Vec<String>,
    path: PathBuf,
    text: String,
}

fn source_files() -> Vec<SourceFile> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let rel = path.strip_prefix(&root).unwrap().with_extension("");
                let mut module: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                if matches!(
                    module.last().map(String::as_str),
                    Some("mod" | "lib" | "main")
                ) {
                    module.pop();
                }
                let binary = rel.starts_with("cli") || rel == Path::new("main");
                let text = std::fs::read_to_string(&path).unwrap();
                files.push(SourceFile {
                    binary,
                    module,
                    path,
                    text,
                });
            }
        }
    }
    files.sort_by(|a, b| a.path.cmp(&b.path));
    files
}

/// `text` with comments, string and char literals blanked (newlines kept, so line numbers
/// stay).
fn strip_comments_and_strings(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let blank = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    while i < c.len() {
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
        } else if c[i] == 'r'
            && matches!(c.get(i + 1), Some('"' | '#'))
            && !ident_char_before(&c, i)
        {
            // raw string r"…" / r#"…"#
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
            let close: Vec<char> = std::iter::once('"')
                .chain(std::iter::repeat_n('#', hashes))
                .collect();
            out.extend(std::iter::repeat_n(' ', j + 1 - i));
            i = j + 1;
            while i < c.len() && !c[i..].starts_with(&close) {
                out.push(blank(c[i]));
                i += 1;
            }
            out.extend(std::iter::repeat_n(' ', close.len()));
            i += close.len();
        } else if c[i] == '"' {
            out.push(' ');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(blank(c[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c[i] == '\'' && is_char_literal(&c, i) {
            let end = c[i + 1..].iter().position(|&x| x == '\'').unwrap() + i + 1;
            let end = if c[i + 1] == '\\' && c[i + 2] == '\'' {
                i + 3
            } else {
                end
            };
            out.extend(std::iter::repeat_n(' ', end + 1 - i));
            i = end + 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn ident_char_before(c: &[char], i: usize) -> bool {
    i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_')
}

/// Whether the `'` at `i` opens a char literal (not a lifetime or a label).
fn is_char_literal(c: &[char], i: usize) -> bool {
    matches!(
        (c.get(i + 1), c.get(i + 2)),
        (Some('\\'), _) | (Some(_), Some('\''))
    )
}

/// `text` without its `#[cfg(test)]` modules (blanked, newlines kept).
fn strip_test_modules(text: &str) -> String {
    let mut out = text.to_string();
    let mut from = 0;
    while let Some(at) = out[from..].find("#[cfg(test)]").map(|p| p + from) {
        let rest = &out[at..];
        let Some(brace) = rest.find(['{', ';']) else {
            break;
        };
        let is_mod = rest[..brace].split_whitespace().any(|w| w == "mod");
        if !is_mod || rest.as_bytes()[brace] == b';' {
            from = at + 1;
            continue;
        }
        let open = at + brace;
        let mut depth = 0;
        let mut end = open;
        for (k, ch) in out[open..].char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        let blanked: String = out[at..end]
            .chars()
            .map(|c| if c == '\n' { '\n' } else { ' ' })
            .collect();
        out.replace_range(at..end, &blanked);
        from = at + blanked.len();
    }
    out
}

/// The tokens of a `use` tree or path: identifiers, `::`, `{`, `}`, `,`, `*`.
fn tokens(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let c: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < c.len() {
        if c[i].is_alphanumeric() || c[i] == '_' {
            let s = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(c[s..i].iter().collect());
        } else if c[i] == ':' && c.get(i + 1) == Some(&':') {
            out.push("::".into());
            i += 2;
        } else if "{},*".contains(c[i]) {
            out.push(c[i].to_string());
            i += 1;
        } else {
            i += 1;
        }
    }
    out
}

/// Every full path of a `use` tree (`a::{b, c::{d, e}}` → `a::b`, `a::c::d`, `a::c::e`).
fn expand_use_tree(
    toks: &[String],
    pos: &mut usize,
    prefix: &[String],
    out: &mut Vec<Vec<String>>,
) {
    let mut path = prefix.to_vec();
    while *pos < toks.len() {
        match toks[*pos].as_str() {
            "::" => *pos += 1,
            "{" => {
                *pos += 1;
                loop {
                    expand_use_tree(toks, pos, &path, out);
                    match toks.get(*pos).map(String::as_str) {
                        Some(",") => *pos += 1,
                        Some("}") => {
                            *pos += 1;
                            return;
                        }
                        _ => return,
                    }
                    if toks.get(*pos).map(String::as_str) == Some("}") {
                        *pos += 1;
                        return;
                    }
                }
            }
            "," | "}" => break,
            "as" => {
                *pos += 2;
            }
            "*" => *pos += 1,
            id => {
                path.push(id.to_string());
                *pos += 1;
            }
        }
    }
    out.push(path);
}

/// The paths a module's code names: its `use` trees expanded, and inline
/// `crate::…`/`super::…`/`self::…` paths.
fn named_paths(code: &str) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    let mut rest = code;
    let mut outside_use = String::new();
    while let Some(at) = find_keyword(rest, "use") {
        outside_use.push_str(&rest[..at]);
        let end = rest[at..].find(';').map_or(rest.len(), |e| at + e);
        let toks = tokens(&rest[at + 3..end]);
        let mut pos = 0;
        let mut tree = Vec::new();
        expand_use_tree(&toks, &mut pos, &[], &mut tree);
        paths.extend(tree);
        rest = &rest[(end + 1).min(rest.len())..];
    }
    outside_use.push_str(rest);
    let toks = tokens(&outside_use);
    let mut i = 0;
    while i < toks.len() {
        let t = toks[i].as_str();
        let starts = matches!(t, "crate" | "super" | "self")
            && toks.get(i + 1).map(String::as_str) == Some("::")
            && (i == 0 || toks[i - 1] != "::");
        if starts {
            let mut path = vec![toks[i].clone()];
            let mut j = i + 1;
            while toks.get(j).map(String::as_str) == Some("::")
                && toks.get(j + 1).is_some_and(|s| s != "{" && s != "*")
            {
                path.push(toks[j + 1].clone());
                j += 2;
            }
            paths.push(path);
            i = j;
        } else {
            i += 1;
        }
    }
    paths
}

/// Byte offset of the next `kw` as a whole word followed by whitespace.
fn find_keyword(text: &str, kw: &str) -> Option<usize> {
    let b = text.as_bytes();
    let mut from = 0;
    while let Some(p) = text[from..].find(kw).map(|p| p + from) {
        let before = p == 0 || !(b[p - 1].is_ascii_alphanumeric() || b[p - 1] == b'_');
        let after = b.get(p + kw.len()).is_some_and(|c| c.is_ascii_whitespace());
        if before && after {
            return Some(p);
        }
        from = p + 1;
    }
    None
}

/// The module (of `modules`) a path named in module `from` resolves to: the longest module
/// prefix of its absolute form; `None` for paths outside the crate (external crates, std).
fn resolve(
    path: &[String],
    from: &[String],
    modules: &BTreeSet<Vec<String>>,
) -> Option<Vec<String>> {
    let mut abs: Vec<String> = match path.first().map(String::as_str) {
        Some("crate") => Vec::new(),
        Some("super") | Some("self") => from.to_vec(),
        _ => return None,
    };
    let mut k = if path[0] == "crate" { 1 } else { 0 };
    while k < path.len() && (path[k] == "super" || path[k] == "self") {
        if path[k] == "super" {
            abs.pop();
        }
        k += 1;
    }
    abs.extend(path[k..].iter().cloned());
    while !abs.is_empty() && !modules.contains(&abs) {
        abs.pop();
    }
    Some(abs)
}

/// The module dependency graph of one crate (`binary` picks it).
fn dependency_graph(
    files: &[SourceFile],
    binary: bool,
) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let files: Vec<&SourceFile> = files.iter().filter(|f| f.binary == binary).collect();
    let modules: BTreeSet<Vec<String>> = files.iter().map(|f| f.module.clone()).collect();
    let mut graph = BTreeMap::new();
    for f in files {
        let code = strip_test_modules(&strip_comments_and_strings(&f.text));
        let deps: BTreeSet<Vec<String>> = named_paths(&code)
            .iter()
            .filter_map(|p| resolve(p, &f.module, &modules))
            .filter(|t| !t.is_empty() && !t.starts_with(&f.module))
            .collect();
        graph.insert(f.module.clone(), deps);
    }
    graph
}

/// The strongly connected components of two or more modules (Tarjan).
fn cycles(graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>) -> Vec<Vec<Vec<String>>> {
    struct Tarjan<'a> {
        graph: &'a BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        index: BTreeMap<&'a Vec<String>, usize>,
        low: BTreeMap<&'a Vec<String>, usize>,
        stack: Vec<&'a Vec<String>>,
        on_stack: BTreeSet<&'a Vec<String>>,
        found: Vec<Vec<Vec<String>>>,
    }
    impl<'a> Tarjan<'a> {
        fn visit(&mut self, v: &'a Vec<String>) {
            let n = self.index.len();
            self.index.insert(v, n);
            self.low.insert(v, n);
            self.stack.push(v);
            self.on_stack.insert(v);
            for w in &self.graph[v] {
                if !self.index.contains_key(w) {
                    self.visit(w);
                    let lw = self.low[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(lw);
                } else if self.on_stack.contains(w) {
                    let iw = self.index[w];
                    let lv = self.low.get_mut(v).unwrap();
                    *lv = (*lv).min(iw);
                }
            }
            if self.low[v] == self.index[v] {
                let mut component = Vec::new();
                loop {
                    let w = self.stack.pop().unwrap();
                    self.on_stack.remove(w);
                    component.push(w.clone());
                    if w == v {
                        break;
                    }
                }
                if component.len() > 1 {
                    component.sort();
                    self.found.push(component);
                }
            }
        }
    }
    let mut t = Tarjan {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in graph.keys() {
        if !t.index.contains_key(v) {
            t.visit(v);
        }
    }
    t.found
}

fn describe(
    component: &[Vec<String>],
    graph: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
) -> String {
    let name = |m: &Vec<String>| m.join("::");
    component
        .iter()
        .map(|m| {
            let inside: Vec<String> = graph[m]
                .iter()
                .filter(|t| component.contains(t))
                .map(name)
                .collect();
            format!("  {} -> {}", name(m), inside.join(", "))
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn the_module_graph_has_no_cycles() {
    let files = source_files();
    let mut report = Vec::new();
    for binary in [false, true] {
        let graph = dependency_graph(&files, binary);
        for c in cycles(&graph) {
            report.push(describe(&c, &graph));
        }
    }
    assert!(report.is_empty(), "import cycles:\n{}", report.join("\n\n"));
}

/// Every `fn` of `code` (comments and strings blanked) with its first line and length.
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = code.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        // `fn name` (a function pointer type `fn(…)` has no name)
        let Some(fn_at) = find_keyword(line, "fn") else {
            continue;
        };
        let Some(name) = tokens(&line[fn_at + 2..]).into_iter().next() else {
            continue;
        };
        // the body opens at the first `{` at depth zero before a `;` (a declaration)
        let (mut depth, mut paren, mut opened) = (0i32, 0i32, false);
        let mut end = None;
        'scan: for (j, l) in lines.iter().enumerate().skip(i) {
            let from = if j == i { fn_at } else { 0 };
            for ch in l[from..].chars() {
                match ch {
                    '(' | '[' => paren += 1,
                    ')' | ']' => paren -= 1,
                    ';' if !opened && paren == 0 => break 'scan,
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => {
                        depth -= 1;
                        if opened && depth == 0 {
                            end = Some(j);
                            break 'scan;
                        }
                    }
                    _ => {}
                }
            }
        }
        if let Some(end) = end {
            out.push((name.clone(), i + 1, end - i + 1));
        }
    }
    out
}

#[test]
fn no_function_in_src_is_longer_than_the_limit() {
    let mut long = Vec::new();
    for f in source_files() {
        let code = strip_comments_and_strings(&f.text);
        for (name, line, len) in functions(&code) {
            if len > MAX_FN_LINES {
                long.push(format!(
                    "  {}:{line} {name}: {len} lines",
                    relative(&f.path)
                ));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions longer than {MAX_FN_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_checks_see_a_cycle_and_a_long_function() {
    // the checkers themselves, on made-up input: a two-module cycle is found, a clean pair
    // and a parent's use of its child are not; a long body is measured
    let modules: BTreeSet<Vec<String>> = [vec![], vec!["a".into()], vec!["b".into()]]
        .into_iter()
        .collect();
    let paths = named_paths("use crate::{b::Item, c};\nfn f() { super::a::g(); }");
    let deps: Vec<_> = paths
        .iter()
        .filter_map(|p| resolve(p, &["a".to_string()], &modules))
        .collect();
    assert!(deps.contains(&vec!["b".to_string()]));
    let mut graph = BTreeMap::new();
    graph.insert(vec!["a".to_string()], [vec!["b".to_string()]].into());
    graph.insert(vec!["b".to_string()], [vec!["a".to_string()]].into());
    assert_eq!(cycles(&graph).len(), 1);
    graph.insert(vec!["b".to_string()], BTreeSet::new());
    assert!(cycles(&graph).is_empty());
    let body = format!(
        "fn long() {{\n{}}}\nfn short() {{}}\n",
        "    let x = 1;\n".repeat(130)
    );
    let fns = functions(&body);
    assert_eq!(fns[0].0, "long");
    assert_eq!(fns[0].2, 132);
    assert_eq!(fns[1].2, 1);
    let stripped = strip_comments_and_strings("// crate::a::x\nlet s = \"crate::b\"; 'c';");
    assert!(!stripped.contains("crate"));
    assert_eq!(stripped.lines().count(), 2);
}

/// `path` relative to the crate root.
fn relative(path: &Path) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    path.strip_prefix(root)
        .unwrap_or(path)
        .display()
        .to_string()
}
