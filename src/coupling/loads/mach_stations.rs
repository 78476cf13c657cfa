//! The lifting-surface correction tabulated at Mach stations and interpolated, so that the
//! loads are continuous and cheap in Mach number (lifting-surface.md, "Time domain": the
//! correction depends on M only, not on q∞).
//!
//! A table is anchored at the Mach number it is started at, M₀, with stations uniform in
//! s = ln β, β = √(M² − 1): s_i = s₀ + i Δs ([`STATION_SPACING`]), so that they crowd
//! where the correction varies fast (its terms go as 1/β and with the Mach-cone angle;
//! ΔM = β² Δs / M: 0.05 at M 1.3, 0.17 at M 2.2, 0.32 at M 3.5). Every station is a [`ModalCorrection`] built
//! with the lag roots γ_l of M₀ ([`ModalCorrection::with_lag_roots`]), so that the lag
//! states x_l (ẋ_l = −(γ_l U/b) x_l + ẋ) mean the same at every station and the fit's
//! coefficient matrices A₀, A₁, A₂, A_{2+l} can be blended. Between stations s_i and
//! s_{i+1}, at t = (s − s_i)/Δs, the coefficients are the cubic Hermite interpolation with
//! the central-difference slopes of the stations (Catmull–Rom; the four stations
//! i − 1 … i + 2, moved up next to the lowest valid station, [`LOWEST_STATION_MACH`]):
//!
//! A(s) = ½ [2A_i + (A_{i+1} − A_{i−1}) t + (2A_{i−1} − 5A_i + 4A_{i+1} − A_{i+2}) t²
//!        + (−A_{i−1} + 3A_i − 3A_{i+1} + A_{i+2}) t³],
//!
//! continuous in M with a continuous slope (so the loads' derivative in Mach,
//! [`MachStations::slope_at`], is defined at the stations too), with an error O(Δs³)
//! (measured against fresh builds in the module's tests). At a station itself the station's own correction
//! is returned (bit for bit the correction of [`ModalCorrection::for_model`] at M₀), and
//! only that station is built. Stations are built when the flight first needs them and
//! kept; the interpolated correction at a Mach number is a function of M alone (not of the
//! order in which stations were built), so a restored FMU state reproduces it bit for bit.
//!
//! The built stations are a cache shared by every clone of a table (an FMU state taken
//! with `fmi2GetFMUstate`, the trial copy of a step, the simulation
//! [`crate::coupling::simulation::Simulation::restart`] starts at the same M₀): a station built after a state was saved is not built again when that state
//! is restored and the flight crosses the same Mach numbers again (a master that retries a
//! step, a Monte-Carlo campaign that rewinds). Sharing changes no value, only which builds
//! are spent; the cache belongs to one fin's model (no global state).

use crate::coupling::loads::correction::{CorrectionError, ModalCorrection};
use crate::coupling::model::aeroelastic::AeroelasticModel;
use std::collections::BTreeMap;
use std::ops::Add;
use std::sync::{Arc, Mutex, MutexGuard};

/// Spacing Δs of the Mach stations in s = ln √(M² − 1).
pub const STATION_SPACING: f64 = 0.1;

/// s = ln β = ln √(M² − 1) of Mach `mach` (> 1).
fn log_beta(mach: f64) -> f64 {
    0.5 * (mach * mach - 1.0).ln()
}

/// The Mach number of s = ln β.
fn mach_of(s: f64) -> f64 {
    (2.0 * s).exp().add(1.0).sqrt()
}

/// Lowest Mach number of a station used for interpolation: below it the correction
/// varies too fast (β → 0) for the stations' spacing; the stencil moves up instead.
pub const LOWEST_STATION_MACH: f64 = 1.05;

/// The correction of one model at stations in Mach number (module docs).
#[derive(Clone, Debug)]
pub struct MachStations {
    origin: f64,
    static_temperature: Option<f64>,
    roots: Vec<f64>,
    stations: Arc<Mutex<BTreeMap<i64, Arc<ModalCorrection>>>>,
}

impl MachStations {
    /// The table of `model` anchored at `mach` (the station M₀ built), None with strip
    /// aerodynamics.
    pub fn new(
        model: &AeroelasticModel,
        mach: f64,
        static_temperature: Option<f64>,
    ) -> Result<Option<Self>, CorrectionError> {
        // station 0 is the plain correction; its lag roots are the table's
        let Some(origin) = ModalCorrection::for_model(model, mach, static_temperature)? else {
            return Ok(None);
        };
        Ok(Some(Self {
            origin: mach,
            static_temperature,
            roots: origin.fit.lags.clone(),
            stations: Arc::new(Mutex::new(BTreeMap::from([(0, Arc::new(origin))]))),
        }))
    }

    /// The Mach number M₀ the stations are anchored at.
    pub fn origin(&self) -> f64 {
        self.origin
    }

    /// The static temperature the stations were built for \[K\] (None: the standard
    /// atmosphere).
    pub fn static_temperature(&self) -> Option<f64> {
        self.static_temperature
    }

    /// The lag roots γ_l shared by every station.
    pub fn lag_roots(&self) -> &[f64] {
        &self.roots
    }

    /// Stations built so far.
    pub fn built(&self) -> usize {
        self.built_stations().len()
    }

    /// Mach number of station `i` (station 0 is M₀ itself).
    pub fn station_mach(&self, i: i64) -> f64 {
        if i == 0 {
            self.origin
        } else {
            mach_of(log_beta(self.origin) + i as f64 * STATION_SPACING)
        }
    }

    /// The position of `mach` in station units, (s − s₀)/Δs.
    fn position(&self, mach: f64) -> f64 {
        (log_beta(mach) - log_beta(self.origin)) / STATION_SPACING
    }

    /// Station `i`, built if it is not yet.
    fn station(
        &mut self,
        model: &AeroelasticModel,
        i: i64,
    ) -> Result<Arc<ModalCorrection>, CorrectionError> {
        if let Some(s) = self.built_stations().get(&i) {
            return Ok(s.clone());
        }
        let mach = self.station_mach(i);
        let c = ModalCorrection::with_lag_roots(
            model,
            mach,
            self.static_temperature,
            Some(&self.roots),
        )?
        .expect("a table exists only for the lifting-surface aerodynamics");
        // (built outside the lock; a clone that built the same station meanwhile built the
        // same bits)
        Ok(self
            .built_stations()
            .entry(i)
            .or_insert_with(|| Arc::new(c))
            .clone())
    }

    /// The shared map of built stations. A panic while it was held (none is possible: every
    /// insert is complete) leaves it valid, so a poisoned lock is entered all the same.
    fn built_stations(&self) -> MutexGuard<'_, BTreeMap<i64, Arc<ModalCorrection>>> {
        self.stations
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The stencil's first station i − 1 and the position t = (s − s_i)/Δs of `mach` in
    /// its middle interval (module docs).
    fn stencil(&self, mach: f64) -> (i64, f64) {
        let s = self.position(mach);
        let lowest = self.position(LOWEST_STATION_MACH).ceil() as i64;
        let first = (s.floor() as i64 - 1).max(lowest);
        (first, s - (first + 1) as f64)
    }

    /// The four stations of the stencil at `mach` and t (module docs).
    fn stencil_stations(
        &mut self,
        model: &AeroelasticModel,
        mach: f64,
    ) -> Result<(Vec<Arc<ModalCorrection>>, f64), CorrectionError> {
        let (first, t) = self.stencil(mach);
        let stations = (0..4)
            .map(|j| self.station(model, first + j))
            .collect::<Result<Vec<_>, _>>()?;
        Ok((stations, t))
    }

    /// The derivative of the interpolated correction's coefficients with respect to the
    /// Mach number at `mach`, dA/dM = (dt/dM) Σ_j w_j'(t) A^(j), dt/dM = M/((M² − 1) Δs), as
    /// a correction of the same shape (its coefficients are the derivatives). Builds the
    /// stations it needs.
    pub fn slope_at(
        &mut self,
        model: &AeroelasticModel,
        mach: f64,
    ) -> Result<Arc<ModalCorrection>, CorrectionError> {
        let (stations, t) = self.stencil_stations(model, mach)?;
        let dt_dm = mach / ((mach * mach - 1.0) * STATION_SPACING);
        let w = [
            0.5 * (-1.0 + 4.0 * t - 3.0 * t * t),
            0.5 * (-10.0 * t + 9.0 * t * t),
            0.5 * (1.0 + 8.0 * t - 9.0 * t * t),
            0.5 * (-2.0 * t + 3.0 * t * t),
        ];
        let refs: Vec<(&ModalCorrection, f64)> = stations
            .iter()
            .map(|s| &**s)
            .zip(w.map(|w| w * dt_dm))
            .collect();
        Ok(Arc::new(ModalCorrection::blend(mach, &refs)))
    }

    /// The correction at Mach `mach` (module docs): a station's own, or the interpolation
    /// of four; builds the stations it needs.
    pub fn at(
        &mut self,
        model: &AeroelasticModel,
        mach: f64,
    ) -> Result<Arc<ModalCorrection>, CorrectionError> {
        if mach == self.origin {
            return self.station(model, 0);
        }
        let (stations, t) = self.stencil_stations(model, mach)?;
        let (t2, t3) = (t * t, t * t * t);
        let w = [
            0.5 * (-t + 2.0 * t2 - t3),
            0.5 * (2.0 - 5.0 * t2 + 3.0 * t3),
            0.5 * (t + 4.0 * t2 - 3.0 * t3),
            0.5 * (-t2 + t3),
        ];
        let refs: Vec<(&ModalCorrection, f64)> = stations.iter().map(|s| &**s).zip(w).collect();
        Ok(Arc::new(ModalCorrection::blend(mach, &refs)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aerodynamics::gas::free_stream::highest_dynamic_pressure;
    use crate::aerodynamics::loads::AeroSettings;
    use crate::aerodynamics::Aerodynamics;
    use crate::coupling::stability::flutter::{FlutterAnalysis, FlutterParams};
    use crate::geometry::Fin;
    use nalgebra::Complex;

    fn atm() -> AeroelasticModel {
        let settings = AeroSettings {
            aerodynamics: Aerodynamics::LiftingSurface {
                boxes: crate::aerodynamics::lifting_surface::DEFAULT_BOXES,
                lags: 2,
            },
            ..AeroSettings::default()
        };
        AeroelasticModel::new(&Fin::default(), settings).unwrap()
    }

    /// Largest |ΔQ_a(ik) − ΔQ_b(ik)| over the fitted range relative to the largest |ΔQ_b|.
    fn harmonic_difference(a: &ModalCorrection, b: &ModalCorrection, k_max: f64) -> f64 {
        let (mut diff, mut size) = (0.0f64, 0.0f64);
        for j in 0..=20 {
            let s = Complex::new(0.0, k_max * j as f64 / 20.0);
            let (qa, qb) = (a.fit.at(s), b.fit.at(s));
            diff = diff.max((qa - &qb).iter().map(|z| z.norm()).fold(0.0, f64::max));
            size = size.max(qb.iter().map(|z| z.norm()).fold(0.0, f64::max));
        }
        diff / size
    }

    /// The station M₀ is the correction of `for_model` bit for bit, and the shared lag roots
    /// are those `for_model` chooses there.
    #[test]
    fn the_origin_station_is_the_plain_correction() {
        let model = atm();
        let mut table = MachStations::new(&model, 2.51, None).unwrap().unwrap();
        let plain = ModalCorrection::for_model(&model, 2.51, None)
            .unwrap()
            .unwrap();
        let at = table.at(&model, 2.51).unwrap();
        assert_eq!(at.fit, plain.fit);
        assert_eq!(table.built(), 1);
    }

    /// Clones share the built stations: a station built through a clone (a saved FMU state's
    /// copy, a step's trial copy) is found built by the original, and the interpolated
    /// correction is bit for bit the one a table that built it itself gives.
    #[test]
    fn clones_share_the_built_stations() {
        let model = atm();
        let mut table = MachStations::new(&model, 2.51, None).unwrap().unwrap();
        let mut saved = table.clone();
        let mut own = MachStations::new(&model, 2.51, None).unwrap().unwrap();
        let through_clone = saved.at(&model, 2.6).unwrap();
        assert_eq!(table.built(), 4);
        let from_cache = table.at(&model, 2.6).unwrap();
        assert_eq!(table.built(), 4);
        assert_eq!(own.built(), 1);
        let fresh = own.at(&model, 2.6).unwrap();
        assert_eq!(own.built(), 4);
        assert_eq!(from_cache.fit, through_clone.fit);
        assert_eq!(from_cache.fit, fresh.fit);
    }

    /// The slope of the interpolation against a central difference of it (at a station, between
    /// stations, and near the next one).
    #[test]
    fn slope_is_the_derivative_of_the_interpolation() {
        let model = atm();
        let mut table = MachStations::new(&model, 2.51, None).unwrap().unwrap();
        for mach in [2.51, 2.5731, 2.6] {
            let slope = table.slope_at(&model, mach).unwrap();
            // (a station's two sides are different cubics with the same slope: the central
            // difference's error there is h times the jump of the second derivative)
            let h = 1e-7;
            let (a, b) = (
                table.at(&model, mach + h).unwrap(),
                table.at(&model, mach - h).unwrap(),
            );
            for (k, s) in slope.fit.coefficients.iter().enumerate() {
                let fd = (&a.fit.coefficients[k] - &b.fit.coefficients[k]) / (2.0 * h);
                let scale = s.amax().max(1e-300);
                assert!(
                    (s - &fd).amax() <= 1e-6 * scale,
                    "M {mach}, A{k}: {} vs {}",
                    s.amax(),
                    fd.amax()
                );
            }
        }
    }

    /// Interpolation against fresh builds with the same lag roots at 21 Mach numbers
    /// between the stations of three tables (M 1.3, 2.2 and 3.5 onwards: the fitted ΔQ(ik)
    /// over the fitted range), and the flutter q with the interpolated correction against
    /// the plain correction of each Mach number (its own lag roots). Fresh builds scatter in
    /// Mach by themselves (the spanwise box count Δy = Δx/β changes in steps): the ΔQ
    /// difference of fresh builds 0.005 apart in Mach is printed beside.
    #[test]
    fn interpolation_error_between_stations() {
        let model = atm();
        let (mut worst, mut worst_q) = (0.0f64, 0.0f64);
        for origin in [1.3, 2.2, 3.5] {
            let table = MachStations::new(&model, origin, None).unwrap().unwrap();
            let mut table = table;
            for j in 0..7 {
                let mach = table.station_mach(0)
                    + (table.station_mach(2) - origin) * (j as f64 + 0.5) / 7.0;
                let interpolated = table.at(&model, mach).unwrap();
                let fresh = |m: f64| {
                    ModalCorrection::with_lag_roots(&model, m, None, Some(table.lag_roots()))
                        .unwrap()
                        .unwrap()
                };
                let (a, b) = (fresh(mach), fresh(mach + 0.005));
                let k_max = a.frequencies.last().copied().unwrap();
                let e = harmonic_difference(&interpolated, &a, k_max);
                let scatter = harmonic_difference(&b, &a, k_max);
                worst = worst.max(e);
                let plain = ModalCorrection::for_model(&model, mach, None)
                    .unwrap()
                    .unwrap();
                let q = |c: &ModalCorrection| {
                    let params = FlutterParams {
                        q_max: highest_dynamic_pressure(mach).min(200e3),
                        ..FlutterParams::default()
                    };
                    FlutterAnalysis::new(&model, mach, 0.5f64.to_radians(), params)
                        .with_correction(Some(c))
                        .run()
                        .unwrap()
                        .q_flutter
                        .unwrap()
                };
                let (qi, qp) = (q(&interpolated), q(&plain));
                worst_q = worst_q.max((qi / qp - 1.0).abs());
                println!(
                    "M {mach:.4}: |dQ| {e:.3e} (fresh builds 0.005 apart: {scatter:.3e}), \
                     q_F {qi:.2} vs {qp:.2} Pa ({:+.2e})",
                    qi / qp - 1.0
                );
            }
        }
        println!("largest: |dQ| {worst:.3e}, q_F {worst_q:.3e}");
        assert!(worst < 2e-2, "{worst}");
        assert!(worst_q < 1e-3, "{worst_q}");
    }
}
