//! The seeds' time-domain figures as runs: Zhang 2016 Figs. 6, 8 and 11 and its semi-decoupled
//! design's equivalent transmissibility; seed 003's passive vs semi-active half car under sine
//! and step; seed 002's rig passive vs active. Each returns plain data (runs, extremes, the values
//! it had to assume); `report::time_domain` draws and tabulates them.

use ridelab::channel::{Input, Output};
use serde::Serialize;

use ridelab::channel::Channel;
use ridelab::error::{Error, Result};
use ridelab::lti::{close_static_loop, Realised};
use ridelab::model::{HalfCarDesign, Model, Vehicle};
use ridelab::time::control::ControllerSpec;
use ridelab::time::equivalent::{
    equivalent_transmissibility, EquivalentTransmissibility, HarmonicTest,
};
use ridelab::time::lift_off::{lift_offs_in, LiftOff};
use ridelab::time::response::{time_grid, TimeResponse};
use ridelab::time::road::RoadSignal;
use ridelab::time::scenario::{road_inputs, simulate_realised, RearRoad, Suspension};

/// Several labelled runs of one scenario, compared on the same outputs.
/// One figure's runs: several designs or controllers on one road.
#[derive(Debug, Clone, Serialize)]
pub struct RunSet {
    /// File stem, e.g. `fig8_pulse`.
    pub key: String,
    /// The figure's title.
    pub title: String,
    /// The road SPEC.
    pub road: String,
    /// The outputs plotted.
    pub outputs: Vec<String>,
    /// (label, response) per run.
    #[serde(skip)]
    pub runs: Vec<(String, TimeResponse)>,
    /// Max, min and RMS of every output of every run.
    pub extremes: Vec<Extremes>,
    /// Extremes are taken from this time on (past the start-up transient of a sine), s.
    pub extremes_from_s: f64,
    /// Values the paper does not give, with what was used.
    pub assumptions: Vec<String>,
    /// Where a run's wheel would leave the road (its total tyre load below zero).
    pub lift_off: Vec<RunLiftOff>,
}

/// A run's wheel leaving the road.
#[derive(Debug, Clone, Serialize)]
pub struct RunLiftOff {
    /// The run's label.
    pub run: String,
    /// Which tyre, when, how far.
    #[serde(flatten)]
    pub lift_off: LiftOff,
}

/// Max, min and RMS of one output of one run.
#[derive(Debug, Clone, Serialize)]
pub struct Extremes {
    /// The run's label.
    pub run: String,
    /// The output.
    pub output: String,
    /// Its unit.
    pub unit: String,
    /// Largest value.
    pub max: f64,
    /// When, s.
    pub time_of_max_s: f64,
    /// Smallest value.
    pub min: f64,
    /// When, s.
    pub time_of_min_s: f64,
    /// RMS over the run.
    pub rms: f64,
}

impl RunSet {
    fn new(
        key: &str,
        title: &str,
        road: &str,
        outputs: &[&str],
        runs: Vec<(String, TimeResponse)>,
        assumptions: Vec<String>,
        extremes_from_s: f64,
    ) -> Result<RunSet> {
        let outputs: Vec<String> = outputs.iter().map(|s| s.to_string()).collect();
        let mut extremes = Vec::new();
        for (label, r) in &runs {
            let k0 = r.time_s.partition_point(|&t| t < extremes_from_s);
            for o in &outputs {
                let i = r.channel_index(o)?;
                let v = &r.values[i][k0..];
                let (kmax, kmin) = (argmax(v, 1.0), argmax(v, -1.0));
                extremes.push(Extremes {
                    run: label.clone(),
                    output: o.clone(),
                    unit: r.channels[i].unit.to_string(),
                    max: v[kmax],
                    time_of_max_s: r.time_s[k0 + kmax],
                    min: v[kmin],
                    time_of_min_s: r.time_s[k0 + kmin],
                    rms: (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt(),
                });
            }
        }
        Ok(RunSet {
            key: key.into(),
            title: title.into(),
            road: road.into(),
            outputs,
            runs,
            extremes,
            extremes_from_s,
            assumptions,
            lift_off: Vec::new(),
        })
    }

    /// The set with every run's lift-offs found against `model`'s static tyre loads.
    fn watch_lift_off(mut self, model: &Model) -> Result<RunSet> {
        for (label, r) in &self.runs {
            for l in lift_offs_in(r, model.static_tyre_loads_n())? {
                self.lift_off.push(RunLiftOff {
                    run: label.clone(),
                    lift_off: l,
                });
            }
        }
        Ok(self)
    }

    /// The extremes of one run and output.
    pub fn extreme(&self, run: &str, output: &str) -> Option<&Extremes> {
        self.extremes
            .iter()
            .find(|e| e.run == run && e.output == output)
    }
}

fn argmax(v: &[f64], sign: f64) -> usize {
    (0..v.len())
        .max_by(|&a, &b| (sign * v[a]).total_cmp(&(sign * v[b])))
        .unwrap_or(0)
}

/// Appends a channel computed from the run's samples.
fn push_channel(r: &mut TimeResponse, ch: Channel, values: Vec<f64>) {
    r.channels.push(ch);
    r.values.push(values);
}

fn half_car(model: &Model) -> Result<&ridelab::model::HalfCar> {
    match &model.vehicle {
        Vehicle::HalfCar(h) => Ok(h),
        _ => Err(Error::argument(
            "model",
            &model.name,
            "these time figures need a half car",
        )),
    }
}

fn run(
    realised: &Realised,
    s: &Suspension,
    front: &str,
    rear: RearRoad,
    duration_s: f64,
    dt_s: f64,
) -> Result<TimeResponse> {
    let roads = road_inputs(realised.model, RoadSignal::parse(front)?, rear)?;
    simulate_realised(realised, s, roads, &time_grid(duration_s, dt_s)?)
}

/// Zhang's harmonic: 2.5 cm at 1.5 Hz on the front tyre (§5.1).
pub const ZHANG_SINE: &str = "sine:amp_m=0.025,freq_hz=1.5";
/// Zhang eq. (20) with its defaults (V_m = 2 cm, ω₀ = 10.4 rad/s, γ = 3).
pub const ZHANG_PULSE: &str = "pulse";
/// The outputs of Zhang's Figs. 8 and 11: a_g, a_φ, a_sf, a_sr, x_df, x_dr.
pub const ZHANG_PULSE_OUTPUTS: [&str; 6] = [
    "body_accel",
    "pitch_accel",
    "front_body_accel",
    "rear_body_accel",
    "front_travel",
    "rear_travel",
];

/// Fig. 6: the coupled car's damper forces F_df = c_sf (x_sf' − x_uf'), the coupled damping
/// force F_c = K_c φ'', F_sf = F_df + F_c and the rear F_dr, F_sr = F_dr − F_c (eqs. 6–9).
pub fn zhang_fig6(realised: &Realised) -> Result<RunSet> {
    let model = realised.model;
    let h = half_car(model)?;
    let mut r = run(
        realised,
        &Suspension::Design(Some("coupled".into())),
        ZHANG_SINE,
        RearRoad::Flat,
        4.0,
        0.001,
    )?;
    let kc = h.coupling_coefficient_kg_m();
    let scaled = |r: &TimeResponse, name: &str, k: f64| -> Result<Vec<f64>> {
        Ok(r.series(name)?.iter().map(|v| k * v).collect())
    };
    let fdf = scaled(&r, "front_travel_rate", h.front.damping_n_s_per_m)?;
    let fdr = scaled(&r, "rear_travel_rate", h.rear.damping_n_s_per_m)?;
    let fc = scaled(&r, "pitch_accel", kc)?;
    let fsf: Vec<f64> = fdf.iter().zip(&fc).map(|(a, b)| a + b).collect();
    let fsr: Vec<f64> = fdr.iter().zip(&fc).map(|(a, b)| a - b).collect();
    let n = |name: &'static str, desc: &'static str| Channel::new(name, "N", desc);
    push_channel(
        &mut r,
        n("f_df", "front damper force c_sf (x_sf' - x_uf')"),
        fdf,
    );
    push_channel(
        &mut r,
        n("f_c", "coupled damping force K_c pitch_accel"),
        fc,
    );
    push_channel(&mut r, n("f_sf", "front sprung-mass force F_df + F_c"), fsf);
    push_channel(
        &mut r,
        n("f_dr", "rear damper force c_sr (x_sr' - x_ur')"),
        fdr,
    );
    push_channel(&mut r, n("f_sr", "rear sprung-mass force F_dr - F_c"), fsr);
    RunSet::new(
        "fig6_forces",
        "Zhang Fig. 6: damper and coupled damping forces, coupled car, 2.5 cm at 1.5 Hz (front)",
        ZHANG_SINE,
        &["f_df", "f_c", "f_sf", "f_dr", "f_sr"],
        vec![("coupled".into(), r)],
        vec![],
        2.0,
    )?
    .watch_lift_off(model)
}

/// Fig. 8: the rounded pulse on the front tyre, coupled vs the two decoupled designs, 0–2 s.
pub fn zhang_fig8(realised: &Realised) -> Result<RunSet> {
    let model = realised.model;
    half_car(model)?;
    let runs = HalfCarDesign::ALL
        .iter()
        .map(|d| {
            let s = Suspension::Design(Some(d.name().into()));
            Ok((
                d.name().to_string(),
                run(realised, &s, ZHANG_PULSE, RearRoad::Flat, 2.0, 0.001)?,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    RunSet::new(
        "fig8_pulse",
        "Zhang Fig. 8: rounded pulse (eq. 20) on the front tyre, coupled vs decoupled",
        ZHANG_PULSE,
        &ZHANG_PULSE_OUTPUTS,
        runs,
        vec![],
        0.0,
    )?
    .watch_lift_off(model)
}

/// The semi-decoupled design of §5.4 (MR dampers on the wheels, Spencer 1997 parameters).
pub fn semi_decoupled() -> ControllerSpec {
    ControllerSpec::parse("mr-semi-decoupled").expect("the built-in SPEC parses")
}

/// What §5.4 leaves out, and what the semi-decoupled runs use instead.
pub fn semi_decoupled_assumptions() -> Vec<String> {
    vec![
        "MR damper parameters: not given by Zhang et al.; Spencer et al. (1997) published set (SI: c0a = 2100 N s/m, c1a = 28300 N s/m, alpha_a = 14000 N/m, alpha_b = 69500 N/(m V), gamma = beta = 3.63e6 1/m^2, A = 301, n = 2, eta = 190 1/s), accumulator preload dropped".into(),
        "MR command: Dyke's clipped-optimal rule, 0 or 2.25 V, decided at 1 kHz; 0 V whenever the desired force K_c pitch_accel would add energy".into(),
    ]
}

/// Fig. 11: the pulse again, 0–4 s, with the semi-decoupled MR design beside the others.
pub fn zhang_fig11(realised: &Realised) -> Result<RunSet> {
    let model = realised.model;
    half_car(model)?;
    let mut runs = Vec::new();
    for d in HalfCarDesign::ALL {
        let s = Suspension::Design(Some(d.name().into()));
        runs.push((
            d.name().to_string(),
            run(realised, &s, ZHANG_PULSE, RearRoad::Flat, 4.0, 0.001)?,
        ));
    }
    let mr = Suspension::Controller(semi_decoupled());
    runs.push((
        "semi_decoupled_mr".into(),
        run(realised, &mr, ZHANG_PULSE, RearRoad::Flat, 4.0, 0.001)?,
    ));
    RunSet::new(
        "fig11_semi_decoupled",
        "Zhang Fig. 11 setting, simulated (the paper's is a HIL test): coupled, decoupled, semi-decoupled MR",
        ZHANG_PULSE,
        &ZHANG_PULSE_OUTPUTS,
        runs,
        semi_decoupled_assumptions(),
        0.0,
    )?.watch_lift_off(model)
}

/// The semi-decoupled design's equivalent transmissibility (2.5 cm, front tyre) for T_g, T_sr
/// and T_df, to draw beside the linear designs' |H|.
pub fn zhang_semi_decoupled_equivalent(
    model: &Model,
    freq_hz: &[f64],
) -> Result<EquivalentTransmissibility> {
    half_car(model)?;
    equivalent_transmissibility(
        model,
        &Suspension::Controller(semi_decoupled()),
        &["body_disp", "rear_body_disp", "front_travel"],
        freq_hz,
        &HarmonicTest::default(),
    )
}

/// Seed 003 leaves the road and the semi-active limits out; these are the values used.
pub const THUAN_SINE: &str = "sine:amp_m=0.05,freq_hz=1";
/// Seed 003's step road (assumed).
pub const THUAN_STEP: &str = "step:height_m=0.05,start_s=0.5";
/// Seed 003's speed, m/s (assumed).
pub const THUAN_SPEED_M_S: f64 = 10.0;
/// Seed 003's skyhook controller (limits assumed).
pub const THUAN_CONTROLLER: &str = "skyhook:c_min=300,c_max=3000";
/// The per-axle quantities of seed 003's Tables 4–5.
pub const THUAN_OUTPUTS: [&str; 10] = [
    "body_disp",
    "front_body_disp",
    "rear_body_disp",
    "front_body_vel",
    "rear_body_vel",
    "front_body_accel",
    "rear_body_accel",
    "front_travel",
    "rear_travel",
    "front_travel_rate",
];

fn thuan_assumptions() -> Vec<String> {
    vec![
        format!("road: not given; sine '{THUAN_SINE}' and step '{THUAN_STEP}' on the front wheel, the rear on the same track {THUAN_SPEED_M_S} m/s later (wheelbase/speed)"),
        format!("semi-active limits: not given; '{THUAN_CONTROLLER}' (on-off skyhook per corner, an assumption: the thesis names its controller's inputs, sprung-mass and relative velocity, and its output, the damping, but not its rules; decided at 1 kHz)"),
    ]
}

/// Seed 003: passive vs on–off skyhook half car under its sine (and, with `step`, its step).
pub fn thuan(realised: &Realised, step: bool) -> Result<RunSet> {
    half_car(realised.model)?;
    let road = if step { THUAN_STEP } else { THUAN_SINE };
    let rear = || RearRoad::Delayed {
        speed_m_s: Some(THUAN_SPEED_M_S),
    };
    let dur = if step { 4.0 } else { 5.0 };
    let passive = run(
        realised,
        &Suspension::Design(None),
        road,
        rear(),
        dur,
        0.001,
    )?;
    let semi = Suspension::Controller(ControllerSpec::parse(THUAN_CONTROLLER)?);
    let semi = run(realised, &semi, road, rear(), dur, 0.001)?;
    let mut outputs = THUAN_OUTPUTS.to_vec();
    outputs.push("rear_travel_rate");
    RunSet::new(
        if step { "thuan_step" } else { "thuan_sine" },
        &format!(
            "Seed 003: passive vs semi-active half car, {}",
            if step { "step" } else { "sine" }
        ),
        road,
        &outputs,
        vec![("passive".into(), passive), ("semi_active".into(), semi)],
        thuan_assumptions(),
        if step { 0.0 } else { 2.0 },
    )?
    .watch_lift_off(realised.model)
}

/// Seed 002's cam: r(t) = 0.03 sin(ωt); the motor speed is not given, 3 Hz is used.
pub const PATIL_ROAD: &str = "sine:amp_m=0.03,freq_hz=3";
/// Seed 002's active skyhook gain, N s/m.
pub const PATIL_C_SKY: f64 = 500.0;

/// Seed 002: the lab rig passive vs ideal active skyhook, and both transmissibilities (exact
/// |H| of the closed loop and the harmonic-test equivalent of the integrated run).
pub fn patil(realised: &Realised, freq_hz: &[f64]) -> Result<RigStudy> {
    let model = realised.model;
    let Vehicle::QuarterCar(q) = &model.vehicle else {
        return Err(Error::argument(
            "model",
            &model.name,
            "the rig reproduction needs a quarter car",
        ));
    };
    let active = ControllerSpec::ActiveSkyhook {
        c_sky_n_s_per_m: PATIL_C_SKY,
    };
    let passive_run = run(
        realised,
        &Suspension::Design(None),
        PATIL_ROAD,
        RearRoad::Flat,
        2.0,
        0.0005,
    )?;
    let active_run = run(
        realised,
        &Suspension::Controller(active.clone()),
        PATIL_ROAD,
        RearRoad::Flat,
        2.0,
        0.0005,
    )?;
    let set = RunSet::new(
        "patil_rig",
        "Seed 002: lab rig, passive vs active (ideal skyhook actuator), cam 3 cm",
        PATIL_ROAD,
        &["body_disp", "body_accel", "travel", "tyre_deflection"],
        vec![("passive".into(), passive_run), ("active_skyhook".into(), active_run)],
        vec![
            "cam speed: not given; 3 Hz (below the rig's 4.7 Hz body mode)".into(),
            format!("active law: not given beyond position and velocity feedback; ideal skyhook F = -c_sky x_s' with c_sky = {PATIL_C_SKY} N s/m (about critical for the 8 kg body on 7 kN/m), passive damper kept"),
            "tyre stiffness: 70 kN/m assumed (see the model file)".into(),
        ],
        1.0,
    )?.watch_lift_off(model)?;
    // Exact transmissibility of both: the active loop is linear, so close it as a state space.
    let open = ridelab::lti::StateSpace::from_mechanical(&q.actuated_mechanical())?;
    let closed = close_static_loop(
        &open,
        &["actuator_force"],
        &["body_vel"],
        &faer::mat![[-PATIL_C_SKY]],
    )?;
    let passive = realised.system(None)?;
    let body = |sys: &ridelab::lti::StateSpace| -> Result<Vec<f64>> {
        let fr = ridelab::lti::freqresp(sys, freq_hz)?;
        Ok(fr
            .channel(Output("body_disp"), Input("road"))?
            .iter()
            .map(|z| z.norm())
            .collect())
    };
    let exact = vec![
        ("passive".to_string(), body(passive)?),
        ("active_skyhook".to_string(), body(&closed)?),
    ];
    let eq = equivalent_transmissibility(
        model,
        &Suspension::Controller(active),
        &["body_disp"],
        freq_hz,
        &HarmonicTest {
            amp_m: 0.03,
            integrate: true,
            ..HarmonicTest::default()
        },
    )?;
    Ok(RigStudy {
        runs: set,
        exact_body_transmissibility: exact,
        active_equivalent: eq,
        systems: vec![
            ("passive".to_string(), passive.clone()),
            ("active_skyhook".to_string(), closed),
        ],
    })
}

/// Seed 002's reproduction: the runs, |body_disp/road| of both designs on the test grid, and
/// the active design's harmonic-test equivalent of the same.
#[derive(Debug, Clone)]
pub struct RigStudy {
    /// The rig's time runs.
    pub runs: RunSet,
    /// (design, |body_disp/road|) on the test grid, from the linear loops.
    pub exact_body_transmissibility: Vec<(String, Vec<f64>)>,
    /// The active design's harmonic tests.
    pub active_equivalent: EquivalentTransmissibility,
    /// (design, its linear system: the passive rig and the closed active loop), for curves on
    /// any grid.
    pub systems: Vec<(String, ridelab::lti::StateSpace)>,
}
