"""The compiled system as machine code a C program calls: numba cfuncs over flat buffers.

The native FMU runs the very code ``phact simulate`` runs. The system's kernels
(``phact.system``: ``rhs``, ``post_step``, ``guards``, ``write_row``) and the RK4 stepping loop
(``phact.engine.rk4.stepping_loop``, with its event location) are wrapped in five numba
``cfunc`` entry points that take C pointers to the state, mode and parameter arrays and view
them as arrays (``carray``), so no Python object crosses. numba compiles each into an LLVM
module that holds, linked in, every kernel it reaches; the five are linked into one and
emitted as a position-independent object file by llvmlite, for the platform's generic CPU
(no instructions of this machine's that another's might lack).

The object needs only libm and, on the paths a kernel takes when it raises (none of phact's
do: they compute with ``error_model="numpy"`` and allocate nothing), a few symbols of
numba's runtime and of Python's C API: ``csource/numba_stand_ins.c`` defines them as
functions that raise an error flag the FMI layer turns into an error status. The C prototypes
are in ``csource/phact_kernels.h``.

numba keeps a cfunc's LLVM module in a private attribute (``_library._final_module``): the
numba versions this is known to work with are pinned in ``pyproject.toml`` and checked here,
and ``tests/system/test_fmu_native.py`` builds and runs the result.
"""

from __future__ import annotations

import importlib

import llvmlite.binding as llvm
import numba
import numpy as np
from numba import carray, cfunc, types

from phact.engine.rk4 import stepping_loop
from phact.errors import MissingDependencyError
from phact.system import SystemKernels

__all__ = ["ENTRY_POINTS", "NUMBA_VERSIONS", "kernel_object", "work_size"]

NUMBA_VERSIONS = ((0, 59), (0, 69))
"""The numba versions (from, up to but not including) whose cfunc LLVM modules this reads."""

_DOUBLES = types.CPointer(types.float64)
_INT = types.int64
_REAL = types.float64

ENTRY_POINTS: dict[str, types.Signature] = {
    # done = phact_advance(y, mode, p, plan, t0, dt, n_steps, out, work, n_y, n_mode, n_p,
    #                      n_out, n_plan)
    "phact_advance": _INT(_DOUBLES, _DOUBLES, _DOUBLES, _DOUBLES, _REAL, _REAL, _INT,
                          _DOUBLES, _DOUBLES, _INT, _INT, _INT, _INT, _INT),
    # phact_derivatives(t, y, mode, p, dy, n_y, n_mode, n_p)
    "phact_derivatives": types.void(_REAL, _DOUBLES, _DOUBLES, _DOUBLES, _DOUBLES, _INT, _INT,
                                    _INT),
    # phact_guards(t, y, mode, p, g, n_y, n_mode, n_p, n_g)
    "phact_guards": types.void(_REAL, _DOUBLES, _DOUBLES, _DOUBLES, _DOUBLES, _INT, _INT, _INT,
                               _INT),
    # status = phact_post_step(t, y, mode, p, n_y, n_mode, n_p)
    "phact_post_step": _REAL(_REAL, _DOUBLES, _DOUBLES, _DOUBLES, _INT, _INT, _INT),
    # phact_output_row(t, y, mode, p, row, scratch, n_y, n_mode, n_p, n_out)
    "phact_output_row": types.void(_REAL, _DOUBLES, _DOUBLES, _DOUBLES, _DOUBLES, _DOUBLES,
                                   _INT, _INT, _INT, _INT),
}
"""Each entry point's numba signature; ``csource/phact_kernels.h`` declares the same in C."""


def work_size(n_states: int, n_guards: int, plan: np.ndarray) -> int:
    """Doubles of scratch ``phact_advance`` needs for a run with the linear ``plan``
    (``phact.engine.exponential``): two sub-step rows, the step's start state, four stages
    and the stage state, three sets of guard values, one unused summary slot, an empty plan
    (for partial steps) and the exponential step's stage sums."""
    return 8 * n_states + 3 * n_guards + 3 + _sums_size(plan)


def _sums_size(plan: np.ndarray) -> int:
    return max(4 * int(plan[0]) * int(plan[1]), 1)


def _check_numba() -> None:
    found = tuple(int(part) for part in numba.__version__.split(".")[:2])
    low, high = NUMBA_VERSIONS
    if not low <= found < high:
        raise MissingDependencyError(
            f"the native FMU reads numba's compiled code, which it knows in numba "
            f"{low[0]}.{low[1]} up to (not including) {high[0]}.{high[1]}; this is numba "
            f"{numba.__version__}: pip install \"numba>={low[0]}.{low[1]},<{high[0]}.{high[1]}\", "
            "or write the Python-embedding FMU (phact fmu --python)"
        )


def _functions(kernels: SystemKernels) -> dict[str, object]:
    """The entry points as Python functions over the compiled kernels (closures: numba
    compiles the kernels they call as the constants they are)."""
    steps = stepping_loop(kernels)
    rhs, post_step, guards = kernels.rhs, kernels.post_step, kernels.guards
    write_row = importlib.import_module(kernels.module_name).write_row
    n_guards = kernels.n_guards

    def advance(y_, mode_, p_, plan_, t0, dt, n_steps, out_, work_, n_y, n_mode, n_p, n_out,
                n_plan):
        # What RK4.resume runs: ``n_steps`` steps of ``dt`` from (t0, y), recording the rows
        # at t0 and at the end (where a failed run stopped) into ``out`` (2 x n_out).
        y = carray(y_, (n_y,))
        mode = carray(mode_, (n_mode,))
        p = carray(p_, (n_p,))
        out = carray(out_, (2, n_out))
        given = carray(plan_, (n_plan,))
        plan, plan_step = given[:n_plan - 1], given[n_plan - 1]
        n_sums = max(4 * int(plan[0]) * int(plan[1]), 1)
        spare = carray(work_, (2, n_y))
        work = carray(work_, (8 * n_y + 3 * n_guards + 3 + n_sums,))
        start, k1, k2 = work[2 * n_y:3 * n_y], work[3 * n_y:4 * n_y], work[4 * n_y:5 * n_y]
        k3, k4, stage = work[5 * n_y:6 * n_y], work[6 * n_y:7 * n_y], work[7 * n_y:8 * n_y]
        guards_at = 8 * n_y
        before = work[guards_at:guards_at + n_guards]
        after = work[guards_at + n_guards:guards_at + 2 * n_guards]
        probe = work[guards_at + 2 * n_guards:guards_at + 3 * n_guards]
        unused = work[guards_at + 3 * n_guards:guards_at + 3 * n_guards + 1]
        no_plan = work[guards_at + 3 * n_guards + 1:guards_at + 3 * n_guards + 3]
        sums = work[guards_at + 3 * n_guards + 3:]
        no_plan[0] = 0.0
        no_plan[1] = 0.0
        for j in range(n_y):
            start[j] = y[j]
        if plan[0] == 0.0 or abs(dt - plan_step) <= 1e-12 * plan_step:
            return steps(y, start, mode, p, plan, t0, dt, n_steps, max(n_steps, 1), out, k1,
                         k2, k3, k4, stage, before, after, probe, False, unused, unused, 0.0,
                         sums, spare)
        # A step of another length than the plan's (a partial step to a communication
        # point): RK4 in sub-steps no wave crosses at more than its accurate phase.
        count = max(int(np.ceil(dt * plan[2 + int(plan[0])])), 1)
        done = steps(y, start, mode, p, no_plan, t0, dt / count, n_steps * count,
                     max(n_steps * count, 1), out, k1, k2, k3, k4, stage, before, after, probe,
                     False, unused, unused, 0.0, sums, spare)
        return done // count

    def derivatives(t, y_, mode_, p_, dy_, n_y, n_mode, n_p):
        rhs(t, carray(y_, (n_y,)), carray(mode_, (n_mode,)), carray(p_, (n_p,)),
            carray(dy_, (n_y,)))

    def event_guards(t, y_, mode_, p_, g_, n_y, n_mode, n_p, n_g):
        guards(t, carray(y_, (n_y,)), carray(mode_, (n_mode,)), carray(p_, (n_p,)),
               carray(g_, (n_g,)))

    def after_step(t, y_, mode_, p_, n_y, n_mode, n_p):
        return post_step(t, carray(y_, (n_y,)), carray(mode_, (n_mode,)), carray(p_, (n_p,)))

    def output_row(t, y_, mode_, p_, row_, scratch_, n_y, n_mode, n_p, n_out):
        # What ``outputs`` does, without its reshape (a helper of numba's the FMU lacks).
        y, p = carray(y_, (n_y,)), carray(p_, (n_p,))
        current, command, force, friction = rhs(t, y, carray(mode_, (n_mode,)), p,
                                                carray(scratch_, (n_y,)))
        write_row(t, y, p, current, command, force, friction, carray(row_, (1, n_out)), 0)

    return {"phact_advance": advance, "phact_derivatives": derivatives,
            "phact_guards": event_guards, "phact_post_step": after_step,
            "phact_output_row": output_row}


def _llvm_module(compiled: object) -> llvm.ModuleRef:
    """An independent copy of a cfunc's LLVM module (numba's private ``_final_module``)."""
    try:
        final = compiled._library._final_module  # type: ignore[attr-defined]
    except AttributeError as error:
        raise MissingDependencyError(
            f"numba {numba.__version__} keeps its compiled code where phact does not look "
            "for it; install a numba phact knows (see phact.fmu.machine_code.NUMBA_VERSIONS) "
            "or write the Python-embedding FMU (phact fmu --python)"
        ) from error
    return llvm.parse_assembly(str(final))


def kernel_object(kernels: SystemKernels) -> bytes:
    """An ELF (or the platform's) object file defining the C entry points of
    :data:`ENTRY_POINTS` over the compiled system ``kernels`` (seconds: numba types and
    lowers the entry points, LLVM emits the machine code)."""
    _check_numba()
    linked: llvm.ModuleRef | None = None
    for name, function in _functions(kernels).items():
        compiled = cfunc(ENTRY_POINTS[name], error_model="numpy")(function)
        module = _llvm_module(compiled)
        module.get_function(compiled.native_name).name = name
        if linked is None:
            linked = module
        else:
            linked.link_in(module)
    assert linked is not None
    linked.verify()
    machine = llvm.Target.from_triple(linked.triple).create_target_machine(
        cpu="", features="", opt=2, reloc="pic", codemodel="default"
    )
    return machine.emit_object(linked)
