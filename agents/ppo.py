"""A trained PPO policy as a selector (the same ``predict`` as every classic one)."""

from __future__ import annotations

import os
import pickle
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.base import ACCEPTANCE, Selector
from uavpath_env.envs.wide_env import ENV_IDS, make_env

__all__ = [
    "DEFAULT_POLICY",
    "action_nvec",
    "POLICY_12",
    "POLICY_ENT0",
    "POLICY_TUNED_LONG",
    "POLICY_WIDE",
    "POLICY_XLONG",
    "SHIPPED_POLICIES",
    "PPOSelector",
    "policy_probabilities",
    "resolve_policy",
    "resolve_policy_dir",
    "sample_action",
]

#: The policy shipped with the package, agent ``"PPO"``: the ``best/`` model of issue 24's
#: design ``mixed-tuned-long-lr1e-3lin-ent0-budgets``, seed 0 (trained at 1,000 and 5,000
#: evaluations an episode; its ``README.md`` gives the recipe; ``config.yaml`` and
#: ``run.json`` are that run's).
POLICIES_DIR = Path(__file__).resolve().parent / "policies"
DEFAULT_POLICY = POLICIES_DIR / "ppo-default"
#: The shipped 12-action policy (``UAVPath-v0``, the paper's design), agent ``"PPO-12"``.
POLICY_12 = POLICIES_DIR / "ppo-12"
#: The issue-12/20 ``UAVPathWide-v0`` policy (restarting refinement, generated terrain),
#: shipped as ``PPO`` before issue 24; agent ``"PPO-WIDE"``.
POLICY_WIDE = POLICIES_DIR / "ppo-wide"
#: Issue 24's first shipped policy (design ``mixed``: real-terrain crops in training,
#: scale-free entries, the env's default refine step size), agent ``"PPO-MIXED"``.
POLICY_MIXED = POLICIES_DIR / "ppo-mixed"
#: Issue 24's second shipped policy (design ``mixed-tuned-long``, seed 0: 180,000 steps),
#: shipped as ``PPO`` until a model of the design trained twice as long replaced it;
#: agent ``"PPO-TUNED-LONG"``.
POLICY_TUNED_LONG = POLICIES_DIR / "ppo-tuned-long"
#: Issue 24's third shipped policy (design ``mixed-tuned-xlong``, seed 2: 360,000 steps),
#: shipped as ``PPO`` until a model trained with a decaying learning rate and no entropy
#: bonus replaced it; agent ``"PPO-XLONG"``.
POLICY_XLONG = POLICIES_DIR / "ppo-xlong"
#: Issue 24's fourth shipped policy (design ``mixed-tuned-long-lr1e-3lin-ent0``, seed 2:
#: the learning rate decayed from 1e-3, no entropy bonus), shipped as ``PPO`` until a
#: model of the same recipe trained at both headline budgets replaced it; agent
#: ``"PPO-ENT0"``.
POLICY_ENT0 = POLICIES_DIR / "ppo-ent0"
#: Agent names of the shipped policies.
SHIPPED_POLICIES = {
    "PPO": DEFAULT_POLICY,
    "PPO-12": POLICY_12,
    "PPO-WIDE": POLICY_WIDE,
    "PPO-MIXED": POLICY_MIXED,
    "PPO-TUNED-LONG": POLICY_TUNED_LONG,
    "PPO-XLONG": POLICY_XLONG,
    "PPO-ENT0": POLICY_ENT0,
}


def resolve_policy(path: str | os.PathLike[str] | None) -> Path:
    """The model file of a policy: its ``.zip`` path.

    Accepts a run directory (its ``best/model.zip`` is preferred, then the
    final ``model.zip``), a folder with ``model.zip``, or a ``.zip`` file of
    any name; ``None`` is the shipped policy.  Statistics are read from
    ``vecnormalize.pkl`` beside the model file.
    """
    p = DEFAULT_POLICY if path is None else Path(path)
    if p.is_file():
        if p.suffix != ".zip":
            raise ValueError(f"PPO model must be a .zip file, got {p}")
        return p
    for cand in (p / "best", p):
        if (cand / "model.zip").is_file():
            return cand / "model.zip"
    raise ValueError(f"no PPO model found at {p} (expected model.zip or a run directory)")


def resolve_policy_dir(path: str | os.PathLike[str] | None) -> Path:
    """The folder of :func:`resolve_policy`'s model file."""
    return resolve_policy(path).parent


def _find_config(folder: Path) -> dict[str, Any]:
    """The run's ``config.yaml`` beside the model or one folder up (``{}`` if there is none).

    A config that cannot be read, is not a mapping, or has a ``masks``,
    ``normalize`` or ``acceptance`` of the wrong kind raises ``ValueError``.
    """
    for cand in (folder / "config.yaml", folder.parent / "config.yaml"):
        if not cand.is_file():
            continue
        try:
            data = yaml.safe_load(cand.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ValueError(f"policy config {cand} is malformed: {first}") from exc
        if data is None:
            data = {}
        if not isinstance(data, dict):
            raise ValueError(
                f"policy config {cand} is malformed: expected a mapping, got {type(data).__name__}"
            )
        for key in ("masks", "normalize"):
            if key in data and not isinstance(data[key], bool):
                raise ValueError(
                    f"policy config {cand}: {key} must be true or false, got {data[key]!r}"
                )
        if "acceptance" in data:
            if data["acceptance"] not in ACCEPTANCE:
                raise ValueError(
                    f"policy config {cand}: acceptance must be one of "
                    f"{list(ACCEPTANCE)}, got {data['acceptance']!r}"
                )
        return data
    return {}


def action_nvec(space: Any) -> np.ndarray:
    """Sizes of an action space's components: ``[n]`` (Discrete) or ``nvec`` (MultiDiscrete)."""
    nvec = getattr(space, "nvec", None)
    return np.atleast_1d(np.asarray(space.n if nvec is None else nvec, dtype=np.int64))


def _renormalize(p: np.ndarray, nvec: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
    """Mask ``p`` and normalize each component's block to sum 1 (a block masked out stays)."""
    if mask is not None:
        p = np.where(mask, p, 0.0)
    out = np.empty_like(p)
    lo = 0
    for n in nvec:
        blk = p[lo : lo + n]
        tot = blk.sum()
        out[lo : lo + n] = blk / tot if tot > 0 else 1.0 / n
        lo += n
    return out


def policy_probabilities(model: Any, obs: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """Action probabilities of an SB3 model for one (normalized) observation, float64.

    ``(12,)`` for ``UAVPath-v0`` (Discrete); for a ``MultiDiscrete`` action
    (``UAVPathWide-v0``) the components' distributions one after the other,
    ``(sum(nvec),)``, each summing to 1.  ``mask`` (same shape) zeroes actions
    before renormalizing.
    """
    import torch

    with torch.no_grad():
        obs_t, _ = model.policy.obs_to_tensor(np.asarray(obs, dtype=np.float32).reshape(1, -1))
        dist = model.policy.get_distribution(obs_t)
        # SB3's MultiCategorical keeps its list in ``distribution``; sb3-contrib's
        # MaskableMultiCategorical in ``distributions``.
        inner = getattr(dist, "distributions", None) or dist.distribution
        parts = inner if isinstance(inner, list) else [inner]
        p = np.concatenate([d.probs.cpu().numpy().reshape(-1) for d in parts]).astype(np.float64)
    return _renormalize(p, action_nvec(model.action_space), mask)


def sample_action(p: np.ndarray, nvec: np.ndarray, rng: np.random.Generator) -> Any:
    """Draw an action from :func:`policy_probabilities`' ``p`` with ``rng``.

    An ``int`` for one component (``nvec = [12]``, one ``rng.choice``), else an
    ``(len(nvec),)`` int64 array (one ``rng.choice`` per component, in order).
    """
    if len(nvec) == 1:
        return int(rng.choice(int(nvec[0]), p=p))
    out = np.empty(len(nvec), dtype=np.int64)
    lo = 0
    for i, n in enumerate(nvec):
        out[i] = rng.choice(int(n), p=p[lo : lo + n])
        lo += n
    return out


def argmax_action(p: np.ndarray, nvec: np.ndarray) -> Any:
    """The most probable action per component (``int`` for one component)."""
    if len(nvec) == 1:
        return int(np.argmax(p))
    bounds = np.concatenate([[0], np.cumsum(nvec)])
    return np.array([int(np.argmax(p[a:b])) for a, b in zip(bounds[:-1], bounds[1:], strict=True)])


class PPOSelector(Selector):
    """A stable-baselines3 PPO (or MaskablePPO) model choosing the heuristics.

    :param path: run directory, model folder or ``model.zip`` (``None``: the
        shipped policy).
    :param acceptance: acceptance to run with; default the one it was trained with.
    :param deterministic: take the most likely action, or (default) sample
        from the policy's distribution with the selector's seeded generator
        (the deterministic argmax collapses onto a few heuristics and does
        much worse here; see the README).

    The observation statistics saved with the model (``vecnormalize.pkl``
    beside the model file) are applied frozen; they must be there unless
    the run's ``config.yaml`` says ``normalize: false``.  A model whose
    observation or action space differs from its env's, missing or
    unreadable statistics, or a malformed ``config.yaml`` raise ``ValueError``.

    A policy trained on ``UAVPathWide-v0`` (``env: UAVPathWide-v0`` in its
    ``config.yaml``, with its ``wide`` options) runs on that env:
    :meth:`make_env` builds it for :func:`agents.run_agent`, and
    :meth:`predict` returns the ``(3,)`` (move, acceptance, intensity) action,
    each component sampled in turn with the selector's generator.
    """

    selector = "PPO"

    def __init__(
        self,
        path: str | os.PathLike[str] | None = None,
        *,
        acceptance: str | None = None,
        deterministic: bool = False,
        rng: np.random.Generator | None = None,
        label: str | None = None,
    ) -> None:
        self.model_file = resolve_policy(path)
        folder = self.model_file.parent
        cfg = _find_config(folder)
        self.masks = bool(cfg.get("masks", False))
        super().__init__(acceptance or str(cfg.get("acceptance", "IE")), rng=rng, use_masks=True)
        self.folder = folder
        self.deterministic = deterministic
        self.label = label
        self.config = cfg
        self.env_id = str(cfg.get("env", "UAVPath-v0"))
        if self.env_id not in ENV_IDS:
            raise ValueError(f"policy config in {folder}: unknown env {self.env_id!r}")
        wide = cfg.get("wide") or {}
        if not isinstance(wide, dict):
            raise ValueError(f"policy config in {folder}: wide must be a mapping, got {wide!r}")
        self.wide_options: dict[str, Any] = dict(wide) if self.env_id == "UAVPathWide-v0" else {}
        self._load()

    @property
    def name(self) -> str:
        """The policy's label: ``label`` if given, else ``"PPO-<acceptance>"``."""
        return self.label or f"PPO-{self.acceptance}"

    def _load(self) -> None:
        import torch
        from stable_baselines3 import PPO

        torch.set_num_threads(1)
        probe = self.make_env(None)
        _OBS_LO, _OBS_HI = probe.observation_space.low, probe.observation_space.high
        want_nvec = action_nvec(probe.action_space)
        algo: Any = PPO
        if self.masks:
            from sb3_contrib import MaskablePPO

            algo = MaskablePPO
        try:
            self.model = algo.load(self.model_file, device="cpu")
        except Exception as exc:  # noqa: BLE001 - a broken file is bad input
            raise ValueError(f"cannot load PPO model {self.model_file}: {exc}") from exc
        space = self.model.observation_space
        if getattr(space, "shape", None) != _OBS_LO.shape or not (
            np.allclose(space.low, _OBS_LO) and np.allclose(space.high, _OBS_HI)
        ):
            raise ValueError(
                f"incompatible model {self.model_file}: observation space "
                f"{type(space).__name__}{getattr(space, 'shape', '')} differs "
                f"from {self.env_id}'s Box({_OBS_LO.shape[0]},)"
            )
        try:
            nvec = action_nvec(self.model.action_space)
        except AttributeError:
            nvec = np.zeros(0, dtype=np.int64)
        if nvec.shape != want_nvec.shape or not (nvec == want_nvec).all():
            raise ValueError(
                f"incompatible model {self.model_file}: action space "
                f"{self.model.action_space} is not {probe.action_space}"
            )
        self.nvec = nvec
        if not all(bool(torch.isfinite(t).all()) for t in self.model.policy.state_dict().values()):
            raise ValueError(f"PPO model {self.model_file} has non-finite (NaN or inf) weights")
        self._extract_numpy_net()
        self.obs_rms = None
        vn = self.folder / "vecnormalize.pkl"
        if not vn.is_file():
            if self.config.get("normalize", True):
                raise ValueError(
                    f"PPO model {self.model_file} has no vecnormalize.pkl beside it "
                    "(its observation statistics); copy it next to the model, or "
                    "set normalize: false in the run's config.yaml if it was "
                    "trained without"
                )
            return
        try:
            with open(vn, "rb") as f:
                norm = pickle.load(f)
            obs_rms = norm.obs_rms
            mean = np.asarray(obs_rms.mean, dtype=np.float64)
            var = np.asarray(obs_rms.var, dtype=np.float64)
            clip_obs, epsilon = float(norm.clip_obs), float(norm.epsilon)
        except Exception as exc:  # noqa: BLE001 - a broken file is bad input
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ValueError(f"cannot read observation statistics {vn}: {first}") from exc
        if (
            mean.shape != _OBS_LO.shape
            or var.shape != _OBS_LO.shape
            or not (np.isfinite(mean).all() and np.isfinite(var).all() and (var >= 0).all())
        ):
            raise ValueError(
                f"observation statistics {vn} do not fit {self.env_id} (mean/var of "
                f"shape {mean.shape}, expected {_OBS_LO.shape}, finite)"
            )
        self.obs_rms = obs_rms
        self.clip_obs = clip_obs
        self.epsilon = epsilon

    def make_env(self, scenario: Any, **kwargs: Any) -> Any:
        """The env this policy was trained on, over ``scenario`` (``kwargs``: env arguments).

        ``UAVPath-v0``'s :class:`~uavpath_env.envs.env.UAVPathEnv`, or
        ``UAVPathWide-v0``'s :class:`~uavpath_env.envs.wide_env.UAVPathWideEnv`
        with the run's ``wide`` options; the policy's acceptance unless given.
        """
        kwargs.setdefault("acceptance", self.acceptance)
        try:
            return make_env(self.env_id, scenario, self.wide_options, **kwargs)
        except TypeError as exc:
            raise ValueError(f"policy config in {self.folder}: wide: {exc}") from exc

    def normalize(self, observation: np.ndarray) -> np.ndarray:
        """Apply the frozen observation statistics."""
        obs = np.asarray(observation, dtype=np.float32)
        if self.obs_rms is None:
            return obs
        out = (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon)
        return np.clip(out, -self.clip_obs, self.clip_obs).astype(np.float32)

    def predict(
        self,
        observation: Any = None,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool | None = None,
    ) -> tuple[int | np.ndarray, None]:
        """The model's action for ``observation`` (``(60,)`` or a batch of one, ``(1, 60)``).

        Sampled with the selector's generator unless ``deterministic`` (default:
        the selector's ``deterministic``) asks for the most probable action;
        with ``masks`` and a bound env, heuristics that cannot act get probability 0.
        """
        if observation is None:
            raise ValueError("PPOSelector.predict needs the observation")
        det = self.deterministic if deterministic is None else deterministic
        obs = self.normalize(observation)
        mask = self.env.action_masks() if (self.masks and self.env is not None) else None
        if det:
            action = argmax_action(self._probs(obs, mask), self.nvec)
        else:
            action = self._sample(obs, mask)
        if len(self.nvec) > 1:
            self._pending = int(action[0])
            if np.ndim(observation) == 2:
                return np.asarray(action, dtype=np.int64).reshape(1, -1), None
            return action, None
        chosen = int(np.asarray(action).reshape(-1)[0])
        self._pending = chosen
        if np.ndim(observation) == 2:
            return np.asarray(action, dtype=np.int64).reshape(1), None
        return chosen, None

    def action_probabilities(self, observation: Any, mask: np.ndarray | None = None) -> np.ndarray:
        """Action probabilities for a raw observation (:func:`policy_probabilities`' layout)."""
        return self._probs(self.normalize(observation), mask)

    def _probs(self, obs: np.ndarray, mask: np.ndarray | None) -> np.ndarray:
        if self._numpy_net is None:
            return policy_probabilities(self.model, obs, mask)
        h = np.asarray(obs, dtype=np.float64).reshape(-1)
        for W, b in self._numpy_net[:-1]:
            h = np.tanh(W @ h + b)
        W, b = self._numpy_net[-1]
        logits = W @ h + b
        if len(self.nvec) == 1:
            if mask is not None and np.any(mask):
                logits = np.where(mask, logits, -np.inf)
            p = np.exp(logits - logits.max())
            return p / p.sum()
        out = np.empty_like(logits)
        lo = 0
        for n in self.nvec:
            z = logits[lo : lo + n]
            e = np.exp(z - z.max())
            out[lo : lo + n] = e / e.sum()
            lo += n
        return _renormalize(out, self.nvec, mask)

    def _extract_numpy_net(self) -> None:
        """The actor MLP as numpy arrays (~50x faster than torch for one observation).

        Used only for the usual ``MlpPolicy`` (Linear/Tanh layers, flatten
        features) and only after checking it reproduces torch's probabilities.
        """
        import torch

        self._numpy_net: list[tuple[np.ndarray, np.ndarray]] | None = None
        pol = self.model.policy
        layers: list[tuple[np.ndarray, np.ndarray]] = []
        try:
            for mod in pol.mlp_extractor.policy_net:
                if isinstance(mod, torch.nn.Linear):
                    layers.append(
                        (mod.weight.detach().double().numpy(), mod.bias.detach().double().numpy())
                    )
                elif not isinstance(mod, torch.nn.Tanh):
                    return
            an = pol.action_net
            layers.append((an.weight.detach().double().numpy(), an.bias.detach().double().numpy()))
        except (AttributeError, TypeError):
            return
        self._numpy_net = layers
        probe = np.random.default_rng(0).normal(size=(4, layers[0][0].shape[1])).astype(np.float32)
        for o in probe:
            if not np.allclose(
                self._probs(o, None), policy_probabilities(self.model, o), atol=1e-5
            ):
                self._numpy_net = None
                return

    def _sample(self, obs: np.ndarray, mask: np.ndarray | None) -> Any:
        # drawn with the selector's own seeded generator, not torch's
        return sample_action(self._probs(obs, mask), self.nvec, self.rng)

    def _select(self) -> int:  # pragma: no cover - predict is overridden
        raise RuntimeError("PPOSelector chooses from the observation; call predict(obs)")
