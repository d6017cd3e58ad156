//! Every fenced block tagged `sh`, `bash` or `shell` in the repository's Markdown files is valid
//! shell as written: `bash -n` parses it. Command synopses (`[--opt X]`, `a|b`) belong in
//! `text` blocks or tables; a shell block holds only commands that really run.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The shell languages a fenced block's info string may name.
const SHELL_TAGS: [&str; 3] = ["sh", "bash", "shell"];

/// Directories that hold no documentation of the repository: build output, git's own data,
/// and hidden directories (virtual environments, caches).
fn skipped(directory: &Path) -> bool {
    let name = directory
        .file_name()
        .and_then(|name| name.to_str())
        .unwrap_or("");
    name == "target" || name == "node_modules" || name.starts_with('.')
}

fn markdown_files(directory: &Path, found: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(directory)
        .unwrap_or_else(|error| panic!("cannot read {}: {error}", directory.display()));
    for entry in entries {
        let path = entry.expect("directory entry").path();
        if path.is_dir() {
            if !skipped(&path) {
                markdown_files(&path, found);
            }
        } else if path.extension().is_some_and(|extension| extension == "md") {
            found.push(path);
        }
    }
}

/// A fenced code block: the 1-based line of its opening fence, its info string's first word,
/// and its text.
struct Block {
    line: usize,
    language: String,
    text: String,
}

/// The fenced blocks of a CommonMark document (backtick or tilde fences of three or more,
/// indented by up to three spaces, or inside a list item by any amount).
fn fenced_blocks(markdown: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    // The open block: its fence character, fence length, indentation, and the block itself.
    let mut open: Option<(char, usize, usize, Block)> = None;
    for (index, line) in markdown.lines().enumerate() {
        let trimmed = line.trim_start();
        let indent = line.len() - trimmed.len();
        let fence = trimmed
            .chars()
            .next()
            .filter(|&c| c == '`' || c == '~')
            .map(|c| (c, trimmed.chars().take_while(|&d| d == c).count()));
        match open.take() {
            None => {
                if let Some((c, length)) = fence.filter(|&(_, length)| length >= 3) {
                    let info = trimmed[length..].trim();
                    let language = info.split_whitespace().next().unwrap_or("");
                    let language = language.trim_start_matches('{').trim_end_matches('}');
                    let block = Block {
                        line: index + 1,
                        language: language.to_ascii_lowercase(),
                        text: String::new(),
                    };
                    open = Some((c, length, indent, block));
                }
            }
            Some((c, length, fence_indent, mut block)) => {
                let closes = fence
                    .is_some_and(|(d, n)| d == c && n >= length && trimmed[n..].trim().is_empty());
                if closes {
                    blocks.push(block);
                } else {
                    // Content lines lose at most the fence's own indentation.
                    let strip = indent.min(fence_indent);
                    block.text.push_str(&line[strip..]);
                    block.text.push('\n');
                    open = Some((c, length, fence_indent, block));
                }
            }
        }
    }
    // An unclosed block runs to the end of the document.
    if let Some((_, _, _, block)) = open {
        blocks.push(block);
    }
    blocks
}

/// `bash -n` on the text: `None` when it parses, else bash's message.
fn bash_syntax_error(text: &str) -> Option<String> {
    use std::io::Write;
    let mut child = Command::new("bash")
        .arg("-n")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("this test runs `bash -n`: bash must be on PATH");
    child
        .stdin
        .take()
        .expect("bash's stdin")
        .write_all(text.as_bytes())
        .expect("write the block to bash");
    let output = child.wait_with_output().expect("bash -n finishes");
    (!output.status.success()).then(|| String::from_utf8_lossy(&output.stderr).trim().to_owned())
}

#[test]
fn every_shell_block_in_the_markdown_files_parses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the workspace root");
    let mut files = Vec::new();
    markdown_files(root, &mut files);
    files.sort();
    assert!(
        files.iter().any(|file| file == &root.join("README.md")),
        "the walk from {} found no README.md",
        root.display()
    );

    let mut checked = 0;
    let mut failures = Vec::new();
    for file in &files {
        let markdown = std::fs::read_to_string(file)
            .unwrap_or_else(|error| panic!("cannot read {}: {error}", file.display()));
        let relative = file.strip_prefix(root).unwrap_or(file).display();
        for block in fenced_blocks(&markdown) {
            if !SHELL_TAGS.contains(&block.language.as_str()) {
                continue;
            }
            checked += 1;
            if let Some(message) = bash_syntax_error(&block.text) {
                failures.push(format!(
                    "{relative}:{}: the ```{} block does not parse with `bash -n` \
                     (bash's line numbers count from the line after the fence):\n{message}",
                    block.line, block.language
                ));
            }
        }
    }
    assert!(
        checked > 0,
        "no shell block found in {} Markdown files",
        files.len()
    );
    assert!(failures.is_empty(), "\n{}", failures.join("\n\n"));
}

#[test]
fn the_block_reader_finds_fences_and_their_first_lines() {
    let markdown = "text\n\n```sh\necho a\n```\n\n- item\n\n  ~~~bash\n  echo b\n  ~~~\n\
                    ````text\n```sh\nnot a block\n```\n````\n```\nplain\n```\n";
    let blocks = fenced_blocks(markdown);
    let summary: Vec<_> = blocks
        .iter()
        .map(|block| (block.line, block.language.as_str(), block.text.as_str()))
        .collect();
    assert_eq!(
        summary,
        [
            (3, "sh", "echo a\n"),
            (9, "bash", "echo b\n"),
            (12, "text", "```sh\nnot a block\n```\n"),
            (17, "", "plain\n"),
        ]
    );
    assert_eq!(bash_syntax_error("echo a\n"), None);
    assert!(bash_syntax_error("flexarm modes [--json] | [--plot DIR\nif then\n").is_some());
}

#[test]
fn the_readme_rust_example_is_the_compiled_example() {
    // `cargo test` builds `validate/examples/readme.rs`; the README shows its lines from the
    // first `use` to the end, so the README's example compiles against today's API.
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    let rust: Vec<_> = fenced_blocks(&readme)
        .into_iter()
        .filter(|block| block.language == "rust")
        .collect();
    assert_eq!(rust.len(), 1, "the README has one Rust example");
    let example = std::fs::read_to_string(root.join("validate/examples/readme.rs"))
        .expect("validate/examples/readme.rs");
    let start = example.find("\nuse ").expect("the example's first `use`") + 1;
    assert_eq!(
        rust[0].text,
        &example[start..],
        "README.md:{}: the Rust example differs from validate/examples/readme.rs",
        rust[0].line
    );
}
