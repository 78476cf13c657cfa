//! The structural and aerodynamic grid of the fin (physics.md §2).
//!
//! `n_c × n_s` bilinear quadrilaterals. Node lines are at constant y (streamwise strips,
//! `j = 0` at the root, `j = n_s` at the tip) and run from the leading edge (`i = 0`) to the
//! trailing edge (`i = n_c`). Node `(i, j)` has index `j (n_c + 1) + i`: chordwise fastest,
//! which keeps the bandwidth of the assembled matrices small. Along each strip the
//! leading-edge bevel, the flat and the trailing-edge bevel are divided uniformly into the
//! element counts of [`Fin::chordwise_split`], so the bevel break lines are node lines and
//! the bilinear thickness interpolation reproduces the section exactly.

use super::fin::Fin;

/// Nodes, nodal thickness and element connectivity of the fin grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Elements along the chord.
    pub n_c: usize,
    /// Elements along the span.
    pub n_s: usize,
    /// Node x \[m\] (body axes, origin at the root leading edge).
    pub x: Vec<f64>,
    /// Node y \[m\].
    pub y: Vec<f64>,
    /// Section thickness at the node \[m\].
    pub thickness: Vec<f64>,
}

impl Mesh {
    /// Builds the grid of a validated fin.
    pub fn new(fin: &Fin) -> Self {
        let def = fin.definition();
        let n_c = def.mesh.chordwise;
        let n_s = def.mesh.spanwise;
        let split = fin.chordwise_split();
        let (t, l_le, l_te) = (
            def.section.thickness,
            def.section.le_bevel,
            def.section.te_bevel,
        );
        let n_nodes = (n_c + 1) * (n_s + 1);
        let mut x = Vec::with_capacity(n_nodes);
        let mut y = Vec::with_capacity(n_nodes);
        let mut thickness = Vec::with_capacity(n_nodes);
        for j in 0..=n_s {
            let yj = def.planform.span * j as f64 / n_s as f64;
            let x_le = fin.leading_edge_at(yj);
            let chord = fin.chord_at(yj);
            let breaks = [0.0, l_le, chord - l_te, chord];
            for i in 0..=n_c {
                let (s, th) = chordwise_station(i, split, breaks, t);
                x.push(x_le + s);
                y.push(yj);
                thickness.push(th);
            }
        }
        Self {
            n_c,
            n_s,
            x,
            y,
            thickness,
        }
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.x.len()
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.n_c * self.n_s
    }

    /// Index of node `(i, j)` (chordwise `i`, spanwise `j`).
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> usize {
        j * (self.n_c + 1) + i
    }

    /// The four nodes of element `(i, j)`, counter-clockwise seen from +z:
    /// `(i, j), (i+1, j), (i+1, j+1), (i, j+1)`.
    #[inline]
    pub fn element_nodes(&self, i: usize, j: usize) -> [usize; 4] {
        [
            self.node(i, j),
            self.node(i + 1, j),
            self.node(i + 1, j + 1),
            self.node(i, j + 1),
        ]
    }

    /// Node index at the tip (`j = n_s`) closest to mid-chord, and the exact mid-chord
    /// interpolation weights: `(node_a, node_b, weight_b)` with the mid-chord value
    /// `(1 − w) v_a + w v_b`.
    pub fn tip_mid_chord(&self) -> (usize, usize, f64) {
        let j = self.n_s;
        let x_le = self.x[self.node(0, j)];
        let x_te = self.x[self.node(self.n_c, j)];
        let x_mid = 0.5 * (x_le + x_te);
        for i in 0..self.n_c {
            let (a, b) = (self.node(i, j), self.node(i + 1, j));
            if self.x[b] >= x_mid {
                let w = (x_mid - self.x[a]) / (self.x[b] - self.x[a]);
                return (a, b, w);
            }
        }
        let last = self.node(self.n_c, j);
        (last, last, 0.0)
    }
}

/// Weights of the bilinear interpolation of a nodal field at one point of the planform
/// ([`Mesh::stencil`]): the value there is Σ `value[a]` f(`nodes[a]`), its streamwise
/// derivative ∂f/∂x at constant y is Σ `d_dx[a]` f(`nodes[a]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stencil {
    pub nodes: [usize; 4],
    pub value: [f64; 4],
    /// [1/m].
    pub d_dx: [f64; 4],
}

impl Mesh {
    /// The interpolation stencil of the point (x, y) \[m\], clamped into the planform.
    ///
    /// Node lines are at constant y, so on element (i, j) the isoparametric coordinate
    /// η = (y − y_j)/(y_{j+1} − y_j) follows from y alone; at that η the chordwise stations
    /// x_i(η) = (1 − η) x_{i,j} + η x_{i,j+1} are increasing in i, the element is the one
    /// with x_i(η) ≤ x ≤ x_{i+1}(η) and ξ = (x − x_i(η))/(x_{i+1}(η) − x_i(η)); the bilinear
    /// shape functions are then evaluated at (ξ, η), and ∂/∂x at constant y is
    /// (∂/∂ξ)/(x_{i+1}(η) − x_i(η)).
    pub fn stencil(&self, x: f64, y: f64) -> Stencil {
        let (nc, ns) = (self.n_c, self.n_s);
        let (y0, y1) = (self.y[self.node(0, 0)], self.y[self.node(0, ns)]);
        let dy = (y1 - y0) / ns as f64;
        let t = ((y - y0) / dy).clamp(0.0, ns as f64);
        let j = (t.floor() as usize).min(ns - 1);
        let eta = t - j as f64;
        let station =
            |i: usize| (1.0 - eta) * self.x[self.node(i, j)] + eta * self.x[self.node(i, j + 1)];
        let x = x.clamp(station(0), station(nc));
        // the last station not beyond x, and the element that starts there
        let (mut lo, mut hi) = (0, nc);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if station(mid) <= x {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let i = lo;
        let (xa, xb) = (station(i), station(i + 1));
        let len = xb - xa;
        let xi = ((x - xa) / len).clamp(0.0, 1.0);
        Stencil {
            nodes: [
                self.node(i, j),
                self.node(i + 1, j),
                self.node(i + 1, j + 1),
                self.node(i, j + 1),
            ],
            value: [
                (1.0 - xi) * (1.0 - eta),
                xi * (1.0 - eta),
                xi * eta,
                (1.0 - xi) * eta,
            ],
            d_dx: [-(1.0 - eta) / len, (1.0 - eta) / len, eta / len, -eta / len],
        }
    }
}

/// Chordwise distance from the leading edge and thickness of node `i` of a strip whose
/// region boundaries are `breaks` = [0, l_LE, c − l_TE, c] and region element counts
/// `split`.
fn chordwise_station(i: usize, split: [usize; 3], breaks: [f64; 4], t: f64) -> (f64, f64) {
    let mut first = 0;
    for region in 0..3 {
        let n = split[region];
        if i <= first + n && n > 0 {
            let frac = (i - first) as f64 / n as f64;
            let s = breaks[region] + frac * (breaks[region + 1] - breaks[region]);
            let th = match region {
                0 => t * frac,
                1 => t,
                _ => t * (1.0 - frac),
            };
            return (s, th);
        }
        first += n;
    }
    (breaks[3], if split[2] > 0 { 0.0 } else { t })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::fin::FinDefinition;

    #[test]
    fn atm_grid_is_uniform_with_bevels_on_node_lines() {
        let fin = Fin::default();
        let mesh = Mesh::new(&fin);
        assert_eq!(mesh.node_count(), 21 * 45);
        for i in 0..=20 {
            let n = mesh.node(i, 0);
            assert!((mesh.x[n] - 0.005 * i as f64).abs() < 1e-15);
            let expect = if i <= 3 {
                0.002 * i as f64 / 3.0
            } else if i >= 17 {
                0.002 * (20 - i) as f64 / 3.0
            } else {
                0.002
            };
            assert!((mesh.thickness[n] - expect).abs() < 1e-15, "node {i}");
        }
        let tip = mesh.node(0, 44);
        assert!((mesh.y[tip] - 0.22).abs() < 1e-15);
        assert!((mesh.x[tip] - 0.22 * 30f64.to_radians().tan()).abs() < 1e-15);
        let (a, b, w) = mesh.tip_mid_chord();
        assert_eq!((a, b), (mesh.node(9, 44), mesh.node(10, 44)));
        assert!((w - 1.0).abs() < 1e-12);
    }

    /// The stencil reproduces the fields the isoparametric bilinear elements represent
    /// exactly on any grid (linear ones, a + b x + c y) and their x-derivative, on swept
    /// untapered and tapered grids, and clamps points outside the planform onto it.
    #[test]
    fn stencil_interpolates_bilinear_fields() {
        for tip in [0.1, 0.06] {
            let mut d = FinDefinition::default();
            d.planform.tip_chord = tip;
            d.mesh.chordwise = 7;
            d.mesh.spanwise = 5;
            let mesh = Mesh::new(&Fin::new(d).unwrap());
            let f = |x: f64, y: f64| 1.0 + 2.0 * x - 3.0 * y;
            let fx = |_x: f64, _y: f64| 2.0;
            let nodal: Vec<f64> = (0..mesh.node_count())
                .map(|n| f(mesh.x[n], mesh.y[n]))
                .collect();
            let eval = |x: f64, y: f64| {
                let s = mesh.stencil(x, y);
                let v: f64 = (0..4).map(|a| s.value[a] * nodal[s.nodes[a]]).sum();
                let d: f64 = (0..4).map(|a| s.d_dx[a] * nodal[s.nodes[a]]).sum();
                (v, d)
            };
            for (y, u) in [
                (0.0, 0.0),
                (0.013, 0.3),
                (0.1, 0.55),
                (0.2199, 0.97),
                (0.22, 1.0),
            ] {
                let fin = Fin::new(d).unwrap();
                let x = fin.leading_edge_at(y) + u * fin.chord_at(y);
                let (v, dv) = eval(x, y);
                assert!((v - f(x, y)).abs() < 1e-12, "tip {tip}: f({x}, {y}) = {v}");
                assert!(
                    (dv - fx(x, y)).abs() < 1e-9,
                    "tip {tip}: fx({x}, {y}) = {dv}"
                );
            }
            // outside: clamped to the nearest edge station
            let (v, _) = eval(-1.0, 0.0);
            assert!((v - f(0.0, 0.0)).abs() < 1e-12);
        }
    }

    #[test]
    fn tapered_uniform_plate() {
        let mut d = FinDefinition::default();
        d.planform.tip_chord = 0.05;
        d.section.le_bevel = 0.0;
        d.section.te_bevel = 0.0;
        d.section.thickness = 0.004;
        d.mesh.chordwise = 4;
        d.mesh.spanwise = 2;
        let mesh = Mesh::new(&Fin::new(d).unwrap());
        assert!(mesh.thickness.iter().all(|&t| t == 0.004));
        let te_tip = mesh.node(4, 2);
        let le_tip = mesh.node(0, 2);
        assert!((mesh.x[te_tip] - mesh.x[le_tip] - 0.05).abs() < 1e-15);
    }
}
