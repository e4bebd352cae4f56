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

from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.render.gl import select_gl_backend

select_gl_backend()
import mujoco  # noqa: E402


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
        self.steps = core.substeps
        self.payload = self.model.body(self.plant.payload_body).id
        self.scratch: dict[str, Any] = {}

    def advance(self, core: Any, state: NDArray, command: NDArray, force: NDArray | None) -> NDArray:
        """States after one control period from ``state`` (n, k) under the held command
        and external force."""
        out = np.empty_like(state)
        m, d, plant = self.model, self.data, self.plant
        for i in range(state.shape[0]):
            mujoco.mj_resetData(m, d)
            plant.to_mujoco(state[i], d, self)
            d.ctrl[:] = plant.mujoco_ctrl(command[i])
            if force is not None:
                d.xfrc_applied[self.payload, :3] = force[i]
            plant.mujoco_advance(self, d, command[i])
            out[i] = plant.from_mujoco(d, self)
        return out
