"""The only unit conversions in hilbench (SI inside; gauge kPa, km/h at the boundary)."""

from __future__ import annotations

P_ATM_PA = 101_325.0
"""Standard atmosphere [Pa]; the gauge reference for every kPa(g) value."""

G_M_S2 = 9.80665
"""Standard gravity [m/s²]."""

KMH_PER_M_S = 3.6


def kpa_gauge_to_pa_abs(p_kpa_g: float) -> float:
    """Gauge kPa → absolute Pa."""
    return p_kpa_g * 1000.0 + P_ATM_PA


def pa_abs_to_kpa_gauge(p_pa: float) -> float:
    """Absolute Pa → gauge kPa."""
    return (p_pa - P_ATM_PA) / 1000.0


def kmh_to_m_s(v_kmh: float) -> float:
    return v_kmh / KMH_PER_M_S


def m_s_to_kmh(v_m_s: float) -> float:
    return v_m_s * KMH_PER_M_S
