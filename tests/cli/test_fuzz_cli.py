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
  leaves a temporary file; any other case changes only what its ``--out``, ``--plot``,
  ``--animate`` or ``--bag`` names (the inputs it read stay as they were);
- the case ends within :data:`BOUND` CPU seconds and :data:`WAIT` seconds (alarms stop it:
  a loop or a block), and the run's peak memory stays under :data:`MEMORY_MB`.

The online surface has its own target: ``iapf drive`` (built-in online scenarios, a short
drive of the sandbox and a generated scenario whose ``[online]``, ``[laser]``, ``[robot]``,
``[task]`` and ``[[pedestrians]]`` lines take hostile values; maps; controllers and every
``--set`` table; all four outputs) and ``iapf bench run --drive`` (suites of those files,
``--methods``, ``--grid``, ``--seeds``), each drive kept to a few simulated seconds.

``IAPF_FUZZ_EXAMPLES`` sets the cases of each target (25 by default, so ``make test`` stays
fast; ``make fuzz`` runs 10,000), ``IAPF_FUZZ_ONLINE_EXAMPLES`` those of the online one alone.
The seed of each run is printed by hypothesis on a failure.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import resource
import shutil
import signal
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
ONLINE_EXAMPLES = int(os.environ.get("IAPF_FUZZ_ONLINE_EXAMPLES", EXAMPLES))
REPORT = os.environ.get("IAPF_FUZZ_REPORT")  # a JSON summary of the run is written here


def _stats() -> dict[str, Any]:
    return {"cases": 0, "exit": {}, "slowest_seconds": 0.0, "slowest": None, "peak_rss_mb": 0}


STATS = _stats()  # the offline commands
ONLINE = _stats()  # iapf drive and iapf bench run --drive
BOUND = 60.0  # CPU seconds a case may take, compilation included (then it is stopped)
WAIT = 600.0  # wall seconds: a case blocked this long (not busy) is stopped too
MEMORY_MB = 3000  # the peak resident memory of the whole run may not pass this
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
# a small online world (8 x 6 m, a short time limit, a narrow laser): a drive ends in well
# under a second, so that 10,000 cases finish in minutes
DRIVE = (
    'name = "lab"\n[world]\nsize = [8.0, 6.0]\nrectangles = [[3.5, 0.0, 4.0, 3.5]]\n'
    "[task]\nstart = [1.0, 1.0, 0.0]\ngoal = [7.0, 5.0]\n[robot]\nradius = 0.2\nv_max = 1.0\n"
    '[online]\ntime_limit = 3.0\nknown = "map"\ntruth_only = [[5.5, 2.0, 6.0, 2.5]]\n'
    "[laser]\nbeams = 91\nrange_max = 6.0\n"
    '[[pedestrians]]\nkind = "bounce"\nstart = [6.0, 1.0]\nvelocity = [0.0, 0.6]\n'
    '[[pedestrians]]\nkind = "loop"\nstart = [2.0, 5.0]\nwaypoints = [[2.0, 3.0], [2.0, 5.0]]\n'
)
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
# the online sandbox: a short drive (below), and a folder of two as a suite
TEXT_FILES["drive.toml"] = DRIVE
TEXT_FILES["dsuite/a.toml"] = DRIVE
TEXT_FILES["dsuite/b.toml"] = DRIVE.replace("goal = [7.0, 5.0]", "goal = [6.5, 1.0]")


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


def _write_report() -> None:
    if REPORT:
        Path(REPORT).parent.mkdir(parents=True, exist_ok=True)
        Path(REPORT).write_text(json.dumps({**STATS, "online": ONLINE}, indent=1) + "\n")


@pytest.fixture(scope="module", autouse=True)
def report() -> Any:
    yield
    _write_report()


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


def _pick(draw: Any, good: list[str], bad: list[str], odds: int = 16) -> str:
    """Mostly a good value (``odds`` in 20); now and then a bad one or random text."""
    roll = draw(st.integers(0, 19))
    if roll < odds:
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


# -- the online surface: iapf drive and iapf bench run --drive ------------------------------
# lines a generated scenario puts in place of (or beside) the base's: each one a key of the
# base with a hostile value, or a key or a table the reader does not know
DRIVE_LINES: dict[str, list[str]] = {
    "[online]": [
        "time_limit = 0",
        "time_limit = -1",
        "time_limit = 1e9",
        "time_limit = nan",
        "time_limit = inf",
        'time_limit = "3"',
        "time_limit = true",
        "time_limit = 3601",
        "time_limit = 1",
        'known = "none"',
        'known = "maybe"',
        "known = 1",
        "truth_only = [[1, 1, 0, 0]]",
        "truth_only = [[0.5, 0.5, 1.5, 1.5]]",
        "truth_only = 3",
        "truth_only = [[1, 2, 3]]",
        "truth_only = [[nan, 0, 1, 1]]",
        "map_only = [[6.5, 4.5, 7.5, 5.5]]",
        "map_only = [[true, 0, 1, 1]]",
        "map_only = [[1e308, 0, inf, 1]]",
        "speed = 1",
    ],
    "[laser]": [
        "beams = 0",
        "beams = 1",
        "beams = 2",
        "beams = 10001",
        "beams = 99999999999999999999",
        "beams = 3.5",
        'beams = "91"',
        "fov = 0",
        "fov = 7",
        "fov = nan",
        "range_min = 7.0",
        "range_min = -1",
        "range_max = 0",
        "range_max = 1e308",
        "noise = 2",
        "noise = -0.1",
        "noise = 0",
        "colour = 1",
    ],
    "[robot]": [
        'kind = "holonomic"',
        'kind = "tank"',
        "kind = 1",
        "radius = 0",
        "radius = 0.6",
        "radius = 5",
        "radius = 100",
        "radius = -0.1",
        "radius = nan",
        "v_max = 0",
        "v_max = 1e308",
        "v_max = 10",
        "v_min = -2",
        "v_min = 0.5",
        "omega_max = 0",
        "omega_max = 21",
        "a_max = 0",
        "a_max = 1e-9",
        "alpha_max = 101",
        "wheels = 4",
    ],
    "[task]": [
        "start = [1.0, 1.0, nan]",
        'start = [1.0, 1.0, "east"]',
        "start = [1.0, 1.0, 0.0, 0.0]",
        "start = [3.7, 1.0, 0.0]",
        "start = [-1.0, 1.0, 0.0]",
        "start = [1.0, 1.0, 1e308]",
        "goal = [7.0, 5.0, 0.0]",
        "goal = [1.0, 1.0]",
        "goal = [3.75, 2.0]",
        "goal = [70.0, 5.0]",
    ],
    "[[pedestrians]]": [
        'kind = "run"',
        "speed = 0",
        "speed = -1",
        "speed = 1e308",
        "speed = inf",
        "radius = 0",
        "radius = 1e308",
        "start = [70.0, 1.0]",
        "start = [nan, 1.0]",
        "start = [1.0]",
        "velocity = [1e308, 0.0]",
        "velocity = [nan, 0.0]",
        "waypoints = [[1, 2, 3]]",
        "waypoints = 3",
        "waypoints = []",
        "waypoints = [[1e308, 1e308]]",
        "age = 30",
        'sees_robot = "no"',
        "sees_robot = 1",
    ],
    "": [
        "pedestrians = 2",
        "pedestrians = -1",
        "pedestrians = 201",
        "pedestrians = 99999999999999999999",
        "pedestrians = true",
        'pedestrians = "many"',
        "[[pedestrians]]",
        "[sensors]\nlidar = 1",
        "online = 3",
        "laser = [1, 2]",
    ],
}
ONLINE_NAMES = ["indoor-box", "indoor-door", "corridor-people", "lab-crowd"]
DRIVE_SCENARIOS = ["drive.toml", "drive.toml", "drive.toml", "gen.toml", "gen.toml", "room.toml"]
DRIVE_SCENARIOS += ONLINE_NAMES + ["gnron"]
# per controller: some of its parameters, values inside their ranges and at the bounds
CONTROLLER_VALUES: dict[str, dict[str, list[str]]] = {
    "iapf": {
        "eta": ["4", "0", "1e6"],
        "xi": ["1", "1e-6"],
        "rho0": ["1.5", "0.001", "20"],
        "n": ["2", "0", "10"],
        "switch_radius": ["0.5", "10"],
        "trap_interval": ["2", "0.01"],
        "target_spacing": ["0.01", "1"],
        "direction_filter": ["0", "0.5"],
    },
    "dwa": {
        "v_samples": ["2", "7", "200"],
        "w_samples": ["2", "11"],
        "sim_time": ["0.001", "1.5", "10"],
        "sim_dt": ["0.1", "1"],
        "w_obstacle": ["0", "1e6"],
        "carrot": ["0.01", "2"],
    },
    "rpp": {
        "min_lookahead": ["0.3", "20"],
        "max_lookahead": ["0.01", "1"],
        "rotate_speed": ["0.5", "20"],
        "max_collision_time": ["0", "10"],
        "min_radius": ["0", "100"],
    },
    "orca": {
        "time_horizon": ["0.01", "5", "60"],
        "time_horizon_obst": ["0.01", "2", "60"],
        "max_neighbors": ["0", "1", "100"],
        "neighbor_dist": ["0", "10"],
        "safety_space": ["0", "2"],
        "point_spacing": ["0", "10"],
        "turn_time": ["0.01", "10"],
    },
}
CONTROLLER_VALUES["apf"] = CONTROLLER_VALUES["iapf"]
TABLE_VALUES: dict[str, list[str]] = {
    "robot.radius": ["0", "0.1", "0.25", "0.5"],
    "robot.v_max": ["0.5", "1", "2"],
    "robot.v_min": ["0", "-0.5"],
    "robot.kind": ["unicycle", "holonomic"],
    "robot.omega_max": ["1", "20"],
    "robot.a_max": ["0.001", "100"],
    "laser.beams": ["2", "31", "181"],
    "laser.fov": ["3.14", "6.283185307179586"],
    "laser.noise": ["0", "1"],
    "laser.range_max": ["0.1", "3", "100"],
    "laser.range_min": ["0", "0.5"],
    "planning.planner": ["astar", "jps"],
    "planning.margin": ["0", "2"],
    "planning.horizon": ["0", "100"],
    "planning.confirm_steps": ["1", "1000"],
    "planning.cooldown": ["0", "3600"],
    "planning.no_path_patience": ["0", "1"],
    "drive.goal_tolerance": ["0.25", "10", "0.001"],
    "drive.rate": ["5", "10", "20"],
}
BAD_KEYS = ["etta", "robot.speed", "laser.colour", "planning.x", "drive.speed", "x.y", "", "."]
ONLINE_BAD_VALUES = BAD_VALUES + ["1e-300", "-1e-300", "20.000001", "2e6", "1e400", "7"]
DRIVE_OUTPUTS = {
    "--out": ["run.csv", "sub/run.csv"],
    "--plot": ["run.png"],
    "--animate": ["run.gif"],
    "--bag": ["run.mcap", "bagdir"],
}
BAD_DRIVE_OUTPUTS = BAD_OUTPUTS + ["run.mp4", "run.mcap.tmp", "drive.toml", "m.pgm", "run.bag"]


def drive_toml(draw: Any) -> str:
    """The base online scenario with a few of its lines replaced or added."""
    sections: list[list[str]] = [[]]  # the top level, then one list per table header
    for line in DRIVE.splitlines():
        if line.startswith("["):
            sections.append([])
        sections[-1].append(line)
    for _ in range(draw(st.integers(1, 3))):
        table = draw(st.sampled_from(sorted(DRIVE_LINES)))
        line = draw(st.sampled_from(DRIVE_LINES[table]))
        key = line.split(" = ")[0]
        if not table:  # a top-level key replaces the table of its name
            sections = [s for s in sections if s[0].strip("[]") != key]
            sections[0].append(line)
            continue
        for sec in sections:
            if sec and sec[0] == table:
                sec[:] = [ln for ln in sec if ln.split(" = ")[0] != key] + [line]
                break
    return "\n".join(ln for sec in sections for ln in sec) + "\n"


def _opick(draw: Any, good: list[str], bad: list[str]) -> str:
    """:func:`_pick` with bad values half as often: an online case gets as far as a drive."""
    return _pick(draw, good, bad, odds=18)


def _set_pair(draw: Any, keys: dict[str, list[str]]) -> str:
    key = _opick(draw, sorted(keys), BAD_KEYS)
    return f"{key}={_opick(draw, keys.get(key, ['1']), ONLINE_BAD_VALUES)}"


@st.composite
def online_argv(draw: Any) -> tuple[list[str], str | None]:
    """An argument vector of ``iapf drive`` or ``iapf bench run --drive``, and the text of
    the generated scenario ``gen.toml`` (None: the case has none)."""
    gen = drive_toml(draw)
    json_flag = ["--json"] if draw(st.booleans()) else []
    if draw(st.integers(0, 3)):
        args = ["drive"]
        if draw(st.integers(0, 4)):
            args += ["--scenario", _opick(draw, DRIVE_SCENARIOS, BAD_FILES + ["nope"])]
        else:
            name = _opick(draw, ["map.map", "m.yaml", "img.png"], BAD_FILES + ["drive.toml"])
            args += ["--map", name]
            if name == "img.png" and draw(st.integers(0, 4)):
                args += ["--resolution", _opick(draw, ["0.5"], BAD_NUMBERS)]
            start = ["0.5,0.5", "0.75,0.75,0", "1,0.5,-3.14", "0.5,0.5,1e308"]
            args += ["--start", _opick(draw, start, BAD_POINTS + ["1,1,nan", "1,1,1,1"])]
            args += ["--goal", _opick(draw, ["6.5,4.5", "5.5,4.5"], BAD_POINTS)]
            if _maybe(draw, 6):
                args += ["--origin", _opick(draw, ["-1,-1", "0,0"], BAD_POINTS)]
        controller = draw(st.sampled_from(["iapf", "apf", "dwa", "rpp", "orca"]))
        if controller != "iapf" or _maybe(draw, 2):
            args += ["--controller", _opick(draw, [controller], ["teb", ""])]
        if _maybe(draw, 5):
            args += ["--known", _opick(draw, ["map", "none"], ["all", ""])]
        if _maybe(draw, 5):
            args += ["--pedestrians", _opick(draw, ["0", "1", "3"], BAD_NUMBERS + ["201"])]
        if _maybe(draw, 5):
            args += ["--seed", _opick(draw, ["0", "1", "7"], BAD_NUMBERS + [str(2**63)])]
        if _maybe(draw, 6):
            args += ["--robot-radius", _opick(draw, ["0", "0.1", "0.3"], BAD_NUMBERS)]
        for _ in range(draw(st.integers(0, 3))):
            args += ["--set", _set_pair(draw, {**CONTROLLER_VALUES[controller], **TABLE_VALUES})]
        for option, odds in (("--out", 4), ("--plot", 25), ("--animate", 40), ("--bag", 12)):
            if _maybe(draw, odds):
                args += [option, _opick(draw, DRIVE_OUTPUTS[option], BAD_DRIVE_OUTPUTS)]
        # short drives (a hostile time limit or rate now and then, a long one never)
        short = ["0.5", "1"] if "--animate" in args else ["1", "2", "0.5"]  # a frame a step
        limit = _opick(draw, short, ["0", "-1", "nan", "3601", "1e9", "x", "true"])
        args += ["--set", f"drive.time_limit={limit}"]
    else:
        limit = ""
        suites = [
            _pick(
                draw,
                ["drive.toml"] * 3 + ["gen.toml", "dsuite", "floors:seeds=0,size=8x8,furniture=0"],
                [
                    "online:nope",
                    "builtin:gnron",
                    "online:lab-crowd,nope",
                    "barn:nope",
                    "floors:seeds=0,people=201",
                    "floors:seeds=0,people=-1",
                    "floors:seeds=0,size=8x8,people=x",
                    "map.map.scen",
                    *BAD_FILES,
                ],
            )
            for _ in range(draw(st.sampled_from([0] + [1] * 8 + [2] * 3)))
        ]
        args = ["bench", "run", *suites, "--drive", "--workers", "0", "--progress", "off"]
        args += ["--out", _opick(draw, ["dres", "dres2"], ["results", "folder", "fifo"])]
        methods = ["iapf", "apf", "dwa", "rpp", "iapf,apf", "dwa,rpp"]
        method = _opick(draw, methods, ["apf,iapf,apf", "astar", "", "teb"])
        args += ["--methods", method]
        if _maybe(draw, 2):
            pairs = {k: v for k, v in TABLE_VALUES.items() if not k.startswith("drive.")}
            for name in method.split(","):
                pairs.update(CONTROLLER_VALUES.get(name, {}))
            for key in draw(st.lists(st.sampled_from(sorted(pairs)), min_size=1, max_size=2)):
                key = _opick(draw, [key], BAD_KEYS)
                good = draw(st.permutations(pairs.get(key, ["1", "2"])))
                values = [_opick(draw, [v], ONLINE_BAD_VALUES) for v in good[:2]]
                args += ["--grid", f"{key}={','.join(values)}"]
        if _maybe(draw, 3):
            args += ["--seeds", _opick(draw, ["0", "0-1", "1,3"], ["-1", "x", "1-0", "0-1e9"])]
        if _maybe(draw, 3):
            args += ["--limit", _opick(draw, ["1", "2"], BAD_NUMBERS)]
        if _maybe(draw, 8):
            args += ["--perturb", _opick(draw, ["0", "0.2"], BAD_NUMBERS)]
        if _maybe(draw, 10):
            args += ["--retry-errors"]
    args += json_flag
    for _ in range(draw(st.sampled_from([0] * 8 + [1, 2]))):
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
            args.insert(i, draw(st.sampled_from(["--", "-x", "--nope", "-1", "--json", "="])))
    pairs = list(zip(args, args[1:], strict=False))
    if args[0] == "drive" and ("--set", f"drive.time_limit={limit}") not in pairs:
        args += ["--set", f"drive.time_limit={limit}"]  # a mangled vector still drives briefly
    return args, gen


# -- the check ----------------------------------------------------------------------------
def _strict_json(text: str) -> None:
    def refuse(name: str) -> Any:
        raise AssertionError(f"not JSON: {name}")

    json.loads(text, parse_constant=refuse)


class CaseTimeout(BaseException):
    """Raised by the alarm in a case that runs past :data:`BOUND` (no command catches it)."""


def _alarm(signum: int, frame: Any) -> None:
    raise CaseTimeout


def run_case(root: Path, args: list[str], stats: dict[str, Any] = STATS) -> None:
    before = _snapshot(root)
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(root)
    previous = signal.signal(signal.SIGALRM, _alarm), signal.signal(signal.SIGPROF, _alarm)
    signal.setitimer(signal.ITIMER_PROF, BOUND)  # CPU seconds: busy
    signal.setitimer(signal.ITIMER_REAL, WAIT)  # wall seconds: blocked (a FIFO, a lock)
    t0 = time.perf_counter()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code: Any = main(args)
            except SystemExit as exc:  # argparse: usage errors and --help
                code = ("argparse", exc.code)
            except CaseTimeout:
                code = "timeout"
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGALRM, previous[0])
        signal.signal(signal.SIGPROF, previous[1])
        os.chdir(cwd)
    elapsed = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024
    stats["cases"] += 1
    key = f"argparse {code[1]}" if isinstance(code, tuple) else str(code)
    stats["exit"][key] = stats["exit"].get(key, 0) + 1
    stats["peak_rss_mb"] = max(stats["peak_rss_mb"], rss)
    if elapsed > stats["slowest_seconds"]:
        stats["slowest_seconds"], stats["slowest"] = round(elapsed, 2), args
    if stats["cases"] % 500 == 0:  # a long run shows how far it is (and a killed one, where)
        _write_report()
    lines = err.getvalue().splitlines()
    where = f"argv={args!r} code={code!r} stderr={lines[-3:]!r}"
    assert code != "timeout", f"stopped after {BOUND:.0f} CPU s or {WAIT:.0f} s: {where}"
    assert rss < MEMORY_MB, f"peak memory {rss} MB: {where}"
    assert not any("Traceback" in ln for ln in lines), where
    if isinstance(code, tuple):
        assert code[1] in (0, 2), where
        if code[1] == 2:
            assert sum("error:" in ln for ln in lines) == 1, where
    else:
        assert code in (0, 1, 2, 130), where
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
    else:  # what was there before and changed must be an output the case named
        named = [args[i + 1] for i, a in enumerate(args[:-1]) if a in OUTPUT_OPTIONS]
        changed = [n for n in _diff(before, after, limit=None) if n in before]
        inputs = [n for n in changed if not any(_below(n, o) for o in named)]
        assert not inputs, f"changed what it did not write: {inputs[:5]}: {where}"
    _restore(root, before, after)


def _diff(before: dict[str, Any], after: dict[str, Any], limit: int | None = 5) -> list[str]:
    names = set(before) | set(after)
    return sorted(n for n in names if before.get(n) != after.get(n))[:limit]


OUTPUT_OPTIONS = ("--out", "--plot", "--animate", "--bag")


def _below(name: str, output: str) -> bool:
    """Whether sandbox entry ``name`` is the output ``output`` or lies in it."""
    out = os.path.normpath(output)
    return name == out or name.startswith(out + os.sep)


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


@settings(FUZZ, max_examples=ONLINE_EXAMPLES)
@given(case=online_argv())
def test_online_command_line_fuzz(sandbox: Path, case: tuple[list[str], str | None]) -> None:
    """``iapf drive`` and ``iapf bench run --drive``, on the online sandbox and on a
    generated online scenario ``gen.toml`` (the base's lines with hostile values)."""
    args, gen = case
    scenario = sandbox / "gen.toml"
    if gen is not None:
        scenario.write_text(gen)
    try:
        run_case(sandbox, args, ONLINE)
    finally:
        scenario.unlink(missing_ok=True)
