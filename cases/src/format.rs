//! Number formatting for messages and [`crate::Case::describe`]: short, human-readable, no
//! trailing zeros (`200`, `0.001`, `1.083e-4`, `5.6 MPa`).

/// Significant digits of [`fmt_num`].
const SIGNIFICANT: i32 = 6;

/// A number with at most six significant digits, trailing zeros removed; plain notation for
/// 1e-3 ≤ |v| < 1e6, else `1.5e-9` style.
pub fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let exp = v.abs().log10().floor() as i32;
    if (-3..6).contains(&exp) {
        let decimals = (SIGNIFICANT - 1 - exp).max(0) as usize;
        let s = format!("{v:.decimals$}");
        let s = trim_fraction(&s);
        // Rounding may have produced "-0".
        if s == "-0" { "0".to_string() } else { s }
    } else {
        let s = format!("{:.*e}", (SIGNIFICANT - 1) as usize, v);
        match s.split_once('e') {
            Some((mantissa, e)) => format!("{}e{e}", trim_fraction(mantissa)),
            None => s,
        }
    }
}

fn trim_fraction(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// A value as the user wrote it (shortest representation that reads back exactly), for error
/// messages: `-0.001`, `1e-9`, `500000`.
pub fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e12).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `[x, y]` as in TOML.
pub fn fmt_point(p: [f64; 2]) -> String {
    format!("[{}, {}]", fmt_value(p[0]), fmt_value(p[1]))
}

/// `(x, y)` with [`fmt_num`].
pub fn fmt_xy(p: [f64; 2]) -> String {
    format!("({}, {})", fmt_num(p[0]), fmt_num(p[1]))
}

/// A quantity with an SI prefix chosen so that the mantissa is in [1, 1000):
/// `fmt_si(5.6e6, "Pa")` = `5.6 MPa`, `fmt_si(5e5, "Pa")` = `500 kPa`.
pub fn fmt_si(v: f64, unit: &str) -> String {
    const PREFIXES: [(f64, &str); 7] = [
        (1e12, "T"),
        (1e9, "G"),
        (1e6, "M"),
        (1e3, "k"),
        (1.0, ""),
        (1e-3, "m"),
        (1e-6, "µ"),
    ];
    if v == 0.0 || !v.is_finite() {
        return format!("{} {unit}", fmt_num(v));
    }
    let a = v.abs();
    // Compare after rounding to the displayed digits, so 999999.9999 reads "1 M", not "1000 k".
    for (scale, prefix) in PREFIXES {
        let m: f64 = fmt_num(a / scale).parse().unwrap_or(a / scale);
        if m >= 1.0 {
            return format!("{} {prefix}{unit}", fmt_num(v / scale));
        }
    }
    format!("{} {unit}", fmt_num(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well() {
        assert_eq!(fmt_num(200.0), "200");
        assert_eq!(fmt_num(1.0), "1");
        assert_eq!(fmt_num(0.001), "0.001");
        assert_eq!(fmt_num(0.1 + 0.2), "0.3");
        assert_eq!(fmt_num(1.0833333e-4), "1.08333e-4");
        assert_eq!(fmt_num(-2.5e-9), "-2.5e-9");
        assert_eq!(fmt_num(1.4e6), "1.4e6");
        assert_eq!(fmt_num(123456.7), "123457");
        assert_eq!(fmt_num(0.0), "0");
        assert_eq!(fmt_value(-0.001), "-0.001");
        assert_eq!(fmt_value(1e-9), "1e-9");
        assert_eq!(fmt_value(500000.0), "500000");
    }

    #[test]
    fn si_prefixes() {
        assert_eq!(fmt_si(5.6e6, "Pa"), "5.6 MPa");
        assert_eq!(fmt_si(2.0e6 * (1.0 - 1e-15), "Pa"), "2 MPa");
        assert_eq!(fmt_si(5e5, "Pa"), "500 kPa");
        assert_eq!(fmt_si(0.0, "Pa"), "0 Pa");
        assert_eq!(fmt_si(-1.5e3, "Pa"), "-1.5 kPa");
    }
}
