<?xml version="1.0" encoding="UTF-8"?>
<!-- The single source of the Vehicle5Dof variable list. fmu/build.rs generates the Rust
     variable table from this file; cargo xtask fmu substitutes the GUID placeholder with
     the FNV-1a-128 hash of this text (fmu/src/guid.rs) when packaging. -->
<fmiModelDescription fmiVersion="2.0" modelName="Vehicle5Dof" guid="{@GUID@}"
  description="5-DOF vehicle vibration model (half car plus seat) excited by a non-stationary random road, a double bump or an external road; running peak and RMS aggregates as outputs"
  generationTool="mfde vehicle5dof (Rust)" version="0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Vehicle5Dof" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canGetAndSetFMUstate="true" canSerializeFMUstate="true" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m3"><BaseUnit m="3"/></Unit>
    <Unit name="1/m"><BaseUnit m="-1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <!-- FMI 2.0 base-unit exponents are integers, so m/s^1.75 (the unit of a vibration dose
         value, ISO 2631-1) is declared by name only. -->
    <Unit name="m/s1.75"/>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="RoadType" description="Road driving the wheels">
      <Enumeration>
        <Item name="random" value="0" description="Non-stationary random road from road_seed"/>
        <Item name="double_bump" value="1" description="Two (1 - cos) bumps"/>
        <Item name="external" value="2" description="Road heights from the inputs z_p1_in, z_p2_in"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Discarded calls"/>
    <Category name="logStatusError" description="Errors (always reported)"/>
    <Category name="logStatusFatal" description="Fatal errors (always reported)"/>
    <Category name="logCalls" description="Every FMI function call"/>
    <Category name="logAll" description="All of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 -->
    <ScalarVariable name="k_ss" valueReference="1" description="Seat stiffness (design variable)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="50000" max="150000" start="100000"/>
    </ScalarVariable>
    <!-- 2 -->
    <ScalarVariable name="c_ss" valueReference="2" description="Seat damping (design variable)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="1000" max="4000" start="2500"/>
    </ScalarVariable>
    <!-- 3 -->
    <ScalarVariable name="k_s1" valueReference="3" description="Front suspension stiffness (design variable)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="10000" max="20000" start="15000"/>
    </ScalarVariable>
    <!-- 4 -->
    <ScalarVariable name="c_s1" valueReference="4" description="Front suspension damping (design variable)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="500" max="2000" start="1250"/>
    </ScalarVariable>
    <!-- 5 -->
    <ScalarVariable name="k_s2" valueReference="5" description="Rear suspension stiffness (design variable)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="10000" max="20000" start="15000"/>
    </ScalarVariable>
    <!-- 6 -->
    <ScalarVariable name="c_s2" valueReference="6" description="Rear suspension damping (design variable)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="500" max="2000" start="1250"/>
    </ScalarVariable>
    <!-- 7 -->
    <ScalarVariable name="r" valueReference="7" description="Seat position ahead of the sprung-mass centre of mass (design variable)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="0.5" start="0.25"/>
    </ScalarVariable>
    <!-- 8 -->
    <ScalarVariable name="m_1" valueReference="8" description="Front unsprung mass (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.001" start="40"/>
    </ScalarVariable>
    <!-- 9 -->
    <ScalarVariable name="m_2" valueReference="9" description="Rear unsprung mass (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.001" start="40"/>
    </ScalarVariable>
    <!-- 10 -->
    <ScalarVariable name="m_c" valueReference="10" description="Seat plus driver mass (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.001" start="75"/>
    </ScalarVariable>
    <!-- 11 -->
    <ScalarVariable name="m_s" valueReference="11" description="Sprung mass (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.001" start="730"/>
    </ScalarVariable>
    <!-- 12 -->
    <ScalarVariable name="I_s" valueReference="12" description="Sprung-mass pitch moment of inertia (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.001" start="1230"/>
    </ScalarVariable>
    <!-- 13 -->
    <ScalarVariable name="k_p1" valueReference="13" description="Front tyre stiffness (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="1" start="175500"/>
    </ScalarVariable>
    <!-- 14 -->
    <ScalarVariable name="k_p2" valueReference="14" description="Rear tyre stiffness (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="1" start="175500"/>
    </ScalarVariable>
    <!-- 15 -->
    <ScalarVariable name="l_1" valueReference="15" description="Distance from the centre of mass to the front axle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="1.011"/>
    </ScalarVariable>
    <!-- 16 -->
    <ScalarVariable name="l_2" valueReference="16" description="Distance from the centre of mass to the rear axle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="1.803"/>
    </ScalarVariable>
    <!-- 17 -->
    <ScalarVariable name="road_type" valueReference="17" description="Road driving the wheels: 0 random, 1 double bump, 2 external (inputs z_p1_in, z_p2_in)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="RoadType" start="0"/>
    </ScalarVariable>
    <!-- 18 -->
    <ScalarVariable name="road_seed" valueReference="18" description="Seed of the random road; the same seed gives the same road on every platform and for every step size" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <!-- 19 -->
    <ScalarVariable name="n_c" valueReference="19" description="Cut-off spatial frequency of the random road (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/m" min="1e-6" start="0.01"/>
    </ScalarVariable>
    <!-- 20 -->
    <ScalarVariable name="n_0" valueReference="20" description="Reference spatial frequency of the random road" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1/m" min="0" start="0.1"/>
    </ScalarVariable>
    <!-- 21 -->
    <ScalarVariable name="G_q" valueReference="21" description="Road roughness G_q(n_0); 256e-6 m3 is ISO 8608 class C" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m3" min="0" start="0.000256"/>
    </ScalarVariable>
    <!-- 22 -->
    <ScalarVariable name="v_0" valueReference="22" description="Vehicle speed at the absolute time t = 0: speed(t) = v_0 + a t, with t the absolute simulation time (not the time since the start time)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0" start="0"/>
    </ScalarVariable>
    <!-- 23 -->
    <ScalarVariable name="a" valueReference="23" description="Vehicle acceleration (constant): speed(t) = v_0 + a t, t the absolute simulation time" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" start="3.6"/>
    </ScalarVariable>
    <!-- 24 -->
    <ScalarVariable name="road_dx" valueReference="24" description="Spatial grid spacing of the random road (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1e-6" start="0.01"/>
    </ScalarVariable>
    <!-- 25 -->
    <ScalarVariable name="bump_height" valueReference="25" description="Height of each bump of the double-bump road" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="0.05"/>
    </ScalarVariable>
    <!-- 26 -->
    <ScalarVariable name="bump_length" valueReference="26" description="Length of each bump of the double-bump road (positive: min is the smallest value accepted)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="1e-6" start="1"/>
    </ScalarVariable>
    <!-- 27 -->
    <ScalarVariable name="bump_start" valueReference="27" description="Position x of the start of the first bump along the road; the front wheel is at x = 0 at the absolute time t = 0" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="5"/>
    </ScalarVariable>
    <!-- 28 -->
    <ScalarVariable name="bump_spacing" valueReference="28" description="Distance from the start of the first bump to the start of the second" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" start="5"/>
    </ScalarVariable>
    <!-- 29 -->
    <ScalarVariable name="h_internal" valueReference="29" description="Internal integration step of the exact discretisation, from min to max; any communication step works" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="1e-6" max="0.1" start="0.001"/>
    </ScalarVariable>
    <!-- 30 -->
    <ScalarVariable name="fault_time" valueReference="30" description="Fault injection for testing masters: a communication step that ends after this time fails with fmi2Error; a negative value disables it" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="-1"/>
    </ScalarVariable>
    <!-- 31 -->
    <ScalarVariable name="iso_weighting" valueReference="31" description="Run the ISO 2631-1 W_k frequency weighting of the seat acceleration (8 extra states). false leaves it out of every step, which makes each run cheaper; awk_seat, vdv_seat, crest_seat and acc_seat_wk are then NaN, every other output is unchanged bit for bit" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <!-- 32 -->
    <ScalarVariable name="z_p1_in" valueReference="101" description="Road height under the front wheel, used when road_type = 2 (external)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 33 -->
    <ScalarVariable name="z_p2_in" valueReference="102" description="Road height under the rear wheel, used when road_type = 2 (external)" causality="input" variability="continuous">
      <Real unit="m" start="0"/>
    </ScalarVariable>
    <!-- 34 -->
    <ScalarVariable name="acc_seat" valueReference="201" description="Seat (driver) vertical acceleration" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 35 -->
    <ScalarVariable name="z_c" valueReference="202" description="Seat vertical displacement" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 36 -->
    <ScalarVariable name="z_s" valueReference="203" description="Sprung-mass bounce displacement" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 37 -->
    <ScalarVariable name="theta" valueReference="204" description="Sprung-mass pitch angle" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <!-- 38 -->
    <ScalarVariable name="z_1" valueReference="205" description="Front unsprung-mass displacement" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 39 -->
    <ScalarVariable name="z_2" valueReference="206" description="Rear unsprung-mass displacement" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 40 -->
    <ScalarVariable name="v_c" valueReference="207" description="Seat vertical velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 41 -->
    <ScalarVariable name="v_s" valueReference="208" description="Sprung-mass bounce velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 42 -->
    <ScalarVariable name="omega" valueReference="209" description="Sprung-mass pitch rate" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- 43 -->
    <ScalarVariable name="v_1" valueReference="210" description="Front unsprung-mass velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 44 -->
    <ScalarVariable name="v_2" valueReference="211" description="Rear unsprung-mass velocity" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 45 -->
    <ScalarVariable name="d_1" valueReference="212" description="Front suspension travel z_s1 - z_1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 46 -->
    <ScalarVariable name="d_2" valueReference="213" description="Rear suspension travel z_s2 - z_2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 47 -->
    <ScalarVariable name="z_p1" valueReference="214" description="Road height under the front wheel" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 48 -->
    <ScalarVariable name="z_p2" valueReference="215" description="Road height under the rear wheel" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 49 -->
    <ScalarVariable name="x" valueReference="216" description="Position of the front wheel along the road at the absolute time t, x(t) = v_0 t + a t^2/2; the distance travelled since t = 0, which is the start time only when that is 0" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 50 -->
    <ScalarVariable name="speed" valueReference="217" description="Vehicle speed at the absolute time t, v_0 + a t" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 51 -->
    <ScalarVariable name="peak_acc_seat" valueReference="218" description="Peak absolute seat acceleration since the start time (objective)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 52 -->
    <ScalarVariable name="peak_v_1" valueReference="219" description="Peak absolute front unsprung-mass velocity since the start time (objective)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 53 -->
    <ScalarVariable name="peak_v_2" valueReference="220" description="Peak absolute rear unsprung-mass velocity since the start time (objective)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 54 -->
    <ScalarVariable name="peak_d_1" valueReference="221" description="Peak absolute front suspension travel since the start time (objective)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 55 -->
    <ScalarVariable name="peak_d_2" valueReference="222" description="Peak absolute rear suspension travel since the start time (objective)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 56 -->
    <ScalarVariable name="rms_acc_seat" valueReference="223" description="RMS seat acceleration since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 57 -->
    <ScalarVariable name="rms_v_1" valueReference="224" description="RMS front unsprung-mass velocity since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 58 -->
    <ScalarVariable name="rms_v_2" valueReference="225" description="RMS rear unsprung-mass velocity since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- 59 -->
    <ScalarVariable name="rms_d_1" valueReference="226" description="RMS front suspension travel since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 60 -->
    <ScalarVariable name="rms_d_2" valueReference="227" description="RMS rear suspension travel since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <!-- 61 -->
    <ScalarVariable name="min_acc_seat" valueReference="228" description="Minimum (signed) seat acceleration since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 62 -->
    <ScalarVariable name="max_acc_seat" valueReference="229" description="Maximum (signed) seat acceleration since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 63 -->
    <ScalarVariable name="awk_seat" valueReference="230" description="W_k-weighted RMS seat acceleration since the start time (ISO 2631-1 a_w; frequency weighting W_k with ISO 8041 parameters); NaN when iso_weighting = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <!-- 64 -->
    <ScalarVariable name="vdv_seat" valueReference="231" description="Vibration dose value of the W_k-weighted seat acceleration since the start time, (integral of a_w^4 dt)^(1/4) (ISO 2631-1); NaN when iso_weighting = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s1.75"/>
    </ScalarVariable>
    <!-- 65 -->
    <ScalarVariable name="crest_seat" valueReference="232" description="Crest factor of the W_k-weighted seat acceleration since the start time: peak |a_w| over awk_seat (0 at rest); NaN when iso_weighting = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 66 -->
    <ScalarVariable name="dtl_rms_1" valueReference="233" description="RMS front dynamic tyre force k_p1 (z_p1 - z_1) over the static front wheel load, since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 67 -->
    <ScalarVariable name="dtl_rms_2" valueReference="234" description="RMS rear dynamic tyre force k_p2 (z_p2 - z_2) over the static rear wheel load, since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 68 -->
    <ScalarVariable name="dtl_peak_1" valueReference="235" description="Peak absolute front dynamic tyre force over the static front wheel load, since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 69 -->
    <ScalarVariable name="dtl_peak_2" valueReference="236" description="Peak absolute rear dynamic tyre force over the static rear wheel load, since the start time" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 70 -->
    <ScalarVariable name="lift_off_1" valueReference="237" description="Fraction of the time since the start in which the total front tyre force (static + dynamic) would be negative (a flag: the linear model keeps contact)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 71 -->
    <ScalarVariable name="lift_off_2" valueReference="238" description="Fraction of the time since the start in which the total rear tyre force (static + dynamic) would be negative (a flag: the linear model keeps contact)" causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- 72 -->
    <ScalarVariable name="acc_seat_wk" valueReference="239" description="W_k-weighted seat acceleration a_w at the current time (ISO 2631-1, ISO 8041 parameters); NaN when iso_weighting = false" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <!-- Direct feedthrough: only the road heights z_p1, z_p2 depend on an input at the
           current time (z_p1_in, z_p2_in, with road_type = 2); every other output is a
           function of the state and the time. -->
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies="32" dependenciesKind="dependent"/>
      <Unknown index="48" dependencies="33" dependenciesKind="dependent"/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="34"/>
      <Unknown index="35"/>
      <Unknown index="36"/>
      <Unknown index="37"/>
      <Unknown index="38"/>
      <Unknown index="39"/>
      <Unknown index="40"/>
      <Unknown index="41"/>
      <Unknown index="42"/>
      <Unknown index="43"/>
      <Unknown index="44"/>
      <Unknown index="45"/>
      <Unknown index="46"/>
      <Unknown index="47"/>
      <Unknown index="48"/>
      <Unknown index="49"/>
      <Unknown index="50"/>
      <Unknown index="51"/>
      <Unknown index="52"/>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
