<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PathFollower" guid="{4665d795-be42-9ca9-2f9b-534a6fd3cca3}" description="Path-following driver (Sharp, Casanova and Symonds' LQ preview control on an internal linear single-track model of the car, along the smoothest line whose footprint keeps lineMargin from the cones): neuromuscular lag and steering-wheel rate limit; on the ISO 3888-1 or ISO 3888-2 course or a path file; steers the front wheels and reports the clearance to the cones" version="0.1.0" generationTool="fmu-export 0.1.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="PathFollower" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="PathFollower" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="N/rad">
      <BaseUnit kg="1" m="1" s="-2" rad="-1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
      <DisplayUnit name="km/h" factor="3.6"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Course" description="The path the driver follows">
      <Enumeration>
        <Item name="iso3888_1" value="1" description="ISO 3888-1 double lane change (125 m), lane widths from vehicleWidth"/>
        <Item name="iso3888_2" value="2" description="ISO 3888-2 obstacle avoidance (61 m), lane widths from vehicleWidth"/>
        <Item name="file" value="3" description="The polyline of pathFile, in ground coordinates; no cones"/>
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
  <DefaultExperiment startTime="0.0" stopTime="8.0" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="1" description="Position X of the car's reference point O on the ground" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="2" description="Position Y of O on the ground" causality="input" variability="continuous">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="yaw" valueReference="3" description="Heading of the car on the ground, from the x axis, positive to the left" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vx" valueReference="4" description="Longitudinal speed (the preview distance grows with it; a negative value counts as 0)" causality="input" variability="continuous">
      <Real unit="m/s" displayUnit="km/h" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="yawRate" valueReference="5" description="Yaw rate of the car, positive turning left" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="vy" valueReference="6" description="Lateral velocity of O in the car's frame, positive to the left (the chassis's vy): with yawRate, the state of the driver's internal model" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="delta" valueReference="10" description="Front wheel steer angle, steeringWheelAngle / steeringRatio, positive to the left" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWheelAngle" valueReference="11" description="Steering-wheel angle (a state): the law's command behind the neuromuscular lag and the rate limit; 0 at the start" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="lateralError" valueReference="12" description="Signed distance of O from the reference path, positive when O is to the left of it" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="headingError" valueReference="13" description="yaw minus the path's direction at the point nearest to O, in [-pi, pi]" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <ScalarVariable name="coneClearance" valueReference="14" description="Smallest distance from the footprint (vehicleLength x vehicleWidth centred at O along yaw) to a cone of the ISO course (cones as points on the lane edges); &lt;= 0 when a cone is touched or inside; 1000 m for course = file (no cones)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="courseDone" valueReference="15" description="True when O is past the course's exit line (for a path file: past the line through its last point, across its last segment)" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="der(steeringWheelAngle)" valueReference="16" description="Steering-wheel rate: (command - steeringWheelAngle) / neuromuscularLag, limited to +-steeringRateMax" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s" derivative="8"/>
    </ScalarVariable>
    <ScalarVariable name="course" valueReference="100" description="The course: iso3888_1, iso3888_2 or file (pathFile)" causality="parameter" variability="fixed" initial="exact">
      <Enumeration declaredType="Course" start="1"/>
    </ScalarVariable>
    <ScalarVariable name="pathFile" valueReference="101" description="For course = file: CSV of x,y in m (header optional, at least 2 points, no repeated point); a relative path is in the FMU's resources folder; read at fmi2ExitInitializationMode" causality="parameter" variability="fixed" initial="exact">
      <String start=""/>
    </ScalarVariable>
    <ScalarVariable name="vehicleWidth" valueReference="102" description="Width of the car: the ISO lane widths and the footprint" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="1.8"/>
    </ScalarVariable>
    <ScalarVariable name="vehicleLength" valueReference="103" description="Length of the car's footprint, centred at O (the ISO reference line keeps this footprint lineMargin from the cones)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="4.7"/>
    </ScalarVariable>
    <ScalarVariable name="courseStartX" valueReference="104" description="x of the ISO course's entry line; the course runs along +x from there, the entry lane's centre on y = 0 (not used by course = file)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="lineMargin" valueReference="119" description="ISO courses: the reference line is the smoothest whose footprint (vehicleLength x vehicleWidth along the line) keeps this distance from every cone (&gt;= 0; too large for the lanes is an error at initialization)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="previewTime" valueReference="105" description="Preview horizon of the LQ preview control: the path's lateral position every 0.02 s of travel over it (at least previewDistanceMin / vx) enters the command, with gains from the DARE" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="4.0"/>
    </ScalarVariable>
    <ScalarVariable name="steeringWeight" valueReference="120" description="LQ preview cost: weight of the squared rate of the hands (command minus front wheel angle, rad2) against the squared lateral error (m2), per 0.02 s step (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" start="0.1334"/>
    </ScalarVariable>
    <ScalarVariable name="previewDistanceMin" valueReference="106" description="Shortest preview distance (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="steeringRatio" valueReference="109" description="Steering-wheel angle per front wheel angle (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.0" start="16.9"/>
    </ScalarVariable>
    <ScalarVariable name="steeringRateMax" valueReference="110" description="Fastest steering-wheel rate (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" displayUnit="deg/s" min="0.0" start="13.962634015954636"/>
    </ScalarVariable>
    <ScalarVariable name="neuromuscularLag" valueReference="111" description="Time constant of the first-order neuromuscular lag between command and steering-wheel angle (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0.0" start="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="modelMass" valueReference="113" description="The driver's internal single-track model of the car: mass (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.0" start="1570.0"/>
    </ScalarVariable>
    <ScalarVariable name="modelYawInertia" valueReference="114" description="The driver's internal model: yaw inertia about O (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0.0" start="2230.0"/>
    </ScalarVariable>
    <ScalarVariable name="modelFrontAxleDistance" valueReference="115" description="The driver's internal model: O to the front axle (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="1.25"/>
    </ScalarVariable>
    <ScalarVariable name="modelRearAxleDistance" valueReference="116" description="The driver's internal model: O to the rear axle (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0" start="1.31"/>
    </ScalarVariable>
    <ScalarVariable name="modelCorneringStiffnessFront" valueReference="117" description="The driver's internal model: front axle cornering stiffness (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/rad" min="0.0" start="124896.0"/>
    </ScalarVariable>
    <ScalarVariable name="modelCorneringStiffnessRear" valueReference="118" description="The driver's internal model: rear axle cornering stiffness (&gt; 0)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/rad" min="0.0" start="197736.0"/>
    </ScalarVariable>
    <ScalarVariable name="courseLength" valueReference="50" description="From the entry line to the exit line along x (ISO), or the arc length of the path file" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies="8"/>
      <Unknown index="8" dependencies="8"/>
      <Unknown index="9" dependencies="1 2"/>
      <Unknown index="10" dependencies="1 2 3"/>
      <Unknown index="11" dependencies="1 2 3"/>
      <Unknown index="12" dependencies="1 2"/>
    </Outputs>
    <Derivatives>
      <Unknown index="13" dependencies="1 2 3 4 5 6 8"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="7" dependencies="23"/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies="1 2 14 15 16 17 18 19"/>
      <Unknown index="10" dependencies="1 2 3 14 15 16 17 18 19"/>
      <Unknown index="11" dependencies="1 2 3 14 16 17 18"/>
      <Unknown index="12" dependencies="1 2 14 15 16 17 18 19"/>
      <Unknown index="13" dependencies="1 2 3 4 5 6 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31"/>
      <Unknown index="32" dependencies="14 15 16 17 18 19"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
