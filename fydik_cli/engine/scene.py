"""The arrays the kernels run on (structure of arrays). Built by compile.py only.

An absent element kind is a zero-length array: one compiled kernel serves every scene.
"""

from collections import namedtuple

import numpy as np

SCENE_FIELDS = (
    # points (n)
    "mass",
    "inverse_mass",
    "constant_fx",
    "constant_fy",
    # points with a non-zero constant force (gravity, constant loads) and that force
    "forced_point",
    "forced_fx",
    "forced_fy",
    # whether the dissipated energy is integrated (only when energies are written)
    "track_energy",
    # time-dependent loads (n_loads)
    "load_point",
    "load_fx",
    "load_fy",
    "load_tf",
    # time functions (n_tf) and their pool
    "tf_kind",
    "tf_start",
    "tf_pool",
    # damping: linear (c2 = c3 = 0) as c·m per point (n; 0 where none; size 0 when no point
    # has it), applied in the pass that computes accelerations; the others listed
    "linear_damp_cm",
    "damp_point",
    "damp_c",
    "damp_c2",
    "damp_c3",
    "damp_per_component",
    # prescribed state variables (n_prescribed): axis 0 = x, 1 = y; velocity 0 = position prescribed
    "presc_point",
    "presc_axis",
    "presc_velocity",
    "presc_tf",
    "presc_base",
    # springs (n_springs); laws of springs and rotational springs share law_pool
    "spring_i",
    "spring_j",
    "spring_rest",
    "spring_law",
    "spring_start",
    "law_pool",
    # (DEGENERATE_FRACTION x the shortest rest length)^2, a float: a spring carrying a force
    # whose squared length is not above it is degenerate (codes.py)
    "degenerate_length2",
    # the hot loops: linear springs as contiguous copies (their index in `linear_spring`),
    # the others by index
    "linear_spring",
    "linear_spring_i",
    "linear_spring_j",
    "linear_spring_k",
    "linear_spring_rest",
    "nonlinear_spring",
    # rotational springs (n_rot): points i, j (centre), k; the two springs (for reference);
    # rotation phi = angle(j->k) - angle(i->j), accumulated; dphi = phi - rest
    "rot_i",
    "rot_j",
    "rot_k",
    "rot_spring1",
    "rot_spring2",
    "rot_rest",
    "rot_law",
    "rot_start",
    # linear rotational springs (index, stiffness) and the others (index)
    "linear_rot",
    "linear_rot_i",
    "linear_rot_j",
    "linear_rot_k_point",
    "linear_rot_k",
    "linear_rot_rest",
    "nonlinear_rot",
    # workspace of the linear rotational springs' passes (3, n_linear_rot)
    "rot_scratch",
    # elements with history-dependent laws (engine/history.py), few fields on purpose (each
    # field of the scene costs compile time in every kernel): hist_* (2, n) = [the spring or
    # rotational spring of history element q; the live (unbroken) elements first],
    # *_history (n, 2, 4) = [committed, trial] slots; hist_counts = [live springs, live
    # rotational springs, events recorded]; events (capacity, 4) = [time, kind, element
    # type, element], drained by the runner after each block
    "hist_spring",
    "hist_rot",
    "spring_history",
    "rot_history",
    "hist_counts",
    "events",
    # pressure loads (engine/pressure.py; size 0 when none): pressure_point (2, m) = the points
    # i, j of each loaded spring, pressure_p its p (signed by the side), pressure_tf its time
    # function (-1: constant); gas cells (n_cells): gas_point = their points in order round each
    # cell, cell c's from gas_start[c] to gas_start[c + 1], gas_param (n_cells, 4) = p0, A0,
    # gamma, sense (±1: the sign that makes the shoelace area of the points positive); fluid:
    # fluid_point (2, n_wetted) = points i, j of each wetted spring, fluid_param (n_wetted, 2) =
    # rho g (signed by the side), level
    "pressure_point",
    "pressure_p",
    "pressure_tf",
    "gas_point",
    "gas_start",
    "gas_param",
    "fluid_point",
    "fluid_param",
    # contact (engine/contact.py; every array of size 0 without contact): radii (n), law,
    # the neighbour list and its counters, the positions it was built at, the build's
    # workspace, the elements joining points, the walls
    "contact_radius",
    "contact_law",
    "contact_pairs",
    "contact_counts",
    "contact_reference",
    "contact_cells",
    "contact_bonds",
    "walls",
    # workspace of the parallel engine: one force buffer per thread (shape (1, 0) when serial)
    "buffer_x",
    "buffer_y",
)

Scene = namedtuple("Scene", SCENE_FIELDS)

STATE_FIELDS = ("hist_spring", "hist_rot", "spring_history", "rot_history", "hist_counts")
"""Scene arrays the kernels write: per-element history (committed once per accepted step).
A checkpoint saves them with the state. The kernels also write workspace that carries
nothing from one evaluation to the next (rot_scratch, buffer_x, buffer_y), the event
buffer (drained by the runner) and the contact neighbour list (contact_pairs,
contact_counts, contact_reference, contact_cells: rebuilt between steps from the state; a
resumed run builds it anew, and the forces do not depend on when it was built);
everything else in a Scene is read-only. (So two
evaluations must not run on one Scene at the same time.)"""

FRAME_FIELDS = (
    # (capacity,): the time of each frame
    "time",
    # (capacity, width) each: what `rhs.measure` records of a state, side by side in a field;
    # a width of 0 records nothing (an unrequested output). The layout of each field is
    # fydik_cli/variables.py's table: state = x, y, vx, vy of the points (4n); history =
    # spring damage, plastic and accumulated plastic elongation, rotational damage, plastic
    # and accumulated plastic rotation (3 ns + 3 nr); energy = the ENERGIES of codes.py (6)
    "state",
    "spring_force",
    "spring_elongation",
    "moment",
    "rotation",
    "history",
    "energy",
    # reaction = the supports' forces: x of every point, then y (2n)
    "reaction",
    # static = Newton iterations, negative tangent eigenvalues and load factor of a static step (3), written
    # by fydik_cli/loops.StaticLoop (the compiled loops never touch it)
    "static",
    # contact = the number of contacts that overlap (1; engine/contact.py)
    "contact",
)

FrameRecord = namedtuple("FrameRecord", FRAME_FIELDS)
"""The frames a loop records, one value through every loop (as the Scene is): frame f of
field `name` is `getattr(record, name)[f]`. Allocated by fydik_cli/frames.py."""


def new_frames(capacity: int, **widths: int) -> FrameRecord:
    """A record of `capacity` frames of zeros, field `name` `widths[name]` wide (0 if not
    given: not recorded)."""
    unknown = set(widths) - set(FRAME_FIELDS[1:])
    if unknown:
        raise ValueError(f"no frame field {', '.join(sorted(unknown))}")
    return FrameRecord(np.zeros(capacity), *(np.zeros((capacity, widths.get(name, 0))) for name in FRAME_FIELDS[1:]))
