//! The fast path of the recording reader: plain numeric lines (`-0.0828,0.0257,0.1262`) read
//! straight from the bytes, every number correctly rounded (the bits of `str::parse`).
//!
//! - **Scalar** ([`fast_next`]): `[-]digits[.digits]` of at most 19 digits by eight-digit groups
//!   and one exact division (Clinger's case), anything else by `fast-float2`.
//! - **AVX2** ([`simd`]), for the rows where every number is `[-]digits[.digits]` of at most 15
//!   bytes after the sign (a logger's columns): first the separators of 8 KiB of text are
//!   indexed 64 bytes at a time, so that the numbers no longer wait on each other's ends; then
//!   each number's digits are gathered by one shuffle and summed by three multiply-adds into its
//!   integer mantissa `m < 10¹⁵`; last, the block's values are `m / ±10^k`, four divisions at a
//!   time (exact inputs, one correctly rounded division: the same bits as the scalar path).
//!   A row it does not take goes to the scalar loop, which decides as before.
//! - **Row shapes** ([`simd::shaped_rows`], tried first): a logger writes few row shapes (which
//!   bytes of a row are signs, points and separators: 8 for three `%.9f` columns of either
//!   sign). A row of at most 64 bytes whose non-digit bytes are those of a shape already seen
//!   (two 32-byte compares, one hash probe, one compare with the shape's template) has its
//!   cells' digits read where the shape says: no separator index, no per-cell checks. A row of
//!   a new shape is checked cell by cell as above and its shape remembered; the first row of
//!   no shape hands over to the AVX2 rows. Same mantissas and divisors, so the same bits.

use super::recording::RowBlock;
use crate::linalg::simd::has_avx2_fma;

/// One number of the fast path: the whole `cell` a finite decimal number (`[+-]digits[.digits]
/// [(e|E)[+-]digits]`, read by [`fast_next`], correctly rounded: the bits of `str::parse`);
/// `None` for anything else. (The reader parses cells in place with [`fast_next`]; this whole-cell
/// form is what its tests check against `str::parse`.)
#[cfg(test)]
fn fast_f64(cell: &[u8]) -> Option<f64> {
    let mut p = 0;
    fast_next(cell, &mut p).filter(|_| p == cell.len())
}

/// Whether a number's text starts (after its sign) with a letter: `inf`, `nan`, which
/// `fast-float2` reads and a recording must not hold.
#[inline]
fn starts_alpha(cell: &[u8]) -> bool {
    let t = match cell.first() {
        Some(b'+' | b'-') => &cell[1..],
        _ => cell,
    };
    t.first().is_some_and(|c| c.is_ascii_alphabetic())
}

/// The next number of a fast-path line at `text[*p..]`, `*p` moved past it: finite, starting
/// with a digit, a sign or a point (never `inf`/`nan`), as [`fast_f64`] reads it. The common
/// shape of a logger's column, `[-]digits.digits` of at most 19 digits, is read here (below);
/// any other (exponents, long mantissas) by `fast-float2`.
#[inline]
fn fast_next(text: &[u8], p: &mut usize) -> Option<f64> {
    let rest = &text[*p..];
    if let Some((v, used)) = plain_decimal(rest) {
        *p += used;
        return Some(v);
    }
    match rest.first() {
        Some(c) if c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.') => {}
        _ => return None,
    }
    let (v, used) = fast_float2::parse_partial::<f64, _>(rest).ok()?;
    if !v.is_finite() || starts_alpha(rest) {
        return None;
    }
    *p += used;
    Some(v)
}

/// Exact powers of ten (every one below 2⁵³·2²² is a double).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Whether the eight bytes of `v` (little-endian) are all ASCII digits.
#[inline]
fn eight_digits(v: u64) -> bool {
    let high = v & 0xF0F0_F0F0_F0F0_F0F0;
    let carry = (v.wrapping_add(0x0606_0606_0606_0606) & 0xF0F0_F0F0_F0F0_F0F0) >> 4;
    (high | carry) == 0x3333_3333_3333_3333
}

/// The value of eight ASCII digits (little-endian, the first digit in the lowest byte): pairs,
/// then quads, then the eight, three multiplications in all.
#[inline]
fn eight_digits_value(v: u64) -> u64 {
    let v = v - 0x3030_3030_3030_3030;
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    let pairs = v & 0x0000_00FF_0000_00FF;
    let quads = (v >> 16) & 0x0000_00FF_0000_00FF;
    (pairs
        .wrapping_mul(100 + (1_000_000 << 32))
        .wrapping_add(quads.wrapping_mul(1 + (10_000 << 32))))
        >> 32
}

/// `[-]digits[.digits]` at the start of `s` with at most 19 digits, a mantissa below 2⁵³ and no
/// exponent following: the value (Clinger's exact case: one correctly rounded division by an
/// exact power of ten, the bits of `str::parse`) and the bytes used; `None` for anything else.
#[inline]
fn plain_decimal(s: &[u8]) -> Option<(f64, usize)> {
    let neg = s.first() == Some(&b'-');
    let mut i = usize::from(neg);
    let (mut m, start) = (0u64, i);
    while let Some(&c) = s.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 || i - start == 19 {
            break;
        }
        m = m * 10 + u64::from(d);
        i += 1;
    }
    let whole = i - start;
    if whole == 0 {
        return None;
    }
    let mut frac = 0;
    if s.get(i) == Some(&b'.') {
        i += 1;
        while whole + frac + 8 <= 19 {
            match s.get(i..i + 8) {
                Some(b) => {
                    let v = u64::from_le_bytes(b.try_into().ok()?);
                    if !eight_digits(v) {
                        break;
                    }
                    m = m * 100_000_000 + eight_digits_value(v);
                    i += 8;
                    frac += 8;
                }
                None => break,
            }
        }
        while let Some(&c) = s.get(i) {
            let d = c.wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            if whole + frac == 19 {
                return None;
            }
            m = m * 10 + u64::from(d);
            i += 1;
            frac += 1;
        }
        if frac == 0 {
            return None;
        }
    }
    if matches!(s.get(i), Some(b'e' | b'E' | b'.' | b'0'..=b'9')) || m >= 1 << 53 {
        return None;
    }
    let v = if frac == 0 {
        m as f64
    } else {
        m as f64 / POW10[frac]
    };
    Some((if neg { -v } else { v }, i))
}

/// The end of a line at `text[p..]`: the position after `\n` (or `\r\n`), or `text.len()` at
/// the end; `None` if anything else follows the last number.
#[inline]
fn line_break(text: &[u8], p: usize) -> Option<usize> {
    match text.get(p) {
        None => Some(p),
        Some(b'\n') => Some(p + 1),
        Some(b'\r') => match text.get(p + 1) {
            None => Some(p + 1),
            Some(b'\n') => Some(p + 2),
            _ => None,
        },
        _ => None,
    }
}

/// A plain numeric line (`1.5,-2e-3,0.25`, an optional `\r`) of exactly `width` finite numbers,
/// appended to `out`; `false` (and `out` unchanged) for any other line.
#[inline]
pub(super) fn fast_row(line: &[u8], width: usize, out: &mut Vec<f64>) -> bool {
    let start = out.len();
    let mut p = 0;
    let ok = fast_cells(line, &mut p, width, out) && line_break(line, p) == Some(line.len());
    if !ok {
        out.truncate(start);
    }
    ok
}

/// `width` comma-separated numbers from `text[*p..]` into `out`, `*p` left after the last one;
/// `false` if the text there is anything else.
#[inline]
fn fast_cells(text: &[u8], p: &mut usize, width: usize, out: &mut Vec<f64>) -> bool {
    for j in 0..width {
        if j > 0 {
            if text.get(*p) != Some(&b',') {
                return false;
            }
            *p += 1;
        }
        match fast_next(text, p) {
            Some(v) => out.push(v),
            None => return false,
        }
    }
    true
}

/// Parse `text` (whole lines, the first being line `first_line`) by the fast path into `out`;
/// `false` at the first line it does not take (`out` then holds a prefix: discard it). With AVX2
/// the plain rows go through [`simd::rows`] and only the others through the scalar loop.
pub(super) fn fast_lines(text: &[u8], first_line: usize, width: usize, out: &mut RowBlock) -> bool {
    if has_avx2_fma() {
        fast_lines_with(text, first_line, width, out, simd_rows)
    } else {
        fast_lines_with(text, first_line, width, out, |_, _, _| (0, 0))
    }
}

/// The rows of `text` that the AVX2 path takes from its start (bytes and rows used).
#[cfg(target_arch = "x86_64")]
fn simd_rows(text: &[u8], width: usize, values: &mut Vec<f64>) -> (usize, usize) {
    thread_local! {
        // The index and cell buffers, allocated once per thread (not per call).
        static SCRATCH: std::cell::RefCell<simd::Scratch> = std::cell::RefCell::new(simd::Scratch::new());
    }
    SCRATCH.with_borrow_mut(|scratch| {
        // The rows of known shapes first, then the rows cell by cell from where they stop.
        // SAFETY: called only when the CPU has AVX2 (`has_avx2_fma`).
        unsafe {
            let (used, taken) = simd::shaped_rows(text, width, values, scratch);
            let (more, also) = simd::rows(&text[used..], width, values, scratch);
            (used + more, taken + also)
        }
    })
}

#[cfg(not(target_arch = "x86_64"))]
fn simd_rows(_: &[u8], _: usize, _: &mut Vec<f64>) -> (usize, usize) {
    (0, 0)
}

/// [`fast_lines`] with `bulk` taking what rows it can before each row of the scalar loop (in one
/// pass over the bytes).
fn fast_lines_with(
    text: &[u8],
    first_line: usize,
    width: usize,
    out: &mut RowBlock,
    bulk: impl Fn(&[u8], usize, &mut Vec<f64>) -> (usize, usize),
) -> bool {
    // Locals, so the position and the vectors' lengths stay in registers.
    let mut values = std::mem::take(&mut out.values);
    let mut lines = std::mem::take(&mut out.lines);
    values.reserve(text.len() / 8);
    let mut p = 0;
    let mut rows = 0;
    let mut ok = true;
    // Where `bulk` is tried next, and how far the scalar loop reads after a row that `bulk` did
    // not take: doubled (256 B … 64 KiB) while `bulk` takes few rows, so that a text of cells it
    // never takes (exponents, long mantissas) costs one index of 8 KiB per 64 KiB, not per row.
    let (mut next_bulk, mut backoff) = (0, 0);
    while p < text.len() {
        if p >= next_bulk {
            let (used, taken) = bulk(&text[p..], width, &mut values);
            p += used;
            rows += taken;
            if p == text.len() {
                break;
            }
            backoff = if taken >= 64 {
                0
            } else {
                (2 * backoff).clamp(256, 1 << 16)
            };
            next_bulk = p + backoff;
        }
        if !fast_cells(text, &mut p, width, &mut values) {
            ok = false;
            break;
        }
        match line_break(text, p) {
            Some(next) => p = next,
            None => {
                ok = false;
                break;
            }
        }
        rows += 1;
    }
    // Every line of the text is a row: the rows' lines follow each other.
    lines.extend(first_line..first_line + rows);
    out.values = values;
    out.lines = lines;
    ok
}

/// The AVX2 rows (see the module's notes). Every function here is compiled with AVX2 and called
/// only when the CPU has it.
#[cfg(target_arch = "x86_64")]
mod simd {
    use std::arch::x86_64::*;
    use std::sync::OnceLock;

    /// Text bytes indexed at a time (a multiple of 64).
    const PIECE: usize = 8192;

    /// The buffers of [`rows`]: the separators of a piece, and its cells' mantissas and scales.
    pub(super) struct Scratch {
        seps: Vec<u32>,
        mantissas: Vec<u64>,
        scales: Vec<f64>,
        /// The row shapes seen (see [`shaped_rows`]), by a hash of their key.
        shapes: Vec<Shape>,
    }

    impl Scratch {
        pub(super) fn new() -> Self {
            Scratch {
                seps: vec![0; PIECE],
                mantissas: vec![0; PIECE],
                scales: vec![0.0; PIECE],
                shapes: vec![Shape::EMPTY; SHAPES],
            }
        }
    }

    /// Row shapes remembered (a power of two).
    const SHAPES: usize = 32;
    /// The most cells of a row that [`shaped_rows`] reads.
    const SHAPE_CELLS: usize = 8;

    /// The shape of a row of at most 64 bytes, its `\n` included, whose cells all are
    /// `[-]digits[.digits]` as [`cell_form`] reads them: which of its bytes are not digits
    /// (`key`: signs, points, separators, `\r`, `\n`, bit `i` for byte `i`) and what they are
    /// (`template`, at those bytes). Any row with the same non-digit bytes at the same places
    /// (and digits at all others) has the same cells: their digits at the same places, the
    /// same shuffles, the same divisors.
    #[derive(Clone, Copy)]
    struct Shape {
        /// Bit `i`: byte `i` of the row is not a digit; 0 for no shape (a row's `\n` is one).
        key: u64,
        template: [u8; 64],
        /// The row's cells (the reader's width when it was seen).
        cells: usize,
        /// Where each cell's digits start (after its sign), from the row's start.
        start: [usize; SHAPE_CELLS],
        /// Each cell's shuffle (a row of [`shuffles`]).
        shuffle: [[u8; 16]; SHAPE_CELLS],
        /// Each cell's divisor `±10^frac`.
        scale: [f64; SHAPE_CELLS],
    }

    impl Shape {
        const EMPTY: Shape = Shape {
            key: 0,
            template: [0; 64],
            cells: 0,
            start: [0; SHAPE_CELLS],
            shuffle: [[0; 16]; SHAPE_CELLS],
            scale: [0.0; SHAPE_CELLS],
        };
    }

    /// The slot of a shape's key in [`Scratch::shapes`].
    #[inline]
    fn slot(key: u64) -> usize {
        (key.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - SHAPES.trailing_zeros())) as usize
    }

    /// The shape of the row `text[r..=end]` (`text[end]` its `\n`, `end - r < 64`) if it holds
    /// `width` cells that [`cell_form`] reads, separated by `,`, the last followed by `\n` or
    /// `\r\n` (as [`rows`] takes them); `None` otherwise.
    #[target_feature(enable = "avx2")]
    fn learn(text: &[u8], r: usize, end: usize, width: usize, key: u64) -> Option<Shape> {
        let mut shape = Shape {
            key,
            cells: width,
            ..Shape::EMPTY
        };
        shape.template.copy_from_slice(text.get(r..r + 64)?);
        let shuffles = shuffles();
        let mut a = r;
        for j in 0..width {
            let last = j + 1 == width;
            let e = a + text[a..=end]
                .iter()
                .position(|&c| c == b',' || c == b'\n')?;
            if (text[e] == b'\n') != last {
                return None;
            }
            let stop = if last && e > a && text[e - 1] == b'\r' {
                e - 1
            } else {
                e
            };
            let f = cell_form(text, a, stop)?;
            shape.start[j] = f.start - r;
            shape.shuffle[j] = shuffles[f.dot][f.len];
            shape.scale[j] = scale(f.frac, f.neg);
            a = e + 1;
        }
        Some(shape)
    }

    /// The byte masks of 64 bytes (two halves) as 64 bits.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mask(lo: __m256i, hi: __m256i) -> u64 {
        u64::from(_mm256_movemask_epi8(lo) as u32)
            | u64::from(_mm256_movemask_epi8(hi) as u32) << 32
    }

    /// The values `m / scale` of the mantissas and divisors of a block of cells, appended to
    /// `values`.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn divide(mantissas: &[u64], scales: &[f64], values: &mut Vec<f64>) {
        // m < 10¹⁵ < 2⁵²: its double is the bits of 2⁵² + m less 2⁵² (exact), then one
        // correctly rounded division by the exact ±10^k.
        values.extend(mantissas.iter().zip(scales).map(|(&m, &scale)| {
            (f64::from_bits(m | 0x4330_0000_0000_0000) - 4_503_599_627_370_496.0) / scale
        }));
    }

    /// Whole rows of `width` cells from the start of `text` by their shapes: each row of at
    /// most 64 bytes is checked against the shape remembered for its non-digit bytes (two
    /// 32-byte compares for the digits, one for the template), and its cells' digits are then
    /// read where the shape says, without finding its separators or checking cell by cell;
    /// a row of a new shape is checked cell by cell ([`learn`]) and its shape remembered. The
    /// bytes and rows taken, up to the first row of no such shape, longer than 63 bytes, or
    /// within the last 80 bytes. Every row taken is a row [`rows`] takes, to the same bits.
    #[target_feature(enable = "avx2")]
    pub(super) fn shaped_rows(
        text: &[u8],
        width: usize,
        values: &mut Vec<f64>,
        scratch: &mut Scratch,
    ) -> (usize, usize) {
        if width == 0 || width > SHAPE_CELLS {
            return (0, 0);
        }
        let Scratch {
            mantissas,
            scales,
            shapes,
            ..
        } = scratch;
        let zero = _mm256_set1_epi8(b'0' as i8);
        let nine = _mm256_set1_epi8(9);
        let newline = _mm256_set1_epi8(b'\n' as i8);
        let (mut r, mut rows, mut k) = (0, 0, 0);
        // 64 bytes of the row and 16 after (a cell's read) within the text.
        while r + 80 <= text.len() {
            if k + SHAPE_CELLS > mantissas.len().min(scales.len()) {
                divide(&mantissas[..k], &scales[..k], values);
                k = 0;
            }
            let w = &text[r..r + 64];
            // SAFETY: `w` holds the 64 bytes read.
            let (lo, hi) = unsafe {
                (
                    _mm256_loadu_si256(w.as_ptr().cast()),
                    _mm256_loadu_si256(w.as_ptr().add(32).cast()),
                )
            };
            let (dl, dh) = (_mm256_sub_epi8(lo, zero), _mm256_sub_epi8(hi, zero));
            let digits = mask(
                _mm256_cmpeq_epi8(_mm256_min_epu8(dl, nine), dl),
                _mm256_cmpeq_epi8(_mm256_min_epu8(dh, nine), dh),
            );
            let ends = mask(
                _mm256_cmpeq_epi8(lo, newline),
                _mm256_cmpeq_epi8(hi, newline),
            );
            if ends == 0 {
                break;
            }
            let end = ends.trailing_zeros() as usize;
            let key = !digits & (u64::MAX >> (63 - end));
            let at = slot(key);
            let shape = &shapes[at];
            let known = shape.key == key && shape.cells == width && {
                // SAFETY: a template is 64 bytes.
                let (tl, th) = unsafe {
                    (
                        _mm256_loadu_si256(shape.template.as_ptr().cast()),
                        _mm256_loadu_si256(shape.template.as_ptr().add(32).cast()),
                    )
                };
                let same = mask(_mm256_cmpeq_epi8(lo, tl), _mm256_cmpeq_epi8(hi, th));
                same & key == key
            };
            if !known {
                match learn(text, r, r + end, width, key) {
                    Some(s) => shapes[at] = s,
                    None => break,
                }
            }
            let shape = &shapes[at];
            // Two cells at a time, one in each half of a 32-byte register (the same operations
            // as `mantissa`, lane by lane), then the odd one out.
            let mut j = 0;
            while j + 2 <= width {
                // SAFETY: a cell's digits start within the row's 64 bytes, and 16 bytes from
                // there are within the text (`r + 80 <= text.len()`); the shuffles of cells `j`
                // and `j + 1 < SHAPE_CELLS` are 32 consecutive bytes; `k + j + 1 < k +
                // SHAPE_CELLS <= mantissas.len(), scales.len()` (the flush above).
                unsafe {
                    let v = _mm256_loadu2_m128i(
                        w.as_ptr().add(shape.start[j + 1]).cast(),
                        w.as_ptr().add(shape.start[j]).cast(),
                    );
                    let shuffle = _mm256_loadu_si256(shape.shuffle[j].as_ptr().cast());
                    let (a, b) = mantissa_pair(_mm256_sub_epi8(v, zero), shuffle);
                    *mantissas.get_unchecked_mut(k + j) = a;
                    *mantissas.get_unchecked_mut(k + j + 1) = b;
                    *scales.get_unchecked_mut(k + j) = shape.scale[j];
                    *scales.get_unchecked_mut(k + j + 1) = shape.scale[j + 1];
                }
                j += 2;
            }
            if j < width {
                // SAFETY: as above, one cell.
                unsafe {
                    let v = _mm_loadu_si128(w.as_ptr().add(shape.start[j]).cast());
                    let d = _mm_sub_epi8(v, _mm_set1_epi8(b'0' as i8));
                    let shuffle = _mm_loadu_si128(shape.shuffle[j].as_ptr().cast());
                    *mantissas.get_unchecked_mut(k + j) = mantissa(d, shuffle);
                    *scales.get_unchecked_mut(k + j) = shape.scale[j];
                }
            }
            k += width;
            r += end + 1;
            rows += 1;
        }
        divide(&mantissas[..k], &scales[..k], values);
        (r, rows)
    }

    /// The shuffle that right-aligns a number's digits in 16 bytes, zeros before, by
    /// `[dot position, or 16 for none][length]`.
    type Shuffles = [[[u8; 16]; 16]; 17];

    fn shuffles() -> &'static Shuffles {
        static S: OnceLock<Shuffles> = OnceLock::new();
        S.get_or_init(|| {
            let mut s = [[[0x80u8; 16]; 16]; 17];
            for (dot, by_len) in s.iter_mut().enumerate() {
                for (len, shuffle) in by_len.iter_mut().enumerate() {
                    let digits: Vec<u8> =
                        (0..len as u8).filter(|&i| usize::from(i) != dot).collect();
                    shuffle[16 - digits.len()..].copy_from_slice(&digits);
                }
            }
            s
        })
    }

    /// The separators (`,`, `\n`) of `text[from..to]` (`to - from` a multiple of 64) as
    /// positions into `seps`, in order; their count.
    #[target_feature(enable = "avx2")]
    fn index(text: &[u8], from: usize, to: usize, seps: &mut [u32]) -> usize {
        let comma = _mm256_set1_epi8(b',' as i8);
        let newline = _mm256_set1_epi8(b'\n' as i8);
        let mut n = 0;
        for q in (from..to).step_by(64) {
            // The text may come straight from the page cache (a mapped file), not from a buffer
            // just filled: fetch ahead of the index (a prefetch faults on no address).
            _mm_prefetch::<_MM_HINT_T0>(text.as_ptr().wrapping_add(q + 1024).cast());
            let w = &text[q..q + 64];
            // SAFETY: `w` holds the 64 bytes read.
            let (a, b) = unsafe {
                (
                    _mm256_loadu_si256(w.as_ptr().cast()),
                    _mm256_loadu_si256(w.as_ptr().add(32).cast()),
                )
            };
            let sa = _mm256_or_si256(_mm256_cmpeq_epi8(a, comma), _mm256_cmpeq_epi8(a, newline));
            let sb = _mm256_or_si256(_mm256_cmpeq_epi8(b, comma), _mm256_cmpeq_epi8(b, newline));
            let mut m = u64::from(_mm256_movemask_epi8(sa) as u32)
                | u64::from(_mm256_movemask_epi8(sb) as u32) << 32;
            while m != 0 {
                seps[n] = (q + m.trailing_zeros() as usize) as u32;
                n += 1;
                m &= m - 1;
            }
        }
        n
    }

    /// The form of the cell `text[a..e]` if it is `[-]digits[.digits]` (a digit on both sides
    /// of a point, at most 15 bytes after the sign; 16 bytes readable after the sign): where its
    /// digits start (after the sign), its point (16 for none), its length after the sign, its
    /// fraction digits and its sign; `None` for any other cell.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn cell_form(text: &[u8], a: usize, e: usize) -> Option<Form> {
        let neg = text[a] == b'-';
        let s = a + usize::from(neg);
        let len = e.checked_sub(s)?;
        if len == 0 || len > 15 {
            return None;
        }
        let w = text.get(s..s + 16)?;
        // SAFETY: `w` holds the 16 bytes read.
        let v = unsafe { _mm_loadu_si128(w.as_ptr().cast()) };
        let d = _mm_sub_epi8(v, _mm_set1_epi8(b'0' as i8));
        let digit = _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_min_epu8(d, _mm_set1_epi8(9)), d)) as u32;
        let point = _mm_movemask_epi8(_mm_cmpeq_epi8(v, _mm_set1_epi8(b'.' as i8))) as u32;
        let all = (1u32 << len) - 1;
        let point = point & all;
        if (digit | point) & all != all || point & point.wrapping_sub(1) != 0 {
            return None;
        }
        let (dot, frac) = match point.trailing_zeros() as usize {
            32 => (16, 0),
            0 => return None,
            k if k + 1 == len => return None,
            k => (k, len - k - 1),
        };
        Some(Form {
            digits: d,
            start: s,
            dot,
            len,
            frac,
            neg,
        })
    }

    /// A cell's form, as [`cell_form`] finds it.
    #[derive(Clone, Copy)]
    struct Form {
        /// The 16 bytes from `start`, less `'0'`.
        digits: __m128i,
        start: usize,
        dot: usize,
        len: usize,
        frac: usize,
        neg: bool,
    }

    /// `±10^frac`, the divisor of a cell's mantissa (the sign of the number).
    #[inline]
    fn scale(frac: usize, neg: bool) -> f64 {
        let p = super::POW10[frac];
        f64::from_bits(p.to_bits() ^ (u64::from(neg) << 63))
    }

    /// The integer mantissa of a cell's digits `d` (16 bytes less `'0'` from its first digit)
    /// by the shuffle `shuffle` (a row of [`shuffles`]): gathered right-aligned, then summed by
    /// three multiply-adds.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mantissa(d: __m128i, shuffle: __m128i) -> u64 {
        let digits = _mm_shuffle_epi8(d, shuffle);
        let pairs = _mm_maddubs_epi16(digits, _mm_set1_epi16(0x010A));
        let fours = _mm_madd_epi16(pairs, _mm_set1_epi32(0x0001_0064));
        let fours = _mm_packus_epi32(fours, fours);
        let eights = _mm_madd_epi16(fours, _mm_set1_epi32(0x0001_2710));
        let x = _mm_cvtsi128_si64(eights) as u64;
        (x & 0xFFFF_FFFF) * 100_000_000 + (x >> 32)
    }

    /// [`mantissa`] of two cells at once, one in each 16-byte half of `d` and `shuffle` (every
    /// operation stays within its half: the same mantissas).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn mantissa_pair(d: __m256i, shuffle: __m256i) -> (u64, u64) {
        let digits = _mm256_shuffle_epi8(d, shuffle);
        let pairs = _mm256_maddubs_epi16(digits, _mm256_set1_epi16(0x010A));
        let fours = _mm256_madd_epi16(pairs, _mm256_set1_epi32(0x0001_0064));
        let fours = _mm256_packus_epi32(fours, fours);
        let eights = _mm256_madd_epi16(fours, _mm256_set1_epi32(0x0001_2710));
        let x = _mm256_extract_epi64::<0>(eights) as u64;
        let y = _mm256_extract_epi64::<2>(eights) as u64;
        (
            (x & 0xFFFF_FFFF) * 100_000_000 + (x >> 32),
            (y & 0xFFFF_FFFF) * 100_000_000 + (y >> 32),
        )
    }

    /// The cell `text[a..e]` as `[-]digits[.digits]` ([`cell_form`]): its integer mantissa and
    /// `±10^k` (the sign of the number); `None` for any other cell.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn cell(text: &[u8], a: usize, e: usize, shuffles: &Shuffles) -> Option<(u64, f64)> {
        let f = cell_form(text, a, e)?;
        // SAFETY: a table row is 16 bytes.
        let shuffle = unsafe { _mm_loadu_si128(shuffles[f.dot][f.len].as_ptr().cast()) };
        Some((mantissa(f.digits, shuffle), scale(f.frac, f.neg)))
    }

    /// Whole rows of `width` cells from the start of `text` that [`cell`] reads, their values
    /// appended to `values`: the bytes and rows taken, up to the first row with any other cell
    /// (or one that ends otherwise than `,` … `,` then `\n` or `\r\n`), or the last 80 bytes.
    #[target_feature(enable = "avx2")]
    pub(super) fn rows(
        text: &[u8],
        width: usize,
        values: &mut Vec<f64>,
        scratch: &mut Scratch,
    ) -> (usize, usize) {
        let shuffles = shuffles();
        let Scratch {
            seps,
            mantissas,
            scales,
            ..
        } = scratch;
        let (mut p, mut rows) = (0, 0);
        loop {
            // Whole 64-byte blocks from `p`, 16 bytes left after them (the last cell's read).
            let to = p + (text.len().saturating_sub(p + 16) / 64 * 64).min(PIECE);
            if to == p {
                break;
            }
            let n = index(text, p, to, seps);
            let (mut a, mut k, mut taken, mut stopped) = (p, 0, 0, false);
            'rows: while k + width <= n {
                let start = a;
                for j in 0..width {
                    let e = seps[k + j] as usize;
                    let last = j + 1 == width;
                    let end = if last && e > a && text[e - 1] == b'\r' {
                        e - 1
                    } else {
                        e
                    };
                    let ok = text[e] == if last { b'\n' } else { b',' };
                    match if ok {
                        cell(text, a, end, shuffles)
                    } else {
                        None
                    } {
                        Some((m, scale)) => {
                            mantissas[k + j] = m;
                            scales[k + j] = scale;
                        }
                        None => {
                            a = start;
                            stopped = true;
                            break 'rows;
                        }
                    }
                    a = e + 1;
                }
                k += width;
                taken += 1;
            }
            divide(&mantissas[..k], &scales[..k], values);
            rows += taken;
            p = a;
            if stopped || taken == 0 {
                break;
            }
        }
        (p, rows)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A xorshift generator of the tests' random texts, from `state` (not zero).
    fn xorshift(mut state: u64) -> impl FnMut() -> u64 {
        move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        }
    }

    /// The rows of `text` (`width` cells each) by the scalar loop alone, and its verdict.
    fn scalar(text: &[u8], width: usize) -> (bool, RowBlock) {
        let mut out = RowBlock::default();
        let ok = fast_lines_with(text, 1, width, &mut out, |_, _, _| (0, 0));
        (ok, out)
    }

    /// The fast number parser gives the bits of `str::parse` (both are correctly rounded), and
    /// refuses what is not a plain finite number.
    #[test]
    fn fast_numbers_are_the_bits_of_str_parse() {
        let mut next = xorshift(0x2545_F491_4F6C_DD1D);
        let mut texts: Vec<String> = [
            "0",
            "-0",
            "+1",
            "1.",
            ".5",
            "-.5",
            "1e5",
            "1E-5",
            "2.5e+3",
            "123456789012345678901234",
            "0.1",
            "9007199254740993",
            "1e22",
            "1e23",
            "4.9e-324",
            "1.7976931348623157e308",
            "0.000000000000000000000000001",
            "-0.000000000",
            "0.12345678",
            "12345678.12345678901",
            "1234567890123456789",
            "12345678901234567890",
            "9007199254740992.5",
            "0.00000000000000000000001",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for _ in 0..20_000 {
            let v = f64::from_bits(next() >> 2) * if next().is_multiple_of(2) { 1.0 } else { -1.0 };
            let digits = (next() % 17) as usize;
            texts.push(format!("{v:.digits$}"));
            texts.push(format!("{:e}", v));
            texts.push(format!("{}", (next() % 2_000_000) as f64 / 1e6 - 1.0));
            // A logger's fixed decimals (the digit-groups path): 1 to 19 digits in all.
            let x = (next() % 4_000_000_000) as f64 / 1e6 - 2000.0;
            let d = (next() % 16) as usize;
            texts.push(format!("{x:.d$}"));
            texts.push(format!("{:.9}", x / 1e3));
            texts.push(format!(
                "{}.{:016}",
                next() % 1000,
                next() % 10_000_000_000_000_000
            ));
        }
        for t in &texts {
            let want: f64 = t.parse().unwrap();
            let got = fast_f64(t.as_bytes()).unwrap_or_else(|| panic!("{t}"));
            assert_eq!(got.to_bits(), want.to_bits(), "{t}");
            // Followed by more cells, as inside a chunk (the eight digits read at a time may
            // then run past the number).
            for tail in [",1234567890", "\n-0.5,0.25", ",e"] {
                let line = format!("{t}{tail}");
                let mut p = 0;
                let got = fast_next(line.as_bytes(), &mut p).unwrap_or_else(|| panic!("{line}"));
                assert_eq!((got.to_bits(), p), (want.to_bits(), t.len()), "{line}");
            }
        }
        for bad in [
            "", "-", ".", "e5", "1e", "1.2.3", "1,5", " 1", "nan", "inf", "0x10", "1e+", "-inf",
            "+NaN", "infinity", "1e400", "2e5x", "1 ",
        ] {
            assert!(fast_f64(bad.as_bytes()).is_none(), "{bad:?}");
            let line = format!("{bad}\n00000000");
            let mut p = 0;
            let got = fast_next(line.as_bytes(), &mut p);
            assert!(got.is_none() || p < bad.len(), "{bad:?}: {got:?}");
        }
    }

    /// The AVX2 rows and the scalar loop read every text to the same bits, rows and verdict:
    /// plain cells of every length around the 15-byte limit, both signs, CRLF, the cells only
    /// the scalar path takes (exponents, `+`, `.5`, `5.`, long mantissas) mixed in, and broken
    /// lines (a field too many or too few, a blank line, a letter); and on plain text the AVX2
    /// path itself takes the rows.
    #[test]
    fn simd_rows_are_the_scalar_rows() {
        let mut next = xorshift(0x9E37_79B9_7F4A_7C15);
        for case in 0..300 {
            let width = 1 + case % 4;
            let mut text = String::new();
            let lines = 20 + next() % 600;
            let defect = (case % 3 == 0).then(|| next() % lines);
            for line in 0..lines {
                for j in 0..width {
                    if j > 0 {
                        text.push(',');
                    }
                    let digits = |n: u64, next: &mut dyn FnMut() -> u64| {
                        (0..n)
                            .map(|_| char::from(b'0' + (next() % 10) as u8))
                            .collect::<String>()
                    };
                    match next() % 50 {
                        0 => text += &format!("{:e}", (next() % 1_000_000) as f64 * 1.5e-3),
                        1 => text += &format!("+{}.25", next() % 100),
                        2 => text += ".5",
                        3 => text += "-7.",
                        4 => text += &format!("{}.{}", digits(9, &mut next), digits(9, &mut next)),
                        _ => {
                            if next().is_multiple_of(2) {
                                text.push('-');
                            }
                            let whole = 1 + next() % 8;
                            text += &digits(whole, &mut next);
                            let frac = next() % 13;
                            if frac > 0 {
                                text.push('.');
                                text += &digits(frac, &mut next);
                            }
                        }
                    }
                }
                if defect == Some(line) {
                    text += [",1", "\n", "x", ",,"][(next() % 4) as usize];
                }
                text += if next().is_multiple_of(8) {
                    "\r\n"
                } else {
                    "\n"
                };
            }
            let (ok0, want) = scalar(text.as_bytes(), width);
            let mut got = RowBlock::default();
            let ok1 = fast_lines(text.as_bytes(), 1, width, &mut got);
            assert_eq!(ok1, ok0, "case {case}");
            assert_eq!(ok0, defect.is_none(), "case {case}");
            if ok0 {
                assert_eq!(got.lines, want.lines, "case {case}");
                let bits = |b: &RowBlock| b.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got), bits(&want), "case {case}");
                let parsed: Vec<u64> = text
                    .lines()
                    .flat_map(|l| l.split(','))
                    .map(|c| c.parse::<f64>().unwrap().to_bits())
                    .collect();
                assert_eq!(bits(&got), parsed, "case {case}");
            }
        }
        // A logger's plain columns: every row but those in the last 80 bytes by the AVX2 path.
        if has_avx2_fma() {
            let mut text = String::new();
            for i in 0..5_000u64 {
                let v = (i * 7919 % 20_001) as f64 / 1e4 - 1.0;
                text += &format!("{v:.9},{:.6},{i}\r\n", -v * 3.0);
            }
            let mut values = Vec::new();
            let (used, rows) = simd_rows(text.as_bytes(), 3, &mut values);
            assert!(
                rows >= 4_997 && used >= text.len() - 80,
                "{rows} rows, {used} bytes"
            );
            assert_eq!(values.len(), 3 * rows);
            let (_, want) = scalar(text.as_bytes(), 3);
            assert!(values
                .iter()
                .zip(&want.values)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
        }
    }

    /// The rows of a logger's fixed format, with every kind of row that differs from the shapes
    /// already seen mixed in (another sign, one more whole digit, fewer or more decimals, an
    /// exponent, `+`, `.5`, a long mantissa, CRLF, a row longer than 64 bytes, a point moved
    /// onto a comma's place, and broken rows: a field missing or one too many, `;`, a letter
    /// in place of a digit or of a point, a blank line): the shapes path, then the AVX2 rows,
    /// then the scalar loop read every text to the same bits, rows and verdict as the scalar
    /// loop alone, and `str::parse`.
    #[test]
    fn shaped_rows_are_the_scalar_rows() {
        let mut next = xorshift(0xD1B5_4A32_D192_ED03);
        let bits = |b: &RowBlock| b.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for case in 0..400 {
            let width = [1, 2, 3, 3, 4, 5, 8, 9][case % 8];
            let decimals = 1 + next() % 9;
            let rate = [0, 2, 20, 200][case % 4];
            let broken = case % 5 == 0;
            let lines = 50 + next() % 2_000;
            let defect = broken.then(|| next() % lines);
            let mut text = String::new();
            for line in 0..lines {
                for j in 0..width {
                    if j > 0 {
                        text.push(',');
                    }
                    let x = (next() % 2_000_000) as f64 / 1e6 - 1.0;
                    let d = decimals as usize;
                    let odd = rate > 0 && next() % 1000 < rate;
                    text += &match (odd, next() % 9) {
                        (false, _) => format!("{x:.d$}"),
                        (true, 0) => format!("{:.d$}", x * 10.0),
                        (true, 1) => format!("{x:.0$}", d + 1),
                        (true, 2) => format!("{:e}", x),
                        (true, 3) => format!("+{:.d$}", x.abs()),
                        (true, 4) => ".5".to_string(),
                        (true, 5) => format!("{:.14}", x * 100.0),
                        (true, 6) => format!("{:.0}", x * 1e6),
                        (true, 7) => format!("{x:.d$}").replace('.', ","),
                        _ => format!("{:.d$}", -x),
                    };
                }
                if defect == Some(line) {
                    text += [",1", ",,2", ";3", "x", "\n"][(next() % 5) as usize];
                }
                if defect == Some(line + 1) && next().is_multiple_of(2) {
                    // A letter where the previous row has a digit or a point.
                    let at = text.len() - 1 - (next() % 4) as usize;
                    text.replace_range(at..at + 1, "a");
                }
                text += if case % 7 == 0 || (odd_crlf(case) && line % 3 == 0) {
                    "\r\n"
                } else {
                    "\n"
                };
            }
            let (ok0, want) = scalar(text.as_bytes(), width);
            let mut got = RowBlock::default();
            let ok1 = fast_lines(text.as_bytes(), 1, width, &mut got);
            assert_eq!(ok1, ok0, "case {case}");
            assert_eq!(got.lines, want.lines, "case {case}");
            assert_eq!(bits(&got), bits(&want), "case {case}");
            if ok0 {
                let parsed: Vec<u64> = text
                    .lines()
                    .flat_map(|l| l.split(','))
                    .map(|c| c.parse::<f64>().unwrap().to_bits())
                    .collect();
                assert_eq!(bits(&got), parsed, "case {case}");
            }
            // The same text read as one column fewer: no row of it is a row.
            if width > 1 && ok0 {
                let (ok0, want) = scalar(text.as_bytes(), width - 1);
                let mut got = RowBlock::default();
                let ok1 = fast_lines(text.as_bytes(), 1, width - 1, &mut got);
                assert!(!ok0 && !ok1, "case {case}");
                assert_eq!(bits(&got), bits(&want), "case {case}");
            }
        }
        // A clean logger text: every row but those in the last 80 bytes by its shape; a row of
        // another form stops the shapes path exactly there.
        if has_avx2_fma() {
            let mut text = String::new();
            for i in 0..5_000u64 {
                let v = (i * 7919 % 20_001) as f64 / 1e4 - 1.0;
                text += &format!("{v:.9},{:.6},{}\n", -v * 3.0, i % 10);
            }
            let at = text.len();
            text += "1e-3,0.5,1\n";
            text += &text.clone()[..at];
            let mut scratch = simd::Scratch::new();
            let mut values = Vec::new();
            // SAFETY: the CPU has AVX2.
            let (used, rows) =
                unsafe { simd::shaped_rows(text.as_bytes(), 3, &mut values, &mut scratch) };
            assert_eq!((used, rows), (at, 5_000));
            let (used, rows) =
                unsafe { simd::shaped_rows(&text.as_bytes()[at..], 3, &mut values, &mut scratch) };
            assert_eq!((used, rows), (0, 0));
            let rest = &text.as_bytes()[at + 11..];
            let (used, rows) = unsafe { simd::shaped_rows(rest, 3, &mut values, &mut scratch) };
            assert!(used >= rest.len() - 80 && rows >= 4_990, "{used} {rows}");
            let (_, want) = scalar(text.as_bytes(), 3);
            let mut expect = want.values[..15_000].to_vec();
            expect.extend_from_slice(&want.values[15_003..15_003 + 3 * rows]);
            assert!(values
                .iter()
                .zip(&expect)
                .all(|(a, b)| a.to_bits() == b.to_bits()));
            assert_eq!(values.len(), expect.len());
        }
    }

    /// Whether case `case` of [`shaped_rows_are_the_scalar_rows`] ends some rows with CRLF.
    fn odd_crlf(case: usize) -> bool {
        case % 11 == 3
    }

    /// A text of cells the AVX2 path never takes (numpy's `%.18e`) is read by the scalar loop
    /// with a few AVX2 tries per 64 KiB (the back-off), not one per row (each try indexes up to
    /// 8 KiB); a plain row after them brings the AVX2 path back within 64 KiB.
    #[test]
    fn rows_the_bulk_path_refuses_back_off() {
        let mut text = String::new();
        for i in 0..40_000 {
            text += &format!("{:.18e},{:.18e}\n", i as f64 * 1.5e-3, -(i as f64) * 0.25);
        }
        let odd = text.len();
        for i in 0..20_000 {
            text += &format!("{:.6},{:.6}\n", i as f64 * 1.5e-3, -(i as f64) * 0.25);
        }
        let tries = std::cell::Cell::new(Vec::new());
        let mut out = RowBlock::default();
        let ok = fast_lines_with(text.as_bytes(), 1, 2, &mut out, |t, w, v| {
            let mut at = tries.take();
            at.push(text.len() - t.len());
            tries.set(at);
            simd_rows(t, w, v)
        });
        assert!(ok);
        assert_eq!(out.len(), 60_000);
        let at = tries.take();
        let early = at.iter().filter(|&&p| p < odd).count();
        assert!(early <= 5 + odd / (1 << 15), "{early} tries in {odd} bytes");
        if has_avx2_fma() {
            // The plain rows are read by the AVX2 path again soon after the odd ones.
            assert!(
                at.iter().any(|&p| p >= odd && p < odd + (1 << 16) + 100),
                "{at:?}"
            );
        }
        let (_, want) = {
            let mut o = RowBlock::default();
            (
                fast_lines_with(text.as_bytes(), 1, 2, &mut o, |_, _, _| (0, 0)),
                o,
            )
        };
        assert!(out
            .values
            .iter()
            .zip(&want.values)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
    }
}
