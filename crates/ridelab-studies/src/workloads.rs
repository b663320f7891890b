//! The standard performance workloads, shared by `ridelab bench` (timed in-process on the
//! user's machine) and the criterion benches in `benches/`, and exported for
//! `benches/python_control.py` so both tools time the very same matrices.

use faer::c64;
use serde_json::{json, Value};

use ridelab::error::Result;
use ridelab::lti::fast_freqresp::{ResponsePath, ResponsePlan, Threads};
use ridelab::lti::random_system::random_stable;
use ridelab::lti::state_space::StateSpace;
use ridelab::model::variation::ModelTemplate;
use ridelab::model::Model;
use ridelab::road::RoadSpectrum;
use ridelab::sweep::{grid_points, MetricOptions, MetricSet, Sweep, Variation};
use ridelab::time::control::ControllerSpec;

/// The 10 outputs of the half-car workloads (Zhang's indexes plus travel and tyre loads).
pub const HALF_CAR_OUTPUTS: [&str; 10] = [
    "body_accel",
    "pitch_accel",
    "front_body_accel",
    "rear_body_accel",
    "front_travel",
    "rear_travel",
    "front_tyre_deflection",
    "rear_tyre_deflection",
    "front_tyre_load",
    "rear_tyre_load",
];

/// `points` linear frequencies from 0.01 to 20 Hz.
pub fn linear_grid(points: usize) -> Vec<f64> {
    (0..points)
        .map(|k| 0.01 + (20.0 - 0.01) * k as f64 / (points - 1) as f64)
        .collect()
}

/// Zhang Table 1, coupled, road_front/road_rear → [`HALF_CAR_OUTPUTS`].
pub fn half_car_system() -> Result<StateSpace> {
    let full = Model::zhang2016().state_space(Some("coupled"))?;
    full.select(&["road_front", "road_rear"], &HALF_CAR_OUTPUTS)
}

/// The Ali 2023 quarter car (road → all outputs).
pub fn quarter_car_system() -> Result<StateSpace> {
    let model = Model::from_json_str(
        include_str!("../../../data/ali2023_quarter_car.json"),
        "data/ali2023_quarter_car.json",
    )?;
    model.state_space(None)
}

/// The seeded random stable system of `random800_freqresp_1000`.
pub fn random800_system() -> StateSpace {
    random_stable(800, 2, 10, 1)
}

/// A frequency-response workload: a system, a grid and a preallocated output.
pub struct ResponseWorkload {
    /// The system.
    pub sys: StateSpace,
    /// The grid, Hz.
    pub freq_hz: Vec<f64>,
    out: Vec<c64>,
}

impl ResponseWorkload {
    /// `sys` on a linear grid of `points` to 20 Hz.
    pub fn new(sys: StateSpace, points: usize) -> ResponseWorkload {
        let m = sys.outputs().len() * sys.inputs().len();
        ResponseWorkload {
            sys,
            freq_hz: linear_grid(points),
            out: vec![c64::new(0.0, 0.0); points * m],
        }
    }

    /// One timed run: plan (factorise) and evaluate on the auto path; returns the path used.
    pub fn run(&mut self) -> Result<ResponsePath> {
        let plan = ResponsePlan::new(&self.sys, ResponsePath::Auto, self.freq_hz.len())?;
        plan.evaluate_into(&self.sys, &self.freq_hz, &mut self.out, Threads::Auto)?;
        Ok(plan.path())
    }
}

/// Front damping 600–1400 N s/m in 10 steps × front spring rate 12–22 kN/m in `per` steps.
fn damping_spring_grid(per: usize) -> [Variation; 2] {
    [
        Variation::Grid {
            key: "half_car.front.damping_n_s_per_m".into(),
            start: 600.0,
            stop: 1400.0,
            count: 10,
        },
        Variation::Grid {
            key: "half_car.front.spring_stiffness_n_per_m".into(),
            start: 12_000.0,
            stop: 22_000.0,
            count: per,
        },
    ]
}

/// `halfcar_sweep_1000`: 1 000 Table 1 variants (front and rear damping 600–1400 N s/m in 10
/// steps × spring rates 12–22 kN/m in 100 steps), each: modes + 400-point response + RMS on a
/// class C road at 20 m/s by Lyapunov.
pub fn half_car_sweep(designs_per_damping: usize) -> Result<Sweep> {
    let model = Model::zhang2016();
    let vars = damping_spring_grid(designs_per_damping);
    let mut points = grid_points(&vars)?;
    let mut keys: Vec<String> = vars.iter().map(|v| v.key().to_string()).collect();
    // The rear axle follows the front one.
    keys.push("half_car.rear.damping_n_s_per_m".into());
    keys.push("half_car.rear.spring_stiffness_n_per_m".into());
    for p in &mut points {
        let (c, k) = (p[0], p[1]);
        p.extend([c, k]);
    }
    Ok(Sweep {
        template: ModelTemplate::new(&model, "built-in Zhang 2016 model"),
        keys,
        points,
        design: Some("coupled".into()),
        options: MetricOptions {
            metrics: MetricSet {
                modes: true,
                peaks: true,
                rms: true,
                coupling: false,
            },
            freq_hz: (0..400).map(|k| 0.05 * (k + 1) as f64).collect(),
            road: RoadSpectrum::class('C')?,
            speed_m_s: 20.0,
            // the exact (Lyapunov) route this workload has always timed
            road_model: ridelab::analysis::random_response::RoadModel::Independent,
            time: None,
        },
    })
}

/// The matrices of a system as JSON (row-major nested arrays).
pub fn system_json(sys: &StateSpace) -> Value {
    let rows = |m: &faer::Mat<f64>| {
        (0..m.nrows())
            .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect::<Vec<f64>>())
            .collect::<Vec<_>>()
    };
    json!({"a": rows(sys.a()), "b": rows(sys.b()), "c": rows(sys.c()), "d": rows(sys.d()),
           "e": rows(sys.e()),
           "inputs": sys.inputs().iter().map(|c| &c.name).collect::<Vec<_>>(),
           "outputs": sys.outputs().iter().map(|c| &c.name).collect::<Vec<_>>()})
}

/// A time-domain workload: one 20 s run of Zhang's coupled half car under 2.5 cm at 1.5 Hz on
/// the front tyre, output every 1 ms (20 001 samples), by `route`.
#[derive(Debug, Clone, Copy)]
pub enum SimulateRoute {
    /// Exact first-order-hold discretisation (one matrix exponential, then a recurrence).
    Exact,
    /// The same car through the adaptive integrator (a semi-active damper with c_min = c_max =
    /// c_s, so the dynamics are identical): the in-run baseline for the exact route.
    Integrated,
    /// Zhang §5.4's semi-decoupled MR design (Bouc–Wen states, 1 kHz controller).
    MrSemiDecoupled,
}

/// Runs the time-domain workload and returns the number of samples written.
pub fn simulate_workload(route: SimulateRoute) -> Result<usize> {
    use ridelab::time::control::ControllerSpec;
    use ridelab::time::controlled::ControlledVehicle;
    use ridelab::time::scenario::{road_inputs, simulate, RearRoad, Suspension};
    use ridelab::time::{time_grid, RoadSignal};
    let model = Model::zhang2016();
    let road = RoadSignal::parse("sine:amp_m=0.025,freq_hz=1.5")?;
    let roads = road_inputs(&model, road, RearRoad::Flat)?;
    let time_s = time_grid(20.0, 0.001)?;
    let c = match &model.vehicle {
        ridelab::model::Vehicle::HalfCar(h) => h.front.damping_n_s_per_m,
        ridelab::model::Vehicle::QuarterCar(q) => q.damping_n_s_per_m,
        _ => unreachable!("the workload's model is Zhang's half car"),
    };
    let r = match route {
        SimulateRoute::Exact => simulate(&model, &Suspension::Design(None), roads, &time_s)?,
        // the integrator explicitly (the automatic choice would step this loop exactly)
        SimulateRoute::Integrated => {
            let spec = ControllerSpec::parse(&format!("skyhook:c_min={c},c_max={c}"))?;
            ControlledVehicle::new(&model, &spec, roads)?.simulate_integrated(&time_s, None)?
        }
        SimulateRoute::MrSemiDecoupled => simulate(
            &model,
            &Suspension::Controller(ControllerSpec::parse("mr-semi-decoupled")?),
            roads,
            &time_s,
        )?,
    };
    Ok(r.time_s.len())
}

/// The 8 outputs the 60 s road workloads write (as `benches/scipy_time.py` does).
pub const ISO60_OUTPUTS: [&str; 8] = [
    "body_accel",
    "pitch_accel",
    "front_travel",
    "rear_travel",
    "front_tyre_load",
    "rear_tyre_load",
    "front_wheel_accel",
    "rear_wheel_accel",
];

/// The road of the 60 s workloads: ISO 8608 class C at 20 m/s, seed 1, the rear on the
/// front's track.
pub const ISO60_ROAD: &str = "iso8608:class=C,speed_m_s=20,seed=1";

/// `halfcar_simulate_iso60_*`: 60 s of [`ISO60_ROAD`] at 1 ms, the 8 outputs formatted as CSV
/// into memory (what `ridelab simulate --out f.csv` writes); returns the bytes of CSV.
pub fn iso60_workload(controller: Option<&str>) -> Result<usize> {
    use ridelab::report::time_table::TimeCsv;
    use ridelab::time::control::ControllerSpec;
    use ridelab::time::scenario::{road_inputs, simulate_into, RearRoad, Suspension};
    use ridelab::time::{time_grid, RoadSignal};
    let model = Model::zhang2016();
    let road = RoadSignal::parse(ISO60_ROAD)?;
    let roads = road_inputs(&model, road, RearRoad::Delayed { speed_m_s: None })?;
    let time_s = time_grid(60.0, 0.001)?;
    let suspension = match controller {
        Some(spec) => Suspension::Controller(ControllerSpec::parse(spec)?),
        None => Suspension::Design(None),
    };
    let outputs: Vec<String> = ISO60_OUTPUTS.iter().map(|s| s.to_string()).collect();
    let mut bytes = 0;
    let mut csv = TimeCsv::new(|chunk: &str| {
        bytes += chunk.len();
        Ok(true)
    });
    simulate_into(&model, &suspension, roads, &time_s, &outputs, &mut csv)?;
    drop(csv);
    Ok(bytes)
}

/// `halfcar_equivalent_mr_21*`: the Zhang report's MR harmonic tests (21 frequencies, 3
/// outputs, settled to 1e-3), by the Rosenbrock-W scheme (`stiff_scheme`) or by Dormand–Prince,
/// the baseline timed in the same run; returns what the integrator did.
pub fn mr_equivalent_workload(
    stiff_scheme: bool,
) -> Result<ridelab::time::equivalent::HarmonicSolver> {
    use ridelab::time::equivalent::{equivalent_transmissibility, HarmonicTest};
    let eq = equivalent_transmissibility(
        &Model::zhang2016(),
        &ridelab::time::scenario::Suspension::Controller(crate::paper_runs::semi_decoupled()),
        &["body_disp", "rear_body_disp", "front_travel"],
        &crate::time_domain::equivalent_grid_hz(),
        &HarmonicTest {
            stiff_scheme,
            ..HarmonicTest::default()
        },
    )?;
    eq.solver.ok_or_else(|| {
        ridelab::error::Error::Numerical("the MR harmonic tests were not integrated".into())
    })
}

/// What `benches/scipy_time.py` needs to do the 60 s workloads itself: the coupled car with the
/// 8 outputs, the road's spectrum and FFT grid, and for the sampled skyhook the actuated plant
/// (road inputs, then one actuator per corner) with its 8 outputs and 4 velocity sensors.
pub fn iso60_export() -> Result<Value> {
    use ridelab::time::control::{ControllerSpec, DEFAULT_C_MAX, DEFAULT_C_MIN, DEFAULT_SAMPLE_HZ};
    use ridelab::time::controlled::ControlledVehicle;
    use ridelab::time::random_road::{FFT_NODE_SPACING_M, ISO8608_BAND_CYCLES_PER_M};
    use ridelab::time::road::RoadSignal;
    let model = Model::zhang2016();
    let ridelab::model::Vehicle::HalfCar(h) = &model.vehicle else {
        unreachable!("Table 1 is a half car")
    };
    let full = model.state_space(None)?;
    let inputs: Vec<&str> = full.inputs().iter().map(|c| &*c.name).collect();
    let sys = full.select(&inputs, &ISO60_OUTPUTS)?;
    let mut road = RoadSignal::parse(ISO60_ROAD)?;
    road.prepare(60.0)?;
    let RoadSignal::Random(p) = &road else {
        unreachable!("an iso8608 road")
    };
    let cv = ControlledVehicle::new(
        &model,
        &ControllerSpec::parse("skyhook")?,
        vec![road.clone(), RoadSignal::Flat],
    )?;
    let plant = cv.plant();
    let sensors = [
        "front_body_vel",
        "front_wheel_vel",
        "rear_body_vel",
        "rear_wheel_vel",
    ];
    let plant_outputs: Vec<&str> = ISO60_OUTPUTS.iter().chain(&sensors).copied().collect();
    let plant_inputs: Vec<&str> = plant.inputs().iter().map(|c| &*c.name).collect();
    let plant = plant.select(&plant_inputs, &plant_outputs)?;
    Ok(json!({
        "system": system_json(&sys),
        "wheelbase_m": h.wheelbase_m(),
        "speed_m_s": p.speed_m_s,
        "duration_s": 60.0,
        "dt_s": 0.001,
        "road": {"gd_n0_m3": p.spectrum.gd_n0_m3, "waviness": p.spectrum.waviness,
                 "n0_cycles_per_m": p.spectrum.n0_cycles_per_m,
                 "band_cycles_per_m": [ISO8608_BAND_CYCLES_PER_M.0, ISO8608_BAND_CYCLES_PER_M.1],
                 "node_spacing_m": FFT_NODE_SPACING_M,
                 "period_m": p.period_m()},
        "skyhook": {"plant": system_json(&plant), "c_min_n_s_per_m": DEFAULT_C_MIN,
                    "c_max_n_s_per_m": DEFAULT_C_MAX, "sample_hz": DEFAULT_SAMPLE_HZ}
    }))
}

/// `halfcar_time_sweep_1000`: `designs` Table 1 variants (front damping 600–1400 N s/m in 10
/// steps × front spring rate 12–22 kN/m), each simulated for 2 + 20 s on [`ISO60_ROAD`] under
/// `controller` (or the passive car), RMS and peaks of the default time outputs.
pub fn time_sweep(controller: Option<&str>, designs: usize) -> Result<Sweep> {
    use ridelab::time::metrics::TimeMetricOptions;
    use ridelab::time::RoadSignal;
    let model = Model::zhang2016();
    let per = designs.div_ceil(10).max(1);
    let vars = damping_spring_grid(per);
    let mut road = RoadSignal::parse(ISO60_ROAD)?;
    road.prepare(22.0)?;
    Ok(Sweep {
        template: ModelTemplate::new(&model, "built-in Zhang 2016 model"),
        keys: vars.iter().map(|v| v.key().to_string()).collect(),
        points: grid_points(&vars)?,
        design: None,
        options: MetricOptions {
            metrics: MetricSet {
                modes: false,
                peaks: false,
                rms: false,
                coupling: false,
            },
            freq_hz: vec![],
            road: RoadSpectrum::class('C')?,
            speed_m_s: 20.0,
            road_model: ridelab::analysis::random_response::RoadModel::default(),
            time: Some(TimeMetricOptions {
                controller: controller.map(ControllerSpec::parse).transpose()?,
                road,
                rear_delayed: true,
                settle_s: 2.0,
                duration_s: 20.0,
                dt_s: 0.001,
                outputs: vec![],
            }),
        },
    })
}
