"""A GIF of one greedy episode, each frame captioned with the step, the chosen action and its parameters.

The bundled envs already draw the last action into their ``rgb_array`` frames; the caption strip under each
frame spells it out: the path through the tree (``ball > kick``), the parameter values the env received
(rescaled to their bounds and clipped), the step's reward and the return so far. Needs pillow (a dependency
of matplotlib: ``pip install 'hierac[plot]'``).
"""

from __future__ import annotations

import functools
from pathlib import Path
from typing import Any, cast

import numpy as np

from hierac.agent import BaseAgent
from hierac.api import load_agent
from hierac.errors import MissingDependency
from hierac.spaces import Layout
from hierac.tree import ContinuousNode, ProductNode
from hierac.vector import make_env

CAPTION_PAD = 5  # pixels around the caption text
FONT_SIZE = 13  # pixels, pillow's built-in font
LINE_HEIGHT = 17  # pixels per caption line
CAPTION_LINES = 2


def describe_action(layout: Layout, discrete: np.ndarray, continuous: np.ndarray) -> tuple[str, dict[str, float]]:
    """The executed path (option names joined by `` > ``; a product node's children as ``key=choice`` joined by
    `` + ``, in brackets below a choice) and the parameters on it, rescaled to their bounds.

    ``discrete`` and ``continuous`` are one flat row of a codec's :meth:`~hierac.spaces.Codec.decode`.
    """
    params: dict[str, float] = {}

    def walk(index: int | None) -> str:
        if index is None:
            return ""
        node = layout.nodes[index].node
        if isinstance(node, ContinuousNode):
            values = layout.scale(index, continuous[layout.slices[index]])
            params.update({name: float(v) for name, v in zip(node.params, values)})
            return ""
        if isinstance(node, ProductNode):  # every child acts
            parts = [(key, walk(child)) for key, child in zip(node.children, layout.children[index])]
            return " + ".join(f"{key}={sub}" if sub else key for key, sub in parts)
        choice = int(discrete[layout.column[index]])
        rest = walk(layout.children[index][choice])
        rest = f"({rest})" if " + " in rest else rest
        return " > ".join(filter(None, [list(node.options)[choice], rest]))

    return walk(0), params


def caption(step: int, action: str, params: dict[str, float], reward: float | None, total: float) -> list[str]:
    """The caption lines of one frame."""
    if reward is None:
        return ["step 0: reset", f"return {total:.3f}"]
    values = "  ".join(f"{name}={value:.3g}" for name, value in params.items())
    return [f"step {step}: {action}  {values}".rstrip(), f"reward {reward:+.3f}   return {total:.3f}"]


@functools.cache
def _font() -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=FONT_SIZE)  # scalable where pillow has FreeType
    except (TypeError, OSError):
        return ImageFont.load_default()


def _with_caption(frame: np.ndarray, lines: list[str]) -> Any:
    """The frame with a white caption strip underneath, as a palette image ready for the GIF."""
    from PIL import Image, ImageDraw

    height, width = frame.shape[:2]
    strip = 2 * CAPTION_PAD + LINE_HEIGHT * CAPTION_LINES
    image = Image.new("RGB", (width, height + strip), "white")
    image.paste(Image.fromarray(np.ascontiguousarray(frame[..., :3], dtype=np.uint8)), (0, 0))
    draw = ImageDraw.Draw(image)
    for i, line in enumerate(lines[:CAPTION_LINES]):
        draw.text((CAPTION_PAD, height + CAPTION_PAD + i * LINE_HEIGHT), line, fill="black", font=_font())
    # GIF frames are paletted (1 byte a pixel); the envs draw few flat colours, so the fast quantizer is exact
    return image.quantize(256, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)


def render_episode(
    agent: BaseAgent | str | Path,
    env_id: str,
    out_gif: str | Path,
    seed: int = 0,
    max_steps: int | None = None,
    fps: int = 10,
) -> dict[str, Any]:
    """Run one greedy episode in ``gym.make(env_id, render_mode="rgb_array")`` and write it as an animated GIF.

    Args:
        agent: a trained agent, or the path of a saved one.
        env_id: a registered env id (hierac's own, ``hierac_envs/...``, need no import).
        out_gif: the GIF to write (its folder is created).
        seed: the episode's reset seed.
        max_steps: stop after this many steps even if the episode goes on (default: the env's own limit).
        fps: frames per second of the GIF.

    Returns:
        ``frames`` (reset frame included), ``steps``, ``return``, ``success`` (None if the env does not report
        ``info["success"]`` or ``max_steps`` cut the episode short) and ``path``.
    """
    try:
        import PIL  # noqa: F401
    except ImportError:
        raise MissingDependency("rendering a GIF needs pillow: pip install 'hierac[plot]'") from None
    agent = load_agent(agent) if isinstance(agent, (str, Path)) else agent
    env = make_env(env_id, render_mode="rgb_array")
    try:
        codec = agent.codec_for(env.action_space)
        obs, info = env.reset(seed=seed)
        frames = [_with_caption(cast(np.ndarray, env.render()), caption(0, "", {}, None, 0.0))]
        total, step, done, success = 0.0, 0, False, None
        while not done and (max_steps is None or step < max_steps):
            row = agent.codec.decode(agent.act(obs, info))  # the agent's own convention, then the env's
            action = codec.encode(*row)
            path, params = describe_action(codec.layout, *row)
            obs, reward, terminated, truncated, info = env.step(action)
            step, total, done = step + 1, total + float(reward), terminated or truncated
            frames.append(
                _with_caption(cast(np.ndarray, env.render()), caption(step, path, params, float(reward), total))
            )
            success = bool(info["success"]) if done and "success" in info else None
    finally:
        env.close()
    out = Path(out_gif)
    out.parent.mkdir(parents=True, exist_ok=True)
    frames[0].save(out, save_all=True, append_images=frames[1:], duration=round(1000 / fps), loop=0)
    return {"frames": len(frames), "steps": step, "return": total, "success": success, "path": out}
