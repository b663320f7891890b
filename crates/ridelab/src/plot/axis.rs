//! Axis ticks and tick labels: 1-2-5 steps on linear axes, 1-2-5 labels with minor ticks on
//! logarithmic axes, and one number format per axis (never `5.0e-4` beside `0.001`). Drawing
//! lives in `plot::line_chart`.

/// Tick positions in data units: labelled (major) and unlabelled (minor, light grid).
#[derive(Debug, Clone, PartialEq)]
pub struct Ticks {
    /// Labelled ticks, ascending.
    pub major: Vec<f64>,
    /// Unlabelled ticks between them, ascending.
    pub minor: Vec<f64>,
}

/// Ticks on a linear axis over [lo, hi]: a 1, 2 or 5 × 10^k step giving about `target` labels.
pub fn linear_ticks(lo: f64, hi: f64, target: usize) -> Ticks {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || !span.is_finite() {
        return Ticks {
            major: vec![lo],
            minor: vec![],
        };
    }
    let raw = span / target.max(2) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let count = |step: f64| ((hi / step + 1e-9).floor() - (lo / step - 1e-9).ceil()) as i64 + 1;
    // The first 1-2-5 step at or above the raw one, made finer until three labels fit.
    let candidates: Vec<(f64, f64)> = [0.1, 1.0, 10.0]
        .iter()
        .flat_map(|&p| [(1.0, 5.0), (2.0, 4.0), (5.0, 5.0)].map(|(m, d)| (m * p * mag, d)))
        .collect();
    let first = candidates
        .iter()
        .position(|&(s, _)| s >= raw * (1.0 - 1e-9))
        .unwrap_or(candidates.len() - 1);
    let (step, minor_div) = (0..=first)
        .rev()
        .map(|i| candidates[i])
        .find(|&(s, _)| count(s) >= 3)
        .unwrap_or(candidates[0]);
    let on_grid = |step: f64| -> Vec<f64> {
        let first = (lo / step - 1e-9).ceil() as i64;
        let last = (hi / step + 1e-9).floor() as i64;
        // Multiply, never accumulate: 0.1 + 0.1 + 0.1 is not 0.3, k × step rounds once.
        (first..=last)
            .map(|k| snap_zero(k as f64 * step, step))
            .collect()
    };
    let major = on_grid(step);
    let minor = on_grid(step / minor_div)
        .into_iter()
        .filter(|v| major.iter().all(|m| (m - v).abs() > 1e-6 * step))
        .collect();
    Ticks { major, minor }
}

/// Ticks on a logarithmic axis over [lo, hi] (both > 0): 1-2-5 labels for up to three decades,
/// every decade (or every n-th) beyond, minor ticks at the other integers of each decade.
pub fn log_ticks(lo: f64, hi: f64) -> Ticks {
    if lo.is_nan() || hi.is_nan() || lo <= 0.0 || hi <= lo || !hi.is_finite() {
        return linear_ticks(lo, hi, 6);
    }
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let decades = hi.log10() - lo.log10();
    let inside = |v: &f64| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9);
    let with_mantissas = |majors: &[f64], minors: &[f64], every: i32| {
        let mut major = Vec::new();
        let mut minor = Vec::new();
        for k in k0..=k1 {
            let p = 10f64.powi(k);
            for &m in majors {
                if k.rem_euclid(every) == 0 || m != 1.0 {
                    major.push(m * p);
                }
            }
            for &m in minors {
                minor.push(m * p);
            }
            if k.rem_euclid(every) != 0 {
                minor.push(p);
            }
        }
        major.retain(inside);
        minor.retain(inside);
        Ticks { major, minor }
    };
    let ticks = if decades <= 3.2 {
        with_mantissas(&[1.0, 2.0, 5.0], &[3.0, 4.0, 6.0, 7.0, 8.0, 9.0], 1)
    } else if decades <= 8.0 {
        with_mantissas(&[1.0], &[2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0], 1)
    } else {
        // Long spans (PSDs over many decades): label every n-th decade, the others minor.
        let every = (decades / 6.0).ceil() as i32;
        with_mantissas(&[1.0], &[], every)
    };
    if ticks.major.len() >= 2 {
        ticks
    } else {
        // Less than one 1-2-5 interval: linear steps read better there.
        linear_ticks(lo, hi, 5)
    }
}

fn snap_zero(v: f64, step: f64) -> f64 {
    if v.abs() < 1e-9 * step {
        0.0
    } else {
        v
    }
}

/// One number format for every label on an axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TickFormat {
    /// Fixed point with this many decimals.
    Fixed(usize),
    /// m×10ⁿ with this many mantissa decimals.
    Scientific(usize),
    /// Fixed point with as few decimals as each label needs (log axes: 0.05, 0.1, 1, 20).
    Shortest,
}

impl TickFormat {
    /// The format that prints every tick exactly and alike: fixed point while the largest label
    /// lies in [10⁻³, 10⁵) and five decimals suffice, powers of ten otherwise.
    pub fn for_ticks(ticks: &[f64]) -> TickFormat {
        let nonzero: Vec<f64> = ticks.iter().copied().filter(|v| *v != 0.0).collect();
        let largest = nonzero.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let decimals = (0..=5).find(|&d| nonzero.iter().all(|v| exact_with(*v, d)));
        if let (true, Some(d)) = ((1e-3..1e5).contains(&largest), decimals) {
            TickFormat::Fixed(d)
        } else if nonzero.is_empty() {
            TickFormat::Fixed(0)
        } else {
            let d = (0..=4)
                .find(|&d| {
                    nonzero.iter().all(|v| {
                        let e = v.abs().log10().floor();
                        exact_with(v / 10f64.powf(e), d)
                    })
                })
                .unwrap_or(4);
            TickFormat::Scientific(d)
        }
    }

    /// The format for a logarithmic axis: the shortest fixed-point label per tick, powers of ten
    /// where fixed point would not do.
    pub fn for_log_ticks(ticks: &[f64]) -> TickFormat {
        match TickFormat::for_ticks(ticks) {
            TickFormat::Fixed(_) => TickFormat::Shortest,
            other => other,
        }
    }

    /// The label for `v`.
    pub fn format(self, v: f64) -> String {
        match self {
            TickFormat::Fixed(d) => {
                let s = format!("{v:.d$}");
                // "-0" and "-0.00" are the 0 they round to.
                if s.trim_start_matches('-')
                    .chars()
                    .all(|c| c == '0' || c == '.')
                {
                    s.trim_start_matches('-').to_string()
                } else {
                    s.replace('-', "−")
                }
            }
            TickFormat::Shortest => {
                let d = (0..=6).find(|&d| exact_with(v, d)).unwrap_or(6);
                TickFormat::Fixed(d).format(v)
            }
            TickFormat::Scientific(d) => {
                if v == 0.0 {
                    return "0".into();
                }
                let e = v.abs().log10().floor() as i32;
                let m = v / 10f64.powi(e);
                let power = format!("10{}", superscript(e));
                if (m.abs() - 1.0).abs() < 1e-9 {
                    if m < 0.0 {
                        format!("−{power}")
                    } else {
                        power
                    }
                } else {
                    format!("{m:.d$}×{power}").replace('-', "−")
                }
            }
        }
    }
}

fn exact_with(v: f64, decimals: usize) -> bool {
    let s = 10f64.powi(decimals as i32);
    ((v * s).round() - v * s).abs() < 1e-6 * (v * s).abs().max(1.0)
}

fn superscript(e: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for c in e.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c as usize - '0' as usize]);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_steps_are_1_2_5() {
        let t = linear_ticks(0.0, 20.0, 6);
        assert_eq!(t.major, vec![0.0, 5.0, 10.0, 15.0, 20.0]);
        // A narrow panel still gets three labels.
        let t = linear_ticks(-1.6, 1.7, 3);
        assert!(t.major.len() >= 3, "{:?}", t.major);
        let t = linear_ticks(-0.013, 0.021, 6);
        assert_eq!(t.major.first(), Some(&-0.01));
        assert!(t.major.contains(&0.0));
        // 0.1 steps stay exact decimals.
        let t = linear_ticks(0.0, 0.6, 6);
        assert_eq!(TickFormat::for_ticks(&t.major).format(t.major[3]), "0.3");
    }

    #[test]
    fn log_axes_label_1_2_5_and_decades() {
        let t = log_ticks(0.1, 20.0);
        assert_eq!(t.major, vec![0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0]);
        assert!(t.minor.contains(&3.0) && t.minor.contains(&0.9));
        let t = log_ticks(1e-9, 1e-2);
        assert_eq!(t.major.len(), 8);
        assert!(t.minor.contains(&5e-5));
        let t = log_ticks(1e-14, 1e-1);
        assert!(t.major.len() >= 4 && t.major.len() <= 8, "{:?}", t.major);
    }

    #[test]
    fn one_format_per_axis() {
        let f = TickFormat::for_ticks(&[0.0, 0.0005, 0.001, 0.0015]);
        assert_eq!(f, TickFormat::Fixed(4));
        assert_eq!(f.format(0.001), "0.0010");
        let f = TickFormat::for_ticks(&[1e-6, 1e-5, 1e-4]);
        assert_eq!(f.format(1e-5), "10⁻⁵");
        let f = TickFormat::for_log_ticks(&[0.05, 0.1, 20.0]);
        assert_eq!(
            (f.format(0.05), f.format(0.1), f.format(20.0)),
            ("0.05".into(), "0.1".into(), "20".into())
        );
        let f = TickFormat::for_ticks(&[2e-7, 5e-7]);
        assert_eq!(f.format(5e-7), "5×10⁻⁷");
        assert_eq!(TickFormat::Fixed(1).format(-0.04), "0.0");
        assert_eq!(TickFormat::Fixed(1).format(-1.5), "−1.5");
    }
}
