"""Memory: the worst inputs of issue 11 run within 2 GB of address space, without MemoryError.

One child process limits its address space to 2 GB (``resource.setrlimit(RLIMIT_AS)``: every
allocation counts, touched or not) and runs each case through ``iapf.cli.main``: maps at the
cell limit (4,000 x 4,000, 8-bit and 16-bit; a 2,000 x 2,000 serpentine maze whose path fills
it), a 10,000 x 10,000 PNG of 120 KB, a 1e-7 m resolution, the longest run and the densest
targets the ranges allow, exports and ROS floors at the cell limit, /dev/zero as every kind of
file, a polygon at the vertex limit, figures of the largest map with the widest influence
zone. Each must end with exit 0, 1 or 2 and no traceback.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

LIMIT = 2 * 2**30

CHILD = textwrap.dedent(
    """
    import contextlib, io, json, resource, sys, traceback
    resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))
    from iapf.cli import main
    results = []
    for args in json.loads(sys.argv[1]):
        err = io.StringIO()
        try:
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
                code = main(args)
        except BaseException as exc:  # MemoryError above all
            code = "".join(traceback.format_exception_only(type(exc), exc)).strip()
        results.append([args, code, err.getvalue().strip().splitlines()[-1:]])
    peak = [ln for ln in open("/proc/self/status") if ln.startswith("VmPeak")][0].split()[1]
    print(json.dumps({{"results": results, "peak_kb": int(peak)}}))
    """
)


def _maze(n: int) -> np.ndarray:
    """A serpentine: walls every 20 rows with a gap at alternate ends, so a path crossing it
    runs back and forth n / 20 times."""
    a = np.full((n, n), 254, np.uint8)
    for r in range(20, n - 20, 20):
        a[r : r + 4, :] = 0
        gap = slice(n - 40, n - 10) if (r // 20) % 2 else slice(10, 40)
        a[r : r + 4, gap] = 254
    return a


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("memory")
    Image.fromarray(np.full((4000, 4000), 254, np.uint8)).save(d / "free4000.png")
    Image.fromarray(np.full((10_000, 10_000), 254, np.uint8)).save(d / "huge10000.png")
    Image.fromarray(np.full((4000, 4000), 65000, np.uint16)).save(d / "deep16.png")
    Image.fromarray(_maze(2000)).save(d / "maze2000.png")
    Image.fromarray(np.full((40, 40), 254, np.uint8)).save(d / "small40.png")
    (d / "deep16.yaml").write_text(
        "image: deep16.png\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    (d / "zero.toml").symlink_to("/dev/zero")
    (d / "zero.yaml").write_text((d / "deep16.yaml").read_text().replace("deep16.png", "/dev/zero"))
    ring = np.linspace(0, 2 * np.pi, 10_000, endpoint=False)
    pts = ", ".join(f"[{5 + 4 * np.cos(a):.6f}, {5 + 4 * np.sin(a):.6f}]" for a in ring)
    (d / "poly.toml").write_text(
        f"[world]\nsize = [10.0, 10.0]\npolygons = [[{pts}]]\n"
        "[task]\nstart = [0.5, 0.5]\ngoal = [9.5, 9.5]\n"
    )
    return d


def test_worst_inputs_within_2_gb(files: Path) -> None:
    d = str(files)
    big = ["--resolution", "0.05", "--start", "1,1", "--goal", "199,199"]
    cases = [
        ["plan", "--map", f"{d}/free4000.png", *big],
        ["plan", "--map", f"{d}/free4000.png", *big, "--method", "astar"],
        ["plan", "--map", f"{d}/deep16.yaml", "--start", "1,1", "--goal", "199,199"],
        ["plan", "--map", f"{d}/huge10000.png", *big],
        [
            "plan",
            "--map",
            f"{d}/maze2000.png",
            "--resolution",
            "0.05",
            "--start",
            "1,99.5",
            "--goal",
            "1,0.5",
            "--method",
            "astar",
        ],
        [
            "plan",
            "--map",
            f"{d}/small40.png",
            "--resolution",
            "1e-7",
            "--start",
            "1e-6,1e-6",
            "--goal",
            "3e-6,3e-6",
        ],
        [
            "plan",
            "--scenario",
            "indoor",
            "--set",
            "max_iterations=100000",
            "--set",
            "robot.step=1e-4",
            "--set",
            "trap_interval=100000",
            "--method",
            "apf",
        ],
        ["plan", "--scenario", "indoor", "--set", "substep=0.0001"],
        ["plan", "--scenario", "indoor", "--set", "grid_resolution=0.001"],
        ["plan", "--scenario", "indoor", "--set", "max_iterations=1000000000000"],
        ["export", "--scenario", "indoor", "--resolution", "0.0075", "--out", f"{d}/e.yaml"],
        ["export", "--scenario", "indoor", "--resolution", "1e-4", "--out", f"{d}/e2.yaml"],
        [
            "generate",
            "--out",
            f"{d}/ros",
            "--seeds",
            "0",
            "--format",
            "ros",
            "--size",
            "200x200",
            "--furniture",
            "0",
        ],
        ["generate", "--out", f"{d}/big", "--seeds", "0", "--size", "100000x100000"],
        ["plan", "--scenario", f"{d}/zero.toml"],
        ["plan", "--scenario", "gnron", "--config", f"{d}/zero.toml"],
        ["plan", "--map", f"{d}/zero.yaml", "--start", "1,1", "--goal", "2,2"],
        ["plan", "--scenario", f"{d}/poly.toml", "--method", "astar"],
        [
            "plan",
            "--map",
            f"{d}/free4000.png",
            "--resolution",
            "0.05",
            "--start",
            "15,15",
            "--goal",
            "180,180",
            "--method",
            "astar",
            "--set",
            "rho0=20",
            "--plot",
            f"{d}/p.png",
        ],
        [
            "show",
            "--map",
            f"{d}/free4000.png",
            *big,
            "--robot-radius",
            "10",
            "--set",
            "rho0=20",
            "--out",
            f"{d}/s.png",
        ],
    ]
    r = subprocess.run(
        [sys.executable, "-c", CHILD.format(limit=LIMIT), json.dumps(cases)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    report = json.loads(r.stdout.strip().splitlines()[-1])
    for args, code, last in report["results"]:
        assert code in (0, 1, 2), (args, code)
        assert not any("MemoryError" in ln or "Traceback" in ln for ln in last), (args, last)
    codes = {" ".join(a[:3]): c for a, c, _ in report["results"]}
    assert codes[f"plan --map {d}/huge10000.png"] == 2  # over the cell limit: refused
    assert report["peak_kb"] * 1024 < LIMIT


DRIVE_CHILD = textwrap.dedent(
    """
    import contextlib, io, json, resource, sys
    resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit}))
    from iapf.cli import main
    from iapf.online import OnlineScenario
    from iapf.online.drive import drive
    from iapf.online.core_world import GridWorld, read_any_map
    world = GridWorld(read_any_map(sys.argv[1], resolution=0.05))
    sc = OnlineScenario("big", world, world, (1.0, 1.0, 0.0), (150.0, 1.0))
    res = drive(sc, "iapf", record=True, time_limit=90)
    codes, errs = [], []
    for limit, bag in (("1", sys.argv[2]), ("1000", sys.argv[2].replace("run", "long"))):
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            codes.append(main(["drive", "--map", sys.argv[1], "--resolution", "0.05", "--start",
                               "1,1", "--goal", "150,1", "--set", "drive.time_limit=" + limit,
                               "--bag", bag]))
        errs.append(err.getvalue())
    peak = [ln for ln in open("/proc/self/status") if ln.startswith("VmPeak")][0].split()[1]
    print(json.dumps({{"status": res.status.value, "maps": len(res.trajectory.maps),
                      "map_bytes": res.trajectory.maps.nbytes, "codes": codes, "errs": errs,
                      "peak_kb": int(peak)}}))
    """
)


def test_a_recorded_drive_on_the_largest_map_within_2_gb(files: Path) -> None:
    # 181 maps of 16 million cells were 2.9 GB in full; as changes they are a few MB each
    bag = files / "run.mcap"
    r = subprocess.run(
        [
            sys.executable,
            "-c",
            DRIVE_CHILD.format(limit=LIMIT),
            str(files / "free4000.png"),
            str(bag),
        ],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    report = json.loads(r.stdout.strip().splitlines()[-1])
    assert report["status"] == "timeout" and report["maps"] == 181
    assert report["map_bytes"] < 100 * 2**20
    assert report["codes"] == [1, 2] and report["errs"][0] == ""
    assert report["errs"][1] == (
        "iapf: error: a recorded drive (animation, bag) keeps every scan and the robot's map: "
        "20000 steps * 1081 beams and a map of 4000 x 4000 cells every 10 steps take up to "
        "1040 MiB, over the limit of 256 MiB: lower drive.time_limit, drive.rate or laser.beams\n"
    )
    assert bag.stat().st_size > 0 and not (files / "long.mcap").exists()
    assert report["peak_kb"] * 1024 < LIMIT
