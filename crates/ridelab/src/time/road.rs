//! Road inputs in the time domain — harmonic, step, Zhang's rounded pulse (eq. 20), bump or
//! pothole, ISO 8608 random profile, a delayed copy for the rear axle — and the `--road SPEC`
//! grammar. Every signal has an exact rate, because tyre damping and wheel-side dampers see
//! x_i' (no numerical differentiation). Road *spectra* live in `road`.

use std::collections::BTreeMap;
use std::f64::consts::{E, PI};

use crate::error::{Error, Result};
use crate::road::RoadSpectrum;
pub use crate::time::random_road::{RandomProfile, Synthesis, ISO8608_BAND_CYCLES_PER_M};

/// A road displacement under one tyre, m, as a function of time.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum RoadSignal {
    /// No excitation.
    Flat,
    /// `amp_m·sin(2π f (t − start) + phase)` from `start_s` on (0 before).
    Sine {
        /// Amplitude, m.
        amp_m: f64,
        /// Frequency, Hz.
        freq_hz: f64,
        /// Phase at the start, rad.
        phase_rad: f64,
        /// Start, s.
        start_s: f64,
    },
    /// A rise of `height_m` at `start_s`; over `rise_s` as a half-cosine (0 = a true jump).
    Step {
        /// Height, m.
        height_m: f64,
        /// Start of the rise, s.
        start_s: f64,
        /// Rise time, s.
        rise_s: f64,
    },
    /// Zhang eq. (20): x = 0.25·V_m·e²·(γω₀τ)²·e^(−γω₀τ), τ = t − start; peak V_m at τ = 2/(γω₀).
    Pulse {
        /// Peak height V_m, m.
        vm_m: f64,
        /// ω₀, rad/s.
        omega0_rad_s: f64,
        /// γ (the pulse's sharpness).
        gamma: f64,
        /// Start, s.
        start_s: f64,
    },
    /// A half-cosine bump (height > 0) or pothole (height < 0) of `length_m` crossed at `speed_m_s`.
    Bump {
        /// Height, m (< 0: a pothole).
        height_m: f64,
        /// Length along the road, m.
        length_m: f64,
        /// Crossing speed, m/s.
        speed_m_s: f64,
        /// When the wheel reaches it, s.
        start_s: f64,
    },
    /// Values at given times, linear in between (constant outside): the one road a first-order
    /// hold reproduces exactly.
    Table {
        /// The times, s (increasing).
        time_s: Vec<f64>,
        /// The displacements there, m.
        disp_m: Vec<f64>,
    },
    /// A random profile with an ISO 8608 spectrum and seeded phases (`time::random_road`).
    Random(RandomProfile),
    /// Another road `delay_s` later (the rear wheel on the front wheel's track).
    Delayed {
        /// The road followed.
        road: Box<RoadSignal>,
        /// How much later, s.
        delay_s: f64,
    },
}

impl RoadSignal {
    /// Displacement x_i(t), m.
    pub fn value(&self, t: f64) -> f64 {
        self.value_rate(t).0
    }

    /// Rate x_i'(t), m/s (the right-hand derivative at a kink; 0 across a true jump).
    pub fn rate(&self, t: f64) -> f64 {
        self.value_rate(t).1
    }

    /// (x_i(t), x_i'(t)).
    #[inline(always)]
    pub fn value_rate(&self, t: f64) -> (f64, f64) {
        match self {
            RoadSignal::Flat => (0.0, 0.0),
            RoadSignal::Sine {
                amp_m,
                freq_hz,
                phase_rad,
                start_s,
            } => {
                if t < *start_s {
                    return (0.0, 0.0);
                }
                let w = 2.0 * PI * freq_hz;
                let (s, c) = (w * (t - start_s) + phase_rad).sin_cos();
                (amp_m * s, amp_m * w * c)
            }
            RoadSignal::Step {
                height_m,
                start_s,
                rise_s,
            } => {
                let tau = t - start_s;
                if tau < 0.0 {
                    (0.0, 0.0)
                } else if tau >= *rise_s {
                    (*height_m, 0.0)
                } else {
                    let w = PI / rise_s;
                    (
                        height_m * 0.5 * (1.0 - (w * tau).cos()),
                        height_m * 0.5 * w * (w * tau).sin(),
                    )
                }
            }
            RoadSignal::Pulse {
                vm_m,
                omega0_rad_s,
                gamma,
                start_s,
            } => {
                let tau = t - start_s;
                if tau < 0.0 {
                    return (0.0, 0.0);
                }
                let k = gamma * omega0_rad_s;
                let s = k * tau;
                let g = 0.25 * vm_m * E * E;
                let decay = (-s).exp();
                (g * s * s * decay, g * k * s * (2.0 - s) * decay)
            }
            RoadSignal::Bump {
                height_m,
                length_m,
                speed_m_s,
                start_s,
            } => {
                let tau = t - start_s;
                let dur = length_m / speed_m_s;
                if tau < 0.0 || tau > dur {
                    return (0.0, 0.0);
                }
                let w = 2.0 * PI / dur;
                (
                    height_m * 0.5 * (1.0 - (w * tau).cos()),
                    height_m * 0.5 * w * (w * tau).sin(),
                )
            }
            RoadSignal::Table { time_s, disp_m } => table_value_rate(time_s, disp_m, t),
            RoadSignal::Random(p) => p.value_rate(t),
            RoadSignal::Delayed { road, delay_s } => road.value_rate(t - delay_s),
        }
    }

    /// Prepares the signal for evaluation on [0, t_end] (realises or tabulates random
    /// profiles long enough for the run).
    pub fn prepare(&mut self, t_end: f64) -> Result<()> {
        match self {
            RoadSignal::Random(p) => p.tabulate(t_end),
            RoadSignal::Delayed { road, .. } => road.prepare(t_end),
            _ => Ok(()),
        }
    }

    /// The vehicle speed the road was specified with, if any (for `--rear-road delayed`).
    pub fn speed_m_s(&self) -> Option<f64> {
        match self {
            RoadSignal::Bump { speed_m_s, .. } => Some(*speed_m_s),
            RoadSignal::Random(p) => Some(p.speed_m_s),
            RoadSignal::Delayed { road, .. } => road.speed_m_s(),
            _ => None,
        }
    }

    /// The left limit x_i(t⁻): differs from [`RoadSignal::value`] only at a true jump (a step
    /// with no rise time), so a first-order hold can reproduce the jump exactly.
    pub fn value_before(&self, t: f64) -> f64 {
        match self {
            RoadSignal::Step {
                height_m,
                start_s,
                rise_s,
            } if *rise_s == 0.0 => {
                if t <= *start_s {
                    0.0
                } else {
                    *height_m
                }
            }
            RoadSignal::Delayed { road, delay_s } => road.value_before(t - delay_s),
            _ => self.value(t),
        }
    }

    /// True when the signal and its rate are continuous everywhere (left limits are values).
    pub fn is_smooth(&self) -> bool {
        match self {
            RoadSignal::Flat | RoadSignal::Random(_) => true,
            RoadSignal::Delayed { road, .. } => road.is_smooth(),
            _ => false,
        }
    }

    /// The left limits (x_i(t⁻), x_i'(t⁻)): what a step ending at t sees (a cubic hold needs the
    /// rate before a kink, not after it).
    pub fn value_rate_before(&self, t: f64) -> (f64, f64) {
        match self {
            RoadSignal::Flat | RoadSignal::Random(_) => self.value_rate(t),
            RoadSignal::Sine { start_s, .. } | RoadSignal::Pulse { start_s, .. }
                if t <= *start_s =>
            {
                (0.0, 0.0)
            }
            RoadSignal::Sine { .. } | RoadSignal::Pulse { .. } => self.value_rate(t),
            RoadSignal::Step {
                height_m,
                start_s,
                rise_s,
            } => {
                let tau = t - start_s;
                if tau <= 0.0 {
                    (0.0, 0.0)
                } else if tau > *rise_s {
                    (*height_m, 0.0)
                } else {
                    self.value_rate(t)
                }
            }
            RoadSignal::Bump {
                length_m,
                speed_m_s,
                start_s,
                ..
            } => {
                let tau = t - start_s;
                if tau <= 0.0 || tau > length_m / speed_m_s {
                    (0.0, 0.0)
                } else {
                    self.value_rate(t)
                }
            }
            RoadSignal::Table { time_s, disp_m } => {
                let last = time_s.len() - 1;
                if t <= time_s[0] || t > time_s[last] {
                    return (
                        if t <= time_s[0] {
                            disp_m[0]
                        } else {
                            disp_m[last]
                        },
                        0.0,
                    );
                }
                // the segment that ends at or after t
                let k = time_s.partition_point(|&x| x < t).max(1);
                let slope = (disp_m[k] - disp_m[k - 1]) / (time_s[k] - time_s[k - 1]);
                (disp_m[k - 1] + slope * (t - time_s[k - 1]), slope)
            }
            RoadSignal::Delayed { road, delay_s } => road.value_rate_before(t - delay_s),
        }
    }

    /// Times in [0, t_end] where the signal or its rate jumps or kinks; an integrator stops
    /// there so that no step straddles one.
    pub fn breakpoints(&self, t_end: f64) -> Vec<f64> {
        let mut out = self.all_breakpoints();
        out.retain(|t| *t > 0.0 && *t < t_end);
        out
    }

    /// Every kink and jump, at any time: a delayed road's onset at t = 0 (a sine from rest) is
    /// a kink at its delay, inside the run, and must not be dropped with the original's t = 0.
    fn all_breakpoints(&self) -> Vec<f64> {
        match self {
            RoadSignal::Flat | RoadSignal::Random(_) => vec![],
            RoadSignal::Sine { start_s, .. } | RoadSignal::Pulse { start_s, .. } => vec![*start_s],
            RoadSignal::Step {
                start_s, rise_s, ..
            } => vec![*start_s, start_s + rise_s],
            RoadSignal::Bump {
                start_s,
                length_m,
                speed_m_s,
                ..
            } => vec![*start_s, start_s + length_m / speed_m_s],
            RoadSignal::Table { time_s, .. } => time_s.clone(),
            RoadSignal::Delayed { road, delay_s } => road
                .all_breakpoints()
                .into_iter()
                .map(|t| t + delay_s)
                .collect(),
        }
    }

    /// Parses a `--road` SPEC: `KIND[:key=value,...]`; see [`ROAD_GRAMMAR`].
    pub fn parse(spec: &str) -> Result<RoadSignal> {
        let (kind, mut keys) = parse_keyed(spec, "`road`")?;
        let road = match kind.as_str() {
            "flat" | "none" => RoadSignal::Flat,
            "sine" => RoadSignal::Sine {
                amp_m: keys.take_f64("amp_m", None, Rule::Displacement)?,
                freq_hz: keys.take_f64("freq_hz", None, Rule::Positive)?,
                phase_rad: keys
                    .take_f64("phase_deg", Some(0.0), Rule::Any)?
                    .to_radians(),
                start_s: keys.take_f64("start_s", Some(0.0), Rule::NonNegative)?,
            },
            "step" => RoadSignal::Step {
                height_m: keys.take_f64("height_m", None, Rule::Displacement)?,
                start_s: keys.take_f64("start_s", Some(0.0), Rule::NonNegative)?,
                rise_s: keys.take_f64("rise_s", Some(0.0), Rule::NonNegative)?,
            },
            "pulse" => RoadSignal::Pulse {
                vm_m: keys.take_f64("vm_m", Some(0.02), Rule::Displacement)?,
                omega0_rad_s: keys.take_f64("omega0_rad_s", Some(10.4), Rule::Positive)?,
                gamma: keys.take_f64("gamma", Some(3.0), Rule::Positive)?,
                start_s: keys.take_f64("start_s", Some(0.0), Rule::NonNegative)?,
            },
            "bump" | "pothole" => {
                let sign = if kind == "bump" { 1.0 } else { -1.0 };
                let size_key = if kind == "bump" {
                    "height_m"
                } else {
                    "depth_m"
                };
                let size = keys.take_f64(size_key, None, Rule::Positive)?;
                if size > MAX_ROAD_DISPLACEMENT_M {
                    return Err(Error::argument(
                        format!("`road.{size_key}`"),
                        size,
                        "must be a road displacement of at most 1000 m",
                    ));
                }
                RoadSignal::Bump {
                    height_m: sign * size,
                    length_m: keys.take_f64("length_m", None, Rule::Positive)?,
                    speed_m_s: keys.take_f64("speed_m_s", None, Rule::Positive)?,
                    start_s: keys.take_f64("start_s", Some(0.0), Rule::NonNegative)?,
                }
            }
            "iso8608" => {
                let class = keys.take_class()?;
                let speed = keys.take_f64("speed_m_s", Some(20.0), Rule::Positive)?;
                let seed = keys.take_f64("seed", Some(1.0), Rule::Count)? as u64;
                let waviness = keys.take_f64("waviness", Some(2.0), Rule::Positive)?;
                let spectrum = RoadSpectrum::class(class)?
                    .with_waviness(waviness)
                    .map_err(|_| {
                        Error::argument(
                            "`road.waviness`",
                            waviness,
                            "must be between 1 and 4 (ISO 8608 roads: about 1.5 to 3.5)",
                        )
                    })?;
                let waves = keys.take_optional_f64("waves")?;
                let synthesis = match (keys.take_text("synthesis").as_deref(), waves) {
                    (None, None) | (Some("fft"), None) => Synthesis::Fft,
                    (None | Some("cosines"), w) => Synthesis::Cosines {
                        waves: whole_waves(w.unwrap_or(2000.0))?,
                    },
                    (Some("fft"), Some(_)) => {
                        return Err(Error::argument(
                            "`road`",
                            spec,
                            "waves= sets the number of cosines: it goes with synthesis=cosines (the FFT places a line at every k/L)",
                        ))
                    }
                    (Some(other), _) => {
                        return Err(Error::argument(
                            "`road.synthesis`",
                            other,
                            "must be fft or cosines",
                        ))
                    }
                };
                RoadSignal::Random(RandomProfile::with_synthesis(
                    spectrum, speed, seed, synthesis,
                )?)
            }
            other => {
                return Err(Error::argument(
                    "`road`",
                    spec,
                    format!("unknown road kind '{other}' (available: {ROAD_KINDS})"),
                ))
            }
        };
        keys.finish(&kind)?;
        Ok(road)
    }
}

/// The largest road displacement a SPEC may give, m: a kilometre is far beyond any road, and
/// responses, which scale with it, stay far from overflow (a 1e306 m sine overflowed).
pub const MAX_ROAD_DISPLACEMENT_M: f64 = 1e3;

/// The road kinds `--road` accepts.
pub const ROAD_KINDS: &str = "flat, sine, step, pulse, bump, pothole, iso8608";

/// The `--road SPEC` grammar, as printed by `--help` and the README.
pub const ROAD_GRAMMAR: &str = "KIND[:key=value,...] with KIND one of \
flat; sine:amp_m=A,freq_hz=F[,phase_deg=0,start_s=0]; step:height_m=H[,start_s=0,rise_s=0]; \
pulse[:vm_m=0.02,omega0_rad_s=10.4,gamma=3,start_s=0] (Zhang eq. 20); \
bump:height_m=H,length_m=L,speed_m_s=V[,start_s=0]; pothole:depth_m=D,length_m=L,speed_m_s=V[,start_s=0]; \
iso8608[:class=C,speed_m_s=20,seed=1,waviness=2,synthesis=fft] (synthesis=cosines[,waves=2000]: the sum of cosines)";

/// A `waves=` count: a whole number (its range is checked by the synthesis).
fn whole_waves(w: f64) -> Result<usize> {
    if w.fract() != 0.0 || !(0.0..9.0e15).contains(&w) {
        return Err(Error::argument(
            "`road.waves`",
            w,
            "must be a whole number >= 0",
        ));
    }
    Ok(w as usize)
}

fn table_value_rate(time_s: &[f64], disp_m: &[f64], t: f64) -> (f64, f64) {
    let last = time_s.len() - 1;
    if t <= time_s[0] {
        return (disp_m[0], 0.0);
    }
    if t >= time_s[last] {
        return (disp_m[last], 0.0);
    }
    let k = time_s.partition_point(|&x| x <= t) - 1;
    let slope = (disp_m[k + 1] - disp_m[k]) / (time_s[k + 1] - time_s[k]);
    (disp_m[k] + slope * (t - time_s[k]), slope)
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum Rule {
    Any,
    /// A road displacement, |v| ≤ [`MAX_ROAD_DISPLACEMENT_M`].
    Displacement,
    Positive,
    NonNegative,
    /// A whole number ≥ 0.
    Count,
}

/// `KIND:key=value,...` after the kind is split off; keys are consumed so leftovers are errors.
#[derive(Debug)]
pub(crate) struct KeyedSpec {
    option: &'static str,
    spec: String,
    values: BTreeMap<String, String>,
    accepted: Vec<String>,
}

/// Splits `KIND[:k=v,...]`, refusing empty and repeated keys.
pub(crate) fn parse_keyed(spec: &str, option: &'static str) -> Result<(String, KeyedSpec)> {
    let spec_t = spec.trim();
    let (kind, rest) = match spec_t.split_once(':') {
        Some((k, r)) => (k.trim(), r),
        None => (spec_t, ""),
    };
    if kind.is_empty() {
        return Err(Error::argument(
            option,
            spec,
            "is empty: expected KIND[:key=value,...]",
        ));
    }
    let mut values = BTreeMap::new();
    for part in rest.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| Error::argument(option, spec, format!("'{part}' is not key=value")))?;
        if values
            .insert(k.trim().to_string(), v.trim().to_string())
            .is_some()
        {
            return Err(Error::argument(
                option,
                spec,
                format!("key '{}' given twice", k.trim()),
            ));
        }
    }
    Ok((
        kind.to_string(),
        KeyedSpec {
            option,
            spec: spec.to_string(),
            values,
            accepted: Vec::new(),
        },
    ))
}

impl KeyedSpec {
    pub(crate) fn take_f64(&mut self, key: &str, default: Option<f64>, rule: Rule) -> Result<f64> {
        self.accepted.push(key.to_string());
        let Some(text) = self.values.remove(key) else {
            return default.ok_or_else(|| {
                Error::argument(self.option, &self.spec, format!("needs {key}=..."))
            });
        };
        let name = format!("`{}.{key}`", self.option.trim_matches('`'));
        let v: f64 = text
            .parse()
            .map_err(|_| Error::argument(&name, &text, "is not a number"))?;
        let ok = v.is_finite()
            && match rule {
                Rule::Any => true,
                Rule::Displacement => v.abs() <= MAX_ROAD_DISPLACEMENT_M,
                Rule::Positive => v > 0.0,
                Rule::NonNegative => v >= 0.0,
                Rule::Count => v >= 0.0 && v.fract() == 0.0 && v < 9.0e15,
            };
        if !ok {
            let why = match rule {
                Rule::Any => "must be a finite number",
                Rule::Displacement => {
                    "must be a road displacement of at most 1000 m in size (responses scale with it)"
                }
                Rule::Positive => "must be a positive finite number",
                Rule::NonNegative => "must be zero or positive",
                Rule::Count => "must be a whole number >= 0",
            };
            return Err(Error::argument(&name, &text, why));
        }
        Ok(v)
    }

    /// A raw text value (for keys that are not numbers).
    pub(crate) fn take_text(&mut self, key: &str) -> Option<String> {
        self.accepted.push(key.to_string());
        self.values.remove(key)
    }

    /// A number that may be left out (no default).
    pub(crate) fn take_optional_f64(&mut self, key: &str) -> Result<Option<f64>> {
        if self.values.contains_key(key) {
            self.take_f64(key, None, Rule::Any).map(Some)
        } else {
            self.accepted.push(key.to_string());
            Ok(None)
        }
    }

    fn take_class(&mut self) -> Result<char> {
        self.accepted.push("class".to_string());
        let text = self.values.remove("class").unwrap_or_else(|| "C".into());
        let mut chars = text.chars();
        match (chars.next(), chars.next()) {
            (Some(c), None) => RoadSpectrum::class(c.to_ascii_uppercase())
                .map(|_| c.to_ascii_uppercase())
                .map_err(|_| {
                    Error::argument(
                        format!("`{}.class`", self.option.trim_matches('`')),
                        &text,
                        "must be one of A-H",
                    )
                }),
            _ => Err(Error::argument(
                format!("`{}.class`", self.option.trim_matches('`')),
                &text,
                "must be one of A-H",
            )),
        }
    }

    /// Errors on keys nobody took, naming the ones `kind` accepts.
    pub(crate) fn finish(self, kind: &str) -> Result<()> {
        if let Some(k) = self.values.keys().next() {
            return Err(Error::argument(
                self.option,
                &self.spec,
                format!(
                    "unknown key '{k}' for '{kind}' (accepted: {})",
                    if self.accepted.is_empty() {
                        "none".to_string()
                    } else {
                        self.accepted.join(", ")
                    }
                ),
            ));
        }
        Ok(())
    }
}
