<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AeroelasticFin" guid="{7963b4bc-e0af-5f90-f6cf-f4f0150114f9}" description="Supersonic aeroelastic missile fin: Mindlin-Reissner plate finite elements in normal modes, shock-expansion strips with local piston theory, Newmark time marching with strong coupling" version="0.1.0" license="MIT" generationTool="aerofin fmu-build 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="AeroelasticFin" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="K">
      <BaseUnit K="1"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="PistonCoefficients" description="Coefficient set of local piston theory">
      <Enumeration>
        <Item name="VanDyke" value="1" description="Donovan / Van Dyke coefficients at the local Mach number"/>
        <Item name="Lighthill" value="2" description="Lighthill&apos;s hypersonic coefficients 1, (gamma+1)/4, (gamma+1)/12"/>
        <Item name="Nastran" value="3" description="MSC NASTRAN piston theory: Van Dyke c1, c2 with Lighthill c3"/>
        <Item name="ShockCorrected" value="4" description="Van Dyke with the oblique-shock third-order term in compression"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Formulation" description="Formulation of the coupled aeroelastic dynamics">
      <Enumeration>
        <Item name="modal" value="1" description="Nonlinear, in the retained normal modes"/>
        <Item name="full_order" value="2" description="Nonlinear, in all unconstrained finite-element DOF"/>
        <Item name="linearised" value="3" description="Linearised about the static aeroelastic equilibrium"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Aerodynamics" description="Aerodynamics of the loads">
      <Enumeration>
        <Item name="LiftingSurface" value="1" description="SE/LPT with the linear supersonic lifting-surface correction (tip and root Mach cones, sweep, frequency dependence)"/>
        <Item name="Strip" value="2" description="SE/LPT on 2-D strips alone"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="PistonDownwash" description="Steady normal velocity w0 about which local piston theory is expanded">
      <Enumeration>
        <Item name="Motion" value="1" description="w0 = 0: the SE flow is tangent to the deformed surface, LPT sees the motion-induced normal velocity only"/>
        <Item name="SurfaceInclination" value="2" description="w0 = V_SE tan(surface inclination), the dissertation&apos;s form (counts the steady turn twice; for comparison)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="MountKind" description="Root mount of the fin">
      <Enumeration>
        <Item name="Clamped" value="1" description="Root chord fully clamped"/>
        <Item name="Spindle" value="2" description="All-movable fin: rigid root rib pitching about the hinge axis, held by the actuator (stiffness, damping, free-play)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Model events: structural model built, equilibrium found"/>
    <Category name="logStatusWarning" description="Messages accompanying fmi2Warning"/>
    <Category name="logStatusDiscard" description="Messages accompanying fmi2Discard"/>
    <Category name="logStatusError" description="Messages accompanying fmi2Error"/>
    <Category name="logAll" description="Verbose trace of every FMI call and internal step"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="0.1" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="Mach" valueReference="0" description="Free-stream Mach number (must be &gt; 1)" causality="input" variability="continuous">
      <Real unit="1" min="1.0" start="2.51"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="q" valueReference="1" description="Free-stream dynamic pressure" causality="input" variability="continuous">
      <Real unit="Pa" min="0.0" start="50000.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="alpha" valueReference="2" description="Fin incidence (angle of attack), positive nose up" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.008726646259971648"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="delta" valueReference="3" description="Commanded fin deflection (actuator command) of a spindle-mounted fin, positive nose up; ignored by a clamped fin" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="tip_deflection" valueReference="100" description="Transverse deflection of the tip at mid-chord" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="tip_le_deflection" valueReference="101" description="Transverse deflection of the tip leading edge" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="tip_te_deflection" valueReference="102" description="Transverse deflection of the tip trailing edge" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="tip_twist" valueReference="103" description="Elastic twist of the tip chord, positive nose up" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="hinge_moment" valueReference="104" description="Aerodynamic moment about the hinge axis x = hinge.x_root, positive nose up" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="CN" valueReference="105" description="Normal-force coefficient (S_ref = planform area)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="CA" valueReference="106" description="Axial-force coefficient" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="CM" valueReference="107" description="Pitching-moment coefficient about the root leading edge (mean aerodynamic chord)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="CL" valueReference="108" description="Lift coefficient" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="CD" valueReference="109" description="Drag coefficient" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="CH" valueReference="110" description="Hinge-moment coefficient" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="flutter_margin" valueReference="111" description="1 - q/q_flutter at the current Mach number and incidence (1 in still air, 0 at flutter)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="q_flutter" valueReference="112" description="Flutter dynamic pressure at the current Mach number and incidence (0: no flutter in the search range; gamma/2 Mach^2 x 0.3734 Pa, the lowest q resolved, when a mode is unstable there already: flutter at or below that q)" causality="output" variability="continuous" initial="calculated">
      <Real unit="Pa"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="flutter_frequency" valueReference="113" description="Frequency of the flutter mode at q_flutter" causality="output" variability="continuous" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="zw_flutter_margin" valueReference="114" description="Normalised Zimmerman-Weissenburger flutter margin of the coupling mode pair" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="min_damping_ratio" valueReference="115" description="Smallest damping ratio of the linearised aeroelastic modes" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="fin_rotation" valueReference="116" description="Pitch rotation of a spindle-mounted fin about the hinge axis, positive nose up (0 when clamped)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="actuator_moment" valueReference="117" description="Moment of the actuator on a spindle-mounted fin, -k D(theta - delta) - c dtheta/dt, positive nose up (0 when clamped)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="lco_amplitude" valueReference="118" description="Free-play limit-cycle amplitude of the fin rotation at the current inputs (describing function, the largest stable one; 0 when none)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="x[1]" valueReference="200" description="Modal coordinate of mode 1 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="x[2]" valueReference="201" description="Modal coordinate of mode 2 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="x[3]" valueReference="202" description="Modal coordinate of mode 3 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="x[4]" valueReference="203" description="Modal coordinate of mode 4 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="x[5]" valueReference="204" description="Modal coordinate of mode 5 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="x[6]" valueReference="205" description="Modal coordinate of mode 6 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="x[7]" valueReference="206" description="Modal coordinate of mode 7 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="x[8]" valueReference="207" description="Modal coordinate of mode 8 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="x[9]" valueReference="208" description="Modal coordinate of mode 9 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="x[10]" valueReference="209" description="Modal coordinate of mode 10 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="x[11]" valueReference="210" description="Modal coordinate of mode 11 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="x[12]" valueReference="211" description="Modal coordinate of mode 12 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="x[13]" valueReference="212" description="Modal coordinate of mode 13 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="x[14]" valueReference="213" description="Modal coordinate of mode 14 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="x[15]" valueReference="214" description="Modal coordinate of mode 15 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="x[16]" valueReference="215" description="Modal coordinate of mode 16 (mass-normalised modes; 0 beyond the retained modes)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="planform.root_chord" valueReference="300" description="Root chord c_r" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.1"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="planform.tip_chord" valueReference="301" description="Tip chord c_t" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.1"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="planform.span" valueReference="302" description="Span b (root to tip)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.22"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="planform.sweep_le" valueReference="303" description="Leading-edge sweep angle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-1.5707963267948966" max="1.5707963267948966" start="0.5235987755982988"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="section.thickness" valueReference="304" description="Thickness t of the flat" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.002"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="section.le_bevel" valueReference="305" description="Streamwise length of the leading-edge bevel" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.015"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="section.te_bevel" valueReference="306" description="Streamwise length of the trailing-edge bevel" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.015"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="material.youngs_modulus" valueReference="307" description="Young&apos;s modulus E" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="0.0" start="73100000000.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="material.poisson_ratio" valueReference="308" description="Poisson&apos;s ratio nu" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-1.0" max="0.5" start="0.33"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="material.density" valueReference="309" description="Density rho" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="0.0" start="2780.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="mesh.chordwise" valueReference="310" description="Number of chordwise elements" causality="parameter" variability="fixed" initial="exact">
      <Integer min="3" start="20"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="mesh.spanwise" valueReference="311" description="Number of spanwise elements" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" start="44"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="modes" valueReference="312" description="Number of retained normal modes" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="16" start="6"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="hinge.x_root" valueReference="313" description="Chordwise position of the spanwise hinge axis, from the root leading edge" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.05"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="mount.kind" valueReference="314" description="Root mount: clamped, or a spindle on the hinge axis held by the actuator" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="MountKind" start="1"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="mount.hinge_stiffness" valueReference="315" description="Actuator (hinge) stiffness k_theta of a spindle mount (ignored when clamped)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" min="0.0" start="800.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="mount.hinge_damping" valueReference="316" description="Viscous hinge damping c_theta of a spindle mount (ignored when clamped)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="mount.freeplay" valueReference="317" description="Free-play half-width g of the actuator of a spindle mount (0: a linear spring; ignored when clamped)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="0.0" max="0.1" start="0.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="mount.spindle_inertia" valueReference="318" description="Spindle and actuator inertia I_s about the hinge axis (ignored when clamped)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="aero_vectors" valueReference="319" description="Aerodynamic static-correction vectors added to the modes (0: none; at most 2 modes, modes + aero_vectors &lt;= 16)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="16" start="0"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="solver.piston_order" valueReference="400" description="Order of local piston theory" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="3" start="3"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="solver.piston_coefficients" valueReference="401" description="Coefficient set of local piston theory" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="PistonCoefficients" start="1"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="solver.formulation" valueReference="402" description="Formulation of the coupled dynamics" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Formulation" start="1"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="solver.structural_damping" valueReference="403" description="Modal structural damping ratio zeta_s" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="solver.dt" valueReference="404" description="Internal time step of the Newmark scheme (0 = T_min/pi^2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="solver.coupling_tolerance" valueReference="405" description="Relative tolerance of the strong-coupling iteration" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" start="1e-10"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="solver.max_coupling_iterations" valueReference="406" description="Iteration cap of the strong-coupling iteration per sub-step" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" start="50"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="solver.start_at_equilibrium" valueReference="407" description="Start at the static aeroelastic equilibrium (true) or undeformed (false)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="solver.static_temperature" valueReference="408" description="Free-stream static temperature (0 = standard atmosphere at the static pressure)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="K" min="0.0" start="0.0"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="solver.initial_modal_velocity" valueReference="409" description="Initial velocity of modal coordinate solver.perturb_mode, for disturbance studies" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="solver.perturb_mode" valueReference="410" description="Mode that receives solver.initial_modal_velocity" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="16" start="1"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="solver.aerodynamics" valueReference="411" description="Aerodynamics: SE/LPT with the lifting-surface correction, or strips alone" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Aerodynamics" start="1"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="solver.lifting_surface_boxes" valueReference="412" description="Mach boxes along the root chord of the lifting-surface correction" causality="parameter" variability="fixed" initial="exact">
      <Integer min="8" max="400" start="24"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="solver.lag_terms" valueReference="413" description="Lag terms of the rational function approximation of the lifting-surface correction" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="4" start="2"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="solver.piston_downwash" valueReference="414" description="Steady downwash w0 of local piston theory: 0 (Motion) or the surface inclination" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="PistonDownwash" start="1"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="solver.reduced_loads_tolerance" valueReference="415" description="0: exact SE/LPT loads in the modal sub-iteration; &gt; 0: the reduced-order cubic load model (at most 8 modes), fitted at a held flight condition, with its measured relative error within this value (e.g. 1e-8), exact outside its trust region" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="0.01" start="0.0"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="f[1]" valueReference="500" description="Natural frequency of structural mode 1 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="f[2]" valueReference="501" description="Natural frequency of structural mode 2 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="f[3]" valueReference="502" description="Natural frequency of structural mode 3 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="f[4]" valueReference="503" description="Natural frequency of structural mode 4 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="f[5]" valueReference="504" description="Natural frequency of structural mode 5 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="f[6]" valueReference="505" description="Natural frequency of structural mode 6 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="f[7]" valueReference="506" description="Natural frequency of structural mode 7 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="f[8]" valueReference="507" description="Natural frequency of structural mode 8 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="f[9]" valueReference="508" description="Natural frequency of structural mode 9 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="f[10]" valueReference="509" description="Natural frequency of structural mode 10 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="f[11]" valueReference="510" description="Natural frequency of structural mode 11 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="f[12]" valueReference="511" description="Natural frequency of structural mode 12 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="f[13]" valueReference="512" description="Natural frequency of structural mode 13 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="f[14]" valueReference="513" description="Natural frequency of structural mode 14 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="f[15]" valueReference="514" description="Natural frequency of structural mode 15 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="f[16]" valueReference="515" description="Natural frequency of structural mode 16 in vacuo (0 beyond the retained modes)" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="mass" valueReference="520" description="Mass of the fin" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="6" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="7" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="9" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="10" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="11" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="12" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="13" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="14" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="16" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="17" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="18" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="19" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="20" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="21" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="22" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="23" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="24" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="25" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="26" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="27" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="28" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="29" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="30" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="31" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="32" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="33" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="34" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="35" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="36" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="37" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="38" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="39" dependencies="1 2 3 4" dependenciesKind="dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
      <Unknown index="26"/>
      <Unknown index="27"/>
      <Unknown index="28"/>
      <Unknown index="29"/>
      <Unknown index="30"/>
      <Unknown index="31"/>
      <Unknown index="32"/>
      <Unknown index="33"/>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="92"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
