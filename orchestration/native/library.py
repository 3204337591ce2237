"""The compiled exchange step's shared library: where it is, how it is built, and its struct as ctypes sees it.

The library (exchange.c, and trace_text.c for the rows of trace.csv; plain C99 with no Python API) is compiled on
first use with the system C compiler into `build/native/` of a checkout, or into the user cache folder of an
installed reflexwalk, and rebuilt when its sources change. `reflexwalk build` builds it beside the FMU. Without a
C compiler the master falls back to the Python reference path (simulation.py says so in the run's provenance),
and trace files are formatted in Python (the same bytes).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from functools import cache
from pathlib import Path

from ..errors import UserError
from ..resources import checkout_root, user_cache_dir

SOURCE_DIR = Path(__file__).resolve().parent
SOURCES = ("exchange.c", "exchange.h", "trace_text.c")
C_FILES = [name for name in SOURCES if name.endswith(".c")]
# -ffp-contract=off: no fused multiply-add where Python rounds twice (the bits of both paths must agree)
CFLAGS = ["-std=c99", "-O2", "-ffp-contract=off", "-fno-fast-math", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
          "-fPIC", "-shared"]
LIB_NAME = "rw_exchange.so"

NQ, NPOINTS, MAX_LIGAMENTS, MAX_PUSHES, MESSAGE, REASON = 21, 4, 6, 64, 512, 128

_d = ctypes.c_double
_i = ctypes.c_int
_l = ctypes.c_long
_p = ctypes.c_void_p
_dp = ctypes.POINTER(ctypes.c_double)


class ExchangeStruct(ctypes.Structure):
    """struct rw_exchange of exchange.h, field by field (its size is checked against the library's)."""

    _fields_ = [
        ("q", _d * NQ), ("qt", _d * NQ), ("force", _d * NQ),
        ("gravity", _d * NQ), ("com_w", _d * 7), ("pot_w", _d * 7), ("kin_w", _d * NQ),
        ("joint_prox", _i * 6), ("joint_dist", _i * 6), ("joint_c", _d * 6), ("joint_s", _d * 6),
        ("angle_i", _i * 7), ("angle_j", _i * 7), ("angle_si", _d * 7), ("angle_sj", _d * 7),
        ("foot_base", _i * 2), ("point_lx", _d * NPOINTS), ("hip_dx", _d), ("hip_dy", _d),
        ("fall_hip_height", _d), ("fall_trunk_pitch", _d),
        ("n_breaks", _i), ("x_breaks", _dp), ("h_breaks", _dp), ("slopes", _dp), ("lines", _dp),
        ("single_line", _i), ("flat", _i),
        ("contact_enabled", _i),
        ("k_n", _d), ("v_n_max", _d), ("k_t", _d), ("v_t_max", _d), ("mu_slide", _d), ("mu_stick", _d),
        ("stick_speed", _d), ("v_reg", _d), ("clearance", _d), ("lookahead", _d),
        ("segment", _i * NPOINTS), ("mode", _d * NPOINTS),
        ("anchor_x", _d * NPOINTS), ("anchor_y", _d * NPOINTS), ("anchor_t", _d * NPOINTS),
        ("line_c", _d * NPOINTS), ("line_s", _d * NPOINTS), ("line_e", _d * NPOINTS),
        ("contact_active", _i * NPOINTS), ("forces", (_d * 2) * NPOINTS), ("points", (_d * 2) * NPOINTS),
        ("n_ligaments", _i), ("lig_prox", _i * MAX_LIGAMENTS), ("lig_dist", _i * MAX_LIGAMENTS),
        ("lig_joint", _i * MAX_LIGAMENTS), ("lig_c", _d * MAX_LIGAMENTS), ("lig_s", _d * MAX_LIGAMENTS),
        ("lig_lower", _d * MAX_LIGAMENTS), ("lig_upper", _d * MAX_LIGAMENTS),
        ("lig_margin", _d), ("lig_lookahead", _d), ("lig_active", _i * MAX_LIGAMENTS),
        ("n_pushes", _i), ("push_start", _l * MAX_PUSHES), ("push_stop", _l * MAX_PUSHES),
        ("push_force", _d * MAX_PUSHES),
        ("refresh_jacobian", _i), ("jacobians", _l), ("extra_iterations", _l),
        ("min_iterations", _i), ("jacobian_cost_iterations", _i),
        ("step_index", _l), ("h", _d),
        ("component", _p), ("set_real", _p), ("get_real", _p), ("get_integer", _p), ("do_step", _p),
        ("vr_in", _p), ("vr_out", _p), ("vr_int", _p), ("n_in", _i), ("n_out", _i), ("n_int", _i),
        ("u", _dp), ("y", _dp), ("limb", ctypes.POINTER(ctypes.c_int)), ("i_energy", _i),
        ("schedule", _dp), ("n_schedule", _l),
        ("record", _i), ("every", _i), ("n_columns", _i), ("column_source", ctypes.POINTER(ctypes.c_int)),
        ("trace_time", _dp), ("trace_values", _dp), ("trace_capacity", _l), ("rows", _l),
        ("source", _dp), ("signals", _dp * 7), ("signal_capacity", _l),
        ("stop", _i), ("fmu_call", _i), ("fmu_status", _i),
        ("fall_reason", ctypes.c_char * REASON), ("message", ctypes.c_char * MESSAGE),
    ]


class NativeUnavailable(UserError):
    """The compiled exchange step cannot be built or loaded here (the message says why)."""


def _sources_hash() -> str:
    h = hashlib.sha256()
    for name in SOURCES:
        h.update((SOURCE_DIR / name).read_bytes())
    h.update(" ".join(CFLAGS).encode())
    return h.hexdigest()[:16]


def library_dir() -> Path:
    """build/native/ of a checkout, else the user cache folder."""
    root = checkout_root()
    return (root / "build" / "native") if root is not None else user_cache_dir() / "native"


def compiler() -> str | None:
    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return name
    return None


def library_name() -> str:
    """The file name of the library built from the current sources and flags."""
    return f"{_sources_hash()}-{LIB_NAME}"


def compile_library(folder: Path) -> Path:
    """Compile the C files into folder/library_name() (atomically: a concurrent build finds a whole library or
    none); returns its path."""
    cc = compiler()
    if cc is None:
        raise NativeUnavailable("no C compiler (cc, gcc, clang or $CC) to build the compiled exchange step")
    folder.mkdir(parents=True, exist_ok=True)
    target = folder / library_name()
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        out = Path(tmp) / LIB_NAME
        result = subprocess.run([cc, *CFLAGS, *(str(SOURCE_DIR / name) for name in C_FILES), "-o", str(out), "-lm"],
                                capture_output=True, text=True)
        if result.returncode != 0:
            raise NativeUnavailable(f"{cc} could not build {', '.join(C_FILES)} in {SOURCE_DIR}: "
                                    f"{result.stderr.strip()[-800:]}")
        os.replace(out, target)
    return target


def build_library(force: bool = False) -> Path:
    """The library of the current sources: the one a wheel ships beside them, else the one in library_dir(),
    compiled there first if needed (and older builds removed)."""
    shipped = SOURCE_DIR / library_name()
    if shipped.is_file() and not force:
        return shipped
    folder = library_dir()
    target = folder / library_name()
    if target.is_file() and not force:
        return target
    target = compile_library(folder)
    for old in folder.glob(f"*-{LIB_NAME}"):
        if old != target:
            old.unlink(missing_ok=True)
    return target


@cache
def load_library() -> ctypes.CDLL:
    """The built library with its prototypes; its struct size is checked against ExchangeStruct."""
    lib = ctypes.CDLL(str(build_library()))
    lib.rw_exchange_new.restype = ctypes.POINTER(ExchangeStruct)
    lib.rw_exchange_new.argtypes = []
    lib.rw_exchange_free.restype = None
    lib.rw_exchange_free.argtypes = [ctypes.POINTER(ExchangeStruct)]
    lib.rw_exchange_size.restype = ctypes.c_int
    lib.rw_exchange_set_terrain.restype = ctypes.c_int
    lib.rw_exchange_set_terrain.argtypes = [ctypes.POINTER(ExchangeStruct), ctypes.c_int, _dp, _dp, _dp, _dp]
    size = lib.rw_exchange_size()
    if size != ctypes.sizeof(ExchangeStruct):
        raise NativeUnavailable(f"{lib._name}: struct rw_exchange has {size} bytes, the Python mirror "
                                f"{ctypes.sizeof(ExchangeStruct)} (exchange.h and library.py disagree)")
    return lib


def available() -> str | None:
    """None if the compiled step can be used here, else why not (one line)."""
    try:
        load_library()
    except (NativeUnavailable, OSError) as exc:
        return str(exc)
    return None


if __name__ == "__main__":  # python -m reflexwalk.native.library: build and print the path
    print(build_library(force="--force" in sys.argv))
