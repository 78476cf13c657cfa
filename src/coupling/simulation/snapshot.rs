//! The state of a [`Simulation`] as a flat `f64` vector, for FMU states: everything a
//! restored simulation needs to continue bit for bit.

use super::flutter_outputs::StabilityPoint;
use super::{
    fit_reduced_loads, free_stream, location_of, reduced_loads_centre, Inputs, LoadModel,
    ReducedLoads, Simulation, Stepper,
};
use crate::aerodynamics::loads::Resultants;
use crate::coupling::marching::full_order::FullNewmark;
use crate::coupling::marching::lti::LtiStepper;
use crate::coupling::marching::modal::{LoadEvaluations, ModalNewmark};
use crate::coupling::marching::newmark::{NewmarkParams, State};
use crate::coupling::stability::flutter_tracking::{
    Anchor, FlutterEstimate, FlutterTracker, TrackedPoint,
};

impl Simulation {
    /// Appends the dynamic state (everything that evolves after construction) as a flat
    /// list of numbers; [`Simulation::read_state`] restores it bitwise.
    pub fn write_state(&self, out: &mut Vec<f64>) {
        out.extend([
            self.time,
            self.inputs.mach,
            self.inputs.q,
            self.inputs.alpha,
            self.inputs.delta,
        ]);
        out.extend([
            self.stepper_inputs.mach,
            self.stepper_inputs.q,
            self.stepper_inputs.alpha,
            self.stepper_inputs.delta,
        ]);
        out.extend(
            self.state
                .u
                .iter()
                .chain(&self.state.v)
                .chain(&self.state.a)
                .chain(&self.state.lag),
        );
        out.push(self.correction.as_ref().map_or(0.0, |c| c.mach));
        let r = &self.resultants;
        out.extend([
            r.normal_force,
            r.axial_force,
            r.pitching_moment,
            r.hinge_moment,
        ]);
        let f = &self.flutter;
        match &f.anchor {
            None => out.extend([0.0; 5]),
            Some(a) => out.extend([
                1.0,
                a.mach,
                a.alpha,
                a.estimate.q_flutter.unwrap_or(-1.0),
                a.estimate.frequency_hz,
            ]),
        }
        match &f.point {
            None => out.extend([0.0; 14]),
            Some(p) => {
                out.extend([1.0, p.mach, p.alpha, p.q_flutter, p.frequency_hz]);
                out.extend([p.eigenvalue.re, p.eigenvalue.im, p.slope.re, p.slope.im]);
                out.extend(p.gradient);
                out.push(f64::from(u8::from(p.mach_known)));
            }
        }
        out.extend([f.searches as f64, f.trackings as f64]);
        match self.stability {
            None => out.extend([0.0; 15]),
            Some(p) => {
                let i = p.at;
                out.extend([1.0, i.mach, i.q, i.alpha, i.delta, p.zw, p.damping, p.lco]);
                out.extend(p.gradient);
                out.push(f64::from(u8::from(p.mach_known)));
            }
        }
        match &self.stepper {
            Stepper::Modal(m) => {
                out.push(m.params.dt);
                out.push(m.rate());
                if let Some((ka, ca)) = m.jacobians() {
                    out.push(1.0);
                    out.extend(ka.iter().chain(ca));
                } else {
                    out.push(0.0);
                }
                let r = &self.reduced;
                let (code, delta) = match r.fit {
                    None => (0.0, 0.0),
                    Some(Some(d)) => (1.0, d),
                    Some(None) => (2.0, 0.0),
                };
                out.extend([
                    m.evaluations.exact as f64,
                    m.evaluations.reduced as f64,
                    r.exact_at_condition as f64,
                    r.condition.0,
                    r.condition.1,
                    r.condition.2,
                    code,
                    delta,
                ]);
            }
            Stepper::Full(f) => out.push(f.params.dt),
            Stepper::Linear(l) => {
                out.push(l.dt);
                out.extend(l.transition.iter());
                out.extend(l.acceleration_rows.iter());
                out.extend(&l.x_eq);
            }
        }
    }

    /// Restores a state written by [`Simulation::write_state`] of a simulation with the same
    /// model and settings. On error `self` is unchanged.
    pub fn read_state(&mut self, data: &[f64]) -> Result<(), &'static str> {
        let mut pos = 0usize;
        let mut take = |k: usize| -> Result<Vec<f64>, &'static str> {
            let v = data
                .get(pos..pos + k)
                .ok_or("simulation state is truncated")?
                .to_vec();
            pos += k;
            Ok(v)
        };
        let head = take(9)?;
        let time = head[0];
        let inputs = Inputs {
            mach: head[1],
            q: head[2],
            alpha: head[3],
            delta: head[4],
        };
        let stepper_inputs = Inputs {
            mach: head[5],
            q: head[6],
            alpha: head[7],
            delta: head[8],
        };
        let len = self.state.u.len();
        let state = State {
            u: take(len)?,
            v: take(len)?,
            a: take(len)?,
            lag: take(self.state.lag.len())?,
        };
        let correction_mach = take(1)?[0];
        let mut stations = self.stations.clone();
        let correction = match (&self.correction, &mut stations) {
            (None, _) if correction_mach == 0.0 => None,
            (Some(c), _) if c.mach == correction_mach => Some(c.clone()),
            (Some(_), Some(table)) if correction_mach > 1.0 => {
                Some(table.at(&self.model, correction_mach).map_err(|_| {
                    "simulation state: the lifting-surface correction cannot be rebuilt"
                })?)
            }
            _ => {
                return Err(
                    "simulation state has an invalid lifting-surface correction Mach number",
                )
            }
        };
        let r = take(4)?;
        let resultants = Resultants {
            normal_force: r[0],
            axial_force: r[1],
            pitching_moment: r[2],
            hinge_moment: r[3],
        };
        let f = take(20)?;
        let count = |v: f64| {
            (v >= 0.0 && v.fract() == 0.0 && v < 2f64.powi(53))
                .then_some(v as u64)
                .ok_or("simulation state has an invalid flutter search count")
        };
        let flutter = FlutterTracker {
            anchor: (f[0] == 1.0).then(|| {
                let q_flutter = (f[3] >= 0.0).then_some(f[3]);
                Anchor {
                    mach: f[1],
                    alpha: f[2],
                    estimate: FlutterEstimate {
                        q_flutter,
                        location: location_of(q_flutter, f[1]),
                        frequency_hz: f[4],
                    },
                }
            }),
            point: (f[5] == 1.0).then(|| TrackedPoint {
                mach: f[6],
                alpha: f[7],
                q_flutter: f[8],
                frequency_hz: f[9],
                eigenvalue: nalgebra::Complex::new(f[10], f[11]),
                slope: nalgebra::Complex::new(f[12], f[13]),
                gradient: [f[14], f[15], f[16], f[17]],
                mach_known: f[18] == 1.0,
            }),
            searches: count(f[19])?,
            trackings: count(take(1)?[0])?,
        };
        let st = take(15)?;
        let stability = (st[0] == 1.0).then(|| StabilityPoint {
            at: Inputs {
                mach: st[1],
                q: st[2],
                alpha: st[3],
                delta: st[4],
            },
            zw: st[5],
            damping: st[6],
            lco: st[7],
            gradient: [st[8], st[9], st[10], st[11], st[12], st[13]],
            mach_known: st[14] == 1.0,
        });
        let fs = free_stream(&self.settings, inputs)
            .map_err(|_| "simulation state has an invalid flight condition")?;
        let ops = correction.as_ref().map(|c| c.operators(&fs));
        let n = self.model.mode_count();
        let dt = take(1)?[0];
        if !(dt.is_finite() && dt > 0.0) {
            return Err("simulation state has an invalid time step");
        }
        let mut reduced = self.reduced;
        let stepper = match &self.stepper {
            Stepper::Modal(m) => {
                let rate = take(1)?[0];
                if rate.is_nan() || rate < 0.0 {
                    return Err("simulation state has an invalid coupling convergence rate");
                }
                let jac = if take(1)?[0] == 1.0 {
                    Some((take(n * n)?, take(n * n)?))
                } else {
                    None
                };
                let params = NewmarkParams { dt, ..m.params };
                let mut stepper = ModalNewmark::new(
                    &self.model,
                    params,
                    jac.as_ref().map(|(a, b)| (a.as_slice(), b.as_slice())),
                )
                .with_correction(ops.clone());
                stepper.set_rate(rate);
                stepper.set_delta(inputs.delta);
                let r = take(8)?;
                let count = |v: f64| {
                    (v >= 0.0 && v.fract() == 0.0 && v < 2f64.powi(53))
                        .then_some(v as u64)
                        .ok_or("simulation state has an invalid load evaluation count")
                };
                stepper.evaluations = LoadEvaluations {
                    exact: count(r[0])?,
                    reduced: count(r[1])?,
                };
                let fit = match r[6] {
                    0.0 => None,
                    1.0 => Some(Some(r[7])),
                    2.0 => Some(None),
                    _ => return Err("simulation state has an invalid reduced-load status"),
                };
                reduced = ReducedLoads {
                    condition: (r[3], r[4], r[5]),
                    exact_at_condition: count(r[2])?,
                    fit,
                };
                if reduced.exact_at_condition > stepper.evaluations.exact {
                    return Err("simulation state has an invalid load evaluation count");
                }
                if let (Some(Some(delta)), LoadModel::Cubic { tolerance }) =
                    (fit, self.settings.load_model)
                {
                    // the model of this state's condition: this simulation's own if it is
                    // that one, else fitted again (the same model bit for bit)
                    let own = m
                        .reduced_loads()
                        .filter(|own| *own.free_stream() == fs && self.reduced.fit == fit)
                        .cloned();
                    let model = match own {
                        Some(own) => own,
                        None => reduced_loads_centre(&self.model, &fs, ops.as_ref(), delta)
                            .and_then(|centre| {
                                fit_reduced_loads(&self.model, &fs, &centre, tolerance)
                            })
                            .ok_or("simulation state: the reduced-order load model cannot be fitted again")?,
                    };
                    stepper.set_reduced_loads(Some(model));
                }
                Stepper::Modal(stepper)
            }
            Stepper::Full(f) => {
                let params = NewmarkParams { dt, ..f.params };
                let mut full = FullNewmark::new(&self.model, params)
                    .map_err(|_| "cannot factorise the full-order step matrix")?
                    .with_correction(ops);
                full.set_delta(inputs.delta);
                Stepper::Full(Box::new(full))
            }
            Stepper::Linear(l) => {
                let size = l.transition.nrows();
                let t = take(size * size)?;
                let rows = take(n * size)?;
                let x_eq = take(n)?;
                Stepper::Linear(LtiStepper::from_parts(
                    nalgebra::DMatrix::from_vec(size, size, t),
                    nalgebra::DMatrix::from_vec(n, size, rows),
                    x_eq,
                    dt,
                ))
            }
        };
        if pos != data.len() {
            return Err("simulation state has trailing data");
        }
        if !data.iter().all(|v| v.is_finite()) {
            return Err("simulation state holds non-finite values");
        }
        *self = Self {
            time,
            inputs,
            fs,
            state,
            stepper,
            resultants,
            flutter,
            stepper_inputs,
            stability,
            correction,
            stations,
            reduced,
            ..self.clone()
        };
        Ok(())
    }
}
