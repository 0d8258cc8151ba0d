<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="SteeringGenerator" instantiationToken="{a2536bbd-7319-b7d1-bd7f-2f017415093d}" description="Steering signal generator: front wheel steer angle delta as a step, ramp, sine, linear sine sweep or sine with dwell (or a sum of them) from startTime, plus an offset; exact at every communication point" version="0.1.0" generationTool="fmu-export 0.1.0" variableNamingConvention="flat">
  <CoSimulation modelIdentifier="SteeringGenerator" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
  </UnitDefinitions>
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
    <Float64 name="delta" valueReference="1" description="Front wheel steer angle, positive to the left: offset + step + ramp + sine + sweep + sine with dwell, each from startTime; at a communication point t exactly its value at t" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="steeringWheelAngle" valueReference="2" description="Steering-wheel angle that turns the front wheels by delta: delta steeringRatio" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="offset" valueReference="100" description="Constant added for all time, before startTime too" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="startTime" valueReference="101" description="Time at which the step, ramp, sine and sweep begin (each is 0 before)" causality="parameter" variability="fixed" initial="exact" unit="s" start="0.5"/>
    <Float64 name="stepAmplitude" valueReference="102" description="Step: this value from startTime on (0: no step)" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="rampAmplitude" valueReference="103" description="Ramp: rises linearly from 0 at startTime to this value at startTime + rampDuration, then holds (0: no ramp)" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="rampDuration" valueReference="104" description="Ramp: time to reach rampAmplitude (&gt; 0); the steer rate is rampAmplitude / rampDuration" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.0" start="0.1"/>
    <Float64 name="sineAmplitude" valueReference="105" description="Sine: sineAmplitude sin(2 pi sineFrequency (t - startTime)) from startTime on (0: no sine)" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="sineFrequency" valueReference="106" description="Sine: frequency" causality="parameter" variability="fixed" initial="exact" unit="Hz" min="0.0" start="1.0"/>
    <Float64 name="chirpAmplitude" valueReference="107" description="Linear sine sweep: amplitude (0: no sweep)" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="chirpStartFrequency" valueReference="108" description="Linear sine sweep: frequency at startTime" causality="parameter" variability="fixed" initial="exact" unit="Hz" min="0.0" start="0.1"/>
    <Float64 name="chirpEndFrequency" valueReference="109" description="Linear sine sweep: frequency reached at startTime + chirpDuration and held afterwards" causality="parameter" variability="fixed" initial="exact" unit="Hz" min="0.0" start="5.0"/>
    <Float64 name="chirpDuration" valueReference="110" description="Linear sine sweep: time in which the frequency runs from chirpStartFrequency to chirpEndFrequency (&gt; 0)" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.0" start="10.0"/>
    <Float64 name="sineWithDwellAmplitude" valueReference="111" description="Sine with dwell (FMVSS 126, UN R140, ISO 19365): steering-wheel angle amplitude; delta's is this / steeringRatio. Up to this at a quarter period, down to minus this at three quarters, held for dwellTime, back to 0 at 1 / sineWithDwellFrequency + dwellTime after startTime (0: none)" causality="parameter" variability="fixed" initial="exact" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="sineWithDwellFrequency" valueReference="112" description="Sine with dwell: frequency (&gt; 0; the standard's 0.7 Hz)" causality="parameter" variability="fixed" initial="exact" unit="Hz" min="0.0" start="0.7"/>
    <Float64 name="dwellTime" valueReference="113" description="Sine with dwell: time the second peak is held (the standard's 0.5 s)" causality="parameter" variability="fixed" initial="exact" unit="s" min="0.0" start="0.5"/>
    <Float64 name="steeringRatio" valueReference="114" description="Steering-wheel angle over front wheel steer angle (&gt; 0); the PathFollower driver's default" causality="parameter" variability="fixed" initial="exact" unit="1" min="0.0" start="16.9"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <InitialUnknown valueReference="1" dependencies="100 101 102 103 104 105 106 107 108 109 110 111 112 113 114"/>
    <InitialUnknown valueReference="2" dependencies="100 101 102 103 104 105 106 107 108 109 110 111 112 113 114"/>
  </ModelStructure>
</fmiModelDescription>
