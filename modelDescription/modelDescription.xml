<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="OscillatablePackChassis" guid="{d2411099-e15f-a45d-ef69-6458d9a35469}" description="Single-track chassis of an electric vehicle whose battery pack swings in yaw on a vertical bearing held by two spring-dampers (Tian, Hu, Gao, Ding, Chen): the paper's linear model, or (dynamics = nonlinear) Magic Formula tyres with friction, load transfer, tyre lag and the pack's end stop; packLocked gives the conventional chassis" version="0.1.0" generationTool="fmu-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="2">
  <ModelExchange modelIdentifier="OscillatablePackChassis" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="OscillatablePackChassis" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <SimpleType name="Dynamics" description="Which equations the chassis follows">
      <Enumeration>
        <Item name="linear" value="1" description="The paper's linear single-track model with the pack (exact zero-order hold in co-simulation)"/>
        <Item name="nonlinear" value="2" description="Large-angle kinematics, Magic Formula tyres with friction mu and load transfer, tyre lag, the pack's end stop (model-spec section 8)"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Events the model reports, such as leaving and re-entering its range of validity"/>
    <Category name="logStatusWarning" description="Calls that return fmi2Warning, and the model's warnings"/>
    <Category name="logStatusDiscard" description="Calls that return fmi2Discard"/>
    <Category name="logStatusError" description="Calls that return fmi2Error, with the reason"/>
    <Category name="logStatusFatal" description="Calls that return fmi2Fatal, with the reason"/>
    <Category name="logAll" description="Every call of the FMI API"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="5.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="delta" valueReference="1" description="Front wheel steer angle, positive to the left" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vx" valueReference="2" description="Longitudinal speed, forward (&gt;= 0)" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="km/h" min="0.0" start="27.77777777777778"/>
    </ScalarVariable>
    <ScalarVariable name="mu" valueReference="3" description="Road friction coefficient, in (0, 2]; start: the road of the calibrated step steer (Table 7 fit). The linear mode ignores it" causality="input" variability="continuous">
      <Real unit="1" min="0.0" max="2.0" start="0.8331"/>
    </ScalarVariable>
    <ScalarVariable name="yawRate" valueReference="10" description="Yaw rate r of the body, positive turning left" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="packAngle" valueReference="11" description="Pack yaw angle psi_b relative to the body" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="sideslip" valueReference="12" description="Sideslip angle at O, atan2(vy, vx) (vx taken as at least vxLow)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="ay" valueReference="13" description="Lateral acceleration at O, dvy/dt + vx r" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g"/>
    </ScalarVariable>
    <ScalarVariable name="vy" valueReference="14" description="Lateral velocity of O in the body frame" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="packRate" valueReference="15" description="Pack yaw rate r_b relative to the body" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <ScalarVariable name="packMoment" valueReference="16" description="Moment of the pack's spring-dampers on the body, Kb psi_b + Cb r_b (0 when locked)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="alphaFront" valueReference="17" description="Front axle slip angle, (vy + a r)/vx - delta; nonlinear mode: the lagged slip alphaFrontLag" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="alphaRear" valueReference="18" description="Rear axle slip angle, (vy - b r)/vx; nonlinear mode: the lagged slip alphaRearLag" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="FyFront" valueReference="19" description="Front axle lateral force, -Caf alphaFront; nonlinear mode: the two wheels' Magic Formula forces, in the wheel plane" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="FyRear" valueReference="20" description="Rear axle lateral force, -Car alphaRear; nonlinear mode: the two wheels' Magic Formula forces" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="packStrokeExceeded" valueReference="30" description="True while |packAngle| &gt; packStrokeMax at the communication point: the pack would hit its cavity (nonlinear mode: it is on its end stop)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="linearRangeExceeded" valueReference="31" description="True while |ay| &gt; ayLinearMax at the communication point: linear tyres are no longer credible (never raised in the nonlinear mode, whose tyres saturate)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="x" valueReference="21" description="Position X of O on the ground (both modes), dX/dt = vx cos(yaw) - vy sin(yaw); starts at x0" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="22" description="Position Y of O on the ground (both modes), dY/dt = vx sin(yaw) + vy cos(yaw); starts at y0" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="yaw" valueReference="23" description="Heading psi of the body on the ground (both modes), dpsi/dt = yawRate; starts at yaw0" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="FzFrontLeft" valueReference="24" description="Normal load of the front left wheel: static in the linear mode; with the lagged lateral load transfer (never negative) in the nonlinear mode" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="FzFrontRight" valueReference="25" description="Normal load of the front right wheel, as FzFrontLeft" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="FzRearLeft" valueReference="26" description="Normal load of the rear left wheel, as FzFrontLeft" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="FzRearRight" valueReference="27" description="Normal load of the rear right wheel, as FzFrontLeft" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="alphaFrontLag" valueReference="40" description="Nonlinear mode: front slip angle behind the tyre relaxation (a state); held constant in the linear mode" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="alphaRearLag" valueReference="41" description="Nonlinear mode: rear slip angle behind the tyre relaxation (a state); held constant in the linear mode" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="ayLoadTransfer" valueReference="42" description="Nonlinear mode: the lateral acceleration the load transfer follows, behind loadTransferLag (a state); held constant in the linear mode" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g"/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="100" description="Total vehicle mass, pack included" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.0" start="1570.0"/>
    </ScalarVariable>
    <ScalarVariable name="mb" valueReference="101" description="Battery pack mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.0" start="597.0"/>
    </ScalarVariable>
    <ScalarVariable name="Iz" valueReference="102" description="Yaw inertia of the body about O plus the pack's own yaw inertia about its centre" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.0" start="2230.0"/>
    </ScalarVariable>
    <ScalarVariable name="Izb" valueReference="103" description="Yaw inertia of the pack about its own centre of mass" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.0" start="328.0"/>
    </ScalarVariable>
    <ScalarVariable name="a" valueReference="104" description="Distance from O (centre of mass without the pack) to the front axle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1.25"/>
    </ScalarVariable>
    <ScalarVariable name="b" valueReference="105" description="Distance from O to the rear axle" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="1.31"/>
    </ScalarVariable>
    <ScalarVariable name="Caf" valueReference="106" description="Front axle cornering stiffness (positive)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/rad" displayUnit="N/deg" min="0.0" start="124896.0"/>
    </ScalarVariable>
    <ScalarVariable name="Car" valueReference="107" description="Rear axle cornering stiffness (positive)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/rad" displayUnit="N/deg" min="0.0" start="197736.0"/>
    </ScalarVariable>
    <ScalarVariable name="Kb" valueReference="108" description="Rotation stiffness of the pack mount" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m/rad" displayUnit="N.m/deg" min="0.0" start="1432.3944878270581"/>
    </ScalarVariable>
    <ScalarVariable name="Cb" valueReference="109" description="Rotation damping of the pack mount" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m.s/rad" displayUnit="N.m.s/deg" min="0.0" start="1031.3240312354817"/>
    </ScalarVariable>
    <ScalarVariable name="lc" valueReference="110" description="Moment arm of the two linear spring-damper sets" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="1.28"/>
    </ScalarVariable>
    <ScalarVariable name="e1" valueReference="111" description="Pack bearing Orb ahead of O along the body x axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="e2" valueReference="112" description="Pack centre of mass ahead of Orb along the pack x axis" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="packStrokeMax" valueReference="113" description="Pack stroke: free angle in the cavity, a design limit that raises packStrokeExceeded" causality="parameter" variability="tunable" initial="exact">
      <Real unit="rad" displayUnit="deg" min="0.0" start="0.13962634015954636"/>
    </ScalarVariable>
    <ScalarVariable name="packLocked" valueReference="114" description="True: pack bolted to the body, the conventional fixed-pack chassis" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="vxLow" valueReference="115" description="Low-speed regularisation: below it, tyre slip is divided by vxLow instead of vx" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" displayUnit="km/h" min="0.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="ayLinearMax" valueReference="116" description="Lateral acceleration above which the linear tyre model is reported as out of range" causality="parameter" variability="tunable" initial="exact">
      <Real unit="m/s2" displayUnit="g" min="0.0" start="4.0"/>
    </ScalarVariable>
    <ScalarVariable name="dynamics" valueReference="117" description="Which equations: linear (the paper's model, exact) or nonlinear (section 8 of the model spec: Magic Formula tyres, load transfer, tyre lag, end stop)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Dynamics" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="x0" valueReference="118" description="Initial position X of O on the ground" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y0" valueReference="119" description="Initial position Y of O on the ground" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="yaw0" valueReference="120" description="Initial heading on the ground" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="cgHeight" valueReference="121" description="Nonlinear mode: height of the centre of mass (0.50 m: Gillespie, Fundamentals of Vehicle Dynamics, cars 0.5-0.6 m; an underfloor pack sits low)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" max="2.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="trackFront" valueReference="122" description="Nonlinear mode: front track width (1.55 m: Milliken and Milliken, Race Car Vehicle Dynamics ch. 18, saloons 1.45-1.6 m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.1" max="5.0" start="1.55"/>
    </ScalarVariable>
    <ScalarVariable name="trackRear" valueReference="123" description="Nonlinear mode: rear track width (1.55 m, as trackFront)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.1" max="5.0" start="1.55"/>
    </ScalarVariable>
    <ScalarVariable name="rollStiffnessFrontShare" valueReference="124" description="Nonlinear mode: front axle's share of the roll stiffness, splitting the lateral load transfer (0.6: RCVD ch. 18, road cars 0.55-0.65)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.6"/>
    </ScalarVariable>
    <ScalarVariable name="mfShapeFront" valueReference="125" description="Nonlinear mode: Magic Formula shape factor C of the front tyres (1.3: Pacejka, Tire and Vehicle Dynamics 3rd ed. ch. 4)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="2.0" start="1.3"/>
    </ScalarVariable>
    <ScalarVariable name="mfShapeRear" valueReference="126" description="Nonlinear mode: Magic Formula shape factor C of the rear tyres (1.3, as mfShapeFront)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="2.0" start="1.3"/>
    </ScalarVariable>
    <ScalarVariable name="mfCurvatureFront" valueReference="127" description="Nonlinear mode: Magic Formula curvature factor E of the front tyres, &lt;= 1 (0.1712: fitted to the fixed chassis's Table 7 column, bounds [-2, 1])" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-10.0" max="1.0" start="0.1712"/>
    </ScalarVariable>
    <ScalarVariable name="mfCurvatureRear" valueReference="128" description="Nonlinear mode: Magic Formula curvature factor E of the rear tyres, &lt;= 1 (0.8425: fitted as mfCurvatureFront)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="-10.0" max="1.0" start="0.8425"/>
    </ScalarVariable>
    <ScalarVariable name="loadSensitivity" valueReference="129" description="Nonlinear mode: degression eps of the cornering stiffness with load, K = K0 (Fz/Fz0)(1 - eps (Fz/Fz0 - 1)) (0.3: Pacejka 3rd ed. ch. 4; Gillespie fig. 6.5)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" max="1.0" start="0.3"/>
    </ScalarVariable>
    <ScalarVariable name="relaxationFront" valueReference="130" description="Nonlinear mode: lateral relaxation length of the front tyres (0.9934 m: fitted to the fixed chassis's Table 7 column, bounds [0.2, 1] m; stands in for the steering compliance too)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.001" max="10.0" start="0.9934"/>
    </ScalarVariable>
    <ScalarVariable name="relaxationRear" valueReference="131" description="Nonlinear mode: lateral relaxation length of the rear tyres (0.5 m: Pacejka 3rd ed. ch. 7, 0.3-0.7 m for car tyres)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.001" max="10.0" start="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="loadTransferLag" valueReference="132" description="Nonlinear mode: time constant of the lateral load transfer behind the tyre forces' lateral acceleration, standing in for the roll dynamics (0.05 s: roll mode 1.5-2 Hz, damping 0.3-0.5; Gillespie ch. 7)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0001" max="10.0" start="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="stopStiffness" valueReference="133" description="Nonlinear mode: rotational stiffness of the pack's end stop past packStrokeMax (5e6: the pack rings at about 20 Hz on it, a stiff rubber bump stop)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m/rad" displayUnit="N.m/deg" min="0.0" start="5000000.0"/>
    </ScalarVariable>
    <ScalarVariable name="stopDamping" valueReference="134" description="Nonlinear mode: rotational damping of the end stop at full engagement (2.5e4: damping ratio about 0.3 on the stop)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.m.s/rad" displayUnit="N.m.s/deg" min="0.0" start="25000.0"/>
    </ScalarVariable>
    <ScalarVariable name="stopDampingOnset" valueReference="135" description="Nonlinear mode: penetration over which the stop's damping engages, keeping the stop moment continuous at contact (0.05 deg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="1e-9" max="0.1" start="0.0008726646259971648"/>
    </ScalarVariable>
    <ScalarVariable name="l" valueReference="200" description="Wheelbase a + b" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="springStiffness" valueReference="201" description="Stiffness kb of each linear spring, Kb / (2 lc^2)" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="N/m"/>
    </ScalarVariable>
    <ScalarVariable name="damperCoefficient" valueReference="202" description="Coefficient cb of each linear damper, Cb / (2 lc^2)" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="N.s/m"/>
    </ScalarVariable>
    <ScalarVariable name="packDampingRatio" valueReference="203" description="Damping ratio of the pack on a still body, Cb / (2 sqrt(Kb Izb))" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="packNaturalFrequency" valueReference="204" description="Undamped natural frequency of the pack on a still body, sqrt(Kb/Izb) / (2 pi)" causality="calculatedParameter" variability="tunable" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <ScalarVariable name="understeerGradient" valueReference="205" description="Understeer gradient m/l^2 (b/Caf - a/Car); steady yaw gain vx / (l (1 + K vx^2))" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="s2/m2"/>
    </ScalarVariable>
    <ScalarVariable name="der(vy)" valueReference="50" description="Time derivative of vy (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="8"/>
    </ScalarVariable>
    <ScalarVariable name="der(yawRate)" valueReference="51" description="Yaw acceleration of the body (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="4"/>
    </ScalarVariable>
    <ScalarVariable name="der(packRate)" valueReference="52" description="Yaw acceleration of the pack relative to the body (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="9"/>
    </ScalarVariable>
    <ScalarVariable name="der(packAngle)" valueReference="53" description="Time derivative of packAngle, equal to packRate (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="5"/>
    </ScalarVariable>
    <ScalarVariable name="der(alphaFrontLag)" valueReference="54" description="Time derivative of alphaFrontLag: (kinematic slip - alphaFrontLag) vx / relaxationFront; 0 in the linear mode" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="24"/>
    </ScalarVariable>
    <ScalarVariable name="der(alphaRearLag)" valueReference="55" description="Time derivative of alphaRearLag; 0 in the linear mode" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="25"/>
    </ScalarVariable>
    <ScalarVariable name="der(ayLoadTransfer)" valueReference="56" description="Time derivative of ayLoadTransfer; 0 in the linear mode" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s3" derivative="26"/>
    </ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="57" description="Time derivative of x" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="17"/>
    </ScalarVariable>
    <ScalarVariable name="der(y)" valueReference="58" description="Time derivative of y" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="18"/>
    </ScalarVariable>
    <ScalarVariable name="der(yaw)" valueReference="59" description="Time derivative of yaw, equal to yawRate" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="19"/>
    </ScalarVariable>
    <ScalarVariable name="packTorque" valueReference="4" description="Actuator torque between body and pack, on the pack about +z (turning it to the left relative to the body), the reaction on the body; clipped to packTorqueMax, ignored when the pack is locked" causality="input" variability="continuous">
      <Real unit="N.m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="packTorqueMax" valueReference="136" description="Largest torque the pack's actuator applies; a larger packTorque is clipped to it and raises packTorqueLimited (500 N.m by default: 2.5 times the spring moment at the 8 deg stroke)" causality="parameter" variability="tunable" initial="exact">
      <Real unit="N.m" min="0.0" start="500.0"/>
    </ScalarVariable>
    <ScalarVariable name="packTorqueLimited" valueReference="32" description="True while |packTorque| &gt; packTorqueMax at the communication point: the actuator applies packTorqueMax with packTorque's sign" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="packActuatorPower" valueReference="33" description="Mechanical power of the actuator, applied torque times packRate: positive while it drives the pack, negative while the pack drives it (electrical losses left out)" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="packEnergyDrawn" valueReference="34" description="Energy the actuator has put into the pack since the start, the integral of max(packActuatorPower, 0), summed over communication steps (Model Exchange: completed integrator steps)" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
    <ScalarVariable name="packEnergyReturned" valueReference="35" description="Energy the pack has given back to the actuator since the start, the integral of max(-packActuatorPower, 0), summed as packEnergyDrawn" causality="output" variability="continuous" initial="calculated">
      <Real unit="J"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="4"/>
      <Unknown index="5" dependencies="5"/>
      <Unknown index="6" dependencies="2 8"/>
      <Unknown index="7" dependencies="1 2 3 4 5 8 9 24 25 26 79"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="9"/>
      <Unknown index="10" dependencies="5 9"/>
      <Unknown index="11" dependencies="1 2 4 8 24"/>
      <Unknown index="12" dependencies="2 4 8 25"/>
      <Unknown index="13" dependencies="1 2 3 4 8 24 25 26"/>
      <Unknown index="14" dependencies="2 3 4 8 24 25 26"/>
      <Unknown index="15" dependencies="5"/>
      <Unknown index="16" dependencies="1 2 3 4 5 8 9 24 25 26 79"/>
      <Unknown index="17" dependencies="17"/>
      <Unknown index="18" dependencies="18"/>
      <Unknown index="19" dependencies="19"/>
      <Unknown index="20" dependencies="26"/>
      <Unknown index="21" dependencies="26"/>
      <Unknown index="22" dependencies="26"/>
      <Unknown index="23" dependencies="26"/>
      <Unknown index="81" dependencies="79"/>
      <Unknown index="82" dependencies="9 79"/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="69" dependencies="1 2 3 4 5 8 9 24 25 26 79"/>
      <Unknown index="70" dependencies="1 2 3 4 5 8 9 24 25 26 79"/>
      <Unknown index="71" dependencies="1 2 3 4 5 8 9 24 25 26 79"/>
      <Unknown index="72" dependencies="9"/>
      <Unknown index="73" dependencies="1 2 4 8 24"/>
      <Unknown index="74" dependencies="2 4 8 25"/>
      <Unknown index="75" dependencies="1 2 3 24 25 26"/>
      <Unknown index="76" dependencies="2 8 19"/>
      <Unknown index="77" dependencies="2 8 19"/>
      <Unknown index="78" dependencies="4"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies="2 42"/>
      <Unknown index="7" dependencies="1 2 3 27 28 29 30 31 32 33 34 35 36 38 39 40 41 42 44 48 49 50 51 52 53 54 55 56 60 61 62 79 80"/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies="35 36 41"/>
      <Unknown index="11" dependencies="1 2 31 42 44"/>
      <Unknown index="12" dependencies="2 32 42 44"/>
      <Unknown index="13" dependencies="1 2 3 27 31 32 33 40 42 44 48 49 50 51 52 53 54 55 56 60 61 62"/>
      <Unknown index="14" dependencies="2 3 27 31 32 33 34 40 42 44 48 49 50 51 52 53 54 55 56 60 61 62"/>
      <Unknown index="15" dependencies="40 41"/>
      <Unknown index="16" dependencies="1 2 3 27 28 29 30 31 32 33 34 35 36 38 39 40 41 42 43 44 48 49 50 51 52 53 54 55 56 60 61 62 79 80"/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies="27 31 32 44 48 49 50 51"/>
      <Unknown index="21" dependencies="27 31 32 44 48 49 50 51"/>
      <Unknown index="22" dependencies="27 31 32 44 48 49 50 51"/>
      <Unknown index="23" dependencies="27 31 32 44 48 49 50 51"/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="63" dependencies="31 32"/>
      <Unknown index="64" dependencies="35 37"/>
      <Unknown index="65" dependencies="36 37"/>
      <Unknown index="66" dependencies="30 35 36"/>
      <Unknown index="67" dependencies="30 35"/>
      <Unknown index="68" dependencies="27 31 32 33 34"/>
      <Unknown index="69" dependencies="1 2 3 27 28 29 30 31 32 33 34 35 36 38 39 40 41 42 44 48 49 50 51 52 53 54 55 56 60 61 62 79 80"/>
      <Unknown index="70" dependencies="1 2 3 27 28 29 30 31 32 33 34 35 36 38 39 40 41 42 44 48 49 50 51 52 53 54 55 56 60 61 62 79 80"/>
      <Unknown index="71" dependencies="1 2 3 27 28 29 30 31 32 33 34 35 36 38 39 40 41 42 44 48 49 50 51 52 53 54 55 56 60 61 62 79 80"/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies="1 2 31 42 44 57"/>
      <Unknown index="74" dependencies="2 32 42 44 58"/>
      <Unknown index="75" dependencies="1 2 3 27 31 32 33 34 40 42 44 48 49 50 51 52 53 54 55 56 59 60 61 62"/>
      <Unknown index="76" dependencies="2"/>
      <Unknown index="77" dependencies="2"/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="81" dependencies="41 79 80"/>
      <Unknown index="82" dependencies="41 79 80"/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
