<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="PathFollower" instantiationToken="{4665d795-be42-9ca9-2f9b-534a6fd3cca3}" description="Path-following driver (Sharp, Casanova and Symonds' LQ preview control on an internal linear single-track model of the car, along the smoothest line whose footprint keeps lineMargin from the cones): neuromuscular lag and steering-wheel rate limit; on the ISO 3888-1 or ISO 3888-2 course or a path file; steers the front wheels and reports the clearance to the cones" version="0.1.0" generationTool="fmu-export 0.1.0" variableNamingConvention="flat">
  <ModelExchange modelIdentifier="PathFollower" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="PathFollower" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" hasEventMode="false"/>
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
    <EnumerationType name="Course" description="The path the driver follows">
      <Item name="iso3888_1" value="1" description="ISO 3888-1 double lane change (125 m), lane widths from vehicleWidth"/>
      <Item name="iso3888_2" value="2" description="ISO 3888-2 obstacle avoidance (61 m), lane widths from vehicleWidth"/>
      <Item name="file" value="3" description="The polyline of pathFile, in ground coordinates; no cones"/>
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
  <DefaultExperiment startTime="0.0" stopTime="8.0" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" description="Simulation time" causality="independent" variability="continuous" unit="s"/>
    <Float64 name="x" valueReference="1" description="Position X of the car's reference point O on the ground" causality="input" variability="continuous" unit="m" start="0.0"/>
    <Float64 name="y" valueReference="2" description="Position Y of O on the ground" causality="input" variability="continuous" unit="m" start="0.0"/>
    <Float64 name="yaw" valueReference="3" description="Heading of the car on the ground, from the x axis, positive to the left" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="vx" valueReference="4" description="Longitudinal speed (the preview distance grows with it; a negative value counts as 0)" causality="input" variability="continuous" unit="m/s" displayUnit="km/h" start="0.0"/>
    <Float64 name="yawRate" valueReference="5" description="Yaw rate of the car, positive turning left" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0.0"/>
    <Float64 name="vy" valueReference="6" description="Lateral velocity of O in the car's frame, positive to the left (the chassis's vy): with yawRate, the state of the driver's internal model" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="delta" valueReference="10" description="Front wheel steer angle, steeringWheelAngle / steeringRatio, positive to the left" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="steeringWheelAngle" valueReference="11" description="Steering-wheel angle (a state): the law's command behind the neuromuscular lag and the rate limit; 0 at the start" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="lateralError" valueReference="12" description="Signed distance of O from the reference path, positive when O is to the left of it" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Float64 name="headingError" valueReference="13" description="yaw minus the path's direction at the point nearest to O, in [-pi, pi]" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="coneClearance" valueReference="14" description="Smallest distance from the footprint (vehicleLength x vehicleWidth centred at O along yaw) to a cone of the ISO course (cones as points on the lane edges); &lt;= 0 when a cone is touched or inside; 1000 m for course = file (no cones)" causality="output" variability="continuous" initial="calculated" unit="m"/>
    <Boolean name="courseDone" valueReference="15" description="True when O is past the course's exit line (for a path file: past the line through its last point, across its last segment)" causality="output" variability="discrete" initial="calculated"/>
    <Float64 name="der(steeringWheelAngle)" valueReference="16" description="Steering-wheel rate: (command - steeringWheelAngle) / neuromuscularLag, limited to +-steeringRateMax" causality="local" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s" derivative="11"/>
    <Enumeration name="course" valueReference="100" description="The course: iso3888_1, iso3888_2 or file (pathFile)" causality="parameter" variability="fixed" initial="exact" declaredType="Course" start="1"/>
    <String name="pathFile" valueReference="101" description="For course = file: CSV of x,y in m (header optional, at least 2 points, no repeated point); a relative path is in the FMU's resources folder; read at fmi2ExitInitializationMode" causality="parameter" variability="fixed" initial="exact">
      <Start value=""/>
    </String>
    <Float64 name="vehicleWidth" valueReference="102" description="Width of the car: the ISO lane widths and the footprint" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" start="1.8"/>
    <Float64 name="vehicleLength" valueReference="103" description="Length of the car's footprint, centred at O (the ISO reference line keeps this footprint lineMargin from the cones)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" start="4.7"/>
    <Float64 name="courseStartX" valueReference="104" description="x of the ISO course's entry line; the course runs along +x from there, the entry lane's centre on y = 0 (not used by course = file)" causality="parameter" variability="fixed" initial="exact" unit="m" start="0.0"/>
    <Float64 name="lineMargin" valueReference="119" description="ISO courses: the reference line is the smoothest whose footprint (vehicleLength x vehicleWidth along the line) keeps this distance from every cone (&gt;= 0; too large for the lanes is an error at initialization)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" start="0.1"/>
    <Float64 name="previewTime" valueReference="105" description="Preview horizon of the LQ preview control: the path's lateral position every 0.02 s of travel over it (at least previewDistanceMin / vx) enters the command, with gains from the DARE" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.0" start="4.0"/>
    <Float64 name="steeringWeight" valueReference="120" description="LQ preview cost: weight of the squared rate of the hands (command minus front wheel angle, rad2) against the squared lateral error (m2), per 0.02 s step (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" start="0.1334"/>
    <Float64 name="previewDistanceMin" valueReference="106" description="Shortest preview distance (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" start="1.0"/>
    <Float64 name="steeringRatio" valueReference="109" description="Steering-wheel angle per front wheel angle (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" start="16.9"/>
    <Float64 name="steeringRateMax" valueReference="110" description="Fastest steering-wheel rate (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" displayUnit="deg/s" min="0.0" start="13.962634015954636"/>
    <Float64 name="neuromuscularLag" valueReference="111" description="Time constant of the first-order neuromuscular lag between command and steering-wheel angle (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.0" start="0.1"/>
    <Float64 name="modelMass" valueReference="113" description="The driver's internal single-track model of the car: mass (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="kg" min="0.0" start="1570.0"/>
    <Float64 name="modelYawInertia" valueReference="114" description="The driver's internal model: yaw inertia about O (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="kg.m2" min="0.0" start="2230.0"/>
    <Float64 name="modelFrontAxleDistance" valueReference="115" description="The driver's internal model: O to the front axle (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" start="1.25"/>
    <Float64 name="modelRearAxleDistance" valueReference="116" description="The driver's internal model: O to the rear axle (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="m" min="0.0" start="1.31"/>
    <Float64 name="modelCorneringStiffnessFront" valueReference="117" description="The driver's internal model: front axle cornering stiffness (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="N/rad" min="0.0" start="124896.0"/>
    <Float64 name="modelCorneringStiffnessRear" valueReference="118" description="The driver's internal model: rear axle cornering stiffness (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="N/rad" min="0.0" start="197736.0"/>
    <Float64 name="courseLength" valueReference="50" description="From the entry line to the exit line along x (ISO), or the arc length of the path file" causality="calculatedParameter" variability="fixed" initial="calculated" unit="m"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="10" dependencies="11"/>
    <Output valueReference="11" dependencies="11"/>
    <Output valueReference="12" dependencies="1 2"/>
    <Output valueReference="13" dependencies="1 2 3"/>
    <Output valueReference="14" dependencies="1 2 3"/>
    <Output valueReference="15" dependencies="1 2"/>
    <ContinuousStateDerivative valueReference="16" dependencies="1 2 3 4 5 6 11"/>
    <InitialUnknown valueReference="10" dependencies="109"/>
    <InitialUnknown valueReference="11" dependencies=""/>
    <InitialUnknown valueReference="12" dependencies="1 2 100 101 102 103 104 119"/>
    <InitialUnknown valueReference="13" dependencies="1 2 3 100 101 102 103 104 119"/>
    <InitialUnknown valueReference="14" dependencies="1 2 3 100 102 103 104"/>
    <InitialUnknown valueReference="15" dependencies="1 2 100 101 102 103 104 119"/>
    <InitialUnknown valueReference="16" dependencies="1 2 3 4 5 6 100 101 102 103 104 105 106 109 110 111 113 114 115 116 117 118 119 120"/>
    <InitialUnknown valueReference="50" dependencies="100 101 102 103 104 119"/>
  </ModelStructure>
</fmiModelDescription>
