"""What a case costs before any particle exists: particle counts from closed forms of the scene's
geometry, the memory of a run, its steps, and the most MPI ranks its slabs can use.

`check` and `run` print the estimate and refuse a case that cannot fit in the memory available;
`run` also refuses more ranks than the rule in max_ranks (one line, exit 2). Every count is a
float, so an absurd case (l0 = 1e-9) gives an absurd number, never a MemoryError.
"""
import math
import os

from .errors import CaseError

# Bytes, from the arrays the code allocates (see the sums in `memory`), calibrated on this machine:
BASELINE = 206e6        # one rank after imports, the numba cache and a 470-particle run (measured)
PARTICLE = 90           # x y u v p n gid ax ay bx by (8 B each) + kind, body
STEP_SCRATCH = 80       # per owned particle and step: solved wet col gx gy rhs guess rows counts ...
SEARCH_SCRATCH = 44     # per particle a search sees: cell-ordered x y, cell, order, count, ptr
CAP_SLACK = 1.25        # neighbour rows get room for the most any row has (plus an eighth), over the mean
LATTICE = 65            # per lattice point while the scene is classified (tracemalloc: 50-65 B)
GATHER = 150            # per particle on rank 0 at a snapshot: gathered fields, argsort, sorted copy
NNZ_ASSEMBLY = 12       # the PPE block PETSc takes without a copy (float64 + int32), room for every neighbour
# What the solve holds per PETSc nonzero (hypre's ParCSR copy and the BoomerAMG hierarchy): least
# squares over two measured runs (peak RSS, 1 rank, 20 steps): dam break at 21,660 particles,
# 257 MB (model -1.1 %), the 1/30 flume at 74,175 particles, 384 MB (model +0.2 %).
HYPRE_NNZ = 23.8
# l0 a particle may move before the ghosts and the cell order are rebuilt (the Simulation's halo)
REBUILD_DISTANCE = 1.0
MIN_HALOS_PER_SLAB = 2  # slab width, in halo widths, below which ranks hold more ghosts than particles


def neighbours_within(re):
    """Lattice points at 0 < r <= re (units of l0): the neighbours of an interior particle."""
    m = int(math.floor(re + 1e-9))
    r2 = re * re * (1 + 1e-12)
    return sum(1 for i in range(-m, m + 1) for j in range(-m, m + 1) if 0 < i * i + j * j <= r2)


def _round(v):
    return float(round(v)) if math.isfinite(v) else v


def _ceil(v):
    return float(math.ceil(v)) if math.isfinite(v) else v


def layers(case):
    """Wall + dummy layers, as LatticeScene._layers."""
    m, w = case["mps"], case["particles"]["wall_layers"]
    return math.ceil(max(w + m["re_density"], m["re_density"], m["re_laplacian"]) - 1e-9)


def counts(case):
    """Lattice and particle counts of the scene, from its geometry alone (floats).

    Tank and dam break: exact. Flume: fluid from the water's area over the beach, solid from
    `d` layers under the bed, the piston and the wall (the staircase's risers add d per row of
    rise, which the wall block's foot takes back): exact but for the staircase's rounding, up to
    half a fluid particle per wet beach column (5 in 255 on a 1/5 beach at l0 = 0.1 m)."""
    s, l0, w = case["scene"], case["particles"]["l0"], case["particles"]["wall_layers"]
    L = layers(case)
    nb = 0   # columns of the basin behind a flume's wall
    if s["kind"] in ("tank", "dam_break"):
        width, fw, fh = ((s["width"], s["width"], s["depth"]) if s["kind"] == "tank"
                         else (s["tank_width"], s["column_width"], s["column_height"]))
        nx, nwall = _round(width / l0), _ceil(s["wall_height"] / l0 - 1e-9)
        fluid = _round(fw / l0) * _round(fh / l0)
        rows = nwall + L

        def solid(d):
            return (nx + 2 * d) * (nwall + d) - nx * nwall
    else:
        nx = _round(s["length"] / l0)
        length = nx * l0
        foot = max((length - s["flat_length"]) / s["slope"], 0.0)
        n_piston = _ceil(s["piston_height"] / l0 - 1e-9)
        n_top = _ceil((foot + s["wall_height"]) / l0 - 1e-9)
        rows = _ceil(max(s["piston_height"], foot + s["wall_height"]) / l0 - 1e-9) + L
        beach = max(min(length - s["flat_length"], s["depth"] * s["slope"]), 0.0)
        area = s["depth"] * beach - beach * beach / (2 * s["slope"])
        fluid = min(_ceil(s["flat_length"] / l0 - 0.5), nx) * _ceil(s["depth"] / l0 - 0.5) + area / l0 / l0

        nb = _round(s.get("basin_length", 0.0) / l0)
        first = _ceil(foot / l0 - 0.5)   # the basin's lowest row of water
        rows = max(rows, n_top + 1 + L) if nb else rows   # a row above the crest (scene/build.py)

        def solid(d):
            # the basin: its band d deep round the basin's water, less what the flume's band already has
            # in the L columns of wall between (only where the two bands overlap: 2 d > L)
            depth = n_top - first
            basin = (nb + 2 * d) * (depth + d) - nb * depth - max(2 * d - L, 0) * (depth + d) if nb else 0
            # and the crest's top d rows in the middle columns, which neither side's band reaches
            basin += max(L - 2 * d, 0) * d if nb else 0
            return d * (nx + n_piston + n_top + 2 * d) + basin
    wall = solid(w)
    dummy = solid(L) - wall
    columns = nx + 2 * L + (nb + L if nb else 0)
    out = {"columns": columns, "rows": rows, "lattice": columns * rows, "fluid": fluid, "wall": wall,
           "dummy": dummy, "particles": fluid + wall + dummy}
    return {k: math.inf if math.isnan(v) else v for k, v in out.items()}   # inf - inf: still too many


def steps(case, end=None):
    end = case["time"]["end"] if end is None else end
    return _ceil(end / case["time"]["dt"] - 1e-9)


def halo_columns(case):
    """Halo width in lattice columns (Simulation's Slabs): the largest radius and REBUILD_DISTANCE
    each for owner and ghost, the most either has moved since the halo build at any search."""
    m = case["mps"]
    return max(m["re_density"], m["re_laplacian"]) + 2 * REBUILD_DISTANCE


def max_ranks(case):
    """Rule: every slab at least MIN_HALOS_PER_SLAB halo widths of lattice columns on average;
    narrower, a rank holds more ghosts than owned particles and adds halo traffic, not speed."""
    return max(1, int(min(counts(case)["columns"] / (MIN_HALOS_PER_SLAB * halo_columns(case)), 2**31)))


def memory(case, ranks=1):
    """Estimated peak resident bytes of one rank (rank 0, which also gathers snapshots), and the
    sum over ranks, with the terms that make it up. The largest of: the scene's classification at
    start-up, a step (neighbour lists and the PPE while assembling and solving), a snapshot."""
    c, m = counts(case), case["mps"]
    n, rows = c["particles"], c["fluid"] + c["wall"]
    k_l, k_max = neighbours_within(m["re_laplacian"]), neighbours_within(max(m["re_density"], m["re_laplacian"]))
    own = n / ranks
    # ghosts: the halo's columns on both sides of a slab, at the mean column population
    ghosts = 0.0 if ranks == 1 else min(n - own, 2 * halo_columns(case) * n / c["columns"])
    local, share = own + ghosts, 1.0 / ranks
    nnz = rows * (1 + k_l) * share
    parts = {
        # particle store, doubled while migration and the halo build the next one
        "particles": 2 * PARTICLE * local,
        "startup": LATTICE * c["lattice"],
        # one list at re_max: int32 rows of fixed room for every owned particle, a weight per pair
        "neighbours": 4 * CAP_SLACK * k_max * own + 8 * k_max * rows * share + SEARCH_SCRATCH * local,
        "step": STEP_SCRATCH * own + NNZ_ASSEMBLY * rows * (1 + k_max) * share,
        "hypre": HYPRE_NNZ * nnz,
        "snapshot": GATHER * n,
    }
    loop = parts["neighbours"] + parts["step"] + parts["hypre"]
    rank0 = BASELINE + parts["particles"] + max(parts["startup"], loop, parts["snapshot"] + parts["hypre"])
    other = BASELINE + parts["particles"] + max(parts["startup"], loop)
    return {"rank0": rank0, "other": other, "total": rank0 + (ranks - 1) * other, "parts": parts,
            "particles": n, "counts": c}


def available_memory():
    """Bytes this node can still give: MemAvailable (Linux), else the physical memory."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError):
        return math.inf


def human(b):
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if b >= size:
            return f"{b / size:.3g} {unit}"
    return f"{b / 1e3:.3g} kB"


def refuse_oversized(case, path, need, available, ranks_here=1):
    """CaseError when `need` bytes (those of this node's ranks) exceed `available`."""
    if not need <= available:       # NaN (an absurd case's inf * 0) is refused too
        n = counts(case)["particles"]
        on = f" for the {ranks_here} ranks on this node" if ranks_here > 1 else ""
        if math.isfinite(need):
            why = f"about {n:.3g} particles need an estimated {human(need)}{on}, more than the "
        else:
            why = "too many particles to count, more than the "
        raise CaseError(path, "particles.l0", why + f"{human(available)} available")


def refuse_ranks(case, path, ranks):
    limit = max_ranks(case)
    if ranks > limit:
        c = counts(case)
        raise CaseError(path, "mpi ranks",
                        f"{ranks} ranks for {c['columns']:.0f} lattice columns: slabs would be narrower than "
                        f"{MIN_HALOS_PER_SLAB} halo widths ({MIN_HALOS_PER_SLAB * halo_columns(case):g} columns); "
                        f"use at most {limit} (or a smaller particles.l0)")


def refusal(case, path, comm, node_sums):
    """Why this run cannot start (too many ranks, or more memory than some node has), or None.
    Collective: every rank gets the same answer; nothing is built. node_sums: parallel.comm's (this
    module starts no MPI: `check` imports it)."""
    size = comm.Get_size()
    try:
        refuse_ranks(case, path, size)
    except CaseError as e:
        return str(e)
    est = memory(case, size)
    node = node_sums(comm, est["rank0"] if comm.Get_rank() == 0 else est["other"])
    here = (node[0], available_memory(), node[1]) if node else None
    for need, available, ranks_here in filter(None, comm.allgather(here)):
        try:
            refuse_oversized(case, path, need, available, ranks_here)
        except CaseError as e:
            return str(e)
    return None


def describe(case, ranks=1):
    """What `check` and `run` print: the memory estimate, what is available, the rank limit."""
    est = memory(case, ranks)
    on = f" on {ranks} ranks (rank 0: {human(est['rank0'])})" if ranks > 1 else ""
    return (f"about {human(est['total'])}{on} for ~{est['particles']:.0f} particles, "
            f"{human(available_memory())} available; up to {max_ranks(case)} MPI ranks")


def check_fits(case, path):
    """`check`, one process: refuse what one rank could not hold."""
    refuse_oversized(case, path, memory(case)["total"], available_memory())
