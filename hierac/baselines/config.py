"""Configs of the baselines: frozen pydantic models sharing :class:`BaselineConfig`, with documented defaults.

Where the papers fix a value it is the default: replay buffer 10,000 and batches of 32 (Fan et al. 2019 for DQN
and DDPG), hidden sizes (256, 256, 128, 64) for every network (Fan et al. 2019), DDPG's soft-update rate 0.001
(Lillicrap et al. 2016). The two-network rates (Q 1e-3, parameters 1e-4; soft updates 0.01 and 0.001) are our
choice in the range P-DQN's and MP-DQN's authors use; the rest follows CleanRL and Stable-Baselines3 (DQN: Adam
1e-4, hard target copy every 500 updates, epsilon 1 -> 0.05 over the first 10% of training).
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from hierac.config import PAPER_HIDDEN_SIZES


class BaselineConfig(BaseModel):
    """What every off-policy baseline shares: replay, exploration, targets, networks, logging."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    # interaction and replay
    n_envs: int = Field(1, ge=1, description="Parallel envs (one sync vector env); every step adds n_envs transitions.")
    buffer_size: int = Field(10_000, ge=1, description="Replay buffer capacity in transitions (the paper's).")
    batch_size: int = Field(32, ge=1, description="Transitions per gradient step (the paper's).")
    learning_starts: int = Field(1_000, ge=0, description="Env steps before the first gradient step.")
    train_freq: int = Field(1, ge=1, description="Env steps (summed over envs) per gradient step.")
    gamma: float = Field(0.99, ge=0, le=1, description="Discount factor.")
    # exploration: epsilon-greedy, a random option (uniform random parameters) with probability epsilon
    epsilon_start: float = Field(1.0, ge=0, le=1, description="Epsilon at the first step.")
    epsilon_end: float = Field(0.05, ge=0, le=1, description="Epsilon after the decay, and in stochastic acting.")
    exploration_fraction: float = Field(
        0.1, ge=0, le=1, description="Fraction of total_steps over which epsilon decays linearly to epsilon_end."
    )
    # optimisation
    learning_rate: float = Field(1e-4, gt=0, description="Adam learning rate of the Q-network (critic).")
    max_grad_norm: float | None = Field(10.0, gt=0, description="Global gradient-norm clip; None: no clip.")
    tau: float = Field(1.0, gt=0, le=1, description="Target update rate of the Q-network (1: hard copy).")
    target_update_interval: int = Field(500, ge=1, description="Gradient steps between target updates.")
    # network
    hidden_sizes: tuple[int, ...] = Field(PAPER_HIDDEN_SIZES, description="Hidden sizes of every network.")
    activation: Literal["relu", "tanh"] = Field("relu", description="Hidden activation.")
    # normalisation
    norm_obs: bool = Field(False, description="Running observation normalisation (clipped), saved with the agent.")
    obs_clip: float = Field(10.0, gt=0, description="Clip of normalised observations.")
    # runtime
    log_interval: int = Field(1_000, ge=1, description="Env steps between rows of agent.history (and on_update).")
    torch_threads: int = Field(1, ge=1, description="torch.set_num_threads during training (1 is fastest here).")

    @model_validator(mode="after")
    def _enough_to_sample(self) -> BaselineConfig:
        if self.batch_size > self.buffer_size:
            raise ValueError(f"batch_size = {self.batch_size} is larger than buffer_size = {self.buffer_size}")
        return self


class DQNConfig(BaselineConfig):
    """Double DQN on the discretised tree (see :mod:`hierac.baselines.discretise` for the grid).

    ``grid_sizes`` maps a parameter name (``"direction"``) or a node-qualified one (``"dash.direction"``, which
    wins) to its number of grid values. A parameter not named there takes the paper's size for the bundled
    trees (:data:`~hierac.baselines.discretise.PAPER_GRIDS`, by tree name: 16, 23, 30 and 104 actions for
    Catching Point, Moving, Chase and Attack and Half Field Football), else ``default_grid_size``.
    """

    grid_sizes: dict[str, int] = Field(default_factory=dict, description="Grid values per parameter name.")
    default_grid_size: int = Field(11, ge=1, description="Grid values of a parameter named nowhere else.")
    grid_spacing: Literal["centres", "endpoints"] = Field(
        "centres",
        description="'centres': the centres of n equal bins (n distinct angles on a circle); "
        "'endpoints': n values from low to high inclusive.",
    )
    double: bool = Field(True, description="Double DQN: the online network picks the next action, the target rates it.")

    @model_validator(mode="after")
    def _positive_grids(self) -> DQNConfig:
        bad = {k: v for k, v in self.grid_sizes.items() if v < 1}
        if bad:
            raise ValueError(f"grid_sizes must be >= 1, got {bad}")
        return self


class ParamActorConfig(BaselineConfig):
    """What P-DQN, MP-DQN and PA-DDPG share: a second network for the parameters, with its own rates."""

    learning_rate: float = Field(1e-3, gt=0, description="Adam learning rate of the Q-network (critic).")
    actor_learning_rate: float = Field(1e-4, gt=0, description="Adam learning rate of the parameter (actor) network.")
    tau: float = Field(0.01, gt=0, le=1, description="Soft target update rate of the Q-network (critic).")
    actor_tau: float = Field(0.001, gt=0, le=1, description="Soft target update rate of the actor.")
    target_update_interval: int = Field(1, ge=1, description="Gradient steps between target updates.")


class PDQNConfig(ParamActorConfig):
    """P-DQN (Xiong et al. 2018): parameter network x(s), Q-network Q(s, x) over all parameters."""


class MPDQNConfig(PDQNConfig):
    """MP-DQN (Bester et al. 2019): P-DQN with the multi-pass Q-network; the same hyper-parameters."""


class PADDPGConfig(ParamActorConfig):
    """PA-DDPG (Hausknecht and Stone 2016): DDPG over action scores and all parameters."""

    tau: float = Field(0.001, gt=0, le=1, description="Soft target update rate of the critic (DDPG's).")
    inverting_gradients: bool = Field(
        True, description="Bound the actor's linear outputs by inverting gradients; False: tanh outputs instead."
    )
