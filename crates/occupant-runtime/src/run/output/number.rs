//! Numbers as the history writes them: exactly the text of Rust's `format!("{:e}", v)`
//! (the shortest digits that read back to the same `f64`, in scientific notation:
//! `1.5e-7`, `-3e2`, `0e0`, `NaN`, `inf`), without the formatting machinery's cost.
//!
//! Why: a 150-ms run with 1-ms output writes about 29,000 numbers, and `format!` with
//! a `String` per value and a `join` per row took half the instructions of the whole
//! run (measured with callgrind; see ARCHITECTURE.md, "Cost of a run"). The shortest
//! digits come from `zmij` (dtolnay's Schubfach port, already in the tree through
//! serde_json); only the layout into `d.ddde±x` is done here. The text is
//! byte-for-byte std's (tested against `format!` on random bit patterns), so histories,
//! goldens and the sweep tables are unchanged.

/// Append `v` to `out` as `format!("{v:e}")` would write it.
pub fn push_scientific(out: &mut String, v: f64) {
    if !v.is_finite() {
        // NaN, inf, -inf: as std writes them.
        out.push_str(if v.is_nan() {
            "NaN"
        } else if v > 0.0 {
            "inf"
        } else {
            "-inf"
        });
        return;
    }
    let mut buffer = ryu::Buffer::new();
    let mut digits = [0u8; 32];
    let (len, exponent) = decimal(buffer.format_finite(v.abs()).as_bytes(), &mut digits);
    round_ties_up(v.abs(), &mut digits[..len], exponent);
    // Laid out in one stack buffer, appended once: sign, d[.ddd], e, exponent.
    let mut text = [0u8; 48];
    let mut at = 0;
    if v.is_sign_negative() {
        text[0] = b'-';
        at = 1;
    }
    text[at] = digits[0];
    at += 1;
    if len > 1 {
        text[at] = b'.';
        text[at + 1..at + len].copy_from_slice(&digits[1..len]);
        at += len;
    }
    text[at] = b'e';
    at += 1;
    let mut exp = itoa::Buffer::new();
    let exp = exp.format(exponent).as_bytes();
    text[at..at + exp.len()].copy_from_slice(exp);
    at += exp.len();
    // Only ASCII digits, '-', '.' and 'e' were written.
    out.push_str(std::str::from_utf8(&text[..at]).unwrap_or("NaN"));
}

/// Where `v` lies exactly halfway between the shortest digits `digits` (first digit's
/// decimal exponent `exponent`) and the next decimal of that length up, std writes the
/// upper one and Ryū the even one: make the last digit the upper one there.
///
/// A tie is `v = (D + ½)·10^(exponent − len + 1)` exactly, D the digits as an integer,
/// i.e. `m·2^(e+1)·10^s = 2D + 1` for `v = m·2^e` and `s = len − 1 − exponent`: checked
/// in integers (both sides below 2^117), so no tie is missed and none is invented.
fn round_ties_up(v: f64, digits: &mut [u8], exponent: i32) {
    let len = digits.len();
    let last = digits[len - 1] - b'0';
    if len < 16 || last % 2 == 1 || v == 0.0 {
        // Shorter digits leave no two candidates within one ulp; an odd last digit is
        // already the upper one of a tie.
        return;
    }
    let bits = v.to_bits();
    let (mut m, mut e) = (bits & ((1 << 52) - 1), ((bits >> 52) & 0x7ff) as i32);
    if e == 0 {
        e = 1; // subnormal
    } else {
        m |= 1 << 52;
    }
    e -= 1075;
    let tz = m.trailing_zeros() as i32;
    let (m_odd, e2) = (u128::from(m >> tz), e + tz + 1); // v·2 = m_odd·2^e2
    let d: u128 = digits.iter().fold(0, |d, &c| d * 10 + u128::from(c - b'0'));
    let target = 2 * d + 1; // odd, below 2^58
    let s = len as i32 - 1 - exponent;
    // m_odd·2^e2·10^s = target: the powers of two must cancel (target is odd).
    let tie = if s >= 0 {
        e2 + s == 0 && s <= 27 && m_odd * 5u128.pow(s as u32) == target
    } else {
        e2 == -s && -s <= 27 && m_odd == target * 5u128.pow((-s) as u32)
    };
    if tie {
        digits[len - 1] += 1; // even + 1: no carry
    }
}

/// The significant digits (no leading or trailing zeros; `0` for zero) into `digits`
/// (their count returned) and the decimal exponent of the first digit, of a
/// non-negative number written as a plain decimal (`123.45`, `0.001`) or in
/// scientific notation (`1.2345e-7`, `1e16`), in one pass over its bytes.
fn decimal(text: &[u8], digits: &mut [u8; 32]) -> (usize, i32) {
    let mut len = 0;
    // Digits before the point (leading zeros included), and where the first
    // significant digit stood among all mantissa digits.
    let mut int_len = None;
    let mut place = 0i32;
    let mut first = None;
    let mut i = 0;
    while i < text.len() {
        match text[i] {
            b'.' => int_len = Some(place),
            b'e' | b'E' => break,
            b => {
                if first.is_none() && b != b'0' {
                    first = Some(place);
                }
                if first.is_some() && len < digits.len() {
                    digits[len] = b;
                    len += 1;
                }
                place += 1;
            }
        }
        i += 1;
    }
    let int_len = int_len.unwrap_or(place);
    // The exponent after 'e', if any.
    let mut exp = 0i32;
    let mut negative = false;
    for &b in text.get(i + 1..).unwrap_or(&[]) {
        match b {
            b'-' => negative = true,
            b'0'..=b'9' => exp = exp * 10 + i32::from(b - b'0'),
            _ => {}
        }
    }
    if negative {
        exp = -exp;
    }
    let Some(first) = first else {
        digits[0] = b'0';
        return (1, 0);
    };
    while len > 1 && digits[len - 1] == b'0' {
        len -= 1;
    }
    (len, int_len - 1 - first + exp)
}

#[cfg(test)]
mod tests {
    use super::push_scientific;

    fn ours(v: f64) -> String {
        let mut s = String::new();
        push_scientific(&mut s, v);
        s
    }

    #[test]
    fn special_and_edge_values_are_written_as_std_writes_them() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-7,
            1.5e-7,
            123.45,
            1e16,
            1e21,
            1e22,
            f64::from_bits(0x44b5_2d02_c7e1_4af6), // 9.999999999999999e22
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            std::f64::consts::PI,
            0.3,
            2.0f64.powi(60),
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert_eq!(ours(v), format!("{v:e}"), "{v:?}");
        }
    }

    #[test]
    fn exact_ties_are_rounded_up_as_std_does() {
        // N + 1/4 and N + 3/4 near 2^50..2^52 have 18 exact digits: their shortest
        // 17-digit forms are ties (1308548795726862.25 → ...862.3 by std).
        let mut found = 0;
        for k in 0..20_000u64 {
            let n = (1u64 << 50) + k * 123_456_789_011;
            for frac in [0.25, 0.75, 0.5] {
                let v = n as f64 + frac;
                found += usize::from(format!("{v:e}").len() > 20);
                assert_eq!(ours(v), format!("{v:e}"), "{v:?}");
                assert_eq!(ours(-v), format!("{:e}", -v), "{:?}", -v);
            }
        }
        assert!(found > 0);
        // 1308548795726862.25 exactly.
        assert_eq!(
            ours(f64::from_bits(0x4312_9879_088f_f039)),
            "1.3085487957268623e15"
        );
    }

    #[test]
    fn random_bit_patterns_are_written_as_std_writes_them() {
        // SplitMix64 over the whole bit space (every exponent and sign), then values
        // of the magnitudes a history holds.
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = || {
            s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        for _ in 0..200_000 {
            let v = f64::from_bits(next());
            assert_eq!(ours(v), format!("{v:e}"), "bits {:#x}", v.to_bits());
        }
        for _ in 0..200_000 {
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let v = (u - 0.5) * 10f64.powi((next() % 24) as i32 - 12);
            assert_eq!(ours(v), format!("{v:e}"), "bits {:#x}", v.to_bits());
        }
    }
}
