//! loadshare-numfmt: how loadshare writes numbers for people. A leaf crate (no dependencies) so
//! that every crate of the workspace, the solver and the dynamics alike, writes them the same
//! way.
//!
//! Three ways, for three jobs:
//!
//! | formatter | job | `0.0123456` | `1.5e-7` | `2500` |
//! |---|---|---|---|---|
//! | [`Num`] | a value quoted in a message: exact, so that the reader finds it in the input | `0.0123456` | `1.5e-7` | `2500` |
//! | [`significant`] (3 digits) | a figure in a report: rounded to a few significant digits | `0.0123` | `1.50e-7` | `2500` |
//! | [`si_prefixed`] (unit `m`) | a figure in an aligned text table: SI prefix, three decimals | `12.346 mm` | `150.000 nm` | `2500.000 m` |
//!
//! The report's replay data is not written for people and has its own compact JSON encoding
//! (the root crate's `report` module, `push_rounded_json`).

use std::fmt;

/// A number quoted in a message, exact: the shortest text that parses back to the same `f64`,
/// plain decimal from 1e-5 up to 1e6 in magnitude (`0.004095`, `150`), scientific notation
/// outside (`1e6`, `1e308`, `-2.5e-7`), and `0`, `inf`, `-inf`, `NaN`; never Rust's debug form
/// of an array or 300 digits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-5..1e6).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// Numbers written with [`Num`], separated by `, `.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Nums<'a>(pub &'a [f64]);

impl fmt::Display for Nums<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, &x) in self.0.iter().enumerate() {
            if k > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{}", Num(x))?;
        }
        Ok(())
    }
}

/// A figure in a report, rounded to at most `digits` significant digits: plain decimals from
/// 1e-3 up to 1e6 in magnitude with trailing zeros dropped (`0.3`, `2000`, `0.0123`; a number
/// of 10^`digits` or more keeps its integer digits, `1234`), scientific notation outside with
/// exactly `digits` digits (`1.5e-7` for 2). `inf`, `-inf`, `NaN` as Rust writes them.
pub fn significant(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor();
    if (-3.0..6.0).contains(&mag) {
        let dec = (digits as f64 - 1.0 - mag).max(0.0) as usize;
        let s = format!("{x:.dec$}");
        // Trailing zeros say nothing here: 0.3000 → 0.3, 2.000 → 2.
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.prec$e}", prec = digits.saturating_sub(1))
    }
}

/// A figure in an aligned text table: three decimals after an SI prefix chosen so that the
/// number is at least 1 (`n` below 1e-6, `µ` below 1e-3, `m` below 1, none from 1 up), then a
/// space and `unit`: `10.330 µm`, `0.000 rad`, `2.500 s`.
pub fn si_prefixed(x: f64, unit: &str) -> String {
    let a = x.abs();
    let (v, prefix) = if a == 0.0 {
        (0.0, "")
    } else if a < 1e-6 {
        (x * 1e9, "n")
    } else if a < 1e-3 {
        (x * 1e6, "µ")
    } else if a < 1.0 {
        (x * 1e3, "m")
    } else {
        (x, "")
    };
    format!("{v:.3} {prefix}{unit}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn num_is_exact() {
        assert_eq!(Num(0.004095).to_string(), "0.004095");
        assert_eq!(Num(150.0).to_string(), "150");
        assert_eq!(Num(1e6).to_string(), "1e6");
        assert_eq!(Num(1e308).to_string(), "1e308");
        assert_eq!(Num(-2.5e-7).to_string(), "-2.5e-7");
        assert_eq!(Num(0.0).to_string(), "0");
        assert_eq!(Num(f64::NEG_INFINITY).to_string(), "-inf");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
        assert_eq!(Nums(&[0.0, 0.0, 0.004095]).to_string(), "0, 0, 0.004095");
        // The module docs' table.
        assert_eq!(Num(0.0123456).to_string(), "0.0123456");
        assert_eq!(Num(1.5e-7).to_string(), "1.5e-7");
        assert_eq!(Num(2500.0).to_string(), "2500");
        // Exact: the text parses back to the same number.
        for x in [0.1 + 0.2, 1.0 / 3.0, 12345.678901234, -9.87654321e-12] {
            assert_eq!(Num(x).to_string().parse::<f64>().unwrap(), x);
        }
    }

    #[test]
    fn significant_rounds() {
        assert_eq!(significant(0.0123456, 3), "0.0123");
        assert_eq!(significant(0.3, 4), "0.3");
        assert_eq!(significant(2000.0, 4), "2000");
        assert_eq!(significant(1234.4, 3), "1234");
        assert_eq!(significant(1.5e-7, 2), "1.5e-7");
        assert_eq!(significant(1.5e-7, 3), "1.50e-7");
        assert_eq!(significant(0.0, 3), "0");
        assert_eq!(significant(f64::INFINITY, 3), "inf");
    }

    #[test]
    fn si_prefixes() {
        assert_eq!(si_prefixed(10.330e-6, "m"), "10.330 µm");
        assert_eq!(si_prefixed(18.746e-6, "rad"), "18.746 µrad");
        assert_eq!(si_prefixed(5e-9, "m"), "5.000 nm");
        assert_eq!(si_prefixed(-0.25, "m"), "-250.000 mm");
        assert_eq!(si_prefixed(2.5, "s"), "2.500 s");
        assert_eq!(si_prefixed(0.0, "m"), "0.000 m");
        // The module docs' table.
        assert_eq!(si_prefixed(0.0123456, "m"), "12.346 mm");
        assert_eq!(si_prefixed(1.5e-7, "m"), "150.000 nm");
        assert_eq!(si_prefixed(2500.0, "m"), "2500.000 m");
        assert_eq!(significant(2500.0, 3), "2500");
    }
}
