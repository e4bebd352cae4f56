"""MuJoCo as the integrator of a transfer core: ``gym.make(..., backend="mujoco")``.

The plant's MJCF (:meth:`crane_gym.models.plant.Plant.mjcf`, built in
:mod:`crane_gym.models.mjcf` from the same parameters) is stepped by MuJoCo's own RK4
integrator, ``substeps`` MuJoCo steps per control period. Only the physics changes: the
drives' commands (clipping, servo reference), the observation, reward, settling, metrics and
``state_dict()`` are the core's. None of the analytic equations of motion enter the model,
so agreement of the two backends checks them independently.

The mapping between a crane's state and MuJoCo's ``qpos``/``qvel`` is complete (no other
MuJoCo state matters without contacts), so one ``MjData`` serves every crane of the batch.
The external force on the payload reaches MuJoCo as ``xfrc_applied`` on the plant's payload
body, the same force the analytic plant's generalized forces carry.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.models.plant import MAX_DAMPING_STEP
from crane_gym.render.gl import select_gl_backend

select_gl_backend()
import mujoco  # noqa: E402

#: MuJoCo's warnings of an unstable simulation (after which it resets the state).
UNSTABLE = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)


#: A control period MuJoCo finds unstable is tried again with steps this many times shorter
#: (the model's stability limit depends on the state: a fast swing of short links can pass
#: it where the hanging rest is far inside), and reported only when every try fails.
REFINEMENTS = (1, 2, 4, 8, 16)


def damping_rate(model: Any, data: Any) -> float:
    """Fastest decay rate of the model's linear damping at its rest pose [1/s]: the largest
    eigenvalue of ``M^-1 D``, ``M`` the mass matrix and ``D`` the joints' damping plus the
    velocity servos' gains ``kv``. An explicit integrator needs ``h * rate`` well inside
    its stability region, whatever the accuracy the swing needs."""
    mujoco.mj_resetData(model, data)
    mujoco.mj_forward(model, data)
    mass = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, mass)
    damping = np.diag(model.dof_damping.astype(float))
    for a in range(model.nu):
        kv = -model.actuator_biasprm[a, 2]  # a <velocity> servo's bias is -kv qdot
        if model.actuator_biastype[a] == mujoco.mjtBias.mjBIAS_AFFINE and kv > 0:
            dof = model.jnt_dofadr[model.actuator_trnid[a, 0]]
            damping[dof, dof] += kv * model.actuator_gear[a, 0] ** 2
    if not damping.any():
        return 0.0
    return float(np.max(np.linalg.eigvals(np.linalg.solve(mass, damping)).real))


class MujocoIntegrator:
    """Steps a core's plant as its MJCF model; attach it to one core.

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        The plant's model (timestep ``dt / substeps``) and the data every crane is
        stepped in.
    steps : int
        MuJoCo steps per control period.
    payload : int
        Id of the payload body (the external force's point of application).
    scratch : dict
        Per-step state of plants whose state has a part MuJoCo has no joint for (paper
        002's rope torsion).
    """

    name = "mujoco"
    mujoco = mujoco

    def attach(self, core: Any) -> None:
        """Build the plant's MuJoCo model for the core's drives and period."""
        self.plant = core.plant
        self.model = mujoco.MjModel.from_xml_string(self.plant.mjcf(core.drives, core.dt / core.substeps))
        self.data = mujoco.MjData(self.model)
        rate = damping_rate(self.model, self.data)
        needed = math.ceil(core.dt * rate / MAX_DAMPING_STEP - 1e-9)
        if needed > core.substeps:
            # MuJoCo would find the step unstable and reset the state: take more steps where
            # the substeps are the default, refuse where the user chose them.
            if getattr(core, "substeps_given", True) or needed > 1000:
                raise ValueError(
                    f"the MuJoCo model's damping (fastest decay rate {rate:.4g} 1/s: pivot damping, "
                    f"friction or servo gains) needs at least {needed} substeps per dt={core.dt} s to "
                    f"stay stable, got substeps={core.substeps}"
                    + ("" if needed <= 1000 else " (at most 1000): lower the damping or shorten dt")
                )
            core.substeps = needed
            self.model = mujoco.MjModel.from_xml_string(self.plant.mjcf(core.drives, core.dt / needed))
            self.data = mujoco.MjData(self.model)
        self.steps = core.substeps
        self.payload = self.model.body(self.plant.payload_body).id
        self.scratch: dict[str, Any] = {}
        #: Per crane with drawn parameters: the model of its own plant, built once per plant.
        self._rows: dict[int, tuple[Any, Any, Any]] = {}
        #: Whether MuJoCo has reported an unstable step (the state it reset is NaN here).
        self.unstable = False

    def advance(self, core: Any, state: NDArray, command: NDArray, force: NDArray | None) -> NDArray:
        """States after one control period from ``state`` (n, k) under the held command
        and external force."""
        out = np.empty_like(state)
        nominal = (self.model, self.data, self.plant)
        varied = getattr(core, "conditions", None) is not None and core.conditions.plants is not None
        for i in range(state.shape[0]):
            if varied:
                self.model, self.data, self.plant = self._row_model(i, core.row_plant(i), core)
            for refine in REFINEMENTS:
                if self._period(state[i], command[i], None if force is None else force[i], refine):
                    out[i] = self.plant.from_mujoco(self.data, self)
                    break
            else:
                # MuJoCo found every try unstable and reset the state to the model's start:
                # the crane did not teleport there, the simulation failed.
                out[i] = np.nan
                self.unstable = True
        self.model, self.data, self.plant = nominal
        return out

    def _row_model(self, i: int, plant: Any, core: Any) -> tuple[Any, Any, Any]:
        """The model of crane ``i``'s own plant (its parameters drawn per episode), built
        once per plant."""
        entry = self._rows.get(i)
        if entry is None or entry[2] is not plant:
            model = mujoco.MjModel.from_xml_string(plant.mjcf(core.drives, core.dt / core.substeps))
            entry = self._rows[i] = (model, mujoco.MjData(model), plant)
        return entry

    def _period(self, state: NDArray, command: NDArray, force: NDArray | None, refine: int) -> bool:
        """One crane's control period in steps ``refine`` times shorter than the model's;
        whether MuJoCo found it stable."""
        m, d, plant = self.model, self.data, self.plant
        timestep, steps = m.opt.timestep, self.steps
        m.opt.timestep, self.steps = timestep / refine, steps * refine
        try:
            mujoco.mj_resetData(m, d)
            plant.to_mujoco(state, d, self)
            d.ctrl[:] = plant.mujoco_ctrl(command)
            if force is not None:
                d.xfrc_applied[self.payload, :3] = force
            plant.mujoco_advance(self, d, command)
        finally:
            m.opt.timestep, self.steps = timestep, steps
        return not any(d.warning[w].number for w in UNSTABLE)
