"""Command-line entry points of ``agents`` (wired into ``soccer`` by the lead):

* ``soccer rollout --scenario NAME --left POLICY --right POLICY [--seed S] [--cycles N]
  [--video out.mp4|out.gif]`` — play a match, print the score (:func:`rollout_main`);
* ``soccer maps --scenario NAME [--seed S] --cycle C --player AGENT --out DIR
  [--maps EXPR;EXPR...] [--opponent POLICY]`` — play to cycle C and draw that player's
  action maps beside the situation (:func:`maps_main`).

Both return a process exit status.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path
from typing import Any


def _progress(total: int, label: str) -> tuple[Any, Any]:
    """(update(cycle, score), close()) with tqdm or rich if installed, else plain text;
    ``cycle`` is the server cycle (the clock), ``total`` the match length in cycles."""
    try:
        from tqdm import tqdm

        bar = tqdm(total=total, desc=label, unit="cycle", leave=False)

        def update(c: int, score: tuple[int, int]) -> None:
            bar.update(c - bar.n)
            if c % 50 == 0:
                bar.set_postfix(score=f"{score[0]}-{score[1]}")

        return update, bar.close
    except ImportError:
        pass
    try:
        from rich.progress import Progress

        prog = Progress(transient=True)
        prog.start()
        task = prog.add_task(label, total=total)

        def update_rich(c: int, score: tuple[int, int]) -> None:
            prog.update(task, completed=c, description=f"{label} {score[0]}-{score[1]}")

        return update_rich, prog.stop
    except ImportError:
        pass
    step = max(total // 10, 1)

    def update_text(c: int, score: tuple[int, int]) -> None:
        if c % step == 0 and c != getattr(update_text, "last", None):
            update_text.last = c  # type: ignore[attr-defined]  # the clock stands after goals
            print(f"  cycle {c}/{total}  score {score[0]}-{score[1]}", file=sys.stderr)

    return update_text, lambda: None


def rollout_parser() -> argparse.ArgumentParser:
    from agents import list_policies

    p = argparse.ArgumentParser(prog="soccer rollout", description="Play one match.")
    p.add_argument("--scenario", default="3v3", help="scenario name or TOML path")
    p.add_argument(
        "--left",
        default="action_map",
        help=f"policy: {', '.join(list_policies())} or sb3:PATH (a saved model)",
    )
    p.add_argument("--right", default="chaser", help="policy of the right team")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--cycles", type=int, default=None, help="max cycles (default: scenario's)"
    )
    p.add_argument("--video", default=None, help="write a video (.mp4 or .gif)")
    p.add_argument("--fps", type=int, default=10)
    p.add_argument(
        "--rcg",
        default=None,
        help="write the rcssserver game log (.rcg or .rcg.gz) for rcssmonitor / soccerwindow2",
    )
    p.add_argument(
        "--rcl",
        action="store_true",
        help="with --rcg: the .rcl text log of the commands too",
    )
    p.add_argument(
        "--html",
        default=None,
        help="write the match as one self-contained browser viewer page",
    )
    p.add_argument(
        "--overlay",
        default="auto",
        help="--html: the agent whose action map is shown (e.g. left_2; 'auto': the first "
        "field player of an action_map team; 'none')",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def rollout_main(argv: list[str] | None = None) -> int:
    """``soccer rollout``: play a match between two named policies and print the score."""
    from agents import play_match
    from soccer_env.config import make_config, match_cycles

    args = rollout_parser().parse_args(argv)
    try:
        cfg = make_config(args.scenario)
    except ValueError as e:
        print(f"soccer rollout: {e}", file=sys.stderr)
        return 2
    cycles = args.cycles or cfg.max_cycles
    names = (_short(args.left), _short(args.right))
    overrides: dict[str, Any] = {}
    if args.rcg:
        overrides.update(record_rcg=args.rcg, record_rcl=args.rcl)
    left, right, watch = args.left, args.right, None
    if args.html:
        watch = _Watch(args.overlay)
        left, right = (
            watch.factory(args.left, args.seed),
            watch.factory(args.right, args.seed + 1),
        )
    render = None
    video = None
    if args.video:
        from soccer_env.env import RENDER_WIDTH
        from soccer_env.render import Renderer, VideoWriter

        try:
            video = VideoWriter(
                args.video, fps=args.fps
            )  # streams: one frame in memory
        except ValueError as e:
            print(f"soccer rollout: --video: {e}", file=sys.stderr)
            return 2
        renderer = Renderer(width=RENDER_WIDTH)

        def render(env: Any) -> None:  # the scoreboard names the policies
            video.append(renderer.frame(env.sim, score=env.score, team_names=names))

    total = match_cycles(cfg.replace(max_cycles=cycles))
    update, close = (None, lambda: None) if args.quiet else _progress(total, "rollout")
    try:
        res = play_match(
            left,
            right,
            scenario=args.scenario,
            seed=args.seed,
            max_cycles=cycles,
            render=render,
            progress=update,
            **overrides,
        )
    except (ValueError, FileNotFoundError) as e:
        close()
        print(f"soccer rollout: {e}", file=sys.stderr)
        return 2
    close()
    from soccer_env.render import TEAM_COLOUR_NAMES as colours

    l, r = res["score"]
    print(
        f"{names[0]} ({colours[0]}) {l} - {r} {names[1]} ({colours[1]})  "
        f"({res['clock']} server cycles, {res['cycles']} steps, {res['seconds']:.1f} s, "
        f"scenario {args.scenario}, seed {args.seed})"
    )
    for cycle, side in res["goals"]:
        print(f"  goal {side} at cycle {cycle}")
    if args.rcg:
        print(f"game log: {args.rcg}")
    if watch is not None:
        print(f"html: {watch.write(args.html, (res['left'], res['right']))}")
    if video is not None and video.count:
        video.close()
        print(f"video: {args.video} ({video.count} frames)")
    return 0


class _Watch:
    """``--html``: the viewer frame before every decision (the state the players act on)
    and, for an ``action_map`` team, one player's task and composite map of that cycle."""

    def __init__(self, overlay: str) -> None:
        self.agent = None if overlay in ("auto", "none") else overlay
        self.auto = overlay == "auto"
        self.env: Any = None
        self.recorder: Any = None
        self.overlay: list[Any] = []
        self.grids: dict[str, Any] = {}
        self.decided = False

    def factory(self, spec: str, seed: int) -> Any:
        from agents import make_policy

        def make(env: Any, side: str) -> Any:
            self.env = env
            return _Watched(
                make_policy(spec, env=env, side=side, seed=seed), self, side == "left"
            )

        return make

    def capture(self) -> None:
        from soccer_env.viewer import FrameRecorder

        if self.recorder is None:
            self.recorder = FrameRecorder(self.env.sim)
        self.recorder.capture(self.env.sim, self.env.score)
        self.overlay.append(None)

    def note(self, policy: Any) -> None:
        import math

        from soccer_env.viewer import overlay_entry

        last = getattr(policy, "last", None)
        if not isinstance(last, dict) or not last:
            return
        if self.agent is None and self.auto:
            sim, agents = self.env.sim, self.env.possible_agents
            field = [a for a in last if not sim.goalie[agents.index(a)]]
            self.agent = (field or list(last))[0]
        d = last.get(self.agent)
        if d is None:
            return
        i = self.env.possible_agents.index(self.agent)
        sim, m = self.env.sim, d.map
        self.decided = True
        self.overlay[-1] = overlay_entry(
            self.grids,
            task=d.task,
            subtask=d.subtask,
            x=sim.pos[1 + i, 0],
            y=sim.pos[1 + i, 1],
            body=math.degrees(sim.body_c[i]),
            weights=None if m is None else m.weights,
            dirs=None if m is None else m.grid.dirs,
            values=None if m is None else m.grid.values,
            kind=None if m is None else m.kind,
            name="" if m is None else m.name,
            cell=None if d.cell is None else (d.cell.i, d.cell.j),
        )

    def write(self, path: str, names: tuple[str, str]) -> str:
        from soccer_env.viewer import write_html

        self.capture()  # the state after the last step
        overlay = None
        if self.decided:
            overlay = {"agent": self.agent, "grids": self.grids, "frames": self.overlay}
        return str(write_html(path, self.recorder, team_names=names, overlay=overlay))


class _Watched:
    """A policy that lets :class:`_Watch` look at every decision (everything else is the
    policy's own)."""

    def __init__(self, policy: Any, watch: _Watch, first: bool) -> None:
        self._policy, self._watch, self._first = policy, watch, first

    def act(self, observations: Any) -> Any:
        if self._first:
            self._watch.capture()
        out = self._policy.act(observations)
        self._watch.note(self._policy)
        return out

    def __getattr__(self, name: str) -> Any:
        return getattr(self._policy, name)


def _short(spec: str) -> str:
    """A policy spec as the scoreboard shows it: ``sb3:dir/model.zip`` → ``sb3:model``."""
    prefix, sep, arg = spec.partition(":")
    return f"{prefix}:{Path(arg).stem}" if sep else spec


def maps_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="soccer maps", description="Draw a player's action maps at one cycle."
    )
    p.add_argument("--scenario", default="3v3", help="scenario name or TOML path")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--cycle", type=int, required=True, help="cycle at which to draw")
    p.add_argument("--player", required=True, help="agent name, e.g. left_2")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--opponent", default="chaser", help="policy of the other team")
    p.add_argument(
        "--maps",
        default=None,
        help="';'-separated map expressions (default: every primitive and "
        "composite map), e.g. 'GotoBall;filter(GotoBall, 11)'",
    )
    p.add_argument("--name", default=None, help="file name for a single-figure output")
    p.add_argument(
        "--window", type=float, default=None, help="half-width of the drawing (m)"
    )
    return p


def maps_main(argv: list[str] | None = None) -> int:
    """``soccer maps``: play to ``--cycle`` with the player's team on action maps, then
    draw its maps. Writes one PNG per map and an overview (or one figure with all the
    ``--maps`` given when ``--name`` is set)."""
    import soccer_env
    from agents import make_policy
    from agents import plotting
    from agents.action_map import ActionMapPolicy
    from agents.map_names import MapNames

    args = maps_parser().parse_args(argv)
    m = re.fullmatch(r"(left|right)_(\d+)", args.player)
    if not m:
        print(
            f"soccer maps: --player must be like left_2, got {args.player!r}",
            file=sys.stderr,
        )
        return 2
    side = m.group(1)
    other = "right" if side == "left" else "left"
    try:
        env = soccer_env.parallel_env(args.scenario, max_cycles=max(args.cycle + 1, 1))
    except ValueError as e:
        print(f"soccer maps: {e}", file=sys.stderr)
        return 2
    if args.player not in env.possible_agents:
        print(
            f"soccer maps: no agent {args.player!r} ({env.possible_agents})",
            file=sys.stderr,
        )
        return 2
    team = make_policy("action_map", env=env, side=side, seed=args.seed)
    if not isinstance(team, ActionMapPolicy):
        raise TypeError(
            f"soccer maps needs an action-map team, got {type(team).__name__}"
        )
    has_other = any(a.startswith(other) for a in env.possible_agents)
    opp = (
        make_policy(args.opponent, env=env, side=other, seed=args.seed + 1)
        if has_other
        else None
    )
    obs, _ = env.reset(seed=args.seed)
    team.reset(args.seed)
    if opp is not None:
        opp.reset(args.seed + 1)
    for _ in range(args.cycle):
        actions = team.act(obs)
        if opp is not None:
            actions.update(opp.act(obs))
        obs, *_ = env.step(actions)
        if not env.agents:
            print("soccer maps: the episode ended before that cycle", file=sys.stderr)
            return 2
    team.act(obs)  # the decision at the requested cycle
    ctx = team.context(args.player)
    k = ctx.k
    if team.team is None:  # act() above perceived the cycle
        raise RuntimeError("soccer maps: the team perceived no cycle")
    defloc = team.team.deflocs[k]
    names = MapNames(ctx, defloc)
    decision = team.last.get(args.player)
    marks = {"defloc": defloc}
    if (
        env.sim is not None
        and decision is not None
        and decision.subtask == "MovetoSpecloc"
    ):
        marks["specloc"] = names.specloc
    exprs = [
        x for x in (args.maps.split(";") if args.maps else names.names()) if x.strip()
    ]
    impulse_ok = bool(ctx.world.us_kickable[k]) or args.maps is not None
    out = Path(args.out)
    maps = []
    for expr in exprs:
        try:
            mp = names(expr)
        except ValueError as err:
            print(f"soccer maps: {err}", file=sys.stderr)
            return 2
        if mp.kind == "impulse" and not impulse_ok:
            continue  # impulse maps mean nothing without a kickable ball
        maps.append(mp)
    task = f"task {decision.task}" if decision else ""
    if args.name:
        fig = plotting.map_figure(
            ctx.world,
            k,
            maps,
            marks=marks,
            window=args.window,
            title=f"{args.player} cycle {args.cycle} {task}",
        )
        path = plotting.save(fig, out / args.name)
        print(path)
        return 0
    stem = f"{args.player}_c{args.cycle}"
    for mp in maps:
        fig = plotting.map_figure(ctx.world, k, [mp], marks=marks, window=args.window)
        print(plotting.save(fig, out / f"{stem}_{_safe(mp.name)}.png"))
    print(
        plotting.save(
            plotting.grid_figure(ctx.world, k, maps, marks=marks),
            out / f"{stem}_all.png",
        )
    )
    print(f"{args.player} at cycle {args.cycle}: {task}")
    return 0


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]+", "_", name).strip("_")


__all__ = ["maps_main", "maps_parser", "rollout_main", "rollout_parser"]
