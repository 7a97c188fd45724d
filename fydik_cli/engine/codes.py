"""Integer codes shared by the compiler and the kernels (laws, time functions, state layout).

Parameter pools: every law and time function stores its numbers in a flat float64 pool,
starting at its offset, in the order its model's `pool_values()` gives them
(scenario/laws.py, scenario/timefunctions.py):
  LINEAR            [k]
  ASYMMETRIC_LINEAR [k_tension, k_compression]
  POLYNOMIAL        [n, c0 … c(n-1)]
  TABLE             [n, extrapolate (0 linear, 1 constant), x0 … x(n-1), y0 … y(n-1)]
  TENSION_ONLY      [k, gap]
  COMPRESSION_ONLY  [k, gap]
  BRITTLE           [k, tension limit, compression limit]      (inf: unlimited)
  SOFTENING         [k, limit, shape (0 linear, 1 exponential), u_f (linear) or u_c (exponential), symmetric]
  PLASTIC           [k, yield force, hardening H]
  T_CONSTANT        [value]
  T_RAMP            [start, duration, amplitude]
  T_HARMONIC        [omega, amplitude, phase, offset]
  T_TABLE           [n, t0 … t(n-1), v0 … v(n-1)]
  T_EXPRESSION      [n, depth, (operation, operand) × n, workspace 3 × depth]
                    (a postfix program over t: fydik_cli/expressions.program; its
                    workspace is the stack of (f, f', f''), written as it runs: time
                    functions are evaluated serially, parallel.py included)
"""

LINEAR, ASYMMETRIC_LINEAR, POLYNOMIAL, TABLE, TENSION_ONLY, COMPRESSION_ONLY = 0, 1, 2, 3, 4, 5
# laws with history (engine/history.py): codes from HISTORY on
HISTORY = 10
BRITTLE, SOFTENING, PLASTIC = 10, 11, 12
N_SLOTS = 4  # history slots per element: [s0, s1, active, broken]
EXHAUSTED = 1e-6
"""Exponential softening never reaches zero: the element breaks when its envelope has
fallen to this fraction of its strength (engine/history.py)."""
T_CONSTANT, T_RAMP, T_HARMONIC, T_TABLE, T_EXPRESSION = 0, 1, 2, 3, 4
NO_TIME_FUNCTION = -1  # f(t) = 0: a fixed value

LAW_CODES = {
    "linear": LINEAR,
    "asymmetric_linear": ASYMMETRIC_LINEAR,
    "polynomial": POLYNOMIAL,
    "table": TABLE,
    "tension_only": TENSION_ONLY,
    "compression_only": COMPRESSION_ONLY,
    "brittle": BRITTLE,
    "softening": SOFTENING,
    "plastic": PLASTIC,
}
"""The code of each force law, by its model's `type` (the compiler's only table of laws)."""
TIME_FUNCTION_CODES = {
    "constant": T_CONSTANT,
    "ramp": T_RAMP,
    "harmonic": T_HARMONIC,
    "table": T_TABLE,
    "expression": T_EXPRESSION,
}
"""The code of each time function, by its model's `type`."""

# The operations of an expression's program, by index: a copy of fydik_cli/expressions.OPERATIONS
# on purpose (the engine imports nothing of the package); tests/test_time_expressions.py checks
# that the two lists are the same.
EXPRESSION_OPERATIONS = (
    "constant",
    "t",
    "add",
    "sub",
    "mul",
    "div",
    "pow",
    "neg",
    "sqrt",
    "sin",
    "cos",
    "tan",
    "asin",
    "acos",
    "atan",
    "atan2",
    "exp",
    "log",
    "abs",
    "min",
    "max",
)
(
    OP_CONSTANT,
    OP_T,
    OP_ADD,
    OP_SUB,
    OP_MUL,
    OP_DIV,
    OP_POW,
    OP_NEG,
    OP_SQRT,
    OP_SIN,
    OP_COS,
    OP_TAN,
    OP_ASIN,
    OP_ACOS,
    OP_ATAN,
    OP_ATAN2,
    OP_EXP,
    OP_LOG,
    OP_ABS,
    OP_MIN,
    OP_MAX,
) = range(len(EXPRESSION_OPERATIONS))

# The flat state: x[0:n], y[n:2n], vx[2n:3n], vy[3n:4n], then the energy integrals.
AUX_DISSIPATED, AUX_LOAD_WORK, AUX_SUPPORT_WORK = 0, 1, 2
N_AUX = 3

# Energies recorded per frame, in this order.
ENERGIES = (
    "kinetic_energy",
    "elastic_energy",
    "damping_dissipation",
    "load_work",
    "support_work",
    "material_dissipation",
)

# Kernel status codes.
OK, NON_FINITE, DEGENERATE_SPRING = 0, 1, 2
# DEGENERATE_SPRING: a spring shorter than DEGENERATE_FRACTION of the shortest rest length
# in the scene (exactly zero included) while it carries a force: its direction is lost in
# round-off (two points at 1e-17 m of each other) and a spring crushed to a millionth of
# a length has no physical meaning either; a slack cable (no force) may pass through any
# length but zero. One length for the scene, compared with the squared length before the
# square root (Scene.degenerate_length2), costs the linear spring loop nothing measurable;
# a fraction of each spring's own rest length cost it ~6 % (docs/limits.md).
DEGENERATE_FRACTION = 1e-6
# ENERGY_GROWTH: kinetic + elastic grew beyond what the initial state, loads and supports
# supplied (engine/guard.py); STEP_TOO_SMALL: the adaptive step fell below its floor.
ENERGY_GROWTH, STEP_TOO_SMALL = 3, 4
# EVENTS_FULL: not a failure: the block stopped early for the runner to drain the event buffer.
EVENTS_FULL = 5
# CONTACTS_FULL: more contact pairs within the neighbour list's reach than its capacity
# (engine/contact.py): discs overlapping far beyond what a contact law allows.
CONTACTS_FULL = 6
