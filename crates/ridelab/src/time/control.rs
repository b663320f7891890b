//! Controller laws for the seeds' controlled suspensions, as pure functions of the sensed
//! velocities, and the `--controller SPEC` grammar: semi-active skyhook / groundhook / hybrid
//! (seed 003's "logic controller"), ideal active skyhook and state feedback (seed 002's rig), and
//! Zhang §5.4's semi-decoupled MR dampers. The plant they act on lives in `time::controlled`.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::time::mr_damper::BoucWen;
use crate::time::road::{parse_keyed, Rule};

/// What drives the damper coefficient of a semi-active corner.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SemiActiveRule {
    /// c = c_max when the skyhook force would dissipate (v_body·v_rel > 0), else c_min.
    OnOff,
    /// c = clip(−F_desired / v_rel, c_min, c_max) when F_desired dissipates, else c_min.
    Continuous,
}

/// A semi-active damper: the desired force on the body is the hybrid blend
/// `F_d = −α c_sky v_body + (1 − α) c_gnd v_wheel` (α = 1 skyhook, α = 0 groundhook), realised
/// as `F = −c v_rel` with `c ∈ [c_min, c_max]`, so `F·v_rel = −c v_rel² ≤ 0` always.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SemiActive {
    /// On–off (c_min or c_max) or continuous (the desired force, clipped).
    pub rule: SemiActiveRule,
    /// The skyhook share α of the hybrid blend.
    pub alpha: f64,
    /// Skyhook gain c_sky, N s/m.
    pub c_sky_n_s_per_m: f64,
    /// Groundhook gain c_gnd, N s/m.
    pub c_gnd_n_s_per_m: f64,
    /// The damper's least coefficient, N s/m.
    pub c_min_n_s_per_m: f64,
    /// Its largest, N s/m.
    pub c_max_n_s_per_m: f64,
    /// Decision rate of the (digital) controller, Hz; 0 = ideal continuous-time switching at
    /// located guard crossings (which can chatter: an on–off rule has sliding modes).
    pub sample_hz: f64,
}

impl SemiActive {
    /// The desired force on the body, N (+ = up).
    pub fn desired_force(&self, v_body: f64, v_wheel: f64) -> f64 {
        -self.alpha * self.c_sky_n_s_per_m * v_body
            + (1.0 - self.alpha) * self.c_gnd_n_s_per_m * v_wheel
    }

    /// Guard whose sign says whether the desired force can be produced by a damper:
    /// negative (F_d·v_rel < 0) means it dissipates.
    pub fn guard(&self, v_body: f64, v_wheel: f64) -> f64 {
        self.desired_force(v_body, v_wheel) * (v_body - v_wheel)
    }

    /// The damping coefficient in use, given whether the desired force dissipates (held over a
    /// step, decided from [`SemiActive::guard`]).
    pub fn coefficient(&self, v_body: f64, v_wheel: f64, dissipative: bool) -> f64 {
        if !dissipative {
            return self.c_min_n_s_per_m;
        }
        match self.rule {
            SemiActiveRule::OnOff => self.c_max_n_s_per_m,
            SemiActiveRule::Continuous => {
                let v_rel = v_body - v_wheel;
                let want = -self.desired_force(v_body, v_wheel);
                // want/v_rel ≥ 0 in the dissipative case; |v_rel| → 0 saturates at c_max.
                if want.abs() >= self.c_max_n_s_per_m * v_rel.abs() {
                    self.c_max_n_s_per_m
                } else {
                    (want / v_rel).clamp(self.c_min_n_s_per_m, self.c_max_n_s_per_m)
                }
            }
        }
    }
}

/// Typed construction, the way a Rust caller builds a law (the `KIND:key=value` text is the
/// command line's and the model file's; [`ControllerSpec::parse`] gives the same values):
///
/// ```
/// use ridelab::time::control::{ControllerSpec, SemiActive};
/// let law: ControllerSpec = SemiActive::skyhook().c_min(200.0).c_max(2500.0).into();
/// assert_eq!(law, ControllerSpec::parse("skyhook:c_min=200,c_max=2500")?);
/// law.check()?;
/// let bad: ControllerSpec = SemiActive::skyhook().c_min(4000.0).into();
/// assert!(bad.check().unwrap_err().to_string().contains("`controller.c_min` = 4000"));
/// # Ok::<(), ridelab::Error>(())
/// ```
impl SemiActive {
    fn law(rule: SemiActiveRule, alpha: f64) -> SemiActive {
        SemiActive {
            rule,
            alpha,
            c_sky_n_s_per_m: DEFAULT_C_SKY,
            c_gnd_n_s_per_m: DEFAULT_C_SKY,
            c_min_n_s_per_m: DEFAULT_C_MIN,
            c_max_n_s_per_m: DEFAULT_C_MAX,
            sample_hz: DEFAULT_SAMPLE_HZ,
        }
    }

    /// On–off skyhook (α = 1): c_max while the skyhook force dissipates, else c_min; the
    /// defaults are c_min 300 and c_max 3000 N s/m, decided at 1 kHz.
    pub fn skyhook() -> SemiActive {
        Self::law(SemiActiveRule::OnOff, 1.0)
    }

    /// Continuous skyhook (α = 1, c_sky 2500 N s/m by default), clipped to [c_min, c_max].
    pub fn skyhook_continuous() -> SemiActive {
        Self::law(SemiActiveRule::Continuous, 1.0)
    }

    /// On–off groundhook (α = 0).
    pub fn groundhook() -> SemiActive {
        Self::law(SemiActiveRule::OnOff, 0.0)
    }

    /// Continuous groundhook (α = 0, c_gnd 2500 N s/m by default).
    pub fn groundhook_continuous() -> SemiActive {
        Self::law(SemiActiveRule::Continuous, 0.0)
    }

    /// The hybrid blend with skyhook share `alpha` in [0, 1].
    pub fn hybrid(alpha: f64, rule: SemiActiveRule) -> SemiActive {
        Self::law(rule, alpha)
    }

    /// The damper's least coefficient, N s/m.
    pub fn c_min(mut self, n_s_per_m: f64) -> SemiActive {
        self.c_min_n_s_per_m = n_s_per_m;
        self
    }

    /// The damper's largest coefficient, N s/m.
    pub fn c_max(mut self, n_s_per_m: f64) -> SemiActive {
        self.c_max_n_s_per_m = n_s_per_m;
        self
    }

    /// The skyhook gain, N s/m (used by the continuous rule).
    pub fn c_sky(mut self, n_s_per_m: f64) -> SemiActive {
        self.c_sky_n_s_per_m = n_s_per_m;
        self
    }

    /// The groundhook gain, N s/m (used by the continuous rule).
    pub fn c_gnd(mut self, n_s_per_m: f64) -> SemiActive {
        self.c_gnd_n_s_per_m = n_s_per_m;
        self
    }

    /// The decision rate, Hz; 0 = ideal continuous-time switching.
    pub fn sample_hz(mut self, hz: f64) -> SemiActive {
        self.sample_hz = hz;
        self
    }

    /// Refuses a law that cannot run, naming the key, the value and the rule (the same rules as
    /// [`ControllerSpec::parse`]).
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] for α outside [0, 1], a negative or non-finite gain or rate,
    /// a c_max that is not positive, or c_min above c_max.
    pub fn check(&self) -> Result<()> {
        let bad = |key: &str, v: f64, rule: String| {
            Err(Error::argument(format!("`controller.{key}`"), v, rule))
        };
        if !(self.alpha.is_finite() && (0.0..=1.0).contains(&self.alpha)) {
            return bad("alpha", self.alpha, "must lie in [0, 1]".into());
        }
        for (key, v) in [
            ("c_sky", self.c_sky_n_s_per_m),
            ("c_gnd", self.c_gnd_n_s_per_m),
            ("c_min", self.c_min_n_s_per_m),
            ("sample_hz", self.sample_hz),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(key, v, "must be zero or positive".into());
            }
        }
        let c_max = self.c_max_n_s_per_m;
        if !(c_max.is_finite() && c_max > 0.0) {
            return bad("c_max", c_max, "must be a positive finite number".into());
        }
        if self.c_min_n_s_per_m > c_max {
            return bad(
                "c_min",
                self.c_min_n_s_per_m,
                format!("must not exceed c_max = {c_max}"),
            );
        }
        Ok(())
    }
}

impl From<SemiActive> for ControllerSpec {
    fn from(law: SemiActive) -> ControllerSpec {
        ControllerSpec::SemiActive(law)
    }
}

/// What the controller SPEC asked for.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ControllerSpec {
    /// The model's passive dampers (the linear model; simulated exactly).
    Passive,
    /// A semi-active damper at each suspension corner, replacing the passive one.
    SemiActive(SemiActive),
    /// An actuator between body and wheel in parallel with the passive damper:
    /// `F = −c_sky v_body` (ideal active skyhook).
    ActiveSkyhook {
        /// The skyhook gain, N s/m.
        c_sky_n_s_per_m: f64,
    },
    /// An actuator per corner with `F = −K x` (K is actuators × states, states in the order
    /// `ridelab simulate --list-states` prints).
    StateFeedback {
        /// K, row-major.
        gains: Vec<f64>,
    },
    /// Zhang §5.4: MR dampers on the unsprung masses track F_uf = K_c φ'', F_ur = −K_c φ''.
    MrSemiDecoupled {
        /// The MR damper's parameters.
        damper: BoucWen,
        /// The tracking gain (None: the car's K_c), kg m.
        gain_kg_m: Option<f64>,
        /// The command's decision rate, Hz.
        sample_hz: f64,
    },
}

/// The controller kinds `--controller` accepts.
pub const CONTROLLER_KINDS: &str = "passive, skyhook, skyhook-continuous, groundhook, \
groundhook-continuous, hybrid, active-skyhook, state-feedback, mr-semi-decoupled";

/// The `--controller SPEC` grammar.
pub const CONTROLLER_GRAMMAR: &str = "KIND[:key=value,...] with KIND one of passive; \
skyhook[:c_min=300,c_max=3000,sample_hz=1000] (on-off; sample_hz=0: ideal switching); skyhook-continuous[:c_sky=2500,c_min=300,c_max=3000]; \
groundhook[:c_min,c_max]; groundhook-continuous[:c_gnd=2500,c_min,c_max]; \
hybrid[:alpha=0.5,c_sky=2500,c_gnd=2500,c_min,c_max,rule=continuous|on-off]; \
active-skyhook:c_sky=C; state-feedback:k=K1;K2;... (row-major, actuators x states); \
mr-semi-decoupled[:gain_kg_m=K_c,v_max=2.25,sample_hz=1000] (half car); damping in N s/m";

/// c_min and c_max when a SPEC leaves them out: seed 003 does not give them; these bracket the
/// 980–1000 N s/m passive dampers of seeds 000 and 003 by ~3× each way.
pub const DEFAULT_C_MIN: f64 = 300.0;
/// See [`DEFAULT_C_MIN`].
pub const DEFAULT_C_MAX: f64 = 3000.0;
/// Controller decision rate when a SPEC leaves it out, Hz: a 1 ms loop, as the seeds'
/// microcontroller and Simulink implementations run; damper valves respond in ~5–20 ms.
pub const DEFAULT_SAMPLE_HZ: f64 = 1000.0;
/// Skyhook and groundhook gains when a SPEC leaves them out, N s/m (assumed, stated in output).
pub const DEFAULT_C_SKY: f64 = 2500.0;

impl ControllerSpec {
    /// Parses a `--controller` SPEC ([`CONTROLLER_GRAMMAR`]); errors name the key and the rule.
    pub fn parse(spec: &str) -> Result<ControllerSpec> {
        let (kind, mut keys) = parse_keyed(spec, "`controller`")?;
        let semi = |rule, alpha: Option<f64>, keys: &mut crate::time::road::KeyedSpec| {
            let alpha = match alpha {
                Some(a) => a,
                None => keys.take_f64("alpha", Some(0.5), Rule::NonNegative)?,
            };
            let c_sky = if alpha > 0.0 && rule == SemiActiveRule::Continuous {
                keys.take_f64("c_sky", Some(DEFAULT_C_SKY), Rule::NonNegative)?
            } else {
                DEFAULT_C_SKY
            };
            let c_gnd = if alpha < 1.0 && rule == SemiActiveRule::Continuous {
                keys.take_f64("c_gnd", Some(DEFAULT_C_SKY), Rule::NonNegative)?
            } else {
                DEFAULT_C_SKY
            };
            let c_min = keys.take_f64("c_min", Some(DEFAULT_C_MIN), Rule::NonNegative)?;
            let c_max = keys.take_f64("c_max", Some(DEFAULT_C_MAX), Rule::Positive)?;
            let sample_hz =
                keys.take_f64("sample_hz", Some(DEFAULT_SAMPLE_HZ), Rule::NonNegative)?;
            // the ranges the keys alone cannot judge (alpha <= 1, c_min <= c_max) are the
            // typed law's own check
            let law = SemiActive {
                sample_hz,
                rule,
                alpha,
                c_sky_n_s_per_m: c_sky,
                c_gnd_n_s_per_m: c_gnd,
                c_min_n_s_per_m: c_min,
                c_max_n_s_per_m: c_max,
            };
            law.check()?;
            Ok::<_, Error>(ControllerSpec::SemiActive(law))
        };
        use SemiActiveRule::{Continuous, OnOff};
        let c = match kind.as_str() {
            "passive" => ControllerSpec::Passive,
            "skyhook" => semi(OnOff, Some(1.0), &mut keys)?,
            "skyhook-continuous" => semi(Continuous, Some(1.0), &mut keys)?,
            "groundhook" => semi(OnOff, Some(0.0), &mut keys)?,
            "groundhook-continuous" => semi(Continuous, Some(0.0), &mut keys)?,
            "hybrid" => {
                let rule = match keys.take_text("rule").as_deref() {
                    None | Some("continuous") => Continuous,
                    Some("on-off") => OnOff,
                    Some(other) => {
                        return Err(Error::argument(
                            "`controller.rule`",
                            other,
                            "must be continuous or on-off",
                        ))
                    }
                };
                semi(rule, None, &mut keys)?
            }
            "active-skyhook" => ControllerSpec::ActiveSkyhook {
                c_sky_n_s_per_m: keys.take_f64("c_sky", None, Rule::NonNegative)?,
            },
            "state-feedback" => {
                let text = keys.take_text("k").ok_or_else(|| {
                    Error::argument("`controller`", spec, "needs k=K1;K2;... (the gain row)")
                })?;
                let gains = text
                    .split(';')
                    .map(|g| {
                        g.trim()
                            .parse::<f64>()
                            .ok()
                            .filter(|v| v.is_finite())
                            .ok_or_else(|| {
                                Error::argument("`controller.k`", g, "is not a finite number")
                            })
                    })
                    .collect::<Result<Vec<f64>>>()?;
                ControllerSpec::StateFeedback { gains }
            }
            "mr-semi-decoupled" => {
                let mut damper = BoucWen::SPENCER_1997;
                damper.v_max = keys.take_f64("v_max", Some(damper.v_max), Rule::Positive)?;
                let gain = keys.take_optional_f64("gain_kg_m")?;
                let sample_hz = keys.take_f64("sample_hz", Some(1000.0), Rule::Positive)?;
                ControllerSpec::MrSemiDecoupled {
                    damper,
                    gain_kg_m: gain,
                    sample_hz,
                }
            }
            other => {
                return Err(Error::argument(
                    "`controller`",
                    spec,
                    format!("unknown controller '{other}' (available: {CONTROLLER_KINDS})"),
                ))
            }
        };
        keys.finish(&kind)?;
        Ok(c)
    }

    /// Refuses a law that cannot run, whichever way it was built (typed, or parsed), naming
    /// the key, the value and the rule; [`ControlledVehicle::new`](crate::time::controlled::ControlledVehicle::new)
    /// calls it first.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`]: see [`SemiActive::check`]; a negative or non-finite c_sky of
    /// the active skyhook; an empty or non-finite gain row; an MR law's non-positive sample
    /// rate or v_max, or a non-finite gain.
    pub fn check(&self) -> Result<()> {
        let bad = |key: &str, v: f64, rule: &str| {
            Err(Error::argument(format!("`controller.{key}`"), v, rule))
        };
        match self {
            ControllerSpec::Passive => Ok(()),
            ControllerSpec::SemiActive(s) => s.check(),
            ControllerSpec::ActiveSkyhook { c_sky_n_s_per_m: c }
                if !(c.is_finite() && *c >= 0.0) =>
            {
                bad("c_sky", *c, "must be zero or positive")
            }
            ControllerSpec::ActiveSkyhook { .. } => Ok(()),
            ControllerSpec::StateFeedback { gains } if gains.is_empty() => Err(Error::argument(
                "`controller.k`",
                "(none)",
                "needs the gain row K1;K2;...",
            )),
            ControllerSpec::StateFeedback { gains } => {
                match gains.iter().find(|g| !g.is_finite()) {
                    Some(g) => bad("k", *g, "is not a finite number"),
                    None => Ok(()),
                }
            }
            ControllerSpec::MrSemiDecoupled {
                damper,
                gain_kg_m,
                sample_hz,
            } => {
                if !(sample_hz.is_finite() && *sample_hz > 0.0) {
                    return bad("sample_hz", *sample_hz, "must be a positive finite number");
                }
                if !(damper.v_max.is_finite() && damper.v_max > 0.0) {
                    return bad("v_max", damper.v_max, "must be a positive finite number");
                }
                match gain_kg_m {
                    Some(g) if !g.is_finite() => bad("gain_kg_m", *g, "must be a finite number"),
                    _ => Ok(()),
                }
            }
        }
    }

    /// The kind's name as the `--controller` grammar spells it (`skyhook`, `hybrid`,
    /// `mr-semi-decoupled`, ...), read from the law itself.
    pub fn kind_name(&self) -> &'static str {
        match self {
            ControllerSpec::Passive => "passive",
            ControllerSpec::SemiActive(s) => match (s.alpha, s.rule) {
                (1.0, SemiActiveRule::OnOff) => "skyhook",
                (1.0, SemiActiveRule::Continuous) => "skyhook-continuous",
                (0.0, SemiActiveRule::OnOff) => "groundhook",
                (0.0, SemiActiveRule::Continuous) => "groundhook-continuous",
                _ => "hybrid",
            },
            ControllerSpec::ActiveSkyhook { .. } => "active-skyhook",
            ControllerSpec::StateFeedback { .. } => "state-feedback",
            ControllerSpec::MrSemiDecoupled { .. } => "mr-semi-decoupled",
        }
    }

    /// The numeric parameters [`ControllerSpec::with_parameters`] sets, by the grammar's key
    /// names: a semi-active law's `alpha`, gains (`c_sky`, `c_gnd` for a continuous rule),
    /// `c_min`, `c_max`, `sample_hz`; the active skyhook's `c_sky`; the MR law's `v_max`,
    /// `gain_kg_m`, `sample_hz`.
    pub fn parameter_names(&self) -> &'static [&'static str] {
        match self {
            ControllerSpec::SemiActive(s) if s.rule == SemiActiveRule::Continuous => {
                &["alpha", "c_sky", "c_gnd", "c_min", "c_max", "sample_hz"]
            }
            ControllerSpec::SemiActive(_) => &["alpha", "c_min", "c_max", "sample_hz"],
            ControllerSpec::ActiveSkyhook { .. } => &["c_sky"],
            ControllerSpec::MrSemiDecoupled { .. } => &["v_max", "gain_kg_m", "sample_hz"],
            ControllerSpec::Passive | ControllerSpec::StateFeedback { .. } => &[],
        }
    }

    /// The same law with numeric parameters set by name (a sweep's `controller.KEY` values;
    /// the prefix may be left on), checked as a whole afterwards.
    ///
    /// ```
    /// use ridelab::time::control::{ControllerSpec, SemiActive};
    /// let base = ControllerSpec::from(SemiActive::skyhook());
    /// let law = base.with_parameters(&[("controller.c_max", 3500.0), ("c_min", 200.0)])?;
    /// let ControllerSpec::SemiActive(s) = law else { unreachable!() };
    /// assert_eq!((s.c_min_n_s_per_m, s.c_max_n_s_per_m), (200.0, 3500.0));
    /// assert!(base.with_parameters(&[("c_sky", 1.0)]).is_err()); // an on-off law has no c_sky
    /// # Ok::<(), ridelab::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] naming `controller.KEY` for a key the law does not have, a
    /// gain the resulting blend does not use (`c_sky` at α = 0, `c_gnd` at α = 1), or a value
    /// [`ControllerSpec::check`] refuses.
    pub fn with_parameters(&self, assignments: &[(&str, f64)]) -> Result<ControllerSpec> {
        // the grammar's key names, the sweep's `controller.` prefix taken off once
        let assignments: Vec<(&str, f64)> = assignments
            .iter()
            .map(|&(k, v)| {
                let k = k
                    .strip_prefix(crate::time::metrics::CONTROLLER_KEY_PREFIX)
                    .unwrap_or(k);
                (k, v)
            })
            .collect();
        let mut law = self.clone();
        for &(key, value) in &assignments {
            if !self.parameter_names().contains(&key) {
                let accepted = self.parameter_names().join(", ");
                return Err(Error::argument(
                    format!("`controller.{key}`"),
                    value,
                    format!(
                        "unknown key '{key}' for '{}' (accepted: {})",
                        self.kind_name(),
                        if accepted.is_empty() {
                            "none"
                        } else {
                            &accepted
                        }
                    ),
                ));
            }
            match &mut law {
                ControllerSpec::SemiActive(s) => match key {
                    "alpha" => s.alpha = value,
                    "c_sky" => s.c_sky_n_s_per_m = value,
                    "c_gnd" => s.c_gnd_n_s_per_m = value,
                    "c_min" => s.c_min_n_s_per_m = value,
                    "c_max" => s.c_max_n_s_per_m = value,
                    _ => s.sample_hz = value,
                },
                ControllerSpec::ActiveSkyhook { c_sky_n_s_per_m } => *c_sky_n_s_per_m = value,
                ControllerSpec::MrSemiDecoupled {
                    damper,
                    gain_kg_m,
                    sample_hz,
                } => match key {
                    "v_max" => damper.v_max = value,
                    "gain_kg_m" => *gain_kg_m = Some(value),
                    _ => *sample_hz = value,
                },
                ControllerSpec::Passive | ControllerSpec::StateFeedback { .. } => {}
            }
        }
        if let ControllerSpec::SemiActive(s) = &law {
            // a gain the blend multiplies by zero would be a swept column that changes nothing
            for &(key, value) in &assignments {
                let unused = match key {
                    "c_sky" => s.alpha == 0.0,
                    "c_gnd" => s.alpha == 1.0,
                    _ => false,
                };
                if unused {
                    return Err(Error::argument(
                        format!("`controller.{key}`"),
                        value,
                        format!(
                            "has no effect on this law (alpha = {}: {})",
                            s.alpha,
                            if s.alpha == 0.0 {
                                "pure groundhook"
                            } else {
                                "pure skyhook"
                            }
                        ),
                    ));
                }
            }
        }
        law.check()?;
        Ok(law)
    }

    /// A short label for plots and tables.
    pub fn label(&self) -> String {
        match self {
            ControllerSpec::Passive => "passive".into(),
            ControllerSpec::SemiActive(s) => {
                let kind = match (s.alpha, s.rule) {
                    (1.0, SemiActiveRule::OnOff) => "on-off skyhook".to_string(),
                    (0.0, SemiActiveRule::OnOff) => "on-off groundhook".to_string(),
                    (1.0, SemiActiveRule::Continuous) => {
                        format!("continuous skyhook c_sky={}", s.c_sky_n_s_per_m)
                    }
                    (0.0, SemiActiveRule::Continuous) => {
                        format!("continuous groundhook c_gnd={}", s.c_gnd_n_s_per_m)
                    }
                    (a, _) => format!("hybrid alpha={a}"),
                };
                format!(
                    "semi-active {kind}, c in [{}, {}] N s/m",
                    s.c_min_n_s_per_m, s.c_max_n_s_per_m
                )
            }
            ControllerSpec::ActiveSkyhook { c_sky_n_s_per_m } => {
                format!("active skyhook c_sky={c_sky_n_s_per_m} N s/m")
            }
            ControllerSpec::StateFeedback { .. } => "state feedback".into(),
            ControllerSpec::MrSemiDecoupled { .. } => {
                "semi-decoupled, MR dampers (Zhang 5.4)".into()
            }
        }
    }
}

/// Zhang §5.4's command for one MR damper: zero when the desired wheel force would have to add
/// energy (`desired_on_wheel · stroke_rate ≥ 0`), else Dyke's clipped-optimal rule on the
/// resisting forces. Forces on the wheel, + = up; stroke = wheel − road.
pub fn mr_command(
    damper: &BoucWen,
    desired_on_wheel: f64,
    measured_on_wheel: f64,
    stroke_rate: f64,
) -> f64 {
    if desired_on_wheel * stroke_rate < 0.0 {
        damper.clipped_optimal(-desired_on_wheel, -measured_on_wheel)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Setting a parameter on the typed law gives what the grammar gives for the same SPEC
    /// text with the key written in: two routes to one law.
    #[test]
    fn with_parameters_equals_the_spec_with_the_key_written_in() {
        let cases: [(&str, &[&str]); 8] = [
            ("skyhook", &["alpha", "c_min", "c_max", "sample_hz"]),
            (
                "skyhook-continuous",
                &["c_sky", "c_min", "c_max", "sample_hz"],
            ),
            ("groundhook", &["c_min", "c_max", "sample_hz"]),
            ("groundhook-continuous", &["c_gnd", "c_min", "c_max"]),
            (
                "hybrid",
                &["alpha", "c_sky", "c_gnd", "c_min", "c_max", "sample_hz"],
            ),
            (
                "hybrid:rule=on-off",
                &["alpha", "c_min", "c_max", "sample_hz"],
            ),
            ("active-skyhook:c_sky=2000", &["c_sky"]),
            ("mr-semi-decoupled", &["v_max", "gain_kg_m", "sample_hz"]),
        ];
        let mut rng = crate::rng::SplitMix64::new(35);
        for (base, keys) in cases {
            let typed = ControllerSpec::parse(base).unwrap();
            for &key in keys {
                for _ in 0..5 {
                    let v = match key {
                        "alpha" => 0.05 + 0.9 * rng.uniform(),
                        "c_min" => 300.0 * rng.uniform(),
                        "c_max" => 3000.0 + 3000.0 * rng.uniform(),
                        _ => 1.0 + 5000.0 * rng.uniform(),
                    };
                    let sep = if base.contains(':') { ',' } else { ':' };
                    let text = if key == "alpha" && !base.starts_with("hybrid") {
                        // the grammar has no alpha on skyhook: a blend is a hybrid
                        format!("hybrid:rule=on-off,alpha={v}")
                    } else if base.contains(&format!("{key}=")) {
                        format!("{}:{key}={v}", base.split(':').next().unwrap())
                    } else {
                        format!("{base}{sep}{key}={v}")
                    };
                    let want = ControllerSpec::parse(&text).unwrap();
                    let got = typed.with_parameters(&[(&format!("controller.{key}"), v)]);
                    assert_eq!(got.unwrap(), want, "{text}");
                }
            }
        }
    }

    #[test]
    fn with_parameters_refuses_what_the_law_does_not_have_or_use() {
        let cases = [
            (
                "skyhook",
                "c_sky",
                1000.0,
                "unknown key 'c_sky' for 'skyhook'",
            ),
            ("skyhook-continuous", "c_gnd", 1000.0, "has no effect"),
            ("groundhook-continuous", "c_sky", 1000.0, "has no effect"),
            ("state-feedback:k=1;2;3;4", "k", 1.0, "accepted: none"),
            ("passive", "c_min", 1.0, "unknown key 'c_min' for 'passive'"),
            ("skyhook", "c_min", 5000.0, "must not exceed c_max"),
            ("mr-semi-decoupled", "sample_hz", 0.0, "positive"),
            ("hybrid", "alpha", 1.5, "[0, 1]"),
        ];
        for (base, key, v, want) in cases {
            let e = ControllerSpec::parse(base)
                .unwrap()
                .with_parameters(&[(key, v)])
                .unwrap_err()
                .to_string();
            assert!(e.contains(want) && e.contains(key), "{base} {key}: {e}");
        }
    }
}
