//! Seeded mutations of real files: byte flips, truncation, inserted / deleted / duplicated byte
//! ranges, 4- and 8-byte fields overwritten with extreme integers, splices of two seeds, and
//! token-level edits of TOML text. Everything is drawn from one ChaCha8 stream, so a seed and an
//! input number give the same input again.
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Integers a hostile or damaged length / count / offset field is likely to hold.
pub const EXTREMES: [u64; 12] =
    [0, 1, 0x7f, 0xff, 0xffff, 0x7fff_ffff, 0x8000_0000, 0xffff_ffff, 1 << 32, 1 << 60, i64::MAX as u64, u64::MAX];

/// Tokens spliced into TOML text by [`mutate_text`].
const TOML_TOKENS: [&str; 30] = [
    "[",
    "]",
    "[[",
    "]]",
    "=",
    "\"",
    "'''",
    "\"\"\"",
    "{",
    "}",
    ",",
    ".",
    "#",
    "\n",
    "0",
    "-1",
    "1e308",
    "-0.0",
    "nan",
    "inf",
    "18446744073709551616",
    "9223372036854775807",
    "true",
    "[]",
    "{}",
    "\"\"",
    "\"\\u0000\"",
    "a.b.c",
    "[[[[[[[[[[[[[[[[",
    "1979-05-27T07:32:00Z",
];

/// A position in `0..n` (0 when `n` is 0).
fn pos(rng: &mut ChaCha8Rng, n: usize) -> usize {
    if n == 0 {
        0
    } else {
        rng.gen_range(0..n)
    }
}

/// One random byte-level mutation of `b` in place (`other` is a second seed for splices).
fn mutate_once(rng: &mut ChaCha8Rng, b: &mut Vec<u8>, other: &[u8]) {
    let len = b.len();
    match rng.gen_range(0..9) {
        0 if len > 0 => {
            for _ in 0..rng.gen_range(1..=8) {
                let i = pos(rng, len);
                b[i] ^= 1 << rng.gen_range(0..8);
            }
        }
        1 if len > 0 => {
            let i = pos(rng, len);
            b[i] = rng.gen();
        }
        2 => b.truncate(pos(rng, len + 1)),
        3 => {
            let at = pos(rng, len + 1);
            let n = rng.gen_range(1..=64);
            let bytes: Vec<u8> = (0..n).map(|_| rng.gen()).collect();
            b.splice(at..at, bytes);
        }
        4 if len > 0 => {
            let at = pos(rng, len);
            let end = (at + rng.gen_range(1..=256)).min(len);
            b.drain(at..end);
        }
        5 if len > 0 => {
            let at = pos(rng, len);
            let end = (at + rng.gen_range(1..=512)).min(len);
            let piece = b[at..end].to_vec();
            let to = pos(rng, len + 1);
            b.splice(to..to, piece);
        }
        6 | 7 if len >= 8 => {
            let v = EXTREMES[rng.gen_range(0..EXTREMES.len())];
            let i = pos(rng, len - 7);
            if rng.gen_bool(0.5) {
                b[i..i + 4].copy_from_slice(&(v as u32).to_le_bytes());
            } else {
                b[i..i + 8].copy_from_slice(&v.to_le_bytes());
            }
        }
        _ if !other.is_empty() => {
            let cut = pos(rng, len + 1);
            let from = pos(rng, other.len());
            b.truncate(cut);
            b.extend_from_slice(&other[from..]);
        }
        _ => b.truncate(pos(rng, len + 1)),
    }
}

/// `seed` with one to four stacked byte-level mutations (splices take from `other`).
pub fn mutate_bytes(rng: &mut ChaCha8Rng, seed: &[u8], other: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    for _ in 0..rng.gen_range(1..=4) {
        mutate_once(rng, &mut b, other);
    }
    b
}

/// Splits TOML text into tokens: runs of word characters, quoted strings, single punctuation
/// characters and runs of white space.
fn tokens(text: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        let mut t = String::from(c);
        if c == '"' {
            for d in chars.by_ref() {
                t.push(d);
                if d == '"' || d == '\n' {
                    break;
                }
            }
        } else if c.is_alphanumeric() || "_-.+".contains(c) {
            while let Some(&d) = chars.peek().filter(|d| d.is_alphanumeric() || "_-.+".contains(**d)) {
                t.push(d);
                chars.next();
            }
        } else if c.is_whitespace() {
            while let Some(&d) = chars.peek().filter(|d| d.is_whitespace()) {
                t.push(d);
                chars.next();
            }
        }
        out.push(t);
    }
    out
}

/// One to four token-level edits of TOML text: delete, duplicate or swap tokens, or put a
/// hostile token (`TOML_TOKENS`, a token of `other`, a very long word) in place of one.
fn mutate_tokens(rng: &mut ChaCha8Rng, text: &str, other: &str) -> String {
    let mut t = tokens(text);
    let theirs = tokens(other);
    for _ in 0..rng.gen_range(1..=4) {
        if t.is_empty() {
            t.push(TOML_TOKENS[rng.gen_range(0..TOML_TOKENS.len())].to_string());
            continue;
        }
        let i = rng.gen_range(0..t.len());
        match rng.gen_range(0..6) {
            0 => {
                t.remove(i);
            }
            1 => {
                let d = t[i].clone();
                t.insert(i, d);
            }
            2 => {
                let j = rng.gen_range(0..t.len());
                t.swap(i, j);
            }
            3 if !theirs.is_empty() => t[i] = theirs[rng.gen_range(0..theirs.len())].clone(),
            4 => t[i] = "x".repeat(rng.gen_range(1..=100_000)),
            _ => t[i] = TOML_TOKENS[rng.gen_range(0..TOML_TOKENS.len())].to_string(),
        }
    }
    t.concat()
}

/// A mutated TOML text: half of the time token-level edits, else byte-level mutations of the
/// UTF-8 bytes (decoded lossily, as the parsers take text).
pub fn mutate_text(rng: &mut ChaCha8Rng, seed: &str, other: &str) -> String {
    if rng.gen_bool(0.5) {
        mutate_tokens(rng, seed, other)
    } else {
        String::from_utf8_lossy(&mutate_bytes(rng, seed.as_bytes(), other.as_bytes())).into_owned()
    }
}

/// Words put in place of (or beside) a command line's arguments by [`mutate_args`]: bad numbers,
/// extremes, NaN and infinities, lists, names of the right kind and of the wrong one, unicode,
/// empty and flag-like words.
const ARG_TOKENS: [&str; 72] = [
    "",
    "0",
    "-0",
    "1",
    "-1",
    "2",
    "nan",
    "NaN",
    "-nan",
    "inf",
    "-inf",
    "infinity",
    "1e308",
    "1e309",
    "-1e309",
    "1e-320",
    "5e-324",
    "0.0",
    "-0.0",
    "3e-4",
    "0x10",
    "1_000",
    "+1",
    " 1",
    "1 ",
    "1.5",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775808",
    "-9223372036854775809",
    "4294967296",
    "99999999999999999999999999999",
    "true",
    "false",
    "none",
    "null",
    "[]",
    "[1,2]",
    "1,2",
    ",",
    "64,,64",
    "64,-1",
    "64,nan",
    "\"x\"",
    "{}",
    "--",
    "-",
    "--=",
    "=",
    "-h",
    "--help",
    "--version",
    "ppo",
    "tdeoc",
    "original",
    "option",
    "f64",
    "linear",
    "miniworld3",
    "日本語",
    "é",
    "\u{202e}",
    "\u{feff}1",
    "１",
    "٣",
    "3e−4",
    "../../x",
    "/dev/null",
    "hopper",
    "fourrooms",
    "sweep",
    "report",
];

/// The words [`mutate_args`] draws from: the flags of the seed's subcommand, every flag of the
/// CLI, and the subcommand names.
pub struct ArgWords {
    /// Long flags (`--steps`, aliases included) of the seed's subcommand.
    pub own: Vec<String>,
    /// Every long flag of every subcommand.
    pub all: Vec<String>,
    /// Every subcommand name.
    pub subcommands: Vec<String>,
}

fn one<'a>(rng: &mut ChaCha8Rng, v: &'a [String], fallback: &'a str) -> &'a str {
    if v.is_empty() {
        fallback
    } else {
        &v[rng.gen_range(0..v.len())]
    }
}

/// A word of the stream: a hostile token, a flag (mostly the seed's subcommand's), or a long
/// repetition.
fn arg_word(rng: &mut ChaCha8Rng, w: &ArgWords) -> Vec<u8> {
    match rng.gen_range(0..10) {
        0..=5 => ARG_TOKENS[rng.gen_range(0..ARG_TOKENS.len())].as_bytes().to_vec(),
        6 | 7 => one(rng, &w.own, "--x").as_bytes().to_vec(),
        8 => one(rng, &w.all, "--x").as_bytes().to_vec(),
        _ => {
            let unit = ["1,", "x", "9", "é", "--a"][rng.gen_range(0..5)];
            unit.repeat(rng.gen_range(1..=20_000)).into_bytes()
        }
    }
}

/// One to three edits of a command line (its words, without the program's name): a word, or the
/// value after a flag, replaced by a hostile one; a flag of the subcommand (now and then of
/// another) inserted with a hostile or a seed's value; words duplicated (repeated flags), deleted,
/// swapped or cut in half (also inside a UTF-8 character: a word that is not UTF-8); byte
/// mutations of one word; `--flag value` joined into `--flag=value`; an unknown flag near a real
/// one; the subcommand replaced; or a splice with `other`.
pub fn mutate_args(rng: &mut ChaCha8Rng, seed: &[Vec<u8>], other: &[Vec<u8>], w: &ArgWords) -> Vec<Vec<u8>> {
    let mut a = seed.to_vec();
    for _ in 0..rng.gen_range(1..=3) {
        let n = a.len();
        let i = pos(rng, n);
        match rng.gen_range(0..20) {
            0..=3 if n > 0 => a[i] = arg_word(rng, w),
            4..=7 => {
                let at = pos(rng, n + 1);
                let flag = if rng.gen_bool(0.9) { one(rng, &w.own, "--x") } else { one(rng, &w.all, "--x") }.as_bytes().to_vec();
                // A bool flag stands alone; the others take a hostile word or a seed's.
                match rng.gen_range(0..3) {
                    0 => a.insert(at, flag),
                    1 if !other.is_empty() => drop(a.splice(at..at, [flag, other[pos(rng, other.len())].clone()])),
                    _ => {
                        let value = arg_word(rng, w);
                        drop(a.splice(at..at, [flag, value]));
                    }
                }
            }
            8 if n > 0 => {
                let end = (i + rng.gen_range(1..=2)).min(n);
                let piece = a[i..end].to_vec();
                let to = pos(rng, n + 1);
                a.splice(to..to, piece);
            }
            9 if n > 0 => {
                a.remove(i);
            }
            10 if n > 1 => {
                let j = pos(rng, n);
                a.swap(i, j);
            }
            11 if n > 0 => {
                let cut = pos(rng, a[i].len() + 1);
                a[i].truncate(cut);
            }
            12 if n > 0 => {
                let o = if other.is_empty() { Vec::new() } else { other[pos(rng, other.len())].clone() };
                a[i] = mutate_bytes(rng, &a[i], &o);
            }
            13 if i + 1 < n && a[i].starts_with(b"--") => {
                let value = a.remove(i + 1);
                a[i].push(b'=');
                a[i].extend_from_slice(&value);
            }
            14 if n > 0 => {
                let mut unknown = a[i].clone();
                let at = pos(rng, unknown.len() + 1);
                unknown.insert(at, [b'z', b'-', b'_', b'0'][rng.gen_range(0..4)]);
                if !unknown.starts_with(b"--") {
                    unknown.splice(0..0, *b"--");
                }
                a.insert(i, unknown);
            }
            15 if n > 0 => a[0] = one(rng, &w.subcommands, "hopper").as_bytes().to_vec(),
            16 if !other.is_empty() => {
                let cut = pos(rng, n + 1);
                let from = pos(rng, other.len());
                a.truncate(cut);
                a.extend_from_slice(&other[from..]);
            }
            _ => {
                // The value of a flag (the word after one), else a new last word.
                let flags: Vec<usize> = (0..n.saturating_sub(1)).filter(|&j| a[j].starts_with(b"--")).collect();
                match flags.len() {
                    0 => a.push(arg_word(rng, w)),
                    k => {
                        let j = flags[rng.gen_range(0..k)] + 1;
                        a[j] = arg_word(rng, w);
                    }
                }
            }
        }
    }
    // An argument vector holds no NUL (the OS cannot pass one); the encoding ends each word with one.
    for word in &mut a {
        for b in word.iter_mut().filter(|b| **b == 0) {
            *b = 1;
        }
    }
    a
}
