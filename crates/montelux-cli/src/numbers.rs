//! Value parsers for numeric flags, with montelux's own messages. Every numeric flag takes
//! hyphen values (`allow_hyphen_values`), so `--spp -4` reaches these parsers and is told
//! "must be ≥ 1, got -4" instead of clap's hint to pass '-4' after `--`.

use std::fmt::Display;
use std::str::FromStr;

/// A whole number in [min, max].
pub fn whole<T>(min: T, max: T) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static
where
    T: FromStr + PartialOrd + Copy + Display + Send + Sync + 'static,
{
    move |s: &str| {
        let t = s.trim();
        let range = || if max_is_unbounded(&max) { format!("≥ {min}") } else { format!("in {min}..={max}") };
        match t.parse::<T>() {
            Ok(v) if v >= min && v <= max => Ok(v),
            Ok(_) => Err(format!("must be a whole number {}, got {t}", range())),
            Err(_) if is_negative_whole(t) => Err(format!("must be a whole number {}, got {t}", range())),
            Err(_) if t.parse::<f64>().is_ok() && t.chars().all(|c| c.is_ascii_digit() || "+-.eE".contains(c)) && is_beyond(t) => {
                Err(format!("must be a whole number {}, got {t}", range()))
            }
            Err(_) => Err(format!("must be a whole number {}, got \"{s}\"", range())),
        }
    }
}

/// The largest value of an integer type counts as "no upper bound" in messages.
fn max_is_unbounded<T: Display>(max: &T) -> bool {
    let m = max.to_string();
    ["255", "65535", "4294967295", "18446744073709551615", "2147483647", "9223372036854775807"].contains(&m.as_str())
}

fn is_negative_whole(t: &str) -> bool {
    t.strip_prefix('-').is_some_and(|r| !r.is_empty() && r.chars().all(|c| c.is_ascii_digit()))
}

/// A number that parses as a float but not as the integer type: too large, or fractional.
fn is_beyond(t: &str) -> bool {
    t.parse::<f64>().is_ok_and(|v| v.is_finite())
}

/// A finite real number (any sign).
pub fn real(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("must be a finite number, got \"{s}\"")),
        Err(_) => Err(format!("\"{s}\" is not a number")),
    }
}

/// A finite real number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        Ok(_) => Err(format!("must be a number > 0, got \"{s}\"")),
        Err(_) => Err(format!("\"{s}\" is not a number")),
    }
}

/// A fraction in (0, 1].
pub fn fraction(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 1.0 => Ok(v),
        Ok(_) => Err(format!("must lie in (0, 1], got \"{s}\"")),
        Err(_) => Err(format!("\"{s}\" is not a number")),
    }
}

/// A probability level in (0, 1).
pub fn level(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v < 1.0 => Ok(v),
        Ok(_) => Err(format!("must lie in (0, 1), got \"{s}\"")),
        Err(_) => Err(format!("\"{s}\" is not a number")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_numbers() {
        let spp = whole(1u32, u32::MAX);
        assert_eq!(spp("16"), Ok(16));
        assert_eq!(spp(" 4 "), Ok(4));
        assert_eq!(spp("-4").unwrap_err(), "must be a whole number ≥ 1, got -4");
        assert_eq!(spp("0").unwrap_err(), "must be a whole number ≥ 1, got 0");
        assert_eq!(spp("1.5").unwrap_err(), "must be a whole number ≥ 1, got 1.5");
        assert_eq!(spp("abc").unwrap_err(), "must be a whole number ≥ 1, got \"abc\"");
        assert!(spp("99999999999").is_err());
        let depth = whole(-1i32, i32::MAX);
        assert_eq!(depth("-1"), Ok(-1));
        assert_eq!(depth("-4").unwrap_err(), "must be a whole number ≥ -1, got -4");
        let threads = whole(1u64, 4095);
        assert_eq!(threads("5000").unwrap_err(), "must be a whole number in 1..=4095, got 5000");
    }

    #[test]
    fn reals() {
        assert_eq!(real("-2.5"), Ok(-2.5));
        assert!(real("inf").is_err() && real("x").is_err());
        assert!(positive("-1").is_err() && positive("0").is_err());
        assert_eq!(fraction("1"), Ok(1.0));
        assert!(level("1").is_err());
    }
}
