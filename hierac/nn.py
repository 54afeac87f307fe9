"""Network pieces every algorithm shares: the hidden-layer MLP, layer initialisation, numpy views of the
weights for fast acting, gradient-norm clipping, and torch's thread count."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import cast

import numpy as np
import torch
from torch import nn

ACTIVATIONS = {"tanh": torch.tanh, "relu": torch.relu}
_NUMPY_ACTIVATIONS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "tanh": np.tanh,
    "relu": lambda x: np.maximum(x, 0.0),
}


def init_layer(layer: nn.Linear, gain: float) -> nn.Linear:
    """Orthogonal weights with the given gain, zero bias (PPO details #2)."""
    nn.init.orthogonal_(layer.weight, gain)
    nn.init.zeros_(layer.bias)
    return layer


def numpy_view(layer: nn.Linear) -> tuple[np.ndarray, np.ndarray]:
    """``(W.T, b)`` as numpy views of the layer's parameters, so ``x @ W.T + b`` is the layer. Views, not
    copies: they follow optimiser steps and ``load_state_dict``, which update parameters in place."""
    return layer.weight.detach().numpy().T, layer.bias.detach().numpy()


class MLP(nn.Module):
    """Hidden layers only (orthogonal init, gain sqrt 2); the output width is ``sizes[-1]`` (or ``in_dim``).

    The forward calls the functional ops directly instead of one submodule per layer: at rollout batch sizes
    the per-module call overhead is most of the cost (measured with benchmarks/throughput.py --profile).
    """

    def __init__(self, in_dim: int, sizes: tuple[int, ...], activation: str):
        super().__init__()
        self.layers = nn.ModuleList()
        for size in sizes:
            self.layers.append(init_layer(nn.Linear(in_dim, size), 2**0.5))
            in_dim = size
        self.activation_name = activation
        self.activation = ACTIVATIONS[activation]
        self.out_dim = in_dim

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for layer in cast("Sequence[nn.Linear]", self.layers):  # a ModuleList of Linear layers only
            x = self.activation(nn.functional.linear(x, layer.weight, layer.bias))
        return x

    def numpy_forward(self) -> Callable[[np.ndarray], np.ndarray]:
        """The same MLP as a numpy function, on views of the weights."""
        layers = [numpy_view(layer) for layer in cast("Sequence[nn.Linear]", self.layers)]
        activation = _NUMPY_ACTIVATIONS[self.activation_name]

        def forward(x: np.ndarray) -> np.ndarray:
            for weight, bias in layers:
                x = activation(x @ weight + bias)
            return x

        return forward


def clip_grad_norm(params: Sequence[torch.Tensor], max_norm: float) -> torch.Tensor:
    """Scale the gradients so that their global L2 norm is at most ``max_norm``; returns the norm before.
    ``torch.nn.utils.clip_grad_norm_`` computes the same; this one-norm-over-a-concatenation version takes
    half its time on these small networks (``python benchmarks/micro.py`` compares the two)."""
    grads = [p.grad for p in params if p.grad is not None]
    norm = torch.linalg.vector_norm(torch.cat([g.reshape(-1) for g in grads]))
    scale = (max_norm / (norm + 1e-6)).clamp(max=1.0)
    for g in grads:
        g.mul_(scale)
    return norm


@contextmanager
def torch_threads(n: int) -> Iterator[None]:
    """``torch.set_num_threads(n)`` inside the block, restored after: the small networks here run fastest on
    one thread, and extra threads spin against the envs on a loaded machine."""
    previous = torch.get_num_threads()
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(previous)
