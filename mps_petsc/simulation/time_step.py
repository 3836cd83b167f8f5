"""The Simulation's time step: the Courant number, the viscous limit, the end, the probe sample
times, and the adaptive dt that lands on them (a part of Simulation, simulation/step.py)."""
import math

import numpy as np

from .errors import RunError

DT_FLOOR = 1e-3   # adaptive dt below this fraction of time.dt means a blow-up, not a flow to follow


class TimeStep:
    def courant(self, speed):
        return speed * self.dt / self.l0

    def viscous_limit(self):
        """Largest stable explicit viscous step, 0.125 l0^2 / nu (inf without viscosity)."""
        return 0.125 * self.l0**2 / self.nu if self.nu > 0 else np.inf

    def done(self, end):
        if self.adaptive:
            return self.t >= end - 1e-9 * self.dt_max
        return self.step_no >= math.ceil(end / self.dt_max - 1e-9)

    def due_sample(self):
        """Whether the probes read this step: one that ends on a sample time, or every step when the
        adaptive step does not land on them (the record is interpolated, measure/resample.py)."""
        if not self.adaptive:
            return self.step_no % self.case["output"]["probe_every"] == 0
        return self.sampled or not self.lands

    def _choose_dt(self, end):
        """Adaptive dt: keep the Courant number at the fastest speed (last step's, plus what gravity
        adds in one step) under courant_max and dt under the viscous limit, and split what is left
        to the next sample time (or the end) into equal steps, so records stay uniform. Without
        time.land_on_samples only the end is landed on: the last two steps before it share what is left."""
        mark = min((self.samples_done + 1) * self.sample_interval, end) if self.lands else end
        left = mark - self.t
        # the fastest particle may gain g dt in the step itself: (v + g dt) dt = C l0 (g dt_max in place
        # of g dt made a large time.dt alone shrink the first steps below the floor, still water too)
        v, cl = self.last_speed, self.courant_target * self.l0
        courant_dt = 2 * cl / (v + math.sqrt(v * v + 4 * self.g * cl)) if v > 0 or self.g > 0 else np.inf
        limit = min(self.dt_max, self.viscous_limit(), courant_dt)
        if limit < DT_FLOOR * self.dt_max:
            why = ("the explicit viscous limit 0.125 l0^2/nu: lower physics.nu" if self.viscous_limit() <= courant_dt
                   else f"fastest particle {v:.3g} m/s: the flow is blowing up, or time.dt is over "
                        f"{1 / DT_FLOOR:g} times the step it needs")
            raise RunError(f"step {self.step_no + 1}, t = {self.t:.5f} s: the adaptive time step would fall to "
                           f"{limit:.3g} s, below {DT_FLOOR:g} of time.dt = {self.dt_max:g} s ({why})")
        parts = max(1, math.ceil(left / limit - 1e-9))
        if parts > 2 and not self.lands:
            self.dt = limit
            return None
        self.dt = left / parts
        return mark if parts == 1 else None
