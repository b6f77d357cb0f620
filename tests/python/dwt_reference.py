"""Independent numpy reference of the DwtRig FMU, and the helpers the tests share.

The reference is built from the case TOML and the modal JSON the case names, never from the FMU's
``resources/`` (which hold the Rust side's designed rig: reading them would test the FMU against
itself).  Physics (docs/physics.md), m, c, k, K_f, R, L, G_V diagonal over the j exciters::

    M̃ q̈ + C̃ q̇ + K̃ q = Φ_mᵀ K_f I       M̃ = M̄ + Φ_mᵀ m Φ_m,  C̃ = C̄ + Φ_mᵀ c Φ_m,  K̃ = K̄ + Φ_mᵀ k Φ_m
    L İ = −R I − K_f Φ_m q̇ + G_V V
    f = K_f I − m Φ_m q̈ − c Φ_m q̇ − k Φ_m q          (force the exciter applies to the structure)

with M̄ = diag(m̄), C̄ = diag(2 ζ ω m̄), K̄ = diag(ω² m̄), ω = 2π f.

Two routes, deliberately different from the Rust one (state space + Van Loan matrix exponential):

* ``frf``: the continuous response V → (q, I) → outputs, from one complex (n + j) linear solve per
  frequency of the second-order equations and the circuit equation, no state space at all.
* ``sampled_frf``: the exact response of the zero-order-hold sampled model, from the
  eigendecomposition of our own first-order state matrix, A = W Λ W⁻¹:
  A_d = W e^{Λh} W⁻¹, B_d = W diag((e^{λh} − 1)/λ) W⁻¹ B and
  H_d(z) = C (zI − A_d)⁻¹ B_d = Σ_k C w_k (e^{λ_k h} − 1)/λ_k (z − e^{λ_k h})⁻¹ w̃_kᵀ B, z = e^{iωh}.
  Its continuous limit Σ_k C w_k w̃_kᵀ B / (iω − λ_k) is checked against ``frf`` (test_reference.py).
  We compare the FMU with this exact sampled response rather than with the first-order correction
  H(iω)(1 − e^{−iωh})/(iωh): that formula ignores aliasing, and test_reference.py measures it
  off the exact sampled force FRF by 5e-4 (h = 1e-4 s) and 1.3e-2 (h = 5e-4 s) of the largest
  force at 5-100 Hz, i.e. by the whole 1 % budget of the Fig. 16 check at the coarser step.
"""

from __future__ import annotations

import ctypes
import json
import math
import os
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[2]

PARAM_NAMES = (
    "mass_kg",
    "damping_n_s_m",
    "stiffness_n_m",
    "force_constant_n_a",
    "resistance_ohm",
    "inductance_h",
    "amplifier_gain",
)

# Table 1 of the paper, the defaults when a case omits [exciter_defaults] keys (G_V = 1 is ours).
TABLE1 = {
    "mass_kg": 0.66,
    "damping_n_s_m": 20.30,
    "stiffness_n_m": 6077.6,
    "force_constant_n_a": 7.30,
    "resistance_ohm": 0.52,
    "inductance_h": 5.86e-4,
    "amplifier_gain": 1.0,
}

OUTPUT_KINDS = (
    "point_displacement",
    "point_velocity",
    "point_acceleration",
    "exciter_force",
    "coil_current",
)

# The 34 functions of the FMI 2.0 standard: 25 common + 9 co-simulation (FMI 2.0.x spec §2.1, §4.2).
FMI2_COMMON = (
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
)
FMI2_COSIMULATION = (
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
)
FMI2_FUNCTIONS = FMI2_COMMON + FMI2_COSIMULATION


# ---- paths ---------------------------------------------------------------------------------------


def target_dir() -> Path:
    """Cargo's output directory: CARGO_TARGET_DIR (relative to the repository) or ./target."""
    return REPO_ROOT / os.environ.get("CARGO_TARGET_DIR", "target")


def dwt_bin() -> Path:
    return Path(os.environ.get("DWT_BIN") or target_dir() / "release" / "dwt")


def fmu_dir() -> Path:
    return Path(os.environ.get("DWT_FMU_DIR") or target_dir() / "fmu")


def case_path(name: str) -> Path:
    return REPO_ROOT / "examples" / "cases" / f"{name}.toml"


# Where scripts/test.sh puts the FMU of each shipped case, relative to DWT_FMU_DIR.
CASE_FMUS = {
    "paper-plate": Path("DwtRig.fmu"),
    "experimental-plate": Path("experimental-plate") / "DwtRig.fmu",
}


def case_fmu(name: str) -> Path:
    return fmu_dir() / CASE_FMUS[name]


def fe_modal_model(case_file: Path) -> dict:
    """The modal model `dwt modes` computes for a case with an [fe] section."""
    import subprocess
    import tempfile

    binary = str(dwt_bin())
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([binary, "modes", str(case_file), "--json", "--no-plots", "-o", out],
                       check=True, capture_output=True)
        with open(Path(out) / "modes.modal.json") as f:
            return json.load(f)


# ---- the reference model -------------------------------------------------------------------------


@dataclass(frozen=True)
class ExciterRef:
    node: int
    component: str
    params: dict


@dataclass
class RigReference:
    name: str
    frequency_hz: np.ndarray  # n
    damping_ratio: np.ndarray  # n
    modal_mass_kg: np.ndarray  # n
    phi: np.ndarray  # j × n, mode shapes at the exciter points and directions
    exciters: list[ExciterRef]
    internal_step_s: float
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    # -- construction --

    @classmethod
    def from_case(cls, path: Path | str) -> "RigReference":
        path = Path(path)
        with open(path, "rb") as f:
            case = tomllib.load(f)
        st = case["structure"]
        if "fe" in case:
            # The structure is an FE model: take its modal data from `dwt modes` (the stage under
            # test here is the rig coupling, which this module rebuilds independently).
            modal = fe_modal_model(path)
        else:
            ref = st["modal_model"]
            # A path (ends in .json or has a '/') is relative to the case file; anything else
            # names a built-in model, compiled in from examples/modal/<name>.modal.json.
            if ref.endswith(".json") or "/" in ref:
                modal_path = path.parent / ref
            else:
                modal_path = REPO_ROOT / "examples" / "modal" / f"{ref}.modal.json"
            with open(modal_path) as f:
                modal = json.load(f)
        assert modal["format"] == "dwt-modal-model/1"
        modes = modal["modes"][: st.get("n_modes", len(modal["modes"]))]
        node_index = {nd["id"]: i for i, nd in enumerate(modal["nodes"])}
        comps = modal["components"]
        defaults = dict(TABLE1)
        defaults.update(case.get("exciter_defaults", {}))
        exciters = []
        for e in case["exciters"]:
            params = {p: float(e.get(p, defaults[p])) for p in PARAM_NAMES}
            exciters.append(ExciterRef(int(e["node"]), e.get("component", "tz"), params))
        phi = np.array(
            [[m["shape"][node_index[e.node]][comps.index(e.component)] for m in modes] for e in exciters],
            dtype=float,
        )
        zeta = np.array([m["damping_ratio"] for m in modes], dtype=float)
        if "damping_ratio" in st:  # one ratio for every mode replaces the file's
            zeta[:] = st["damping_ratio"]
        return cls(
            name=case["case"]["name"],
            frequency_hz=np.array([m["frequency_hz"] for m in modes], dtype=float),
            damping_ratio=zeta,
            modal_mass_kg=np.array([m["modal_mass_kg"] for m in modes], dtype=float),
            phi=phi,
            exciters=exciters,
            internal_step_s=float(case.get("rig", {}).get("internal_step_s", 1e-4)),
        )

    def with_params(self, index: int, **changes) -> "RigReference":
        """A copy with exciter `index` (0-based) parameters changed."""
        ex = list(self.exciters)
        p = dict(ex[index].params)
        p.update(changes)
        ex[index] = replace(ex[index], params=p)
        return replace(self, exciters=ex, _cache={})

    @property
    def n_modes(self) -> int:
        return self.phi.shape[1]

    @property
    def n_exciters(self) -> int:
        return self.phi.shape[0]

    def diag(self, name: str) -> np.ndarray:
        return np.diag([e.params[name] for e in self.exciters])

    def coupled_matrices(self):
        """M̃, C̃, K̃ (n × n)."""
        w = 2 * np.pi * self.frequency_hz
        mb = self.modal_mass_kg
        P = self.phi
        M = np.diag(mb) + P.T @ self.diag("mass_kg") @ P
        C = np.diag(2 * self.damping_ratio * w * mb) + P.T @ self.diag("damping_n_s_m") @ P
        K = np.diag(w**2 * mb) + P.T @ self.diag("stiffness_n_m") @ P
        return M, C, K

    # -- route 1: direct frequency-domain solve --

    def frf(self, freq_hz: float) -> dict[str, np.ndarray]:
        """Continuous FRF at one frequency: for each output kind a j × j complex matrix
        (row i = output at exciter i, column k = amplifier k), per volt."""
        n, j = self.n_modes, self.n_exciters
        om = 2 * np.pi * freq_hz
        s = 1j * om
        M, C, K = self.coupled_matrices()
        P = self.phi
        Kf, R, L, G = (self.diag(p) for p in ("force_constant_n_a", "resistance_ohm", "inductance_h", "amplifier_gain"))
        m, c, k = (self.diag(p) for p in ("mass_kg", "damping_n_s_m", "stiffness_n_m"))
        # [ s²M̃ + sC̃ + K̃    −Φᵀ K_f ] [Q]   [ 0   ]
        # [ s K_f Φ          sL + R  ] [I] = [ G_V ] V
        Z = np.zeros((n + j, n + j), dtype=complex)
        Z[:n, :n] = s * s * M + s * C + K
        Z[:n, n:] = -P.T @ Kf
        Z[n:, :n] = s * Kf @ P
        Z[n:, n:] = s * L + R
        rhs = np.zeros((n + j, j), dtype=complex)
        rhs[n:, :] = G
        X = np.linalg.solve(Z, rhs)
        Q, I = X[:n], X[n:]
        x = P @ Q
        return {
            "point_displacement": x,
            "point_velocity": s * x,
            "point_acceleration": s * s * x,
            "exciter_force": Kf @ I - (s * s * m + s * c + k) @ x,
            "coil_current": I,
        }

    # -- route 2: our own first-order state space and its eigendecomposition --

    def state_space(self):
        """States [q (n); q̇ (n); I (j)] (another order than the Rust side's), A, B and C with the
        output blocks in OUTPUT_KINDS order (5 j rows)."""
        if "ss" in self._cache:
            return self._cache["ss"]
        n, j = self.n_modes, self.n_exciters
        M, C, K = self.coupled_matrices()
        P = self.phi
        Kf, R, L, G = (self.diag(p) for p in ("force_constant_n_a", "resistance_ohm", "inductance_h", "amplifier_gain"))
        m, c, k = (self.diag(p) for p in ("mass_kg", "damping_n_s_m", "stiffness_n_m"))
        ns = 2 * n + j
        A = np.zeros((ns, ns))
        A[:n, n : 2 * n] = np.eye(n)
        qdd = np.zeros((n, ns))  # q̈ = M̃⁻¹ (−K̃ q − C̃ q̇ + Φᵀ K_f I)
        qdd[:, :n] = -np.linalg.solve(M, K)
        qdd[:, n : 2 * n] = -np.linalg.solve(M, C)
        qdd[:, 2 * n :] = np.linalg.solve(M, P.T @ Kf)
        A[n : 2 * n] = qdd
        Linv = np.linalg.inv(L)
        A[2 * n :, n : 2 * n] = -Linv @ Kf @ P
        A[2 * n :, 2 * n :] = -Linv @ R
        B = np.zeros((ns, j))
        B[2 * n :] = Linv @ G
        Cm = np.zeros((5 * j, ns))
        Cm[0:j, :n] = P
        Cm[j : 2 * j, n : 2 * n] = P
        Cm[2 * j : 3 * j] = P @ qdd
        force = -m @ P @ qdd
        force[:, :n] -= k @ P
        force[:, n : 2 * n] -= c @ P
        force[:, 2 * n :] += Kf
        Cm[3 * j : 4 * j] = force
        Cm[4 * j :, 2 * n :] = np.eye(j)
        self._cache["ss"] = (A, B, Cm)
        return A, B, Cm

    def _eig(self):
        if "eig" not in self._cache:
            A, B, Cm = self.state_space()
            lam, W = np.linalg.eig(A)
            Winv = np.linalg.inv(W)
            self._cache["eig"] = (lam, Cm @ W, Winv @ B)  # modal output and input matrices
        return self._cache["eig"]

    def poles(self) -> np.ndarray:
        """Coupled rig poles (all, complex)."""
        return self._eig()[0]

    def slowest_decay_rate(self) -> float:
        """min −Re λ: how slowly the rig's free response dies out (1/s)."""
        return float(np.min(-self.poles().real))

    def _split(self, y: np.ndarray) -> dict[str, np.ndarray]:
        j = self.n_exciters
        return {kind: y[b * j : (b + 1) * j] for b, kind in enumerate(OUTPUT_KINDS)}

    def modal_frf(self, freq_hz: float) -> dict[str, np.ndarray]:
        """Continuous FRF from the eigendecomposition (only to cross-check ``frf``)."""
        lam, CW, WB = self._eig()
        s = 2j * np.pi * freq_hz
        return self._split(CW @ (WB / (s - lam)[:, None]))

    def sampled_frf(self, freq_hz: float, h: float) -> dict[str, np.ndarray]:
        """Exact FRF of the model sampled with a zero-order hold at step h: C (zI − A_d)⁻¹ B_d with
        y[k] = C x[k], x[k+1] = A_d x[k] + B_d u[k], z = e^{iωh}."""
        lam, CW, WB = self._eig()
        z = np.exp(2j * np.pi * freq_hz * h)
        e = np.exp(lam * h)
        gain = np.expm1(lam * h) / lam / (z - e)
        return self._split(CW @ (WB * gain[:, None]))

    def step_response(self, times: np.ndarray, volts: np.ndarray) -> dict[str, np.ndarray]:
        """Outputs at `times` (s) for constant amplifier voltages `volts` (j) applied from rest at
        t = 0: x(t) = W diag((e^{λt} − 1)/λ) W⁻¹ B V. Each entry is len(times) × j."""
        lam, CW, WB = self._eig()
        t = np.asarray(times, dtype=float)[:, None]
        g = np.expm1(lam[None, :] * t) / lam[None, :]  # len(t) × ns
        y = ((g * (WB @ np.asarray(volts, dtype=float))[None, :]) @ CW.T).real  # len(t) × 5j
        return {k: v.T for k, v in self._split(y.T).items()}

    def dc_gain(self) -> dict[str, np.ndarray]:
        return {k: v.real for k, v in self.frf(0.0).items()}


# ---- the FMU side --------------------------------------------------------------------------------

# The importer's logger is variadic: logger(env, instanceName, status, category, format, ...).
# ctypes cannot take varargs in a callback, but on the x86-64 System V and AArch64 Linux ABIs the
# first variadic pointer arrives exactly where a sixth fixed pointer argument would, so a
# six-argument callback reads the "%s" argument our FMU always sends. (fmpy's own addLoggerProxy
# stores one logger in a static of its helper library, shared by every instance in the process,
# which is why it is not used here: each LogCapture must see only its own instance's messages.)
# The sixth argument is a raw pointer, read only when the format is "%s": an FMU that logs a plain
# message (pythonfmu does) passes no sixth argument, and converting that garbage to a string at entry
# would crash the host.
_LOGGER6 = ctypes.CFUNCTYPE(
    None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_void_p
)


@dataclass
class LogRecord:
    instance: str
    status: int
    category: str
    fmt: str
    message: str


class LogCapture:
    """fmi2CallbackFunctions whose logger records every message. Keep it alive while the instance
    lives (the FMU keeps the function pointer)."""

    def __init__(self):
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        self.records: list[LogRecord] = []

        def log(env, instance, status, category, fmt, arg):
            fmt_s = (fmt or b"").decode("utf-8", "replace")
            msg = ctypes.string_at(arg).decode("utf-8", "replace") if fmt_s == "%s" and arg else fmt_s
            self.records.append(
                LogRecord((instance or b"").decode(), status, (category or b"").decode(), fmt_s, msg)
            )

        self._fn = _LOGGER6(log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = ctypes.cast(self._fn, fmi2CallbackLoggerTYPE)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)

    def messages(self, min_status: int = 0) -> list[str]:
        return [r.message for r in self.records if r.status >= min_status]

    def clear(self):
        self.records.clear()

    def text(self) -> str:
        return "\n".join(f"[{r.status}] {r.message}" for r in self.records)


class RigInstance:
    """One FMU2Slave instance of DwtRig with name-based access and a fast stepping loop."""

    def __init__(self, unzip_dir: str, md, name: str = "rig", log: LogCapture | None = None, guid: str | None = None):
        from fmpy.fmi2 import FMU2Slave

        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.log = log or LogCapture()
        self.fmu = FMU2Slave(
            guid=guid or md.guid,
            unzipDirectory=unzip_dir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.j = sum(1 for v in md.modelVariables if v.causality == "input")
        self.time = 0.0

    def instantiate(self):
        self.fmu.instantiate(callbacks=self.log.callbacks)
        return self

    def vrs(self, kind: str) -> list[int]:
        return [self.vr[f"{kind}[{i + 1}]"] for i in range(self.j)]

    def set(self, **by_name):
        """set(**{"exciter[1].resistance_ohm": 1.0})"""
        self.fmu.setReal([self.vr[k] for k in by_name], list(by_name.values()))

    def get(self, *names) -> list[float]:
        return self.fmu.getReal([self.vr[k] for k in names])

    def initialize(self, params: dict | None = None):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        if params:
            self.set(**params)
        self.fmu.exitInitializationMode()
        self.time = 0.0
        return self

    def run(self, inputs: np.ndarray, h: float, outputs: list[int], k0: int = 0) -> np.ndarray:
        """Step len(inputs) times with inputs[k] (j volts) held over [t_k, t_k + h]; returns the
        outputs read at t_k before each step (row k), so y[k] = C x[k] of the sampled model."""
        fmu = self.fmu
        vin = self.vrs("amplifier_voltage")
        get, set_, step = fmu.getReal, fmu.setReal, fmu.doStep
        rows = inputs.tolist()
        out = [None] * len(rows)
        for k, u in enumerate(rows):
            out[k] = get(outputs)
            set_(vin, u)
            step((k0 + k) * h, h)
        self.time = (k0 + len(rows)) * h
        return np.array(out, dtype=float)

    def free(self):
        try:
            self.fmu.freeInstance()
        except Exception:
            pass


def chirp(amplitude: float, f0: float, f1: float, duration: float, tail: float, h: float) -> np.ndarray:
    """Linear sine sweep f0 → f1 over `duration` sampled at t_k = k h, then zeros for `tail`."""
    n_sweep = int(round(duration / h))
    n = n_sweep + int(math.ceil(tail / h))
    t = np.arange(n) * h
    u = amplitude * np.sin(2 * np.pi * (f0 * t + 0.5 * (f1 - f0) / duration * t * t))
    u[n_sweep:] = 0.0
    return u


def dft_at(x: np.ndarray, freq_hz: float, h: float) -> np.ndarray:
    """Σ_k x[k] e^{−iωkh} along axis 0, at an arbitrary frequency (not only FFT bins)."""
    k = np.arange(x.shape[0])
    return np.exp(-2j * np.pi * freq_hz * h * k) @ x
