//! Joe–Kuo Sobol direction numbers, our own copy of the data: the first 1000 lines of
//! `new-joe-kuo-6.21201` (S. Joe and F. Y. Kuo, "Constructing Sobol sequences with better
//! two-dimensional projections", SIAM J. Sci. Comput. 30, 2008), verbatim in
//! `new-joe-kuo-6.21201.txt` beside this file (licence: `new-joe-kuo-6.21201.LICENSE`).
//!
//! A row `d s a m_1 … m_s` gives axis d's primitive polynomial
//! x^s + a_1 x^(s−1) + … + a_(s−1) x + 1 (a_k = bit s−1−k of a) and its first direction
//! numbers m_i (odd, < 2^i). As 32-bit fractions v_i = m_i · 2^(32−i) for i ≤ s, and
//!   v_i = v_(i−s) ⊕ (v_(i−s) >> s) ⊕ ⊕_(k=1)^(s−1) a_k · v_(i−k)   for s < i ≤ 32
//! (Bratley–Fox). Axis 1 is van der Corput: v_i = 2^(32−i). The table is computed at compile
//! time: a malformed line is a build error, never a panic at run time.

/// Axes with direction numbers: axis 1 and the table's rows d = 2 … 1000.
pub const DIMENSIONS: usize = 1000;

/// The published table's header and rows d = 2 … [`DIMENSIONS`], verbatim.
pub(crate) const TABLE: &str = include_str!("new-joe-kuo-6.21201.txt");

/// Bit-reversed direction numbers, `[axis][bit]`: entry c is v_(c+1) reversed, so bit c of a
/// Gray code selects entry c and bit 0 of the XOR is the value's most significant digit.
pub(crate) static DIRECTIONS: [[u32; 32]; DIMENSIONS] = directions(TABLE.as_bytes());

/// The next unsigned integer at or after `p` on the same line, and the position after it
/// (None at the end of the line).
const fn number(text: &[u8], mut p: usize) -> Option<(u32, usize)> {
    while p < text.len() && (text[p] == b' ' || text[p] == b'\t' || text[p] == b'\r') {
        p += 1;
    }
    if p >= text.len() || !text[p].is_ascii_digit() {
        return None;
    }
    let mut v = 0u32;
    while p < text.len() && text[p].is_ascii_digit() {
        v = v * 10 + (text[p] - b'0') as u32;
        p += 1;
    }
    Some((v, p))
}

/// The position after the end of the line holding `p`.
const fn next_line(text: &[u8], mut p: usize) -> usize {
    while p < text.len() && text[p] != b'\n' {
        p += 1;
    }
    p + 1
}

const fn directions(text: &[u8]) -> [[u32; 32]; DIMENSIONS] {
    let mut out = [[0u32; 32]; DIMENSIONS];
    let mut c = 0;
    while c < 32 {
        out[0][c] = (1u32 << (31 - c)).reverse_bits();
        c += 1;
    }
    let mut p = next_line(text, 0); // the header
    let mut axis = 1;
    while axis < DIMENSIONS {
        let Some((d, q)) = number(text, p) else { panic!("joe_kuo: a row is missing") };
        assert!(d as usize == axis + 1, "joe_kuo: rows out of order");
        let Some((s, q)) = number(text, q) else { panic!("joe_kuo: no degree") };
        let Some((a, mut q)) = number(text, q) else { panic!("joe_kuo: no coefficients") };
        let s = s as usize;
        assert!(s >= 1 && s < 32, "joe_kuo: degree out of range");
        let mut v = [0u32; 32];
        let mut i = 1;
        while i <= s {
            let Some((m, r)) = number(text, q) else { panic!("joe_kuo: fewer than s direction numbers") };
            assert!(m % 2 == 1 && (m as u64) < 1u64 << i, "joe_kuo: m_i must be odd and below 2^i");
            v[i - 1] = m << (32 - i);
            q = r;
            i += 1;
        }
        assert!(number(text, q).is_none(), "joe_kuo: more than s direction numbers");
        while i <= 32 {
            let mut x = v[i - s - 1] ^ (v[i - s - 1] >> s);
            let mut k = 1;
            while k < s {
                if (a >> (s - k - 1)) & 1 == 1 {
                    x ^= v[i - k - 1];
                }
                k += 1;
            }
            v[i - 1] = x;
            i += 1;
        }
        let mut c = 0;
        while c < 32 {
            out[axis][c] = v[c].reverse_bits();
            c += 1;
        }
        p = next_line(text, q);
        axis += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rows (d, s, a, m_1 … m_s) of the table as printed in the paper's data file.
    fn rows() -> Vec<(u32, u32, u32, Vec<u32>)> {
        TABLE
            .lines()
            .skip(1)
            .map(|l| {
                let v: Vec<u32> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
                (v[0], v[1], v[2], v[3..].to_vec())
            })
            .collect()
    }

    #[test]
    fn joe_kuo_first_rows_are_the_published_ones() {
        assert_eq!(TABLE.lines().next().map(|h| h.split_whitespace().collect::<Vec<_>>()), Some(vec!["d", "s", "a", "m_i"]));
        let published: [(u32, u32, u32, &[u32]); 12] = [
            (2, 1, 0, &[1]),
            (3, 2, 1, &[1, 3]),
            (4, 3, 1, &[1, 3, 1]),
            (5, 3, 2, &[1, 1, 1]),
            (6, 4, 1, &[1, 1, 3, 3]),
            (7, 4, 4, &[1, 3, 5, 13]),
            (8, 5, 2, &[1, 1, 5, 5, 17]),
            (9, 5, 4, &[1, 1, 5, 5, 5]),
            (10, 5, 7, &[1, 1, 7, 11, 19]),
            (11, 5, 11, &[1, 1, 5, 1, 1]),
            (12, 5, 13, &[1, 1, 1, 3, 11]),
            (13, 5, 14, &[1, 3, 5, 5, 31]),
        ];
        let rows = rows();
        for (row, (d, s, a, m)) in rows.iter().zip(published) {
            assert_eq!(row, &(d, s, a, m.to_vec()));
        }
        // the last row kept, and the shape of all
        assert_eq!(rows.last(), Some(&(1000, 13, 3396, vec![1, 1, 3, 9, 3, 3, 105, 201, 373, 877, 919, 1263, 6649])));
        assert_eq!(rows.len(), DIMENSIONS - 1);
        for (k, (d, s, _, m)) in rows.iter().enumerate() {
            assert_eq!(*d as usize, k + 2);
            assert_eq!(*s as usize, m.len());
        }
    }

    #[test]
    fn joe_kuo_directions_follow_the_recurrence() {
        // axis 2 (s = 1, a = 0, m = 1): v_i = v_(i−1) ⊕ v_(i−1)/2, the classic second axis
        let mut v = 1u32 << 31;
        for d in DIRECTIONS[1] {
            assert_eq!(d, v.reverse_bits());
            v ^= v >> 1;
        }
        // axis 3 (s = 2, a = 1, m = 1 3): v_i = v_(i−2) ⊕ v_(i−2)/4 ⊕ v_(i−1)
        let d = DIRECTIONS[2].map(u32::reverse_bits);
        assert_eq!((d[0], d[1]), (1 << 31, 3 << 30));
        for i in 2..32 {
            assert_eq!(d[i], d[i - 2] ^ (d[i - 2] >> 2) ^ d[i - 1]);
        }
        // every direction number of every axis is odd as a fraction of 2^(c+1)
        for axis in DIRECTIONS.iter() {
            for (c, &m) in axis.iter().enumerate() {
                assert_eq!(m.reverse_bits() >> (31 - c) & 1, 1);
            }
        }
    }
}
