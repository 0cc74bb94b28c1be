//! Structure-aware mutations of text inputs: byte edits, line edits and token edits that replace
//! numbers, units and names with the values that break parsers (extremes, non-finite, empty,
//! signs, separators, encodings).

use rand::{Rng, RngExt};

/// Values a hostile user types where a number belongs.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e999",
    "18446744073709551616",
    "-9223372036854775809",
    "0x10",
    "1_000",
    "1,5",
    "0,001",
    "1e",
    ".",
    "-",
    "+",
    "1e13",
    "1e-13",
    "3e15",
    "4.9e-324",
    "\"\"",
    "\"1 kN/m\"",
    "\"-5 kg\"",
    "\"1e308 kN/m\"",
    "\"80 km/h\"",
    "\"nan kg\"",
    "[]",
    "{}",
    "true",
];

/// Units a hostile user types after a number.
const UNITS: &[&str] = &[
    "kg", "N/m", "kN/m", "lbf/in", "N s/m", "N*s/m", "km/h", "m", "mm", "Hz", "rad", "deg",
    "kg m^2", "kg*m²", "g", "m/s2", "", " ", "kN/mm", "furlong", "N/m/m", "1/m",
];

/// Fragments that break line structure or encodings.
const FRAGMENTS: &[&str] = &[
    "\n", "\r", "\r\n", "\t", "\u{feff}", "\0", "\u{fffd}", "#", "=", "[", "]", "[[", "]]", "\"",
    "'", ",", ";", ".", "..", ":", "+", "é", "\u{202e}", "\\", "{", "}",
];

/// Apply 1–4 random mutations to `seed`.
pub fn mutate(seed: &[u8], rng: &mut impl Rng) -> Vec<u8> {
    let mut v = seed.to_vec();
    let n = rng.random_range(1..=4);
    for _ in 0..n {
        match rng.random_range(0..10) {
            0 => flip_byte(&mut v, rng),
            1 => delete_range(&mut v, rng),
            2 => insert(&mut v, pick(FRAGMENTS, rng).as_bytes(), rng),
            3 | 4 => replace_number(&mut v, rng),
            5 => replace_unit(&mut v, rng),
            6 => duplicate_line(&mut v, rng),
            7 => swap_lines(&mut v, rng),
            8 => truncate(&mut v, rng),
            _ => copy_range(&mut v, rng),
        }
    }
    v
}

fn pick<'a>(list: &[&'a str], rng: &mut impl Rng) -> &'a str {
    list[rng.random_range(0..list.len())]
}

fn flip_byte(v: &mut [u8], rng: &mut impl Rng) {
    if !v.is_empty() {
        let i = rng.random_range(0..v.len());
        v[i] ^= 1 << rng.random_range(0..8);
    }
}

fn delete_range(v: &mut Vec<u8>, rng: &mut impl Rng) {
    if !v.is_empty() {
        let a = rng.random_range(0..v.len());
        let b = (a + rng.random_range(1..=16)).min(v.len());
        v.drain(a..b);
    }
}

fn insert(v: &mut Vec<u8>, what: &[u8], rng: &mut impl Rng) {
    let i = rng.random_range(0..=v.len());
    v.splice(i..i, what.iter().copied());
}

fn truncate(v: &mut Vec<u8>, rng: &mut impl Rng) {
    if !v.is_empty() {
        let i = rng.random_range(0..v.len());
        v.truncate(i);
    }
}

fn copy_range(v: &mut Vec<u8>, rng: &mut impl Rng) {
    if v.len() > 2 {
        let a = rng.random_range(0..v.len());
        let b = (a + rng.random_range(1..=64)).min(v.len());
        let chunk = v[a..b].to_vec();
        insert(v, &chunk, rng);
    }
}

/// Byte ranges of the numbers in `v` (digits with an optional sign, point and exponent).
fn number_spans(v: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < v.len() {
        if v[i].is_ascii_digit() {
            let mut a = i;
            if a > 0 && (v[a - 1] == b'-' || v[a - 1] == b'.') {
                a -= 1;
            }
            let mut b = i;
            while b < v.len() && (v[b].is_ascii_digit() || b"._eE+-".contains(&v[b])) {
                b += 1;
            }
            spans.push((a, b));
            i = b;
        } else {
            i += 1;
        }
    }
    spans
}

fn replace_number(v: &mut Vec<u8>, rng: &mut impl Rng) {
    let spans = number_spans(v);
    if spans.is_empty() {
        return insert(v, pick(NUMBERS, rng).as_bytes(), rng);
    }
    let (a, b) = spans[rng.random_range(0..spans.len())];
    v.splice(a..b, pick(NUMBERS, rng).bytes());
}

fn replace_unit(v: &mut Vec<u8>, rng: &mut impl Rng) {
    // A unit follows a number and a space inside a quoted value: `"22 kN/m"`.
    let spans = number_spans(v);
    let quoted: Vec<(usize, usize)> = spans
        .into_iter()
        .filter_map(|(_, b)| {
            if v.get(b) != Some(&b' ') {
                return None;
            }
            let end = v[b..].iter().position(|&c| c == b'"')? + b;
            Some((b + 1, end))
        })
        .collect();
    if quoted.is_empty() {
        return;
    }
    let (a, b) = quoted[rng.random_range(0..quoted.len())];
    v.splice(a..b, pick(UNITS, rng).bytes());
}

fn line_starts(v: &[u8]) -> Vec<usize> {
    std::iter::once(0)
        .chain(
            v.iter()
                .enumerate()
                .filter(|(_, &c)| c == b'\n')
                .map(|(i, _)| i + 1),
        )
        .filter(|&i| i < v.len())
        .collect()
}

fn line_at(v: &[u8], starts: &[usize], k: usize) -> (usize, usize) {
    let a = starts[k];
    let b = starts.get(k + 1).copied().unwrap_or(v.len());
    (a, b)
}

fn duplicate_line(v: &mut Vec<u8>, rng: &mut impl Rng) {
    let starts = line_starts(v);
    if starts.is_empty() {
        return;
    }
    let (a, b) = line_at(v, &starts, rng.random_range(0..starts.len()));
    let line = v[a..b].to_vec();
    let at = starts[rng.random_range(0..starts.len())];
    v.splice(at..at, line);
}

fn swap_lines(v: &mut Vec<u8>, rng: &mut impl Rng) {
    let starts = line_starts(v);
    if starts.len() < 2 {
        return;
    }
    let i = rng.random_range(0..starts.len() - 1);
    let (a, m) = line_at(v, &starts, i);
    let (_, b) = line_at(v, &starts, i + 1);
    let first = v[a..m].to_vec();
    let second = v[m..b].to_vec();
    let mut swapped = second;
    if !swapped.ends_with(b"\n") {
        swapped.push(b'\n');
    }
    swapped.extend(first);
    swapped.truncate(b - a);
    v.splice(a..b, swapped);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn numbers_are_found_with_sign_and_exponent() {
        let s = b"mass = -4.5e2\nk = \"22 kN/m\"";
        let spans = number_spans(s);
        let got: Vec<&str> = spans
            .iter()
            .map(|&(a, b)| std::str::from_utf8(&s[a..b]).unwrap())
            .collect();
        assert_eq!(got, ["-4.5e2", "22"]);
    }

    #[test]
    fn mutations_are_deterministic_by_seed() {
        let seed = b"a = 1\nb = \"2 kg\"\n";
        let mut r1 = rand_chacha(7);
        let mut r2 = rand_chacha(7);
        for _ in 0..100 {
            assert_eq!(mutate(seed, &mut r1), mutate(seed, &mut r2));
        }
    }

    fn rand_chacha(s: u64) -> rand::rngs::ChaCha8Rng {
        rand::rngs::ChaCha8Rng::seed_from_u64(s)
    }
}
