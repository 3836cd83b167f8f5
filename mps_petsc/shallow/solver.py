"""The 1D nonlinear shallow-water equations by a Godunov-type finite-volume scheme on a moving mesh.

    h_t + (h u)_x = 0,    (h u)_t + (h u^2 + g h^2 / 2)_x = -g h b_x

- Fluxes: HLL (Harten, Lax & van Leer 1983) with Toro's wave-speed estimates, the dry-bed ones
  (u -+ 2 c) beside a dry cell (Toro 2001, *Shock-Capturing Methods for Free-Surface Shallow Flows*).
- Bed: the hydrostatic reconstruction of Audusse, Bouchut, Bristeau, Klein & Perthame (2004): at an
  edge both depths are cut to the higher bed, h* = max(0, h + b - max(b_L, b_R)), and the pressure
  left out is put back in the cell, so still water over any bed (shoreline included) stays still to
  rounding, and no depth turns negative under CFL <= 1/2: the wet-dry shoreline needs nothing else.
- Second order (optional, the default): MUSCL with minmod slopes of depth h, surface h + b and
  velocity u (Audusse et al.'s choice: the bed at a face is surface minus depth), first order in the
  two end cells and in dry cells; Heun's SSP-RK2 in time.
- Ends: two reflecting walls, the left one moving (a piston) and the right one still. Each wall edge
  takes the exact solution of the Riemann problem between the cell and its mirror image in the
  wall's frame (Toro 2001): no mass crosses, and the momentum flux is the pressure g h*^2 / 2 of
  the wall depth h*, from the rarefaction sqrt(g h*) = c + v/2 (v < 0) or the shock relation (v > 0),
  v the water's speed towards the wall. Positive however fast the wall withdraws.
- Moving mesh (arbitrary Lagrangian-Eulerian): cell edges may move (the edges nearest the piston
  follow it); an edge moving at w carries the flux F(U) - w U, HLL taken with the speeds s - w. The
  mesh velocity is the edges' displacement over the step divided by dt, the same in both RK stages,
  so the cell widths the scheme implies are the new edges' exactly (the geometric conservation law):
  a uniform state stays uniform and the volume is conserved to rounding. The bed of a cell does not
  change when it moves: moving cells must lie on a flat bed (flume.py keeps them on the flat part).

State: depth h and discharge q = h u per cell (flat arrays); the kernels are numba njit loops.
"""
import math

import numpy as np
from numba import njit

CFL = 0.45          # Audusse et al.'s positivity bound is 1/2 for the second-order scheme
H_DRY = 1e-6        # m: below this a cell has no velocity (its discharge is set to 0)


@njit(cache=True, inline="always")
def _minmod(a, b):
    if a * b <= 0.0:
        return 0.0
    return a if abs(a) < abs(b) else b


@njit(cache=True, inline="always")
def _velocity(h, q, h_dry):
    return q / h if h > h_dry else 0.0


@njit(cache=True)
def _faces(h, q, b, xe, h_dry, order, hl, hr, ul, ur, bl, br):
    """Depth, velocity and bed at the left (…l) and right (…r) face of every cell."""
    n = h.size
    for j in range(n):
        hj = h[j]
        uj = _velocity(hj, q[j], h_dry)
        sh = 0.0
        se = 0.0
        su = 0.0
        if order == 2 and 0 < j < n - 1 and hj > h_dry:
            dl = 0.5 * (xe[j + 1] - xe[j - 1])       # centre-to-centre distances (widths may differ)
            dr = 0.5 * (xe[j + 2] - xe[j])
            sh = _minmod((hj - h[j - 1]) / dl, (h[j + 1] - hj) / dr)
            se = _minmod((hj + b[j] - h[j - 1] - b[j - 1]) / dl, (h[j + 1] + b[j + 1] - hj - b[j]) / dr)
            su = _minmod((uj - _velocity(h[j - 1], q[j - 1], h_dry)) / dl,
                         (_velocity(h[j + 1], q[j + 1], h_dry) - uj) / dr)
        half = 0.5 * (xe[j + 1] - xe[j])
        hl[j] = hj - sh * half
        hr[j] = hj + sh * half
        bl[j] = hj + b[j] - se * half - hl[j]
        br[j] = hj + b[j] + se * half - hr[j]
        ul[j] = uj - su * half
        ur[j] = uj + su * half


@njit(cache=True, inline="always")
def _hll(hl, ul, hr, ur, w, g):
    """HLL flux of F(U) - w U across an edge moving at w: (mass, momentum)."""
    if hl <= 0.0 and hr <= 0.0:
        return 0.0, 0.0
    cl = math.sqrt(g * hl)
    cr = math.sqrt(g * hr)
    if hl <= 0.0:
        sl, sr = ur - 2.0 * cr, ur + cr
    elif hr <= 0.0:
        sl, sr = ul - cl, ul + 2.0 * cl
    else:
        sl, sr = min(ul - cl, ur - cr), max(ul + cl, ur + cr)
    sl -= w
    sr -= w
    fl0 = hl * (ul - w)
    fl1 = hl * ul * (ul - w) + 0.5 * g * hl * hl
    fr0 = hr * (ur - w)
    fr1 = hr * ur * (ur - w) + 0.5 * g * hr * hr
    if sl >= 0.0:
        return fl0, fl1
    if sr <= 0.0:
        return fr0, fr1
    inv = 1.0 / (sr - sl)
    return ((sr * fl0 - sl * fr0 + sl * sr * (hr - hl)) * inv,
            (sr * fl1 - sl * fr1 + sl * sr * (hr * ur - hl * ul)) * inv)


@njit(cache=True)
def wall_depth(h, v, g):
    """Depth at a wall of water of depth h arriving at speed v (relative to the wall; v < 0 leaving):
    the exact Riemann solution between the state and its mirror image (u* = the wall's speed)."""
    if h <= 0.0:
        return 0.0
    c = math.sqrt(g * h)
    if v <= 0.0:                                   # rarefaction; dry at the wall if v <= -2c
        s = max(c + 0.5 * v, 0.0)
        return s * s / g
    # shock: (h* - h) sqrt(g (h* + h) / (2 h* h)) = v, by Newton from the rarefaction's guess
    x = (c + 0.5 * v) ** 2 / g
    for _ in range(50):
        r = math.sqrt(0.5 * g * (x + h) / (x * h))
        f = (x - h) * r - v
        df = r - (x - h) * g / (4.0 * r * x * x)
        step = f / df
        x = max(x - step, 0.5 * (x + h))           # stay on the shock branch (x > h)
        if abs(step) <= 1e-13 * x:
            break
    return x


@njit(cache=True)
def _rates(h, q, b, xe, w, g, h_dry, order, dm, dp):
    """d/dt of each cell's mass and momentum (width times h, width times q)."""
    n = h.size
    hl = np.empty(n)
    hr = np.empty(n)
    ul = np.empty(n)
    ur = np.empty(n)
    bl = np.empty(n)
    br = np.empty(n)
    _faces(h, q, b, xe, h_dry, order, hl, hr, ul, ur, bl, br)
    for j in range(n):
        dm[j] = 0.0
        # Audusse et al.'s centred bed term inside the cell (zero at first order: bl = br)
        dp[j] = -0.5 * g * (hl[j] + hr[j]) * (br[j] - bl[j])
    for i in range(1, n):                          # edge i: between cells i-1 and i
        hL, uL, bL = hr[i - 1], ur[i - 1], br[i - 1]
        hR, uR, bR = hl[i], ul[i], bl[i]
        bs = max(bL, bR)
        hsL = max(0.0, hL + bL - bs)
        hsR = max(0.0, hR + bR - bs)
        f0, f1 = _hll(hsL, uL, hsR, uR, w[i], g)
        dm[i - 1] -= f0
        dm[i] += f0
        dp[i - 1] -= f1 + 0.5 * g * (hL * hL - hsL * hsL)
        dp[i] += f1 + 0.5 * g * (hR * hR - hsR * hsR)
    # the walls: no mass through them, the momentum flux is the wall pressure
    hw = wall_depth(hl[0], w[0] - ul[0], g)
    dp[0] += 0.5 * g * hw * hw
    hw = wall_depth(hr[n - 1], ur[n - 1] - w[n], g)
    dp[n - 1] -= 0.5 * g * hw * hw


@njit(cache=True)
def _settle(m, p, width, h_dry, h, q):
    """Depth and discharge from mass and momentum; nearly dry cells lose their velocity."""
    for j in range(h.size):
        hj = max(m[j] / width[j], 0.0)             # HR keeps h >= 0; max() only meets rounding
        h[j] = hj
        q[j] = p[j] / width[j] if hj > h_dry else 0.0


@njit(cache=True)
def ssp_rk2(h, q, b, xe0, xe1, dt, g, h_dry, order):
    """One step of Heun's SSP-RK2 from the mesh xe0 to xe1 (edges), in place."""
    n = h.size
    w = (xe1 - xe0) / dt
    width0 = xe0[1:] - xe0[:-1]
    width1 = xe1[1:] - xe1[:-1]
    m0 = width0 * h
    p0 = width0 * q
    dm = np.empty(n)
    dp = np.empty(n)
    _rates(h, q, b, xe0, w, g, h_dry, order, dm, dp)
    m = m0 + dt * dm
    p = p0 + dt * dp
    _settle(m, p, width1, h_dry, h, q)
    _rates(h, q, b, xe1, w, g, h_dry, order, dm, dp)
    m = 0.5 * (m0 + m + dt * dm)
    p = 0.5 * (p0 + p + dt * dp)
    _settle(m, p, width1, h_dry, h, q)


@njit(cache=True)
def max_speed(h, q, g, h_dry):
    """The fastest signal, max |u| + sqrt(g h), over the cells."""
    s = 0.0
    for j in range(h.size):
        if h[j] > h_dry:
            s = max(s, abs(q[j] / h[j]) + math.sqrt(g * h[j]))
    return s


@njit(cache=True)
def stage_at(h, b, xe, x):
    """Water surface h + b at the points x, linear between cell centres (the end cell's value
    beyond the first or last centre)."""
    n = h.size
    out = np.empty(x.size)
    for k in range(x.size):
        xk = x[k]
        j = np.searchsorted(xe, xk) - 1            # the cell holding xk
        j = min(max(j, 0), n - 1)
        xc = 0.5 * (xe[j] + xe[j + 1])
        i = j - 1 if xk < xc else j                # interpolate between centres i and i + 1
        if i < 0 or i >= n - 1:
            out[k] = h[j] + b[j]
            continue
        x0 = 0.5 * (xe[i] + xe[i + 1])
        x1 = 0.5 * (xe[i + 1] + xe[i + 2])
        s = (xk - x0) / (x1 - x0)
        out[k] = (1.0 - s) * (h[i] + b[i]) + s * (h[i + 1] + b[i + 1])
    return out


class ShallowWater:
    """The state on a mesh of cells (edges xe, n + 1 of them): depth h, discharge q, bed b (cell centres).

    advance(dt, new_edges) takes one step, the mesh moving to new_edges (default: it stays); the
    left wall moves with the first edge."""

    def __init__(self, edges, bed, depth, discharge=None, g=9.81, order=2, cfl=CFL, h_dry=H_DRY):
        self.xe = np.array(edges, float)
        n = self.xe.size - 1
        if n < 3 or np.any(np.diff(self.xe) <= 0):
            raise ValueError("the mesh needs at least 3 cells and increasing edges")
        self.b = np.array(bed, float)
        self.h = np.array(depth, float)
        self.q = np.zeros(n) if discharge is None else np.array(discharge, float)
        if not (self.b.shape == self.h.shape == self.q.shape == (n,)) or np.any(self.h < 0):
            raise ValueError("bed, depth and discharge need one value per cell, depths >= 0")
        if order not in (1, 2):
            raise ValueError("order must be 1 or 2")
        self.g, self.order, self.cfl, self.h_dry = float(g), order, float(cfl), float(h_dry)
        self.t = 0.0
        self.steps = 0

    @property
    def centres(self):
        return 0.5 * (self.xe[1:] + self.xe[:-1])

    @property
    def widths(self):
        return np.diff(self.xe)

    @property
    def velocity(self):
        return np.where(self.h > self.h_dry, self.q / np.maximum(self.h, self.h_dry), 0.0)

    def volume(self):
        return float(np.dot(self.widths, self.h))

    def stable_dt(self, mesh_speed=0.0):
        """The CFL step for the current state; mesh_speed: the fastest edge (adds to the signals)."""
        s = max_speed(self.h, self.q, self.g, self.h_dry) + abs(mesh_speed)
        return self.cfl * float(np.min(self.widths)) / s if s > 0 else math.inf

    def advance(self, dt, new_edges=None):
        xe1 = self.xe if new_edges is None else np.asarray(new_edges, float)
        ssp_rk2(self.h, self.q, self.b, self.xe, xe1, float(dt), self.g, self.h_dry, self.order)
        self.xe = xe1
        self.t += dt
        self.steps += 1

    def run(self, t_end):
        """Advance on the fixed mesh to t_end with CFL steps."""
        while self.t < t_end * (1 - 1e-14):
            self.advance(min(self.stable_dt(), t_end - self.t))

    def stage_at(self, x):
        return stage_at(self.h, self.b, self.xe, np.asarray(x, float))

    def wall_depth(self):
        """Depth at the right wall's face (the wall Riemann problem of the last cell)."""
        v = _velocity(self.h[-1], self.q[-1], self.h_dry)
        return float(wall_depth(self.h[-1], v, self.g))
