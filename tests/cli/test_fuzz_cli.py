"""Fuzzing the command line as a whole: argument vectors and parameter values, not only files.

Each case builds an argument vector for one command from valid values, hostile values (negative,
huge, NaN, ``1_0``, empty, long, unicode) and files of a sandbox folder (valid maps, scenarios
and configs beside a FIFO, ``/dev/zero`` behind a symlink, a folder, a symlink loop, a sparse
file over every size limit, bad encodings, deep nesting, huge integers), then shuffles, drops
or repeats some of its tokens, and runs ``main`` in this process. A case passes when:

- ``main`` returns 0, 1 or 2, or argparse exits with 0 or 2 (nothing else escapes);
- exit 2 prints exactly one ``iapf: error:`` line (argparse: one ``error:`` line), no traceback;
- every ``--json`` output that exists parses with a strict parser (no NaN, no Infinity);
- an exit 2 leaves the sandbox as it was (no file created, changed or removed), and no case
  leaves a temporary file; no input of the sandbox is changed by a command that read it;
- the case ends within :data:`BOUND` seconds.

``IAPF_FUZZ_EXAMPLES`` sets the cases (25 by default, so ``make test`` stays fast; ``make fuzz``
runs 10,000). The seed of each run is printed by hypothesis on a failure.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from iapf.cli import main

EXAMPLES = int(os.environ.get("IAPF_FUZZ_EXAMPLES", "25"))
REPORT = os.environ.get("IAPF_FUZZ_REPORT")  # a JSON summary of the run is written here
STATS: dict[str, Any] = {"cases": 0, "exit": {}, "slowest_seconds": 0.0, "slowest": None}
BOUND = 60.0  # seconds a case may take, compilation included
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    database=None,
    suppress_health_check=list(HealthCheck),
)

# -- the sandbox --------------------------------------------------------------------------
SCENARIO = (
    'name = "room"\n[world]\nsize = [10.0, 6.0]\nrectangles = [[4.0, 0.0, 5.0, 4.0]]\n'
    "polygons = [[[7, 1], [8, 1], [7.5, 2]]]\n[task]\nstart = [1.0, 1.0]\ngoal = [9.0, 5.0]\n"
    "[robot]\nradius = 0.1\n[planner]\nmax_iterations = 300\n"
)
MAP = "type octile\nheight 6\nwidth 8\nmap\n........\n...@@...\n...@@...\n........\n"
MAP += "..T.....\n........\n"
ROS = (
    "image: m.pgm\nresolution: 0.5\norigin: [-1.0, -1.0, 0.0]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
)
SCEN = "version 1\n0\tmap.map\t8\t6\t0\t0\t7\t5\t8.41421356\n1\tmap.map\t8\t6\t1\t0\t7\t0\t6\n"
CONFIG = "[planner]\neta = 4.0\nmax_iterations = 200\n[robot]\nstep = 0.25\n"
TEXT_FILES: dict[str, str | bytes] = {
    "room.toml": SCENARIO,
    "map.map": MAP,
    "map.map.scen": SCEN,
    "m.yaml": ROS,
    "e.yaml": ROS.replace("0.5", "5e-1"),
    "cfg.toml": CONFIG,
    "suite/a.toml": SCENARIO,
    "suite/b.toml": SCENARIO.replace("goal = [9.0, 5.0]", "goal = [9.0, 1.0]"),
    "same.toml": SCENARIO.replace("goal = [9.0, 5.0]", "goal = [1.0, 1.0]"),
    "bad.toml": "[world\nsize = 3\n",
    "utf.toml": b"[planner]\neta = 1 # \xff\xfe\n",
    "deep.toml": "[planner]\neta = " + "[" * 3000 + "]" * 3000 + "\n",
    "bigint.toml": "[planner]\nmax_iterations = 99999999999999999999\n",
    "shape.toml": "planner = [1, 2]\n",
    "aot.toml": "[[planner]]\neta = 1\n",
    "str.toml": 'robot = "fast"\n',
    "key.toml": "[planner]\netta = 1\n",
    "boolsize.toml": SCENARIO.replace("[10.0, 6.0]", "[true, 6.0]"),
    "hugesize.toml": SCENARIO.replace("[10.0, 6.0]", "[1e308, 1e308]"),
    "badyaml.yaml": "image: [m.pgm\nresolution: 0.5\n",
    "dirimg.yaml": ROS.replace("m.pgm", "folder"),
    "fifoimg.yaml": ROS.replace("m.pgm", "fifo"),
    "zeroimg.yaml": ROS.replace("m.pgm", "/dev/zero"),
    "loopimg.yaml": ROS.replace("m.pgm", "loop1"),
    "v2.scen": SCEN.replace("version 1", "version 2"),
    "blocked.scen": SCEN.replace("\t1\t0\t7\t0\t6", "\t3\t1\t7\t0\t6"),
}


def _sandbox(root: Path) -> None:
    for name, text in TEXT_FILES.items():
        f = root / name
        f.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            f.write_bytes(text)
        else:
            f.write_text(text)
    pixels = np.full((12, 16), 254, dtype=np.uint8)
    pixels[4:8, 6:9] = 0
    (root / "m.pgm").write_bytes(b"P5\n16 12\n255\n" + pixels.tobytes())
    Image.fromarray(pixels).save(root / "img.png")
    (root / "folder").mkdir()
    os.mkfifo(root / "fifo")
    os.mkfifo(root / "fifo.toml")
    os.symlink("/dev/zero", root / "zero.toml")
    os.symlink("/dev/zero", root / "zero.yaml")
    os.symlink("/dev/zero", root / "zero.png")
    os.symlink("loop2", root / "loop1")
    os.symlink("loop1", root / "loop2")
    os.symlink("loop1", root / "loop.toml")
    with open(root / "huge.toml", "wb") as fh:  # sparse: over every size limit, no disk used
        fh.truncate(300 * 2**20)
    with open(root / "huge.map", "wb") as fh:
        fh.truncate(300 * 2**20)
    (root / "fiforesults").mkdir()
    os.mkfifo(root / "fiforesults" / "records.csv")
    (root / "zeroresults").mkdir()
    os.symlink("/dev/zero", root / "zeroresults" / "records.csv")
    # a PNG whose header declares 100000 x 100000 pixels, and a 16-bit one
    import struct
    import zlib

    data = bytearray((root / "img.png").read_bytes())
    ihdr = bytearray(data[12:29])
    ihdr[4:12] = struct.pack(">II", 100_000, 100_000)
    data[12:29] = ihdr
    data[29:33] = struct.pack(">I", zlib.crc32(bytes(ihdr)))
    (root / "bomb.png").write_bytes(bytes(data))
    Image.fromarray(pixels.astype(np.uint16) * 257).save(root / "deep16.png")
    ring = np.linspace(0, 2 * np.pi, 10_001, endpoint=False)
    pts = ", ".join(f"[{5 + 2 * np.cos(a):.6f}, {3 + 2 * np.sin(a):.6f}]" for a in ring)
    (root / "poly.toml").write_text(SCENARIO.replace("[[7, 1], [8, 1], [7.5, 2]]", f"[{pts}]"))


def _snapshot(root: Path) -> dict[str, tuple[str, bytes | None]]:
    """Every entry below ``root``: its kind and, for small regular files, the bytes."""
    out: dict[str, tuple[str, bytes | None]] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            rel = str(p.relative_to(root))
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p).encode())
            elif p.is_dir():
                out[rel] = ("dir", None)
            elif p.is_fifo():
                out[rel] = ("fifo", None)
            else:
                size = p.stat().st_size
                out[rel] = ("file", p.read_bytes() if size < 2**20 else str(size).encode())
    return out


@pytest.fixture(scope="module", autouse=True)
def report() -> Any:
    yield
    if REPORT:
        Path(REPORT).parent.mkdir(parents=True, exist_ok=True)
        Path(REPORT).write_text(json.dumps(STATS, indent=1) + "\n")


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("cli-fuzz")
    _sandbox(root)
    (root / "results").mkdir()
    cwd = os.getcwd()
    os.chdir(root)
    try:  # a results folder for summarize, made once
        with contextlib.redirect_stdout(io.StringIO()):
            main(
                [
                    "bench",
                    "run",
                    "builtin:gnron",
                    "--methods",
                    "apf",
                    "--workers",
                    "0",
                    "--progress",
                    "off",
                    "--out",
                    "results",
                ]
            )
    finally:
        os.chdir(cwd)
    return root


# -- values: mostly valid, so that a case gets far, with one hostile choice here and there ---
NUMBERS = ["0.5", "1", "2", "0.25", "0.1", "0.2", "3"]
BAD_NUMBERS = [
    "0",
    "-1",
    "-0.5",
    "1e-7",
    "1e-300",
    "1e308",
    "-1e308",
    "1e400",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "1_0",
    "+3",
    "0x10",
    "",
    " ",
    "abc",
    "1,2",
    "\u0663",
    "9" * 40,
    "-0",
    ".5",
    "-.5",
    "5e-2",
    "1e6",
    "100000",
    "4000",
]
POINTS = ["1,1", "2,3", "9,5", "1.5,1.5", "7.5,4.5", "3,3", "2,1", "8,2", "0.5,0.5"]
BAD_POINTS = [
    "-1.5,3",
    "-2,-1",
    "1e308,1e308",
    "nan,1",
    "inf,0",
    "abc",
    "1",
    "1,2,3",
    "",
    ",",
    "-1e-3,2",
    "1_0,2",
    "5,5",
    "4.5,2",
    "100,100",
]
FILES = ["room.toml", "map.map", "m.yaml", "e.yaml", "img.png", "cfg.toml", "suite/a.toml"]
BAD_FILES = [
    "map.map.scen",
    "m.pgm",
    "suite",
    "same.toml",
    "bad.toml",
    "utf.toml",
    "deep.toml",
    "bigint.toml",
    "shape.toml",
    "aot.toml",
    "str.toml",
    "key.toml",
    "boolsize.toml",
    "hugesize.toml",
    "badyaml.yaml",
    "dirimg.yaml",
    "fifoimg.yaml",
    "zeroimg.yaml",
    "loopimg.yaml",
    "v2.scen",
    "blocked.scen",
    "folder",
    "fifo",
    "fifo.toml",
    "zero.toml",
    "zero.yaml",
    "zero.png",
    "loop1",
    "loop.toml",
    "huge.toml",
    "huge.map",
    "missing.toml",
    "",
    "/dev/null",
    "/proc",
    "a\x00b.toml",
    "x" * 300 + ".toml",
    "/dev/zero",
    "results",
    "fiforesults",
    "zeroresults",
    "bomb.png",
    "deep16.png",
    "poly.toml",
]
OUTPUTS = ["out.csv", "out.json", "out.yaml", "new/sub/p.csv", "out.yml"]
BAD_OUTPUTS = [
    "out.png",
    "out.pdf",
    "out.svg",
    "out.txt",
    "out",
    "folder",
    "folder/x.csv",
    "room.toml",
    "m.yaml",
    "img.png",
    "m.pgm",
    "/proc/x.csv",
    "out.gif",
    "fifo",
    "zero.png",
    "cfg.toml",
    "results",
    "",
    "a\x00.csv",
    "\x00",
]
FIGURES = ["fig.png", "fig.pdf", "fig.svg", "sub/fig.png"]
PARAMS = [
    "xi",
    "eta",
    "rho0",
    "n",
    "max_iterations",
    "trap_interval",
    "trap_radius",
    "goal_tolerance",
    "targets",
    "rho_g_reference",
    "lookahead",
    "substep",
    "redirect_ramp",
    "safe_steps",
    "grid_resolution",
    "clearance_margin",
    "heuristic",
    "global_planner",
    "max_replans",
    "settle_lateral",
    "robot.radius",
    "robot.step",
]
BAD_PARAMS = ["etta", "robot.speed", "world.size", "", "planner.eta", "x.y"]
# per parameter: values inside its range and choices, then values at and past its bounds
VALUES = {
    "xi": ["25", "1e-6", "1e12", "5"],
    "eta": ["8", "0", "1e15", "4.0"],
    "rho0": ["1.5", "0.001", "20", "0.5"],
    "n": ["2", "0", "10", "1.5"],
    "max_iterations": ["300", "1", "2000", "50"],
    "trap_interval": ["6", "1", "100000"],
    "trap_radius": ["0.6", "1e-6", "1000"],
    "goal_tolerance": ["0.15", "1e-6", "1000"],
    "targets": ['"global"', "on-trap", "none"],
    "rho_g_reference": ["target", '"goal"'],
    "lookahead": ["0.3", "0.001", "1000"],
    "substep": ["0.05", "0.0001", "100"],
    "redirect_ramp": ["1", "0", "0.5"],
    "safe_steps": ["true", "false"],
    "grid_resolution": ["0.1", "0.05", "0.2", "100"],
    "clearance_margin": ["0.2", "0", "10", "1"],
    "heuristic": ["euclidean", '"octile"'],
    "global_planner": ["astar", "jps"],
    "max_replans": ["10", "0", "100"],
    "settle_lateral": ["true", "false"],
    "robot.radius": ["0", "0.1", "0.3", "10"],
    "robot.step": ["0.3", "0.0001", "100", "0.2"],
}
BAD_VALUES = BAD_NUMBERS + [
    "off",
    "no",
    '"false"',
    '"jps"',
    "bogus",
    "[1, 2]",
    "{a = 1}",
    "1979-05-27",
    "0.0001",
    "21",
    "10.5",
    "100001",
    "1000000000000",
    "99999999999999999999",
    "-9223372036854775808",
    "1001",
    "1e-4",
    "101",
    "0.009",
]
SCENARIOS = ["gnron", "u-trap", "wall", "single-obstacle", "corridor", "room.toml", "suite/a.toml"]


def _pick(draw: Any, good: list[str], bad: list[str]) -> str:
    """Mostly a good value; now and then a bad one or random text."""
    roll = draw(st.integers(0, 19))
    if roll < 16:
        return draw(st.sampled_from(good))
    if roll < 19:
        return draw(st.sampled_from(bad))
    return draw(st.text(max_size=10))


def _maybe(draw: Any, odds: int = 4) -> bool:
    return draw(st.integers(0, odds - 1)) == 0


@st.composite
def _problem(draw: Any) -> list[str]:
    """The problem options shared by plan, show, field and animate."""
    args: list[str] = []
    if draw(st.integers(0, 3)):
        args += ["--scenario", _pick(draw, SCENARIOS, BAD_FILES + ["nope"])]
        if _maybe(draw, 5):
            args += ["--start", _pick(draw, POINTS, BAD_POINTS)]
        if _maybe(draw, 5):
            args += ["--goal", _pick(draw, POINTS, BAD_POINTS)]
    else:
        name = _pick(draw, ["map.map", "m.yaml", "e.yaml", "img.png", "deep16.png"], BAD_FILES)
        args += ["--map", name]
        if name in ("img.png", "deep16.png", "map.map") and draw(st.integers(0, 5)):
            good = ["1", "2" if name == "map.map" else "0.5"]
            args += ["--resolution", _pick(draw, good, BAD_NUMBERS)]
        # free on every map of the sandbox (8 x 6 m; m.yaml from (-1, -1))
        args += ["--start", _pick(draw, ["0.5,0.5", "1,0.5", "0.75,0.75"], BAD_POINTS)]
        args += ["--goal", _pick(draw, ["6.5,4.5", "6,4", "5.5,4.5"], BAD_POINTS)]
        if _maybe(draw, 6):
            args += ["--origin", _pick(draw, ["-1,-1", "0,0", "-2.5,1"], BAD_POINTS)]
        if _maybe(draw, 8):
            args += ["--unknown", _pick(draw, ["free", "occupied"], ["maybe", ""])]
    if _maybe(draw, 10):
        args += ["--resolution", _pick(draw, NUMBERS, BAD_NUMBERS)]
    if _maybe(draw, 6):
        args += ["--robot-radius", _pick(draw, ["0", "0.1", "0.2"], BAD_NUMBERS)]
    if _maybe(draw, 6):
        args += ["--config", _pick(draw, ["cfg.toml"], BAD_FILES)]
    for _ in range(draw(st.integers(0, 3))):
        key = _pick(draw, PARAMS, BAD_PARAMS)
        args += ["--set", f"{key}={_pick(draw, VALUES.get(key, ['1']), BAD_VALUES)}"]
    return args


@st.composite
def argv(draw: Any) -> list[str]:
    command = draw(
        st.sampled_from(
            ["plan"] * 10
            + ["scen"] * 2
            + ["export"] * 2
            + ["generate"] * 2
            + ["bench run"] * 3
            + ["bench summarize", "show", "field", "animate", "junk"]
        )
    )
    json_flag = ["--json"] if draw(st.booleans()) else []
    if command == "plan":
        args = ["plan", *draw(_problem())]
        if _maybe(draw, 2):
            args += ["--method", _pick(draw, ["iapf", "apf", "astar"], ["rrt", ""])]
        if _maybe(draw, 3):
            args += ["--out", _pick(draw, OUTPUTS, BAD_OUTPUTS)]
        if _maybe(draw, 12):
            args += ["--plot", _pick(draw, FIGURES, BAD_OUTPUTS)]
    elif command in ("show", "field", "animate"):
        good = ["a.gif"] if command == "animate" else FIGURES
        args = [command, *draw(_problem()), "--out", _pick(draw, good, BAD_OUTPUTS)]
        if command == "field" and draw(st.booleans()):
            args += ["--target", _pick(draw, POINTS, BAD_POINTS)]
        if command == "animate":
            args += ["--fps", _pick(draw, ["5", "20"], BAD_NUMBERS), "--method", "apf"]
            args += ["--set", "max_iterations=20"]  # a short movie
    elif command == "scen":
        args = [
            "scen",
            _pick(draw, ["map.map"], BAD_FILES),
            _pick(draw, ["map.map.scen"], ["v2.scen", "blocked.scen", *BAD_FILES]),
        ]
        if draw(st.booleans()):
            args += ["--limit", _pick(draw, ["1", "2", "5"], BAD_NUMBERS)]
        if draw(st.booleans()):
            args += ["--search", _pick(draw, ["jps", "astar"], ["dijkstra"])]
    elif command == "export":
        args = [
            "export",
            "--scenario",
            _pick(draw, SCENARIOS, BAD_FILES),
            "--out",
            _pick(draw, ["x.yaml", "x.yml", "u.yaml"], BAD_OUTPUTS),
        ]
        if draw(st.booleans()):
            args += ["--resolution", _pick(draw, ["0.05", "0.2", "0.1"], BAD_NUMBERS)]
        if draw(st.booleans()):
            args += ["--image", _pick(draw, ["pgm", "png"], ["jpg"])]
        if _maybe(draw):
            args += ["--force"]
    elif command == "generate":
        seeds = _pick(draw, ["0", "1", "0-1", "3,5"], ["-1", "x", "2-1", "0-9999999999", "1_0"])
        args = [
            "generate",
            "--out",
            _pick(draw, ["gen", "gen2"], ["folder", "fifo", "room.toml"]),
            "--seeds",
            seeds,
        ]
        for option, good, bad in (
            ("--size", ["8x8", "10", "6x12"], ["0x5", "1e9x1", "big", "-5x5", "201x10", "nanx3"]),
            ("--pairs", ["1", "2"], BAD_NUMBERS + ["1001"]),
            ("--furniture", ["0", "1", "3"], ["21", "1000000", "-1"]),
            ("--robot-radius", ["0.1", "0.25"], BAD_NUMBERS),
            ("--format", ["toml", "ros"], ["csv"]),
            ("--resolution", ["0.1", "0.2"], BAD_NUMBERS),
        ):
            if _maybe(draw, 3):
                args += [option, _pick(draw, good, bad)]
        if _maybe(draw):
            args += ["--force"]
        if "--size" not in args:  # the default 20 x 20 m floor, but small ones are faster
            args += ["--size", "8x8"]
    elif command == "bench run":
        suites = draw(
            st.lists(
                st.builds(
                    _pick,
                    st.just(draw),
                    st.just(
                        [
                            "builtin:gnron",
                            "room.toml",
                            "suite",
                            "map.map.scen",
                            "floors:seeds=0,size=8x8",
                        ]
                    ),
                    st.just(
                        [
                            "builtin:nope",
                            "same.toml",
                            "blocked.scen",
                            "floors:seeds=0,furniture=100",
                            "floors:seeds=0,size=1e9",
                            "bad.toml",
                            "fifo.toml",
                            "zero.toml",
                            *BAD_FILES,
                        ]
                    ),
                ),
                min_size=0,
                max_size=2,
            )
        )
        args = [
            "bench",
            "run",
            *suites,
            "--workers",
            "0",
            "--progress",
            "off",
            "--out",
            _pick(draw, ["res", "res2"], ["results", "folder", "room.toml", "fifo"]),
            "--methods",
            _pick(draw, ["apf", "apf,iapf", "astar"], ["rrt", "", "apf,apf"]),
        ]
        if _maybe(draw, 3):
            key = _pick(draw, PARAMS, BAD_PARAMS)
            values = [_pick(draw, VALUES.get(key, ["1"]), BAD_VALUES) for _ in range(2)]
            args += ["--grid", f"{key}={','.join(values)}"]
        if _maybe(draw, 3):
            args += ["--limit", _pick(draw, ["1", "2"], BAD_NUMBERS)]
        if _maybe(draw, 4):
            args += [
                "--seeds",
                _pick(draw, ["0-1", "0,2"], ["x", "-1"]),
                "--perturb",
                _pick(draw, ["0.2", "0.5"], BAD_NUMBERS),
            ]
    elif command == "bench summarize":
        args = ["bench", "summarize", _pick(draw, ["results"], ["res", *BAD_FILES]), "--no-report"]
        if _maybe(draw, 5):
            args += ["--by-suite"]
    else:
        args = [draw(st.text(max_size=8))]
    args += json_flag
    # now and then, mangle the vector: drop, repeat or swap a token, or add a stray one
    for _ in range(draw(st.sampled_from([0] * 6 + [1, 2]))):
        op = draw(st.sampled_from(["drop", "repeat", "swap", "stray"]))
        i = draw(st.integers(0, len(args) - 1))
        if op == "drop" and i > 0:
            del args[i]
        elif op == "repeat":
            args.insert(i, args[i])
        elif op == "swap" and len(args) > 2:
            j = draw(st.integers(1, len(args) - 1))
            args[i], args[j] = args[j], args[i]
        elif op == "stray":
            args.insert(i, draw(st.sampled_from(["--", "-x", "--nope", "-1", "--json", "=", "-"])))
    return args


# -- the check ----------------------------------------------------------------------------
def _strict_json(text: str) -> None:
    def refuse(name: str) -> Any:
        raise AssertionError(f"not JSON: {name}")

    json.loads(text, parse_constant=refuse)


def run_case(root: Path, args: list[str]) -> None:
    before = _snapshot(root)
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(root)
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code: Any = main(args)
            except SystemExit as exc:  # argparse: usage errors and --help
                code = ("argparse", exc.code)
    finally:
        os.chdir(cwd)
    elapsed = time.perf_counter() - t0
    STATS["cases"] += 1
    key = f"argparse {code[1]}" if isinstance(code, tuple) else str(code)
    STATS["exit"][key] = STATS["exit"].get(key, 0) + 1
    if elapsed > STATS["slowest_seconds"]:
        STATS["slowest_seconds"], STATS["slowest"] = round(elapsed, 2), args
    lines = err.getvalue().splitlines()
    where = f"argv={args!r} code={code!r} stderr={lines[-3:]!r}"
    assert elapsed < BOUND, f"took {elapsed:.0f} s: {where}"
    assert not any("Traceback" in ln for ln in lines), where
    if isinstance(code, tuple):
        assert code[1] in (0, 2), where
        if code[1] == 2:
            assert sum("error:" in ln for ln in lines) == 1, where
    else:
        assert code in (0, 1, 2), where
        if code == 2:
            errors = [ln for ln in lines if ln.startswith("iapf: error: ")]
            others = [ln for ln in lines if not ln.startswith(("iapf: error: ", "iapf: "))]
            assert len(errors) == 1 and not others, where
    if "--json" in args and code in (0, 1) and out.getvalue().strip():
        for text in out.getvalue().strip().splitlines():
            _strict_json(text)
    after = _snapshot(root)
    leftovers = [k for k in after if Path(k).name.startswith(".") and k.endswith("tmp")]
    assert not leftovers, f"temporary files left: {leftovers}: {where}"
    if code == 2 or isinstance(code, tuple):
        assert after == before, f"an error changed the sandbox: {_diff(before, after)}: {where}"
    _restore(root, before, after)


def _diff(before: dict[str, Any], after: dict[str, Any]) -> list[str]:
    names = set(before) | set(after)
    return sorted(n for n in names if before.get(n) != after.get(n))[:5]


def _restore(root: Path, before: dict[str, Any], after: dict[str, Any]) -> None:
    """Put the sandbox back: remove what the case wrote, rewrite what it replaced."""
    for name in sorted(set(after) - set(before), key=len, reverse=True):
        p = root / name
        if p.is_dir() and not p.is_symlink():
            shutil.rmtree(p)
        else:
            p.unlink(missing_ok=True)
    for name, (kind, data) in before.items():
        if after.get(name) != (kind, data) and kind == "file" and data is not None:
            (root / name).write_bytes(data)


@FUZZ
@given(args=argv())
def test_command_line_fuzz(sandbox: Path, args: list[str]) -> None:
    run_case(sandbox, args)


def test_sandbox_inputs_survive_their_commands(sandbox: Path) -> None:
    """The reproducers of outputs over inputs, through the same check."""
    for args in (
        ["plan", "--map", "m.yaml", "--start", "1,1", "--goal", "5,4", "--out", "m.yaml"],
        [
            "plan",
            "--map",
            "img.png",
            "--resolution",
            "0.5",
            "--start",
            "1,1",
            "--goal",
            "7,5",
            "--plot",
            "img.png",
        ],
        ["export", "--scenario", "room.toml", "--out", "room.toml"],
        ["plan", "--scenario", "room.toml", "--config", "cfg.toml", "--out", "cfg.toml"],
    ):
        before = (sandbox / args[2]).read_bytes()
        run_case(sandbox, args)
        assert (sandbox / args[2]).read_bytes() == before
