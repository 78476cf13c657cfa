//! Linear supersonic lifting surface by the Mach box method: steady and harmonic
//! generalised forces of a trapezoidal fin on a wall (spec lifting-surface.md).
//!
//! # The problem
//! Thin fin in the plane z = 0, free stream U along x at Mach M > 1, β = √(M² − 1), harmonic
//! motion e^{iωt} of the camber line h_j(x, y) with downwash w_j = iω h_j + U ∂h_j/∂x. The
//! lifting (antisymmetric) problem has the upper-surface potential
//!
//! φ(x, y) = −(1/π) ∬ w(ξ, η) e^{−iλ(x−ξ)} cos(κ r)/r dξ dη,
//! r = √((x−ξ)² − β²(y−η)²), λ = ωM²/(Uβ²), κ = ωM/(Uβ²),
//!
//! over the forward Mach cone in z = 0, where w is the downwash on the wing and the unknown
//! upwash of the diaphragm off it (Miles, *The Potential Theory of Unsteady Supersonic Flow*,
//! 1959, ch. 5; Garrick & Rubinow, NACA TR 846, 1946, for its 2-D form
//! φ = −(1/β)∫_0^x w e^{−iλ(x−ξ)} J_0(κ(x−ξ)) dξ). The net pressure (lower minus upper,
//! upward positive) is Δp = 2ρ(iωφ + Uφ_x); steady 2-D this is Ackeret's Δp = −2ρUw/β.
//!
//! # The method
//! Pines, Dugundji & Neuringer (J. Aeronaut. Sci. 22, 1955), Zartarian & Hsu (WADC TR 56-97,
//! 1955), Donato & Huhn (AFFDL-TR-68-30, 1968), the MSC/NASA NASTRAN CAERO3 Mach box:
//! * [`box_grid`]: boxes Δx × Δx/β on the plane (root and tip on box edges), classed wing,
//!   diaphragm (ahead of a subsonic leading edge, outboard of the streamwise tip), wake
//!   (behind a subsonic trailing edge), with partial leading-edge boxes weighted by their
//!   area fraction; the root is a wall (image sources);
//! * [`influence`]: the box influence coefficients C(ℓ, m), steady in closed form, harmonic
//!   by quadrature of the Bessel series of the kernel ([`bessel`]);
//! * `march`: φ row by row downstream, the diaphragm (φ = 0) and wake
//!   (φ = φ_TE e^{−iω(x−x_TE)/U}) unknowns explicitly, all shapes at once;
//! * `generalised_forces`: Q_ij = ∬ Φ_i Δp_j dA by integration by parts along x (φ never
//!   differentiated), and on the same boxes, sources and quadrature the strip counterpart
//!   Q_PT1 (Δp_PT1 = −(2ρU/β) w: Ackeret plus first-order piston theory, c1 = M/β), for the
//!   correction ΔQ = Q_3D − Q_PT1;
//! * [`rational_fit`]: Roger's rational function approximation of the frequency-domain
//!   forces, for their time-domain form;
//! * Richardson extrapolation of ΔQ to zero box size from a second grid of N/2 boxes
//!   ([`LiftingSurfaceParams::extrapolate`]): the Mach box error of the 3-D effects is
//!   first order in Δx and regular, and ΔQ, a few per cent of Q, needs it.
//!
//! Everything is per unit dynamic pressure q∞ = ½ρU² and in ω̄ = ω/U \[1/m\]: the results
//! depend on M, ω̄ and the shapes only.
//!
//! # Validity and accuracy
//! Linear theory (small amplitude, thin fin). Any sweep |Λ| < 80°, taper, pointed tip,
//! supersonic or subsonic edges. The box must resolve the kernel's phase: the frequency is
//! limited to k̄ = ωΔxM²/(Uβ²) ≤ [`MAX_BOX_PHASE`] ([`LiftingSurface::max_omega_over_u`]).
//! At the default settings (tests of this module): supersonic leading edges, lift and GAFs
//! within 0.1 %, the 3-D correction within 0.5 %, 2-D unsteady forces within 0.3 % of
//! exact theory up to ωc/U = 1; subsonic trailing edges (wake) within about 1 %; subsonic
//! leading edges (diaphragm) within 1–4 %, the error scattering with how the edge cuts the
//! boxes (slender deltas, β tan ε = 0.2, are the worst).
//!
//! # Use
//! ```
//! use aerofin::aerodynamics::lifting_surface::{LiftingSurface, LiftingSurfaceParams, Planform};
//! let fin = Planform { root_chord: 0.1, tip_chord: 0.1, span: 0.22, sweep_le_rad: 0.0 };
//! let surface = LiftingSurface::new(fin, 2.0, &LiftingSurfaceParams::default()).unwrap();
//! // shape 0: unit incidence h = −x; shape 1: normal-force weight Φ = 1
//! let shapes = |j: usize, x: f64, _y: f64| if j == 0 { (-x, -1.0) } else { (1.0, 0.0) };
//! let mut solver = surface.prepare(2, &shapes).unwrap();
//! let q = solver.generalised_forces(0.0).unwrap();
//! let cl_alpha = q.q_3d[(1, 0)].re / 0.022;
//! let beta = 3f64.sqrt();
//! let exact = 4.0 / beta * (1.0 - 0.1 / (4.0 * beta * 0.22)); // tip-cone loss (Bonney 1947)
//! assert!((cl_alpha / exact - 1.0).abs() < 0.01);
//! ```

pub mod bessel;
pub mod box_grid;
mod generalised_forces;
pub mod influence;
mod march;
pub mod planform;
pub mod rational_fit;

pub use box_grid::{BoxClass, BoxGrid};
pub use planform::Planform;

use influence::InfluenceTable;
use nalgebra::{Complex, DMatrix};
use std::fmt;

type C64 = Complex<f64>;

/// Fewest chordwise boxes accepted along the root chord.
pub const MIN_CHORDWISE_BOXES: usize = 4;
/// Most chordwise boxes accepted along the root chord.
pub const MAX_CHORDWISE_BOXES: usize = 400;
/// Default boxes along the root chord ([`LiftingSurfaceParams::default`], from the
/// convergence study in the tests of this module).
pub const DEFAULT_BOXES: usize = 24;
/// Most shapes (modes and weighting functions) of one shape set.
pub const MAX_SHAPES: usize = 64;
/// Largest kernel phase per box k̄ = ωΔxM²/(Uβ²) \[rad\]: about six boxes per wavelength.
pub const MAX_BOX_PHASE: f64 = 1.0;
/// Range of Gauss–Legendre points for the harmonic influence integrals.
pub const QUADRATURE_POINTS_RANGE: (usize, usize) = (4, 32);

/// Rule for the boxes cut by the leading edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PartialBoxRule {
    /// Downwash at the centroid of the box's wing part times its area fraction (default).
    #[default]
    AreaFraction,
    /// Whole box when its centre is on the wing, nothing otherwise (the plain rule).
    CentreInOut,
}

/// Settings of the lifting-surface solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiftingSurfaceParams {
    /// Boxes along the root chord N (Δy = b/⌈bβN/c_r⌉, Δx = βΔy).
    pub chordwise_boxes: usize,
    /// Weighting of the partial leading-edge boxes.
    pub partial_boxes: PartialBoxRule,
    /// Richardson extrapolation of the 3-D correction Q_3D − Q_PT1 to zero box size from a
    /// second grid of N/2 boxes (about 6 % more work).
    ///
    /// The Mach box error of the 3-D effects (tip and apex cones, diaphragm, partial boxes)
    /// is first order in the box size, ΔQ(Δx) = ΔQ(0) + A Δx + O(Δx²), and very regular
    /// (see the convergence tests), so ΔQ(0) ≈ ΔQ_f + (ΔQ_f − ΔQ_c) Δx_f/(Δx_c − Δx_f).
    /// Q_PT1 is that of the fine grid, and Q_3D = Q_PT1 + the extrapolated ΔQ, so the
    /// bracket still vanishes exactly where the two grids agree (2-D steady).
    ///
    /// Not applied when the leading edge is subsonic: there the error depends on how the
    /// edge cuts the boxes and is not regular in N (see the delta-wing test), and
    /// extrapolation would amplify that scatter.
    pub extrapolate: bool,
    /// Gauss–Legendre points per box for the harmonic influence coefficients.
    pub quadrature_points: usize,
    /// Largest number of boxes (rows × columns) of the grid: a memory guard.
    pub max_boxes: usize,
}

impl Default for LiftingSurfaceParams {
    /// N = 24 with extrapolation (grids of 24 and 12 boxes), from the convergence study of
    /// the tests: on the ATM wing at M 1.3–4 the steady C_Lα is within 0.02 % and the
    /// correction ΔC_Lα = C_Lα,3D − C_Lα,PT1 within 0.4 % of the N → ∞ limit (one grid of
    /// 24 boxes: 0.1–0.5 % and 4–6 %); 9 shapes at 10 frequencies take about 0.1 s at M 2.51.
    fn default() -> Self {
        Self {
            chordwise_boxes: DEFAULT_BOXES,
            partial_boxes: PartialBoxRule::AreaFraction,
            extrapolate: true,
            quadrature_points: 10,
            max_boxes: 400_000,
        }
    }
}

/// Why a lifting-surface problem was rejected. Every variant names the quantity and its limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LiftingSurfaceError {
    /// A planform dimension outside its range (`min` open when `min_open`, `max` open).
    Planform {
        quantity: &'static str,
        value: f64,
        min: f64,
        max: f64,
        min_open: bool,
    },
    /// The Mach number is not supersonic (must exceed 1).
    Mach { value: f64 },
    /// A count setting outside its range.
    Setting {
        quantity: &'static str,
        value: usize,
        min: usize,
        max: usize,
    },
    /// The grid would exceed [`LiftingSurfaceParams::max_boxes`].
    TooManyBoxes { boxes: usize, limit: usize },
    /// The frequency is negative, not finite, or beyond the resolution of the boxes.
    Frequency { omega_over_u: f64, max: f64 },
    /// The shape closure returned a non-finite value.
    NonFiniteShape { shape: usize, x: f64, y: f64 },
}

impl fmt::Display for LiftingSurfaceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Planform { quantity, value, min, max, min_open } => write!(
                f,
                "lifting surface: planform {quantity} = {value} is outside the allowed range {}{min}, {max})",
                if min_open { "(" } else { "[" }
            ),
            Self::Mach { value } => write!(
                f,
                "lifting surface: Mach number {value} must be finite and exceed 1 (supersonic linear theory)"
            ),
            Self::Setting { quantity, value, min, max } => write!(
                f,
                "lifting surface: {quantity} = {value} is outside the allowed range [{min}, {max}]"
            ),
            Self::TooManyBoxes { boxes, limit } => write!(
                f,
                "lifting surface: the grid needs {boxes} boxes, more than the limit max_boxes = {limit}; use fewer chordwise boxes"
            ),
            Self::Frequency { omega_over_u, max } => write!(
                f,
                "lifting surface: omega/U = {omega_over_u} 1/m is outside [0, {max:.6}] 1/m (at most {MAX_BOX_PHASE} rad of kernel phase per box; use more boxes for higher frequencies)"
            ),
            Self::NonFiniteShape { shape, x, y } => write!(
                f,
                "lifting surface: shape {shape} is not finite at (x, y) = ({x}, {y}) m"
            ),
        }
    }
}

impl std::error::Error for LiftingSurfaceError {}

/// The box grids of one planform at one Mach number, ready for shape sets.
#[derive(Clone, Debug)]
pub struct LiftingSurface {
    mach: f64,
    fine: BoxGrid,
    coarse: Option<BoxGrid>,
    quadrature_points: usize,
}

/// Generalised forces per unit dynamic pressure, m × m (row: weighting shape i, column:
/// motion shape j) \[m² × shape units\].
#[derive(Clone, Debug, PartialEq)]
pub struct GeneralisedForces {
    /// Q_3D/q∞: the Mach box lifting surface.
    pub q_3d: DMatrix<C64>,
    /// Q_PT1/q∞: strip theory (Ackeret + first-order piston theory) on the same boxes.
    pub q_pt1: DMatrix<C64>,
}

/// Net pressure at one wing box centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxPressure {
    pub row: usize,
    pub col: usize,
    /// Box centre \[m\].
    pub x: f64,
    pub y: f64,
    /// Δp/q∞ = 4(iω̄φ̂ + ∂φ̂/∂x) per unit shape amplitude.
    pub dp_over_q: C64,
}

impl LiftingSurface {
    /// Validates the input and builds the box grid(s).
    pub fn new(
        planform: Planform,
        mach: f64,
        params: &LiftingSurfaceParams,
    ) -> Result<Self, LiftingSurfaceError> {
        planform.validate()?;
        if !(mach.is_finite() && mach > 1.0) {
            return Err(LiftingSurfaceError::Mach { value: mach });
        }
        let setting = |quantity, value, (min, max): (usize, usize)| {
            if (min..=max).contains(&value) {
                Ok(())
            } else {
                Err(LiftingSurfaceError::Setting {
                    quantity,
                    value,
                    min,
                    max,
                })
            }
        };
        let min_boxes = if params.extrapolate {
            2 * MIN_CHORDWISE_BOXES
        } else {
            MIN_CHORDWISE_BOXES
        };
        setting(
            "chordwise_boxes",
            params.chordwise_boxes,
            (min_boxes, MAX_CHORDWISE_BOXES),
        )?;
        setting(
            "quadrature_points",
            params.quadrature_points,
            QUADRATURE_POINTS_RANGE,
        )?;
        let fine = BoxGrid::new(&planform, mach, params)?;
        let coarse = if params.extrapolate && !fine.leading_edge_subsonic() {
            let half = LiftingSurfaceParams {
                chordwise_boxes: params.chordwise_boxes / 2,
                ..*params
            };
            Some(BoxGrid::new(&planform, mach, &half)?)
        } else {
            None
        };
        Ok(Self {
            mach,
            fine,
            coarse,
            quadrature_points: params.quadrature_points,
        })
    }

    /// Free-stream Mach number.
    pub fn mach(&self) -> f64 {
        self.mach
    }

    /// The (fine) box grid, on which potentials and pressures are reported.
    pub fn grid(&self) -> &BoxGrid {
        &self.fine
    }

    /// The coarse grid of the extrapolation, if any.
    pub fn coarse_grid(&self) -> Option<&BoxGrid> {
        self.coarse.as_ref()
    }

    /// Highest ω/U \[1/m\] the boxes resolve: k̄ = ω̄ΔxM²/β² ≤ [`MAX_BOX_PHASE`] on the
    /// coarsest grid.
    pub fn max_omega_over_u(&self) -> f64 {
        let dx = self.coarse.as_ref().unwrap_or(&self.fine).dx();
        let b2 = self.mach * self.mach - 1.0;
        MAX_BOX_PHASE * b2 / (dx * self.mach * self.mach)
    }

    /// Samples `count` shapes once for all frequencies. `shape(j, x, y)` returns
    /// (h_j, ∂h_j/∂x) \[m, 1 per unit coordinate\] at a point of the planform (it is only called
    /// on the closed planform). Weighting functions (Φ = 1, Φ = −x, ...) are shapes too.
    pub fn prepare(
        &self,
        count: usize,
        shape: &dyn Fn(usize, f64, f64) -> (f64, f64),
    ) -> Result<ModalSolver, LiftingSurfaceError> {
        if !(1..=MAX_SHAPES).contains(&count) {
            return Err(LiftingSurfaceError::Setting {
                quantity: "shape count",
                value: count,
                min: 1,
                max: MAX_SHAPES,
            });
        }
        let max_omega = self.max_omega_over_u();
        let level = |grid: &BoxGrid| {
            Level::new(
                grid,
                count,
                shape,
                self.quadrature_points,
                self.mach,
                max_omega,
            )
        };
        let zero = C64::new(0.0, 0.0);
        Ok(ModalSolver {
            mach: self.mach,
            max_omega_over_u: self.max_omega_over_u(),
            m: count,
            fine: level(&self.fine)?,
            coarse: self.coarse.as_ref().map(level).transpose()?,
            coarse_q: [DMatrix::zeros(count, count), DMatrix::zeros(count, count)],
            scratch: vec![zero; count],
            omega_over_u: 0.0,
        })
    }
}

/// One grid with the samples of a shape set and the workspace of its solves.
#[derive(Clone, Debug)]
struct Level {
    grid: BoxGrid,
    h: Vec<f64>,
    hx: Vec<f64>,
    table: InfluenceTable,
    sources: Vec<C64>,
    phi: Vec<C64>,
    strip_sources: Vec<C64>,
    strip_phi: Vec<C64>,
}

impl Level {
    fn new(
        grid: &BoxGrid,
        m: usize,
        shape: &dyn Fn(usize, f64, f64) -> (f64, f64),
        quadrature_points: usize,
        mach: f64,
        max_omega_over_u: f64,
    ) -> Result<Self, LiftingSurfaceError> {
        let n_samples = grid.samples.len();
        let mut h = vec![0.0; n_samples * m];
        let mut hx = vec![0.0; n_samples * m];
        for (p, &(x, y)) in grid.samples.iter().enumerate() {
            for k in 0..m {
                let (v, d) = shape(k, x, y);
                if !(v.is_finite() && d.is_finite()) {
                    return Err(LiftingSurfaceError::NonFiniteShape { shape: k, x, y });
                }
                h[p * m + k] = v;
                hx[p * m + k] = d;
            }
        }
        let n = grid.rows() * grid.cols() * m;
        let zero = C64::new(0.0, 0.0);
        Ok(Self {
            grid: grid.clone(),
            h,
            hx,
            table: InfluenceTable::new(
                grid.rows(),
                quadrature_points,
                max_omega_over_u * grid.dx() * mach / (mach * mach - 1.0),
            ),
            sources: vec![zero; n],
            phi: vec![zero; n],
            strip_sources: vec![zero; n],
            strip_phi: vec![zero; n],
        })
    }

    /// 3-D and strip potentials of all shapes at ω̄.
    fn solve(&mut self, mach: f64, omega_over_u: f64, m: usize, scratch: &mut [C64]) {
        let grid = &self.grid;
        let kbar = omega_over_u * grid.dx() * mach * mach / (mach * mach - 1.0);
        self.table
            .compute(grid.dy(), kbar, kbar / mach, omega_over_u * grid.dx());
        let fill = generalised_forces::fill_sources;
        fill(
            &grid.source,
            omega_over_u,
            m,
            &self.h,
            &self.hx,
            &mut self.sources,
        );
        fill(
            &grid.strip_source,
            omega_over_u,
            m,
            &self.h,
            &self.hx,
            &mut self.strip_sources,
        );
        march::march_3d(
            grid,
            &self.table,
            omega_over_u,
            m,
            &mut self.sources,
            &mut self.phi,
            scratch,
        );
        march::march_strip(
            grid,
            &self.table,
            m,
            &self.strip_sources,
            &mut self.strip_phi,
        );
    }

    /// Q_3D and Q_PT1 of the last solve.
    fn assemble(
        &self,
        omega_over_u: f64,
        m: usize,
        scratch: &mut [C64],
        q_3d: &mut DMatrix<C64>,
        q_pt1: &mut DMatrix<C64>,
    ) {
        let (g, h, hx) = (&self.grid, &self.h, &self.hx);
        generalised_forces::assemble(g, omega_over_u, m, h, hx, &self.phi, scratch, q_3d);
        generalised_forces::assemble(g, omega_over_u, m, h, hx, &self.strip_phi, scratch, q_pt1);
    }
}

/// A sampled shape set on a lifting surface, with the workspace of its solves: repeated
/// frequencies allocate nothing ([`ModalSolver::generalised_forces_into`]).
#[derive(Clone, Debug)]
pub struct ModalSolver {
    mach: f64,
    max_omega_over_u: f64,
    m: usize,
    fine: Level,
    coarse: Option<Level>,
    coarse_q: [DMatrix<C64>; 2],
    scratch: Vec<C64>,
    omega_over_u: f64,
}

impl ModalSolver {
    /// Number of shapes m.
    pub fn shape_count(&self) -> usize {
        self.m
    }

    /// The (fine) box grid.
    pub fn grid(&self) -> &BoxGrid {
        &self.fine.grid
    }

    /// Highest ω/U \[1/m\] accepted ([`LiftingSurface::max_omega_over_u`]).
    pub fn max_omega_over_u(&self) -> f64 {
        self.max_omega_over_u
    }

    /// Solves the 3-D and strip potentials of all shapes at ω/U = `omega_over_u` \[1/m\].
    pub fn solve(&mut self, omega_over_u: f64) -> Result<(), LiftingSurfaceError> {
        let max = self.max_omega_over_u;
        if !(omega_over_u.is_finite() && (0.0..=max).contains(&omega_over_u)) {
            return Err(LiftingSurfaceError::Frequency { omega_over_u, max });
        }
        let (mach, m) = (self.mach, self.m);
        self.fine.solve(mach, omega_over_u, m, &mut self.scratch);
        if let Some(c) = self.coarse.as_mut() {
            c.solve(mach, omega_over_u, m, &mut self.scratch);
        }
        self.omega_over_u = omega_over_u;
        Ok(())
    }

    /// Solves at `omega_over_u` and writes Q_3D/q∞ and Q_PT1/q∞ (each resized to m × m);
    /// with extrapolation, Q_3D = Q_PT1 + the extrapolated ΔQ
    /// ([`LiftingSurfaceParams::extrapolate`]).
    pub fn generalised_forces_into(
        &mut self,
        omega_over_u: f64,
        q_3d: &mut DMatrix<C64>,
        q_pt1: &mut DMatrix<C64>,
    ) -> Result<(), LiftingSurfaceError> {
        self.solve(omega_over_u)?;
        let m = self.m;
        if q_3d.shape() != (m, m) {
            *q_3d = DMatrix::zeros(m, m);
        }
        if q_pt1.shape() != (m, m) {
            *q_pt1 = DMatrix::zeros(m, m);
        }
        self.fine
            .assemble(omega_over_u, m, &mut self.scratch, q_3d, q_pt1);
        if let Some(coarse) = &self.coarse {
            let [c_3d, c_pt1] = &mut self.coarse_q;
            coarse.assemble(omega_over_u, m, &mut self.scratch, c_3d, c_pt1);
            let (hf, hc) = (self.fine.grid.dx(), coarse.grid.dx());
            let r = hf / (hc - hf);
            for k in 0..m * m {
                let fine_bracket = q_3d[k] - q_pt1[k];
                let coarse_bracket = c_3d[k] - c_pt1[k];
                q_3d[k] += (fine_bracket - coarse_bracket) * r;
            }
        }
        Ok(())
    }

    /// Q_3D/q∞ and Q_PT1/q∞ at ω/U = `omega_over_u` \[1/m\].
    pub fn generalised_forces(
        &mut self,
        omega_over_u: f64,
    ) -> Result<GeneralisedForces, LiftingSurfaceError> {
        let mut q_3d = DMatrix::zeros(self.m, self.m);
        let mut q_pt1 = DMatrix::zeros(self.m, self.m);
        self.generalised_forces_into(omega_over_u, &mut q_3d, &mut q_pt1)?;
        Ok(GeneralisedForces { q_3d, q_pt1 })
    }

    /// φ/U \[m\] of shape `shape` at the centre of box (row, col) of the fine grid, from the
    /// last solve (zero where the march computes no potential).
    pub fn potential(&self, shape: usize, row: usize, col: usize) -> C64 {
        self.fine.phi[(row * self.fine.grid.cols() + col) * self.m + shape]
    }

    /// Strip potential φ_PT1/U \[m\] at the centre of box (row, col) of a wing column.
    pub fn strip_potential(&self, shape: usize, row: usize, col: usize) -> C64 {
        self.fine.strip_phi[(row * self.fine.grid.cols() + col) * self.m + shape]
    }

    /// Δp/q∞ of shape `shape` at the centres of the wing boxes of the fine grid, from the
    /// last solve (diagnostic: ∂φ/∂x by the three-point derivative along the column through
    /// the neighbouring φ nodes, the leading edge φ = 0 included, or the forward difference
    /// for a centre less than half a box behind the edge; the generalised forces do not use
    /// it).
    pub fn pressure(&self, shape: usize) -> Vec<BoxPressure> {
        let grid = &self.fine.grid;
        let phi = &self.fine.phi;
        let cols = grid.cols();
        let p = grid.planform();
        let w = self.omega_over_u;
        let mut out = Vec::new();
        for (j, nodes) in grid.nodes.iter().enumerate() {
            let x_le = p.x_le((j as f64 + 0.5) * grid.dy());
            let node = |k: usize| {
                let b = nodes[k];
                (grid.box_centre(b / cols, j).0, phi[b * self.m + shape])
            };
            for (k, &b) in nodes.iter().enumerate().take(nodes.len().saturating_sub(1)) {
                if grid.classes()[b] != BoxClass::Wing {
                    continue;
                }
                let (x1, f1) = node(k);
                let (x0, f0) = if k == 0 {
                    (x_le, C64::new(0.0, 0.0))
                } else {
                    node(k - 1)
                };
                let (x2, f2) = node(k + 1);
                let (h1, h2) = (x1 - x0, x2 - x1);
                // a centre less than half a box behind the edge: forward difference
                let d = if h1 < 0.5 * grid.dx() {
                    (f2 - f1) / h2
                } else {
                    f0 * (-h2 / (h1 * (h1 + h2)))
                        + f1 * ((h2 - h1) / (h1 * h2))
                        + f2 * (h1 / (h2 * (h1 + h2)))
                };
                let (x, y) = grid.box_centre(b / cols, j);
                out.push(BoxPressure {
                    row: b / cols,
                    col: j,
                    x,
                    y,
                    dp_over_q: (C64::new(0.0, w) * f1 + d) * 4.0,
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests;
