//! The Mach box grid: box geometry, classification, partial-box area fractions, the sample
//! points of the shapes, and the chordwise quadrature of the generalised forces.
//!
//! Boxes are Δx streamwise by Δy = Δx/β spanwise, so the Mach lines x̄ = ±ȳ run through box
//! corners (Pines, Dugundji & Neuringer 1955). From the requested count N along the root
//! chord, Δy = b/⌈bβN/c_r⌉ and Δx = βΔy: root (the wall) and streamwise tip lie on box edges.
//! Row 0 starts at the most upstream point of the planform. Column j ≥ 0 covers
//! y ∈ [jΔy, (j + 1)Δy]; its image in the wall is column −1 − j.
//!
//! Classes (by the box centre, as in the classical method; NASTRAN CAERO3, Donato & Huhn 1968):
//! * [`BoxClass::Wing`]: centre on the planform, downwash from the shape;
//! * [`BoxClass::LeadingEdgeSliver`]: centre ahead of a supersonic leading edge but part of
//!   the box on the wing; its downwash counts with the area fraction (below), its φ is not
//!   needed (φ = 0 ahead of a supersonic edge);
//! * [`BoxClass::Diaphragm`]: off the wing ahead of a subsonic leading edge or outboard of the
//!   tip, inside the wing's domain of dependence: unknown upwash with φ = 0 at the centre;
//! * [`BoxClass::Wake`]: behind a subsonic trailing edge within the span: unknown source with
//!   φ = φ_TE e^{−iω(x − x_TE)/U} (Δp = 0; φ_TE taken at the last wing box of the strip);
//! * [`BoxClass::Extension`]: behind a supersonic trailing edge, where no source can reach
//!   the wing: the downwash is continued from the edge so that φ has nodes beyond the trailing
//!   edge and φ_TE is interpolated, not extrapolated;
//! * [`BoxClass::Outside`]: outside the domain of dependence (φ = 0, no source).
//!
//! Partial boxes. With [`PartialBoxRule::AreaFraction`] a box cut by the leading edge
//! carries the downwash at the centroid of its part behind the edge times that part's area
//! fraction f (Zartarian & Hsu's weighting), so the box source integrates the wing's exactly
//! to first order; [`PartialBoxRule::CentreInOut`] is the plain rule (whole box if the centre
//! is on the wing, nothing otherwise), which converges slowly and unevenly.
//!
//! Quadrature. The generalised forces integrate over the exact planform: every box with wing
//! area A_w carries a quadrature point at the centroid of its wing part with weight A_w,
//! and every wing column a trailing-edge point at its centre line with weight Δy. φ at
//! these points is interpolated linearly along the column in ξ = x − x_LE(y) between the
//! leading edge (φ = 0) and the box centres, which carry the exact potential of the box
//! sources.

use super::planform::Planform;
use super::{LiftingSurfaceError, LiftingSurfaceParams, PartialBoxRule};

/// Role of a box in the march.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoxClass {
    /// Outside the domain of dependence of the wing, or ahead of a supersonic leading edge
    /// with no wing area: φ = 0, no source.
    Outside,
    /// Centre ahead of a supersonic leading edge, part of the box on the wing: a source
    /// (area-fraction rule), φ not used.
    LeadingEdgeSliver,
    /// Centre on the planform: source from the shape's downwash.
    Wing,
    /// Ahead of a subsonic leading edge or outboard of the tip: φ = 0, unknown upwash.
    Diaphragm,
    /// Behind a subsonic trailing edge: φ = φ_TE e^{−iω(x − x_TE)/U}, unknown source.
    Wake,
    /// Behind a supersonic trailing edge: downwash continued from the edge.
    Extension,
}

impl BoxClass {
    /// Whether the march computes φ at this box's centre.
    pub fn has_potential(self) -> bool {
        matches!(
            self,
            BoxClass::Wing | BoxClass::Diaphragm | BoxClass::Wake | BoxClass::Extension
        )
    }
}

/// How a box's source strength (normalised downwash w/U, spread over the whole box) is set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Source {
    /// No source.
    None,
    /// `factor` × (w/U at sample point `sample`).
    Known { sample: usize, factor: f64 },
    /// Solved from φ = 0 at the centre.
    Diaphragm,
    /// Solved from the wake condition; `reference`: the box whose φ gives φ_TE.
    Wake { reference: Option<usize> },
}

/// φ at a quadrature point: (1 − t) φ_a + t φ_b, φ_a = 0 when `a` is the leading edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Interpolation {
    pub a: Option<usize>,
    pub b: usize,
    pub t: f64,
}

/// A quadrature point of the generalised forces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct QuadraturePoint {
    pub sample: usize,
    pub weight: f64,
    pub phi: Interpolation,
}

/// The box grid of one planform at one Mach number.
#[derive(Clone, Debug)]
pub struct BoxGrid {
    planform: Planform,
    beta: f64,
    dx: f64,
    dy: f64,
    x_origin: f64,
    rows: usize,
    cols: usize,
    wing_cols: usize,
    leading_edge_subsonic: bool,
    trailing_edge_subsonic: bool,
    class: Vec<BoxClass>,
    pub(crate) source: Vec<Source>,
    pub(crate) strip_source: Vec<Source>,
    wing_area: Vec<f64>,
    /// Per row: columns [lo, hi) holding a source or a potential.
    pub(crate) row_span: Vec<(usize, usize)>,
    pub(crate) samples: Vec<(f64, f64)>,
    pub(crate) quadrature: Vec<QuadraturePoint>,
    pub(crate) trailing_edge: Vec<QuadraturePoint>,
    /// Per wing column: the box indices carrying φ nodes, upstream to downstream.
    pub(crate) nodes: Vec<Vec<usize>>,
}

/// Geometry of one box of a wing column.
#[derive(Clone, Copy)]
struct BoxGeometry {
    /// Area fraction behind the leading-edge line and its centroid.
    f_le: f64,
    le_centroid: (f64, f64),
    /// Area on the planform and its centroid.
    wing_area: f64,
    wing_centroid: (f64, f64),
    centre: (f64, f64),
}

impl BoxGrid {
    /// Builds the grid; fails with [`LiftingSurfaceError::TooManyBoxes`] past the memory limit.
    pub fn new(
        planform: &Planform,
        mach: f64,
        params: &LiftingSurfaceParams,
    ) -> Result<Self, LiftingSurfaceError> {
        let beta = (mach * mach - 1.0).sqrt();
        let span = planform.span;
        let wing_cols = ((span * beta * params.chordwise_boxes as f64 / planform.root_chord).ceil()
            as usize)
            .max(1);
        let dy = span / wing_cols as f64;
        let dx = beta * dy;
        let x_origin = planform.x_min();
        let rows_wing = ((planform.x_max() - x_origin) / dx).ceil() as usize + 2;
        let limit = params.max_boxes;
        if rows_wing.saturating_mul(wing_cols) > limit {
            return Err(LiftingSurfaceError::TooManyBoxes {
                boxes: rows_wing.saturating_mul(wing_cols),
                limit,
            });
        }
        let le_subsonic = planform.leading_edge_is_subsonic(beta);
        let te_subsonic = planform.trailing_edge_is_subsonic(beta);
        let area_rule = params.partial_boxes == PartialBoxRule::AreaFraction;
        let box_area = dx * dy;

        // Geometry of the wing columns.
        let le_plane = (1.0, -planform.tan_le(), 0.0);
        let te_plane = (-1.0, planform.tan_te(), planform.root_chord);
        let mut geometry = Vec::with_capacity(rows_wing * wing_cols);
        for j in 0..wing_cols {
            let (y0, y1) = (j as f64 * dy, (j + 1) as f64 * dy);
            for i in 0..rows_wing {
                let x0 = x_origin + i as f64 * dx;
                let (x1, xc, yc) = (x0 + dx, x0 + 0.5 * dx, 0.5 * (y0 + y1));
                let (a_le, c_le) = clipped_area(x0, x1, y0, y1, &[le_plane]);
                let (a_w, c_w) = clipped_area(x0, x1, y0, y1, &[le_plane, te_plane]);
                let snap = |a: f64| {
                    if a < 1e-12 * box_area {
                        0.0
                    } else if a > (1.0 - 1e-12) * box_area {
                        box_area
                    } else {
                        a
                    }
                };
                let (a_le, a_w) = (snap(a_le), snap(a_w));
                geometry.push(BoxGeometry {
                    f_le: a_le / box_area,
                    le_centroid: if a_le == box_area { (xc, yc) } else { c_le },
                    wing_area: a_w,
                    wing_centroid: if a_w == box_area { (xc, yc) } else { c_w },
                    centre: (xc, yc),
                });
            }
        }
        let geo = |i: usize, j: usize| &geometry[j * rows_wing + i];
        let ahead = |g: &BoxGeometry| g.centre.0 < planform.x_le(g.centre.1);
        let behind = |g: &BoxGeometry| g.centre.0 > planform.x_te(g.centre.1);

        // First source row and last node row of each wing column.
        let mut first_source = vec![0i64; wing_cols];
        let mut last_node = vec![0i64; wing_cols];
        for j in 0..wing_cols {
            first_source[j] = (0..rows_wing)
                .find(|&i| {
                    let g = geo(i, j);
                    if area_rule {
                        g.f_le > 0.0
                    } else {
                        !ahead(g)
                    }
                })
                .expect("the rows reach past the trailing edge")
                as i64;
            last_node[j] = (0..rows_wing)
                .find(|&i| behind(geo(i, j)))
                .expect("the rows reach past the trailing edge") as i64;
        }
        // Domain of dependence: sources spread at most one column per row (Mach lines through
        // box corners); the image in the wall is never nearer than the box itself.
        let r_start = |j: usize| {
            (0..wing_cols)
                .map(|k| first_source[k] + (j as i64 - k as i64).abs())
                .min()
                .unwrap_or(0)
        };
        let r_end = |j: usize| {
            (0..wing_cols)
                .map(|k| last_node[k] - (j as i64 - k as i64).abs())
                .max()
                .unwrap_or(0)
        };
        let mut cols = wing_cols;
        while r_start(cols) <= r_end(cols) {
            cols += 1;
        }
        let rows = (0..cols).map(r_end).max().unwrap_or(0) as usize + 1;
        if rows.saturating_mul(cols) > limit {
            return Err(LiftingSurfaceError::TooManyBoxes {
                boxes: rows.saturating_mul(cols),
                limit,
            });
        }

        let n_boxes = rows * cols;
        let mut grid = BoxGrid {
            planform: *planform,
            beta,
            dx,
            dy,
            x_origin,
            rows,
            cols,
            wing_cols,
            leading_edge_subsonic: le_subsonic,
            trailing_edge_subsonic: te_subsonic,
            class: vec![BoxClass::Outside; n_boxes],
            source: vec![Source::None; n_boxes],
            strip_source: vec![Source::None; n_boxes],
            wing_area: vec![0.0; n_boxes],
            row_span: vec![(0, 0); rows],
            samples: Vec::new(),
            quadrature: Vec::new(),
            trailing_edge: Vec::new(),
            nodes: vec![Vec::new(); wing_cols],
        };

        // Classes and sources.
        for j in 0..cols {
            let (lo, hi) = (r_start(j).max(0) as usize, r_end(j));
            for i in lo..rows {
                if i as i64 > hi {
                    break;
                }
                let b = i * cols + j;
                if j >= wing_cols {
                    grid.class[b] = BoxClass::Diaphragm;
                    grid.source[b] = Source::Diaphragm;
                    continue;
                }
                let g = *geo(i, j);
                let le_source = |grid: &mut BoxGrid| {
                    let (x, y) = planform.clamp(g.le_centroid.0, g.le_centroid.1);
                    Source::Known {
                        sample: grid.add_sample(x, y),
                        factor: g.f_le,
                    }
                };
                if ahead(&g) {
                    if le_subsonic {
                        grid.class[b] = BoxClass::Diaphragm;
                        grid.source[b] = Source::Diaphragm;
                        if area_rule && g.f_le > 0.0 {
                            grid.strip_source[b] = le_source(&mut grid);
                        }
                    } else if area_rule && g.f_le > 0.0 {
                        grid.class[b] = BoxClass::LeadingEdgeSliver;
                        let s = le_source(&mut grid);
                        grid.source[b] = s;
                        grid.strip_source[b] = s;
                    }
                } else if !behind(&g) {
                    grid.class[b] = BoxClass::Wing;
                    let s = if area_rule {
                        le_source(&mut grid)
                    } else {
                        Source::Known {
                            sample: grid.add_sample(g.centre.0, g.centre.1),
                            factor: 1.0,
                        }
                    };
                    grid.source[b] = s;
                    grid.strip_source[b] = s;
                } else {
                    let (x, y) = planform.clamp(g.centre.0, g.centre.1);
                    let continued = Source::Known {
                        sample: grid.add_sample(x, y),
                        factor: 1.0,
                    };
                    grid.strip_source[b] = continued;
                    if te_subsonic {
                        grid.class[b] = BoxClass::Wake;
                        let reference = (0..i)
                            .rev()
                            .find(|&r| grid.class[r * cols + j] == BoxClass::Wing)
                            .map(|r| r * cols + j);
                        grid.source[b] = Source::Wake { reference };
                    } else {
                        grid.class[b] = BoxClass::Extension;
                        grid.source[b] = continued;
                    }
                }
            }
        }
        for i in 0..rows {
            let active = |j: &usize| {
                let b = i * cols + j;
                grid.class[b] != BoxClass::Outside || grid.strip_source[b] != Source::None
            };
            let lo = (0..cols).find(active);
            let hi = (0..cols).rev().find(active);
            grid.row_span[i] = match (lo, hi) {
                (Some(lo), Some(hi)) => (lo, hi + 1),
                _ => (0, 0),
            };
        }

        // φ nodes and quadrature.
        for j in 0..wing_cols {
            let yc = (j as f64 + 0.5) * dy;
            let x_le = planform.x_le(yc);
            let nodes: Vec<usize> = (0..rows)
                .map(|i| i * cols + j)
                .filter(|&b| {
                    matches!(
                        grid.class[b],
                        BoxClass::Wing | BoxClass::Wake | BoxClass::Extension
                    )
                })
                .collect();
            let xi: Vec<f64> = nodes
                .iter()
                .map(|&b| grid.box_centre(b / cols, j).0 - x_le)
                .collect();
            for i in 0..rows.min(rows_wing) {
                let g = geo(i, j);
                if g.wing_area > 0.0 {
                    let (x, y) = g.wing_centroid;
                    let phi = interpolation(&nodes, &xi, x - planform.x_le(y));
                    grid.wing_area[i * cols + j] = g.wing_area;
                    let sample = grid.add_sample(x, y);
                    grid.quadrature.push(QuadraturePoint {
                        sample,
                        weight: g.wing_area,
                        phi,
                    });
                }
            }
            let phi = interpolation(&nodes, &xi, planform.chord(yc));
            let sample = grid.add_sample(planform.x_te(yc), yc);
            grid.trailing_edge.push(QuadraturePoint {
                sample,
                weight: dy,
                phi,
            });
            grid.nodes[j] = nodes;
        }
        Ok(grid)
    }

    /// Index of a sample point, reusing the last one when it coincides (a full box's centre
    /// serves as source and quadrature point).
    fn add_sample(&mut self, x: f64, y: f64) -> usize {
        if let Some(k) = self.samples.iter().rev().take(4).position(|&p| p == (x, y)) {
            return self.samples.len() - 1 - k;
        }
        self.samples.push((x, y));
        self.samples.len() - 1
    }

    /// The planform.
    pub fn planform(&self) -> &Planform {
        &self.planform
    }
    /// β = √(M² − 1).
    pub fn beta(&self) -> f64 {
        self.beta
    }
    /// Box length Δx \[m\].
    pub fn dx(&self) -> f64 {
        self.dx
    }
    /// Box width Δy = Δx/β \[m\].
    pub fn dy(&self) -> f64 {
        self.dy
    }
    /// Rows (streamwise).
    pub fn rows(&self) -> usize {
        self.rows
    }
    /// Columns (spanwise, the outboard diaphragm included).
    pub fn cols(&self) -> usize {
        self.cols
    }
    /// Columns on the span, b/Δy.
    pub fn wing_cols(&self) -> usize {
        self.wing_cols
    }
    /// Whether the leading edge is subsonic (|tan Λ_LE| > β).
    pub fn leading_edge_subsonic(&self) -> bool {
        self.leading_edge_subsonic
    }
    /// Whether the trailing edge is subsonic (|tan Λ_TE| > β).
    pub fn trailing_edge_subsonic(&self) -> bool {
        self.trailing_edge_subsonic
    }
    /// Class of box (row, col).
    pub fn class(&self, row: usize, col: usize) -> BoxClass {
        self.class[row * self.cols + col]
    }
    /// Classes of all boxes, row-major (index row × cols + col).
    pub fn classes(&self) -> &[BoxClass] {
        &self.class
    }
    /// Centre (x, y) \[m\] of box (row, col).
    pub fn box_centre(&self, row: usize, col: usize) -> (f64, f64) {
        (
            self.x_origin + (row as f64 + 0.5) * self.dx,
            (col as f64 + 0.5) * self.dy,
        )
    }
    /// Planform area inside box (row, col) \[m²\].
    pub fn wing_area(&self, row: usize, col: usize) -> f64 {
        self.wing_area[row * self.cols + col]
    }
    /// Number of boxes whose potential the march computes.
    pub fn computed_boxes(&self) -> usize {
        self.class.iter().filter(|c| c.has_potential()).count()
    }
    /// Number of shape sample points.
    pub fn sample_count(&self) -> usize {
        self.samples.len()
    }
}

/// Linear interpolation of φ in ξ along a column from the leading edge (ξ = 0, φ = 0) over
/// the node centres `xi` (increasing); beyond the last node, linear extrapolation.
fn interpolation(nodes: &[usize], xi: &[f64], x: f64) -> Interpolation {
    // A node on the leading edge itself replaces the edge node.
    let with_edge = xi[0] > 1e-12 * (xi[xi.len() - 1].abs() + 1.0);
    let node_x = |k: usize| {
        if with_edge {
            if k == 0 {
                0.0
            } else {
                xi[k - 1]
            }
        } else {
            xi[k]
        }
    };
    let node_b = |k: usize| {
        if with_edge {
            if k == 0 {
                None
            } else {
                Some(nodes[k - 1])
            }
        } else {
            Some(nodes[k])
        }
    };
    let n = if with_edge {
        nodes.len() + 1
    } else {
        nodes.len()
    };
    if n == 1 {
        return Interpolation {
            a: None,
            b: nodes[0],
            t: 1.0,
        };
    }
    let k = (1..n).find(|&k| node_x(k) >= x).unwrap_or(n - 1);
    let (x0, x1) = (node_x(k - 1), node_x(k));
    Interpolation {
        a: node_b(k - 1),
        b: node_b(k).expect("the edge node is first"),
        t: (x - x0) / (x1 - x0),
    }
}

/// Area and centroid of the rectangle [x0, x1] × [y0, y1] clipped to the half-planes
/// a x + b y + c ≥ 0 (Sutherland–Hodgman; shoelace about the rectangle centre).
fn clipped_area(
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    planes: &[(f64, f64, f64)],
) -> (f64, (f64, f64)) {
    let (xm, ym) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let mut poly = [(0.0, 0.0); 12];
    let mut n = 4;
    poly[..4].copy_from_slice(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1)]);
    for &(a, b, c) in planes {
        let mut out = [(0.0, 0.0); 12];
        let mut m = 0;
        let side = |p: (f64, f64)| a * p.0 + b * p.1 + c;
        for k in 0..n {
            let (p, q) = (poly[k], poly[(k + 1) % n]);
            let (sp, sq) = (side(p), side(q));
            if sp >= 0.0 {
                out[m] = p;
                m += 1;
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                let t = sp / (sp - sq);
                out[m] = (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1));
                m += 1;
            }
        }
        poly = out;
        n = m;
        if n < 3 {
            return (0.0, (xm, ym));
        }
    }
    let (mut area2, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let (p, q) = (poly[k], poly[(k + 1) % n]);
        let (px, py, qx, qy) = (p.0 - xm, p.1 - ym, q.0 - xm, q.1 - ym);
        let cross = px * qy - qx * py;
        area2 += cross;
        cx += (px + qx) * cross;
        cy += (py + qy) * cross;
    }
    if area2 <= 0.0 {
        return (0.0, (xm, ym));
    }
    (
        0.5 * area2,
        (xm + cx / (3.0 * area2), ym + cy / (3.0 * area2)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(n: usize) -> LiftingSurfaceParams {
        LiftingSurfaceParams {
            chordwise_boxes: n,
            ..Default::default()
        }
    }

    #[test]
    fn clipping_by_a_diagonal() {
        // Unit square cut by x − y ≥ 0: the lower-right triangle, centroid (2/3, 1/3).
        let (a, c) = clipped_area(0.0, 1.0, 0.0, 1.0, &[(1.0, -1.0, 0.0)]);
        assert!((a - 0.5).abs() < 1e-15);
        assert!((c.0 - 2.0 / 3.0).abs() < 1e-15 && (c.1 - 1.0 / 3.0).abs() < 1e-15);
        let (a, _) = clipped_area(0.0, 1.0, 0.0, 1.0, &[(1.0, 0.0, -2.0)]);
        assert_eq!(a, 0.0);
    }

    // The box areas on the wing add up to the planform area, and root and tip lie on box
    // edges; the ATM wing at M 2.51.
    #[test]
    fn atm_grid_covers_the_planform_exactly() {
        let p = Planform::from_fin(&crate::geometry::fin::Planform::default());
        let g = BoxGrid::new(&p, 2.51, &params(20)).unwrap();
        let total: f64 = g.quadrature.iter().map(|q| q.weight).sum();
        println!(
            "ATM M 2.51 N 20: {} x {} boxes ({} wing columns), Δx = {:.5} m, {} computed, \
             area {total:.12} m² (exact 0.022)",
            g.rows(),
            g.cols(),
            g.wing_cols(),
            g.dx(),
            g.computed_boxes()
        );
        assert!((total - p.area()).abs() < 1e-14);
        assert!((g.wing_cols() as f64 * g.dy() - p.span).abs() < 1e-15);
        assert!(g.dx() <= p.root_chord / 20.0 + 1e-15);
        assert!(!g.leading_edge_subsonic() && !g.trailing_edge_subsonic());
        // Every box behind the (supersonic) trailing edge is an extension box, outboard of the
        // tip only diaphragm boxes.
        for i in 0..g.rows() {
            for j in 0..g.cols() {
                let (x, y) = g.box_centre(i, j);
                let c = g.class(i, j);
                if j >= g.wing_cols() {
                    assert!(matches!(c, BoxClass::Diaphragm | BoxClass::Outside));
                } else if p.contains(x, y) {
                    assert_eq!(c, BoxClass::Wing);
                } else if x > p.x_te(y) {
                    assert!(matches!(c, BoxClass::Extension | BoxClass::Outside));
                } else {
                    assert!(matches!(c, BoxClass::LeadingEdgeSliver | BoxClass::Outside));
                }
            }
        }
    }

    #[test]
    fn subsonic_edges_get_diaphragm_and_wake() {
        // Λ = 60°: tan Λ = 1.73 > β(1.5) = 1.12, both edges subsonic for an untapered fin.
        let p = Planform {
            root_chord: 0.1,
            tip_chord: 0.1,
            span: 0.2,
            sweep_le_rad: 60f64.to_radians(),
        };
        let g = BoxGrid::new(&p, 1.5, &params(12)).unwrap();
        assert!(g.leading_edge_subsonic() && g.trailing_edge_subsonic());
        let count = |c: BoxClass| g.classes().iter().filter(|&&k| k == c).count();
        println!(
            "Λ 60° M 1.5: wing {}, diaphragm {}, wake {}",
            count(BoxClass::Wing),
            count(BoxClass::Diaphragm),
            count(BoxClass::Wake)
        );
        assert!(count(BoxClass::Diaphragm) > 0 && count(BoxClass::Wake) > 0);
        assert_eq!(count(BoxClass::Extension), 0);
        assert_eq!(count(BoxClass::LeadingEdgeSliver), 0);
    }

    #[test]
    fn interpolation_along_a_column() {
        let nodes = [7, 8, 9];
        let xi = [0.5, 1.5, 2.5];
        let i = interpolation(&nodes, &xi, 0.25);
        assert_eq!((i.a, i.b, i.t), (None, 7, 0.5));
        let i = interpolation(&nodes, &xi, 2.0);
        assert_eq!((i.a, i.b, i.t), (Some(8), 9, 0.5));
        let i = interpolation(&nodes, &xi, 3.0);
        assert_eq!((i.a, i.b, i.t), (Some(8), 9, 1.5));
    }

    #[test]
    fn memory_limit_is_a_typed_error() {
        let p = Planform {
            root_chord: 0.1,
            tip_chord: 0.1,
            span: 10.0,
            sweep_le_rad: 0.0,
        };
        let e = BoxGrid::new(&p, 3.0, &params(100)).unwrap_err();
        println!("{e}");
        assert!(matches!(e, LiftingSurfaceError::TooManyBoxes { .. }));
    }
}
