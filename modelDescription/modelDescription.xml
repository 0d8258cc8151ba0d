<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="OscillatablePackChassis" guid="{0c5332fb-6757-8e5e-4d54-a82de068e7d3}" description="Linear single-track chassis of an electric vehicle whose battery pack swings in yaw on a vertical bearing held by two spring-dampers (Tian, Hu, Gao, Ding, Chen); packLocked gives the conventional chassis" version="0.1.0" generationTool="fmi2-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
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
  </UnitDefinitions>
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
    <ScalarVariable name="alphaFront" valueReference="17" description="Front axle slip angle, (vy + a r)/vx - delta" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="alphaRear" valueReference="18" description="Rear axle slip angle, (vy - b r)/vx" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="FyFront" valueReference="19" description="Front axle lateral force, -Caf alphaFront" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="FyRear" valueReference="20" description="Rear axle lateral force, -Car alphaRear" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="packStrokeExceeded" valueReference="30" description="True while |packAngle| &gt; packStrokeMax at the communication point: the pack would hit its cavity" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="linearRangeExceeded" valueReference="31" description="True while |ay| &gt; ayLinearMax at the communication point: linear tyres are no longer credible" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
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
      <Real unit="m/s2" derivative="7"/>
    </ScalarVariable>
    <ScalarVariable name="der(yawRate)" valueReference="51" description="Yaw acceleration of the body (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="der(packRate)" valueReference="52" description="Yaw acceleration of the pack relative to the body (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" displayUnit="deg/s2" derivative="8"/>
    </ScalarVariable>
    <ScalarVariable name="der(packAngle)" valueReference="53" description="Time derivative of packAngle, equal to packRate (Model Exchange state derivative)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="4"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="3"/>
      <Unknown index="4" dependencies="4"/>
      <Unknown index="5" dependencies="2 7"/>
      <Unknown index="6" dependencies="1 2 3 4 7 8"/>
      <Unknown index="7" dependencies="7"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="4 8"/>
      <Unknown index="10" dependencies="1 2 3 7"/>
      <Unknown index="11" dependencies="2 3 7"/>
      <Unknown index="12" dependencies="1 2 3 7"/>
      <Unknown index="13" dependencies="2 3 7"/>
      <Unknown index="14" dependencies="4"/>
      <Unknown index="15" dependencies="1 2 3 4 7 8"/>
    </Outputs>
    <Derivatives>
      <Unknown index="39" dependencies="1 2 3 4 7 8"/>
      <Unknown index="40" dependencies="1 2 3 4 7 8"/>
      <Unknown index="41" dependencies="1 2 3 4 7 8"/>
      <Unknown index="42" dependencies="8"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies="2 31"/>
      <Unknown index="6" dependencies="1 2 16 17 18 19 20 21 22 23 24 25 27 28 30 31"/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies="24 25 30"/>
      <Unknown index="10" dependencies="1 2 20 31"/>
      <Unknown index="11" dependencies="2 21 31"/>
      <Unknown index="12" dependencies="1 2 20 22 31"/>
      <Unknown index="13" dependencies="2 21 23 31"/>
      <Unknown index="14" dependencies="29 30"/>
      <Unknown index="15" dependencies="1 2 16 17 18 19 20 21 22 23 24 25 27 28 30 31 32"/>
      <Unknown index="33" dependencies="20 21"/>
      <Unknown index="34" dependencies="24 26"/>
      <Unknown index="35" dependencies="25 26"/>
      <Unknown index="36" dependencies="19 24 25"/>
      <Unknown index="37" dependencies="19 24"/>
      <Unknown index="38" dependencies="16 20 21 22 23"/>
      <Unknown index="39" dependencies="1 2 16 17 18 19 20 21 22 23 24 25 27 28 30 31"/>
      <Unknown index="40" dependencies="1 2 16 17 18 19 20 21 22 23 24 25 27 28 30 31"/>
      <Unknown index="41" dependencies="1 2 16 17 18 19 20 21 22 23 24 25 27 28 30 31"/>
      <Unknown index="42" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
