//! The model's part of the FMU documentation (`documentation/index.html`): method,
//! validity limits and validation, an HTML fragment the `fmu-build` crate inserts verbatim.

/// The method/validity/validation section of `documentation/index.html`, an HTML fragment
/// inserted verbatim between the markers `<!-- BEGIN MODEL DOCUMENTATION -->` and
/// `<!-- END MODEL DOCUMENTATION -->`. The physics side owns this text.
pub const HTML_BODY: &str = r#"<h2>Method</h2>
<p>SE/LPT after M.-C. Meijer, <em>Aeroelastic prediction methods in supersonic flows for
missile design</em> (MSc dissertation, University of the Witwatersrand):</p>
<ul>
<li>Structure: trapezoidal fin, 4-node Mindlin&ndash;Reissner plate elements
(bilinear thickness, 2&times;2 bending, MITC4 assumed transverse shear (Bathe &amp; Dvorkin 1985), &kappa; = 5/6, lumped mass
with rotary inertia), root clamped (<code>mount.kind</code> = Clamped) or all-movable on a
spindle about the hinge axis (Spindle: a rigid root rib with one pitch DOF &theta; held by the
actuator moment &minus;k<sub>&theta;</sub> D(&theta; &minus; &delta;) &minus; c<sub>&theta;</sub> d&theta;/dt,
D the free-play dead zone of half-width g, &delta; the input <code>delta</code>), reduced to its
lowest normal modes (shift-invert Lanczos on a sparse Cholesky factor; mass-normalised; sign: tip
leading-edge deflection positive). On a spindle the basis is the n &minus; 1 lowest modes with
the actuator plus the rigid pitch (Rayleigh&ndash;Ritz), exact for the command's static response
and the in-gap state: retain one mode more than the analysis needs.</li>
<li>Steady loads: 2-D strip shock-expansion theory along every streamwise node line, upper and
lower surface, on the deformed shape (full oblique-shock and Prandtl&ndash;Meyer relations);
free-stream temperature from the 1976 U.S. Standard Atmosphere at P&infin; = 2q/(&gamma;M&sup2;)
unless <code>solver.static_temperature</code> is set.</li>
<li>Unsteady increments: local piston theory of order 1&ndash;3 about the SE state
(coefficient sets Van Dyke/Donovan, Lighthill, NASTRAN, shock-corrected), steady downwash
w<sub>0</sub> = 0 by default (<code>solver.piston_downwash</code>).</li>
<li>Lifting-surface correction (default, <code>solver.aerodynamics</code> = LiftingSurface): the
Mach box method on the planform (root as a wall), steady and harmonic, Richardson-extrapolated;
the modal correction &Delta;Q = Q<sub>3D</sub> &minus; Q<sub>PT1</sub> (lifting surface minus its
own strip counterpart) adds tip and root Mach cones, sweep and frequency effects to the
nonlinear strip loads, in the time domain as a rational function with
<code>solver.lag_terms</code> lag states per mode (with lags, no s&#772;&sup2; added-mass term: the
correction vanishes against piston theory at high frequency); built once per Mach number (rebuilt when
Mach moves by more than 0.01). On low-aspect-ratio fins at M &le; 2 strips alone over-predict
the flutter q.</li>
<li>Time marching: Newmark average acceleration (default &Delta;t = T<sub>min</sub>/&pi;&sup2;),
strong coupling by quasi-Newton sub-iteration on the exact aerodynamic Jacobian, stopped by the
Hairer&ndash;Wanner error estimate of the updated iterate (the same solution as the fixed-point
scheme to <code>solver.coupling_tolerance</code>); formulations modal (default), full order, and
linearised (exact discretisation of the LTI system). Each <code>fmi2DoStep</code> sub-steps at
most the internal &Delta;t with the inputs held; a step that fails is not committed.</li>
<li>Stability: exact linearisation (forward-mode dual numbers) about the static equilibrium,
eigenvalues of the state matrix, flutter q by root tracking over q, Zimmerman&ndash;Weissenburger
margin of the coupling pair. The flutter outputs are recomputed when Mach moves by more than
0.01 or the incidence by more than 0.5&deg;; the q search covers 0&ndash;500 kPa (capped at
sea-level P&infin; with the standard atmosphere). <code>flutter_margin</code> = 1 &minus; q/q<sub>F</sub>;
<code>q_flutter</code> = 0 when no mode goes unstable in the range. The search never evaluates a q
between still air and the lowest q it resolves, &gamma;/2 M&sup2; &times; 0.3734 Pa (P&infin; at
86 km, the end of the standard atmosphere; 2.35 Pa at M 3): if a mode is unstable there already,
<code>q_flutter</code> is that q and the flutter point is at or below it (a very flexible fin),
and <code>flutter_margin</code> = 1 &minus; q/q<sub>F</sub> is an upper bound. Eigenvalues: balanced
Francis QR with exceptional shifts (faer), every eigenpair checked by its residual. With
free-play the flutter outputs are those of the linear system (the spring k<sub>&theta;</sub>);
<code>lco_amplitude</code> is the largest stable free-play limit cycle of &theta; at the current
inputs by the describing function of the dead zone (0 when none).</li>
</ul>
<h2>Validity limits</h2>
<ul>
<li>M &gt; 1 everywhere on the fin; attached leading-edge shock and every compression turn below
the detachment angle; expansions below &nu;<sub>max</sub>. Outside: <code>fmi2Discard</code> with
a message naming strip, surface, node, local Mach number, turn and limit.</li>
<li>Thin sections: t/c &le; 0.10; linear plate: deflections of the order of the thickness or
more are outside the structural model's validity.</li>
<li>Strips alone (<code>solver.aerodynamics</code> = Strip): no spanwise flow, no tip or root
effects; the correction adds them in linear theory (small amplitude, thin fin; its frequency
range is limited by the boxes, 1 rad of kernel phase per box). The nodal averaging of the SE
segment pressures lowers C<sub>A</sub> by ~8 % on a 20-element chord (first order in the
spacing).</li>
</ul>
<h2>Validation (ATM wing: the approximated Torii&ndash;Matsuzaki flutter wind-tunnel wing)</h2>
<table border="1" cellpadding="3">
<tr><th>quantity</th><th>reference</th><th>this model</th></tr>
<tr><td>mass</td><td>0.104 kg</td><td>0.10397 kg</td></tr>
<tr><td>f<sub>1</sub>&hellip;f<sub>6</sub> (20&times;44)</td><td>NASTRAN 26.56, 148.50, 194.97, 417.77, 594.91, 781.21 Hz</td><td>26.36, 147.38, 191.87, 413.77, 582.78, 770.62 Hz</td></tr>
<tr><td>rigid C<sub>N</sub>, C<sub>A</sub>, C<sub>M</sub> (M 2.51, &alpha; 0.5&deg;, 108 kPa)</td><td>dissertation 1.529e&minus;2, 2.137e&minus;3, &minus;1.697e&minus;2; Euler 1.476e&minus;2, 2.286e&minus;3, &minus;1.609e&minus;2</td><td>1.5238e&minus;2, 2.1306e&minus;3, &minus;1.6909e&minus;2</td></tr>
<tr><td>rigid C<sub>N</sub>, C<sub>M</sub> with the correction</td><td>Euler 1.476e&minus;2, &minus;1.609e&minus;2</td><td>1.4871e&minus;2, &minus;1.6123e&minus;2</td></tr>
<tr><td>linearised flutter (M 2.51, &alpha; 0.5&deg;)</td><td>experiment 113.5 kPa; dissertation 124.5 kPa, &asymp;108 Hz</td><td>default (corrected) 102.8 kPa, 102.0 Hz; strips alone 122.4 kPa, 107.7 Hz; mode 2 unstable coalescing with mode 1</td></tr>
</table>
"#;
