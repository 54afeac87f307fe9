"""Env handling shared by training, evaluation and the baselines: resolving what the user passed into a
gymnasium vector env with an explicit autoreset mode, and reading episode ends from its infos."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from copy import deepcopy
from pathlib import Path
from typing import Any, NamedTuple, Protocol, TypeVar

import gymnasium as gym
import numpy as np
from gymnasium.vector import AsyncVectorEnv, AutoresetMode, SyncVectorEnv, VectorEnv
from gymnasium.vector.utils import concatenate, iterate

from hierac.errors import EnvOutputError, NonFiniteError, ObservationSpaceError
from hierac.inference import infer_tree
from hierac.observations import ObsEncoder
from hierac.spaces import Codec, make_codec
from hierac.tree import ActionTree, load_tree

EnvLike = str | Callable[[], gym.Env] | gym.Env | VectorEnv


class _EnvCountConfig(Protocol):
    """A config with ``n_envs`` (HPPOConfig, BaselineConfig)."""

    @property
    def n_envs(self) -> int: ...
    @property
    def model_fields_set(self) -> set[str]: ...
    def model_dump(self) -> dict[str, Any]: ...


EnvCountConfigT = TypeVar("EnvCountConfigT", bound=_EnvCountConfig)


class Setup(NamedTuple):
    """What a trainer needs from the user's tree and env, checked against each other."""

    envs: VectorEnv
    owns_envs: bool  # hierac made the vector env and closes it
    tree: ActionTree
    codec: Codec
    obs_size: int
    name: str  # the env's name for messages
    observations: ObsEncoder  # flattens the env's observations (Box, Discrete, Tuple, Dict, ...)


def setup(
    tree: ActionTree | dict | str | Path | None,
    env: EnvLike,
    n_envs: int,
    vectorization: str = "sync",
    codec: str | type[Codec] | None = None,
) -> Setup:
    """Make the vector env, load (or infer) the tree and pick the codec; a mismatch raises before any step.

    Raises:
        TreeSpaceMismatch: the tree does not fit the env's action space.
        ObservationSpaceError: the observation space cannot be flattened (see :mod:`hierac.observations`).
    """
    envs, owned = make_vector_env(env, n_envs, vectorization)
    name = env_name(env)
    try:
        observations = observation_encoder(envs.single_observation_space, name)
        space = envs.single_action_space
        tree = infer_tree(space, name=name) if tree is None else load_tree(tree)
        return Setup(envs, owned, tree, make_codec(tree, space, codec), observations.size, name, observations)
    except Exception:
        if owned:
            envs.close()
        raise


def observation_encoder(space: gym.Space, env: str) -> ObsEncoder:
    """The encoder that flattens an env's observations; an error naming the env if there is none."""
    try:
        return ObsEncoder.for_space(space)
    except ObservationSpaceError as exc:
        raise ObservationSpaceError(f"env {env!r}: {exc}") from None


def env_name(env: EnvLike) -> str:
    """A readable name for messages: the env id where there is one."""
    if isinstance(env, str):
        return env
    spec = getattr(env, "spec", None)
    if isinstance(spec, gym.envs.registration.EnvSpec):
        return spec.id
    return getattr(env, "__name__", type(env).__name__)


class SameStepSyncVectorEnv(SyncVectorEnv):
    """gymnasium's ``SyncVectorEnv`` in ``AutoresetMode.SAME_STEP`` with a leaner ``step``: the same
    observations, rewards, flags and infos (``final_obs``, ``final_info`` and every ``_key`` mask, built by
    the same ``_add_info``), without the per-env checks of the other autoreset modes, the merging of empty
    infos and the deep copy of the observation array (a Tuple or Dict observation is still deep-copied).
    ``python benchmarks/micro.py`` times both on 8 CartPole-v1 envs.
    """

    def __init__(self, env_fns: list[Callable[[], gym.Env]]):
        super().__init__(env_fns, autoreset_mode=AutoresetMode.SAME_STEP)
        for i, made in enumerate(self.envs):
            if isinstance(made, VectorEnv):  # it would pass as one env and fail at its first batch of rewards
                self.close()
                raise TypeError(
                    f"the env callable returned a VectorEnv ({env_name(made)!r}) for env {i}; pass the VectorEnv "
                    "itself as env, or a callable that returns one gymnasium.Env"
                )
        space = self.single_observation_space
        self._obs_shape = space.shape if isinstance(space, gym.spaces.Box) else None

    def _check(self, i: int, obs: Any, reward: Any) -> None:
        """An env's reward is a number (the loops check that it is finite) and its Box observation has the space's
        shape and a numeric dtype: checked here, where the env index is known, instead of failing inside numpy."""
        value = np.asarray(reward)
        if value.ndim != 0 or value.dtype.kind not in "biuf":
            raise EnvOutputError(f"env {i} ({env_name(self.envs[i])!r}) returned the reward {reward!r}: not a number")
        if self._obs_shape is not None:
            array = np.asarray(obs)
            if array.shape != self._obs_shape or not (np.issubdtype(array.dtype, np.number) or array.dtype == bool):
                raise EnvOutputError(
                    f"env {i} ({env_name(self.envs[i])!r}) returned an observation of shape {array.shape} and dtype "
                    f"{array.dtype}; its observation space is {self.single_observation_space!r}"
                )

    def reset(self, *, seed=None, options=None):
        envs = self.envs
        self.envs = [_CheckedReset(env, i) for i, env in enumerate(envs)]  # only gymnasium's reset loop sees them
        try:
            return super().reset(seed=seed, options=options)
        finally:
            self.envs = envs

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        infos: dict[str, Any] = {}
        rewards, terminations, truncations = self._rewards, self._terminations, self._truncations
        for i, (env, action) in enumerate(zip(self.envs, iterate(self.action_space, actions))):
            out = env.step(action)
            if not (isinstance(out, tuple) and len(out) == 5):
                raise _old_api_error(env, i, "step()", out, "(obs, reward, terminated, truncated, info)")
            obs, reward, terminated, truncated, info = out
            self._check(i, obs, reward)
            rewards[i], terminations[i], truncations[i] = reward, terminated, truncated
            if terminated or truncated:
                infos = self._add_info(infos, {"final_obs": obs, "final_info": info}, i)
                obs, info = _checked_reset(env, i)
            self._env_obs[i] = obs
            if info:
                infos = self._add_info(infos, info, i)
        self._observations = concatenate(self.single_observation_space, self._env_obs, self._observations)
        obs = self._observations
        obs = obs.copy() if isinstance(obs, np.ndarray) else deepcopy(obs)  # a Tuple or Dict observation: nested
        return obs, rewards.copy(), terminations.copy(), truncations.copy(), infos


def _checked_reset(env: gym.Env, index: int, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
    """``env.reset(**kwargs)``, refusing any result but gymnasium's ``(obs, info)``."""
    out = env.reset(**kwargs)
    if not (isinstance(out, tuple) and len(out) == 2 and isinstance(out[1], dict)):
        raise _old_api_error(env, index, "reset()", out, "(obs, info)")
    return out


class _CheckedReset:
    """An env as gymnasium's reset loop sees it: its ``reset`` is :func:`_checked_reset`."""

    def __init__(self, env: gym.Env, index: int):
        self.env, self.index = env, index

    def reset(self, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
        return _checked_reset(self.env, self.index, **kwargs)


def _old_api_error(env: gym.Env, index: int, call: str, out: Any, expected: str) -> EnvOutputError:
    got = f"a tuple of {len(out)}" if isinstance(out, tuple) else f"a value of type {type(out).__name__}"
    return EnvOutputError(
        f"env {index} ({env_name(env)!r}) returned {got} from {call}; a gymnasium env returns {expected}. An env "
        "written for the old gym API (reset() -> obs, step() -> (obs, reward, done, info)) needs a compatibility "
        "wrapper, such as shimmy's GymV21CompatibilityV0 or GymV26CompatibilityV0"
    )


# hierac's own env namespaces and the module that registers each, so that their ids work without an import
OWN_NAMESPACES = {"hierac_envs": "hierac_envs", "hierac_synthetic": "hierac.synthetic"}


def make_env(env_id: str, **kwargs: Any) -> gym.Env:
    """``gymnasium.make(env_id, **kwargs)``, first registering the id's namespace where it is one of hierac's
    own."""
    namespace = env_id.split("/", 1)[0] if "/" in env_id else None
    if namespace in OWN_NAMESPACES:
        importlib.import_module(OWN_NAMESPACES[namespace])
    return gym.make(env_id, **kwargs)


def make_vector_env(env: EnvLike, n_envs: int, vectorization: str = "sync") -> tuple[VectorEnv, bool]:
    """A vector env of ``n_envs`` copies of ``env``, and whether hierac made it (and so should close it).

    Envs that hierac makes use ``AutoresetMode.SAME_STEP``: the final observation of an episode arrives in
    ``info["final_obs"]`` and no extra reset transition is ever produced. A ``VectorEnv`` passed in is used as
    it is, in ``NEXT_STEP`` or ``SAME_STEP`` mode.

    Args:
        env: an env id, a zero-argument callable returning an env, a ``gymnasium.Env`` (copied through its
            ``spec`` when ``n_envs > 1``), or a ``gymnasium.vector.VectorEnv``.
    """
    if isinstance(env, VectorEnv):
        mode = env.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)
        if mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(
                f"vector env {env_name(env)!r} has autoreset mode {mode}; hierac needs NEXT_STEP or SAME_STEP"
            )
        return env, False
    if isinstance(env, str):
        fns = [lambda: make_env(env)] * n_envs
    elif isinstance(env, gym.Env):
        spec = env.spec
        if n_envs > 1 and spec is None:
            raise ValueError(
                f"{n_envs} copies of env {env_name(env)!r} are needed but it has no spec to copy it from; "
                "pass an env id or a zero-argument callable instead, or n_envs=1"
            )
        fns = [lambda: env] + ([] if spec is None else [lambda: gym.make(spec)] * (n_envs - 1))
    elif callable(env):
        fns = [env] * n_envs
    else:
        raise TypeError(f"env must be an env id, a callable, a gymnasium.Env or a VectorEnv; got {type(env).__name__}")
    if vectorization == "async" and n_envs > 1:
        return AsyncVectorEnv(fns, autoreset_mode=AutoresetMode.SAME_STEP), True
    return SameStepSyncVectorEnv(fns), not isinstance(env, gym.Env)


def sized_config(config: EnvCountConfigT, envs: VectorEnv, name: str) -> EnvCountConfigT:
    """``config`` with ``n_envs`` set to the vector env's ``num_envs``: a ``VectorEnv`` passed in decides how
    many envs there are. A config that sets another ``n_envs`` explicitly is refused before any step."""
    if config.n_envs == envs.num_envs:
        return config
    if "n_envs" in config.model_fields_set:
        raise ValueError(
            f"config n_envs={config.n_envs}, but the vector env {name!r} has num_envs={envs.num_envs}; "
            "leave n_envs unset to use the vector env's size, or pass a vector env of that size"
        )
    return type(config)(**{**config.model_dump(), "n_envs": envs.num_envs})


def autoreset_mode(envs: VectorEnv) -> AutoresetMode:
    return envs.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP)


def check_finite(what: str, values: np.ndarray, env: str, step: int) -> None:
    """Raise :class:`NonFiniteError` naming the env and the offending entries if ``values`` is not finite."""
    finite = np.isfinite(values)
    if not finite.all():
        bad = np.argwhere(~finite)[:5].tolist()
        raise NonFiniteError(
            f"env {env!r} returned a non-finite {what} at step {step} (indices [env, ...] {bad}); "
            "hierac does not train on NaN or inf: fix the env or wrap it"
        )


def episode_success(info: dict[str, Any], done: np.ndarray, mode: AutoresetMode) -> np.ndarray | None:
    """``info["success"]`` of the envs whose episode ended at this step; None if the env does not report it."""
    source = info.get("final_info", {}) if mode == AutoresetMode.SAME_STEP else info
    success = source.get("success")
    if success is None:
        return None
    present = source.get("_success", np.ones(done.shape, dtype=bool))
    return np.asarray(success, dtype=bool) & present & done
