"""Every command example in README.md and docs/*.md stays true to the commands.

An example is a line of a fenced block, or an inline code span, that starts with
``attendant``: a *full* example in a fenced block, in a table row and in the README's
command table; a *mention* in the prose (``the `attendant detect --level legs` run``); a
*name* when it is only a command's name (outside the README's command table). Two checks:

- **parses**: each full example (each alternative of ``a / b / c``; optional ``[...]``
  groups left out, their options checked to exist; placeholders such as ``BAG`` or ``X_M``
  given a value) is accepted by the real argument parser: the command exists, no required
  argument is missing, every option is known. A mention's command and options must exist;
  a name's command.
- **runs**: each concrete example (no placeholder left once ``BAG``, ``RUN_BAG``, ``OUT`` ...
  are given a small recording made here or a new path) runs to exit status 0 in a fresh
  folder, on small inputs: the options of :data:`SMALL` shrink a run to seconds; a command
  whose run takes minutes, or needs DDS peers, runs ``--help`` (:data:`HELP_ONLY` says why and
  which test runs it for real); one that needs the shared real data is skipped without it.
  A file an example reads that an earlier example of the same document writes (``--out``)
  is made by running that example first.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import re
import shlex
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

from attendant.cli import build_parser, discover_commands, main

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
DATA = Path(os.environ.get("ATTENDANT_DATA", ROOT.parent / "shared" / "data"))
COMMANDS = discover_commands()
PATHS = {c.path for c in COMMANDS}
GROUPS = {c.path[:i] for c in COMMANDS for i in range(1, len(c.path))}
PARSER = build_parser(COMMANDS)

SMALL: dict[tuple[str, ...], list[str]] = {
    ("bench", "sim"): ["--steps", "3", "--irsim-steps", "3", "--repeats", "1", "--other-steps", "3"],
    ("bench", "perception"): ["--repeats", "3"],
    ("bench", "tracking"): ["--scans", "10", "--repeats", "40"],
    ("bench", "behaviour"): ["--repeats", "1"],
    ("bench", "planning"): ["--problems-per-map", "1", "--replans", "1", "--no-ompl"],
    ("bench", "relock"): ["--cases", "1", "--jobs", "1"],
    ("eval", "orientation"): ["--frames", "5"],
    ("eval", "tracking-sim"): ["--scenario", "scenario1", "--duration-s", "1.5", "--no-crossing", "--seeds", "1"],
    ("eval", "localization"): ["--duration", "1.5"],
    ("scenarios", "bench"): ["--count", "2", "--no-write"],
    ("scenarios", "generate"): ["--count", "4"],
    ("train", "detector"): ["--real", "no", "--sim-scans", "60", "--trees", "3"],
}
"""Options that make a run small (they replace the example's values of the same options, or are added)."""

HELP_ONLY: dict[tuple[str, ...], str] = {
    ("demo",): "the four scenarios twice take minutes; the trials are tested in tests/experiments",
    ("experiment", "attending"): "120 trials take minutes; tests/experiments runs small designs",
    ("experiment", "recognition"): "simulates and caches episodes for minutes; tests/recognition and tests/evaluation",
    ("bench", "pipeline"): "a whole episode; tests/system times the pipeline",
    ("bench", "safety"): "hundreds of trials take tens of minutes; tests/experiments/test_safety_bench.py runs two",
    ("bench", "ros2"): "two DDS processes for 10 s or a whole trial; tests/io/test_ros2_trial.py runs it",
    ("ros2", "sim"): "a DDS node in real time; tests/io/test_ros2_startup.py runs the pair as the docs write it",
    ("ros2", "run"): "a DDS node until Ctrl-C; tests/io/test_ros2_startup.py runs the pair as the docs write it",
    ("ros2", "view"): "a DDS listener with the viz extra; tests/io/test_ros2_view.py",
    ("eval", "detection"): "scores held-out real bags for minutes; tests/evaluation",
    ("eval", "detection-lobo"): "four folds of training take about 5 minutes",
    ("eval", "tracking"): "the benchmark recording takes minutes; tests/evaluation and tests/tracking",
    ("serve",): "a web server until Ctrl-C; tests/serve runs it in-process, beside the ROS 2 node and in a browser",
    ("bench", "serve"): "tens of seconds of served loop; tests/serve runs the server's pages, stop and channels",
    ("bench", "engine"): "200 trials on two engines take minutes; tests/experiments/test_engine.py runs small ones",
    ("sweep",): "a sweep runs trials for minutes; tests/commands/test_sweep.py runs a small one",
}
"""Commands whose examples run ``--help`` only, and why (where they run for real)."""

NEEDS_DATA = ("../shared/data", "$D")
"""An example naming these needs the shared real data (``ATTENDANT_DATA``)."""

FIXTURES: dict[tuple[str, ...], set[str]] = {
    ("replay",): {"BAG", "RUN_BAG", "OUT_BAG", "SCENARIO"},
    ("ros2", "recover"): {"BAG", "OUT", "FIXED"},
    ("simulate",): {"SCENARIO"},
    ("waiting-position",): {"SCENARIO"},
    ("follow-demo",): {"SCENARIO"},
    ("eval", "localization"): {"SCENARIO"},
}
"""Placeholders a run of these commands can fill: a small recording, new paths, a shipped scenario."""


@dataclass(frozen=True)
class Example:
    """One example: where it is (file:line), its text, and its kind (``full``, ``mention`` or ``name``)."""

    where: str
    text: str
    kind: str

    @property
    def name_only(self) -> bool:
        return self.kind == "name"


def _examples() -> list[Example]:
    found: list[Example] = []
    for doc in DOCS:
        block, pending, command_table = False, "", False
        for number, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1):
            if line.startswith("#"):
                command_table = doc.name == "README.md" and line.strip() == "## Commands"
            if line.strip().startswith("```"):
                block = not block
                continue
            where = f"{doc.relative_to(ROOT)}:{number}"
            if block:
                text = f"{pending} {line.strip()}" if pending else line
                pending = ""
                if text.rstrip().endswith("\\"):
                    pending = text.rstrip()[:-1]
                    continue
                for part in re.split(r"&&|;", text):
                    cmd = re.sub(r"^\.venv/bin/", "", part.strip())
                    if cmd.startswith("attendant "):
                        found.append(Example(where, cmd, "full"))
                continue
            for span in re.findall(r"`([^`]+)`", line):
                cmd = re.sub(r"^\.venv/bin/", "", span.strip())
                if cmd.startswith("attendant "):
                    name = tuple(cmd.split()[1:]) in PATHS | GROUPS and not command_table
                    row = line.lstrip().startswith("|")
                    found.append(Example(where, cmd, "name" if name else "full" if row else "mention"))
    return found


EXAMPLES = _examples()


def _optional_groups(text: str) -> tuple[str, list[str]]:
    """``text`` without its optional ``[...]`` groups (a ``[`` after a space), and the groups' contents."""
    groups: list[str] = []
    pattern = re.compile(r"(?:(?<=\s)|^)\[([^\[\]]*(?:\[[^\[\]]*\][^\[\]]*)*)\]")
    while True:
        match = pattern.search(text)
        if match is None:
            return text, groups
        groups.append(match.group(1))
        text = text[: match.start()] + text[match.end() :]


def _invocations(example: Example) -> list[tuple[list[str], list[str]]]:
    """The example's invocations (``a / b / c``: one each) as (argv, options of its optional groups)."""
    text, groups = _optional_groups(example.text)
    tokens = shlex.split(text, comments=True)[1:]
    segments: list[list[str]] = [[]]
    for token in tokens:
        if token == "/":
            segments.append([])
        else:
            segments[-1].append(token)
    first = segments[0]
    path = _path(first)
    out = [(first, [])]
    for seg in segments[1:]:
        if seg and seg[0].startswith("--"):  # `--save run.rrd` / `--spawn`: the same command
            out.append(([*path, *seg], []))
        else:
            out.append(([*path[:-1], *seg], []))
    options = [w.strip("|") for g in groups for w in re.split(r"[\s|]+", g) if w.startswith("--")]
    out[0] = (out[0][0], options)
    return out


def _path(argv: list[str]) -> tuple[str, ...]:
    """The longest command (or group) path at the start of ``argv``."""
    for n in range(len(argv), 0, -1):
        if tuple(argv[:n]) in PATHS | GROUPS:
            return tuple(argv[:n])
    return ()


def _subparser(path: tuple[str, ...]) -> argparse.ArgumentParser:
    parser = PARSER
    for name in path:
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        parser = sub.choices[name]
    return parser


def _is_placeholder(token: str) -> bool:
    core = token.split("[", 1)[0].rstrip(".").split(".", 1)[0]
    return token == "..." or bool(re.fullmatch(r"[A-Z][A-Z0-9_]*", core)) or "$" in token


def _parse(argv: list[str]) -> str | None:
    """None if the parser accepts ``argv``, else its error message."""
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            PARSER.parse_args(argv)
    except SystemExit as exc:
        return None if exc.code == 0 else err.getvalue().strip().splitlines()[-1]
    return None


def _fill(argv: list[str]) -> str | None:
    """Parse ``argv`` with each placeholder given a value the parser takes; None if it then parses."""
    values = {i: f"P{i}" for i, t in enumerate(argv) if _is_placeholder(t)}
    for i, t in enumerate(argv):
        if "|" in t and not t.startswith("-"):
            values[i] = t.split("|")[0]  # `train|validation|test`: the first choice
    for _ in range(len(argv) + 1):
        trial = [values.get(i, t) for i, t in enumerate(argv) if values.get(i, t) is not None]
        error = _parse(trial)
        if error is None:
            return None
        extra = re.search(r"unrecognized arguments: (P\d+)", error)
        bad = re.search(r"\b(P\d+)\b", error)
        if extra:
            values[int(extra.group(1)[1:])] = None  # a "..." after a positional: more of the same
        elif bad:
            values[int(bad.group(1)[1:])] = "1"  # a number wanted
        else:
            return error
    return error


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda e: f"{e.where} {e.text[:60]}")
def test_every_example_parses(example: Example) -> None:
    for argv, options in _invocations(example):
        path = _path(argv)
        assert path, f"{example.where}: `{example.text}`: no command {' '.join(argv[:2])!r}"
        if example.name_only or tuple(argv) in GROUPS:
            continue
        known = _subparser(path)._option_string_actions
        named = [t.split("=")[0] for t in argv if t.startswith("--")]
        unknown = [o for o in [*options, *named] if o not in known]
        assert not unknown, f"{example.where}: `{example.text}`: {' '.join(path)} has no option {unknown}"
        if example.kind == "full":
            error = _fill(argv)
            assert error is None, f"{example.where}: `{example.text}`: {error}"


# --- running the concrete examples -------------------------------------------------------


def _runs() -> Iterator[tuple[str, Example, list[str]]]:
    seen: set[tuple[str, ...]] = set()
    for example in EXAMPLES:
        if example.name_only:
            continue
        for argv, _ in _invocations(example):
            if example.kind == "mention" and _parse(argv) is not None:
                continue  # a mention that is not a whole command line
            if tuple(argv) in GROUPS or tuple(argv) in seen:
                continue
            fillable = FIXTURES.get(_path(argv), set())
            if any(_is_placeholder(t) and t not in fillable for t in argv if "$D" not in t):
                continue  # a synopsis: parsed above
            seen.add(tuple(argv))
            yield f"{example.where} {' '.join(argv)[:70]}", example, argv


RUNS = list(_runs())


def _small(path: tuple[str, ...], argv: list[str]) -> list[str]:
    out = list(argv)
    extra = SMALL.get(path, [])
    i = 0
    while i < len(extra):
        option = extra[i]
        value = extra[i + 1] if i + 1 < len(extra) and not extra[i + 1].startswith("--") else None
        if option in out:
            j = out.index(option)
            if value is not None:
                out[j + 1] = value
        else:
            out += [option] if value is None else [option, value]
        i += 2 if value is not None else 1
    return out


def _recording(path: Path) -> None:
    """A small recording as the project writes them: the map, 40 frames of scenario1's four scans and odometry."""
    from attendant.io.recording import McapRecorder, RunRecorder
    from attendant.io.ros2.stack import StackOutput
    from attendant.sim import SimEnv
    from attendant.types import Twist2D
    from attendant.world.scenario import load_scenario, resolve_scenario

    scenario = load_scenario(resolve_scenario("scenario1"))
    env = SimEnv(scenario)
    obs = env.reset(0)
    run = RunRecorder(McapRecorder.open(path))
    run.map(scenario.grid)
    for _ in range(40):
        run.frame(obs.stamp_s, obs.scans, obs.odometry, StackOutput(Twist2D()))
        obs, _ = env.step(Twist2D())
    run.recorder.close()


def _fixtures(argv: list[str], cwd: Path) -> list[str]:
    out = []
    recover = _path(argv) == ("ros2", "recover")
    for i, token in enumerate(argv):
        if token in ("BAG", "RUN_BAG"):
            if not (cwd / "recording").exists():
                _recording(cwd / "recording")
            out.append("recording")
        elif recover and i == 2 and not (cwd / token).exists():  # `recover k1 k1fixed`, `recover cut.mcap whole`
            _recording(cwd / "source_recording")
            if token.endswith(".mcap"):  # a byte-level copy cut two thirds in
                data = next((cwd / "source_recording").glob("*.mcap")).read_bytes()
                (cwd / token).write_bytes(data[: len(data) * 2 // 3])
            else:
                (cwd / "source_recording").rename(cwd / token)
            out.append(token)
        elif token in ("OUT", "FIXED", "OUT_BAG"):
            out.append(f"new_{token.lower()}")
        elif token == "SCENARIO":
            out.append("scenario1")
        else:
            out.append(token.replace("$D", str(DATA / "leg_tracker")).replace("../shared/data", str(DATA)))
    return out


def _produce(argv: list[str], example: Example, cwd: Path) -> None:
    """Run the earlier example of the same document whose ``--out`` writes a file ``argv`` reads."""
    doc = example.where.split(":")[0]
    for token in argv:
        if ("/" not in token and not token.endswith((".csv", ".yaml"))) or (cwd / token).exists():
            continue
        for _, other, other_argv in RUNS:
            if other.where.split(":")[0] != doc or "--out" not in other_argv or other_argv is argv:
                continue
            made = other_argv[other_argv.index("--out") + 1]
            if token == made or token.startswith(made.rstrip("/") + "/"):
                assert _run(other_argv, other, cwd) == 0, f"{other.where}: `{other.text}` (making {token}) failed"
                break


def _run(argv: list[str], example: Example, cwd: Path) -> int:
    path = _path(argv)
    _produce(argv, example, cwd)
    full = _small(path, _fixtures(argv, cwd))
    try:
        return main(full)
    except SystemExit as exc:  # argparse: --help, or a parse error
        return int(exc.code or 0)


@pytest.mark.parametrize(("name", "example", "argv"), RUNS, ids=[r[0] for r in RUNS])
def test_every_concrete_example_runs(
    name: str, example: Example, argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capfd
) -> None:
    path = _path(argv)
    monkeypatch.chdir(tmp_path)
    if path in HELP_ONLY:
        assert _parse([*path, "--help"]) is None
        pytest.skip(f"{' '.join(path)} --help only: {HELP_ONLY[path]}")
    if any(marker in example.text for marker in NEEDS_DATA) and not DATA.exists():
        pytest.skip(f"real data not found at {DATA} (set ATTENDANT_DATA)")
    status = _run(argv, example, tmp_path)
    out, err = capfd.readouterr()
    assert status == 0, f"{example.where}: `{example.text}` exited {status}: {err[-2000:]}"
    if path == ("bench", "sim"):  # the peer's matplotlib backend probing stays quiet
        assert "Failed to use" not in out + err
    if path == ("train", "detector"):
        assert (tmp_path / "leg_model.npz").exists() or "--out" in argv


def test_the_examples_are_found() -> None:
    texts = {e.text for e in EXAMPLES}
    assert len(EXAMPLES) > 100 and "attendant demo" in texts
    assert len(RUNS) > 30
