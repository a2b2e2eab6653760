"""Imitation warm start: behaviour cloning of the action-map team before PPO.

``soccer train`` calls :func:`pretrain` when ``bc_matches > 0`` (the ``[imitation]``
table of a train config). The *expert* is the action-map team playing the learner's
side; its *labels* are, per learning player and cycle,

* ``"options"`` prior — the arbiter's task choice, as an option: MakeGoal, Pass_j (the
  teammate whose pass map's best cell is nearest the chosen kick), Dribble, CatchBall,
  MovetoDefloc, TurntoBall; SpecialSituation and LookAround map to TurntoBall (the
  prior's "defer"), the goalie's Catch to CatchBall and Clear to Dribble. A label the
  prior's mask forbids becomes TurntoBall (always legal); ``label_fallbacks`` in the
  log counts them. The expert is the prior's own action-map team (the grids that the
  mask and the options use: fast, or with ``prior_maps = "team"`` the team's own).
* ``"raw"`` and ``"maps_obs"`` — the env action the team sends (a raw command in the
  env's action kind: a ``Box`` vector or, with the discrete kind, the table id). For
  ``"raw"`` the expert is a full ``action_map`` team.

The ``"grid"`` prior has no labels yet (a ``ValueError`` says so).

Data: ``bc_matches`` matches of the expert against the opponents in ``bc_opponents``
(empty: the training pool ``opponents``), drawn in turn, seeded ``10**6 + seed·1000 + k``;
the last ``max(1, bc_matches // 10)`` of them are held out. The learner's actions go
through the prior (``to_env``) exactly as in training. Training: ``bc_epochs`` epochs of
Adam (``bc_learning_rate``, minibatches of ``bc_batch_size``) on the negative
log-likelihood of the labels under the SB3 policy (masked for MaskablePPO), plus, with
``bc_value``, the squared error of the value head against the demonstrations'
discounted returns (``gamma``), so that PPO starts with a critic that fits the policy.

DAgger (``bc_dagger_rounds``): round r plays ``bc_dagger_matches`` matches in which each
cycle the cloned policy acts with probability ``1 − 0.5**r`` (otherwise the expert), the
expert labels every visited state, the data are aggregated and training continues.

Outputs in the run folder: ``imitation.jsonl`` (one line per epoch: round, train loss,
held-out loss and accuracy, the fraction of labels the cloned policy reproduces) and
``imitation_loss.png`` (the loss curves).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

import soccer_env
from agents.action_map import ActionMapPolicy
from training.opponents import make_team_policy
from training.priors import OptionsPrior, Prior, make_prior

BC_PRIORS = ("raw", "options", "maps_obs")
TASK_TO_OPTION = {
    "MakeGoal": "MakeGoal",
    "Dribble": "Dribble",
    "CatchBall": "CatchBall",
    "MovetoDefloc": "MovetoDefloc",
    "TurntoBall": "TurntoBall",
    "SpecialSituation": "TurntoBall",
    "LookAround": "TurntoBall",
    "Catch": "CatchBall",
    "Clear": "Dribble",
}


@dataclass
class Demos:
    """Labelled states: observations, labels, masks (or ``None``), returns, match ids."""

    obs: list[np.ndarray] = field(default_factory=list)
    act: list[Any] = field(default_factory=list)
    mask: list[np.ndarray] = field(default_factory=list)
    ret: list[float] = field(default_factory=list)
    match: list[int] = field(default_factory=list)
    fallbacks: int = 0
    multi: list[bool] = field(default_factory=list)
    """the state had more than one legal option (a real choice)"""

    def __len__(self) -> int:
        return len(self.obs)

    def extend(self, other: Demos) -> None:
        for key in ("obs", "act", "mask", "ret", "match", "multi"):
            getattr(self, key).extend(getattr(other, key))
        self.fallbacks += other.fallbacks

    def tensors(self, idx: np.ndarray) -> dict[str, torch.Tensor | None]:
        act = np.asarray([self.act[i] for i in idx])
        return {
            "obs": torch.as_tensor(
                np.stack([self.obs[i] for i in idx]), dtype=torch.float32
            ),
            "act": torch.as_tensor(
                act, dtype=torch.long if act.dtype.kind in "iu" else torch.float32
            ),
            "mask": (
                torch.as_tensor(np.stack([self.mask[i] for i in idx]))
                if self.mask
                else None
            ),
            "ret": torch.as_tensor(
                np.asarray([self.ret[i] for i in idx]), dtype=torch.float32
            ),
        }


# ------------------------------------------------------------------------------ labels
class Expert:
    """The action-map team's decisions for the learner's side, as prior actions."""

    def __init__(self, prior: Prior, env: Any, side: str) -> None:
        self.prior = prior
        if prior.name == "grid":
            raise ValueError(
                "bc_matches: the 'grid' prior has no imitation labels yet; use prior "
                f"{list(BC_PRIORS)} or set bc_matches = 0"
            )
        # the map priors run their own action-map team in begin(); raw needs one
        self.team: ActionMapPolicy = getattr(prior, "team", None) or ActionMapPolicy(
            env, side
        )
        self.own_team = not hasattr(prior, "team")
        self._raw: dict[str, Any] = {}

    def reset(self) -> None:
        if self.own_team:
            self.team.reset()

    def begin(self, observations: dict[str, np.ndarray]) -> None:
        """After ``prior.begin``: the team's decisions of this cycle."""
        self._raw = self.team.act(observations) if self.own_team else {}

    def label(self, agent: str) -> tuple[Any, bool]:
        """``(action in the prior's space, fell back)`` of ``agent`` this cycle."""
        if self.own_team:
            return self._raw[agent], False
        d = self.team.last.get(agent)
        if not isinstance(self.prior, OptionsPrior):
            cmd = d.command if d is not None else None
            # a map prior other than options (maps_obs): raw commands, encoded by
            # its team (raw itself returned above, from its own team)
            encoded = self.prior.encode(cmd)  # type: ignore[attr-defined]
            return np.asarray(encoded, dtype=np.float32), False
        mask = self.prior.mask(agent)
        names = self.prior.options
        turn = names.index("TurntoBall")
        if d is None:
            return turn, False
        if d.task == "Pass":
            a = self._pass_option(agent, d, mask)
        else:
            a = names.index(TASK_TO_OPTION.get(d.task, "TurntoBall"))
        if not mask[a]:
            return turn, True
        return a, False

    def _pass_option(self, agent: str, d: Any, mask: np.ndarray) -> int:
        """The Pass_j option whose best cell is nearest the arbiter's kick."""
        pr: OptionsPrior = self.prior  # type: ignore[assignment]
        s = pr.situation(agent)
        from agents.maps import best_action

        best, best_d = None, math.inf
        for j in range(len(pr.agents)):
            if j == s.k or not mask[1 + j]:
                continue
            c = best_action(pr._pass_map(s, j))
            if c is None:
                continue
            dist = (
                0.0
                if d.cell is None
                else math.hypot(
                    math.remainder(c.direction - d.cell.direction, 2 * math.pi),
                    c.value - d.cell.value,
                )
            )
            if dist < best_d:
                best, best_d = 1 + j, dist
        return best if best is not None else pr.options.index("Dribble")


# ------------------------------------------------------------------------------ matches
def _legal(prior: Prior, agent: str) -> np.ndarray:
    """The maskable prior's legal actions of ``agent`` (an error if it masks none)."""
    mask = prior.mask(agent)
    if mask is None:
        raise ValueError(f"prior {prior.name!r} gives no action mask for {agent}")
    return mask


def play_demo(
    cfg: Any,
    match_id: int,
    seed: int,
    opponent: str,
    policy: Any = None,
    beta: float = 1.0,
    rng: np.random.Generator | None = None,
) -> Demos:
    """One match of the expert (or, with ``policy``, a mixture) on the learner's side
    against ``opponent``, every learning player's states labelled by the expert."""
    side = "left"
    env = soccer_env.parallel_env(
        cfg.scenario,
        **(
            dict(cfg.env)
            | ({"max_cycles": cfg.bc_max_cycles} if cfg.bc_max_cycles else {})
        ),
    )
    prior = make_prior(cfg.prior, env, side, **cfg.prior_kwargs())
    expert = Expert(prior, env, side)
    opp = make_team_policy(opponent, env=env, side="right")
    learners = list(prior.agents)
    rng = rng or np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    prior.reset()
    expert.reset()
    opp.reset(seed + 1)
    prior.begin(obs)
    expert.begin(obs)
    out = Demos()
    rewards: dict[str, list[float]] = {a: [] for a in learners}
    keys: list[tuple[str, int]] = []  # (player, cycle index) of every state
    masked = prior.maskable
    while env.agents:
        acts: dict[str, Any] = dict(opp.act(obs))
        present = [a for a in learners if a in obs]
        o = np.stack([prior.observe(a, obs[a]) for a in present])
        masks = [_legal(prior, a) for a in present] if masked else []
        labels = []
        for a in present:
            lab, fell = expert.label(a)
            labels.append(lab)
            out.fallbacks += int(fell)
        if policy is not None and rng.random() >= beta:
            kw: dict[str, Any] = {"deterministic": True}
            if masked:
                kw["action_masks"] = np.stack(masks)
            chosen, _ = policy.predict(o, **kw)
        else:
            chosen = labels
        for j, a in enumerate(present):
            out.obs.append(o[j])
            out.act.append(labels[j])
            if masked:
                out.mask.append(masks[j])
            out.multi.append(bool(masks[j].sum() > 1) if masked else True)
            out.match.append(match_id)
            keys.append((a, len(rewards[a])))
            acts[a] = prior.to_env(a, chosen[j])
        obs, rew, _, _, _ = env.step(acts)
        for a in present:
            rewards[a].append(float(rew.get(a, 0.0)))
        prior.begin(obs)
        expert.begin(obs)
    rets = {a: _returns(rewards[a], cfg.gamma) for a in learners}  # discounted
    out.ret = [float(rets[a][t]) for a, t in keys]
    env.close()
    return out


def _returns(r: list[float], gamma: float) -> np.ndarray:
    g, out = 0.0, np.zeros(len(r))
    for t in range(len(r) - 1, -1, -1):
        g = r[t] + gamma * g
        out[t] = g
    return out


# ------------------------------------------------------------------------------ training
def _loss(
    policy: Any, batch: dict[str, Any], value: bool, masked: bool
) -> tuple[Any, Any, Any]:
    kw = {"action_masks": batch["mask"]} if masked else {}
    values, logp, _ = policy.evaluate_actions(batch["obs"], batch["act"], **kw)
    nll = -logp.mean()
    v_loss = ((values.flatten() - batch["ret"]) ** 2).mean()
    return nll + (0.5 * v_loss if value else 0.0), nll, v_loss


def agreement(
    model: Any, demos: Demos, idx: np.ndarray, masked: bool
) -> dict[str, float]:
    """How often the deterministic policy reproduces the labels on ``idx``: discrete
    actions: the fraction equal (all states, and states with a real choice); Box
    actions: the mean absolute error."""
    if len(idx) == 0:
        return {}
    o = np.stack([demos.obs[i] for i in idx])
    kw: dict[str, Any] = {"deterministic": True}
    if masked:
        kw["action_masks"] = np.stack([demos.mask[i] for i in idx])
    pred, _ = model.predict(o, **kw)
    lab = np.asarray([demos.act[i] for i in idx])
    if lab.dtype.kind in "iu":
        eq = np.asarray(pred).reshape(-1) == lab.reshape(-1)
        multi = np.asarray([demos.multi[i] for i in idx])
        return {
            "accuracy": float(eq.mean()),
            "accuracy_choice": float(eq[multi].mean()) if multi.any() else float("nan"),
            "choice_states": int(multi.sum()),
        }
    return {"mae": float(np.abs(np.asarray(pred) - lab).mean())}


def fit(
    model: Any,
    demos: Demos,
    holdout: set[int],
    cfg: Any,
    round_: int,
    log: list[dict[str, Any]],
    bar: Any = None,
) -> None:
    """``bc_epochs`` epochs of cloning on the matches not in ``holdout``."""
    policy = model.policy
    masked = bool(demos.mask)
    match = np.asarray(demos.match)
    train_idx = np.flatnonzero(~np.isin(match, list(holdout)))
    test_idx = np.flatnonzero(np.isin(match, list(holdout)))
    opt = torch.optim.Adam(policy.parameters(), lr=cfg.bc_learning_rate)
    rng = np.random.default_rng(cfg.seed + 7 * round_)
    test = demos.tensors(test_idx) if len(test_idx) else None
    for epoch in range(cfg.bc_epochs):
        policy.set_training_mode(True)
        perm = rng.permutation(train_idx)
        tot, n = 0.0, 0
        for start in range(0, len(perm), cfg.bc_batch_size):
            b = demos.tensors(perm[start : start + cfg.bc_batch_size])
            loss, nll, _ = _loss(policy, b, cfg.bc_value, masked)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(policy.parameters(), cfg.max_grad_norm)
            opt.step()
            size = len(b["obs"])  # type: ignore[arg-type]  # obs is never None
            tot += float(nll.detach()) * size
            n += size
        policy.set_training_mode(False)
        row: dict[str, Any] = {
            "round": round_,
            "epoch": epoch + 1,
            "states": int(len(train_idx)),
            "train_nll": tot / max(n, 1),
        }
        if test is not None:
            with torch.no_grad():
                _, nll, v = _loss(policy, test, cfg.bc_value, masked)
            row["holdout_nll"] = float(nll)
            row["holdout_value_mse"] = float(v)
            row.update(
                {
                    f"holdout_{k}": v
                    for k, v in agreement(model, demos, test_idx, masked).items()
                }
            )
        log.append(row)
        if bar is not None:
            bar.set_postfix(nll=f"{row['train_nll']:.3f}")
            bar.update(1)


def pretrain(
    model: Any, cfg: Any, run_dir: Path, progress: bool = True
) -> dict[str, Any]:
    """Generate demonstrations, clone them into ``model``'s policy (module docs) and
    write ``imitation.jsonl`` and ``imitation_loss.png`` into ``run_dir``. Returns the
    last log row plus ``label_fallbacks`` and ``states``."""
    if cfg.prior not in BC_PRIORS:
        raise ValueError(
            f"bc_matches: imitation labels exist for priors {list(BC_PRIORS)}, not "
            f"{cfg.prior!r}; set bc_matches = 0"
        )
    if cfg.learners != "left":
        raise ValueError(
            "bc_matches: the warm start clones the left team (learners = 'left')"
        )
    pool = list(cfg.bc_opponents or cfg.opponents)
    if any(p.startswith("sb3:") for p in pool):
        pool = [p for p in pool if not p.startswith("sb3:")] or ["action_map"]
    n_hold = max(1, cfg.bc_matches // 10) if cfg.bc_matches > 1 else 0
    total_matches = cfg.bc_matches + cfg.bc_dagger_rounds * cfg.bc_dagger_matches
    bar_m = _bar(total_matches, progress, "imitation: matches", "match")
    demos = Demos()
    base = 10**6 + 1000 * cfg.seed
    for k in range(cfg.bc_matches):
        demos.extend(play_demo(cfg, k, base + k, pool[k % len(pool)]))
        if bar_m is not None:
            bar_m.update(1)
    holdout = set(range(cfg.bc_matches - n_hold, cfg.bc_matches))
    log: list[dict[str, Any]] = []
    bar_e = None
    if bar_m is not None:
        bar_m.close()
        bar_e = _bar(
            cfg.bc_epochs * (1 + cfg.bc_dagger_rounds),
            progress,
            "imitation: epochs",
            "epoch",
        )
    fit(model, demos, holdout, cfg, 0, log, bar_e)
    rng = np.random.default_rng(base)
    for r in range(1, cfg.bc_dagger_rounds + 1):
        for k in range(cfg.bc_dagger_matches):
            mid = cfg.bc_matches + (r - 1) * cfg.bc_dagger_matches + k
            demos.extend(
                play_demo(
                    cfg,
                    mid,
                    base + mid,
                    pool[mid % len(pool)],
                    policy=model,
                    beta=0.5**r,
                    rng=rng,
                )
            )
        fit(model, demos, holdout, cfg, r, log, bar_e)
    if bar_e is not None:
        bar_e.close()
    with (run_dir / "imitation.jsonl").open("w") as f:
        for row in log:
            f.write(json.dumps(row) + "\n")
    plot_loss(log, run_dir / "imitation_loss.png")
    return {**log[-1], "label_fallbacks": demos.fallbacks, "states": len(demos)}


def _bar(total: int, enabled: bool, desc: str, unit: str) -> Any:
    if not enabled or total <= 0:
        return None
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, dynamic_ncols=True)


def plot_loss(log: list[dict[str, Any]], path: Path) -> None:
    """The cloning loss per epoch (train and held out; DAgger rounds marked)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    x = np.arange(1, len(log) + 1)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(x, [r["train_nll"] for r in log], marker="o", ms=3, label="train")
    if "holdout_nll" in log[0]:
        ax.plot(
            x,
            [r["holdout_nll"] for r in log],
            marker="o",
            ms=3,
            label="held-out match(es)",
        )
    for i in range(1, len(log)):
        if log[i]["round"] != log[i - 1]["round"]:
            ax.axvline(i + 0.5, color="grey", lw=0.8, ls="--")
    ax.set_xlabel("epoch (dashed: a DAgger round starts)")
    ax.set_ylabel("negative log-likelihood of the labels")
    ax.set_title("behaviour cloning of the action-map team", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


__all__ = ["BC_PRIORS", "Demos", "Expert", "agreement", "fit", "play_demo", "pretrain"]
