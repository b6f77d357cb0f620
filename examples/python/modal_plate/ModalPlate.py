"""ModalPlate: a modal structure at the loop's points as an FMI 2.0 co-simulation FMU (pythonfmu).

    M q'' + C q' + K q = Phi^T f,    U = Phi q

M, C, K (n x n), Phi (j x n) and the internal step come from resources/modal_points.json (format
dwt-modal-points/1, written by `dwt fmu`). The state x = [q; q'] advances by the exact zero-order-hold
map of one internal step, from the matrix exponential of the augmented matrix [[A, B], [0, 0]] step.

Outputs at t_k: U = Phi q, U' = Phi q', U'' = Phi M^-1 (Phi^T f_held - C q' - K q), where f_held is the
force held over the step that ended at t_k (zero at t = 0). No output depends directly on an input, so
a master can read the plate, feed the aero FMU and set the plate's forces without an algebraic loop,
exactly as DwtLoop's ideal loop samples it. The model description says so (dependencies="").

Parameter pluck_displacement_m (default 0): released at rest from the static deflection under equal
point forces, x0 = [K^-1 Phi^T 1; 0], scaled so that the largest |point displacement| equals it, the
pluck DwtLoop starts from.

The class line must read `class ModalPlate(Fmi2Slave):`: pythonfmu's binary finds the class by that text.
"""

import json
from pathlib import Path

import numpy as np
from scipy.linalg import expm

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

# An accepted communication step is N internal steps to this relative precision (float time arithmetic).
STEP_RTOL = 1e-9


class ModalPlate(Fmi2Slave):
    author = "dwt-flutter"
    description = "Modal structure at the DWT loop's points, exact zero-order-hold sampling"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        data = json.loads((Path(self.resources) / "modal_points.json").read_text())
        if data.get("format") != "dwt-modal-points/1":
            raise ValueError(f"modal_points.json: format {data.get('format')!r}, expected dwt-modal-points/1")
        M, C, K = (np.array(data[k], dtype=float) for k in ("mass", "damping", "stiffness"))
        phi = np.array(data["phi_points"], dtype=float)
        n, j = M.shape[0], phi.shape[0]
        if phi.shape != (j, n) or C.shape != (n, n) or K.shape != (n, n):
            raise ValueError(f"modal_points.json: inconsistent shapes M {M.shape}, C {C.shape}, K {K.shape}, phi {phi.shape}")
        self.n, self.j, self.step = n, j, float(data["step_s"])
        self._K, self._phi = K, phi

        # x' = A x + B f with x = [q; q']
        MinvK, MinvC, MinvPt = np.linalg.solve(M, K), np.linalg.solve(M, C), np.linalg.solve(M, phi.T)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-MinvK, -MinvC]])
        B = np.vstack([np.zeros((n, j)), MinvPt])
        aug = np.zeros((2 * n + j, 2 * n + j))
        aug[: 2 * n, : 2 * n] = A
        aug[: 2 * n, 2 * n :] = B
        E = expm(aug * self.step)
        # one internal step as a map on [x; f] (f held): [[Ad, Bd], [0, I]]; N steps are its N-th power
        self._step_map = E
        self._maps = {1: (E[: 2 * n, : 2 * n], E[: 2 * n, 2 * n :])}
        # y = [U; U'; U''] = Cy x + Dy f_held
        self._Cy = np.vstack([np.hstack([phi, np.zeros((j, n))]),
                              np.hstack([np.zeros((j, n)), phi]),
                              -phi @ np.hstack([MinvK, MinvC])])
        self._Dy = np.vstack([np.zeros((2 * j, j)), phi @ MinvPt])

        self.pluck_displacement_m = 0.0
        self._f = np.zeros(j)  # input, set by the master for the coming step
        self._f_held = np.zeros(j)  # force held over the step that ended now
        self._x = np.zeros(2 * n)
        self._y = np.zeros(3 * j)

        self.register_variable(Real("pluck_displacement_m", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed,
                                    description="largest point displacement of the initial static deflection (m)"))
        for i in range(j):
            self.register_variable(
                Real(f"point_force[{i + 1}]", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                     description="force on the structure at point i (N), held over the step",
                     getter=lambda i=i: self._f[i], setter=lambda v, i=i: self._f.__setitem__(i, v)),
                nested=False)
        for b, (kind, unit) in enumerate((("point_displacement", "m"), ("point_velocity", "m/s"),
                                          ("point_acceleration", "m/s2"))):
            for i in range(j):
                self.register_variable(
                    Real(f"{kind}[{i + 1}]", causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                         description=f"{kind.replace('_', ' ')} at point i ({unit})",
                         getter=lambda k=b * j + i: self._y[k]),
                    nested=False)

    def to_xml(self, model_options=dict()):
        """pythonfmu lists every output as <Unknown index=.../> without dependencies, which FMI 2.0 reads
        as 'depends on all inputs'. Ours depend on none (dependencies=""); at initialisation they depend
        only on the pluck parameter."""
        root = super().to_xml(model_options)
        index = {v.name: k + 1 for k, v in enumerate(self.vars.values())}
        structure = root.find("ModelStructure")
        outputs = structure.find("Outputs")
        for u in outputs.findall("Unknown"):
            u.set("dependencies", "")
        initial = structure.makeelement("InitialUnknowns", {})
        for u in outputs.findall("Unknown"):
            initial.append(initial.makeelement("Unknown", {"index": u.get("index"),
                                                           "dependencies": str(index["pluck_displacement_m"])}))
        structure.append(initial)
        return root

    def _outputs(self):
        self._y = self._Cy @ self._x + self._Dy @ self._f_held

    def exit_initialization_mode(self):
        x = np.zeros(2 * self.n)
        if self.pluck_displacement_m != 0.0:
            q = np.linalg.solve(self._K, self._phi.T @ np.ones(self.j))
            u_max = np.max(np.abs(self._phi @ q))
            x[: self.n] = q * (self.pluck_displacement_m / u_max)
        self._x, self._f_held = x, np.zeros(self.j)
        self._outputs()

    def _map(self, n_steps):
        """(Ad^N, sum_i Ad^i Bd): N internal steps with the force held."""
        if n_steps not in self._maps:
            E = np.linalg.matrix_power(self._step_map, n_steps)
            self._maps[n_steps] = (E[: 2 * self.n, : 2 * self.n], E[: 2 * self.n, 2 * self.n :])
        return self._maps[n_steps]

    def do_step(self, current_time, step_size):
        n_steps = round(step_size / self.step)
        if n_steps < 1 or abs(n_steps * self.step - step_size) > STEP_RTOL * step_size:
            self.log(f"communication step {step_size!r} s is not a whole multiple of the internal step "
                     f"{self.step!r} s", status=Fmi2Status.error)
            return False
        Ad, Bd = self._map(n_steps)
        self._x = Ad @ self._x + Bd @ self._f
        self._f_held = self._f.copy()
        self._outputs()
        return True
