<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="OscillatablePackChassis" instantiationToken="{d2411099-e15f-a45d-ef69-6458d9a35469}" description="Single-track chassis of an electric vehicle whose battery pack swings in yaw on a vertical bearing held by two spring-dampers (Tian, Hu, Gao, Ding, Chen): the paper's linear model, or (dynamics = nonlinear) Magic Formula tyres with friction, load transfer, tyre lag and the pack's end stop; packLocked gives the conventional chassis" version="0.1.0" generationTool="fmu-export 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="OscillatablePackChassis" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="OscillatablePackChassis" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="1" hasEventMode="false" providesIntermediateUpdate="true"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
      <DisplayUnit name="deg/s2" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="km/h" factor="3.6"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
      <DisplayUnit name="g" factor="0.10197162129779283"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="N/rad">
      <BaseUnit kg="1" m="1" s="-2" rad="-1"/>
      <DisplayUnit name="N/deg" factor="0.017453292519943295"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
      <DisplayUnit name="N.m/deg" factor="0.017453292519943295"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
      <DisplayUnit name="N.m.s/deg" factor="0.017453292519943295"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="s2/m2">
      <BaseUnit m="-2" s="2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="m/s3">
      <BaseUnit m="1" s="-3"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Dynamics" description="Which equations the chassis follows">
      <Item name="linear" value="1" description="The paper's linear single-track model with the pack (exact zero-order hold in co-simulation)"/>
      <Item name="nonlinear" value="2" description="Large-angle kinematics, Magic Formula tyres with friction mu and load transfer, tyre lag, the pack's end stop (model-spec section 8)"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events the model reports, such as leaving and re-entering its range of validity"/>
    <Category name="logStatusWarning" description="Calls that return fmi3Warning, and the model's warnings"/>
    <Category name="logStatusDiscard" description="Calls that return fmi3Discard"/>
    <Category name="logStatusError" description="Calls that return fmi3Error, with the reason"/>
    <Category name="logStatusFatal" description="Calls that return fmi3Fatal, with the reason"/>
    <Category name="logAll" description="Every call of the FMI API"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="5.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="delta" valueReference="1" description="Front wheel steer angle, positive to the left" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="vx" valueReference="2" description="Longitudinal speed, forward (&gt;= 0)" causality="input" variability="continuous" unit="m/s" displayUnit="km/h" min="0.0" start="27.77777777777778"/>
    <Float64 name="mu" valueReference="3" description="Road friction coefficient, in (0, 2]; start: the road of the calibrated step steer (Table 7 fit). The linear mode ignores it" causality="input" variability="continuous" unit="1" min="0.0" max="2.0" start="0.8331"/>
    <Float64 name="yawRate" valueReference="10" description="Yaw rate r of the body, positive turning left" causality="output" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="packAngle" valueReference="11" description="Pack yaw angle psi_b relative to the body" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="sideslip" valueReference="12" description="Sideslip angle at O, atan2(vy, vx) (vx taken as at least vxLow)" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="ay" valueReference="13" description="Lateral acceleration at O, dvy/dt + vx r" causality="output" variability="continuous" initial="calculated" unit="m/s2" displayUnit="g"/>
    <Float64 name="vy" valueReference="14" description="Lateral velocity of O in the body frame" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="packRate" valueReference="15" description="Pack yaw rate r_b relative to the body" causality="output" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="packMoment" valueReference="16" description="Moment of the pack's spring-dampers on the body, Kb psi_b + Cb r_b (0 when locked)" causality="output" variability="continuous" initial="calculated" unit="N.m"/>
    <Float64 name="alphaFront" valueReference="17" description="Front axle slip angle, (vy + a r)/vx - delta; nonlinear mode: the lagged slip alphaFrontLag" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="alphaRear" valueReference="18" description="Rear axle slip angle, (vy - b r)/vx; nonlinear mode: the lagged slip alphaRearLag" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="FyFront" valueReference="19" description="Front axle lateral force, -Caf alphaFront; nonlinear mode: the two wheels' Magic Formula forces, in the wheel plane" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="FyRear" valueReference="20" description="Rear axle lateral force, -Car alphaRear; nonlinear mode: the two wheels' Magic Formula forces" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Boolean name="packStrokeExceeded" valueReference="30" description="True while |packAngle| &gt; packStrokeMax at the communication point: the pack would hit its cavity (nonlinear mode: it is on its end stop)" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="linearRangeExceeded" valueReference="31" description="True while |ay| &gt; ayLinearMax at the communication point: linear tyres are no longer credible (never raised in the nonlinear mode, whose tyres saturate)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="x" valueReference="21" description="Position X of O on the ground (both modes), dX/dt = vx cos(yaw) - vy sin(yaw); starts at x0" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="y" valueReference="22" description="Position Y of O on the ground (both modes), dY/dt = vx sin(yaw) + vy cos(yaw); starts at y0" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="yaw" valueReference="23" description="Heading psi of the body on the ground (both modes), dpsi/dt = yawRate; starts at yaw0" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="FzFrontLeft" valueReference="24" description="Normal load of the front left wheel: static in the linear mode; with the lagged lateral load transfer (never negative) in the nonlinear mode" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="FzFrontRight" valueReference="25" description="Normal load of the front right wheel, as FzFrontLeft" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="FzRearLeft" valueReference="26" description="Normal load of the rear left wheel, as FzFrontLeft" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="FzRearRight" valueReference="27" description="Normal load of the rear right wheel, as FzFrontLeft" causality="output" variability="continuous" initial="calculated" unit="N"/>
    <Float64 name="alphaFrontLag" valueReference="40" description="Nonlinear mode: front slip angle behind the tyre relaxation (a state); held constant in the linear mode" causality="local" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="alphaRearLag" valueReference="41" description="Nonlinear mode: rear slip angle behind the tyre relaxation (a state); held constant in the linear mode" causality="local" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="ayLoadTransfer" valueReference="42" description="Nonlinear mode: the lateral acceleration the load transfer follows, behind loadTransferLag (a state); held constant in the linear mode" causality="local" variability="continuous" initial="calculated" unit="m/s2" displayUnit="g"/>
    <Float64 name="m" valueReference="100" description="Total vehicle mass, pack included" causality="parameter" variability="fixed" initial="exact" unit="kg" min="0.0" start="1570.0"/>
    <Float64 name="mb" valueReference="101" description="Battery pack mass" causality="parameter" variability="fixed" initial="exact" unit="kg" min="0.0" start="597.0"/>
    <Float64 name="Iz" valueReference="102" description="Yaw inertia of the body about O plus the pack's own yaw inertia about its centre" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="0.0" start="2230.0"/>
    <Float64 name="Izb" valueReference="103" description="Yaw inertia of the pack about its own centre of mass" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="0.0" start="328.0"/>
    <Float64 name="a" valueReference="104" description="Distance from O (centre of mass without the pack) to the front axle" causality="parameter" variability="fixed" initial="exact" unit="m" start="1.25"/>
    <Float64 name="b" valueReference="105" description="Distance from O to the rear axle" causality="parameter" variability="fixed" initial="exact" unit="m" start="1.31"/>
    <Float64 name="Caf" valueReference="106" description="Front axle cornering stiffness (positive)" causality="parameter" variability="fixed" initial="exact" unit="N/rad" displayUnit="N/deg" min="0.0" start="124896.0"/>
    <Float64 name="Car" valueReference="107" description="Rear axle cornering stiffness (positive)" causality="parameter" variability="fixed" initial="exact" unit="N/rad" displayUnit="N/deg" min="0.0" start="197736.0"/>
    <Float64 name="Kb" valueReference="108" description="Rotation stiffness of the pack mount" causality="parameter" variability="tunable" initial="exact" unit="N.m/rad" displayUnit="N.m/deg" min="0.0" start="1432.3944878270581"/>
    <Float64 name="Cb" valueReference="109" description="Rotation damping of the pack mount" causality="parameter" variability="tunable" initial="exact" unit="N.m.s/rad" displayUnit="N.m.s/deg" min="0.0" start="1031.3240312354817"/>
    <Float64 name="lc" valueReference="110" description="Moment arm of the two linear spring-damper sets" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" start="1.28"/>
    <Float64 name="e1" valueReference="111" description="Pack bearing Orb ahead of O along the body x axis" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.0"/>
    <Float64 name="e2" valueReference="112" description="Pack centre of mass ahead of Orb along the pack x axis" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.0"/>
    <Float64 name="packStrokeMax" valueReference="113" description="Pack stroke: free angle in the cavity, a design limit that raises packStrokeExceeded" causality="parameter" variability="tunable" initial="exact" unit="rad" displayUnit="deg" min="0.0" start="0.13962634015954636"/>
    <Boolean name="packLocked" valueReference="114" description="True: pack bolted to the body, the conventional fixed-pack chassis" causality="parameter" variability="fixed" initial="exact" start="false"/>
    <Float64 name="vxLow" valueReference="115" description="Low-speed regularisation: below it, tyre slip is divided by vxLow instead of vx" causality="parameter" variability="fixed" initial="exact" unit="m/s" displayUnit="km/h" min="0.0" start="0.5"/>
    <Float64 name="ayLinearMax" valueReference="116" description="Lateral acceleration above which the linear tyre model is reported as out of range" causality="parameter" variability="tunable" initial="exact" unit="m/s2" displayUnit="g" min="0.0" start="4.0"/>
    <Enumeration name="dynamics" valueReference="117" description="Which equations: linear (the paper's model, exact) or nonlinear (section 8 of the model spec: Magic Formula tyres, load transfer, tyre lag, end stop)" causality="parameter" variability="fixed" initial="exact" declaredType="Dynamics" start="1"/>
    <Float64 name="x0" valueReference="118" description="Initial position X of O on the ground" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.0"/>
    <Float64 name="y0" valueReference="119" description="Initial position Y of O on the ground" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.0"/>
    <Float64 name="yaw0" valueReference="120" description="Initial heading on the ground" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="cgHeight" valueReference="121" description="Nonlinear mode: height of the centre of mass (0.50 m: Gillespie, Fundamentals of Vehicle Dynamics, cars 0.5-0.6 m; an underfloor pack sits low)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" max="2.0" start="0.5"/>
    <Float64 name="trackFront" valueReference="122" description="Nonlinear mode: front track width (1.55 m: Milliken and Milliken, Race Car Vehicle Dynamics ch. 18, saloons 1.45-1.6 m)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.1" max="5.0" start="1.55"/>
    <Float64 name="trackRear" valueReference="123" description="Nonlinear mode: rear track width (1.55 m, as trackFront)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.1" max="5.0" start="1.55"/>
    <Float64 name="rollStiffnessFrontShare" valueReference="124" description="Nonlinear mode: front axle's share of the roll stiffness, splitting the lateral load transfer (0.6: RCVD ch. 18, road cars 0.55-0.65)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="1.0" start="0.6"/>
    <Float64 name="mfShapeFront" valueReference="125" description="Nonlinear mode: Magic Formula shape factor C of the front tyres (1.3: Pacejka, Tire and Vehicle Dynamics 3rd ed. ch. 4)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="2.0" start="1.3"/>
    <Float64 name="mfShapeRear" valueReference="126" description="Nonlinear mode: Magic Formula shape factor C of the rear tyres (1.3, as mfShapeFront)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="2.0" start="1.3"/>
    <Float64 name="mfCurvatureFront" valueReference="127" description="Nonlinear mode: Magic Formula curvature factor E of the front tyres, &lt;= 1 (0.1712: fitted to the fixed chassis's Table 7 column, bounds [-2, 1])" causality="parameter" variability="fixed" initial="exact" unit="1" min="-10.0" max="1.0" start="0.1712"/>
    <Float64 name="mfCurvatureRear" valueReference="128" description="Nonlinear mode: Magic Formula curvature factor E of the rear tyres, &lt;= 1 (0.8425: fitted as mfCurvatureFront)" causality="parameter" variability="fixed" initial="exact" unit="1" min="-10.0" max="1.0" start="0.8425"/>
    <Float64 name="loadSensitivity" valueReference="129" description="Nonlinear mode: degression eps of the cornering stiffness with load, K = K0 (Fz/Fz0)(1 - eps (Fz/Fz0 - 1)) (0.3: Pacejka 3rd ed. ch. 4; Gillespie fig. 6.5)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" max="1.0" start="0.3"/>
    <Float64 name="relaxationFront" valueReference="130" description="Nonlinear mode: lateral relaxation length of the front tyres (0.9934 m: fitted to the fixed chassis's Table 7 column, bounds [0.2, 1] m; stands in for the steering compliance too)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.001" max="10.0" start="0.9934"/>
    <Float64 name="relaxationRear" valueReference="131" description="Nonlinear mode: lateral relaxation length of the rear tyres (0.5 m: Pacejka 3rd ed. ch. 7, 0.3-0.7 m for car tyres)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.001" max="10.0" start="0.5"/>
    <Float64 name="loadTransferLag" valueReference="132" description="Nonlinear mode: time constant of the lateral load transfer behind the tyre forces' lateral acceleration, standing in for the roll dynamics (0.05 s: roll mode 1.5-2 Hz, damping 0.3-0.5; Gillespie ch. 7)" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.0001" max="10.0" start="0.05"/>
    <Float64 name="stopStiffness" valueReference="133" description="Nonlinear mode: rotational stiffness of the pack's end stop past packStrokeMax (5e6: the pack rings at about 20 Hz on it, a stiff rubber bump stop)" causality="parameter" variability="fixed" initial="exact" unit="N.m/rad" displayUnit="N.m/deg" min="0.0" start="5000000.0"/>
    <Float64 name="stopDamping" valueReference="134" description="Nonlinear mode: rotational damping of the end stop at full engagement (2.5e4: damping ratio about 0.3 on the stop)" causality="parameter" variability="fixed" initial="exact" unit="N.m.s/rad" displayUnit="N.m.s/deg" min="0.0" start="25000.0"/>
    <Float64 name="stopDampingOnset" valueReference="135" description="Nonlinear mode: penetration over which the stop's damping engages, keeping the stop moment continuous at contact (0.05 deg)" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" min="1e-9" max="0.1" start="0.0008726646259971648"/>
    <Float64 name="l" valueReference="200" description="Wheelbase a + b" causality="calculatedParameter" variability="fixed" initial="calculated" unit="m"/>
    <Float64 name="springStiffness" valueReference="201" description="Stiffness kb of each linear spring, Kb / (2 lc^2)" causality="calculatedParameter" variability="tunable" initial="calculated" unit="N/m"/>
    <Float64 name="damperCoefficient" valueReference="202" description="Coefficient cb of each linear damper, Cb / (2 lc^2)" causality="calculatedParameter" variability="tunable" initial="calculated" unit="N.s/m"/>
    <Float64 name="packDampingRatio" valueReference="203" description="Damping ratio of the pack on a still body, Cb / (2 sqrt(Kb Izb))" causality="calculatedParameter" variability="tunable" initial="calculated" unit="1"/>
    <Float64 name="packNaturalFrequency" valueReference="204" description="Undamped natural frequency of the pack on a still body, sqrt(Kb/Izb) / (2 pi)" causality="calculatedParameter" variability="tunable" initial="calculated" unit="Hz"/>
    <Float64 name="understeerGradient" valueReference="205" description="Understeer gradient m/l^2 (b/Caf - a/Car); steady yaw gain vx / (l (1 + K vx^2))" causality="calculatedParameter" variability="fixed" initial="calculated" unit="s2/m2"/>
    <Float64 name="der(vy)" valueReference="50" description="Time derivative of vy (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="14"/>
    <Float64 name="der(yawRate)" valueReference="51" description="Yaw acceleration of the body (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2" derivative="10"/>
    <Float64 name="der(packRate)" valueReference="52" description="Yaw acceleration of the pack relative to the body (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated" unit="rad/s2" displayUnit="deg/s2" derivative="15"/>
    <Float64 name="der(packAngle)" valueReference="53" description="Time derivative of packAngle, equal to packRate (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s" derivative="11"/>
    <Float64 name="der(alphaFrontLag)" valueReference="54" description="Time derivative of alphaFrontLag: (kinematic slip - alphaFrontLag) vx / relaxationFront; 0 in the linear mode" causality="local" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s" derivative="40"/>
    <Float64 name="der(alphaRearLag)" valueReference="55" description="Time derivative of alphaRearLag; 0 in the linear mode" causality="local" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s" derivative="41"/>
    <Float64 name="der(ayLoadTransfer)" valueReference="56" description="Time derivative of ayLoadTransfer; 0 in the linear mode" causality="local" variability="continuous" initial="calculated" unit="m/s3" derivative="42"/>
    <Float64 name="der(x)" valueReference="57" description="Time derivative of x" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="21"/>
    <Float64 name="der(y)" valueReference="58" description="Time derivative of y" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="22"/>
    <Float64 name="der(yaw)" valueReference="59" description="Time derivative of yaw, equal to yawRate" causality="local" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s" derivative="23"/>
    <Float64 name="packTorque" valueReference="4" description="Actuator torque between body and pack, on the pack about +z (turning it to the left relative to the body), the reaction on the body; clipped to packTorqueMax, ignored when the pack is locked" causality="input" variability="continuous" unit="N.m" start="0.0"/>
    <Float64 name="packTorqueMax" valueReference="136" description="Largest torque the pack's actuator applies; a larger packTorque is clipped to it and raises packTorqueLimited (500 N.m by default: 2.5 times the spring moment at the 8 deg stroke)" causality="parameter" variability="tunable" initial="exact" unit="N.m" min="0.0" start="500.0"/>
    <Boolean name="packTorqueLimited" valueReference="32" description="True while |packTorque| &gt; packTorqueMax at the communication point: the actuator applies packTorqueMax with packTorque's sign" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="packActuatorPower" valueReference="33" description="Mechanical power of the actuator, applied torque times packRate: positive while it drives the pack, negative while the pack drives it (electrical losses left out)" causality="output" variability="continuous" initial="calculated" unit="W"/>
    <Float64 name="packEnergyDrawn" valueReference="34" description="Energy the actuator has put into the pack since the start, the integral of max(packActuatorPower, 0), summed over communication steps (Model Exchange: completed integrator steps)" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="packEnergyReturned" valueReference="35" description="Energy the pack has given back to the actuator since the start, the integral of max(-packActuatorPower, 0), summed as packEnergyDrawn" causality="output" variability="continuous" initial="calculated" unit="J"/>
    <Float64 name="eventIndicator[1]" valueReference="206" description="An event indicator of Model Exchange (fmi3GetEventIndicators; an event is where it changes sign)" causality="local" variability="continuous"/>
    <Float64 name="eventIndicator[2]" valueReference="207" description="An event indicator of Model Exchange (fmi3GetEventIndicators; an event is where it changes sign)" causality="local" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="10"/>
    <Output valueReference="11" dependencies="11"/>
    <Output valueReference="12" dependencies="2 14"/>
    <Output valueReference="13" dependencies="1 2 3 4 10 11 14 15 40 41 42"/>
    <Output valueReference="14" dependencies="14"/>
    <Output valueReference="15" dependencies="15"/>
    <Output valueReference="16" dependencies="11 15"/>
    <Output valueReference="17" dependencies="1 2 10 14 40"/>
    <Output valueReference="18" dependencies="2 10 14 41"/>
    <Output valueReference="19" dependencies="1 2 3 10 14 40 41 42"/>
    <Output valueReference="20" dependencies="2 3 10 14 40 41 42"/>
    <Output valueReference="30" dependencies="11"/>
    <Output valueReference="31" dependencies="1 2 3 4 10 11 14 15 40 41 42"/>
    <Output valueReference="21" dependencies="21"/>
    <Output valueReference="22" dependencies="22"/>
    <Output valueReference="23" dependencies="23"/>
    <Output valueReference="24" dependencies="42"/>
    <Output valueReference="25" dependencies="42"/>
    <Output valueReference="26" dependencies="42"/>
    <Output valueReference="27" dependencies="42"/>
    <Output valueReference="32" dependencies="4"/>
    <Output valueReference="33" dependencies="4 15"/>
    <Output valueReference="34" dependencies=""/>
    <Output valueReference="35" dependencies=""/>
    <ContinuousStateDerivative valueReference="50" dependencies="1 2 3 4 10 11 14 15 40 41 42"/>
    <ContinuousStateDerivative valueReference="51" dependencies="1 2 3 4 10 11 14 15 40 41 42"/>
    <ContinuousStateDerivative valueReference="52" dependencies="1 2 3 4 10 11 14 15 40 41 42"/>
    <ContinuousStateDerivative valueReference="53" dependencies="15"/>
    <ContinuousStateDerivative valueReference="54" dependencies="1 2 10 14 40"/>
    <ContinuousStateDerivative valueReference="55" dependencies="2 10 14 41"/>
    <ContinuousStateDerivative valueReference="56" dependencies="1 2 3 40 41 42"/>
    <ContinuousStateDerivative valueReference="57" dependencies="2 14 23"/>
    <ContinuousStateDerivative valueReference="58" dependencies="2 14 23"/>
    <ContinuousStateDerivative valueReference="59" dependencies="10"/>
    <InitialUnknown valueReference="10" dependencies=""/>
    <InitialUnknown valueReference="11" dependencies=""/>
    <InitialUnknown valueReference="12" dependencies="2 115"/>
    <InitialUnknown valueReference="13" dependencies="1 2 3 4 100 101 102 103 104 105 106 107 108 109 111 112 113 114 115 117 121 122 123 124 125 126 127 128 129 133 134 135 136"/>
    <InitialUnknown valueReference="14" dependencies=""/>
    <InitialUnknown valueReference="15" dependencies=""/>
    <InitialUnknown valueReference="16" dependencies="108 109 114"/>
    <InitialUnknown valueReference="17" dependencies="1 2 104 115 117"/>
    <InitialUnknown valueReference="18" dependencies="2 105 115 117"/>
    <InitialUnknown valueReference="19" dependencies="1 2 3 100 104 105 106 113 115 117 121 122 123 124 125 126 127 128 129 133 134 135"/>
    <InitialUnknown valueReference="20" dependencies="2 3 100 104 105 106 107 113 115 117 121 122 123 124 125 126 127 128 129 133 134 135"/>
    <InitialUnknown valueReference="30" dependencies="113 114"/>
    <InitialUnknown valueReference="31" dependencies="1 2 3 4 100 101 102 103 104 105 106 107 108 109 111 112 113 114 115 116 117 121 122 123 124 125 126 127 128 129 133 134 135 136"/>
    <InitialUnknown valueReference="21" dependencies=""/>
    <InitialUnknown valueReference="22" dependencies=""/>
    <InitialUnknown valueReference="23" dependencies=""/>
    <InitialUnknown valueReference="24" dependencies="100 104 105 117 121 122 123 124"/>
    <InitialUnknown valueReference="25" dependencies="100 104 105 117 121 122 123 124"/>
    <InitialUnknown valueReference="26" dependencies="100 104 105 117 121 122 123 124"/>
    <InitialUnknown valueReference="27" dependencies="100 104 105 117 121 122 123 124"/>
    <InitialUnknown valueReference="40" dependencies=""/>
    <InitialUnknown valueReference="41" dependencies=""/>
    <InitialUnknown valueReference="42" dependencies=""/>
    <InitialUnknown valueReference="200" dependencies="104 105"/>
    <InitialUnknown valueReference="201" dependencies="108 110"/>
    <InitialUnknown valueReference="202" dependencies="109 110"/>
    <InitialUnknown valueReference="203" dependencies="103 108 109"/>
    <InitialUnknown valueReference="204" dependencies="103 108"/>
    <InitialUnknown valueReference="205" dependencies="100 104 105 106 107"/>
    <InitialUnknown valueReference="50" dependencies="1 2 3 4 100 101 102 103 104 105 106 107 108 109 111 112 113 114 115 117 121 122 123 124 125 126 127 128 129 133 134 135 136"/>
    <InitialUnknown valueReference="51" dependencies="1 2 3 4 100 101 102 103 104 105 106 107 108 109 111 112 113 114 115 117 121 122 123 124 125 126 127 128 129 133 134 135 136"/>
    <InitialUnknown valueReference="52" dependencies="1 2 3 4 100 101 102 103 104 105 106 107 108 109 111 112 113 114 115 117 121 122 123 124 125 126 127 128 129 133 134 135 136"/>
    <InitialUnknown valueReference="53" dependencies=""/>
    <InitialUnknown valueReference="54" dependencies="1 2 104 115 117 130"/>
    <InitialUnknown valueReference="55" dependencies="2 105 115 117 131"/>
    <InitialUnknown valueReference="56" dependencies="1 2 3 100 104 105 106 107 113 115 117 121 122 123 124 125 126 127 128 129 132 133 134 135"/>
    <InitialUnknown valueReference="57" dependencies="2"/>
    <InitialUnknown valueReference="58" dependencies="2"/>
    <InitialUnknown valueReference="59" dependencies=""/>
    <InitialUnknown valueReference="32" dependencies="4 114 136"/>
    <InitialUnknown valueReference="33" dependencies="4 114 136"/>
    <InitialUnknown valueReference="34" dependencies=""/>
    <InitialUnknown valueReference="35" dependencies=""/>
    <EventIndicator valueReference="206"/>
    <EventIndicator valueReference="207"/>
  </ModelStructure>
</fmiModelDescription>
