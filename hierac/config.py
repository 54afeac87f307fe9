"""H-PPO configuration: one frozen pydantic model with documented defaults."""

from __future__ import annotations

import difflib
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Literal, TypeVar, overload

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic.json_schema import JsonDict

PAPER_HIDDEN_SIZES = (256, 256, 128, 64)
PER_NODE: JsonDict = {"per_node": True}  # json_schema_extra of fields that may be a {node_name: value} dict


class HPPOConfig(BaseModel):
    """Hyper-parameters of H-PPO. Defaults follow CleanRL's PPO where the paper is silent."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    # rollouts
    n_envs: int = Field(8, ge=1, description="Parallel envs in the rollout (one vector env).")
    n_steps: int = Field(128, ge=1, description="Steps per env per rollout; the batch is n_envs * n_steps.")
    vectorization: Literal["sync", "async"] = Field("sync", description="gymnasium vector env mode for own envs.")
    # optimisation
    learning_rate: float = Field(1e-3, gt=0, description="Adam learning rate.")
    anneal_lr: bool = Field(True, description="Anneal the learning rate linearly to 0 over training.")
    n_epochs: int = Field(4, ge=1, description="Passes over each rollout.")
    n_minibatches: int = Field(4, ge=1, description="Minibatches per epoch.")
    max_grad_norm: float = Field(0.5, gt=0, description="Global gradient-norm clip.")
    adam_eps: float = Field(1e-5, gt=0, description="Adam epsilon (PPO details #3).")
    # objective
    gamma: float = Field(0.99, ge=0, le=1, description="Discount factor.")
    gae_lambda: float = Field(0.95, ge=0, le=1, description="GAE lambda.")
    clip_coef: float = Field(0.2, gt=0, description="PPO ratio clip epsilon.")
    clip_vloss: bool = Field(False, description="Clip the value loss like the ratio (off by default).")
    norm_adv: bool = Field(True, description="Normalise advantages per minibatch.")
    vf_coef: float = Field(0.5, ge=0, description="Weight of the value loss.")
    ent_coef: float | dict[str, float] = Field(
        0.0,
        description="Entropy bonus weight: one number for every node, or {node_name: weight} (others 0).",
        json_schema_extra=PER_NODE,
    )
    anneal_ent: bool = Field(
        False, description="Anneal the entropy bonus linearly to 0 over training, so the policy can sharpen."
    )
    ent_stop_frac: float = Field(
        0.5,
        gt=0,
        le=1,
        description="From this fraction of training on, the entropy weights are late_ent_coef: by default half "
        "the run, where the floor of target_entropy has come down to 0.",
    )
    late_ent_coef: float | dict[str, float] = Field(
        -0.02,
        description="Entropy weight from ent_stop_frac on, like ent_coef (0: no bonus). A negative weight, the "
        "default, is a penalty that sharpens the policy, so that the greedy policy it is evaluated with is the one "
        "it trained with.",
        json_schema_extra=PER_NODE,
    )
    target_entropy: tuple[float, float] | None = Field(
        (0.8, 0.0),
        description="Discrete nodes: the target of what pull_measure measures (1 for uniform), that each is pulled "
        "toward, going linearly from the first value at the start of training to the second at "
        "target_entropy_until, held from there: by default a stiff floor from 0.8 to 0 by half the run on the "
        "least likely open option (on a log scale, pull_measure), so every option is tried until the task takes "
        "off. None: no pull.",
    )
    entropy_ceiling: tuple[float, float] | None = Field(
        (1.0, 1.0),
        description="Discrete nodes: a ceiling on what pull_measure measures, going linearly from the first value "
        "to the second at entropy_ceiling_until, while target_entropy is the floor: the pull acts only "
        "outside [floor, ceiling] (a ceiling below the floor is the floor), so a node that explores more than "
        "the floor is left free. The default (1, 1) leaves the floor alone: a node is pulled up when it explores "
        "less than the floor, never down, and from target_entropy_until on (the floor 0) not at all. None: each "
        "node is pulled toward target_entropy itself (results/tuning.md compares them). Unused without "
        "target_entropy.",
    )
    target_entropy_until: float = Field(
        0.5,
        gt=0,
        le=1,
        description="Fraction of training at which target_entropy (and entropy_ceiling, unless "
        "entropy_ceiling_until is set) reaches its second value, held from there on.",
    )
    entropy_ceiling_until: float | None = Field(
        None,
        gt=0,
        le=1,
        description="Fraction of training at which entropy_ceiling reaches its second value; None: "
        "target_entropy_until, as the floor.",
    )
    entropy_pull: float = Field(
        10.0,
        ge=0,
        description="Weight of the pull: entropy_pull / 2 * d^2 per discrete node, d the distance of what pull_measure "
        "measures to [target_entropy, entropy_ceiling] (to target_entropy without a ceiling).",
    )
    pull_measure: Literal["entropy", "least_option", "least_option_log", "least_used_log", "least_used_gated"] = Field(
        "least_option_log",
        description="What the pull on a discrete node measures: 'entropy', its normalised entropy; "
        "'least_option', its least likely open option's probability times the number of open options (1 for "
        "uniform, 0 when an option is never taken). A floor on the entropy can be met by mixing some options "
        "while another is never tried; a floor f on the least option keeps every option's probability at least "
        "f over the number of open options, so that an f-part of the node's probability is uniform whatever its "
        "number of options. 'least_option_log', the default: log k / -log p_min for k open options and the "
        "least likely one's probability p_min, the least option on the log scale of the normalised entropy (1 for "
        "uniform): a floor f keeps p_min at least k^(-1/f), every option still tried, but a node of 256 options "
        "is held 25% uniform by the floor 0.8 where one of 3 is held 76% (results/tuning.md). 'least_used_log': "
        "the same over the node's use of its options instead of in each state, log K / -log s for the least used "
        "option's share s of the node's steps (its probability averaged over them): a node that chooses each "
        "option with certainty in states of its own meets the floor, one that never chooses an option does not "
        "(results/tuning.md, \"A floor on the options' use\"). 'least_used_gated': 'least_used_log' where it "
        "meets the floor, and where it does not, least_option_log's measure of the least used option, averaged "
        "over the steps where it was open, so the pull lifts that option in every state.",
    )
    ratio: Literal["per_node", "joint"] = Field(
        "per_node", description="'per_node': one clipped ratio per node (H-PPO); 'joint': one of the summed log-probs."
    )
    target_kl: float | None = Field(None, gt=0, description="Stop an update's epochs early past this approx-KL.")
    use_action_masks: bool = Field(
        True, description="Honour info['action_masks']; False ignores them (for measuring what masks add)."
    )
    # normalisation
    norm_obs: bool = Field(True, description="Running observation normalisation (clipped), saved with the agent.")
    obs_clip: float = Field(10.0, gt=0, description="Clip of normalised observations.")
    norm_reward: bool = Field(False, description="Scale rewards by a running std of the discounted return.")
    # network
    hidden_sizes: tuple[int, ...] = Field(
        (128, 128),
        description="Shared actor encoder MLP sizes: with (64, 64) whether Moving takes off depends on the seed "
        '(results/tuning.md, "Wider networks").',
    )
    critic_hidden_sizes: tuple[int, ...] | None = Field(None, description="Critic trunk sizes; None: as hidden_sizes.")
    share_encoder: bool = Field(False, description="Critic on the actor's encoder instead of its own trunk.")
    activation: Literal["tanh", "relu"] = Field("tanh", description="Hidden activation.")
    init_log_std: float = Field(
        -0.7, description="Initial log-std of Gaussian heads (normalised [-1, 1] space): std 0.5 (arXiv 2006.05990)."
    )
    state_std: bool = Field(
        True,
        description="Gaussian log-std from the state (a linear layer on the encoding): Adam moves one log-std "
        "parameter by about the learning rate per step, a layer's many weights move it far faster.",
    )
    min_std: float = Field(
        0.03,
        gt=0,
        description="Floor of a Gaussian head's std (normalised space, where the bounds are -1 and 1): exploration "
        "never collapses, and the late penalty stops there. A clipped ratio lets an update move a Gaussian's mean "
        "by about its std, so at 0.01 a mean carried off its targets crawls back, if at all; at 0.05 the samples "
        "are too coarse for a task's most precise parameter (results/tuning.md).",
    )
    max_std: float | None = Field(
        1.0,
        gt=0,
        description="Cap of a Gaussian head's std (normalised space, where the bounds are -1 and 1); None: no cap. "
        "Past it, samples pile up at both bounds while the greedy action, the mean, lies between them.",
    )
    mean_bound_coef: float = Field(
        0.0,
        ge=0,
        description="Weight of a penalty on Gaussian means past their bounds by more than mean_bound_margin of "
        "their stds (the squared distance in the normalised space, over the node's active steps): every sample "
        "of a mean past a bound is clipped onto it, so those samples carry no signal back inside and the mean "
        "drifts on (on Goal a shot's mean sat past the post, every shot at it). 0, the default: no penalty; at 3 "
        "Goal and Moving gained and Hard Move lost 4-5 points, its option head choosing worse "
        '(results/tuning.md, "A penalty on means past their bounds").',
    )
    mean_bound_margin: float = Field(
        1.0,
        ge=0,
        description="How far past a bound, in its own stds, a Gaussian mean may sit before mean_bound_coef's "
        "penalty acts: a mean k stds past a bound still sends a share Phi(-k) of its samples inside it (half at 0, "
        "16% at 1), so a parameter whose best value is the bound (a full-power kick, a full leap) is not held "
        "off it, while one whose best value is inside keeps exploring there. At 0, Platform and Half Field "
        "Football each lost a seed (results/tuning.md).",
    )
    mean_bound_encoder: bool = Field(
        False,
        description="Whether mean_bound_coef's penalty also moves the shared encoder (True) or only each Gaussian "
        "head's mean layer (False, the default): through the encoder it reaches the option heads that read it, "
        "and on Hard Move, whose best forces lie on their bounds, it changed the option chosen (results/tuning.md, "
        '"The bound penalty on the heads alone").',
    )
    # runtime
    torch_threads: int = Field(1, ge=1, description="torch.set_num_threads during training (1 is fastest here).")

    @model_validator(mode="after")
    def _batch_divides(self) -> HPPOConfig:
        if self.batch_size < self.n_minibatches:
            raise ValueError(
                f"n_envs * n_steps = {self.batch_size} is smaller than n_minibatches = {self.n_minibatches}"
            )
        for key in ("target_entropy", "entropy_ceiling"):
            value = getattr(self, key)
            if value is not None and not all(0 <= f <= 1 for f in value):
                raise ValueError(f"{key} {value} must be two fractions in [0, 1] (or None)")
        if self.max_std is not None and self.max_std <= self.min_std:
            raise ValueError(f"max_std {self.max_std} must be above min_std {self.min_std} (or None: no cap)")
        return self

    @property
    def batch_size(self) -> int:
        """Transitions per rollout."""
        return self.n_envs * self.n_steps

    @classmethod
    def paper(cls, **overrides: Any) -> HPPOConfig:
        """The paper's network: hidden sizes (256, 256, 128, 64) for actor and critic."""
        return cls(hidden_sizes=PAPER_HIDDEN_SIZES, **overrides)


def check_node_keys(config: BaseModel, node_names: Sequence[str], tree: str = "the tree") -> None:
    """Check that every per-node setting of ``config`` (a field marked with ``PER_NODE`` whose value is a dict)
    names only nodes of the tree.

    Raises:
        ValueError: naming the config key, the unknown nodes and the tree's nodes.
    """
    for key, field in type(config).model_fields.items():
        value = getattr(config, key)
        if not (isinstance(field.json_schema_extra, dict) and field.json_schema_extra.get("per_node")):
            continue
        if isinstance(value, dict) and (unknown := [name for name in value if name not in node_names]):
            raise ValueError(
                f"config key {key!r} names node(s) {unknown} that {tree} does not have; "
                f"its nodes are {list(node_names)}"
            )


def saved_config(fields: dict[str, Any]) -> dict[str, Any]:
    """The fields of a config saved with an agent or a run folder (every field of its time), read today: a
    saved config without ``state_std`` predates it, and its Gaussian heads had one log-std parameter; one
    without ``target_entropy`` trained with no entropy pull, one without ``entropy_ceiling`` with a pull toward
    the target, one without ``max_std`` with no cap on a Gaussian's std, one without ``pull_measure`` with the
    pull on the entropy, one without ``ent_stop_frac`` or ``late_ent_coef`` with ent_coef to the end, one without
    ``mean_bound_coef`` with no penalty on Gaussian means past their bounds, one with that penalty on but without
    ``mean_bound_margin`` with it from the bound itself, one without ``mean_bound_encoder`` with it through the
    encoder (without the penalty the margin and the encoder's part are unused: today's)."""
    before = {"state_std": False, "target_entropy": None, "entropy_ceiling": None, "max_std": None,
              "pull_measure": "entropy", "ent_stop_frac": 1.0, "late_ent_coef": 0.0,
              "mean_bound_coef": 0.0}  # fmt: skip
    if fields.get("mean_bound_coef", 0.0) > 0:
        before["mean_bound_margin"] = 0.0
        before["mean_bound_encoder"] = True
    return {**before, **fields}


def config_changes(fields: dict[str, Any]) -> str:
    """``HPPOConfig(key=value, ...)``: the fields of a saved config (read by :func:`saved_config`) that differ
    from today's defaults, the way a report names what a cell trained with."""
    defaults = HPPOConfig().model_dump(mode="json")
    changed = ", ".join(f"{k}={v!r}" for k, v in saved_config(fields).items() if defaults.get(k) != v)
    return f"HPPOConfig({changed})"


ConfigT = TypeVar("ConfigT", bound=BaseModel)


@overload
def load_config(config: BaseModel | dict[str, Any] | str | Path | None) -> HPPOConfig: ...
@overload
def load_config(config: BaseModel | dict[str, Any] | str | Path | None, cls: type[ConfigT]) -> ConfigT: ...
def load_config(config: BaseModel | dict[str, Any] | str | Path | None, cls: type[BaseModel] = HPPOConfig) -> BaseModel:
    """A ``cls`` (default :class:`HPPOConfig`) from a config of that class, a dict, a YAML path, or None
    (the defaults).

    Raises:
        ValueError: unknown keys or bad values, naming each field; or a config of another class.
        FileNotFoundError: the YAML path does not exist.
    """
    if config is None:
        return cls()
    if isinstance(config, BaseModel):
        if type(config) is not cls:
            raise ValueError(f"expected a {cls.__name__} (or a dict or YAML path), got a {type(config).__name__}")
        return config
    origin = "dict"
    if isinstance(config, (str, Path)):
        path = Path(config)
        if not path.is_file():
            raise FileNotFoundError(f"config file not found: {path}")
        config, origin = yaml.safe_load(path.read_text()) or {}, str(path)
    try:
        return cls.model_validate(config)
    except ValidationError as exc:
        lines = [
            f"  {'.'.join(map(str, e['loc'])) or 'config'}: {e['msg']}{_close_field(cls, e)}" for e in exc.errors()
        ]
        raise ValueError(f"invalid {cls.__name__} ({origin}):\n" + "\n".join(lines)) from None


def _close_field(cls: type[BaseModel], error: Any) -> str:
    """For an unknown top-level key, the field names it is close to (a typo's likely meaning)."""
    if error["type"] != "extra_forbidden" or len(error["loc"]) != 1:
        return ""
    close = difflib.get_close_matches(str(error["loc"][0]), list(cls.model_fields), n=3, cutoff=0.6)
    return f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
