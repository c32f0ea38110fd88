"""Oil and gas properties against temperature (issue 11; the thesis assumes isothermal operation, (A.4)-(A.5)).

- Kinematic viscosity by Walther's equation as standardised in ASTM D341:

      log10(log10(nu + 0.7)) = A - B log10(T),    nu in mm^2/s (cSt), T in kelvin,

  with A and B from two reference viscosities (nu_1 at T_1, nu_2 at T_2: the 40 and 100 degC values of
  an oil's data sheet). Valid for nu >= 2 cSt (the 0.7 term; D341 adds small corrections below): the oil
  model's range ends at the temperature where the set's oil thins to NU_MIN_WALTHER
  (:func:`oil_temperature_range`; 149 degC for the bundled sets' oil, 15.9 cSt at 40 degC and 3.9 at 100 degC),
  and a thermal run beyond it warns (:class:`damperlab.errors.TemperatureWarning`).
- Dynamic viscosity mu = nu rho.
- Oil density from the expansivity alpha_l of (A.2): rho_l0(T) = rho_l0(T_ref) (1 - alpha_l (T - T_ref)),
  the temperature term of (A.4).
- Gas charge pressure from the gas temperature: the charge is a fixed mass at a fixed volume at full
  extension, so p_gas0(T) = p_gas0(T_ref) T / T_ref (ideal gas, kelvin), and the nitrogen density at
  p_0, rho_gas0(T) = rho_gas0(T_ref) T_ref / T.

:func:`params_at` returns a parameter set at oil/gas temperature T (all other values unchanged).
"""
from __future__ import annotations

import math

KELVIN = 273.15


def walther_constants(nu_1: float, T_1_C: float, nu_2: float, T_2_C: float) -> tuple[float, float]:
    """(A, B) of ASTM D341 from two kinematic viscosities [m^2/s] at two temperatures [degC].

    Parameters
    ----------
    nu_1 : float
        Kinematic viscosity at T_1_C [m^2/s].
    T_1_C : float
        First temperature [degC].
    nu_2 : float
        Kinematic viscosity at T_2_C [m^2/s].
    T_2_C : float
        Second temperature [degC].
    """
    if nu_1 <= 0 or nu_2 <= 0 or T_1_C == T_2_C:
        raise ValueError("Walther's equation needs two positive viscosities at two different temperatures")
    z1 = math.log10(math.log10(nu_1 * 1e6 + 0.7))
    z2 = math.log10(math.log10(nu_2 * 1e6 + 0.7))
    l1, l2 = math.log10(T_1_C + KELVIN), math.log10(T_2_C + KELVIN)
    B = (z1 - z2) / (l2 - l1)
    return z1 + B * l1, B


def walther_viscosity(T_C: float, nu_1: float, T_1_C: float, nu_2: float, T_2_C: float) -> float:
    """Kinematic viscosity [m^2/s] at T_C [degC] by ASTM D341 through (nu_1, T_1_C) and (nu_2, T_2_C).

    Parameters
    ----------
    T_C : float
        Temperature [degC].
    nu_1 : float
        Kinematic viscosity at T_1_C [m^2/s].
    T_1_C : float
        First temperature [degC].
    nu_2 : float
        Kinematic viscosity at T_2_C [m^2/s].
    T_2_C : float
        Second temperature [degC].
    """
    A, B = walther_constants(nu_1, T_1_C, nu_2, T_2_C)
    z = A - B * math.log10(T_C + KELVIN)
    return (10.0 ** (10.0 ** z) - 0.7) * 1e-6


#: [m^2/s] the smallest kinematic viscosity of Walther's equation as written here, log10(log10(nu + 0.7)), nu in
#: cSt: ASTM D341 gives it for nu >= 2.0 mm^2/s and adds correction terms below (the oil model's range)
NU_MIN_WALTHER = 2.0e-6


def oil_temperature_range(params) -> tuple[float, float]:
    """The oil temperatures [degC] within which the oil model of *params* holds (module docstring).

    The upper end is where Walther's viscosity through (nu_1, T_1_C) and (nu_2, T_2_C) falls to NU_MIN_WALTHER,
    ASTM D341's lower limit for the equation with the constant 0.7; the lower end is -inf, since D341 holds down
    to the oil's cloud point, which a set does not give.

    Parameters
    ----------
    params : DamperParams
        The damper set, with its viscosity data nu_1 [m^2/s] at T_1_C [degC] and nu_2 at T_2_C.

    Returns
    -------
    (float, float)
        The lowest and highest temperature [degC].
    """
    A, B = walther_constants(params.nu_1, params.T_1_C, params.nu_2, params.T_2_C)
    if B <= 0.0:                        # a viscosity that does not fall with temperature: no upper end
        return -math.inf, math.inf
    z = math.log10(math.log10(NU_MIN_WALTHER * 1e6 + 0.7))
    return -math.inf, 10.0 ** ((A - z) / B) - KELVIN


def temperature_warning(params, T_C: float, what: str = "the oil") -> str | None:
    """The message of a :class:`~damperlab.errors.TemperatureWarning` where *T_C* [degC] lies beyond the oil
    model's range (:func:`oil_temperature_range`), else None.

    Parameters
    ----------
    params : DamperParams
        The damper set.
    T_C : float
        The temperature reached [degC].
    what : str
        What reached it, for the message.
    """
    lo, hi = oil_temperature_range(params)
    if lo <= T_C <= hi:
        return None
    nu = walther_viscosity(T_C, params.nu_1, params.T_1_C, params.nu_2, params.T_2_C)
    return (f"temperature: {what} reaches {T_C:.1f} degC, beyond the oil model's range (up to {hi:.1f} degC, where "
            f"its viscosity by Walther's equation through {params.nu_1 * 1e6:g} mm^2/s at {params.T_1_C:g} degC and "
            f"{params.nu_2 * 1e6:g} mm^2/s at {params.T_2_C:g} degC falls to {NU_MIN_WALTHER * 1e6:g} mm^2/s, the "
            f"lower limit of ASTM D341's equation): its viscosity there, {nu * 1e6:.3g} mm^2/s, is extrapolated")


def oil_density(T_C: float, rho_ref: float, T_ref_C: float, alpha_l: float) -> float:
    """rho_l0 at T_C from (A.4)'s temperature term.

    Parameters
    ----------
    T_C : float
        Temperature [degC].
    rho_ref : float
        Density at T_ref_C [kg/m^3].
    T_ref_C : float
        Reference temperature [degC].
    alpha_l : float
        Isobaric expansivity of the oil (A.2) [1/K].

    Returns
    -------
    float
        Density [kg/m^3].
    """
    return rho_ref * (1.0 - alpha_l * (T_C - T_ref_C))


def params_at(params, T_C: float):
    """The parameter set *params* with its oil and gas at temperature T_C [degC] (module docstring).

    Parameters
    ----------
    params : DamperParams
        The damper set (its oil and gas at T_ref_C).
    T_C : float
        Temperature [degC].
    """
    rho = oil_density(T_C, params.rho_l0, params.T_ref_C, params.alpha_l)
    nu = walther_viscosity(T_C, params.nu_1, params.T_1_C, params.nu_2, params.T_2_C)
    ratio = (T_C + KELVIN) / (params.T_ref_C + KELVIN)
    return params.replace(mu=nu * rho, rho_l0=rho, p_gas0=params.p_gas0 * ratio, rho_gas0=params.rho_gas0 / ratio)


__all__ = ["walther_constants", "walther_viscosity", "oil_density", "params_at", "oil_temperature_range",
           "temperature_warning", "NU_MIN_WALTHER", "KELVIN"]
