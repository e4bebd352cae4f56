r"""The conditions of one batched core at run time (:class:`ConditionsLayer`): the parts of
:mod:`crane_gym.conditions.parts` (one object per condition), what they draw at each reset
and each step, and where they plug into the step::

    action --drive lag (delay, rate limit)--> core's drives --plant + wind + pushes (external force)-->
    true state --> reward, settling      true observation --sensor (noise, dead band, quantization,
    delay, saturation) + observe=[names]--> observation

Every draw comes from the crane's own generator (the single env's ``np_random``; a
vector env's sub-env generator): one call for the uniforms and one for the normals per
crane at each reset, and the steps' noise in blocks of :data:`BLOCK` periods per call (a
new block at the first step of each episode), so a vector env and single envs seeded alike
stay identical.

The draws and the resets are Python; each step's arithmetic (the drive's queue and rate
limit, the gust, the drag at the payload's velocity, the pushes, the sensor's pipeline) is
compiled (:mod:`crane_gym.fast.conditions`), two calls around the plant's kernel.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.conditions.parts import BLOCK, PARTS, Gusty, Lag, Pushes, Randomized, Reading, aliases
from crane_gym.conditions.spec import Conditions
from crane_gym.fast import conditions as compiled

__all__ = ["BLOCK", "ConditionsLayer", "aliases"]


class ConditionsLayer:
    """The conditions of ``core`` (a :class:`~crane_gym.envs.transfer_core.TransferCore`):
    the parts of :data:`~crane_gym.conditions.parts.PARTS`, each crane's generator and
    noise block, and the compiled step's settings. Built by :meth:`TransferCore.set_conditions`.

    Attributes
    ----------
    spec : Conditions
    parts : list of Part
        One per condition, in the order of their draws.
    plants, corners, draws
        :class:`~crane_gym.conditions.parts.Randomized`'s: each crane's true plant (``None``
        without ``randomize``), the plants at the corners of the ranges, the drawn values.
    names, select, margin
        :class:`~crane_gym.conditions.parts.Reading`'s: the observation's entries, their
        columns of the full layout (``None``: all), the readings' margin.
    """

    def __init__(self, spec: Conditions, core: Any) -> None:
        self.spec = spec
        n = core.n
        self.n = n
        self.nominal = core.plant
        self.rngs: list[np.random.Generator | None] = [None] * n
        if spec.wind is not None or spec.push is not None:
            self._check_forces(core.plant, core.state)
        self.parts = [part(spec, core) for part in PARTS]
        first = 0
        for part in self.parts:
            part.first = first
            first += part.step_normals
        self._randomized, self._lag, self._gusty, self._pushes, self._reading = (
            self.part(kind) for kind in (Randomized, Lag, Gusty, Pushes, Reading)
        )
        #: Whether the crane moves in a plane (the wind's and the pushes' ``y`` parts vanish).
        self.planar = "y" not in core.plant.axes
        drawn, reading = self._randomized, self._reading
        self.plants, self.corners, self.draws = drawn.plants, drawn.corners, drawn.draws
        self.names, self.select, self.margin = reading.names, reading.select, reading.margin
        self._active = np.ones(n, dtype=bool)
        self._idle = np.zeros(0, dtype=np.intp)
        self._block = np.zeros((n, BLOCK, first))
        self._used = np.full(n, BLOCK)
        self._z = np.zeros((n, first))
        self._u = np.zeros((n, core.action_dim))
        self._velocity = np.zeros((n, 3))
        self._settings = self._compiled_settings(core)

    def part(self, kind: type) -> Any:
        """The part of class ``kind`` (:mod:`crane_gym.conditions.parts`)."""
        return next(part for part in self.parts if isinstance(part, kind))

    @staticmethod
    def _check_forces(plant: Any, state: NDArray) -> None:
        """Wind and pushes act on a payload whose velocity the plant gives."""
        if not plant.takes_payload_forces:
            raise ValueError(
                f"wind and pushes are modelled on the trolley cranes (1D, 2D, hoisting), not on "
                f"{type(plant).__name__}: leave out conditions 'wind' and 'push'"
            )
        try:
            plant.payload_velocity(state[:1])
        except NotImplementedError:
            raise ValueError(
                f"wind and pushes need the payload's velocity, which {type(plant).__name__} does not give"
            ) from None

    def _compiled_settings(self, core: Any) -> NDArray:
        """:data:`crane_gym.fast.conditions.SETTINGS`: the parts', and how the external
        force reads the payload's velocity."""
        values = dict.fromkeys(compiled.SETTINGS, 0.0)
        for part in self.parts:
            values.update(part.settings(core))
        kind = self.nominal.velocity_layout
        if self.plants is not None and not self.nominal.velocity_by_rope_length:
            kind = "given"
        forces = any(part.forces and part.spec is not None for part in self.parts)
        self._velocity_kind = kind
        self._given_velocity = kind == "given" and self._gusty.spec is not None
        values.update(
            planar=float(self.planar),
            velocity=float(compiled.VELOCITY_KINDS.index(kind)),
            forces=float(forces),
        )
        length = getattr(self.nominal.params, "rope_length", np.nan)
        self._lengths = self.draws.get("rope_length", np.full(self.n, float(length)))
        return np.array([values[k] for k in compiled.SETTINGS])

    @property
    def high(self) -> NDArray:
        """The readings' bounds (the full layout): the core sets them once the layer is its
        own (its corners and the sensor's margin)."""
        return self._reading.high

    @high.setter
    def high(self, value: NDArray) -> None:
        self._reading.high = np.asarray(value, dtype=float)

    @property
    def measured(self) -> NDArray[np.float32]:
        """The observations as the sensor shows them, (n, len(names)), float32."""
        return self._reading.measured

    @property
    def applied(self) -> NDArray:
        """The actions the drives got last (n, action_dim)."""
        return self._lag.applied

    @property
    def idle(self) -> NDArray[np.intp]:
        """Cranes whose step is thrown away (a vector env's rows that reset this step):
        their conditions do not advance and draw nothing."""
        return self._idle

    @idle.setter
    def idle(self, rows: NDArray[np.intp]) -> None:
        self._idle = np.asarray(rows, dtype=np.intp)
        self._active[:] = True
        self._active[self._idle] = False

    # -- resets ------------------------------------------------------------------------------------
    def reset_rows(self, core: Any, rows: NDArray, rngs: list[np.random.Generator]) -> dict[str, NDArray]:
        """Draw the new episodes' conditions for ``rows`` (after their tasks, from the same
        generators): every part's uniforms, then every part's normals. Returns the draws, in
        columns, for the reset info."""
        k = len(rows)
        n_u = sum(part.reset_uniforms for part in self.parts)
        n_z = sum(part.reset_normals for part in self.parts)
        u, z = np.zeros((k, n_u)), np.zeros((k, n_z))
        for j, (row, rng) in enumerate(zip(rows.tolist(), rngs)):
            self.rngs[row] = rng
            if n_u:
                u[j] = rng.random(n_u)
            if n_z:
                z[j] = rng.standard_normal(n_z)
        info: dict[str, NDArray] = {}
        cu = cz = 0
        for part in self.parts:
            part.reset(
                core, rows, u[:, cu : cu + part.reset_uniforms], z[:, cz : cz + part.reset_normals], info
            )
            cu, cz = cu + part.reset_uniforms, cz + part.reset_normals
        self._used[rows] = BLOCK  # the new episode's first step draws a fresh block
        core.external_force[rows] = 0.0
        return info

    def start_rows(self, rows: NDArray, true_obs: NDArray) -> None:
        """The sensor's state for cranes just reset, from their true observations."""
        self._reading.start(rows, true_obs)

    # -- the step ----------------------------------------------------------------------------------
    def before_step(self, core: Any, u: NDArray) -> NDArray:
        """The actions the drives get (delayed, rate limited), and the external force of
        this period (wind, pushes) set on the core; takes this step's noise
        (:func:`crane_gym.fast.conditions.before`)."""
        if self._given_velocity:
            self._velocity[:] = self.truth_payload_velocity(core)
        lag = self._lag
        while True:
            code = compiled.before(
                u,
                self._active,
                self._used,
                self._block,
                self._pushes.table,
                self._z,
                self._settings,
                lag.actions,
                lag.applied,
                self._u,
                self._gusty.gust,
                core.state,
                self._lengths,
                self._velocity,
                core.external_force,
            )
            if code != compiled.NEED_BLOCK:
                break
            self._refill(np.flatnonzero(self._active & (self._used >= BLOCK)))
        if code == compiled.BAD_ACTION:
            raise ValueError(f"action must be finite, got {np.asarray(u).tolist()}")
        return self._u

    def _refill(self, rows: NDArray[np.intp]) -> None:
        """A new block of normals for each crane of ``rows``, from its generator."""
        count = self._block.shape[2]
        for row in rows.tolist():
            self._block[row] = self.rngs[row].standard_normal((BLOCK, count))
        self._used[rows] = 0
        block = self._block[rows]
        for part in self.parts:
            part.refill(rows, block)

    def truth_payload_velocity(self, core: Any) -> NDArray:
        """Each payload's velocity on its true plant, (n, 3) [m/s]: as one array with the
        rope lengths drawn per crane where that is all a draw changes in it
        (:attr:`~crane_gym.models.plant.Plant.velocity_by_rope_length`), else crane by crane."""
        if self.plants is None or self.nominal.velocity_by_rope_length:
            return self.nominal.payload_velocity(core.state, self.draws.get("rope_length"))
        return self.truth_plant().payload_velocity(core.state)

    def after_step(self, true_obs: NDArray) -> None:
        """The sensor reads this period's true observations (n, full layout)
        (:func:`crane_gym.fast.conditions.after`)."""
        r = self._reading
        compiled.after(
            np.asarray(true_obs, dtype=np.float32),
            self._active,
            self._z,
            r.first,
            r.noise_cols,
            r.noise_sigma,
            r.length_cols,
            r.bias,
            r.angle_cols,
            0.5 * r.jump,
            0.5 * r.band,
            r.held,
            r.quantum,
            r.high,
            r.readings,
            r.picked,
            r.measured,
            r.work,
        )

    # -- what faces read ---------------------------------------------------------------------------
    def observation(self) -> NDArray[np.float32]:
        """The observations, (n, len(names)), float32."""
        return self._reading.measured.copy()

    def truth_plant(self, rows: Any = None) -> Any:
        """The true plant of the cranes ``rows`` (all by default): the nominal one without
        ``randomize``, else :class:`~crane_gym.models.plant.RowPlants` of theirs."""
        if self.plants is None:
            return self.nominal
        from crane_gym.models.plant import RowPlants

        index = np.arange(self.n) if rows is None else np.atleast_1d(rows)
        chosen = [self.plants[i] for i in index.tolist()]
        return chosen[0] if len(chosen) == 1 else RowPlants(chosen, self._randomized.stacked(index))
