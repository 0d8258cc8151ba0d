"""Equivalent yaw inertia THROUGH the FMU (paper Section 5.1, Figure 9(a)).

The question: how much yaw inertia would the conventional (fixed-pack) chassis have to shed to
reach the bandwidth of the oscillatable chassis? Bandwidth is the frequency of 45 degrees of
yaw-rate phase lag (paper Table 5). The paper answers 390 kg m2 (2230 -> 1840 kg m2).

The search. Rather than nesting a 45-degree search inside a search over Iz, we use that the
phase lag of r/delta grows with frequency: the fixed chassis with inertia Iz reaches 45 degrees
at the target frequency f* exactly when its phase AT f* is -45 degrees. So Brent's method
(scipy.optimize.brentq) solves phase(f*; Iz) = -45 deg over Iz, one sine dwell at f* per
iterate; the answer is then checked by measuring the 45-degree frequency of the fixed chassis
at the Iz found, with the independent search of frequency_response.py.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from scipy.optimize import brentq

from . import frequency_response as fr
from .paper import CHASSIS


@dataclass
class EquivalentInertia:
    target_f45: float  # 45-degree frequency to reach [Hz]
    Iz_nominal: float  # the fixed chassis's own Iz [kg m2]
    Iz_equivalent: float  # the Iz that reaches target_f45 [kg m2]
    iterates: list = field(default_factory=list)  # (Iz, phase at target_f45 [deg]) per sine dwell

    @property
    def reduction(self) -> float:
        return self.Iz_nominal - self.Iz_equivalent


def phase_at(driver, f_hz: float, vx: float, Iz: float, base: dict | None = None,
             settings: fr.SineDwell = fr.SineDwell()) -> float:
    """Phase of r/delta [deg] at f_hz of the fixed chassis with yaw inertia Iz [kg m2]."""
    values = {**CHASSIS["fixed"], **(base or {}), "Iz": float(Iz)}
    return fr.phase_deg(fr.sine_dwell(driver, f_hz, vx, values, settings))


def search(driver, target_f45: float, vx: float, Iz_nominal: float = 2230.0,
           bracket: tuple = (1200.0, 2230.0), xtol: float = 0.05, base: dict | None = None,
           progress=None) -> EquivalentInertia:
    """The Iz [kg m2] of the fixed chassis whose 45-degree frequency is target_f45 [Hz]."""
    result = EquivalentInertia(target_f45, Iz_nominal, float("nan"))

    def residual(Iz: float) -> float:
        phase = phase_at(driver, target_f45, vx, Iz, base)
        result.iterates.append((float(Iz), phase))
        if progress:
            progress(len(result.iterates))
        return phase + 45.0

    result.Iz_equivalent = float(brentq(residual, *bracket, xtol=xtol))
    return result


def check(driver, Iz: float, vx: float, base: dict | None = None, progress=None) -> dict:
    """The fixed chassis with inertia Iz, measured independently of the search: its 45-degree
    frequency [Hz] and its resonance (frequency [Hz], gain [dB])."""
    values = {**CHASSIS["fixed"], **(base or {}), "Iz": float(Iz)}
    response = fr.YawRateResponse(driver, vx, values, progress=progress)
    f_r, gain_fr = response.resonance()
    return {"f_45deg_Hz": response.phase_crossing(-45.0), "f_r_Hz": f_r, "gain_fr_dB": gain_fr}
