"""The half motorbike of Section 6.2: a swing-arm rear suspension, two degrees of freedom.

Generalised coordinates q = (z_u, alpha_2): the wheel's vertical displacement
and the swing-arm angle. The sprung mass sits at the swing-arm pivot, a + b
from the wheel centre; the damper-spring unit runs from the swing arm (a from
the pivot) to the frame (h from the pivot, at alpha_3). Its length is

    l(alpha_2) = sqrt(a^2 + h^2 - 2 a h cos(alpha_2 + alpha_3))                 (6.4)

and the damper's compression x = L_ext - l (Section 4.1: fully extended at L_ext).

Two formulations of the kinetic energy (choose with :class:`Formulation`):

``vertical`` (the default)
    The sprung mass moves only vertically, z_s = z_u + (a + b) sin(alpha_2):
    T = 1/2 m_u z_u'^2 + 1/2 m_s z_s'^2. This is the formulation that reproduces
    the thesis' results: undamped modes 1.11 Hz and 14.1 Hz (Section 6.3.1:
    1.1 Hz bounce, 13.7 Hz wheel hop) and, with a 4.34 kN*s/m damper, the
    linear-damper columns of Tables 6.3 and 6.4.
``printed``
    T exactly as printed in (6.2), which also moves the sprung mass
    horizontally, x_s' = -(a + b) alpha_2' sin(alpha_2); equations (6.16)-(6.17).
    Its undamped modes are 1.08 Hz and 10.7 Hz: the horizontal inertia of the
    sprung mass loads the wheel-hop mode.

Both share one set of equations: with s = sin(alpha_2), c = cos(alpha_2), L = a + b
and eta = 1 for ``printed``, 0 for ``vertical``,

    (m_u + m_s) z_u'' + m_s L c alpha'' = m_s L s alpha'^2 + k_t (z_r - z_u)                 (6.16)
    m_s L c z_u'' + m_s L^2 (c^2 + eta s^2) alpha''
        = a h k_s sin(alpha + alpha_3) (l_0 - l) / l + a F_d sin(alpha_1 - alpha)
          + (1 - eta) m_s L^2 c s alpha'^2                                                  (6.17)

with alpha_1 from (6.10) and the generalised damper force (6.15). F_d pushes the
two damper eyes apart (F_d = -d_s l' for a linear damper). The spring's free
length l_0 = l(alpha_2_0): the potential (6.3) has no gravity term, so the
static position is alpha_2_0 with z_u = z_r. The sprung acceleration is (6.18).
"""
from __future__ import annotations

import dataclasses
import enum
import math

import numba
import numpy as np

from ..errors import DamperlabError
from ..params.vehicle import VehicleParams

# layout of the constants array handed to the compiled functions
A, B, H, ALPHA20, ALPHA3, K_S, K_T, M_S, M_U, L0, ETA, G, K_STOP, D_STOP, V_STOP = range(15)
N_CONSTANTS = 15


class Formulation(enum.StrEnum):
    """Which kinetic energy the equations of motion use (see the module docstring)."""

    VERTICAL = "vertical"
    PRINTED = "printed"

    @classmethod
    def parse(cls, value: str | Formulation) -> Formulation:
        """The formulation named *value* (one clear error naming the choices when unknown).

        Parameters
        ----------
        value : str or Formulation
            "vertical" or "printed".
        """
        try:
            return cls(value)
        except ValueError:
            raise DamperlabError(f"formulation {value!r} is unknown; choose one of: "
                                 f"{', '.join(f.value for f in cls)}") from None


@dataclasses.dataclass(frozen=True)
class HalfBike:
    """A half motorbike: a vehicle parameter set and a kinetic-energy formulation.

    Parameters
    ----------
    vehicle : VehicleParams
        The vehicle parameter set (SI).
    formulation : Formulation
        Which kinetic energy the equations of motion use.
    """

    vehicle: VehicleParams
    formulation: Formulation = Formulation.VERTICAL

    def __post_init__(self) -> None:
        object.__setattr__(self, "formulation", Formulation.parse(self.formulation))

    @property
    def l0(self) -> float:
        """Spring free length = damper length at the static angle alpha_2_0 (m)."""
        v = self.vehicle
        return math.sqrt(v.a ** 2 + v.h ** 2 - 2 * v.a * v.h * math.cos(v.alpha_2_0 + v.alpha_3))

    def constants(self) -> np.ndarray:
        """The float64 array the compiled functions read (indices A, B, ... of this module)."""
        v = self.vehicle
        c = np.zeros(N_CONSTANTS)
        c[[A, B, H, ALPHA20, ALPHA3, K_S, K_T, M_S, M_U, G, K_STOP, D_STOP, V_STOP]] = (
            v.a, v.b, v.h, v.alpha_2_0, v.alpha_3, v.k_s, v.k_t, v.m_s, v.m_u, v.g, v.k_stop, v.d_stop, v.v_stop)
        c[L0] = self.l0
        c[ETA] = 1.0 if self.formulation is Formulation.PRINTED else 0.0
        return c

    def motion_ratio(self) -> float:
        """dl/dz_s at the static position: damper travel per unit of sprung-mass travel."""
        c = self.constants()
        return lever(c[ALPHA20], c) / ((c[A] + c[B]) * math.cos(c[ALPHA20]))

    def stop_mass(self) -> float:
        """The mass the end stops decelerate, at the damper (kg): mu / MR^2, with mu = m_s m_u / (m_s + m_u).

        An impulse along the damper changes the relative motion of the wheel and the frame only (the vertical
        formulation: 1 / (M^-1)_22 of (6.16)-(6.17) is mu (a + b)^2 cos^2 alpha_2), seen at the damper through
        the motion ratio (:meth:`motion_ratio`); 245 kg for the thesis' BMW."""
        v = self.vehicle
        return v.m_s * v.m_u / (v.m_s + v.m_u) / self.motion_ratio() ** 2

    def natural_frequencies(self) -> tuple[float, float]:
        """Undamped natural frequencies (Hz) of the equations linearised about the static position.

        The linearisation is numerical (central differences of :func:`accelerations`
        with F_d = 0), so it checks the compiled equations themselves."""
        c = self.constants()
        q0 = np.array([0.0, c[ALPHA20]])
        jac = np.zeros((2, 2))
        steps = (1e-6, 1e-6)
        for j in range(2):
            dq = np.zeros(2)
            dq[j] = steps[j]
            up = accelerations(q0[0] + dq[0], q0[1] + dq[1], 0.0, 0.0, 0.0, 0.0, c)
            dn = accelerations(q0[0] - dq[0], q0[1] - dq[1], 0.0, 0.0, 0.0, 0.0, c)
            jac[:, j] = (np.array(up) - np.array(dn)) / (2 * steps[j])
        omega2 = np.sort(np.linalg.eigvals(-jac).real)
        return float(np.sqrt(omega2[0]) / (2 * np.pi)), float(np.sqrt(omega2[1]) / (2 * np.pi))


@numba.njit(cache=True)
def damper_length(alpha: float, c: np.ndarray) -> float:
    """l(alpha_2) of (6.4): the distance between the two damper eyes (m).

    Parameters
    ----------
    alpha : float
        Swing-arm angle alpha_2 [rad].
    c : numpy.ndarray
        The half bike's constants array (:meth:`HalfBike.constants`, SI).
    """
    return math.sqrt(c[A] ** 2 + c[H] ** 2 - 2.0 * c[A] * c[H] * math.cos(alpha + c[ALPHA3]))


@numba.njit(cache=True)
def lever(alpha: float, c: np.ndarray) -> float:
    """dl/dalpha_2 = a h sin(alpha_2 + alpha_3) / l (from (6.4), (6.8)); m/rad.

    Parameters
    ----------
    alpha : float
        Swing-arm angle alpha_2 [rad].
    c : numpy.ndarray
        The half bike's constants array (SI).
    """
    return c[A] * c[H] * math.sin(alpha + c[ALPHA3]) / damper_length(alpha, c)


@numba.njit(cache=True)
def alpha_1(alpha: float, c: np.ndarray) -> float:
    """Angle of the damper's line of action, (6.10): alpha_2 + arcsin(h/l sin(alpha_2 + alpha_3)).

    Parameters
    ----------
    alpha : float
        Swing-arm angle alpha_2 [rad].
    c : numpy.ndarray
        The half bike's constants array (SI).
    """
    return alpha + math.asin(c[H] / damper_length(alpha, c) * math.sin(alpha + c[ALPHA3]))


@numba.njit(cache=True)
def accelerations(z_u: float, alpha: float, dz_u: float, dalpha: float, z_r: float, f_d: float,
                  c: np.ndarray) -> tuple[float, float]:
    """(z_u'', alpha_2'') from (6.16)-(6.17); f_d pushes the damper eyes apart (N).

    Parameters
    ----------
    z_u : float
        Vertical position of the unsprung mass [m].
    alpha : float
        Swing-arm angle alpha_2 [rad].
    dz_u : float
        Vertical velocity of the unsprung mass [m/s].
    dalpha : float
        Swing-arm angular velocity [rad/s].
    z_r : float
        Road height under the tyre [m].
    f_d : float
        Damper force pushing the damper eyes apart [N].
    c : numpy.ndarray
        The half bike's constants array (SI).

    Returns
    -------
    (float, float)
        z_u'' [m/s^2] and alpha_2'' [rad/s^2].
    """
    s = math.sin(alpha)
    co = math.cos(alpha)
    arm = c[A] + c[B]
    m_s = c[M_S]
    l = damper_length(alpha, c)
    spring = c[A] * c[H] * c[K_S] * math.sin(alpha + c[ALPHA3]) * (c[L0] - l) / l      # -V_,alpha (6.8)
    q_nc = c[A] * f_d * math.sin(alpha_1(alpha, c) - alpha)                              # (6.15)
    m11 = c[M_U] + m_s
    m12 = m_s * arm * co
    m22 = m_s * arm * arm * (co * co + c[ETA] * s * s)
    r1 = m_s * arm * s * dalpha * dalpha + c[K_T] * (z_r - z_u)
    r2 = spring + q_nc + (1.0 - c[ETA]) * m_s * arm * arm * co * s * dalpha * dalpha
    det = m11 * m22 - m12 * m12
    return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det


@numba.njit(cache=True)
def sprung_acceleration(alpha: float, dalpha: float, ddz_u: float, ddalpha: float, c: np.ndarray) -> float:
    """z_s'' of (6.18).

    Parameters
    ----------
    alpha : float
        Swing-arm angle alpha_2 [rad].
    dalpha : float
        Swing-arm angular velocity [rad/s].
    ddz_u : float
        Vertical acceleration of the unsprung mass [m/s^2].
    ddalpha : float
        Swing-arm angular acceleration [rad/s^2].
    c : numpy.ndarray
        The half bike's constants array (SI).

    Returns
    -------
    float
        Sprung-mass vertical acceleration [m/s^2].
    """
    arm = c[A] + c[B]
    return ddz_u + ddalpha * arm * math.cos(alpha) - dalpha * dalpha * arm * math.sin(alpha)


def sprung_position(z_u, alpha, c: np.ndarray):
    """z_s = z_u + (a + b) sin(alpha_2), measured from the static pivot height (vectorised).

    Parameters
    ----------
    z_u : array_like
        Vertical position of the unsprung mass [m].
    alpha : array_like
        Swing-arm angle alpha_2 [rad].
    c : numpy.ndarray
        The half bike's constants array (SI).
    """
    return z_u + (c[A] + c[B]) * (np.sin(alpha) - math.sin(c[ALPHA20]))


__all__ = ["Formulation", "HalfBike", "damper_length", "lever", "alpha_1", "accelerations",
           "sprung_acceleration", "sprung_position"]
