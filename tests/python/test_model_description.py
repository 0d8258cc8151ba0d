"""The FMU's modelDescription.xml against the interface contract (variables, units, flags)."""

from __future__ import annotations

import math

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

import reference

MODEL_IDENTIFIER = "OscillatablePackChassis"

# name -> (causality, variability, type, (kg, m, s) exponents of its SI unit).
# Variability None: continuous or discrete (either is right for a co-simulation input/output).
# The calculated parameters computed from the tunable Kb and Cb must be tunable too: 'fixed'
# would promise they never change after initialisation.
# Angles are left out of the dimension check: whether a unit counts rad (N.m/rad, s2/m2 vs
# rad.s2/m2) is a convention, not physics.
CONTRACT = {
    "delta": ("input", None, "Real", (0, 0, 0)),
    "vx": ("input", None, "Real", (0, 1, -1)),
    "yawRate": ("output", None, "Real", (0, 0, -1)),
    "packAngle": ("output", None, "Real", (0, 0, 0)),
    "packRate": ("output", None, "Real", (0, 0, -1)),
    "vy": ("output", None, "Real", (0, 1, -1)),
    "sideslip": ("output", None, "Real", (0, 0, 0)),
    "ay": ("output", None, "Real", (0, 1, -2)),
    "packMoment": ("output", None, "Real", (1, 2, -2)),
    "alphaFront": ("output", None, "Real", (0, 0, 0)),
    "alphaRear": ("output", None, "Real", (0, 0, 0)),
    "FyFront": ("output", None, "Real", (1, 1, -2)),
    "FyRear": ("output", None, "Real", (1, 1, -2)),
    "packStrokeExceeded": ("output", "discrete", "Boolean", None),
    "m": ("parameter", "fixed", "Real", (1, 0, 0)),
    "mb": ("parameter", "fixed", "Real", (1, 0, 0)),
    "Iz": ("parameter", "fixed", "Real", (1, 2, 0)),
    "Izb": ("parameter", "fixed", "Real", (1, 2, 0)),
    "a": ("parameter", "fixed", "Real", (0, 1, 0)),
    "b": ("parameter", "fixed", "Real", (0, 1, 0)),
    "Caf": ("parameter", "fixed", "Real", (1, 1, -2)),
    "Car": ("parameter", "fixed", "Real", (1, 1, -2)),
    "Kb": ("parameter", "tunable", "Real", (1, 2, -2)),
    "Cb": ("parameter", "tunable", "Real", (1, 2, -1)),
    "lc": ("parameter", "fixed", "Real", (0, 1, 0)),
    "e1": ("parameter", "fixed", "Real", (0, 1, 0)),
    "e2": ("parameter", "fixed", "Real", (0, 1, 0)),
    "packStrokeMax": ("parameter", "tunable", "Real", (0, 0, 0)),
    "packLocked": ("parameter", "fixed", "Boolean", None),
    "vxLow": ("parameter", "fixed", "Real", (0, 1, -1)),
    "l": ("calculatedParameter", "fixed", "Real", (0, 1, 0)),
    "springStiffness": ("calculatedParameter", "tunable", "Real", (1, 0, -2)),
    "damperCoefficient": ("calculatedParameter", "tunable", "Real", (1, 0, -1)),
    "packDampingRatio": ("calculatedParameter", "tunable", "Real", (0, 0, 0)),
    "packNaturalFrequency": ("calculatedParameter", "tunable", "Real", (0, 0, -1)),
    "understeerGradient": ("calculatedParameter", "fixed", "Real", (0, -2, 2)),
    # Issue 11: the nonlinear mode.
    "mu": ("input", None, "Real", (0, 0, 0)),
    "x": ("output", None, "Real", (0, 1, 0)),
    "y": ("output", None, "Real", (0, 1, 0)),
    "yaw": ("output", None, "Real", (0, 0, 0)),
    "dynamics": ("parameter", "fixed", "Enumeration", None),
    # The pack's actuator: a torque input, its limit, the flag, mechanical power and energy.
    "packTorque": ("input", None, "Real", (1, 2, -2)),
    "packTorqueMax": ("parameter", "tunable", "Real", (1, 2, -2)),
    "packTorqueLimited": ("output", "discrete", "Boolean", None),
    "packActuatorPower": ("output", None, "Real", (1, 2, -3)),
    "packEnergyDrawn": ("output", None, "Real", (1, 2, -2)),
    "packEnergyReturned": ("output", None, "Real", (1, 2, -2)),
}


def test_dynamics_is_an_enumeration_of_its_own_type_starting_linear(fmu_file):
    md = read_model_description(str(fmu_file), validate=True)
    dynamics = next(v for v in md.modelVariables if v.name == "dynamics")
    assert dynamics.declaredType is not None and dynamics.declaredType.type == "Enumeration"
    assert [(i.name, int(i.value)) for i in dynamics.declaredType.items] == [("linear", 1), ("nonlinear", 2)]
    assert int(dynamics.start) == 1
    mu = next(v for v in md.modelVariables if v.name == "mu")
    assert float(mu.start) == 0.8331 and "ignores" in mu.description

# Display units the contract promises: unit -> {display unit: factor}, with
# value_in_display_unit = factor * value_in_unit (FMI 2.0, DisplayUnit).
DISPLAY_UNITS = {
    "rad": {"deg": 180.0 / math.pi},
    "m/s": {"km/h": 3.6},
    "N.m/rad": {"N.m/deg": math.pi / 180.0},
    "N.m.s/rad": {"N.m.s/deg": math.pi / 180.0},
}

# Outputs that carry the inputs straight through (model-spec section 4 and the low-speed rule):
# ay and the front axle see delta and vx; sideslip and the rear axle see vx.
FEED_THROUGH = {
    "ay": {"delta", "vx"},
    "alphaFront": {"delta", "vx"},
    "FyFront": {"delta", "vx"},
    "sideslip": {"vx"},
    "alphaRear": {"vx"},
    "FyRear": {"vx"},
}


@pytest.fixture(scope="module")
def variables(model_description):
    return {v.name: v for v in model_description.modelVariables}


@pytest.fixture(scope="module")
def units(model_description):
    return {u.name: u for u in model_description.unitDefinitions}


def test_fmpy_validation_finds_no_problem(fmu_file):
    assert validate_fmu(str(fmu_file)) == []


def test_fmi_version_and_co_simulation_capabilities(model_description):
    md = model_description
    assert md.fmiVersion == "2.0"
    assert md.modelName == MODEL_IDENTIFIER
    assert md.coSimulation is not None
    cs = md.coSimulation
    assert cs.modelIdentifier == MODEL_IDENTIFIER
    assert cs.canHandleVariableCommunicationStepSize is True
    assert cs.canGetAndSetFMUstate is True
    assert cs.canSerializeFMUstate is True


def test_variables_of_the_contract_are_there_as_promised(variables):
    """Every variable of the contract, with its causality, variability and type. Variables
    beyond the contract are tolerated, but no extra input: an importer must not have to feed
    anything the contract does not name."""
    missing = set(CONTRACT) - set(variables)
    assert not missing, f"missing: {sorted(missing)}"
    extra_inputs = [n for n, v in variables.items() if n not in CONTRACT and v.causality == "input"]
    assert not extra_inputs, f"inputs beyond the contract: {extra_inputs}"
    def matches(v):
        causality, variability, kind, _ = CONTRACT[v.name]
        allowed = {variability} if variability else {"continuous", "discrete"}
        return v.causality == causality and v.type == kind and v.variability in allowed

    wrong = {n: (v.causality, v.variability, v.type) for n, v in variables.items()
             if n in CONTRACT and not matches(v)}
    assert not wrong, f"causality/variability/type differ from the contract: {wrong}"


def test_every_variable_has_a_description(variables):
    missing = [n for n, v in variables.items() if not (v.description or "").strip()]
    assert not missing


def unit_of(variable):
    return variable.unit or (variable.declaredType.unit if variable.declaredType else None)


def test_every_real_has_a_declared_si_unit(variables, units):
    problems = []
    for name, v in variables.items():
        if v.type != "Real":
            continue
        unit = unit_of(v)
        if unit is None or unit not in units:
            problems.append(f"{name}: unit {unit!r} not declared in UnitDefinitions")
            continue
        base = units[unit].baseUnit
        if base is not None and name in CONTRACT:  # BaseUnit is optional; when given it must be SI
            if (base.kg, base.m, base.s) != CONTRACT[name][3] or base.factor != 1.0 or base.offset != 0.0:
                problems.append(f"{name}: unit {unit} has base unit kg^{base.kg} m^{base.m} s^{base.s} "
                                f"factor {base.factor} offset {base.offset}, expected (kg, m, s) = {CONTRACT[name][3]}")
    assert not problems, "; ".join(problems)


def test_display_units_exist_with_the_right_factors(units):
    for unit, displays in DISPLAY_UNITS.items():
        assert unit in units, f"unit {unit} not declared"
        declared = {d.name: d for d in units[unit].displayUnits}
        for name, factor in displays.items():
            assert name in declared, f"{unit} has no display unit {name} (has {sorted(declared)})"
            assert declared[name].factor == pytest.approx(factor, rel=1e-12), f"{unit} -> {name}"
            assert declared[name].offset == 0.0


def test_display_unit_of_each_variable_belongs_to_its_unit(variables, units):
    for name, v in variables.items():
        if v.type == "Real" and v.displayUnit:
            assert v.displayUnit in {d.name for d in units[unit_of(v)].displayUnits}, name


def test_start_values_are_the_papers(variables):
    """Parameter starts are the paper's SI values (model-spec section 2); inputs start at
    straight running at 100 km/h."""
    paper = reference.Params()
    for name, value in paper.start_values().items():
        start = variables[name].start
        if isinstance(value, bool):
            assert str(start).lower() == str(value).lower(), name
        else:
            assert float(start) == pytest.approx(value, rel=1e-12), name
    assert float(variables["delta"].start) == 0.0
    assert float(variables["vx"].start) == pytest.approx(100.0 / 3.6, rel=1e-12)


def test_declared_dependencies_include_the_direct_feed_through(model_description):
    """A missing `dependencies` attribute means 'depends on everything' (fine); a declared
    list must not omit an input that the output depends on without delay."""
    declared = {u.variable.name: u.dependencies for u in model_description.outputs}
    assert {n for n, c in CONTRACT.items() if c[0] == "output"} <= set(declared)
    for name, inputs in FEED_THROUGH.items():
        if declared[name] is not None:
            assert inputs <= {d.name for d in declared[name]}, name
