"""Checkpoints (DIR/checkpoint.h5): everything a run needs to continue (when they are written:
output/keeper.py; the stop on a signal: output/stopper.py).

Layout: /particles/<field> (every rank's owned particles, rank after rank, each in its own local
order), /counts (owned per rank), /edges (slab edges), /ksp_its (iterations of every step so far);
attributes t, step_no, dt, ranks, case (JSON), case_hash, sim and loop (JSON: the Simulation's
counters, the run loop's state). Rank 0 gathers with Gatherv and writes checkpoint.h5.tmp, fsyncs
it and renames it over checkpoint.h5, so a kill at any moment leaves the old or the new checkpoint.

Restart at the same rank count gives each rank its own particles in their stored order and the
same slab edges: the continued run repeats the uninterrupted one bit for bit. At another rank
count the particles are sorted by global id and handed out by Slabs' work-balancing rule.
"""
import contextlib
import hashlib
import json
import os
import time

import h5py
import numpy as np

from .atomic import fsync_path
from ..case.errors import Invalid
from ..case.load import complete
from .probes import probe_series
from ..particles import FIELDS, Particles

NAME = "checkpoint.h5"
FORMAT = 2  # 2: the particles' positions at the last halo build (bx, by)
# keys that may change between the segments of one run: they alter no result already computed (where
# to stop, how often to checkpoint, how often to rebuild the preconditioner: the answer within rtol;
# whether adaptive steps land on the sample times)
FREE_KEYS = (("time", "end"), ("output", "checkpoint_interval"), ("solver", "pc_reuse"),
             ("solver", "pc_rebuild_growth"), ("solver", "pc_radius"), ("time", "land_on_samples"))


def case_hash(case):
    """sha256 of the case without FREE_KEYS, canonical JSON (exact float repr)."""
    return hashlib.sha256(json.dumps(_comparable(case), sort_keys=True).encode()).hexdigest()


def _comparable(case):
    c = {s: dict(v) if isinstance(v, dict) else v for s, v in case.items()}
    for section, key in FREE_KEYS:
        c.get(section, {}).pop(key, None)
    return c


def _with_new_defaults(stored):
    """(case, keys): the stored case completed as a case file is (case/load.py `complete`: preset,
    scheme, defaults), and the dotted keys that added: keys the schema gained after the checkpoint was
    written. The run goes on with them from the restart, and says so: a new key's default is not always
    what the older code did (collision.min_separation's 0.5 l0 did not exist before it). (stored, [])
    when today's checks refuse the stored case."""
    raw = json.loads(json.dumps(stored))
    try:
        case = complete(raw)
    except Invalid:
        return stored, []
    keys = [f"{s}.{k}" for s, sec in case.items() if isinstance(sec, dict) for k in sec
            if k not in (stored.get(s) or {})]
    return case, keys


def _first_difference(a, b, where=""):
    """Dotted key of the first difference between two nested dicts, with both values."""
    for k in sorted(set(a) | set(b)):
        key = f"{where}.{k}" if where else k
        if k not in a or k not in b:
            return key, a.get(k, "(absent)"), b.get(k, "(absent)")
        if isinstance(a[k], dict) and isinstance(b[k], dict):
            found = _first_difference(a[k], b[k], key)
            if found:
                return found
        elif a[k] != b[k]:
            return key, a[k], b[k]
    return None


def read_header(out):
    """The checkpoint's attributes (no particle data): t, step_no, dt, ranks, case, case_hash, sim,
    loop. ValueError (one line) when there is none or it cannot be read. Rank 0 only."""
    path = os.path.join(out, NAME)
    if not os.path.isfile(path):
        raise ValueError(f"{out}: --restart: no {NAME} in it (not a run folder, or the run stopped "
                         "before its first checkpoint)")
    try:
        with h5py.File(path, "r") as f:
            a = f.attrs
            if a.get("format") != FORMAT:
                raise ValueError(f"{path}: --restart: checkpoint format {a.get('format')}, this program reads {FORMAT}")
            # every particle field, of one length: restore reads them on rank 0 inside collective calls
            g = f["particles"]
            missing = [k for k in FIELDS if k not in g]
            if missing:
                raise ValueError(f"{path}: --restart: the checkpoint has no particle field "
                                 f"{', '.join(missing)} (written by another version of mps_petsc?)")
            if len({g[k].shape for k in FIELDS}) != 1:
                raise ValueError(f"{path}: --restart: its particle fields differ in length")
            return {"t": float(a["t"]), "step_no": int(a["step_no"]), "dt": float(a["dt"]),
                    "ranks": int(a["ranks"]), "case": json.loads(a["case"]), "case_hash": str(a["case_hash"]),
                    "sim": json.loads(a["sim"]), "loop": json.loads(a["loop"])}
    except (OSError, KeyError) as e:
        raise ValueError(f"{path}: --restart: cannot read the checkpoint ({e})") from None


def check_restart(out, case, end):
    """(why not, header): a restart must continue the same case to a later end. Rank 0 only."""
    try:
        h = read_header(out)
    except ValueError as e:
        return str(e), None
    path = os.path.join(out, NAME)
    h["keys_new_since"] = []
    if h["case_hash"] != case_hash(case):
        stored, h["keys_new_since"] = _with_new_defaults(h["case"])
        if case_hash(stored) != case_hash(case):
            key, was, now = _first_difference(_comparable(stored), _comparable(case)) or ("?", "?", "?")
            return (f"{path}: --restart: the checkpoint belongs to another case ({key} = {was!r} there, "
                    f"{now!r} here)"), None
    if h["t"] >= end - 1e-9 * h["dt"]:
        return (f"{path}: --end-time: the checkpoint is at t = {h['t']:.6g} s, not before the end time "
                f"{end:g} s (give a later --end-time)"), None
    return _outputs_hold(out, h), h


def _outputs_hold(out, h):
    """Why not, if probes.h5 lacks samples the checkpoint counts on, or particles.h5 is unreadable."""
    probes = os.path.join(out, "probes.h5")
    try:
        with h5py.File(probes, "r") as f:  # as ProbeWriter will keep them: the common length, t <= t
            n = probe_series(f)[1]
            kept = int(np.searchsorted(f["time"][:n], h["t"], side="right"))
        with h5py.File(os.path.join(out, "particles.h5"), "r") as f:
            f["snapshots"]
    except (OSError, KeyError) as e:
        return f"{out}: --restart: cannot read its outputs ({e})"
    if kept < h["loop"]["probe_samples"]:
        return (f"{probes}: --restart: {kept} samples up to t = {h['t']:.6g} s, the checkpoint counts on "
                f"{h['loop']['probe_samples']}")
    return None


# ---------------------------------------------------------------- write and restore
def write(out, sim, loop):
    """Collective: every rank's owned particles and the run's state into out/checkpoint.h5.
    Returns (seconds, bytes) on rank 0; raises OSError (with where) on every rank if it failed."""
    t0 = time.perf_counter()
    comm, rank = sim.comm, sim.rank
    fields, counts = sim.gather_owned(FIELDS)  # in each rank's order: a restart on as many ranks keeps it
    collision = sim.collision_sums()  # per rank in the run: the checkpoint keeps the ranks' total
    returns = sim.wall_return_totals()
    opened = sim.close_pair_totals()
    spilled = sim.spill_totals()
    why, size = None, 0
    if rank == 0:
        path = os.path.join(out, NAME)
        tmp = path + ".tmp"
        try:
            with h5py.File(tmp, "w") as f:
                g = f.create_group("particles")
                for k, a in fields.items():
                    g.create_dataset(k, data=a)
                f["counts"] = counts
                f["edges"] = sim.slabs.edges
                f["ksp_its"] = np.asarray(sim.ksp_its, np.int64)
                f.attrs.update({"format": FORMAT, "t": sim.t, "step_no": sim.step_no, "dt": sim.dt,
                                "ranks": sim.size, "case": json.dumps(sim.case), "case_hash": case_hash(sim.case),
                                "sim": json.dumps(dict(_sim_state(sim), collision_dv=collision.tolist(),
                                                            wall_returns=returns.tolist(),
                                                            close_pairs=opened.tolist(),
                                                            spilled=spilled.tolist())),
                                "loop": json.dumps(loop)})
            fsync_path(tmp)
            os.replace(tmp, path)
            fsync_path(out)  # the rename itself on the disk
            size = os.path.getsize(path)
        except Exception as e:  # any failure: the other ranks wait for the word in bcast below
            why = f"{path}: cannot write the checkpoint ({getattr(e, 'strerror', None) or e})"
            with contextlib.suppress(OSError):
                os.remove(tmp)
    why = comm.bcast(why, root=0)
    if why:
        raise OSError(why)
    return time.perf_counter() - t0, size


def _sim_state(sim):
    return {"max_courant": sim.max_courant, "imbalance": sim.imbalance, "max_imbalance": sim.max_imbalance,
            "rebalances": sim.rebalances, "counts_at_start": sim.counts_at_start,
            # the adaptive time step's memory and the preconditioner's age
            "max_speed": sim.max_speed, "last_speed": sim.last_speed, "samples_done": sim.samples_done,
            "dt_min": sim.dt_min, "pc_setups": sim.solver.setups}


def restore(out, sim, header):
    """Collective: put the checkpoint's particles and counters into a freshly built Simulation.
    header is rank 0's read_header (None elsewhere). Returns the loop state on every rank."""
    comm, rank, size = sim.comm, sim.rank, sim.size
    h = comm.bcast({k: v for k, v in header.items() if k != "case"} if rank == 0 else None, root=0)
    same = h["ranks"] == size
    data = None
    if rank == 0:
        with h5py.File(os.path.join(out, NAME), "r") as f:
            data = {k: f["particles"][k][:] for k in FIELDS}
            counts, edges, its = f["counts"][:], f["edges"][:], f["ksp_its"][:]
        if not same:  # sorted by global id; the owners are chosen below, collectively
            order = np.argsort(data["gid"], kind="stable")
            data = {k: v[order] for k, v in data.items()}
    its = comm.bcast(its if rank == 0 else None, root=0)
    if same:
        edges = comm.bcast(edges if rank == 0 else None, root=0)
        sim.slabs.set_edges(edges)
    else:
        # rank 0 holds every particle: Slabs' allreduced histogram sees them all
        everyone = Particles(data if rank == 0 else {k: np.zeros(0, t) for k, t in FIELDS.items()})
        sim.slabs.set_edges(sim.slabs.balanced_edges(everyone, sim.l0))
        if rank == 0:
            owner = sim.slabs.owner(data["x"])
            order = np.argsort(owner, kind="stable")  # by owner, by global id within a rank
            data = {k: v[order] for k, v in data.items()}
            counts = np.bincount(owner, minlength=size)
    counts = comm.bcast(counts if rank == 0 else None, root=0)
    mine = {}
    for k, t in FIELDS.items():
        mine[k] = np.empty(int(counts[rank]), t)
        comm.Scatterv((data[k], counts) if rank == 0 else None, mine[k], root=0)
    sim.set_particles(Particles(mine), halo_as_built=same)
    sim.t, sim.step_no, sim.dt = h["t"], h["step_no"], h["dt"]
    sim.ksp_its = [int(i) for i in its]
    s = h["sim"]
    sim.max_courant, sim.rebalances = s["max_courant"], s["rebalances"]
    sim.max_speed, sim.last_speed, sim.samples_done = s["max_speed"], s["last_speed"], s["samples_done"]
    sim.dt_min, sim.solver.setups = s["dt_min"], s["pc_setups"]
    # the collision's velocity changes so far, summed over the ranks that ran them: on rank 0 only
    sim.collision_dv = np.array(s.get("collision_dv", [0.0] * 5) if rank == 0 else [0.0] * 5, float)
    sim.wall_return_sums = np.array(s.get("wall_returns", [0.0] * 3) if rank == 0 else [0.0] * 3, float)
    sim.close_pair_sums = np.array(s.get("close_pairs", [0.0] * 2) if rank == 0 else [0.0] * 2, float)
    sim.spill_sums = np.array(s.get("spilled", [0.0, -np.inf]) if rank == 0 else [0.0, -np.inf], float)
    # the fresh KSP builds its preconditioner at the first solve, as the run that wrote the checkpoint
    # did after it (output/keeper.py): a run with solver.pc_reuse > 1 goes on bit for bit too
    sim.viscous_current = True  # ax, ay are particle fields, stored with the rest
    if same:
        sim.imbalance, sim.max_imbalance, sim.counts_at_start = s["imbalance"], s["max_imbalance"], s["counts_at_start"]
    else:  # a new decomposition: its own balance and start counts
        sim.imbalance = sim.max_imbalance = sim._imbalance()
        sim.counts_at_start = sim.rank_counts()
    return h["loop"]
