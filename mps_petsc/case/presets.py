"""Named numerics: `--preset fast|balanced|accurate` on run/check, or `preset = "..."` in [case].

A preset never touches the physics or the spacing (l0 is the case's accuracy choice: in the tradeoff
measurements the spacing moves the answer far more than any setting here). It holds
- `set`: case keys (section.key -> value), used only where the case file and --set say nothing;
- `options`: PETSc flags, each used only if the case's solver.options does not name it (flags on
  the command line beat both, as always);
- `dt_factor`: scales the case's time step unless --set time.dt is given. Above 1 it stops at
  time.courant_max at the scene's expected speed, and never goes below the case's own dt.
Order, strongest first: command-line PETSc flags and --set, the case file, the preset, the defaults.

What was measured (tradeoff rows, named as in tradeoff.md; hydrostatic error of the bottom pressure
against rho g h, dam-break front against Martin & Moyce and against the sweep's finest run; errors
do not depend on the machine's load, the times do):
- Courant number. Hydrostatic tank, l0 = 0.05 m: C = 0.025 / 0.05 / 0.1 gave +1.13 / +0.44 / +0.54 %;
  l0 = 0.02 m: -0.003 / +0.17 / +0.11 % (no trend: the step moves the still-water pressure by < 1 %).
  Dam break a/10, C = 0.08 / 0.16 / 0.32: mean front error 6.6 / 6.4 / 6.0 %; a/20: 9.95 / 10.1 / 9.7 %,
  and a/20 at C = 0.16 and 0.32 stays within 0.66 % of a/20 at C = 0.08 (mean |dZ|/Z, T <= 3), while
  a/10 is 3.5 % from it: the spacing, not the step, sets the answer.
- -ksp_rtol. 1e-4, 1e-6 and 1e-10 gave the errors of 1e-8 to the digits shown on both scenes (a/10,
  l0 = 0.05 m), with 3.0, 4.0 and 6.0 CG iterations per step against 5.1 (BoomerAMG, warm start).
- The radii: re = 3.1 l0 for both moved the dam-break front error from 6.4 to 8.5 % and the hydrostatic
  error from +0.44 to -1.11 %; 2.1 l0 for the density gave -0.95 % on the coarse tank but is unstable
  in still water at the seed's spacing (README). All presets keep 4.0 l0.
- Flume (1/30, T = 10 s) at l0 = 0.2 m, C = 0.16: rtol 1e-5 left the bottom standing pressure at
  3.38 -> 3.39 kPa but moved the impulsive peak from 2.47 to 3.86 kPa (l0 = 0.1 m: 3.76 kPa). A coarse
  run's impulsive peak follows any perturbation; the full sweep's flume rows at l0 = 0.1 m are the
  ones to check fast's rtol against.
- Preconditioner: GAMG took 8.5 iterations against BoomerAMG's 5.1 with the same errors; Jacobi 23 (it
  grows with the lattice). All presets keep BoomerAMG.
- Preconditioner reuse (solver.pc_reuse 10, rebuilt at every halo build and once a solve takes 1.5x
  the iterations of the first with it): the seed case from rest on 2 ranks took 0.56 of the step time
  with 0.17 AMG setups a step and 10.0 CG iterations against 8.5; the answer moves within the solver
  tolerance, so a re-decomposed run agrees to rtol, not bit for bit, and a checkpoint (which rebuilds
  the preconditioner) or a restart at the end of a segment moves the run at rtol (the defaults keep 1).
  With it, balanced on the hydrostatic tank read -2.75 % against -2.95 % (6.1 -> 4.6 ms a step, 0.12
  setups a step) and fast on the a/20 dam break the same front (-6.6 %, 11.3 %; 4.5 -> 3.9 ms).
So:
- fast and balanced reuse the preconditioner as above;
- fast: twice the step (stopping at time.courant_max at the expected speed: 0.2 by default, where the
  1/30 flume at l0 = 0.05 m with a fixed step stopped at Courant 0.25, README; 0.5 in the flume cases,
  whose adaptive step then holds it) and rtol 1e-5: half the steps and ~40 % fewer iterations, errors within the
  spread above (rows C=0.1, C=0.32, "2C rtol 1e-5").
- balanced: the defaults with rtol 1e-6: ~20 % fewer iterations, the same errors (rows rtol=1e-06).
- accurate: half the step and rtol 1e-10 (rows "C/2 rtol 1e-10"): an answer that does not depend on the
  numerics, for twice the steps. At these spacings it moved the errors less than the spacing does and
  not always down: it checks a result, a finer l0 improves it.
"""
import shlex

from ..scene.build import make_scene

PRESETS = {
    "fast": {"dt_factor": 2.0, "options": "-ksp_rtol 1e-5", "set": {"solver.pc_reuse": 10}},
    "balanced": {"dt_factor": 1.0, "options": "-ksp_rtol 1e-6", "set": {"solver.pc_reuse": 10}},
    "accurate": {"dt_factor": 0.5, "options": "-ksp_rtol 1e-10", "set": {}},
}
NONE = "none"


def names():
    return (NONE, *PRESETS)


def describe(name):
    """One line for `mps-flume check`."""
    p = PRESETS.get(name)
    if p is None:
        return NONE
    parts = [f"dt x {p['dt_factor']:g}" + (" (up to time.courant_max)" if p["dt_factor"] > 1 else "")]
    parts += [p["options"]] if p["options"] else []
    parts += [f"{k} = {v!r}" for k, v in p["set"].items()]
    return f"{name}: " + ", ".join(parts)


def flag_values(words):
    """[(-flag, value or None)] of PETSc option words (a negative number is a value, not a flag);
    ValueError naming the first word that is not a -flag. Shared with solver.ppe.apply_case_options."""
    out, k = [], 0
    while k < len(words):
        w = words[k]
        if not w.startswith("-") or len(w) < 2:
            raise ValueError(f"expected a -flag, got {w!r}")
        value = None
        if k + 1 < len(words) and not _is_flag(words[k + 1]):
            value = words[k + 1]
            k += 1
        out.append((w, value))
        k += 1
    return out


def _flags(text):
    """{-flag: value or None} of an options string; None when it does not parse (ppe reports it)."""
    try:
        return dict(flag_values(shlex.split(text)))
    except ValueError:
        return None


def _is_flag(word):
    if not word.startswith("-") or len(word) < 2:
        return False
    try:
        float(word)
        return False   # a negative number is a value
    except ValueError:
        return True


def _name(raw):
    case = raw.get("case")
    name = case.get("preset", NONE) if isinstance(case, dict) else NONE
    return name if isinstance(name, str) and name in PRESETS else None


def fill(raw):
    """Before validation: the preset's keys and flags where the raw case (file + --set) has none.
    An unknown preset is left to the schema's message."""
    name = _name(raw)
    if name is None:
        return
    p = PRESETS[name]
    for dotted, value in p["set"].items():
        section, key = dotted.split(".")
        target = raw.setdefault(section, {})
        if isinstance(target, dict):
            target.setdefault(key, value)
    solver = raw.setdefault("solver", {})
    if p["options"] and isinstance(solver, dict):
        own = solver.get("options", "")
        have = _flags(own) if isinstance(own, str) else None
        if have is not None:
            extra = [f"{f} {v}" if v is not None else f for f, v in _flags(p["options"]).items() if f not in have]
            solver["options"] = " ".join(extra + ([own] if own else []))


def scale_dt(case, explicit):
    """After validation (the scene's expected speed needs a whole case): the preset's time step.
    `explicit`: the (section, key) pairs given by --set."""
    p = PRESETS.get(case["case"]["preset"])
    if p is None or ("time", "dt") in explicit or p["dt_factor"] == 1.0:
        return
    dt, f = case["time"]["dt"], p["dt_factor"]
    if f > 1:
        # a hair under the limit, so the Courant check (a strict >) stays quiet after rounding
        cap = (1 - 1e-6) * case["time"]["courant_max"] * case["particles"]["l0"] / make_scene(case).expected_speed
        case["time"]["dt"] = max(dt, min(dt * f, cap))
    else:
        case["time"]["dt"] = dt * f
