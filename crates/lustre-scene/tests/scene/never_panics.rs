//! Loading never panics: every built-in example, mangled in many deterministic ways
//! (characters deleted or replaced, numbers swapped for NaN, negatives, huge values and
//! zeros, the file cut short), loads or fails with an error, and never panics.

use std::path::Path;

/// A small deterministic generator (SplitMix64), so failures are reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const REPLACEMENTS: [&str; 12] = [
    "nan", "-1", "0", "1e30", "-inf", "\"x\"", "[]", "[0, 0]", "true", "{}", "99999999", "-0.0",
];

/// Replace the `k`-th number-looking token of `text`.
fn replace_number(text: &str, rng: &mut Rng) -> String {
    let starts: Vec<usize> = text
        .char_indices()
        .filter(|&(i, c)| {
            c.is_ascii_digit() && (i == 0 || !text.as_bytes()[i - 1].is_ascii_alphanumeric())
        })
        .map(|(i, _)| i)
        .collect();
    if starts.is_empty() {
        return text.to_string();
    }
    let start = starts[rng.below(starts.len())];
    let end = text[start..]
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .map_or(text.len(), |n| start + n);
    let with = REPLACEMENTS[rng.below(REPLACEMENTS.len())];
    format!("{}{with}{}", &text[..start], &text[end..])
}

fn mangle(text: &str, rng: &mut Rng) -> String {
    match rng.below(4) {
        0 => replace_number(text, rng),
        1 => {
            // Delete one character (on a char boundary).
            let mut i = rng.below(text.len());
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            let mut s = text.to_string();
            if i < s.len() {
                s.remove(i);
            }
            s
        }
        2 => {
            let mut i = rng.below(text.len());
            while !text.is_char_boundary(i) {
                i -= 1;
            }
            text[..i].to_string()
        }
        _ => {
            // Duplicate a line (often a duplicate key or a second table).
            let lines: Vec<&str> = text.lines().collect();
            let k = rng.below(lines.len());
            let mut out = lines.clone();
            out.insert(k, lines[k]);
            out.join("\n")
        }
    }
}

#[test]
fn mangled_examples_never_panic() {
    let mut rng = Rng(2024);
    for e in lustre_scene::examples() {
        // The benchmark scene is a hundred copies of one object: a few tries are enough.
        let tries = if e.name == "bench_spheres" { 10 } else { 60 };
        for _ in 0..tries {
            let mut text = e.toml.to_string();
            for _ in 0..1 + rng.below(3) {
                text = mangle(&text, &mut rng);
            }
            let result = std::panic::catch_unwind(|| {
                lustre_scene::load_str(&text, "mangled.toml", Path::new("."))
            });
            assert!(result.is_ok(), "panicked on a mangled {}:\n{text}", e.name);
            if let Ok(Err(err)) = result {
                let msg = err.to_string();
                assert!(msg.starts_with("mangled.toml"), "{msg}");
                assert!(!msg.trim().is_empty());
            }
        }
    }
}
