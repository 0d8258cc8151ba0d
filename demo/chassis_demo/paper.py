"""The paper's numbers as data, each with the table, figure or section it comes from.

Tian, Hu, Gao, Ding, Chen: "Design and Handling Dynamic Analysis of Electric Vehicle Chassis
with Yaw Direction Oscillatable Battery Pack" (DEStech Trans. Environ. Energy Earth Sci., 2019),
read from a text extraction of the paper that the repository does not hold; the corrected model is
docs/model-spec.md.

Units are the paper's (deg, km/h, N m/deg, ...) where the paper prints them: these numbers are
for display beside the FMU's, which is SI throughout. Conversions live with the code that sets
FMU parameters.

Which numbers come from which model matters (paper Section 3): Table 5 and Figure 9 were computed
from the linear 3-DOF model that the FMU implements; Tables 4 and 7 (and the 7.79 deg of
Section 4) come from the nonlinear ADAMS/Car multi-body model.
"""

from __future__ import annotations

import math

KMH = 1.0 / 3.6  # m/s per km/h
DEG = math.pi / 180.0  # rad per deg

# The two chassis the paper compares (Section 5): the FMU's default parameters are the paper's
# Table 1/Table 2 values (model-spec section 2); `packLocked` bolts the pack to the body.
CHASSIS = {
    "oscillatable": {"packLocked": False},
    "fixed": {"packLocked": True},
}

# Paper Table 2 (and Table 1 for mb, Izb): the parameters, in the FMU's names and SI units.
# Cornering stiffnesses are printed negative in the paper; the FMU takes their magnitude.
TABLE2 = {
    "m": (1570.0, "kg"),
    "mb": (597.0, "kg"),
    "Iz": (2230.0, "kg m2"),
    "Izb": (328.0, "kg m2"),
    "a": (1.25, "m"),
    "b": (1.31, "m"),
    "Caf": (124896.0, "N/rad"),
    "Car": (197736.0, "N/rad"),
    "lc": (1.28, "m"),
}

# --------------------------------------------------------------------------------------------
# Section 5.1, Table 5 and Figure 8: yaw-rate frequency response at 100 km/h (linear model).
# --------------------------------------------------------------------------------------------
FREQUENCY_RESPONSE_SPEED_KMH = 100.0  # Section 5.1, Figure 8
TABLE5 = {
    "oscillatable": {"gain_0Hz_dB": 15.7, "f_r_Hz": 1.04, "gain_fr_dB": 16.1,
                     "phase_0.1Hz_deg": -1.61, "phase_1Hz_deg": -18.5, "f_45deg_Hz": 2.05},
    "fixed": {"gain_0Hz_dB": 15.7, "f_r_Hz": 0.95, "gain_fr_dB": 16.3,
              "phase_0.1Hz_deg": -1.58, "phase_1Hz_deg": -22.5, "f_45deg_Hz": 1.75},
}
# Labels and units of Table 5's rows, in the paper's order.
TABLE5_ROWS = (
    ("gain_0Hz_dB", "gain at 0 Hz", "dB"),
    ("f_r_Hz", "resonant frequency f_r", "Hz"),
    ("gain_fr_dB", "gain at f_r", "dB"),
    ("phase_0.1Hz_deg", "phase at 0.1 Hz", "deg"),
    ("phase_1Hz_deg", "phase at 1 Hz", "deg"),
    ("f_45deg_Hz", "frequency of 45 deg phase lag", "Hz"),
)
# Tolerances within which a correct linear model meets the paper's rounded Table 5
# (model-spec section 5; the paper rounded the flat resonance of the oscillatable chassis loosely).
TABLE5_TOLERANCE = {"gain_0Hz_dB": 0.06, "f_r_Hz": 0.06, "gain_fr_dB": 0.06,
                    "phase_0.1Hz_deg": 0.02, "phase_1Hz_deg": 0.1, "f_45deg_Hz": 0.02}
BANDWIDTH_GAIN_HZ = 0.3  # Section 5.1: "the bandwidth is 0.3 Hz wider"

# --------------------------------------------------------------------------------------------
# Section 5.1, Figure 9(a): equivalent inertia reduction (linear model, fixed chassis).
# --------------------------------------------------------------------------------------------
FIGURE9 = {
    "Iz_nominal": 2230.0,  # kg m2
    "Iz_equivalent": 1840.0,  # kg m2: "reduced from 2 230 kgm2 to 1 840 kgm2"
    "reduction": 390.0,  # kg m2: "(390 kgm2 reduced)"
    "f_45deg_from_Hz": 1.75,  # "the bandwidth increases from 1.75 Hz to 2.05 Hz"
    "f_45deg_to_Hz": 2.05,
    "gain_fr_to_dB": 16.5,  # "the resonant amplitude ratio increases from 16.1 dB to 16.5 dB"
    # (16.1 dB is Table 5's oscillatable chassis; the fixed chassis at 2230 kg m2 has 16.3 dB)
}

# --------------------------------------------------------------------------------------------
# Section 5.2, Tables 6 and 7, Figures 10-12: step steer at 100 km/h (ADAMS/Car, nonlinear).
# --------------------------------------------------------------------------------------------
TABLE6 = {
    "speed_kmh": 100.0,
    "steering_wheel_deg": 54.0,  # the steering ratio is not given anywhere in the paper
    "ramp_s": 0.1,  # "steering wheel rotation time"
    "ay_steady": 6.0,  # m/s2, the title of Tables 6 and 7
}
TABLE7 = {
    "oscillatable": {"response_time_s": 0.149, "peak_time_s": 0.306, "settling_time_s": 0.529,
                     "overshoot_pct": 9.69, "peak_sideslip_deg": 1.66},
    "fixed": {"response_time_s": 0.162, "peak_time_s": 0.354, "settling_time_s": 0.690,
              "overshoot_pct": 13.45, "peak_sideslip_deg": 1.74},
}
TABLE7_ROWS = (
    ("response_time_s", "yaw-rate response time (90 %)", "s"),
    ("peak_time_s", "yaw-rate peak response time", "s"),
    ("settling_time_s", "yaw-rate settling time (+-5 %)", "s"),
    ("overshoot_pct", "yaw-rate overshoot", "%"),
    ("peak_sideslip_deg", "peak sideslip |beta|max", "deg"),
)

# --------------------------------------------------------------------------------------------
# Section 4, Tables 3 and 4: pack design (ADAMS/Car, nonlinear step steer).
# --------------------------------------------------------------------------------------------
SECTION4 = {
    "Kb_Nm_per_deg": 25.0,
    "Cb_Nms_per_deg": 18.0,
    "kb_N_per_m": 437.13,  # Eq. 3a
    "cb_Ns_per_m": 314.74,  # Eq. 3b
    "damping_ratio": 0.75,
    "peak_pack_angle_deg": 7.79,  # "The psi_bmax value is 7.79 deg" (Table 3 manoeuvre, ADAMS)
}
PACK_STROKE_DEG = 8.0  # Section 2: "oscillation stroke which we design as +-8 deg"
TABLE3 = {
    "speed_kmh": 40.0,
    "steering_wheel_deg": 180.0,  # again without a steering ratio
    "ay_steady": 8.0,  # m/s2, the title of Tables 3 and 4
}
TABLE4_KB = (0.0, 20.0, 40.0, 60.0, 80.0, 100.0)  # columns, Kb [N m/deg]
TABLE4_CB = (0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0)  # rows, Cb [N m s/deg]
# psi_b,max [deg]; None where the paper prints "-" (Kb = Cb = 0: nothing holds the pack).
TABLE4 = (
    (None, 21.616, 15.140, 11.977, 9.952, 8.562),
    (19.325, 15.743, 11.808, 9.518, 8.085, 7.158),
    (16.174, 12.248, 9.333, 7.739, 6.798, 6.144),
    (12.658, 9.655, 7.544, 6.533, 5.864, 5.373),
    (11.951, 8.531, 6.372, 5.845, 5.152, 4.767),
    (9.399, 6.365, 5.826, 5.658, 4.624, 4.323),
    (7.139, 5.684, 5.416, 4.845, 4.419, 3.925),
)
