//! Display units: values in SI printed in the unit that reads best (mm for a few millimetres of
//! travel, kN for tyre loads), for plots and tables. Data files stay in SI.

/// The factor and unit to show values of `unit` whose largest magnitude is `max_abs` in:
/// `(1e3, "mm")` for metres under 0.1 m, `(1e-3, "kN")` for forces from 10 kN, `(1e3, "mrad")`
/// for angles under 0.05 rad; `(1, unit)` otherwise.
pub fn readable(unit: &str, max_abs: f64) -> (f64, String) {
    let small = max_abs.is_finite() && max_abs > 0.0;
    match unit {
        "m" if small && max_abs < 0.1 => (1e3, "mm".into()),
        "N" if max_abs.is_finite() && max_abs >= 1e4 => (1e-3, "kN".into()),
        "rad" if small && max_abs < 0.05 => (1e3, "mrad".into()),
        _ => (1.0, unit.to_string()),
    }
}

/// `v` to `digits` significant figures, without exponent for magnitudes in [10⁻³, 10⁶) and
/// without trailing zeros after the point ("450.6", "0.0023", "2.1e-7").
pub fn significant(v: f64, digits: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        let s = format!("{:.*e}", digits.saturating_sub(1), v);
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') {
            m.trim_end_matches('0').trim_end_matches('.')
        } else {
            m
        };
        return format!("{m}e{e}");
    }
    let e = a.log10().floor() as i32;
    let decimals = (digits as i32 - 1 - e).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Text with its units typeset: `m/s^2` → `m/s²`, `^-1` → `⁻¹` (plots and reports; data files
/// keep the ASCII forms).
pub fn typeset(text: &str) -> String {
    [
        ("^-1", "⁻¹"),
        ("^-2", "⁻²"),
        ("^2", "²"),
        ("^3", "³"),
        ("^4", "⁴"),
    ]
    .iter()
    .fold(text.to_string(), |t, (a, b)| t.replace(a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_that_read() {
        assert_eq!(readable("m", 0.0023), (1e3, "mm".to_string()));
        assert_eq!(readable("m", 0.3), (1.0, "m".to_string()));
        assert_eq!(readable("N", 2.5e4), (1e-3, "kN".to_string()));
        assert_eq!(readable("m/s^2", 2.0).1, "m/s^2");
        assert_eq!(readable("m", 0.0).1, "m");
    }

    #[test]
    fn significant_figures() {
        assert_eq!(significant(450.5984, 4), "450.6");
        assert_eq!(significant(0.0023456, 2), "0.0023");
        assert_eq!(significant(976.628, 4), "976.6");
        assert_eq!(significant(12345.6, 3), "12346");
        assert_eq!(significant(2.1e-7, 2), "2.1e-7");
        assert_eq!(significant(1e7, 7), "1e7");
        assert_eq!(significant(0.0, 3), "0");
        assert_eq!(significant(-1.5, 3), "-1.5");
    }
}
