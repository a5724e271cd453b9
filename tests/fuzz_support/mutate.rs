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
