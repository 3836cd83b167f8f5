"""Design formulas and wave-maker theory to set MPS wall pressures against.

- Tanimoto, Tsuruya & Nakano (1984): non-breaking tsunami on a vertical wall (offshore breakwater);
- Asakura et al. (2000): tsunami (inundation flow) on a structure on land;
- the piston wave maker: shallow-water simple wave (the crest a long stroke pushes up) and the linear
  Biesel transfer function (small strokes);
- the still-water hydrostatic pressure.

SI units throughout (m, s, Pa, N/m); z is a height, positive up.
"""
import math

import numpy as np

RHO = 1000.0
G = 9.81


def _nonneg(name, value):
    v = float(value)
    if not (math.isfinite(v) and v >= 0):
        raise ValueError(f"{name} must be a finite number >= 0 (got {value!r})")
    return v


def _positive(name, value):
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a finite number > 0 (got {value!r})")
    return v


def tanimoto_profile(z, a_i, rho=RHO, g=G):
    """Excess pressure over still-water hydrostatic (Pa) on a vertical wall, Tanimoto et al. (1984).

    z: height above the still-water level (SWL); a_i: incident amplitude above SWL (reflection not
    included). p1 = 2.2 rho g a_i uniform for z <= 0, falling linearly to 0 at the run-up 3 a_i, 0 above.
    """
    a_i = _nonneg("a_i", a_i)
    z = np.asarray(z, float)
    p1 = 2.2 * rho * g * a_i
    if a_i == 0:
        return np.zeros_like(z)
    # clip: 1 below SWL, 0 above the run-up, linear between
    return p1 * np.clip(1.0 - z / tanimoto_runup(a_i), 0.0, 1.0)


def tanimoto_runup(a_i):
    """Height above SWL where the Tanimoto pressure reaches 0: eta* = 3 a_i."""
    return 3.0 * _nonneg("a_i", a_i)


def tanimoto_force(a_i, h, rho=RHO, g=G):
    """Tanimoto force per metre of wall (N/m) standing in still-water depth h: the profile integrated
    from the bed (z = -h) to the run-up, 2.2 rho g a_i (h + 1.5 a_i)."""
    a_i, h = _nonneg("a_i", a_i), _nonneg("h", h)
    return 2.2 * rho * g * a_i * (h + 1.5 * a_i)


def tanimoto_moment(a_i, h, rho=RHO, g=G):
    """Overturning moment per metre (N m/m) of the Tanimoto profile about the bed at the wall (z = -h):
    p1 h^2 / 2 under the still water plus p1 1.5 a_i (a_i + h) from the taper to the run-up."""
    a_i, h = _nonneg("a_i", a_i), _nonneg("h", h)
    return 2.2 * rho * g * a_i * (0.5 * h * h + 1.5 * a_i * (a_i + h))


def asakura_profile(z, h, rho=RHO, g=G):
    """Asakura et al. (2000) tsunami pressure on a structure on land (Pa): p = rho g (3h - z) for
    0 <= z <= 3h, 0 above; z height above ground, h the inundation depth (without the structure).
    Below ground (z < 0) the formula does not apply and 0 is returned."""
    h = _nonneg("h", h)
    z = np.asarray(z, float)
    return np.where((z >= 0) & (z <= 3 * h), rho * g * (3 * h - z), 0.0)


def asakura_force(h, rho=RHO, g=G):
    """Asakura force per metre of wall (N/m): the profile integrated over 0..3h, 4.5 rho g h^2."""
    h = _nonneg("h", h)
    return 4.5 * rho * g * h * h


def asakura_moment(h, rho=RHO, g=G):
    """Overturning moment per metre (N m/m) of the Asakura profile about the ground: 4.5 rho g h^3."""
    h = _nonneg("h", h)
    return 4.5 * rho * g * h ** 3


def long_wave_celerity(h, a, g=G):
    """Celerity sqrt(g (h + a)) of a long wave of amplitude a in depth h (m/s)."""
    h = _nonneg("h", h)
    d = h + float(a)
    if not (math.isfinite(d) and d >= 0):
        raise ValueError(f"h + a must be a finite number >= 0 (got h = {h!r}, a = {a!r})")
    return math.sqrt(g * d)


def incident_amplitude(t, eta, impact, distance, h, g=G):
    """a_I of a gauge `distance` m from the wall: its highest elevation before the wall's reflection
    can be back, at impact + distance / sqrt(g (h + a)); the whole record's if there is no impact."""
    a = max(float(np.nanmax(eta)), 0.0)
    if impact is not None:
        back = impact + (distance or 0.0) / long_wave_celerity(h, a, g)
        a = max(float(np.nanmax(eta[t <= back])), 0.0)
    return a


def simple_wave_crest(h, stroke, period, g=G):
    """Crest height above SWL (m) of the shallow-water simple wave pushed by a piston moving
    X(t) = (S/2)(1 - cos 2 pi t/T): on the forward Riemann invariant the water at the piston moves with
    it, u = 2 (c - c0), so the peak piston speed u_p = pi S / T gives sqrt(g (h + eta)) = sqrt(g h) + u_p/2.
    """
    h, s, T = _positive("h", h), _nonneg("stroke", stroke), _positive("period", period)
    c = math.sqrt(g * h) + 0.5 * math.pi * s / T
    return c * c / g - h


def wavenumber(h, period, g=G):
    """k (1/m) from the linear dispersion relation omega^2 = g k tanh(k h), by Newton iterations on
    y = kh: y tanh y = omega^2 h / g, started from Eckart's approximation (within 5% at any depth)."""
    h, T = _positive("h", h), _positive("period", period)
    x = (2 * math.pi / T) ** 2 * h / g
    y = x / math.sqrt(math.tanh(x))
    for _ in range(50):
        th = math.tanh(y)
        # f'(y) = tanh y + y sech^2 y written with tanh so a deep-water y cannot overflow cosh
        dy = (y * th - x) / (th + y * (1.0 - th * th))
        y -= dy
        if abs(dy) <= 1e-15 * y:
            return y / h
    raise ArithmeticError(f"dispersion relation did not converge (h = {h}, T = {T})")


def group_velocity(h, period, g=G):
    """c_g = (1/2)(1 + 2kh / sinh 2kh) omega / k (m/s), linear theory: the speed a wave train's
    front and energy travel at."""
    k = wavenumber(h, period, g)
    kh = k * float(h)
    return 0.5 * (1 + 2 * kh / math.sinh(2 * kh)) * (2 * math.pi / float(period)) / k


def biesel_piston(kh):
    """Piston transfer function H/S = 2 (cosh 2kh - 1) / (sinh 2kh + 2kh) (S the peak-to-peak stroke).

    Evaluated as 2 E2^2 / (-E4 + 4 kh e^{-2kh}), E_n = expm1(-n kh): the same ratio multiplied through by
    e^{-2kh}, which neither overflows in deep water (-> 2) nor cancels in shallow water (-> kh)."""
    y = _positive("kh", kh)
    e2, e4 = math.expm1(-2 * y), math.expm1(-4 * y)
    return 2 * e2 * e2 / (-e4 + 4 * y * math.exp(-2 * y))


def linear_piston_height(h, stroke, period, g=G):
    """Linear (Biesel) wave height H (m) of a piston of peak-to-peak stroke S and period T in depth h."""
    s = _nonneg("stroke", stroke)
    return s * biesel_piston(wavenumber(h, period, g) * float(h))


def hydrostatic(z, depth, rho=RHO, g=G):
    """Still-water pressure rho g (depth - z) (Pa) at height z above the bed for water of the given
    depth; 0 above the surface (z > depth)."""
    depth = _nonneg("depth", depth)
    z = np.asarray(z, float)
    return np.where(z <= depth, rho * g * (depth - z), 0.0)
